//! The plant, the paper-like cycle and the controller, as `simulate_digital` sets them up,
//! and the recording of the input schedule the closed loop produces.
//!
//! The controller is dhp-core's own (`controller::DigitalController`); the settled start
//! is restated here from the public circuit API so the schedule can be recorded once
//! (closed loop, dhp's integrator at its default settings) and then replayed open loop by
//! every solver under test: all of them integrate the same piecewise-constant inputs.

use dhp_core::controller::{Controller, DigitalController};
use dhp_core::cycle::{Cycle, Interpolation};
use dhp_core::fixtures::gear_unit;
use dhp_core::plant::arrow::ArrowLu;
use dhp_core::plant::circuit::CircuitParams;
use dhp_core::plant::digital_circuit::{DigitalCircuit, DIGITAL_OFFSET, UNIT_STATES};
use dhp_core::plant::integrator::{Integrator, Settings, System};
use dhp_core::{DigitalPump, DigitalPumpConfig};

pub const LPM: f64 = 1.0 / 60_000.0;
pub const RPM: f64 = std::f64::consts::PI / 30.0;
pub const LOAD: f64 = 10e6;
pub const CONTROL_PERIOD: f64 = 0.01;
pub const SWITCH_MARGIN: f64 = 0.01;

/// The same 60 s cycle as `crates/dhp-core/benches/plant.rs`.
pub fn paper_like_cycle() -> Cycle {
    let steps = [
        2.0, 5.0, 2.0, 10.0, 15.0, 25.0, 2.0, 8.0, 20.0, 3.0, 12.0, 2.0,
    ];
    let starts = [
        0.0, 6.0, 10.0, 16.0, 20.0, 24.0, 28.0, 34.0, 38.0, 42.0, 48.0, 52.0,
    ];
    let mut times = starts.to_vec();
    times.push(60.0);
    let mut flows: Vec<f64> = steps.iter().map(|q| q * LPM).collect();
    flows.push(2.0 * LPM);
    Cycle::new(times, flows, Interpolation::Step).unwrap()
}

/// The bench's digital pump: 4, 5.5 and 8 cm³/rev gear units.
pub fn paper_pump() -> DigitalPump {
    DigitalPump::new(
        [4.0, 5.5, 8.0].iter().map(|&cc| gear_unit(cc)).collect(),
        DigitalPumpConfig::default(),
    )
    .unwrap()
}

pub fn circuit(pump: &DigitalPump) -> DigitalCircuit {
    DigitalCircuit::new(pump.units().to_vec(), CircuitParams::paper(LOAD), None)
}

/// Inputs held by the circuit between changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub speed: f64,
    pub spool_ref: Vec<f64>,
    pub spool_wn: Vec<f64>,
}

impl Inputs {
    pub fn apply(&self, c: &mut DigitalCircuit) {
        c.speed_command = self.speed;
        c.spool_ref.clone_from(&self.spool_ref);
        c.spool_wn.clone_from(&self.spool_wn);
    }
}

/// One point where the plant's integration stops: a control instant and/or a valve
/// dead-time expiry, with the input changes that take effect there.
#[derive(Debug, Clone)]
pub struct Stop {
    pub t: f64,
    /// A controller decision was taken here (the pressure is sampled).
    pub control: bool,
    /// New speed command (the ideal motor: the speed state jumps to it).
    pub speed: Option<f64>,
    /// (unit, spool reference, natural frequency) taking effect here.
    pub valves: Vec<(usize, f64, f64)>,
}

impl Stop {
    pub fn changes(&self) -> bool {
        self.speed.is_some() || !self.valves.is_empty()
    }
}

/// Everything an open-loop replay needs.
#[derive(Debug, Clone)]
pub struct Schedule {
    pub t0: f64,
    pub y0: Vec<f64>,
    pub inputs0: Inputs,
    pub stops: Vec<Stop>,
}

impl Schedule {
    pub fn restarts(&self) -> usize {
        self.stops.iter().filter(|s| s.changes()).count()
    }
    pub fn valve_changes(&self) -> usize {
        self.stops.iter().filter(|s| !s.valves.is_empty()).count()
    }
}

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

/// The settled state for combination `mask` at `speed` with the system at `p0`, and the
/// inputs that hold it (as simulate_digital starts).
pub fn settled(c: &DigitalCircuit, mask: u32, speed: f64, p0: f64) -> (Vec<f64>, Inputs) {
    let pr = &c.params;
    let rho = pr.fluid.density;
    let n = c.units.len();
    let mut y = vec![0.0; c.dim()];
    y[0] = p0;
    y[1] = pr.relief.static_opening(p0);
    y[3] = speed;
    let mut inputs = Inputs {
        speed,
        spool_ref: vec![0.0; n],
        spool_wn: vec![pr.on_off.natural_frequency_off; n],
    };
    for i in 0..n {
        let b = DIGITAL_OFFSET + UNIT_STATES * i;
        if mask & (1 << i) == 0 {
            y[b] = bisect(0.0, 1e7, |p| {
                pr.on_off.flow(0.0, p, rho) < c.units[i].flow(speed, p)
            });
        } else {
            let check = &pr.check;
            let drop = bisect(
                check.cracking_pressure,
                check.cracking_pressure + 2e7,
                |d| check.flow(check.static_opening(d), d) < c.units[i].flow(speed, p0 + d),
            );
            y[b] = p0 + drop;
            y[b + 1] = 1.0;
            y[b + 3] = check.static_opening(drop);
            inputs.spool_ref[i] = 1.0;
            inputs.spool_wn[i] = pr.on_off.natural_frequency_on;
        }
    }
    (y, inputs)
}

/// Runs the closed loop exactly as `simulate_digital` does (dhp's integrator, controller
/// every 10 ms, valve dead times) and records the input changes it commands, with the
/// system pressure at every control instant.
pub fn record_schedule(
    pump: &DigitalPump,
    cycle: &Cycle,
    settings: &Settings,
) -> (Schedule, Vec<f64>) {
    let mut c = circuit(pump);
    let n = c.units.len();
    let (t0, t_end) = (cycle.start(), cycle.end());
    let rho = c.params.fluid.density;
    let q0 = cycle.demand(t0);
    let p0 = c.params.relief.static_pressure(q0, rho);
    let mut controller = DigitalController::new(pump, SWITCH_MARGIN).expect("a valid margin");
    let first = controller.decide(q0, p0).point;
    let (mask0, speed0) = (first.combination, first.speed);
    let (mut y, inputs0) = settled(&c, mask0, speed0, p0);
    inputs0.apply(&mut c);
    let mut active = mask0;
    let y0 = y.clone();
    let mut f = vec![0.0; y.len()];
    c.rhs(&y, &mut f);
    let mut integrator = Integrator::<ArrowLu<DIGITAL_OFFSET, UNIT_STATES>>::new(settings.clone());
    let mut pending: Vec<(f64, usize, f64, f64)> = Vec::new();
    let instants = cycle.instant_count(CONTROL_PERIOD);
    let mut next_instant = 1;
    let mut t = t0;
    let mut stops = Vec::new();
    let mut samples = Vec::new();
    while t < t_end {
        let next_control = if next_instant < instants {
            cycle.instant(next_instant, CONTROL_PERIOD)
        } else {
            f64::INFINITY
        };
        let next_valve = pending.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let target = next_control.min(next_valve).min(t_end);
        integrator
            .advance(&c, &mut t, target, &mut y, &mut f, |_| {})
            .expect("closed-loop run with dhp's integrator");
        let mut stop = Stop {
            t,
            control: false,
            speed: None,
            valves: Vec::new(),
        };
        pending.retain(|&(time, unit, reference, wn)| {
            if time <= t + 1e-12 {
                c.spool_ref[unit] = reference;
                c.spool_wn[unit] = wn;
                stop.valves.push((unit, reference, wn));
                false
            } else {
                true
            }
        });
        if next_control <= t + 1e-12 {
            stop.control = true;
            samples.push(y[0]);
            next_instant += 1;
            let decision = controller.decide(cycle.demand(t), y[0]).point;
            let (mask, speed) = (decision.combination, decision.speed);
            if mask != active {
                let ov = &c.params.on_off;
                for i in 0..n {
                    let (was, now) = (active & (1 << i) != 0, mask & (1 << i) != 0);
                    if was != now {
                        pending.retain(|p| p.1 != i);
                        pending.push(if now {
                            (t + ov.delay_on, i, 1.0, ov.natural_frequency_on)
                        } else {
                            (t + ov.delay_off, i, 0.0, ov.natural_frequency_off)
                        });
                    }
                }
                active = mask;
            }
            if speed != c.speed_command {
                c.speed_command = speed;
                y[3] = speed;
                stop.speed = Some(speed);
            }
        }
        if !stop.valves.is_empty() {
            integrator.reset();
        }
        if stop.changes() {
            c.rhs(&y, &mut f);
        }
        stops.push(stop);
    }
    (
        Schedule {
            t0,
            y0,
            inputs0,
            stops,
        },
        samples,
    )
}

/// Case (a): units 1 and 2 delivering, unit 3 vented, 1500 rpm, the system settled at the
/// pressure this delivers, then knocked off that point: system and unit pressures at 70 %,
/// the relief valve shut, the check valves half way. Returns (start, inputs).
pub fn window_start(pump: &DigitalPump) -> (Vec<f64>, Inputs) {
    let c = circuit(pump);
    let (mask, speed) = (0b011u32, 1500.0 * RPM);
    let rho = c.params.fluid.density;
    // The pressure at which the relief valve passes what the two units deliver.
    let mut p = LOAD;
    for _ in 0..60 {
        let q: f64 = (0..2).map(|i| c.units[i].flow(speed, p)).sum();
        p = c.params.relief.static_pressure(q, rho);
    }
    let (mut y, inputs) = settled(&c, mask, speed, p);
    y[0] *= 0.7;
    y[1] = 0.0;
    y[2] = 0.0;
    for i in 0..c.units.len() {
        let b = DIGITAL_OFFSET + UNIT_STATES * i;
        y[b] *= 0.7;
        y[b + 3] *= 0.5;
    }
    (y, inputs)
}
