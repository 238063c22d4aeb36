//! Many demands at once, on all cores, answered as columns.
//!
//! Batches write one column per field (structure of arrays) straight from the worker
//! threads: the caller (Python, polars) wants columns, and transposing a vector of
//! points afterwards would cost as much memory traffic as the search itself.

use crate::error::{require_all_non_negative, require_same_len, Result};
use crate::search::{OperatingPoint, Status};
use rayon::prelude::*;

/// Points per parallel task: large enough to amortise scheduling, small enough to balance.
pub const CHUNK: usize = 4096;

/// Demands must pair up and be finite and non-negative; the error names the index.
pub fn check_demands(q: &[f64], p: &[f64]) -> Result<()> {
    require_same_len(("q", q.len()), ("p", p.len()))?;
    require_all_non_negative("q", q)?;
    require_all_non_negative("p", p)?;
    let limits = |q: f64, p: f64| q <= crate::search::MAX_FLOW && p <= crate::search::MAX_PRESSURE;
    match q.iter().zip(p).position(|(&q, &p)| !limits(q, p)) {
        None => Ok(()),
        Some(i) => crate::search::check_demand_limits(Some(i), q[i], p[i]),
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
    pub power_out: Vec<f64>,
}

/// One task's rows of every column.
pub struct ColumnsMut<'a> {
    status: &'a mut [u8],
    combination: &'a mut [u32],
    /// speed, displacement_fraction, flow, eta_v, eta_m, eta_g, torque, power_in, power_out
    values: [&'a mut [f64]; 9],
}

impl ColumnsMut<'_> {
    pub fn len(&self) -> usize {
        self.status.len()
    }
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// Writes `point` to row `k`.
    #[inline(always)]
    pub fn set(&mut self, k: usize, point: &OperatingPoint) {
        self.status[k] = point.status as u8;
        self.combination[k] = point.combination;
        let row = [
            point.speed,
            point.displacement_fraction,
            point.flow,
            point.eta_v,
            point.eta_m,
            point.eta_g,
            point.torque,
            point.power_in,
            point.power_out,
        ];
        for (column, value) in self.values.iter_mut().zip(row) {
            column[k] = value;
        }
    }
}

impl PointColumns {
    fn zeroed(n: usize) -> Self {
        PointColumns {
            status: vec![0; n],
            combination: vec![0; n],
            speed: vec![0.0; n],
            displacement_fraction: vec![0.0; n],
            flow: vec![0.0; n],
            eta_v: vec![0.0; n],
            eta_m: vec![0.0; n],
            eta_g: vec![0.0; n],
            torque: vec![0.0; n],
            power_in: vec![0.0; n],
            power_out: vec![0.0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.status.len()
    }
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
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
            power_out: self.power_out[k],
        }
    }

    /// The columns split into [`CHUNK`]-row tasks.
    fn tasks(&mut self) -> Vec<ColumnsMut<'_>> {
        let mut status = self.status.chunks_mut(CHUNK);
        let mut combination = self.combination.chunks_mut(CHUNK);
        let mut values = [
            self.speed.chunks_mut(CHUNK),
            self.displacement_fraction.chunks_mut(CHUNK),
            self.flow.chunks_mut(CHUNK),
            self.eta_v.chunks_mut(CHUNK),
            self.eta_m.chunks_mut(CHUNK),
            self.eta_g.chunks_mut(CHUNK),
            self.torque.chunks_mut(CHUNK),
            self.power_in.chunks_mut(CHUNK),
            self.power_out.chunks_mut(CHUNK),
        ];
        let mut out = Vec::new();
        while let (Some(status), Some(combination)) = (status.next(), combination.next()) {
            out.push(ColumnsMut {
                status,
                combination,
                values: std::array::from_fn(|i| values[i].next().expect("equal lengths")),
            });
        }
        out
    }
}

/// Fills the columns for every (q, p) pair in parallel: `fill(q, p, rows)` answers one
/// task's demands into its rows.
pub fn fill_parallel(
    q: &[f64],
    p: &[f64],
    fill: impl Fn(&[f64], &[f64], &mut ColumnsMut<'_>) + Sync,
) -> PointColumns {
    let mut columns = PointColumns::zeroed(q.len());
    columns
        .tasks()
        .into_par_iter()
        .zip(q.par_chunks(CHUNK).zip(p.par_chunks(CHUNK)))
        .for_each(|(mut rows, (q, p))| fill(q, p, &mut rows));
    columns
}

/// `f` over every (q, p) pair, in order, in parallel.
pub fn map_parallel(
    q: &[f64],
    p: &[f64],
    f: impl Fn(f64, f64) -> OperatingPoint + Sync,
) -> PointColumns {
    fill_parallel(q, p, |q, p, rows| {
        for k in 0..q.len() {
            rows.set(k, &f(q[k], p[k]));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_hold_each_point_in_order_across_tasks() {
        let n = 3 * CHUNK + 17;
        let q: Vec<f64> = (0..n).map(|k| k as f64).collect();
        let p = vec![2.0; n];
        let point = |q: f64, p: f64| OperatingPoint {
            status: Status::ALL[q as usize % 5],
            combination: q as u32,
            speed: q,
            displacement_fraction: p,
            flow: q + 1.0,
            eta_v: 0.1,
            eta_m: 0.2,
            eta_g: 0.3,
            torque: q * p,
            power_in: -q,
            power_out: 7.0,
        };
        let columns = map_parallel(&q, &p, point);
        assert_eq!(columns.len(), n);
        for k in [0, 1, CHUNK - 1, CHUNK, 2 * CHUNK + 5, n - 1] {
            assert_eq!(columns.get(k), point(q[k], p[k]));
        }
        assert!(map_parallel(&[], &[], point).is_empty());
    }
}
