//! Rayon after `fork()`. A child forked while the parent's rayon pool was running keeps
//! the pool's state but none of its threads, so the first parallel call in the child
//! waits forever (what `multiprocessing` with the fork start method, the default on
//! Linux before Python 3.14, does after the parent ran a batch). Every core call from
//! Python runs through [`detach`]: in the process that imported dhp it uses rayon's
//! global pool; in a forked child, a pool of its own made there.

use pyo3::prelude::*;
use std::sync::{Arc, Mutex, OnceLock};

/// The process that imported the module.
static HOME: OnceLock<u32> = OnceLock::new();
/// A forked child's own pool, and the child it belongs to.
static CHILD_POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);

/// Records the importing process (called once, at module import).
pub fn init() {
    HOME.get_or_init(std::process::id);
}

/// A pool made in this (forked) process.
fn fresh_pool() -> Arc<rayon::ThreadPool> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .or_else(|_| rayon::ThreadPoolBuilder::new().num_threads(1).build())
        .expect("a one-thread pool can always be made");
    Arc::new(pool)
}

/// The pool of a forked child (made on its first call).
fn child_pool(pid: u32) -> Arc<rayon::ThreadPool> {
    // The lock may have been held by a parent thread at the fork: never wait for it.
    let Ok(mut slot) = CHILD_POOL.try_lock() else {
        return fresh_pool();
    };
    match &*slot {
        Some((owner, pool)) if *owner == pid => pool.clone(),
        _ => {
            let pool = fresh_pool();
            *slot = Some((pid, pool.clone()));
            pool
        }
    }
}

/// Runs `f` with the GIL released, on a rayon pool that has threads in this process.
pub fn detach<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> T {
    let pid = std::process::id();
    if HOME.get().is_none_or(|&home| home == pid) {
        py.detach(f)
    } else {
        let pool = child_pool(pid);
        py.detach(|| pool.install(f))
    }
}
