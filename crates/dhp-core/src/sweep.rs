//! Design sweeps: score many digital-pump designs over a duty cycle, quasi-statically.
//!
//! A design is a list of unit displacements; each unit's maps come from a family of
//! measured units (a catalog series) by [`family_unit`]: at a member's displacement, the
//! member's own maps; between two members, their loss maps blended linearly in
//! displacement; outside the family, the nearest member's losses scaled ∝ D (gear
//! pumps of one series differ mostly in gear width). Each design is scored at each load pressure
//! over the cycle's demand levels, each weighted by how long the cycle holds it, with
//! the system pressure the relief valve's static characteristic gives for that flow.
//! Demands the design cannot serve exactly get what the plant's controller would do:
//! the smallest combination at the lowest speed below range, everything at full speed
//! above it (and their excess or shortfall shows in the useful efficiency).

use crate::cycle::{Cycle, Interpolation};
use crate::error::{require_positive, CoreError, Result};
use crate::grid::Grid2;
use crate::plant::components::ReliefValve;
use crate::pump::{DigitalPump, DigitalPumpConfig};
use crate::search::Status;
use crate::unit::FixedUnit;
use rayon::prelude::*;

/// Demand levels of a cycle and how long each is held (s).
#[derive(Debug, Clone, PartialEq)]
pub struct DutySamples {
    pub flows: Vec<f64>,
    pub durations: Vec<f64>,
}

impl DutySamples {
    /// Step cycles give one sample per step; linear ones are sampled every `dt` seconds.
    pub fn from_cycle(cycle: &Cycle, dt: f64) -> Result<Self> {
        require_positive("dt", dt)?;
        let (t, q) = (cycle.times(), cycle.flows());
        let (mut flows, mut durations) = (Vec::new(), Vec::new());
        match cycle.interpolation() {
            Interpolation::Step => {
                for k in 0..t.len() - 1 {
                    flows.push(q[k]);
                    durations.push(t[k + 1] - t[k]);
                }
            }
            Interpolation::Linear => {
                let n = ((cycle.end() - cycle.start()) / dt).ceil().max(1.0) as usize;
                let h = (cycle.end() - cycle.start()) / n as f64;
                for k in 0..n {
                    flows.push(cycle.demand(cycle.start() + (k as f64 + 0.5) * h));
                    durations.push(h);
                }
            }
        }
        Ok(DutySamples { flows, durations })
    }
}

/// How one design did at one load over the cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DesignScore {
    /// Shaft energy, J.
    pub energy_in: f64,
    /// Hydraulic energy delivered (pressure × delivered flow), J.
    pub energy_out: f64,
    /// Hydraulic energy of the demand as far as it was met (pressure × min(demand, delivered)), J.
    pub energy_useful: f64,
    /// Time mean of η_g over the time with a demand.
    pub mean_eta_g: f64,
    /// Time the design could not serve the demand exactly, s.
    pub unserved_time: f64,
    /// Changes of the active combination from one demand level to the next.
    pub commutations: u32,
    /// Least and greatest deliverable flow at this load, m³/s.
    pub flow_min: f64,
    pub flow_max: f64,
    /// Largest gap between the flows the combinations deliver at the lowest speed
    /// (from zero up to the greatest): the paper's figure 3a resolution, m³/s.
    pub flow_resolution: f64,
}

/// Scores `pump` at cracking pressure `load` over `samples`.
pub fn score(pump: &DigitalPump, samples: &DutySamples, load: f64) -> DesignScore {
    let relief = ReliefValve::paper(load);
    let mut s = DesignScore::default();
    let (mut demanded_time, mut eta_time) = (0.0, 0.0);
    let mut previous: Option<u32> = None;
    for (&q, &dt) in samples.flows.iter().zip(&samples.durations) {
        let p = relief.static_pressure(q, 870.0);
        let point = pump.best_unchecked(q, p);
        let point = match point.status {
            Status::Feasible | Status::Standby => point,
            _ => {
                s.unserved_time += dt;
                fallback(pump, q, p)
            }
        };
        s.energy_in += point.power_in * dt;
        s.energy_out += point.power_out * dt;
        // Useful: the demand, as far as it was met (a short pump does not get credit).
        s.energy_useful += p * q.min(point.flow.max(0.0)) * dt;
        if q > 0.0 {
            demanded_time += dt;
            eta_time += point.eta_g * dt;
        }
        if previous.is_some_and(|m| m != point.combination) {
            s.commutations += 1;
        }
        previous = Some(point.combination);
    }
    s.mean_eta_g = if demanded_time > 0.0 {
        eta_time / demanded_time
    } else {
        0.0
    };
    let p = relief.cracking_pressure();
    let (least, most) = pump.flow_range(p).unwrap_or((0.0, 0.0));
    s.flow_min = least;
    s.flow_max = most;
    let slow = pump.config().speed_min;
    let mut flows: Vec<f64> = pump
        .table()
        .combinations
        .iter()
        .filter_map(|c| pump.evaluate(c.mask, slow, p).ok().map(|e| e.flow.max(0.0)))
        .collect();
    flows.push(0.0);
    flows.sort_by(f64::total_cmp);
    s.flow_resolution = flows.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    s
}

/// What the plant's controller does with a demand it cannot meet exactly.
fn fallback(pump: &DigitalPump, q: f64, p: f64) -> crate::search::OperatingPoint {
    let cfg = pump.config();
    let table = pump.table();
    let slow = table
        .combinations
        .iter()
        .filter_map(|c| pump.evaluate(c.mask, cfg.speed_min, p).ok())
        .find(|e| e.flow >= q);
    let mut point = slow.unwrap_or_else(|| {
        let all = (1u32 << pump.units().len()) - 1;
        pump.evaluate(all, cfg.speed_max, p)
            .expect("the full combination exists")
    });
    point.status = Status::Feasible;
    point
}

/// The base unit's maps scaled to `displacement` (losses ∝ displacement).
pub fn scaled_unit(base: &FixedUnit, displacement: f64) -> Result<FixedUnit> {
    blended_unit(
        base,
        base,
        0.0,
        displacement / base.displacement(),
        displacement,
    )
}

/// `(1 − w)·a + w·b` of two units' loss maps (same axes), times `scale`, at `displacement`.
fn blended_unit(
    a: &FixedUnit,
    b: &FixedUnit,
    w: f64,
    scale: f64,
    displacement: f64,
) -> Result<FixedUnit> {
    require_positive("displacement", displacement)?;
    let mix = |ga: &Grid2, gb: &Grid2| -> Result<Grid2> {
        if ga.x() != gb.x() || ga.y() != gb.y() {
            return Err(CoreError::invalid(
                "family",
                "the family's units must share their speed and pressure axes to be blended",
            ));
        }
        let values = ga
            .values()
            .iter()
            .zip(gb.values())
            .map(|(x, y)| scale * ((1.0 - w) * x + w * y))
            .collect();
        let covered = ga
            .covered()
            .iter()
            .zip(gb.covered())
            .map(|(x, y)| *x && *y)
            .collect();
        Grid2::new("family", ga.x().clone(), ga.y().clone(), values)?.with_coverage(covered)
    };
    FixedUnit::new(
        displacement,
        mix(a.leakage(), b.leakage())?,
        mix(a.torque_loss(), b.torque_loss())?,
    )
}

/// A unit of `displacement` from a family sorted by displacement (see the module docs).
pub fn family_unit(family: &[FixedUnit], displacement: f64) -> Result<FixedUnit> {
    require_positive("displacement", displacement)?;
    let (first, last) = match (family.first(), family.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => return Err(CoreError::invalid("family", "needs at least one unit")),
    };
    if displacement <= first.displacement() {
        return scaled_unit(first, displacement);
    }
    if displacement >= last.displacement() {
        return scaled_unit(last, displacement);
    }
    let k = family.partition_point(|u| u.displacement() <= displacement) - 1;
    let (a, b) = (&family[k], &family[k + 1]);
    let w = (displacement - a.displacement()) / (b.displacement() - a.displacement());
    blended_unit(a, b, w, 1.0, displacement)
}

/// Scores every design (lists of displacements, m³/rad; units from `family`) at every
/// load, in parallel.
/// Result `k * loads.len() + j` is design k at load j. A design that cannot be built
/// (no units, too many, a non-positive displacement) is an error naming it.
pub fn sweep(
    family: &[FixedUnit],
    designs: &[Vec<f64>],
    config: &DigitalPumpConfig,
    samples: &DutySamples,
    loads: &[f64],
) -> Result<Vec<DesignScore>> {
    for (j, &p) in loads.iter().enumerate() {
        require_positive(&format!("loads[{j}]"), p)?;
    }
    let mut family = family.to_vec();
    family.sort_by(|a, b| a.displacement().total_cmp(&b.displacement()));
    if let Some(w) = family
        .windows(2)
        .find(|w| w[0].displacement() == w[1].displacement())
    {
        return Err(CoreError::invalid(
            "family",
            format!("two units of displacement {}", w[0].displacement()),
        ));
    }
    let per_design: Vec<Result<Vec<DesignScore>>> = designs
        .par_iter()
        .enumerate()
        .map(|(k, design)| {
            let units = design
                .iter()
                .map(|&d| family_unit(&family, d))
                .collect::<Result<Vec<_>>>()
                .map_err(|e| CoreError::invalid(format!("designs[{k}]"), e.to_string()))?;
            let pump = DigitalPump::new(units, config.clone())
                .map_err(|e| CoreError::invalid(format!("designs[{k}]"), e.to_string()))?;
            Ok(loads.iter().map(|&p| score(&pump, samples, p)).collect())
        })
        .collect();
    let mut out = Vec::with_capacity(designs.len() * loads.len());
    for r in per_design {
        out.extend(r?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ideal_base() -> FixedUnit {
        FixedUnit::ideal(1e-6).unwrap()
    }

    #[test]
    fn an_ideal_design_scores_one_where_it_serves_exactly() {
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![0.0, 10.0, 20.0],
            vec![6.0 * lpm, 12.0 * lpm, 12.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let samples = DutySamples::from_cycle(&cycle, 0.1).unwrap();
        assert_eq!(samples.durations, vec![10.0, 10.0]);
        let d = 4.0e-6 / (2.0 * std::f64::consts::PI);
        let scores = sweep(
            &[ideal_base()],
            &[vec![d, 2.0 * d]],
            &DigitalPumpConfig::default(),
            &samples,
            &[10e6],
        )
        .unwrap();
        let s = scores[0];
        assert!((s.mean_eta_g - 1.0).abs() < 1e-12);
        assert!((s.energy_useful / s.energy_in - 1.0).abs() < 1e-12);
        assert_eq!(s.unserved_time, 0.0);
        // Flows at 500 rpm: 0, 2, 4, 6 L/min -> resolution 2 L/min.
        assert!((s.flow_resolution - 2.0 * lpm).abs() < 1e-12);
    }

    #[test]
    fn a_design_that_cannot_go_low_pays_for_its_excess() {
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![0.0, 10.0],
            vec![1.0 * lpm, 1.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let samples = DutySamples::from_cycle(&cycle, 0.1).unwrap();
        let d = 8.0e-6 / (2.0 * std::f64::consts::PI); // 4 L/min at 500 rpm
        let s = sweep(
            &[ideal_base()],
            &[vec![d]],
            &DigitalPumpConfig::default(),
            &samples,
            &[10e6],
        )
        .unwrap()[0];
        assert_eq!(s.unserved_time, 10.0);
        assert!(
            (s.energy_useful / s.energy_in - 0.25).abs() < 1e-9,
            "{}",
            s.energy_useful / s.energy_in
        );
        assert!(sweep(
            &[ideal_base()],
            &[vec![]],
            &DigitalPumpConfig::default(),
            &samples,
            &[10e6]
        )
        .is_err());
    }
}

#[cfg(test)]
mod family_tests {
    use super::*;
    use crate::grid::Axis;

    fn unit(d: f64, leak: f64) -> FixedUnit {
        let s = Axis::uniform("s", 0.0, 200.0, 3).unwrap();
        let p = Axis::uniform("p", 0.0, 2e7, 3).unwrap();
        let g = |v: f64| Grid2::new("g", s.clone(), p.clone(), vec![v; 9]).unwrap();
        FixedUnit::new(d, g(leak), g(1.0)).unwrap()
    }

    #[test]
    fn members_are_exact_and_between_them_maps_blend() {
        let family = [unit(1e-6, 10.0), unit(3e-6, 20.0)];
        assert_eq!(
            family_unit(&family, 1e-6).unwrap().leakage_flow(50.0, 1e6),
            10.0
        );
        assert_eq!(
            family_unit(&family, 3e-6).unwrap().leakage_flow(50.0, 1e6),
            20.0
        );
        assert!((family_unit(&family, 2e-6).unwrap().leakage_flow(50.0, 1e6) - 15.0).abs() < 1e-12);
        assert!((family_unit(&family, 6e-6).unwrap().leakage_flow(50.0, 1e6) - 40.0).abs() < 1e-12);
        assert!((family_unit(&family, 0.5e-6).unwrap().loss_torque(50.0, 1e6) - 0.5).abs() < 1e-12);
    }
}
