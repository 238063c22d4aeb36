//! Design sweeps: score many digital-pump designs over a duty cycle, quasi-statically.
//!
//! A design is a list of unit displacements; each unit comes from a [`Family`] of
//! measured units. Each design is scored at each load by the one quasi-static scorer
//! ([`crate::score`]): the plant's controller applied at every control instant, so the
//! sweep's score and the design's simulation agree on what the pump does (including
//! demands it cannot serve exactly). To that the sweep adds what characterises a design
//! rather than a run: the flow range it covers and its flow resolution. With drives, each
//! design is scored on each of them (a motor size chosen with the units), the scorer
//! then minimising electrical power.

use crate::controller::ControlSettings;
use crate::cycle::load::Load;
use crate::cycle::Cycle;
use crate::drive::Drive;
use crate::error::{CoreError, Result};
use crate::family::Family;
use crate::pump::{DigitalPump, DigitalPumpConfig};
use crate::schedule::{schedule_load, NoSwitchingCost, ScheduleOptions};
use crate::score::score_digital;
use crate::summary::Summary;
use rayon::prelude::*;

/// How one design did at one load over the cycle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DesignScore {
    pub summary: Summary,
    /// Least and greatest deliverable flow at the load's nominal pressure, m³/s.
    pub flow_min: f64,
    pub flow_max: f64,
    /// Largest gap between the flows the combinations deliver at the lowest speed
    /// (from zero up to the greatest): the paper's figure 3a resolution, m³/s.
    pub flow_resolution: f64,
    /// The design's own optimum over the cycle ([`crate::schedule`]) at the sweep's
    /// penalty per commutation, when asked for: its shaft energy (J), commutations and
    /// cost (energy + penalty · commutations, J).
    pub optimum: Option<(f64, usize, f64)>,
}

/// Scores `pump` against `load` over `cycle`, with the design's flow figures.
pub fn score_design(
    pump: &DigitalPump,
    cycle: &Cycle,
    load: &Load,
    control: &ControlSettings,
    optimum_penalty: Option<f64>,
) -> Result<DesignScore> {
    let summary = score_digital(pump, cycle, load, control)?;
    let optimum = match optimum_penalty {
        None => None,
        Some(penalty) => {
            let settings = ScheduleOptions {
                commutation_penalty: penalty,
                prune: true,
            };
            let plan = schedule_load(
                pump,
                cycle,
                load,
                control.control_period,
                &settings,
                &NoSwitchingCost,
            )?;
            Some((plan.energy_in, plan.commutations, plan.cost))
        }
    };
    // The design's flow figures at the pressure it must reach (the relief setting, or
    // the cycle's highest pressure).
    let p = load.design_pressure(cycle);
    let (flow_min, flow_max) = pump.flow_range(p)?;
    let slow = pump.speed_span().0;
    let mut flows: Vec<f64> = pump
        .table()
        .combinations
        .iter()
        .map(|c| pump.evaluate_unchecked(c, slow, p).flow.max(0.0))
        .collect();
    flows.push(0.0);
    flows.sort_by(f64::total_cmp);
    let flow_resolution = flows.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    Ok(DesignScore {
        summary,
        flow_min,
        flow_max,
        flow_resolution,
        optimum,
    })
}

/// Scores every design (lists of displacements, m³/rad; units from `family`) on every
/// drive of `drives` (none: an ideal source) at every load, in parallel; with
/// `optimum_penalty` (J per commutation) also each design's own optimal schedule, so a
/// design's gap to its best possible switching shows. Result
/// `(k * drives + i) * loads.len() + j` is design k on drive i at load j (`drives` = 1
/// when none is given). A design that cannot be built (no units, too many, a
/// non-positive displacement) is an error naming it.
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    family: &Family,
    designs: &[Vec<f64>],
    drives: &[Drive],
    config: &DigitalPumpConfig,
    cycle: &Cycle,
    loads: &[Load],
    control: &ControlSettings,
    optimum_penalty: Option<f64>,
) -> Result<Vec<DesignScore>> {
    control.validate()?;
    if let Some(penalty) = optimum_penalty {
        crate::error::require_non_negative("optimum_penalty", penalty)?;
    }
    config.validate()?;
    let per_design: Vec<Result<Vec<DesignScore>>> = designs
        .par_iter()
        .enumerate()
        .map(|(k, design)| {
            let named = |e: CoreError| CoreError::invalid(format!("designs[{k}]"), e.to_string());
            let units = design
                .iter()
                .map(|&d| family.unit(d))
                .collect::<Result<Vec<_>>>()
                .map_err(named)?;
            let pump = DigitalPump::new(units, config.clone()).map_err(named)?;
            let on: Vec<Option<&Drive>> = if drives.is_empty() {
                vec![None]
            } else {
                drives.iter().map(Some).collect()
            };
            let mut scores = Vec::with_capacity(on.len() * loads.len());
            for drive in on {
                let driven = pump.clone().with_drive(drive.cloned());
                for load in loads {
                    scores.push(score_design(
                        &driven,
                        cycle,
                        load,
                        control,
                        optimum_penalty,
                    )?);
                }
            }
            Ok(scores)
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
    use crate::cycle::Interpolation;
    use crate::unit::FixedUnit;

    #[test]
    fn an_ideal_design_scores_one_and_names_its_resolution() {
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![0.0, 10.0, 20.0],
            vec![6.0 * lpm, 12.0 * lpm, 12.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let family = Family::new(vec![FixedUnit::ideal(1e-6).unwrap()]).unwrap();
        let d = 4.0e-6 / (2.0 * std::f64::consts::PI);
        let scores = sweep(
            &family,
            &[vec![d, 2.0 * d]],
            &[],
            &DigitalPumpConfig::default(),
            &cycle,
            &[Load::relief(10e6).unwrap()],
            &ControlSettings::default(),
            Some(0.0),
        )
        .unwrap();
        let s = &scores[0];
        // Ideal units: the greedy scorer is optimal already (no gap at zero penalty).
        let (energy, _, cost) = s.optimum.unwrap();
        assert!((energy - s.summary.energy_in).abs() < 1e-9 * energy);
        assert_eq!(energy, cost);
        assert!((s.summary.mean_eta_g - 1.0).abs() < 1e-12);
        assert!((s.summary.useful_efficiency() - 1.0).abs() < 1e-12);
        // Flows at 500 rpm: 0, 2, 4, 6 L/min -> resolution 2 L/min.
        assert!((s.flow_resolution - 2.0 * lpm).abs() < 1e-12);
        let bad = sweep(
            &family,
            &[vec![d], vec![]],
            &[],
            &DigitalPumpConfig::default(),
            &cycle,
            &[Load::relief(10e6).unwrap()],
            &ControlSettings::default(),
            None,
        )
        .unwrap_err();
        assert!(bad.to_string().contains("designs[1]"), "{bad}");
    }

    #[test]
    fn each_design_is_scored_on_each_drive() {
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![0.0, 10.0, 20.0],
            vec![6.0 * lpm, 18.0 * lpm, 18.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let family = Family::new(vec![crate::fixtures::gear_unit(8.0)]).unwrap();
        let cc = 1e-6 / (2.0 * std::f64::consts::PI);
        let base = crate::fixtures::induction_drive();
        let drives = [base.scaled(0.5, 0.7, 4.0 / 3.0).unwrap(), base];
        let loads = [Load::relief(10e6).unwrap(), Load::relief(20e6).unwrap()];
        let designs = [vec![4.0 * cc, 8.0 * cc], vec![5.5 * cc, 8.0 * cc]];
        let run = |drives: &[Drive]| {
            sweep(
                &family,
                &designs,
                drives,
                &DigitalPumpConfig::default(),
                &cycle,
                &loads,
                &ControlSettings::default(),
                None,
            )
            .unwrap()
        };
        let (wired, bare) = (run(&drives), run(&[]));
        assert_eq!((wired.len(), bare.len()), (8, 4));
        for k in 0..2 {
            for i in 0..2 {
                for j in 0..2 {
                    let s = &wired[(k * 2 + i) * 2 + j].summary;
                    let pump = DigitalPump::new(
                        designs[k]
                            .iter()
                            .map(|&d| family.unit(d).unwrap())
                            .collect(),
                        DigitalPumpConfig::default(),
                    )
                    .unwrap()
                    .with_drive(Some(drives[i].clone()));
                    let alone =
                        score_digital(&pump, &cycle, &loads[j], &ControlSettings::default());
                    assert_eq!(s, &alone.unwrap());
                    // The drive's losses add to the shaft energy, unless its torque
                    // limit made the pump deliver less (the half-size drive at 20 MPa).
                    let limited = s.time_by_status[crate::point::Status::TorqueLimited as usize];
                    if limited == 0.0 {
                        assert!(s.energy_electrical > bare[k * 2 + j].summary.energy_in);
                    } else {
                        assert!((i, j) == (0, 1), "limited at {i}, {j}");
                    }
                }
            }
        }
    }
}
