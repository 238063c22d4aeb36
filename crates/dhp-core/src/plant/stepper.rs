//! The control-instant loop both plants share, written once: the state and the
//! integrator carried between calls, the instants `t0 + k·period`, the output sampling,
//! and how an advance runs to a time — integrate to the next instant or event, handle
//! what happens there, repeat. A plant ([`super::DigitalPlant`],
//! [`super::VariablePlant`]) keeps only what differs: its circuit, its controller and
//! what its events do ([`Stepped`]).

use super::circuit::Measures;
use super::inputs::{reached, Inputs};
use super::integrator::{Integrator, Step, System};
use super::linear::LinearSolver;
use super::reading::Reading;
use super::recorder::{Probe, Recorder};
use crate::error::{CoreError, Result};

/// A circuit the stepper integrates: a system with the signals it shows.
pub(super) trait SteppedCircuit: System {
    /// What the plant is called in an integrator's error.
    const NAME: &'static str;
    /// The signals (powers, flows, stored energy) at state `y`, written into `m`.
    fn measure_into(&self, y: &[f64], m: &mut Measures);
    /// What the trace samples besides the measures at state `y`.
    fn probe(&self, y: &[f64]) -> Probe;
}

/// The state a plant carries between advances, and the loop's bookkeeping.
pub(super) struct Stepper<C, L: LinearSolver> {
    pub circuit: C,
    pub integrator: Integrator<L>,
    pub rec: Recorder,
    pub y: Vec<f64>,
    pub f: Vec<f64>,
    pub t: f64,
    t0: f64,
    period: f64,
    next_instant: usize,
    /// Instants from this index on are not decided (the end of a cycle).
    instants: usize,
    pub measures: Measures,
    next_measures: Measures,
    /// Events at `t` (a control instant, a plant's own) left for the next advance.
    events_due: bool,
}

impl<C: SteppedCircuit, L: LinearSolver> Stepper<C, L> {
    /// The loop at `t0` on state `y`, deciding every `period` s from `t0` on.
    pub fn new(
        circuit: C,
        integrator: Integrator<L>,
        rec: Recorder,
        y: Vec<f64>,
        t0: f64,
        period: f64,
    ) -> Self {
        let mut f = vec![0.0; y.len()];
        circuit.rhs(&y, &mut f);
        let mut measures = Measures::default();
        circuit.measure_into(&y, &mut measures);
        let next_measures = measures.clone();
        Stepper {
            circuit,
            integrator,
            rec,
            y,
            f,
            t: t0,
            t0,
            period,
            next_instant: 1,
            instants: usize::MAX,
            measures,
            next_measures,
            events_due: false,
        }
    }

    /// Records the start of the trace at the plant's state, for `demand` (m³/s).
    pub fn sample_start(&mut self, demand: f64) {
        let probe = self.circuit.probe(&self.y);
        self.rec.sample_start(&self.measures, probe, demand);
    }

    /// Decides at the first `n` control instants only (those before a cycle's end).
    pub fn limit_instants(&mut self, n: usize) {
        self.instants = n;
    }

    /// The next control instant, s (infinite past the last).
    pub fn next_control(&self) -> f64 {
        if self.next_instant < self.instants {
            self.t0 + self.next_instant as f64 * self.period
        } else {
            f64::INFINITY
        }
    }

    /// Whether the plant's time is a control instant not yet decided; if so, it is
    /// taken (the next instant becomes the one after).
    pub fn take_instant(&mut self) -> bool {
        let due = self.next_control() <= self.t + 1e-12;
        if due {
            self.next_instant += 1;
        }
        due
    }

    /// The signals at the plant's time.
    pub fn reading(&self) -> Reading {
        Reading::new(self.t, &self.measures, self.circuit.probe(&self.y))
    }

    /// The right-hand side and the measures again, after the circuit or the state
    /// changed at the plant's time (the next step's energies start from them).
    pub fn refresh(&mut self) {
        self.circuit.rhs(&self.y, &mut self.f);
        self.circuit.measure_into(&self.y, &mut self.measures);
    }

    /// Integrates to `target`, recording every step.
    fn integrate_to(&mut self, target: f64, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        let circuit = &self.circuit;
        let (rec, measures, next_measures) =
            (&mut self.rec, &mut self.measures, &mut self.next_measures);
        self.integrator
            .advance(
                circuit,
                &mut self.t,
                target,
                &mut self.y,
                &mut self.f,
                |step: &Step<'_>| {
                    circuit.measure_into(step.y1, next_measures);
                    rec.record_step(
                        step,
                        inputs,
                        (measures, next_measures),
                        |state, m| circuit.measure_into(state, m),
                        |state| circuit.probe(state),
                    );
                    std::mem::swap(measures, next_measures);
                },
            )
            .map_err(|e| CoreError::Simulation(format!("{}: {e}", C::NAME)))
    }
}

/// A plant the loop runs: its stepper, and what happens at its events.
pub(super) trait Stepped {
    type Circuit: SteppedCircuit;
    type Solver: LinearSolver;
    fn stepper(&self) -> &Stepper<Self::Circuit, Self::Solver>;
    fn stepper_mut(&mut self) -> &mut Stepper<Self::Circuit, Self::Solver>;
    /// The plant's next own event after its time (a valve's dead time), s.
    fn next_event(&self) -> f64 {
        f64::INFINITY
    }
    /// What happens at the plant's time: its own events, and the decision if the time
    /// is a control instant ([`Stepper::take_instant`]).
    fn on_events(&mut self, inputs: &(impl Inputs + ?Sized)) -> Result<()>;
}

/// Runs `plant` to `until` (s) with `inputs`, which the controller reads at the control
/// instants from the plant's time up to, not including, `until` (the events at `until`
/// are the next advance's, with its inputs).
pub(super) fn advance_to<P: Stepped>(
    plant: &mut P,
    until: f64,
    inputs: &(impl Inputs + ?Sized),
) -> Result<()> {
    if plant.stepper().events_due {
        plant.stepper_mut().events_due = false;
        plant.on_events(inputs)?;
    }
    while !reached(plant.stepper().t, until) {
        let target = plant
            .stepper()
            .next_control()
            .min(plant.next_event())
            .min(until);
        plant.stepper_mut().integrate_to(target, inputs)?;
        if !reached(plant.stepper().t, until) {
            plant.on_events(inputs)?;
        } else {
            plant.stepper_mut().events_due = true;
        }
    }
    Ok(())
}

/// Whether events at the plant's time were left by the last advance (and clears it).
pub(super) fn take_due<P: Stepped>(plant: &mut P) -> bool {
    std::mem::take(&mut plant.stepper_mut().events_due)
}
