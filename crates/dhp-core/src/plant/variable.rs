//! Simulating the variable-displacement pump in its test circuit: at every control
//! instant `start + k·period` the controller sets the displacement reference for the
//! demand at the measured pressure; the swash plate follows with its lag (Eq. 10).
//!
//! [`VariablePlant`] is the plant one can step ([`VariablePlant::advance_to`]);
//! [`simulate_variable`] is one advance over a whole cycle.

use super::circuit::{circuit_for, CircuitParams, Measures, ReliefSetting};
use super::inputs::{reached, Inputs};
use super::integrator::{Integrator, Step, System};
use super::linear::DenseLu;
use super::options::SimulationOptions;
use super::reading::Reading;
use super::recorder::{Probe, Recorder, SimulationOutput};
use super::variable_circuit::VariableCircuit;
use crate::controller::{settle, Controller, Decision, VariableController};
use crate::cycle::Cycle;
use crate::demand::check_cycle_flow;
use crate::error::{require_positive, CoreError, Result};
use crate::load::Load;
use crate::pump::VariableDisplacementPump;

/// Simulates the variable-displacement pump over `cycle` in its test circuit.
pub fn simulate_variable(
    pump: &VariableDisplacementPump,
    cycle: &Cycle,
    load: &Load,
    params: Option<CircuitParams>,
    opts: &SimulationOptions,
) -> Result<SimulationOutput> {
    load.check(pump.limits(), cycle)?;
    check_cycle_flow(cycle.max_flow(), pump.max_flow())?;
    require_positive("tau", pump.tau())?;
    opts.validate_for(cycle)?;
    let mut plant =
        VariablePlant::new(pump, load, params, opts, cycle.start(), cycle.end(), cycle)?;
    plant.limit_instants(cycle.instant_count(opts.control.control_period));
    plant.advance_to(cycle.end(), cycle)?;
    Ok(plant.finish())
}

/// The variable-displacement pump in its test circuit, stepped (see
/// [`super::DigitalPlant`], whose control instants and inputs it shares).
pub struct VariablePlant<'a> {
    pump: &'a VariableDisplacementPump,
    load: Load,
    circuit: VariableCircuit,
    controller: VariableController<'a>,
    integrator: Integrator<DenseLu>,
    rec: Recorder,
    y: Vec<f64>,
    f: Vec<f64>,
    t: f64,
    t0: f64,
    period: f64,
    next_instant: usize,
    instants: usize,
    measures: Measures,
    stored0: f64,
    events_due: bool,
    relief: ReliefSetting,
}

impl<'a> VariablePlant<'a> {
    /// The plant settled at `t0` (see [`super::DigitalPlant::new`]).
    pub fn new(
        pump: &'a VariableDisplacementPump,
        load: &Load,
        params: Option<CircuitParams>,
        opts: &SimulationOptions,
        t0: f64,
        trace_until: f64,
        inputs: &(impl Inputs + ?Sized),
    ) -> Result<Self> {
        require_positive("tau", pump.tau())?;
        opts.validate()?;
        let (mut params, mut load) = circuit_for(load, params)?;
        let mut relief = ReliefSetting::default();
        relief.apply(inputs, pump.limits(), &mut params, &mut load)?;
        let mut controller = VariableController::new(pump);
        let q0 = inputs.demand(t0);
        let at = load.at(q0, inputs.pressure(t0));
        let (first, p0) = settle(&mut controller, &at, q0);
        let first = Decision { point: first };
        let circuit = VariableCircuit {
            unit: pump.unit().clone(),
            speed: pump.speed(),
            tau: pump.tau(),
            fraction_ref: first.point.displacement_fraction,
            params,
            metering: at.metering(),
            drive: pump.drive().cloned(),
        };
        let y = vec![
            p0,
            circuit.params.relief.static_opening(p0),
            0.0,
            circuit.fraction_ref,
        ];
        let integrator = Integrator::<DenseLu>::new(opts.integrator.clone());
        let mut f = vec![0.0; y.len()];
        circuit.rhs(&y, &mut f);
        let mut rec = Recorder::new(
            t0,
            opts.output_period,
            trace_until,
            1,
            (first.status(), first.point.extrapolated),
        );
        let measures = circuit.measures(&y);
        let stored0 = measures.stored;
        rec.sample_start(&measures, (y[0], circuit.speed, 1, y[3]), q0);
        Ok(VariablePlant {
            pump,
            load,
            circuit,
            controller,
            integrator,
            rec,
            y,
            f,
            t: t0,
            t0,
            period: opts.control.control_period,
            next_instant: 1,
            instants: usize::MAX,
            measures,
            stored0,
            events_due: false,
            relief,
        })
    }

    /// Decides at the first `n` control instants only (those before a cycle's end).
    pub fn limit_instants(&mut self, n: usize) {
        self.instants = n;
    }

    /// The plant's time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The signals at the plant's time.
    pub fn reading(&self) -> Reading {
        Reading::new(self.t, &self.measures, self.probe())
    }

    fn probe(&self) -> Probe {
        (self.y[0], self.circuit.speed, 1, self.y[3])
    }

    fn next_control(&self) -> f64 {
        if self.next_instant < self.instants {
            self.t0 + self.next_instant as f64 * self.period
        } else {
            f64::INFINITY
        }
    }

    /// Runs the plant to `until` (s) with `inputs` (see [`super::DigitalPlant::advance_to`]).
    pub fn advance_to(&mut self, until: f64, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        if self.events_due {
            self.events_due = false;
            self.decide(inputs)?;
        }
        while !reached(self.t, until) {
            let target = self.next_control().min(until);
            self.integrate_to(target, inputs)?;
            if !reached(self.t, until) {
                self.decide(inputs)?;
            } else {
                self.events_due = true;
            }
        }
        Ok(())
    }

    fn integrate_to(&mut self, target: f64, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        let c = &self.circuit;
        let (rec, measures) = (&mut self.rec, &mut self.measures);
        self.integrator
            .advance(
                c,
                &mut self.t,
                target,
                &mut self.y,
                &mut self.f,
                |step: &Step<'_>| {
                    let m1 = c.measures(step.y1);
                    rec.record_step(
                        step,
                        inputs,
                        (measures, &m1),
                        |state, m| *m = c.measures(state),
                        |state| (state[0], c.speed, 1, state[3]),
                    );
                    *measures = m1;
                },
            )
            .map_err(|e| CoreError::Simulation(format!("variable pump plant: {e}")))
    }

    /// The decision at the plant's time if it is a control instant.
    fn decide(&mut self, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        let t = self.t;
        if self.next_control() > t + 1e-12 {
            return Ok(());
        }
        self.next_instant += 1;
        let moved = self.relief.apply(
            inputs,
            self.pump.limits(),
            &mut self.circuit.params,
            &mut self.load,
        )?;
        let demand = inputs.demand(t);
        let metering = self.load.at(demand, inputs.pressure(t)).metering();
        let decision = self.controller.decide(demand, self.y[0]);
        self.rec
            .decided(t, (decision.status(), decision.point.extrapolated), false);
        let reference = decision.point.displacement_fraction;
        let circuit = &mut self.circuit;
        if moved || reference != circuit.fraction_ref || metering != circuit.metering {
            // The swash plate lags its reference smoothly: the step size stands.
            circuit.fraction_ref = reference;
            circuit.metering = metering;
            circuit.rhs(&self.y, &mut self.f);
            // The orifice changed here: the next step's energies start from the
            // powers after the change, not before.
            self.measures = circuit.measures(&self.y);
        }
        Ok(())
    }

    /// The run's output: trace, energies and summary (no decision at the end).
    pub fn finish(self) -> SimulationOutput {
        let stored_change = self.circuit.measures(&self.y).stored - self.stored0;
        let i = &self.integrator;
        self.rec.finish(
            self.t,
            (stored_change, 0.0),
            (i.steps, i.rejected, i.newton_failures, i.jacobians),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Interpolation;
    use crate::plant::Held;
    use crate::unit::VariableUnit;

    #[test]
    fn stepping_on_the_control_instants_is_the_whole_run() {
        let pump =
            VariableDisplacementPump::new(VariableUnit::ideal(4.45e-6).unwrap(), 109.95, 0.14)
                .unwrap();
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![0.0, 0.5, 1.0, 1.5],
            vec![5.0 * lpm, 30.0 * lpm, 2.0 * lpm, 2.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let load = Load::relief(20e6).unwrap();
        let opts = SimulationOptions::default();
        let whole = simulate_variable(&pump, &cycle, &load, None, &opts).unwrap();
        let held = |t: f64| Held {
            demand: cycle.demand(t),
            ..Held::default()
        };
        let mut plant =
            VariablePlant::new(&pump, &load, None, &opts, 0.0, 0.0, &held(0.0)).unwrap();
        let tr = &whole.trace;
        for k in 1..tr.t.len() {
            plant.advance_to(tr.t[k], &held(tr.t[k - 1])).unwrap();
            let r = plant.reading();
            assert_eq!(r.pressure, tr.pressure[k], "at {} s", tr.t[k]);
            assert_eq!(r.flow, tr.flow[k]);
            assert_eq!(r.displacement_fraction, tr.displacement_fraction[k]);
            assert_eq!(r.eta_g, tr.eta_g[k]);
        }
    }
}
