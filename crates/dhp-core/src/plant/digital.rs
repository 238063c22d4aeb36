//! Simulating the digital pump in its test circuit: a settled start, then the controller
//! in the loop. At every control instant `start + k·period` the controller reads the
//! demand and the measured system pressure and commands a combination and a speed: the
//! speed at once (or through a motor lag), each on/off valve after its dead time
//! (0.03 s to energise, 0.067 s to release). The integrator lands on every control
//! instant and dead-time expiry, so inputs only ever change between steps.
//!
//! [`DigitalPlant`] is the plant one can step: [`DigitalPlant::advance_to`] runs it to a
//! time with inputs held there; [`simulate_digital`] is one advance over a whole cycle.

use super::arrow::ArrowLu;
use super::circuit::{circuit_for, CircuitParams, Measures, ReliefSetting};
use super::digital_circuit::{DigitalCircuit, DIGITAL_OFFSET, SPEED_LOOP, SPEED_REF, UNIT_STATES};
use super::inputs::Inputs;
use super::integrator::{Integrator, System};
use super::margin::MarginLoop;
use super::options::SimulationOptions;
use super::reading::Reading;
use super::recorder::{Probe, Recorder, SimulationOutput};
use super::shaft::Shaft;
use super::stepper::{advance_to, take_due, Stepped, SteppedCircuit, Stepper};
use crate::controller::{settle, Commutation, Controller, Decision, DigitalController};
use crate::cycle::load::Load;
use crate::cycle::Cycle;
use crate::demand::check_cycle_flow;
use crate::error::{CoreError, Result};
use crate::pump::DigitalPump;

/// A spool move waiting for its valve's dead time: (time, unit, reference, ω_n).
type Pending = (f64, usize, f64, f64);

/// When a coordinated commutation expects a unit to start or stop delivering: (time,
/// unit, delivering from then on).
type Effective = (f64, usize, bool);

/// The share of the drive's torque a coordinated speed ramp leaves to the speed loop.
const RAMP_HEADROOM: f64 = 0.2;
/// A coordinated speed ramp lasts at least this many time constants of the speed loop.
const RAMP_LOOP_TIMES: f64 = 1.5;

/// Simulates the digital pump over `cycle` in its test circuit against `load`; `params`
/// give another circuit than the paper's (its relief valve set to the load's pressure).
pub fn simulate_digital(
    pump: &DigitalPump,
    cycle: &Cycle,
    load: &Load,
    params: Option<CircuitParams>,
    opts: &SimulationOptions,
) -> Result<SimulationOutput> {
    load.check(pump.limits(), cycle)?;
    check_cycle_flow(cycle.max_flow(), pump.max_flow())?;
    opts.validate_for(cycle)?;
    let mut plant = DigitalPlant::new(pump, load, params, opts, cycle.start(), cycle.end(), cycle)?;
    plant.limit_instants(cycle.instant_count(opts.control.control_period));
    plant.advance_to(cycle.end(), cycle)?;
    Ok(plant.finish(cycle))
}

/// The digital pump in its test circuit, stepped: circuit, controller, integrator, the
/// valve moves waiting for their dead times, the state and the recorder.
///
/// Control instants stay at `t0 + k·period` whatever the advances are; at each the
/// controller reads the inputs of the advance that covers it (an instant at the end of
/// an advance belongs to the next one, whose inputs hold from there).
pub struct DigitalPlant<'a> {
    pump: &'a DigitalPump,
    load: Load,
    controller: DigitalController<'a>,
    stepper: Stepper<DigitalCircuit, ArrowLu<DIGITAL_OFFSET, UNIT_STATES>>,
    pending: Vec<Pending>,
    y_start: Vec<f64>,
    relief: ReliefSetting,
    commutation: Commutation,
    /// Coordinated commutations: the units' expected changes of delivery, the units
    /// that deliver by that plan, and the end of the speed reference's ramp (s).
    effective: Vec<Effective>,
    delivering: u32,
    ramp_end: f64,
    /// The load-sensing margin loop (None: the demand is the flow command) and the
    /// flow commanded at the last instant.
    margin_loop: Option<MarginLoop>,
    command: f64,
    ideal_speed: bool,
    /// Whether resting vented units are held out of the integration (off only to test
    /// that holding them changes nothing).
    hold_resting: bool,
}

impl SteppedCircuit for DigitalCircuit {
    const NAME: &'static str = "digital pump plant";
    fn measure_into(&self, y: &[f64], m: &mut Measures) {
        DigitalCircuit::measure_into(self, y, m);
    }
    fn probe(&self, y: &[f64]) -> Probe {
        (y[0], y[3], self.active, 1.0)
    }
}

impl<'a> DigitalPlant<'a> {
    /// The plant settled at `t0` on the first decision for the inputs there, against
    /// `load` in `params`' circuit (the paper's when None); the trace is sampled every
    /// `opts.output_period` up to `trace_until` (the start alone for a plant read
    /// through [`Self::reading`]).
    pub fn new(
        pump: &'a DigitalPump,
        load: &Load,
        params: Option<CircuitParams>,
        opts: &SimulationOptions,
        t0: f64,
        trace_until: f64,
        inputs: &(impl Inputs + ?Sized),
    ) -> Result<Self> {
        opts.validate()?;
        let (params, load) = circuit_for(load, params)?;
        let n = pump.units().len();
        let mut circuit = DigitalCircuit::new(pump.units().to_vec(), params, opts.motor_tau);
        circuit.drive = pump.drive().cloned();
        if let (Some(drive), true) = (pump.drive(), opts.drive_dynamics) {
            if opts.motor_tau.is_some() {
                return Err(CoreError::invalid(
                    "motor_tau",
                    "the drive's dynamics (inertia, speed loop) replace the motor lag: \
                     give motor_tau=None, or drive_dynamics=False to keep the lag",
                ));
            }
            let shaft = Shaft::new(drive, pump.config().inertia)?;
            circuit.shaft = Some(shaft);
        }
        let mut controller = opts.control.digital(pump)?;
        let mut relief = ReliefSetting::default();
        let mut load = load;
        relief.apply(inputs, pump.limits(), &mut circuit.params, &mut load)?;

        // Start settled: the first decision in force, the relief valve passing what the
        // pump then delivers (not the demand, which a saturated pump does not deliver).
        let q0 = inputs.demand(t0);
        let at = load.at(q0, inputs.pressure(t0));
        circuit.metering = at.metering();
        controller.at_time(t0);
        let (first, p0) = settle(&mut controller, &at, q0);
        let first = Decision { point: first };
        let y = settled_state(&mut circuit, first.point.combination, first.point.speed, p0);

        let y_start = y.clone();
        let integrator =
            Integrator::<ArrowLu<DIGITAL_OFFSET, UNIT_STATES>>::new(opts.integrator.clone());
        let rec = Recorder::new(
            t0,
            opts.output_period,
            trace_until,
            n,
            (first.status(), first.point.extrapolated),
        )
        .with_duty_of(pump.drive())
        .with_speed_range((pump.config().speed_min, pump.config().speed_max));
        let period = opts.control.control_period;
        let mut stepper = Stepper::new(circuit, integrator, rec, y, t0, period);
        stepper.sample_start(q0);
        let mut plant = DigitalPlant {
            pump,
            load,
            controller,
            stepper,
            pending: Vec::new(),
            y_start,
            relief,
            commutation: opts.control.commutation,
            effective: Vec::new(),
            delivering: first.point.combination,
            ramp_end: f64::INFINITY,
            margin_loop: MarginLoop::new(opts.control.margin_bandwidth),
            command: q0,
            ideal_speed: opts.motor_tau.is_none(),
            hold_resting: true,
        };
        plant.hold_resting_units();
        Ok(plant)
    }

    /// Holds out of the integration the units that rest vented now and lets back in
    /// those that no longer do (a spool commanded to move, the speed no longer a held
    /// source): see [`DigitalCircuit::resting_vented`]. A unit taken out is first put on
    /// its quasi-steady outlet pressure, its stored energy's change booked against the
    /// valves as at a speed step.
    fn hold_resting_units(&mut self) {
        let s = &mut self.stepper;
        let (circuit, y) = (&mut s.circuit, &mut s.y);
        let resting = match self.hold_resting {
            true => circuit.resting_vented(y, &s.f),
            false => 0,
        };
        if resting == circuit.held {
            return;
        }
        for i in (0..circuit.units.len()).filter(|&i| resting & !circuit.held & (1 << i) != 0) {
            s.rec.energies.valve_loss -= circuit.settle_held(i, y);
        }
        circuit.held = resting;
        s.integrator.stale_jacobian();
        s.refresh();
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

    /// Runs the plant to `until` (s) with `inputs`, which the controller reads at the
    /// control instants from the plant's time up to, not including, `until`.
    pub fn advance_to(&mut self, until: f64, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        advance_to(self, until, inputs)
    }

    /// What happens at the plant's time: valve dead times that expire, the control
    /// instant if it is one (`control`), and the speed and state they change.
    fn events(&mut self, inputs: &(impl Inputs + ?Sized), control: bool) -> Result<()> {
        let s = &mut self.stepper;
        let t = s.t;
        let deciding = control && s.take_instant();
        let mut changed = false;
        // The relief valve's setting moved: an input step.
        let mut nudged = deciding
            && self.relief.apply(
                inputs,
                self.pump.limits(),
                &mut s.circuit.params,
                &mut self.load,
            )?;
        let (circuit, y) = (&mut s.circuit, &mut s.y);
        // Valve dead times that expire now.
        self.pending.retain(|&(time, unit, reference, wn)| {
            if time <= t + 1e-12 {
                circuit.spool_ref[unit] = reference;
                circuit.spool_wn[unit] = wn;
                changed = true;
                false
            } else {
                true
            }
        });
        let follows_valves = self.commutation == Commutation::FollowsValves;
        let coordinated = self.commutation == Commutation::Coordinated;
        // With the speed following the valves, a valve that has just moved changes the
        // units that deliver: the speed for them, now rather than at the next instant.
        let mut speed_now = None;
        if changed && follows_valves {
            speed_now = speed_for_connected(self.pump, circuit, inputs.demand(t), y[0]);
        }
        // A coordinated commutation: the units the plan expects to start or stop
        // delivering now (their spool past the point where the unit's flow turns).
        let mut delivery_changed = false;
        let delivering = &mut self.delivering;
        self.effective.retain(|&(time, unit, on)| {
            if time <= t + 1e-12 {
                match on {
                    true => *delivering |= 1 << unit,
                    false => *delivering &= !(1 << unit),
                }
                delivery_changed = true;
                false
            } else {
                true
            }
        });
        if delivery_changed {
            let (q, p) = (self.command, y[0]);
            speed_now =
                speed_serving(self.pump, self.delivering, q, p).or(Some(circuit.speed_command));
            if self.delivering == circuit.active {
                // The move is complete: the combination's own decision.
                speed_now = Some(
                    self.controller
                        .decision(q, p, Some(circuit.active))
                        .point
                        .speed,
                );
            }
        }
        if deciding {
            let demand = inputs.demand(t);
            let metering = self.load.at(demand, inputs.pressure(t)).metering();
            if metering != circuit.metering {
                // The operator's command moves the metering orifice: an input step.
                circuit.metering = metering;
                nudged = true;
            }
            let demand = match &mut self.margin_loop {
                Some(lp) => lp.command(
                    t,
                    (demand, inputs.pressure(t)),
                    &metering,
                    y[0],
                    &circuit.params,
                ),
                None => demand,
            };
            self.command = demand;
            self.controller.at_time(t);
            let decision = self.controller.decide(demand, y[0]);
            let (mask, speed) = (decision.point.combination, decision.point.speed);
            let commuted = mask != circuit.active;
            s.rec.decided(
                t,
                (decision.status(), decision.point.extrapolated),
                commuted,
            );
            if commuted {
                schedule_valves(circuit, mask, t, &mut self.pending);
                if coordinated {
                    plan_delivery(circuit, mask, t, y, &mut self.effective);
                }
                circuit.active = mask;
            }
            // Valves in transit: serve the demand with the units that deliver now.
            let connected = match coordinated {
                true => self.delivering,
                false => connected_units(circuit),
            };
            let in_transit = (follows_valves || coordinated) && connected != mask;
            speed_now = Some(
                in_transit
                    .then(|| speed_serving(self.pump, connected, demand, y[0]))
                    .flatten()
                    .unwrap_or(speed),
            );
        }
        let ramp_ends = self.ramp_end <= t + 1e-12;
        if ramp_ends {
            // On the commanded speed, exactly.
            self.ramp_end = f64::INFINITY;
            y[SPEED_REF] = circuit.speed_command;
            if circuit.shaft.is_none() {
                y[3] = circuit.speed_command;
            }
            circuit.speed_rate = 0.0;
            s.integrator.stale_jacobian();
            nudged = true;
        }
        if let Some(speed) = speed_now {
            let moving = circuit.speed_rate != 0.0;
            if speed != circuit.speed_command || moving {
                let ramped = coordinated && circuit.shaft.is_some();
                match ramped {
                    true => {
                        let regenerative =
                            circuit.drive.as_ref().is_some_and(|d| d.is_regenerative());
                        let shaft = circuit.shaft.as_ref().expect("ramped with a shaft");
                        let (up, down) =
                            shaft.slopes(y[3], s.measures.pump_torque, regenerative, RAMP_HEADROOM);
                        let from = y[SPEED_REF];
                        // No faster than the speed loop follows: a ramp of at least
                        // RAMP_LOOP_TIMES loop time constants, so the shaft does not
                        // overshoot its reference (out of the range at its ends).
                        let follow = (speed - from).abs() * shaft.bandwidth() / RAMP_LOOP_TIMES;
                        let rate = if speed > from {
                            up.min(follow)
                        } else {
                            -down.min(follow)
                        };
                        circuit.speed_command = speed;
                        if speed == from || rate == 0.0 {
                            // On it, or the drive has no torque to spare: a step.
                            y[SPEED_REF] = speed;
                            circuit.speed_rate = 0.0;
                            self.ramp_end = f64::INFINITY;
                        } else {
                            circuit.speed_rate = rate;
                            self.ramp_end = t + (speed - from) / rate;
                        }
                        if moving != (circuit.speed_rate != 0.0) {
                            s.integrator.stale_jacobian();
                        }
                    }
                    false => {
                        circuit.speed_command = speed;
                        y[SPEED_REF] = speed;
                        if self.ideal_speed && circuit.shaft.is_none() {
                            y[3] = speed;
                            // The outlet volumes follow the flow step within microseconds:
                            // start them there, their stored energy booked against the valves.
                            let moved = circuit.settle_outlets(y);
                            s.rec.energies.valve_loss -= moved;
                        }
                    }
                }
                nudged = true;
            }
        }
        if changed {
            s.integrator.reset();
        }
        if changed || nudged {
            s.refresh();
        }
        self.hold_resting_units();
        Ok(())
    }

    /// The run's output: the valve moves due at the plant's time take effect (no
    /// decision: the run ends here), then the trace, energies and summary.
    pub fn finish(mut self, inputs: &(impl Inputs + ?Sized)) -> SimulationOutput {
        if take_due(&mut self) {
            // Valve moves cannot fail; only a decision reads a relief setting.
            let _ = self.events(inputs, false);
        }
        let s = self.stepper;
        let (end, start) = (s.circuit.measures(&s.y), s.circuit.measures(&self.y_start));
        let i = &s.integrator;
        s.rec.finish(
            s.t,
            (end.stored - start.stored, end.kinetic - start.kinetic),
            (i.steps, i.rejected, i.newton_failures, i.jacobians),
        )
    }
}

impl Stepped for DigitalPlant<'_> {
    type Circuit = DigitalCircuit;
    type Solver = ArrowLu<DIGITAL_OFFSET, UNIT_STATES>;
    fn stepper(&self) -> &Stepper<DigitalCircuit, Self::Solver> {
        &self.stepper
    }
    fn stepper_mut(&mut self) -> &mut Stepper<DigitalCircuit, Self::Solver> {
        &mut self.stepper
    }
    /// The next valve dead time to expire, a unit expected to start or stop delivering,
    /// or the speed reference's ramp reaching its command.
    fn next_event(&self) -> f64 {
        let valves = self.pending.iter().map(|p| p.0);
        let deliveries = self.effective.iter().map(|e| e.0);
        valves.chain(deliveries).fold(self.ramp_end, f64::min)
    }
    fn on_events(&mut self, inputs: &(impl Inputs + ?Sized)) -> Result<()> {
        self.events(inputs, true)
    }
}

/// The units whose on/off valve is commanded to connect them now (its dead time past).
fn connected_units(circuit: &DigitalCircuit) -> u32 {
    circuit
        .spool_ref
        .iter()
        .enumerate()
        .filter(|(_, &r)| r >= 0.5)
        .fold(0, |mask, (i, _)| mask | (1 << i))
}

/// The speed at which the units connected now serve demand `q` at pressure `p`, if
/// they can.
fn speed_for_connected(
    pump: &DigitalPump,
    circuit: &DigitalCircuit,
    q: f64,
    p: f64,
) -> Option<f64> {
    speed_serving(pump, connected_units(circuit), q, p)
}

/// The speed at which units `mask` serve demand `q` at pressure `p`, if they can (none
/// when no unit is in `mask`).
fn speed_serving(pump: &DigitalPump, mask: u32, q: f64, p: f64) -> Option<f64> {
    match mask {
        0 => None,
        units => pump.serve_with(units, q, p).map(|pt| pt.speed),
    }
}

/// Queues the spool moves of a change of combination to `mask` commanded at `t`: each
/// unit whose state changes moves after its dead time (a newer command replaces an
/// older one still waiting).
fn schedule_valves(circuit: &DigitalCircuit, mask: u32, t: f64, pending: &mut Vec<Pending>) {
    let ov = &circuit.params.on_off;
    for i in 0..circuit.units.len() {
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
}

/// Plans when each unit a change of combination to `mask` (commanded at `t`) moves
/// starts or stops delivering: its valve's dead time, then the time its spool, moving
/// as the plant's valve model moves it (a second-order step from one end stop to the
/// other), takes to pass the position where the on/off valve at the system pressure
/// passes the unit's flow. Closing, the unit delivers only once the spool has nearly
/// shut the valve (~16 ms of travel for the paper's valve); opening, it vents almost
/// at once (~0.3 ms).
fn plan_delivery(
    circuit: &DigitalCircuit,
    mask: u32,
    t: f64,
    y: &[f64],
    effective: &mut Vec<Effective>,
) {
    let ov = &circuit.params.on_off;
    let rho = circuit.params.fluid.density;
    let (ps, omega) = (y[0], y[3]);
    let crack = circuit.params.check.cracking_pressure;
    for i in 0..circuit.units.len() {
        let (was, now) = (circuit.active & (1 << i) != 0, mask & (1 << i) != 0);
        if was == now {
            continue;
        }
        // The spool position (0 open … 1 closed) below which the valve vents the
        // unit's whole flow at the pressure the check valve opens at.
        let q = circuit.units[i].flow(omega, (ps + crack).max(0.0)).max(0.0);
        let full = ov.flow(0.0, ps + crack, rho);
        let turn = if full > 0.0 {
            (1.0 - q / full).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let (delay, wn, travelled) = match now {
            true => (ov.delay_on, ov.natural_frequency_on, turn),
            false => (ov.delay_off, ov.natural_frequency_off, 1.0 - turn),
        };
        let at = t + delay + step_reaches(travelled, wn, ov.damping_ratio);
        effective.retain(|e| e.1 != i);
        effective.push((at, i, now));
    }
}

/// The time a second-order step response (natural frequency `wn`, damping ratio `zeta`
/// in (0, 1)) from 0 first reaches `level` in [0, 1], s: bisection on the closed form
/// up to its first crossing of 1, where it rises monotonically.
fn step_reaches(level: f64, wn: f64, zeta: f64) -> f64 {
    let zeta = zeta.clamp(1e-6, 1.0 - 1e-6);
    let root = (1.0 - zeta * zeta).sqrt();
    let wd = wn * root;
    let response =
        |t: f64| 1.0 - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta / root * (wd * t).sin());
    let first_one = (std::f64::consts::PI - zeta.acos()) / wd;
    if level >= 1.0 {
        return first_one;
    }
    if level <= 0.0 {
        return 0.0;
    }
    bisect(0.0, first_one, |t| response(t) < level)
}

/// The circuit settled at system pressure `p0` with combination `mask` at `speed`:
/// active units' check valves passing their flow, vented units' outlets at the pressure
/// their open on/off valve needs to pass it.
fn settled_state(circuit: &mut DigitalCircuit, mask: u32, speed: f64, p0: f64) -> Vec<f64> {
    let rho = circuit.params.fluid.density;
    let mut y = vec![0.0; circuit.dim()];
    y[0] = p0;
    y[1] = circuit.params.relief.static_opening(p0);
    y[3] = speed;
    y[SPEED_REF] = speed;
    circuit.speed_command = speed;
    circuit.active = mask;
    for i in 0..circuit.units.len() {
        let b = DIGITAL_OFFSET + UNIT_STATES * i;
        if mask & (1 << i) == 0 {
            let on_off = &circuit.params.on_off;
            let unit = &circuit.units[i];
            y[b] = bisect(0.0, 1e7, |p| on_off.flow(0.0, p, rho) < unit.flow(speed, p));
        } else {
            let check = &circuit.params.check;
            let unit = &circuit.units[i];
            let drop = bisect(
                check.cracking_pressure,
                check.cracking_pressure + 2e7,
                |d| check.flow(check.static_opening(d), d) < unit.flow(speed, p0 + d),
            );
            y[b] = p0 + drop;
            y[b + 1] = 1.0;
            y[b + 3] = check.static_opening(drop);
            circuit.spool_ref[i] = 1.0;
            circuit.spool_wn[i] = circuit.params.on_off.natural_frequency_on;
        }
    }
    // The speed loop holding the pump's torque with no speed error.
    y[SPEED_LOOP] = match &circuit.shaft {
        Some(shaft) => shaft.settled_integral(circuit.pump_torque(&y)),
        None => 0.0,
    };
    y
}

/// The point in [lo, hi] where `below` turns false (it must hold at lo and fail at hi).
fn bisect(mut lo: f64, mut hi: f64, below: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if below(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
#[path = "digital_tests.rs"]
mod tests;
