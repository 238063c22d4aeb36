//! The extension's global allocator: the system allocator, with a small cache of
//! recently freed large blocks in front of it.
//!
//! A batch answer is ~11 columns of 8 bytes per demand (88 MB per million), handed to
//! numpy and freed when the frame goes. glibc returns such blocks to the kernel on free
//! (munmap, or trimming the heap), so the next batch takes fresh pages: a page fault and
//! a zeroed page per 4 KiB (or per 2 MiB with transparent huge pages), which costs more
//! than writing the results. Keeping a few freed blocks of at least [`MIN_BYTES`] (up
//! to [`CAP_BYTES`] in all) and handing one back for a request of exactly the same size
//! and alignment makes repeated batches of one size write into memory that is already
//! mapped. Smaller requests, zeroed requests and reallocations go straight to the
//! system allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::{Mutex, MutexGuard, TryLockError};

/// Blocks smaller than this are not cached (1 MiB: a column of 131 072 doubles).
const MIN_BYTES: usize = 1 << 20;
/// Most bytes held in the cache (two results of a million demands fit: 2 × 88 MB).
const CAP_BYTES: usize = 192 << 20;
/// Most blocks held.
const SLOTS: usize = 32;

#[derive(Clone, Copy)]
struct Block {
    ptr: *mut u8,
    layout: Layout,
    /// When it was freed (larger: more recent).
    freed: u64,
}

struct Cache {
    blocks: [Option<Block>; SLOTS],
    bytes: usize,
    clock: u64,
}

impl Cache {
    /// The most recently freed block of exactly `layout`, taken out of the cache.
    fn take(&mut self, layout: Layout) -> Option<*mut u8> {
        let slot = self
            .blocks
            .iter_mut()
            .filter(|b| b.is_some_and(|b| b.layout == layout))
            .max_by_key(|b| b.map_or(0, |b| b.freed))?;
        let block = slot.take()?;
        self.bytes -= block.layout.size();
        Some(block.ptr)
    }

    /// Keeps `block` (at most `CAP_BYTES` in all), moving the oldest blocks to `evicted`
    /// to make room. Returns whether it was kept.
    fn keep(&mut self, mut block: Block, evicted: &mut [Option<Block>; SLOTS]) -> bool {
        let size = block.layout.size();
        for out in evicted.iter_mut() {
            let full = self.blocks.iter().all(Option::is_some);
            if !full && self.bytes + size <= CAP_BYTES {
                break;
            }
            let oldest = self
                .blocks
                .iter_mut()
                .filter(|b| b.is_some())
                .min_by_key(|b| b.map_or(0, |b| b.freed));
            *out = oldest.and_then(Option::take);
            self.bytes -= out.map_or(0, |b| b.layout.size());
        }
        // Room was made: a free slot, and `size <= CAP_BYTES` fits (at worst, everything
        // else was evicted).
        if let Some(slot) = self.blocks.iter_mut().find(|b| b.is_none()) {
            self.clock += 1;
            block.freed = self.clock;
            *slot = Some(block);
            self.bytes += size;
            return true;
        }
        false
    }
}

// SAFETY: a cached block is memory no one else uses (its owner freed it); the pointer is
// only ever handed to one caller of `alloc` or back to `System`, under the mutex.
unsafe impl Send for Cache {}

/// System allocator with a cache of freed large blocks (see the module docs).
pub struct Retaining {
    cache: Mutex<Cache>,
}

impl Retaining {
    pub const fn new() -> Self {
        Retaining {
            cache: Mutex::new(Cache {
                blocks: [None; SLOTS],
                bytes: 0,
                clock: 0,
            }),
        }
    }

    /// The cache, or `None` if another thread holds it: then the request goes to the
    /// system allocator. Never waiting means never deadlocking, even in a child forked
    /// while another thread held the lock.
    fn cache(&self) -> Option<MutexGuard<'_, Cache>> {
        match self.cache.try_lock() {
            Ok(cache) => Some(cache),
            // Nothing in the critical sections panics, but a poisoned cache is still valid.
            Err(TryLockError::Poisoned(e)) => Some(e.into_inner()),
            Err(TryLockError::WouldBlock) => None,
        }
    }
}

// SAFETY: every block handed out is either fresh from `System` for that layout, or a
// block that was allocated by `System` with exactly the same layout (size and
// alignment) and freed by its owner since; so every pointer our callers hold is valid
// for their layout and not in use elsewhere, and every pointer passed to `System`
// (dealloc, realloc, eviction) came from `System` with the layout given. The cache
// allocates nothing itself (a fixed array), so it never re-enters the allocator.
unsafe impl GlobalAlloc for Retaining {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if layout.size() >= MIN_BYTES {
            if let Some(block) = self.cache().and_then(|mut cache| cache.take(layout)) {
                return block;
            }
        }
        // SAFETY: forwarded with the caller's layout (non-zero size, by GlobalAlloc's contract).
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`. Fresh system memory is zeroed for free; a cached block is not.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        let mut evicted = [None; SLOTS];
        let kept = (MIN_BYTES..=CAP_BYTES).contains(&layout.size())
            && self.cache().is_some_and(|mut cache| {
                cache.keep(
                    Block {
                        ptr,
                        layout,
                        freed: 0,
                    },
                    &mut evicted,
                );
                true
            });
        // The lock is released: give the evicted blocks (and this one, if not kept) back.
        for block in evicted.into_iter().flatten() {
            // SAFETY: the block came from `System` with this layout (see the impl).
            unsafe { System.dealloc(block.ptr, block.layout) };
        }
        if !kept {
            // SAFETY: `ptr` came from `System` with this layout (see the impl).
            unsafe { System.dealloc(ptr, layout) }
        }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: `ptr` came from `System` with `layout` (see the impl); the caller
        // guarantees `new_size` is valid for it.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_freed_large_block_serves_the_next_request_of_its_layout_only() {
        let cache = Retaining::new();
        let big = Layout::from_size_align(8 << 20, 8).unwrap();
        let other = Layout::from_size_align((8 << 20) + 8, 8).unwrap();
        let huge = Layout::from_size_align(100 << 20, 8).unwrap();
        // SAFETY: each pointer is freed once, with the layout it was allocated with.
        unsafe {
            let a = cache.alloc(big);
            assert!(!a.is_null());
            a.write_bytes(1, big.size());
            cache.dealloc(a, big);
            assert_eq!(cache.cache().unwrap().bytes, big.size());
            let b = cache.alloc(other);
            assert_ne!(a, b, "another size is not served from the cache");
            let c = cache.alloc(big);
            assert_eq!(a, c, "the same layout is");
            assert_eq!(cache.cache().unwrap().bytes, 0);
            cache.dealloc(b, other);
            cache.dealloc(c, big);
            // Over budget: the oldest blocks go back to the system.
            let blocks: Vec<_> = (0..3).map(|_| cache.alloc(huge)).collect();
            for &p in &blocks {
                cache.dealloc(p, huge);
            }
            let held = cache.cache().unwrap().bytes;
            assert!(held <= CAP_BYTES && held >= huge.size(), "{held}");
            assert_eq!(cache.alloc(huge), blocks[2], "the newest is kept");
            cache.dealloc(blocks[2], huge);
            // Small blocks are not cached.
            let small = Layout::from_size_align(4096, 8).unwrap();
            let before = cache.cache().unwrap().bytes;
            let s = cache.alloc(small);
            cache.dealloc(s, small);
            assert_eq!(cache.cache().unwrap().bytes, before);
        }
    }
}
