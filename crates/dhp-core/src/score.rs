//! The quasi-static scorer: the controller applied instant by instant along a cycle,
//! each decision held until the next control instant, at the pressure the load settles
//! to for the flow the pump then delivers. No valve dynamics, no stored energy: the
//! plant ([`crate::plant`]) adds those. It returns the plant's [`Summary`] type.

use crate::controller::{settle, ControlSettings, Controller, VariableController};
use crate::cycle::load::Load;
use crate::cycle::Cycle;
use crate::demand::check_cycle_flow;
use crate::drive::Drive;
use crate::duty::DutyAccumulator;
use crate::error::Result;
use crate::point::Status;
use crate::pump::{DigitalPump, VariableDisplacementPump};
use crate::summary::{Accumulator, Summary};

/// Scores the digital pump over `cycle` against `load`.
pub fn score_digital(
    pump: &DigitalPump,
    cycle: &Cycle,
    load: &Load,
    control: &ControlSettings,
) -> Result<Summary> {
    let mut controller = control.digital(pump)?;
    load.check(pump.limits(), cycle)?;
    check_cycle_flow(cycle.max_flow(), pump.max_flow())?;
    Ok(score_with(
        &mut controller,
        cycle,
        load,
        (control.control_period, pump.drive()),
    ))
}

/// Scores the variable-displacement pump over `cycle` against `load`.
pub fn score_variable(
    pump: &VariableDisplacementPump,
    cycle: &Cycle,
    load: &Load,
    control: &ControlSettings,
) -> Result<Summary> {
    control.validate()?;
    load.check(pump.limits(), cycle)?;
    check_cycle_flow(cycle.max_flow(), pump.max_flow())?;
    let mut controller = VariableController::new(pump);
    Ok(score_with(
        &mut controller,
        cycle,
        load,
        (control.control_period, pump.drive()),
    ))
}

/// Runs `controller` over the cycle's control instants. Instants of one constant demand
/// share a decision: the controller is deterministic and idempotent there (deciding
/// again with the decision in force returns it), so one decision per run of constant
/// demand is the decision of every instant in it.
pub(crate) fn score_with(
    controller: &mut impl Controller,
    cycle: &Cycle,
    load: &Load,
    (period, drive): (f64, Option<&Drive>),
) -> Summary {
    let mut acc = Accumulator::default();
    let mut duty = DutyAccumulator::new(drive);
    let mut previous: Option<u32> = None;
    for hold in cycle.holds(period) {
        let (t, q) = (hold.t, hold.q);
        let at = load.at(q, hold.pressure);
        controller.at_time(t);
        let (point, p) = settle(controller, &at, q);
        let dt = hold.until - t;
        let s = &mut acc.summary;
        s.duration += dt;
        s.energy_in += point.power_in * dt;
        s.energy_electrical += point.power_electrical * dt;
        s.energy_drive_loss += (point.power_electrical - point.power_in) * dt;
        s.energy_out += point.power_out * dt;
        s.energy_useful += at.useful_pressure(p) * q.min(point.flow.max(0.0)) * dt;
        let (work, metering, relief) = at.powers(p, point.flow);
        s.energy_load += work * dt;
        s.energy_metering += metering * dt;
        s.energy_relief += relief * dt;
        s.volume_demanded += q * dt;
        s.volume_shortfall += (q - point.flow).max(0.0) * dt;
        s.time_by_status[point.status as usize] += dt;
        if point.extrapolated {
            s.extrapolated_time += dt;
        }
        if previous.is_some_and(|m| m != point.combination) {
            s.commutations += 1;
        }
        previous = Some(point.combination);
        let eta = if point.status == Status::Standby {
            0.0
        } else {
            point.eta_g
        };
        acc.sample(dt, q, point.flow, (eta, eta));
        // The shaft's torque held over the hold (no dynamics: the motor gives it).
        let torque = if point.speed > 0.0 {
            point.power_in / point.speed
        } else {
            0.0
        };
        let limit = drive.map_or(0.0, |d| d.limit().at(point.speed));
        duty.add((t, hold.until), (torque, torque), (limit, limit));
    }
    let mut summary = acc.finish().with_duty(duty.finish());
    // No valves: the pump outlets are the system; in steady state it all goes to the load
    // (its actuators, its metering and its relief valve).
    summary.energy_pump_out = summary.energy_out;
    summary.energy_pump_loss = summary.energy_in - summary.energy_out;
    summary
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Interpolation;
    use crate::fixtures::gear_unit;
    use crate::pump::DigitalPumpConfig;
    use crate::unit::FixedUnit;

    const LPM: f64 = 1.0 / 60_000.0;

    #[test]
    fn an_ideal_pump_scores_one_where_it_serves_exactly() {
        let d = 4.0e-6 / (2.0 * std::f64::consts::PI);
        let pump = DigitalPump::new(
            vec![
                FixedUnit::ideal(d).unwrap(),
                FixedUnit::ideal(2.0 * d).unwrap(),
            ],
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let cycle = Cycle::new(
            vec![0.0, 10.0, 20.0],
            vec![6.0 * LPM, 12.0 * LPM, 12.0 * LPM],
            Interpolation::Step,
        )
        .unwrap();
        let load = Load::relief(10e6).unwrap();
        let s = score_digital(&pump, &cycle, &load, &ControlSettings::default()).unwrap();
        assert!((s.mean_eta_g - 1.0).abs() < 1e-12);
        assert!((s.useful_efficiency() - 1.0).abs() < 1e-12);
        assert!((s.duration - 20.0).abs() < 1e-12);
        assert_eq!(s.unserved_time(), 0.0);
        // Hand check: ∫p·q dt at the relief valve's steady pressures.
        let expected = 10.0 * 6.0 * LPM * load.steady_pressure(6.0 * LPM)
            + 10.0 * 12.0 * LPM * load.steady_pressure(12.0 * LPM);
        assert!((s.energy_in - expected).abs() < 1e-9 * expected);
        assert_eq!(s.energy_balance_error(), 0.0);
    }

    #[test]
    fn oversupply_below_the_range_pays_for_its_excess() {
        // 8 cm³/rev ideal: 4 L/min at 500 rpm, asked for 1 L/min.
        let d = 8.0e-6 / (2.0 * std::f64::consts::PI);
        let pump = DigitalPump::new(
            vec![FixedUnit::ideal(d).unwrap()],
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let cycle = Cycle::new(vec![0.0, 10.0], vec![LPM, LPM], Interpolation::Step).unwrap();
        let load = Load::relief(10e6).unwrap();
        let s = score_digital(&pump, &cycle, &load, &ControlSettings::default()).unwrap();
        assert!((s.unserved_time() - 10.0).abs() < 1e-12);
        assert!((s.time_by_status[Status::BelowMinimum as usize] - 10.0).abs() < 1e-12);
        // The excess raises the pressure: the relief valve passes 4 L/min.
        let p = load.steady_pressure(4.0 * LPM);
        assert!(
            (s.useful_efficiency() - 0.25).abs() < 1e-9,
            "{}",
            s.useful_efficiency()
        );
        assert!((s.energy_in - 10.0 * p * 4.0 * LPM).abs() < 1e-6 * s.energy_in);
        assert!(s.useful_efficiency() <= s.cycle_efficiency());
    }

    #[test]
    fn linear_and_step_cycles_agree_where_they_describe_the_same_demand() {
        let pump = DigitalPump::new(
            [4.0, 5.5, 8.0].map(gear_unit).to_vec(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let load = Load::relief(10e6).unwrap();
        let flows = vec![3.0 * LPM, 3.0 * LPM];
        let step = Cycle::new(vec![0.0, 5.0], flows.clone(), Interpolation::Step).unwrap();
        let line = Cycle::new(vec![0.0, 5.0], flows, Interpolation::Linear).unwrap();
        let opts = ControlSettings::default();
        let a = score_digital(&pump, &step, &load, &opts).unwrap();
        let b = score_digital(&pump, &line, &load, &opts).unwrap();
        assert_eq!(a, b);
        assert!(score_digital(
            &pump,
            &step,
            &load,
            &ControlSettings {
                control_period: 0.0,
                ..opts
            }
        )
        .is_err());
    }
}
