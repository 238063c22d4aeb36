//! Many demands at once, on all cores, answered as columns.
//!
//! Batches write one column per field (structure of arrays) straight from the worker
//! threads: the caller (Python, polars) wants columns, and transposing a vector of
//! points afterwards would cost as much memory traffic as the search itself.

use crate::demand::Limits;
use crate::error::{require_same_len, Result};
use crate::point::{OperatingPoint, Status};
use rayon::prelude::*;
use std::mem::MaybeUninit;

/// Points per parallel task: large enough to amortise scheduling, small enough to balance.
pub const CHUNK: usize = 4096;

/// Whether every demand of a chunk is finite, non-negative and within the limits: one
/// branch-free pass (NaN fails every comparison, ±inf one of the bounds).
fn clean(q: &[f64], p: &[f64], limits: &Limits) -> bool {
    q.iter()
        .zip(p)
        .fold(true, |ok, (&q, &p)| ok & limits.admits(q, p))
}

/// No offender (an index past any slice).
const NONE: usize = usize::MAX;

/// Per check (q finite and >= 0, p finite and >= 0, the magnitude limits), the first
/// offending index of a chunk starting at `start`, or [`NONE`].
fn first_offenders(start: usize, q: &[f64], p: &[f64], limits: &Limits) -> [usize; 3] {
    let bad = |v: f64| !(v.is_finite() && v >= 0.0);
    let beyond = |q: f64, p: f64| !limits.admits(q, p);
    let at = |i: Option<usize>| i.map_or(NONE, |i| start + i);
    [
        at(q.iter().position(|&v| bad(v))),
        at(p.iter().position(|&v| bad(v))),
        at(q.iter().zip(p).position(|(&q, &p)| beyond(q, p))),
    ]
}

/// The first offenders of two chunks together.
fn earliest(a: [usize; 3], b: [usize; 3]) -> [usize; 3] {
    std::array::from_fn(|i| a[i].min(b[i]))
}

/// The error a serial scan (all of `q`, then all of `p`, then the magnitude limits)
/// would report for these first offenders.
fn offender_error(
    q: &[f64],
    p: &[f64],
    limits: &Limits,
    [q_bad, p_bad, limit]: [usize; 3],
) -> Result<()> {
    let non_negative = |name: &str, i: usize, v: f64| {
        Err(crate::CoreError::invalid(
            format!("{name}[{i}]"),
            format!("must be finite and >= 0, got {v}"),
        ))
    };
    if q_bad != NONE {
        non_negative("q", q_bad, q[q_bad])
    } else if p_bad != NONE {
        non_negative("p", p_bad, p[p_bad])
    } else if limit != NONE {
        limits.check(Some(limit), q[limit], p[limit])
    } else {
        Ok(())
    }
}

/// Operating points as columns, one entry per demand.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointColumns {
    /// `Status as u8`.
    pub status: Vec<u8>,
    pub combination: Vec<u32>,
    pub speed: Vec<f64>,
    pub displacement_fraction: Vec<f64>,
    pub flow: Vec<f64>,
    pub eta_v: Vec<f64>,
    pub eta_m: Vec<f64>,
    pub eta_g: Vec<f64>,
    pub torque: Vec<f64>,
    pub power_in: Vec<f64>,
    pub power_electrical: Vec<f64>,
    pub power_out: Vec<f64>,
    pub extrapolated: Vec<bool>,
}

/// Points gathered into columns in order (one-by-one batches such as `evaluate_many`).
impl FromIterator<OperatingPoint> for PointColumns {
    fn from_iter<I: IntoIterator<Item = OperatingPoint>>(points: I) -> Self {
        let mut c = PointColumns::default();
        for point in points {
            c.status.push(point.status as u8);
            c.combination.push(point.combination);
            c.speed.push(point.speed);
            c.displacement_fraction.push(point.displacement_fraction);
            c.flow.push(point.flow);
            c.eta_v.push(point.eta_v);
            c.eta_m.push(point.eta_m);
            c.eta_g.push(point.eta_g);
            c.torque.push(point.torque);
            c.power_in.push(point.power_in);
            c.power_electrical.push(point.power_electrical);
            c.power_out.push(point.power_out);
            c.extrapolated.push(point.extrapolated);
        }
        c
    }
}

/// One task's rows of every column, written in order by [`ColumnsMut::push`].
///
/// The rows start uninitialised (fresh memory is not zeroed first: that would touch
/// every page once more, serially); a task must push exactly [`ColumnsMut::len`] points,
/// which [`fill_parallel`] checks before the columns are read.
pub struct ColumnsMut<'a> {
    status: &'a mut [MaybeUninit<u8>],
    combination: &'a mut [MaybeUninit<u32>],
    extrapolated: &'a mut [MaybeUninit<bool>],
    /// speed, displacement_fraction, flow, eta_v, eta_m, eta_g, torque, power_in,
    /// power_electrical, power_out
    values: [&'a mut [MaybeUninit<f64>]; 10],
    /// Rows written so far (the next row to write).
    filled: usize,
}

impl ColumnsMut<'_> {
    /// Rows in this task.
    pub fn len(&self) -> usize {
        self.status.len()
    }
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// Writes `point` to the next row. Panics if every row is written already.
    #[inline(always)]
    pub fn push(&mut self, point: &OperatingPoint) {
        let k = self.filled;
        self.status[k].write(point.status as u8);
        self.combination[k].write(point.combination);
        self.extrapolated[k].write(point.extrapolated);
        let row = [
            point.speed,
            point.displacement_fraction,
            point.flow,
            point.eta_v,
            point.eta_m,
            point.eta_g,
            point.torque,
            point.power_in,
            point.power_electrical,
            point.power_out,
        ];
        for (column, value) in self.values.iter_mut().zip(row) {
            column[k].write(value);
        }
        self.filled = k + 1;
    }
}

/// Room for `n` elements, uninitialised, backed by transparent huge pages where the
/// kernel offers them.
fn column<T>(n: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    advise_huge_pages(v.spare_capacity_mut());
    v
}

/// Asks the kernel to back the 2 MiB-aligned interior of `buffer` with transparent huge
/// pages when it is first touched (`MADV_HUGEPAGE`; THP set to `madvise` is the common
/// default). One fault then maps 2 MiB instead of 4 KiB: first-touch page faults are
/// what writing a fresh result costs most. Advice only: failure changes nothing.
#[cfg(target_os = "linux")]
fn advise_huge_pages<T>(buffer: &mut [MaybeUninit<T>]) {
    const HUGE_PAGE: usize = 2 << 20;
    let start = buffer.as_mut_ptr() as usize;
    let end = start + std::mem::size_of_val(buffer);
    let (lo, hi) = (
        start.next_multiple_of(HUGE_PAGE),
        end / HUGE_PAGE * HUGE_PAGE,
    );
    if hi > lo {
        // SAFETY: [lo, hi) is page-aligned and lies inside `buffer`, memory this
        // allocation owns exclusively (the `&mut` borrow). MADV_HUGEPAGE changes no
        // contents, mapping or protection, only how the kernel will back those pages;
        // its result is ignored because failing to take the advice is harmless.
        unsafe {
            libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages<T>(_buffer: &mut [MaybeUninit<T>]) {}

impl PointColumns {
    /// Columns with room for `n` rows and no rows yet.
    fn with_capacity(n: usize) -> Self {
        PointColumns {
            status: column(n),
            combination: column(n),
            speed: column(n),
            displacement_fraction: column(n),
            flow: column(n),
            eta_v: column(n),
            eta_m: column(n),
            eta_g: column(n),
            torque: column(n),
            power_in: column(n),
            power_electrical: column(n),
            power_out: column(n),
            extrapolated: column(n),
        }
    }

    pub fn len(&self) -> usize {
        self.status.len()
    }
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// Replaces row `k` with `point`.
    pub fn set(&mut self, k: usize, point: &OperatingPoint) {
        self.status[k] = point.status as u8;
        self.combination[k] = point.combination;
        self.speed[k] = point.speed;
        self.displacement_fraction[k] = point.displacement_fraction;
        self.flow[k] = point.flow;
        self.eta_v[k] = point.eta_v;
        self.eta_m[k] = point.eta_m;
        self.eta_g[k] = point.eta_g;
        self.torque[k] = point.torque;
        self.power_in[k] = point.power_in;
        self.power_electrical[k] = point.power_electrical;
        self.power_out[k] = point.power_out;
        self.extrapolated[k] = point.extrapolated;
    }

    /// Row `k` as a point.
    pub fn get(&self, k: usize) -> OperatingPoint {
        OperatingPoint {
            status: Status::ALL[self.status[k] as usize],
            combination: self.combination[k],
            speed: self.speed[k],
            displacement_fraction: self.displacement_fraction[k],
            flow: self.flow[k],
            eta_v: self.eta_v[k],
            eta_m: self.eta_m[k],
            eta_g: self.eta_g[k],
            torque: self.torque[k],
            power_in: self.power_in[k],
            power_electrical: self.power_electrical[k],
            power_out: self.power_out[k],
            extrapolated: self.extrapolated[k],
        }
    }

    /// The spare capacity (the first `n` rows) split into [`CHUNK`]-row tasks.
    fn tasks(&mut self, n: usize) -> Vec<ColumnsMut<'_>> {
        fn rows<T>(v: &mut Vec<T>, n: usize) -> std::slice::ChunksMut<'_, MaybeUninit<T>> {
            v.spare_capacity_mut()[..n].chunks_mut(CHUNK)
        }
        let mut status = rows(&mut self.status, n);
        let mut combination = rows(&mut self.combination, n);
        let mut extrapolated = rows(&mut self.extrapolated, n);
        let mut values = [
            rows(&mut self.speed, n),
            rows(&mut self.displacement_fraction, n),
            rows(&mut self.flow, n),
            rows(&mut self.eta_v, n),
            rows(&mut self.eta_m, n),
            rows(&mut self.eta_g, n),
            rows(&mut self.torque, n),
            rows(&mut self.power_in, n),
            rows(&mut self.power_electrical, n),
            rows(&mut self.power_out, n),
        ];
        let mut out = Vec::new();
        while let (Some(status), Some(combination)) = (status.next(), combination.next()) {
            out.push(ColumnsMut {
                status,
                combination,
                extrapolated: extrapolated.next().expect("equal lengths"),
                values: std::array::from_fn(|i| values[i].next().expect("equal lengths")),
                filled: 0,
            });
        }
        out
    }
}

/// Fills the columns for every (q, p) pair in parallel: `fill(start, q, p, rows)` answers
/// one task's demands (those from index `start`) into its rows, pushing one point per
/// demand in order.
///
/// The demands must pair up and be finite, non-negative and within `limits`; the error
/// names the first offender as a serial scan (all of `q`, then all
/// of `p`, then the limits) would. They are checked inside the tasks, each chunk just
/// before it is answered: one pass over the inputs instead of two.
///
/// Panics if a task leaves rows unwritten (a bug in `fill`).
pub fn fill_parallel(
    q: &[f64],
    p: &[f64],
    limits: &Limits,
    fill: impl Fn(usize, &[f64], &[f64], &mut ColumnsMut<'_>) + Sync,
) -> Result<PointColumns> {
    require_same_len(("q", q.len()), ("p", p.len()))?;
    let n = q.len();
    let mut columns = PointColumns::with_capacity(n);
    let (complete, offenders) = columns
        .tasks(n)
        .into_par_iter()
        .zip(q.par_chunks(CHUNK).zip(p.par_chunks(CHUNK)).enumerate())
        .map(|(mut rows, (task, (q, p)))| {
            if clean(q, p, limits) {
                fill(task * CHUNK, q, p, &mut rows);
                (rows.filled == rows.len(), [NONE; 3])
            } else {
                // Placeholders keep the columns whole; the call fails below.
                for _ in 0..q.len() {
                    rows.push(&OperatingPoint::unserved(Status::Standby));
                }
                (true, first_offenders(task * CHUNK, q, p, limits))
            }
        })
        .reduce(
            || (true, [NONE; 3]),
            |a, b| (a.0 && b.0, earliest(a.1, b.1)),
        );
    assert!(complete, "batch: a task left rows unwritten");
    macro_rules! set_len {
        ($($field:ident),*) => {$(
            // SAFETY: the capacity is at least `n` (`with_capacity(n)`), and every one
            // of the first `n` elements is initialised: the tasks cover rows 0..n in
            // CHUNK-row pieces (the chunks of one `n`-row slice), each task writes its
            // rows in order through `push` (which writes every column of a row), and
            // each wrote all of its rows (`complete`, asserted above).
            unsafe { columns.$field.set_len(n) };
        )*};
    }
    set_len!(
        status,
        combination,
        speed,
        displacement_fraction,
        flow,
        eta_v,
        eta_m,
        eta_g,
        torque,
        power_in,
        power_electrical,
        power_out,
        extrapolated
    );
    offender_error(q, p, limits, offenders)?;
    Ok(columns)
}

/// The number of active units of each combination mask, in parallel.
pub fn unit_counts(masks: &[u32]) -> Vec<u8> {
    masks.par_iter().map(|m| m.count_ones() as u8).collect()
}

/// `f` over every (q, p) pair, in order, in parallel, the demands checked as
/// [`fill_parallel`] does.
pub fn map_parallel(
    q: &[f64],
    p: &[f64],
    limits: &Limits,
    f: impl Fn(f64, f64) -> OperatingPoint + Sync,
) -> Result<PointColumns> {
    fill_parallel(q, p, limits, |_, q, p, rows| {
        for k in 0..q.len() {
            rows.push(&f(q[k], p[k]));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_hold_each_point_in_order_across_tasks() {
        let n = 3 * CHUNK + 17;
        // Flows within the batch's magnitude limit (1e3 m³/s), each naming its row.
        let q: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let p = vec![2.0; n];
        let point = |q: f64, p: f64| OperatingPoint {
            status: Status::ALL[(q * 1e3).round() as usize % Status::ALL.len()],
            combination: (q * 1e3).round() as u32,
            speed: q,
            displacement_fraction: p,
            flow: q + 1.0,
            eta_v: 0.1,
            eta_m: 0.2,
            eta_g: 0.3,
            torque: q * p,
            power_in: -q,
            power_electrical: 2.0 * q,
            power_out: 7.0,
            extrapolated: q > 0.5,
        };
        let columns = map_parallel(&q, &p, &Limits::ANY, point).unwrap();
        assert_eq!(columns.len(), n);
        for k in [0, 1, CHUNK - 1, CHUNK, 2 * CHUNK + 5, n - 1] {
            assert_eq!(columns.get(k), point(q[k], p[k]));
        }
        assert!(map_parallel(&[], &[], &Limits::ANY, point)
            .unwrap()
            .is_empty());
    }

    /// The serial checks the batch must agree with, error for error.
    fn serial_check(q: &[f64], p: &[f64]) -> Result<()> {
        require_same_len(("q", q.len()), ("p", p.len()))?;
        crate::error::require_all_non_negative("q", q)?;
        crate::error::require_all_non_negative("p", p)?;
        let limits =
            |q: f64, p: f64| q <= crate::demand::MAX_FLOW && p <= crate::demand::MAX_PRESSURE;
        match q.iter().zip(p).position(|(&q, &p)| !limits(q, p)) {
            None => Ok(()),
            Some(i) => crate::demand::check_demand_limits(Some(i), q[i], p[i]),
        }
    }

    #[test]
    fn demand_checks_name_the_first_offender_as_a_serial_scan_would() {
        let n = 5 * CHUNK + 11;
        let ok = (vec![1e-4; n], vec![1e7; n]);
        let standby = |_, _| OperatingPoint::unserved(Status::Standby);
        assert!(map_parallel(&ok.0, &ok.1, &Limits::ANY, standby).is_ok());
        assert!(map_parallel(&[], &[], &Limits::ANY, standby).is_ok());
        let bads = [f64::NAN, -1.0, f64::INFINITY, 1e300];
        let mut cases = 0;
        for (qi, pi) in [
            (Some(3 * CHUNK + 2), Some(CHUNK)),
            (Some(CHUNK + 1), None),
            (None, Some(4 * CHUNK)),
            (Some(n - 1), Some(0)),
        ] {
            for &qv in &bads {
                for &pv in &bads {
                    let (mut q, mut p) = ok.clone();
                    if let Some(i) = qi {
                        // and a later offender, which must not be the one named
                        q[i] = qv;
                        if i + 1 < n {
                            q[i + 1] = qv;
                        }
                    }
                    if let Some(i) = pi {
                        p[i] = pv;
                    }
                    // The batch checks inside its tasks, to the serial scan's error.
                    assert_eq!(
                        map_parallel(&q, &p, &Limits::ANY, standby).map(|_| ()),
                        serial_check(&q, &p)
                    );
                    assert!(serial_check(&q, &p).is_err());
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 64);
        assert_eq!(
            map_parallel(&[1.0], &[1.0, 2.0], &Limits::ANY, standby).map(|_| ()),
            serial_check(&[1.0], &[1.0, 2.0])
        );
    }

    #[test]
    #[should_panic(expected = "left rows unwritten")]
    fn a_task_that_skips_rows_is_caught_before_the_columns_are_read() {
        let q = vec![1.0; CHUNK + 3];
        let _ = fill_parallel(&q, &q, &Limits::ANY, |_, q, _, rows| {
            for _ in 1..q.len() {
                rows.push(&OperatingPoint::unserved(Status::Standby));
            }
        });
    }
}
