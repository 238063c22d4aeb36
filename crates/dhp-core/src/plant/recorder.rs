//! What a simulation records: sampled signals at the output instants (interpolated from
//! the integrator's steps), energies integrated over every accepted step, and the
//! summary made from both.

use super::circuit::Measures;
use super::inputs::Inputs;
use super::integrator::Step;
use crate::drive::Drive;
use crate::duty::DutyAccumulator;
use crate::point::Status;
use crate::summary::{Accumulator, Summary};

/// Sampled signals, one entry per output time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub t: Vec<f64>,
    pub demand: Vec<f64>,
    pub flow: Vec<f64>,
    pub relief_flow: Vec<f64>,
    /// A load-sensing load's flow through its metering orifice (0 for a relief load).
    pub metering_flow: Vec<f64>,
    pub pressure: Vec<f64>,
    pub speed: Vec<f64>,
    /// Commanded active units (bit mask); 1 for the variable pump.
    pub active: Vec<u32>,
    pub displacement_fraction: Vec<f64>,
    /// Efficiencies at the pump outlets (the paper's Eq. 1–3, each unit at its own
    /// outlet pressure; see [`super::circuit::Measures::pump_power_out`]), in [0, 1].
    pub eta_v: Vec<f64>,
    pub eta_m: Vec<f64>,
    pub eta_g: Vec<f64>,
    /// System efficiency: p_s·q_s / P_in, after the check and on/off valves.
    pub eta_system: Vec<f64>,
    pub power_in: Vec<f64>,
    /// Electrical power the drive draws (the shaft power from an ideal source), W.
    pub power_electrical: Vec<f64>,
    pub power_out: Vec<f64>,
    /// Whether the shaft's speed is outside the pump's speed range (the speed loop's
    /// overshoot or sag: the maps are read beyond the range there).
    pub speed_outside: Vec<bool>,
    /// Per unit, its flow into the system.
    pub unit_flows: Vec<Vec<f64>>,
}

/// Which pump's trace has a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pumps {
    Both,
    Digital,
    Variable,
}

/// A column's values: real numbers, or a bit mask of units.
pub enum Values<'a> {
    Real(&'a [f64]),
    Mask(&'a [u32]),
    Flag(&'a [bool]),
}

/// One column of a [`Trace`] as every layer names it (the binding's dict, the Python
/// frame's columns, the docs' table are derived from [`TRACE_COLUMNS`]); the per-unit
/// flows follow them as `flow_unit_{i}` (m³/s, the digital pump's unit i into the
/// system).
pub struct Column {
    pub name: &'static str,
    /// SI unit ("1" for a ratio, "mask" for a bit mask).
    pub unit: &'static str,
    /// One line of meaning.
    pub meaning: &'static str,
    pub pumps: Pumps,
    pub values: for<'a> fn(&'a Trace) -> Values<'a>,
}

/// The trace's columns in the order frames show them.
pub const TRACE_COLUMNS: &[Column] = &[
    Column {
        name: "t",
        unit: "s",
        meaning: "time",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.t),
    },
    Column {
        name: "demand",
        unit: "m³/s",
        meaning: "demanded flow",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.demand),
    },
    Column {
        name: "flow",
        unit: "m³/s",
        meaning: "flow delivered into the system",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.flow),
    },
    Column {
        name: "relief_flow",
        unit: "m³/s",
        meaning: "flow over the relief (or safety) valve",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.relief_flow),
    },
    Column {
        name: "metering_flow",
        unit: "m³/s",
        meaning: "flow through the load-sensing metering orifice (0 against a relief valve)",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.metering_flow),
    },
    Column {
        name: "pressure",
        unit: "Pa",
        meaning: "system pressure",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.pressure),
    },
    Column {
        name: "speed",
        unit: "rad/s",
        meaning: "shaft speed",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.speed),
    },
    Column {
        name: "active",
        unit: "mask",
        meaning: "commanded combination, bit i = unit i",
        pumps: Pumps::Digital,
        values: |t| Values::Mask(&t.active),
    },
    Column {
        name: "displacement_fraction",
        unit: "1",
        meaning: "the swash plate's displacement setting ε",
        pumps: Pumps::Variable,
        values: |t| Values::Real(&t.displacement_fraction),
    },
    Column {
        name: "eta_v",
        unit: "1",
        meaning: "volumetric efficiency at the pump outlets",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.eta_v),
    },
    Column {
        name: "eta_m",
        unit: "1",
        meaning: "mechanical efficiency at the pump outlets",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.eta_m),
    },
    Column {
        name: "eta_g",
        unit: "1",
        meaning: "global efficiency at the pump outlets (the paper's Eq. 3)",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.eta_g),
    },
    Column {
        name: "eta_system",
        unit: "1",
        meaning: "efficiency after the valves, p_s·q_s / P_in",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.eta_system),
    },
    Column {
        name: "power_in",
        unit: "W",
        meaning: "shaft power",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.power_in),
    },
    Column {
        name: "power_electrical",
        unit: "W",
        meaning: "what the drive draws (the shaft power from an ideal source)",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.power_electrical),
    },
    Column {
        name: "power_out",
        unit: "W",
        meaning: "hydraulic power delivered into the system",
        pumps: Pumps::Both,
        values: |t| Values::Real(&t.power_out),
    },
    Column {
        name: "speed_outside",
        unit: "flag",
        meaning: "the shaft's speed outside the pump's speed range",
        pumps: Pumps::Both,
        values: |t| Values::Flag(&t.speed_outside),
    },
];

/// Energies over the run, J: shaft = pump losses + valve losses + relief + load work +
/// metering + Δ stored; electrical − brake = shaft + drive loss + Δ kinetic.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Energies {
    pub shaft: f64,
    /// Drawn by the drive, lost in it, burnt in its brake resistor, and the change of
    /// the shaft's kinetic energy.
    pub electrical: f64,
    pub drive_loss: f64,
    pub brake: f64,
    pub kinetic_change: f64,
    /// Into the system (after the valves).
    pub output: f64,
    /// At the pump outlets (before the valves).
    pub pump_output: f64,
    pub pump_loss: f64,
    pub valve_loss: f64,
    pub relief: f64,
    /// A load-sensing load's actuator work and metering loss.
    pub load: f64,
    pub metering: f64,
    pub stored_change: f64,
    /// ∫ p·min(q_delivered, q_demand) dt: the demand, as far as it was met (p the
    /// system pressure, capped at the cycle's pressure where the cycle gives one).
    pub useful: f64,
    /// ∫ q_demand dt and ∫ max(q_demand − q_delivered, 0) dt, m³.
    pub volume_demanded: f64,
    pub volume_shortfall: f64,
}

/// A simulation's result.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimulationOutput {
    pub trace: Trace,
    pub energies: Energies,
    pub summary: Summary,
    pub steps: usize,
    pub rejected_steps: usize,
    pub newton_failures: usize,
    pub jacobians: usize,
}

/// Accumulates energies by the trapezoidal rule over accepted steps and samples outputs
/// at `t0 + j·output_period` (an integer count, never an accumulated time).
pub(super) struct Recorder {
    t0: f64,
    next_output: usize,
    output_period: f64,
    t_end: f64,
    pub energies: Energies,
    pub trace: Trace,
    units: usize,
    /// Time the controller spent on demands of each status, and the status in force.
    time_by_status: [f64; Status::ALL.len()],
    status: Status,
    status_since: f64,
    /// Whether the decision in force relied on a map beyond its data, and for how long.
    extrapolated: bool,
    extrapolated_time: f64,
    pub commutations: usize,
    /// Scratch for the interpolated state and its measures at output times.
    state: Vec<f64>,
    measures: Measures,
    /// The drive's duty, from the motor's torque at each step's ends.
    duty: DutyAccumulator,
    /// The pump's speed range (rad/s) and the time the shaft spent outside it.
    speed_range: (f64, f64),
    outside_time: f64,
}

/// What the driver reads off a state for the trace: (pressure, speed, active mask, ε).
pub(super) type Probe = (f64, f64, u32, f64);

impl Recorder {
    /// `status`: the first decision's status, and whether its point was extrapolated.
    pub fn new(
        t0: f64,
        output_period: f64,
        t_end: f64,
        units: usize,
        status: (Status, bool),
    ) -> Self {
        Recorder {
            t0,
            next_output: 0,
            output_period,
            t_end,
            energies: Energies::default(),
            trace: Trace {
                unit_flows: vec![Vec::new(); units],
                ..Default::default()
            },
            units,
            time_by_status: [0.0; Status::ALL.len()],
            status: status.0,
            status_since: t0,
            extrapolated: status.1,
            extrapolated_time: 0.0,
            commutations: 0,
            state: Vec::new(),
            measures: Measures::default(),
            duty: DutyAccumulator::new(None),
            speed_range: (f64::NEG_INFINITY, f64::INFINITY),
            outside_time: 0.0,
        }
    }

    /// The recorder flagging the shaft's speed outside `range` (rad/s; a speed on its
    /// ends within rounding, 1e-9 of them, is inside).
    pub fn with_speed_range(mut self, (lo, hi): (f64, f64)) -> Self {
        self.speed_range = (lo * (1.0 - 1e-9), hi * (1.0 + 1e-9));
        self
    }

    /// The recorder judging the duty of `drive` (its rating, if any).
    pub fn with_duty_of(mut self, drive: Option<&Drive>) -> Self {
        self.duty = DutyAccumulator::new(drive);
        self
    }

    /// The controller decided at `t`: the status of its demand from now on, whether its
    /// point relies on a map beyond its data, and whether it changed combination.
    pub fn decided(&mut self, t: f64, (status, extrapolated): (Status, bool), commuted: bool) {
        let held = t - self.status_since;
        self.time_by_status[self.status as usize] += held;
        if self.extrapolated {
            self.extrapolated_time += held;
        }
        self.status = status;
        self.extrapolated = extrapolated;
        self.status_since = t;
        self.commutations += usize::from(commuted);
    }

    fn output_time(&self, j: usize) -> f64 {
        self.t0 + j as f64 * self.output_period
    }

    /// Samples the state `y` at the first output time (the start).
    pub fn sample_start(&mut self, m: &Measures, probe: Probe, demand: f64) {
        let t = self.output_time(0);
        self.sample(t, m, probe, demand);
        self.next_output = 1;
    }

    fn sample(&mut self, t: f64, m: &Measures, probe: Probe, demand: f64) {
        let (pressure, speed, active, eps) = probe;
        let tr = &mut self.trace;
        tr.t.push(t);
        tr.demand.push(demand);
        tr.flow.push(m.flow);
        tr.relief_flow.push(m.relief_flow);
        tr.metering_flow.push(m.metering_flow);
        tr.pressure.push(pressure);
        tr.speed.push(speed);
        tr.active.push(active);
        tr.displacement_fraction.push(eps);
        let eta = m.efficiencies();
        tr.eta_v.push(eta[0]);
        tr.eta_m.push(eta[1]);
        tr.eta_g.push(eta[2]);
        tr.eta_system.push(eta[3]);
        tr.power_in.push(m.power_in);
        tr.power_electrical.push(m.power_electrical);
        tr.power_out.push(m.power_out);
        let (lo, hi) = self.speed_range;
        tr.speed_outside.push(!(lo..=hi).contains(&speed));
        for i in 0..self.units {
            tr.unit_flows[i].push(m.unit_flows[i]);
        }
    }

    /// One accepted step: its energies (trapezoidal, from the measures at both ends) and
    /// the samples at the output times it crosses, from the interpolated state.
    pub fn record_step<I: Inputs + ?Sized>(
        &mut self,
        step: &Step<'_>,
        inputs: &I,
        (start, end): (&Measures, &Measures),
        measure: impl Fn(&[f64], &mut Measures),
        probe: impl Fn(&[f64]) -> Probe,
    ) {
        let demand = (inputs.demand(step.t0), inputs.demand(step.t1));
        self.duty.add(
            (step.t0, step.t1),
            (start.motor_torque, end.motor_torque),
            (start.torque_limit, end.torque_limit),
        );
        let speeds = (probe(step.y0).1, probe(step.y1).1);
        self.outside_time += (step.t1 - step.t0) * share_outside(speeds, self.speed_range);
        let credited = |p: f64, t: f64| inputs.pressure(t).map_or(p, |wanted| p.min(wanted));
        self.integrate(
            step.t1 - step.t0,
            start,
            end,
            demand,
            (credited(step.y0[0], step.t0), credited(step.y1[0], step.t1)),
        );
        let mut state = std::mem::take(&mut self.state);
        let mut measures = std::mem::take(&mut self.measures);
        state.resize(step.y0.len(), 0.0);
        loop {
            let to = self.output_time(self.next_output);
            if to > step.t1 + 1e-12 || to > self.t_end + 1e-12 {
                break;
            }
            step.interpolate(to, &mut state);
            measure(&state, &mut measures);
            self.sample(to, &measures, probe(&state), inputs.demand(to));
            self.next_output += 1;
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
        e.electrical += trap(m0.power_electrical, m1.power_electrical);
        e.drive_loss += trap(m0.drive_loss, m1.drive_loss);
        e.brake += trap(m0.brake_power, m1.brake_power);
        e.output += trap(m0.power_out, m1.power_out);
        e.pump_output += trap(m0.pump_power_out, m1.pump_power_out);
        e.pump_loss += trap(m0.pump_loss, m1.pump_loss);
        e.valve_loss += trap(m0.valve_loss, m1.valve_loss);
        e.relief += trap(m0.relief_power, m1.relief_power);
        e.load += trap(m0.load_power, m1.load_power);
        e.metering += trap(m0.metering_power, m1.metering_power);
        e.volume_demanded += trap(demand.0, demand.1);
        e.volume_shortfall += trap((demand.0 - m0.flow).max(0.0), (demand.1 - m1.flow).max(0.0));
        let useful = |p: f64, q: f64, m: &Measures| p * q.min(m.flow.max(0.0));
        e.useful += trap(
            useful(pressure.0, demand.0, m0),
            useful(pressure.1, demand.1, m1),
        );
    }

    /// The output at `t_end`, with the stored (hydraulic) and kinetic energies' changes
    /// and the summary.
    pub fn finish(
        mut self,
        t_end: f64,
        (stored_change, kinetic_change): (f64, f64),
        stats: (usize, usize, usize, usize),
    ) -> SimulationOutput {
        self.decided(t_end, (self.status, self.extrapolated), false);
        let mut energies = self.energies;
        energies.stored_change = stored_change;
        energies.kinetic_change = kinetic_change;
        let mut acc = Accumulator::default();
        acc.summary = Summary {
            duration: t_end - self.t0,
            energy_in: energies.shaft,
            energy_electrical: energies.electrical,
            energy_drive_loss: energies.drive_loss,
            energy_brake: energies.brake,
            energy_kinetic_change: energies.kinetic_change,
            energy_out: energies.output,
            energy_pump_out: energies.pump_output,
            energy_useful: energies.useful,
            energy_pump_loss: energies.pump_loss,
            energy_valve_loss: energies.valve_loss,
            energy_relief: energies.relief,
            energy_load: energies.load,
            energy_metering: energies.metering,
            energy_stored_change: energies.stored_change,
            volume_demanded: energies.volume_demanded,
            volume_shortfall: energies.volume_shortfall,
            commutations: self.commutations,
            time_by_status: self.time_by_status,
            extrapolated_time: self.extrapolated_time,
            ..Default::default()
        };
        // The paper's mean η_g and the flow errors: over the samples, each weighing alike.
        let tr = &self.trace;
        for k in 0..tr.t.len() {
            acc.sample(
                1.0,
                tr.demand[k],
                tr.flow[k],
                (tr.eta_g[k], tr.eta_system[k]),
            );
        }
        let mut summary = acc.finish().with_duty(self.duty.finish());
        summary.speed_outside_time = self.outside_time;
        let (steps, rejected_steps, newton_failures, jacobians) = stats;
        SimulationOutput {
            trace: self.trace,
            energies,
            summary,
            steps,
            rejected_steps,
            newton_failures,
            jacobians,
        }
    }
}

/// The share of a step whose speed goes linearly from `w.0` to `w.1` that lies outside
/// `range`.
fn share_outside((a, b): (f64, f64), (lo, hi): (f64, f64)) -> f64 {
    let (low, high) = (a.min(b), a.max(b));
    if high == low {
        return if (lo..=hi).contains(&low) { 0.0 } else { 1.0 };
    }
    let inside = (high.min(hi) - low.max(lo)).max(0.0);
    1.0 - inside / (high - low)
}
