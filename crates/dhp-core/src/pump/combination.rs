//! Per-combination loss tables on one shared grid.
//!
//! Bilinear interpolation is linear in the node values, so the summed leakage of a
//! combination's active units, and the summed loss torque of all units (active ones at
//! the load pressure, vented ones at the vent pressure), are themselves bilinear maps.
//! Building them once on the union of the units' axes (an exact refinement of each)
//! turns "evaluate N maps" into "evaluate one" for every demand.
//!
//! The tables of all combinations live in flat arrays (structure of arrays), so the
//! search reads them without chasing a pointer per combination.

use crate::error::{CoreError, Result};
use crate::grid::{Axis, Grid2, Located};
use crate::unit::FixedUnit;

/// Upper bound on stored table values: keeps N = 12 on differing grids from eating
/// the machine.
const MAX_TABLE_VALUES: usize = 100_000_000;

/// One combination of active units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Combination {
    /// Bit i set: unit i active.
    pub mask: u32,
    /// Σ D_i over active units, m³/rad.
    pub displacement: f64,
    /// 1 / displacement (0 for the vented state), so the search multiplies.
    pub inverse_displacement: f64,
    /// Its position in the table's flat arrays.
    pub slot: usize,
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
    /// Sorted by displacement, then by number of units, then by mask; `slot` = index.
    pub combinations: Vec<Combination>,
    /// All units vented (mask 0): the standby drag. Its slot follows the others.
    pub vented: Combination,
    /// Slot of each non-empty mask (index: the mask), so a mask finds its combination at once.
    slot_of: Vec<u32>,
    /// Per slot and cell of the shared grid: whether every unit's maps have data behind
    /// it (active units at the cell's pressure, vented ones at the cell's speed).
    covered: Vec<bool>,
    /// Cells per slot along speed and pressure.
    cells: (usize, usize),
    /// Whether any unit's maps come from data (ideal units never extrapolate).
    from_data: bool,
    /// Active-unit leakage, per slot a speed × pressure block (row-major).
    leakage: Vec<f64>,
    /// Loss torque of all units (active at the pressure, vented at the vent pressure).
    torque_loss: Vec<f64>,
    /// Per slot and pressure node, the least leakage over all speeds. Interpolation in
    /// pressure at a fixed speed is a convex combination of two pressure nodes, so
    /// per-node extremes over speed bound every evaluation.
    leakage_min: Vec<f64>,
    /// Per slot and pressure node, the greatest leakage over all speeds.
    leakage_max: Vec<f64>,
    /// Per slot and pressure node, the least loss torque over all speeds.
    torque_loss_min: Vec<f64>,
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
        let block = ns * np;
        if 2 * (count + 1) * block > MAX_TABLE_VALUES {
            return Err(CoreError::invalid(
                "units",
                format!(
                    "{n} units on a combined {ns}×{np} grid need {} table values; \
                     put the units' maps on common axes (e.g. dhp.maps.read with the same \
                     speed_nodes and pressure_nodes)",
                    2 * (count + 1) * block
                ),
            ));
        }
        // Per-unit tables on the shared grid (exact resampling).
        let resample = |g: &Grid2| -> Vec<f64> {
            let mut v = Vec::with_capacity(block);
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

        let mut combinations: Vec<Combination> = (1..=count as u32)
            .map(|mask| Combination {
                mask,
                displacement: (0..n)
                    .filter(|i| mask & (1 << i) != 0)
                    .map(|i| units[i].displacement())
                    .sum(),
                inverse_displacement: 0.0,
                slot: 0,
            })
            .collect();
        combinations.sort_by(|a, b| {
            a.displacement
                .total_cmp(&b.displacement)
                .then(a.units().cmp(&b.units()))
                .then(a.mask.cmp(&b.mask))
        });
        for (slot, c) in combinations.iter_mut().enumerate() {
            c.slot = slot;
            c.inverse_displacement = 1.0 / c.displacement;
        }
        let vented = Combination {
            mask: 0,
            displacement: 0.0,
            inverse_displacement: 0.0,
            slot: count,
        };

        let slots = count + 1;
        let mut slot_of = vec![u32::MAX; count + 1];
        for c in &combinations {
            slot_of[c.mask as usize] = c.slot as u32;
        }
        let mut table = CombinationTable {
            speed,
            pressure,
            combinations,
            vented,
            slot_of,
            covered: Vec::new(),
            cells: (ns.saturating_sub(1).max(1), np.saturating_sub(1).max(1)),
            from_data: units
                .iter()
                .any(|u| !u.leakage().is_constant() || !u.torque_loss().is_constant()),
            leakage: vec![0.0; slots * block],
            torque_loss: vec![0.0; slots * block],
            leakage_min: vec![0.0; slots * np],
            leakage_max: vec![0.0; slots * np],
            torque_loss_min: vec![0.0; slots * np],
        };
        let all: Vec<Combination> = table.combinations.iter().copied().chain([vented]).collect();
        for c in all {
            let leakage = &mut table.leakage[c.slot * block..(c.slot + 1) * block];
            let torque_loss = &mut table.torque_loss[c.slot * block..(c.slot + 1) * block];
            for i in 0..n {
                if c.mask & (1 << i) != 0 {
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
            for j in 0..np {
                let k = c.slot * np + j;
                let (mut lmin, mut lmax, mut tmin) = (f64::INFINITY, 0.0f64, f64::INFINITY);
                for s in 0..ns {
                    lmin = lmin.min(leakage[s * np + j]);
                    lmax = lmax.max(leakage[s * np + j]);
                    tmin = tmin.min(torque_loss[s * np + j]);
                }
                table.leakage_min[k] = lmin;
                table.leakage_max[k] = lmax;
                table.torque_loss_min[k] = tmin;
            }
        }
        table.covered = table.coverage(units, vent_pressure);
        Ok(table)
    }

    /// The `covered` flags (see the field).
    fn coverage(&self, units: &[FixedUnit], vent_pressure: f64) -> Vec<bool> {
        let (cx, cy) = self.cells;
        let centre = |axis: &Axis, i: usize| {
            let nodes = axis.nodes();
            if nodes.len() == 1 {
                nodes[0]
            } else {
                0.5 * (nodes[i] + nodes[i + 1])
            }
        };
        let active: Vec<Vec<bool>> = units
            .iter()
            .map(|u| {
                let mut ok = Vec::with_capacity(cx * cy);
                for i in 0..cx {
                    for j in 0..cy {
                        let (w, p) = (centre(&self.speed, i), centre(&self.pressure, j));
                        ok.push(!u.is_extrapolated(w, p));
                    }
                }
                ok
            })
            .collect();
        // A vented unit's drag is read at the vent pressure, usually below the lowest
        // pressure of a data sheet (10 bar for the catalog): the map's short linear
        // extension down to tank, which the loss model's form (viscous + Coulomb·Δp +
        // constant) makes reliable, is not counted as going beyond the data. The speed is.
        let vented: Vec<Vec<bool>> = units
            .iter()
            .map(|u| {
                let floor = u
                    .torque_loss()
                    .data_extent()
                    .map_or(vent_pressure, |e| e[1].0.max(vent_pressure));
                (0..cx)
                    .map(|i| {
                        !u.torque_loss()
                            .is_extrapolated(centre(&self.speed, i), floor)
                    })
                    .collect()
            })
            .collect();
        let all: Vec<Combination> = self
            .combinations
            .iter()
            .copied()
            .chain([self.vented])
            .collect();
        let mut covered = vec![true; all.len() * cx * cy];
        for c in all {
            let block = &mut covered[c.slot * cx * cy..(c.slot + 1) * cx * cy];
            for (u, (on, off)) in active.iter().zip(&vented).enumerate() {
                if c.mask & (1 << u) != 0 {
                    for (flag, &ok) in block.iter_mut().zip(on) {
                        *flag &= ok;
                    }
                } else {
                    for i in 0..cx {
                        for flag in &mut block[i * cy..(i + 1) * cy] {
                            *flag &= off[i];
                        }
                    }
                }
            }
        }
        covered
    }

    /// Whether combination `c` at the located speed and pressure relies on a map beyond
    /// its data.
    #[inline(always)]
    pub fn extrapolated(&self, c: &Combination, lx: Located, ly: Located) -> bool {
        if !self.from_data {
            return false;
        }
        let (cx, cy) = self.cells;
        let cell = lx.lower.min(cx - 1) * cy + ly.lower.min(cy - 1);
        lx.clamped || ly.clamped || !self.covered[c.slot * cx * cy + cell]
    }

    /// The leakage block of a combination (speed × pressure, row-major).
    #[inline(always)]
    pub fn leakage(&self, c: &Combination) -> &[f64] {
        let block = self.speed.len() * self.pressure.len();
        &self.leakage[c.slot * block..(c.slot + 1) * block]
    }

    /// The loss-torque block of a combination.
    #[inline(always)]
    pub fn torque_loss(&self, c: &Combination) -> &[f64] {
        let block = self.speed.len() * self.pressure.len();
        &self.torque_loss[c.slot * block..(c.slot + 1) * block]
    }

    /// Per pressure node bounds of a combination: (leakage min, leakage max, torque min).
    #[inline(always)]
    pub fn bounds(&self, c: &Combination) -> (&[f64], &[f64], &[f64]) {
        let np = self.pressure.len();
        let r = c.slot * np..(c.slot + 1) * np;
        (
            &self.leakage_min[r.clone()],
            &self.leakage_max[r.clone()],
            &self.torque_loss_min[r],
        )
    }

    /// The combination with mask `mask` (0: all vented).
    pub fn find(&self, mask: u32) -> Option<&Combination> {
        if mask == 0 {
            return Some(&self.vented);
        }
        let slot = *self.slot_of.get(mask as usize)?;
        self.combinations.get(slot as usize)
    }
}
