//! Many demands at once, on all cores.

use crate::error::{require_all_non_negative, require_same_len, Result};
use crate::search::OperatingPoint;
use rayon::prelude::*;

/// Points per parallel task: large enough to amortise scheduling, small enough to balance.
const CHUNK: usize = 4096;

/// Demands must pair up and be finite and non-negative; the error names the index.
pub fn check_demands(q: &[f64], p: &[f64]) -> Result<()> {
    require_same_len(("q", q.len()), ("p", p.len()))?;
    require_all_non_negative("q", q)?;
    require_all_non_negative("p", p)
}

/// `f` over every (q, p) pair, in order, in parallel.
pub fn map_parallel(
    q: &[f64],
    p: &[f64],
    f: impl Fn(f64, f64) -> OperatingPoint + Sync,
) -> Vec<OperatingPoint> {
    let mut out = vec![OperatingPoint::unserved(crate::search::Status::Unreachable); q.len()];
    out.par_chunks_mut(CHUNK)
        .zip(q.par_chunks(CHUNK).zip(p.par_chunks(CHUNK)))
        .for_each(|(out, (q, p))| {
            for ((o, &q), &p) in out.iter_mut().zip(q).zip(p) {
                *o = f(q, p);
            }
        });
    out
}
