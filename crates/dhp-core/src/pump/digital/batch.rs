//! Many demands at once: the shortlist built for large batches and the block kernel
//! that answers them (look up, solve every (demand, candidate) pair, pick).

use super::super::shortlist::{Shortlist, INLINE};
use super::search::Best;
use super::{DigitalPump, SpeedMode};
use crate::batch::PointColumns;
use crate::error::Result;
use crate::point::{OperatingPoint, Status};
use std::sync::OnceLock;

/// Batches of at least this many demands per combination (and at least
/// [`SHORTLIST_BATCH_MIN`]) build the pump's shortlist first: its cost grows with the
/// number of combinations, and it is kept for every later call.
const SHORTLIST_BATCH_PER_COMBINATION: usize = 2_000;
const SHORTLIST_BATCH_MIN: usize = 50_000;

/// Batches searched in full on pumps with at least this many combinations are answered
/// in the order of their pressure cells and flows: neighbouring demands then read the
/// same rows of the same combinations' tables, which for N >= 7 no longer fit the caches
/// (N = 12: 29 MB). Same points, about twice as fast at N = 12.
const SORTED_SEARCH_MIN_COMBINATIONS: usize = 127;
/// Demands per parallel task in that order (each guided by the one before it).
const SORTED_SEARCH_RUN: usize = 1024;
/// Largest batch answered in that order (it holds each point once more: 4 M × 128 B).
const SORTED_SEARCH_MAX_BATCH: usize = 4 << 20;

/// Points per block of the batch kernel, and the candidate evaluations it holds.
const BLOCK: usize = 256;
const BLOCK_PAIRS: usize = 8 * BLOCK;

impl DigitalPump {
    /// The best point of each of a task's demands (checked: finite, >= 0, within the
    /// limits), given in order to `each(k, point)`.
    ///
    /// With a shortlist on a uniform speed axis, a block of demands is answered in three
    /// passes: look up every demand's candidates, solve all (demand, candidate) pairs in
    /// one branch-free loop (the pairs are independent, so the CPU overlaps them), then
    /// pick each demand's winner. Demands the shortlist does not cover take the one-by-one
    /// path. Results are those of [`Self::best_unchecked`], bit for bit.
    pub(crate) fn best_each(
        &self,
        q: &[f64],
        p: &[f64],
        mut each: impl FnMut(usize, OperatingPoint),
    ) {
        let (Some(Some(shortlist)), Some(u)) = (self.shortlist.get(), self.uniform_speed()) else {
            for k in 0..q.len() {
                each(k, self.best_unchecked(q[k], p[k]));
            }
            return;
        };
        let combos = &self.table.combinations;
        let mut located = [self.table.pressure.locate(0.0); BLOCK];
        // Per demand, its pairs are first[k]..first[k + 1]; u32::MAX: one by one.
        let mut first = [0u32; BLOCK + 1];
        let mut pair_slot = [0u16; BLOCK_PAIRS];
        let mut pair_demand = [0u16; BLOCK_PAIRS];
        let mut solved = [(0.0, 0.0, 0.0); BLOCK_PAIRS];
        // Per demand: answered by the pairs (None), or one by one / already (Some).
        let mut alone: [Option<Option<Status>>; BLOCK] = [None; BLOCK];
        for block in (0..q.len()).step_by(BLOCK) {
            let n = (q.len() - block).min(BLOCK);
            let (q, p) = (&q[block..block + n], &p[block..block + n]);
            let mut pairs = 0usize;
            for k in 0..n {
                first[k] = pairs as u32;
                let answer = if q[k] > 0.0 {
                    shortlist.answer(q[k], p[k])
                } else {
                    None
                };
                alone[k] = match answer {
                    Some(a) if a.len() > 0 => {
                        // Only demands answered by pairs need their pressure cell.
                        located[k] = self.table.pressure.locate(p[k]);
                        let len = a.len();
                        if len <= INLINE && pairs + INLINE <= BLOCK_PAIRS {
                            // Short lists (nearly all) in one fixed-size move.
                            pair_slot[pairs..pairs + INLINE].copy_from_slice(a.head());
                            pair_demand[pairs..pairs + INLINE].fill(k as u16);
                            pairs += len;
                            None
                        } else if pairs + len <= BLOCK_PAIRS {
                            for &slot in shortlist.candidates_of(a) {
                                pair_slot[pairs] = slot;
                                pair_demand[pairs] = k as u16;
                                pairs += 1;
                            }
                            None
                        } else {
                            Some(None)
                        }
                    }
                    // Unserved for a reason (Some), or undecided: the full search.
                    Some(a) => Some(a.unserved()),
                    None => Some(None),
                };
            }
            first[n] = pairs as u32;
            for j in 0..pairs {
                let k = pair_demand[j] as usize;
                let c = &combos[pair_slot[j] as usize];
                solved[j] = self.fast_power(c, q[k], p[k], located[k], u);
            }
            for k in 0..n {
                let point = if let Some(answer) = alone[k] {
                    match answer {
                        Some(status) => OperatingPoint::unserved(status),
                        None => self.best_unchecked(q[k], p[k]),
                    }
                } else {
                    let mut best = Best::NONE;
                    for j in first[k] as usize..first[k + 1] as usize {
                        let c = &combos[pair_slot[j] as usize];
                        self.take_solved(c, q[k], p[k], located[k], solved[j], &mut best);
                    }
                    if best.found() {
                        self.best_point(&best, p[k], located[k])
                    } else {
                        self.full_search(q[k], p[k], located[k], None)
                    }
                };
                each(block + k, point);
            }
        }
    }

    /// Builds the shortlist now (continuous speed only); later searches use it. Returns
    /// whether one is in use.
    pub fn prepare_shortlist(&self) -> bool {
        self.shortlist
            .get_or_init(|| match self.mode {
                SpeedMode::Continuous => {
                    let speeds = (self.config.speed_min, self.config.speed_max);
                    Shortlist::build(&self.table, speeds, self.drive.as_ref())
                }
                SpeedMode::Discrete(_) => None,
            })
            .is_some()
    }

    /// Builds the shortlist if a batch of `n` demands is worth it (it is kept for every
    /// later call).
    pub(crate) fn prepare_for_batch(&self, n: usize) {
        let worth =
            SHORTLIST_BATCH_MIN.max(SHORTLIST_BATCH_PER_COMBINATION * self.combination_count());
        if n >= worth {
            self.prepare_shortlist();
        }
    }

    /// Whether the shortlist is built (and in use).
    pub(crate) fn has_shortlist(&self) -> bool {
        matches!(self.shortlist.get(), Some(Some(_)))
    }

    /// A copy that has not built its shortlist (for benchmarks of the build).
    pub fn clone_without_shortlist(&self) -> Self {
        DigitalPump {
            shortlist: OnceLock::new(),
            ..self.clone()
        }
    }

    /// Best points for many demands, in parallel over all cores, as columns.
    /// Demands are checked inside the parallel pass ([`crate::batch::fill_parallel`]);
    /// only their lengths first, so a mismatched call does not build the shortlist.
    pub fn best_many(&self, q: &[f64], p: &[f64]) -> Result<PointColumns> {
        crate::error::require_same_len(("q", q.len()), ("p", p.len()))?;
        self.prepare_for_batch(q.len());
        if !self.has_shortlist()
            && self.combination_count() >= SORTED_SEARCH_MIN_COMBINATIONS
            && q.len() <= SORTED_SEARCH_MAX_BATCH
        {
            return self.best_many_sorted(q, p);
        }
        crate::batch::fill_parallel(q, p, &self.limits, |_, q, p, rows| {
            self.best_each(q, p, |_, point| rows.push(&point))
        })
    }

    /// [`Self::best_many`] by the full search, the demands visited in (pressure cell,
    /// flow) order and the points put back in the caller's order.
    fn best_many_sorted(&self, q: &[f64], p: &[f64]) -> Result<PointColumns> {
        use rayon::prelude::*;
        let pressure = &self.table.pressure;
        // Demands the batch will refuse get any key (and a placeholder point): the
        // columns are checked below as every batch is.
        let mut order: Vec<(u32, u64, u32)> = (0..q.len())
            .into_par_iter()
            .map(|k| {
                let cell = if p[k].is_finite() {
                    pressure.locate(p[k]).lower
                } else {
                    0
                };
                (cell as u32, q[k].to_bits(), k as u32)
            })
            .collect();
        order.par_sort_unstable();
        // Each search guided by the previous demand's winner: in this order a neighbour.
        let points: Vec<OperatingPoint> = order
            .par_chunks(SORTED_SEARCH_RUN)
            .flat_map_iter(|run| {
                let mut near = None;
                run.iter().map(move |&(_, _, k)| {
                    let (q, p) = (q[k as usize], p[k as usize]);
                    if self.limits.admits(q, p) {
                        let point = self.best_near(q, p, near);
                        near = Some(point.combination).filter(|&m| m != 0);
                        point
                    } else {
                        OperatingPoint::unserved(Status::Standby)
                    }
                })
            })
            .collect();
        let mut at = vec![0u32; q.len()];
        for (j, &(_, _, k)) in order.iter().enumerate() {
            at[k as usize] = j as u32;
        }
        crate::batch::fill_parallel(q, p, &self.limits, |start, q, _, rows| {
            for k in start..start + q.len() {
                rows.push(&points[at[k] as usize]);
            }
        })
    }
}
