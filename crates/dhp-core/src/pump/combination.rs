//! Per-combination loss tables on one shared grid.
//!
//! Bilinear interpolation is linear in the node values, so the summed leakage of a
//! combination's active units, and the summed loss torque of all units (active ones at
//! the load pressure, vented ones at the vent pressure), are themselves bilinear maps.
//! Building them once on the union of the units' axes (an exact refinement of each)
//! turns "evaluate N maps" into "evaluate one" for every demand.

use crate::error::{CoreError, Result};
use crate::grid::{Axis, Grid2};
use crate::unit::FixedUnit;

/// Upper bound on stored table values (2 tables per combination): keeps N = 12 on
/// differing grids from eating the machine.
const MAX_TABLE_VALUES: usize = 100_000_000;

/// One combination of active units and its summed loss tables.
#[derive(Debug, Clone)]
pub struct Combination {
    /// Bit i set: unit i active.
    pub mask: u32,
    /// Σ D_i over active units, m³/rad.
    pub displacement: f64,
    /// Active-unit leakage at (speed node, pressure node), row-major speed × pressure.
    pub leakage: Vec<f64>,
    /// Loss torque of all units: active at the pressure, vented at the vent pressure.
    pub torque_loss: Vec<f64>,
    /// Largest leakage anywhere in the table (for pruning).
    pub leakage_max: f64,
    /// Smallest loss torque anywhere in the table (for pruning).
    pub torque_loss_min: f64,
}

impl Combination {
    pub fn units(&self) -> u32 {
        self.mask.count_ones()
    }
}

/// All non-empty combinations sorted by displacement, plus the all-vented state.
#[derive(Debug, Clone)]
pub struct CombinationTable {
    pub speed: Axis,
    pub pressure: Axis,
    /// Sorted by displacement, then by number of units, then by mask.
    pub combinations: Vec<Combination>,
    /// All units vented (mask 0): the standby drag.
    pub vented: Combination,
}

fn union_axis<'a>(axes: impl Iterator<Item = &'a Axis>) -> Axis {
    let mut out: Option<Axis> = None;
    for a in axes {
        out = Some(match out {
            None => a.clone(),
            Some(u) => u.union(a),
        });
    }
    out.expect("at least one unit")
}

impl CombinationTable {
    pub fn build(units: &[FixedUnit], vent_pressure: f64) -> Result<Self> {
        let n = units.len();
        let speed = union_axis(
            units
                .iter()
                .flat_map(|u| [u.leakage().x(), u.torque_loss().x()]),
        );
        let pressure = union_axis(
            units
                .iter()
                .flat_map(|u| [u.leakage().y(), u.torque_loss().y()]),
        );
        let (ns, np) = (speed.len(), pressure.len());
        let count = (1usize << n) - 1;
        if 2 * (count + 1) * ns * np > MAX_TABLE_VALUES {
            return Err(CoreError::invalid(
                "units",
                format!(
                    "{n} units on a combined {ns}×{np} grid need {} table values; \
                     put the units' maps on common axes (e.g. dhp.maps.read with the same \
                     speed_nodes and pressure_nodes)",
                    2 * (count + 1) * ns * np
                ),
            ));
        }
        // Per-unit tables on the shared grid (exact resampling).
        let resample = |g: &Grid2| -> Vec<f64> {
            let mut v = Vec::with_capacity(ns * np);
            for &s in speed.nodes() {
                for &p in pressure.nodes() {
                    v.push(g.eval(s, p));
                }
            }
            v
        };
        let leak: Vec<Vec<f64>> = units.iter().map(|u| resample(u.leakage())).collect();
        let torque: Vec<Vec<f64>> = units.iter().map(|u| resample(u.torque_loss())).collect();
        let drag: Vec<Vec<f64>> = units
            .iter()
            .map(|u| {
                speed
                    .nodes()
                    .iter()
                    .map(|&s| u.loss_torque(s, vent_pressure))
                    .collect()
            })
            .collect();

        let make = |mask: u32| -> Combination {
            let mut leakage = vec![0.0; ns * np];
            let mut torque_loss = vec![0.0; ns * np];
            let mut displacement = 0.0;
            for (i, unit) in units.iter().enumerate() {
                if mask & (1 << i) != 0 {
                    displacement += unit.displacement();
                    for (acc, v) in leakage.iter_mut().zip(&leak[i]) {
                        *acc += v;
                    }
                    for (acc, v) in torque_loss.iter_mut().zip(&torque[i]) {
                        *acc += v;
                    }
                } else {
                    for (s, &d) in drag[i].iter().enumerate() {
                        for acc in &mut torque_loss[s * np..(s + 1) * np] {
                            *acc += d;
                        }
                    }
                }
            }
            let leakage_max = leakage.iter().copied().fold(0.0, f64::max);
            let torque_loss_min = torque_loss.iter().copied().fold(f64::INFINITY, f64::min);
            Combination {
                mask,
                displacement,
                leakage,
                torque_loss,
                leakage_max,
                torque_loss_min,
            }
        };
        let mut combinations: Vec<Combination> = (1..=count as u32).map(make).collect();
        combinations.sort_by(|a, b| {
            a.displacement
                .total_cmp(&b.displacement)
                .then(a.units().cmp(&b.units()))
                .then(a.mask.cmp(&b.mask))
        });
        Ok(CombinationTable {
            speed,
            pressure,
            combinations,
            vented: make(0),
        })
    }
}
