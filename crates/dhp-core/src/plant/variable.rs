//! Simulating the variable-displacement pump in its test circuit: at every control
//! instant `start + k·period` the controller sets the displacement reference for the
//! demand at the measured pressure; the swash plate follows with its lag (Eq. 10).
//!
//! [`VariablePlant`] is the plant one can step ([`VariablePlant::advance_to`]);
//! [`simulate_variable`] is one advance over a whole cycle.

use super::circuit::{circuit_for, CircuitParams, Measures, ReliefSetting};
use super::inputs::Inputs;
use super::integrator::Integrator;
use super::linear::DenseLu;
use super::margin::MarginLoop;
use super::options::SimulationOptions;
use super::reading::Reading;
use super::recorder::{Probe, Recorder, SimulationOutput};
use super::stepper::{advance_to, Stepped, SteppedCircuit, Stepper};
use super::variable_circuit::VariableCircuit;
use crate::controller::{settle, Controller, Decision, VariableController};
use crate::cycle::load::Load;
use crate::cycle::Cycle;
use crate::demand::check_cycle_flow;
use crate::error::{require_positive, Result};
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
    controller: VariableController<'a>,
    stepper: Stepper<VariableCircuit, DenseLu>,
    stored0: f64,
    relief: ReliefSetting,
    /// The load-sensing margin loop (None: the demand is the flow command).
    margin_loop: Option<MarginLoop>,
}

impl SteppedCircuit for VariableCircuit {
    const NAME: &'static str = "variable pump plant";
    fn measure_into(&self, y: &[f64], m: &mut Measures) {
        *m = self.measures(y);
    }
    fn probe(&self, y: &[f64]) -> Probe {
        (y[0], self.speed, 1, y[3])
    }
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
        let rec = Recorder::new(
            t0,
            opts.output_period,
            trace_until,
            1,
            (first.status(), first.point.extrapolated),
        )
        .with_duty_of(pump.drive());
        let period = opts.control.control_period;
        let mut stepper = Stepper::new(circuit, integrator, rec, y, t0, period);
        stepper.sample_start(q0);
        let stored0 = stepper.measures.stored;
        Ok(VariablePlant {
            pump,
            load,
            controller,
            stepper,
            stored0,
            relief,
            margin_loop: MarginLoop::new(opts.control.margin_bandwidth),
        })
    }

    /// Decides at the first `n` control instants only (those before a cycle's end).
    pub fn limit_instants(&mut self, n: usize) {
        self.stepper.limit_instants(n);
    }

    /// The plant's time, s.
    pub fn time(&self) -> f64 {
        self.stepper.t
    }

    /// The signals at the plant's time.
    pub fn reading(&self) -> Reading {
        self.stepper.reading()
    }

    /// Runs the plant to `until` (s) with `inputs` (see [`super::DigitalPlant::advance_to`]).
    pub fn advance_to(&mut self, until: f64, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        advance_to(self, until, inputs)
    }

    /// The run's output: trace, energies and summary (no decision at the end).
    pub fn finish(self) -> SimulationOutput {
        let s = self.stepper;
        let stored_change = s.circuit.measures(&s.y).stored - self.stored0;
        let i = &s.integrator;
        s.rec.finish(
            s.t,
            (stored_change, 0.0),
            (i.steps, i.rejected, i.newton_failures, i.jacobians),
        )
    }
}

impl Stepped for VariablePlant<'_> {
    type Circuit = VariableCircuit;
    type Solver = DenseLu;
    fn stepper(&self) -> &Stepper<VariableCircuit, DenseLu> {
        &self.stepper
    }
    fn stepper_mut(&mut self) -> &mut Stepper<VariableCircuit, DenseLu> {
        &mut self.stepper
    }

    /// The decision at the plant's time if it is a control instant.
    fn on_events(&mut self, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        let s = &mut self.stepper;
        let t = s.t;
        if !s.take_instant() {
            return Ok(());
        }
        let moved = self.relief.apply(
            inputs,
            self.pump.limits(),
            &mut s.circuit.params,
            &mut self.load,
        )?;
        let demand = inputs.demand(t);
        let metering = self.load.at(demand, inputs.pressure(t)).metering();
        let demand = match &mut self.margin_loop {
            Some(lp) => lp.command(
                t,
                (demand, inputs.pressure(t)),
                &metering,
                s.y[0],
                &s.circuit.params,
            ),
            None => demand,
        };
        let decision = self.controller.decide(demand, s.y[0]);
        s.rec
            .decided(t, (decision.status(), decision.point.extrapolated), false);
        let reference = decision.point.displacement_fraction;
        let circuit = &mut s.circuit;
        if moved || reference != circuit.fraction_ref || metering != circuit.metering {
            // The swash plate lags its reference smoothly: the step size stands.
            circuit.fraction_ref = reference;
            circuit.metering = metering;
            // The orifice changed here: the next step's energies start from the
            // powers after the change, not before.
            s.refresh();
        }
        Ok(())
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
