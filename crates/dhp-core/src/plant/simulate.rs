//! The controller in the loop and the simulation driver.
//!
//! Every control period the controller reads the demand and the measured system
//! pressure, asks the operating-point engine for a combination and speed (or a
//! displacement setting), and commands them: the speed at once (or through a motor
//! lag), each on/off valve after its dead time (0.03 s to energise, 0.067 s to release).
//! The integrator lands on every control instant, dead-time expiry and output time it
//! needs, so inputs only ever change between steps.

use super::arrow::ArrowLu;
use super::circuit::{
    CircuitParams, DigitalCircuit, Measures, VariableCircuit, DIGITAL_OFFSET, UNIT_STATES,
};
use super::integrator::{Integrator, Settings, Step, System};
use super::linear::DenseLu;
use crate::cycle::Cycle;
use crate::error::{require_positive, CoreError, Result};
use crate::pump::{DigitalPump, VariableDisplacementPump};
use crate::search::Status;

/// What to simulate and how finely.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Controller period, s (default 0.01: a 100 Hz controller).
    pub control_period: f64,
    /// Output sampling period, s (default 0.01).
    pub output_period: f64,
    /// First-order motor time constant, s; `None`: the speed follows its command at once.
    pub motor_tau: Option<f64>,
    /// The digital controller keeps its combination unless another saves more than this
    /// share of shaft power (default 0.01): near-ties would otherwise make it hunt
    /// between combinations on every wobble of the measured pressure.
    pub switch_margin: f64,
    pub integrator: Settings,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            control_period: 0.01,
            output_period: 0.01,
            motor_tau: None,
            switch_margin: 0.01,
            integrator: Settings::default(),
        }
    }
}

/// Sampled signals, one entry per output time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub t: Vec<f64>,
    pub demand: Vec<f64>,
    pub flow: Vec<f64>,
    pub relief_flow: Vec<f64>,
    pub pressure: Vec<f64>,
    pub speed: Vec<f64>,
    /// Commanded active units (bit mask); 1 for the variable pump.
    pub active: Vec<u32>,
    pub displacement_fraction: Vec<f64>,
    pub eta_v: Vec<f64>,
    pub eta_m: Vec<f64>,
    pub eta_g: Vec<f64>,
    pub power_in: Vec<f64>,
    pub power_out: Vec<f64>,
    /// Per unit, its flow into the system.
    pub unit_flows: Vec<Vec<f64>>,
}

/// Energies over the run, J: shaft = pump losses + valve losses + relief + Δ stored.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Energies {
    pub shaft: f64,
    pub output: f64,
    pub pump_loss: f64,
    pub valve_loss: f64,
    pub relief: f64,
    pub stored_change: f64,
    /// ∫ p_s·q_demand dt: the useful hydraulic energy the cycle asked for.
    pub demanded: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimulationOutput {
    pub trace: Trace,
    pub energies: Energies,
    /// Controller decisions that changed the active combination.
    pub commutations: usize,
    pub steps: usize,
    pub rejected_steps: usize,
    pub newton_failures: usize,
    pub jacobians: usize,
}

fn check_options(opts: &SimulationOptions, cycle: &Cycle) -> Result<()> {
    require_positive("control_period", opts.control_period)?;
    require_positive("output_period", opts.output_period)?;
    crate::error::require_non_negative("switch_margin", opts.switch_margin)?;
    if let Some(tau) = opts.motor_tau {
        require_positive("motor_tau", tau)?;
    }
    let span = cycle.end() - cycle.start();
    if span / opts.output_period > 5e7 {
        return Err(CoreError::invalid(
            "output_period",
            format!(
                "{} s over a {span} s cycle is more than 5e7 samples",
                opts.output_period
            ),
        ));
    }
    Ok(())
}

/// Accumulates energies by the trapezoidal rule over accepted steps and samples outputs.
struct Recorder {
    next_output: f64,
    output_period: f64,
    t_end: f64,
    energies: Energies,
    trace: Trace,
    units: usize,
    /// Scratch for the interpolated state and its measures at output times.
    state: Vec<f64>,
    measures: Measures,
}

impl Recorder {
    fn new(t0: f64, output_period: f64, t_end: f64, units: usize) -> Self {
        Recorder {
            next_output: t0,
            output_period,
            t_end,
            energies: Energies::default(),
            trace: Trace {
                unit_flows: vec![Vec::new(); units],
                ..Default::default()
            },
            units,
            state: Vec::new(),
            measures: Measures::default(),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn sample(
        &mut self,
        t: f64,
        m: &Measures,
        pressure: f64,
        speed: f64,
        active: u32,
        eps: f64,
        demand: f64,
    ) {
        let tr = &mut self.trace;
        tr.t.push(t);
        tr.demand.push(demand);
        tr.flow.push(m.flow);
        tr.relief_flow.push(m.relief_flow);
        tr.pressure.push(pressure);
        tr.speed.push(speed);
        tr.active.push(active);
        tr.displacement_fraction.push(eps);
        let eta_g = if m.power_in > 0.0 && pressure > 0.0 {
            m.power_out / m.power_in
        } else {
            0.0
        };
        let eta_v = if m.theoretical_flow > 0.0 {
            m.flow / m.theoretical_flow
        } else {
            0.0
        };
        let eta_m = if eta_v > 0.0 { eta_g / eta_v } else { 0.0 };
        tr.eta_v.push(eta_v);
        tr.eta_m.push(eta_m);
        tr.eta_g.push(eta_g);
        tr.power_in.push(m.power_in);
        tr.power_out.push(m.power_out);
        for i in 0..self.units {
            tr.unit_flows[i].push(m.unit_flows[i]);
        }
    }

    /// One accepted step: its energies (trapezoidal, from the measures at both ends) and
    /// the samples at the output times it crosses, from the interpolated state.
    /// `probe` reads (pressure, speed, active mask, displacement fraction) off a state.
    fn record_step(
        &mut self,
        step: &Step<'_>,
        cycle: &Cycle,
        (start, end): (&Measures, &Measures),
        measure: impl Fn(&[f64], &mut Measures),
        probe: impl Fn(&[f64]) -> (f64, f64, u32, f64),
    ) {
        let demand = (cycle.demand(step.t0), cycle.demand(step.t1));
        self.integrate(
            step.t1 - step.t0,
            start,
            end,
            demand,
            (step.y0[0], step.y1[0]),
        );
        let mut state = std::mem::take(&mut self.state);
        let mut measures = std::mem::take(&mut self.measures);
        state.resize(step.y0.len(), 0.0);
        while self.next_output <= step.t1 + 1e-12 && self.next_output <= self.t_end + 1e-12 {
            let to = self.next_output;
            step.interpolate(to, &mut state);
            let (pressure, speed, active, eps) = probe(&state);
            measure(&state, &mut measures);
            self.sample(
                to,
                &measures,
                pressure,
                speed,
                active,
                eps,
                cycle.demand(to),
            );
            self.next_output = to + self.output_period;
        }
        (self.state, self.measures) = (state, measures);
    }

    fn integrate(
        &mut self,
        h: f64,
        m0: &Measures,
        m1: &Measures,
        demand: (f64, f64),
        pressure: (f64, f64),
    ) {
        let e = &mut self.energies;
        let trap = |a: f64, b: f64| 0.5 * (a + b) * h;
        e.shaft += trap(m0.power_in, m1.power_in);
        e.output += trap(m0.power_out, m1.power_out);
        e.pump_loss += trap(m0.pump_loss, m1.pump_loss);
        e.valve_loss += trap(m0.valve_loss, m1.valve_loss);
        e.relief += trap(m0.relief_power, m1.relief_power);
        e.demanded += trap(pressure.0 * demand.0, pressure.1 * demand.1);
    }
}

/// Simulates the digital pump over `cycle` in its test circuit, the relief valve
/// cracking at `load_pressure` (Pa).
pub fn simulate_digital(
    pump: &DigitalPump,
    cycle: &Cycle,
    load_pressure: f64,
    params: Option<CircuitParams>,
    opts: &SimulationOptions,
) -> Result<SimulationOutput> {
    require_positive("load_pressure", load_pressure)?;
    check_options(opts, cycle)?;
    let params = params.unwrap_or_else(|| CircuitParams::paper(load_pressure));
    let n = pump.units().len();
    let mut circuit = DigitalCircuit::new(pump.units().to_vec(), params, opts.motor_tau);
    let (t0, t_end) = (cycle.start(), cycle.end());
    let rho = circuit.params.fluid.density;

    // Start settled: the relief valve passing the first demand, the first decision in force.
    let q0 = cycle.demand(t0);
    let p0 = circuit.params.relief.static_pressure(q0, rho);
    let (mask, speed) = decide(pump, q0, p0, None, 0.0);
    let mut y = vec![0.0; circuit.dim()];
    y[0] = p0;
    y[1] = circuit.params.relief.static_opening(p0);
    y[3] = speed;
    circuit.speed_command = speed;
    circuit.active = mask;
    let check_drop = steady_check_drop(&circuit, mask, speed, p0);
    for i in 0..n {
        let b = DIGITAL_OFFSET + UNIT_STATES * i;
        if mask & (1 << i) == 0 {
            // Vented: the pressure at which the open on/off valve passes the unit's flow.
            let on_off = &circuit.params.on_off;
            let (mut lo, mut hi) = (0.0, 1e7);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if on_off.flow(0.0, mid, rho) < circuit.units[i].flow(speed, mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            y[b] = 0.5 * (lo + hi);
        }
        if mask & (1 << i) != 0 {
            y[b] = p0 + check_drop[i];
            y[b + 1] = 1.0;
            y[b + 3] = circuit.params.check.static_opening(check_drop[i]);
            circuit.spool_ref[i] = 1.0;
            circuit.spool_wn[i] = circuit.params.on_off.natural_frequency_on;
        }
    }

    let y_start = y.clone();
    let mut integrator =
        Integrator::<ArrowLu<DIGITAL_OFFSET, UNIT_STATES>>::new(opts.integrator.clone());
    let mut f = vec![0.0; y.len()];
    circuit.rhs(&y, &mut f);
    let mut rec = Recorder::new(t0, opts.output_period, t_end, n);
    let mut commutations = 0;
    // Pending spool moves: (time, unit, reference, natural frequency).
    let mut pending: Vec<(f64, usize, f64, f64)> = Vec::new();
    let mut next_control = t0 + opts.control_period;
    let mut t = t0;
    let mut measures = circuit.measures(&y);
    let mut next_measures = measures.clone();
    rec.sample(t, &measures, y[0], y[3], circuit.active, 1.0, q0);
    rec.next_output = t0 + opts.output_period;

    while t < t_end {
        let next_valve = pending.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let target = next_control.min(next_valve).min(t_end);
        let result = {
            let circuit_ref = &circuit;
            integrator.advance(
                circuit_ref,
                &mut t,
                target,
                &mut y,
                &mut f,
                |step: &Step<'_>| {
                    circuit_ref.measure_into(step.y1, &mut next_measures);
                    rec.record_step(
                        step,
                        cycle,
                        (&measures, &next_measures),
                        |state, m| circuit_ref.measure_into(state, m),
                        |state| (state[0], state[3], circuit_ref.active, 1.0),
                    );
                    std::mem::swap(&mut measures, &mut next_measures);
                },
            )
        };
        result.map_err(|e| CoreError::Simulation(format!("digital pump plant: {e}")))?;
        let mut changed = false;
        let mut nudged = false;
        // Valve dead times that expire now.
        pending.retain(|&(time, unit, reference, wn)| {
            if time <= t + 1e-12 {
                circuit.spool_ref[unit] = reference;
                circuit.spool_wn[unit] = wn;
                changed = true;
                false
            } else {
                true
            }
        });
        if next_control <= t + 1e-12 {
            let (mask, speed) = decide(
                pump,
                cycle.demand(t),
                y[0],
                Some(circuit.active),
                opts.switch_margin,
            );
            if mask != circuit.active {
                commutations += 1;
                let ov = &circuit.params.on_off;
                for i in 0..n {
                    let (was, now) = (circuit.active & (1 << i) != 0, mask & (1 << i) != 0);
                    if was != now {
                        pending.retain(|p| p.1 != i);
                        pending.push(if now {
                            (t + ov.delay_on, i, 1.0, ov.natural_frequency_on)
                        } else {
                            (t + ov.delay_off, i, 0.0, ov.natural_frequency_off)
                        });
                    }
                }
                circuit.active = mask;
            }
            if speed != circuit.speed_command {
                circuit.speed_command = speed;
                if opts.motor_tau.is_none() {
                    y[3] = speed;
                }
                nudged = true;
            }
            next_control += opts.control_period;
        }
        if changed {
            integrator.reset();
        }
        if changed || nudged {
            circuit.rhs(&y, &mut f);
            measures = circuit.measures(&y);
        }
    }
    let mut energies = rec.energies;
    let end = circuit.measures(&y);
    let start_stored = circuit.measures(&y_start).stored;
    energies.stored_change = end.stored - start_stored;
    Ok(SimulationOutput {
        trace: rec.trace,
        energies,
        commutations,
        steps: integrator.steps,
        rejected_steps: integrator.rejected,
        newton_failures: integrator.newton_failures,
        jacobians: integrator.jacobians,
    })
}

/// Per active unit, the check-valve pressure drop at which it passes the unit's flow in
/// steady state (bisection: the static flow rises with the drop).
fn steady_check_drop(circuit: &DigitalCircuit, mask: u32, omega: f64, p0: f64) -> Vec<f64> {
    let check = &circuit.params.check;
    (0..circuit.units.len())
        .map(|i| {
            if mask & (1 << i) == 0 {
                return 0.0;
            }
            let (mut lo, mut hi) = (check.cracking_pressure, check.cracking_pressure + 2e7);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                let passes = check.flow(check.static_opening(mid), mid);
                if passes < circuit.units[i].flow(omega, p0 + mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        })
        .collect()
}

/// The controller's decision for the digital pump: the engine's best point (kept on the
/// `current` combination unless the best saves more than `margin` of its power), or,
/// when the demand cannot be met exactly, the nearest thing the pump can do (the
/// smallest combination at the lowest speed below range, everything at full speed above).
fn decide(pump: &DigitalPump, q: f64, p: f64, current: Option<u32>, margin: f64) -> (u32, f64) {
    let (q, p) = (q.max(0.0), p.max(0.0));
    let point = pump.best_unchecked(q, p);
    match point.status {
        Status::Feasible => {
            if let Some(mask) =
                current.filter(|&m| m != point.combination && m != 0 && margin > 0.0)
            {
                let stay = pump
                    .candidates(q, p)
                    .ok()
                    .and_then(|c| c.into_iter().find(|c| c.combination == mask));
                if let Some(stay) = stay {
                    if point.power_in >= stay.power_in * (1.0 - margin) {
                        return (stay.combination, stay.speed);
                    }
                }
            }
            (point.combination, point.speed)
        }
        Status::Standby => (point.combination, point.speed),
        Status::AboveMaximum => ((1u32 << pump.units().len()) - 1, pump.config().speed_max),
        Status::BelowMinimum | Status::Unreachable => {
            let slow = pump.config().speed_min;
            let table = pump.table();
            let chosen = table
                .combinations
                .iter()
                .find(|c| {
                    pump.evaluate(c.mask, slow, p)
                        .map(|e| e.flow >= q)
                        .unwrap_or(false)
                })
                .or(table.combinations.last())
                .expect("at least one combination");
            (chosen.mask, slow)
        }
    }
}

/// Simulates the variable-displacement pump over `cycle` in its test circuit.
pub fn simulate_variable(
    pump: &VariableDisplacementPump,
    cycle: &Cycle,
    load_pressure: f64,
    params: Option<CircuitParams>,
    opts: &SimulationOptions,
) -> Result<SimulationOutput> {
    require_positive("load_pressure", load_pressure)?;
    require_positive("tau", pump.tau())?;
    check_options(opts, cycle)?;
    let params = params.unwrap_or_else(|| CircuitParams::paper(load_pressure));
    let rho = params.fluid.density;
    let (t0, t_end) = (cycle.start(), cycle.end());
    let q0 = cycle.demand(t0);
    let p0 = params.relief.static_pressure(q0, rho);
    let mut circuit = VariableCircuit {
        unit: pump.unit().clone(),
        speed: pump.speed(),
        tau: pump.tau(),
        fraction_ref: fraction_for(pump, q0, p0),
        params,
    };
    let mut y = vec![
        p0,
        circuit.params.relief.static_opening(p0),
        0.0,
        circuit.fraction_ref,
    ];
    let mut integrator = Integrator::<DenseLu>::new(opts.integrator.clone());
    let mut f = vec![0.0; y.len()];
    circuit.rhs(&y, &mut f);
    let mut rec = Recorder::new(t0, opts.output_period, t_end, 1);
    let mut t = t0;
    let mut measures = circuit.measures(&y);
    let stored0 = measures.stored;
    rec.sample(t, &measures, y[0], circuit.speed, 1, y[3], q0);
    rec.next_output = t0 + opts.output_period;
    let mut next_control = t0 + opts.control_period;
    while t < t_end {
        let target = next_control.min(t_end);
        let result = {
            let c = &circuit;
            integrator.advance(c, &mut t, target, &mut y, &mut f, |step: &Step<'_>| {
                let m1 = c.measures(step.y1);
                rec.record_step(
                    step,
                    cycle,
                    (&measures, &m1),
                    |state, m| *m = c.measures(state),
                    |state| (state[0], c.speed, 1, state[3]),
                );
                measures = m1;
            })
        };
        result.map_err(|e| CoreError::Simulation(format!("variable pump plant: {e}")))?;
        if next_control <= t + 1e-12 {
            let reference = fraction_for(pump, cycle.demand(t), y[0]);
            if reference != circuit.fraction_ref {
                // The swash plate lags its reference smoothly: the step size stands.
                circuit.fraction_ref = reference;
                circuit.rhs(&y, &mut f);
            }
            next_control += opts.control_period;
        }
    }
    let mut energies = rec.energies;
    energies.stored_change = circuit.measures(&y).stored - stored0;
    Ok(SimulationOutput {
        trace: rec.trace,
        energies,
        commutations: 0,
        steps: integrator.steps,
        rejected_steps: integrator.rejected,
        newton_failures: integrator.newton_failures,
        jacobians: integrator.jacobians,
    })
}

fn fraction_for(pump: &VariableDisplacementPump, q: f64, p: f64) -> f64 {
    let point = pump.best_unchecked(q.max(0.0), p.max(0.0));
    match point.status {
        Status::AboveMaximum => 1.0,
        _ => point.displacement_fraction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Interpolation;
    use crate::fixtures::gear_unit;
    use crate::pump::DigitalPumpConfig;

    #[test]
    fn energy_is_conserved_and_the_demand_is_tracked() {
        let pump = DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![0.0, 1.0, 2.5],
            vec![3.0 * lpm, 12.0 * lpm, 12.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let out =
            simulate_digital(&pump, &cycle, 10e6, None, &SimulationOptions::default()).unwrap();
        let e = &out.energies;
        let accounted = e.pump_loss + e.valve_loss + e.relief + e.stored_change;
        assert!(
            (e.shaft - accounted).abs() < 1e-3 * e.shaft,
            "{} vs {accounted}",
            e.shaft
        );
        assert!(out.commutations >= 1);
        let last = out.trace.flow.len() - 1;
        assert!((out.trace.flow[last] - 12.0 * lpm).abs() < 0.01 * 12.0 * lpm);
        // Samples every 10 ms from 0 to 2.5 s inclusive.
        assert_eq!(out.trace.t.len(), 251);
    }

    #[test]
    fn bad_options_are_errors() {
        let pump = DigitalPump::new(vec![gear_unit(4.0)], DigitalPumpConfig::default()).unwrap();
        let cycle = Cycle::new(vec![0.0, 1.0], vec![0.0, 0.0], Interpolation::Step).unwrap();
        let bad = SimulationOptions {
            control_period: 0.0,
            ..Default::default()
        };
        assert!(simulate_digital(&pump, &cycle, 10e6, None, &bad).is_err());
        assert!(
            simulate_digital(&pump, &cycle, -1.0, None, &SimulationOptions::default()).is_err()
        );
    }
}
