//! Actuator traces turned into the pump's demand, as a single-pump load-sensing (LS)
//! system sees them.
//!
//! A machine's measurements are rarely pump flow and pressure: they are cylinder
//! positions and forces, motor speeds and torques. One LS pump feeds every actuator
//! through its own metering valve, and its pressure follows the highest load plus a
//! margin, so each instant:
//!
//! - each moving actuator takes flow on its supplied side (a cylinder's piston side when
//!   extending, `A_piston·v`; its rod side when retracting, `A_rod·|v|`; a motor
//!   `D·|ω|`) and needs the pressure its load asks for on that side (`F/A_piston`,
//!   `−F/A_rod`, `T/D`), floored at 0: a load that assists the motion (a boom coming
//!   down under its own weight, a motor braking a swing) needs no supply pressure, only
//!   the flow that fills its growing chamber;
//! - the pump delivers the sum of those flows (ideal: no leakage, no volumetric
//!   efficiency; the pump model adds its own losses later);
//! - the pump pressure is the highest supplied-side pressure of the moving actuators
//!   plus the LS margin, and never below the standby pressure (also when nothing moves).
//!
//! Every actuator but the highest then throttles `p_pump − p_actuator` in its metering
//! valve: the metering loss of the single-pump LS system, reported per actuator beside
//! the energy the actuator itself uses. Per sample `p_pump·Σq = Σ(p_k·q_k) +
//! Σ(p_pump − p_k)·q_k` holds exactly, and the energies are integrated with the one
//! trapezoidal rule over the samples, so the pump's hydraulic energy equals the sum of
//! used and metered energy to rounding.
//!
//! Quasi-static and ideal on purpose: return lines at tank pressure (0 gauge), no
//! counterbalance valves, no compressibility, no inertia or friction other than what the
//! measured force or torque already contains.

use crate::cycle::load::LoadSensing;
use crate::cycle::{check_times, Cycle, Interpolation};
use crate::error::{require_positive, CoreError, Result};

/// A hydraulic cylinder over the common time base.
///
/// Sign conventions: position and velocity are positive in the extending direction;
/// `force` is the force the cylinder must exert on its load, positive pushing outwards
/// (a load that resists extension, or that pulls the rod out when it is retracting,
/// makes it negative). Exactly one of `position` and `velocity` is given.
#[derive(Debug, Clone, PartialEq)]
pub struct Cylinder {
    pub name: String,
    /// Piston-side area, m².
    pub piston_area: f64,
    /// Rod-side (annular) area `A_piston − π·d_rod²/4`, m²; smaller than the piston area.
    pub rod_area: f64,
    /// Force the cylinder must exert, N, positive extending.
    pub force: Vec<f64>,
    /// Position, m (its velocity is taken by central differences, see [`gradient`]).
    pub position: Option<Vec<f64>>,
    /// Velocity, m/s, positive extending.
    pub velocity: Option<Vec<f64>>,
}

/// A hydraulic motor over the common time base.
///
/// Sign conventions: `speed` is positive in the motor's forward direction (flow into
/// its port A); `torque` is the torque the motor must deliver on its shaft in the
/// forward direction; `pressure_difference` is `p_A − p_B` that the load asks for (the
/// same as `torque / displacement`). Exactly one of the two is given.
#[derive(Debug, Clone, PartialEq)]
pub struct Motor {
    pub name: String,
    /// Displacement, m³/rad.
    pub displacement: f64,
    /// Shaft speed, rad/s.
    pub speed: Vec<f64>,
    /// Shaft torque, N·m, positive forward.
    pub torque: Option<Vec<f64>>,
    /// Pressure difference `p_A − p_B`, Pa.
    pub pressure_difference: Option<Vec<f64>>,
}

/// One actuator of the machine.
#[derive(Debug, Clone, PartialEq)]
pub enum Actuator {
    Cylinder(Cylinder),
    Motor(Motor),
}

impl Actuator {
    pub fn name(&self) -> &str {
        match self {
            Actuator::Cylinder(c) => &c.name,
            Actuator::Motor(m) => &m.name,
        }
    }
    /// `"cylinder"` or `"motor"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Actuator::Cylinder(_) => "cylinder",
            Actuator::Motor(_) => "motor",
        }
    }
}

/// What one actuator asks of the pump, sample by sample, and what it costs.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorDemand {
    pub name: String,
    pub kind: &'static str,
    /// Flow taken on the supplied side, m³/s (0 while at rest).
    pub flows: Vec<f64>,
    /// Pressure needed on the supplied side, Pa (floored at 0; 0 while at rest).
    pub pressures: Vec<f64>,
    /// `∫ p_k·q_k dt`, J: the hydraulic energy the actuator uses.
    pub energy_used: f64,
    /// `∫ (p_pump − p_k)·q_k dt`, J: what its metering valve throttles.
    pub metering_loss: f64,
    /// The greatest flow, m³/s.
    pub peak_flow: f64,
    /// The greatest supplied-side pressure while moving, Pa.
    pub peak_pressure: f64,
}

/// The pump's demand for a set of actuators, and its accounting.
#[derive(Debug, Clone, PartialEq)]
pub struct PumpDemand {
    /// Pump flow and pressure over the actuators' time base, linear between samples.
    pub cycle: Cycle,
    /// One entry per actuator, in the order given.
    pub actuators: Vec<ActuatorDemand>,
    /// `∫ p_pump·q_pump dt`, J (= Σ energy_used + Σ metering_loss).
    pub pump_energy: f64,
}

/// The derivative of `x` over `t` as `numpy.gradient(x, t)` takes it: second-order
/// central differences on the (possibly uneven) interior points, one-sided first-order
/// differences at the two ends. Central differences because a measured position is
/// noisy and a one-sided difference would shift the velocity by half a sample.
pub fn gradient(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = t.len();
    let mut v = vec![0.0; n];
    if n < 2 {
        return v;
    }
    v[0] = (x[1] - x[0]) / (t[1] - t[0]);
    v[n - 1] = (x[n - 1] - x[n - 2]) / (t[n - 1] - t[n - 2]);
    for i in 1..n - 1 {
        let hs = t[i] - t[i - 1];
        let hd = t[i + 1] - t[i];
        v[i] = (hs * hs * x[i + 1] + (hd * hd - hs * hs) * x[i] - hd * hd * x[i - 1])
            / (hs * hd * (hd + hs));
    }
    v
}

/// The trapezoidal rule over samples `f` at times `t`.
fn trapezoid(t: &[f64], f: &[f64]) -> f64 {
    (1..t.len())
        .map(|i| 0.5 * (t[i] - t[i - 1]) * (f[i] + f[i - 1]))
        .sum()
}

/// The label errors carry for actuator `i`: its index and the user's name.
fn label(i: usize, name: &str) -> String {
    format!("actuators[{i}] ({name:?})")
}

/// Checks one trace: the time base's length, every value finite.
fn check_trace(who: &str, arg: &str, values: &[f64], n: usize) -> Result<()> {
    if values.len() != n {
        return Err(CoreError::invalid(
            format!("{who}.{arg}"),
            format!("{} samples for {n} times", values.len()),
        ));
    }
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(j) => Err(CoreError::invalid(
            format!("{who}.{arg}[{j}]"),
            format!("must be finite, got {}", values[j]),
        )),
    }
}

/// Exactly one of two optional traces, checked; names the pair when both or neither.
fn one_of<'a>(
    who: &str,
    (a_name, a): (&str, Option<&'a Vec<f64>>),
    (b_name, b): (&str, Option<&'a Vec<f64>>),
    n: usize,
) -> Result<(bool, &'a [f64])> {
    match (a, b) {
        (Some(x), None) => {
            check_trace(who, a_name, x, n)?;
            Ok((true, x))
        }
        (None, Some(y)) => {
            check_trace(who, b_name, y, n)?;
            Ok((false, y))
        }
        (Some(_), Some(_)) => Err(CoreError::invalid(
            format!("{who}.{a_name}"),
            format!("give {a_name} or {b_name}, not both"),
        )),
        (None, None) => Err(CoreError::invalid(
            format!("{who}.{a_name}"),
            format!("give one of {a_name} and {b_name}"),
        )),
    }
}

fn check_area(who: &str, arg: &str, value: f64) -> Result<f64> {
    require_positive(&format!("{who}.{arg}"), value)
}

/// Supplied-side flow (m³/s) and pressure (Pa, floored at 0) of actuator `i` at every
/// sample, before the at-rest threshold.
fn supplied(i: usize, actuator: &Actuator, times: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = times.len();
    let who = label(i, actuator.name());
    match actuator {
        Actuator::Cylinder(c) => {
            let a_p = check_area(&who, "piston_area", c.piston_area)?;
            let a_r = check_area(&who, "rod_area", c.rod_area)?;
            if a_r >= a_p {
                return Err(CoreError::invalid(
                    format!("{who}.rod_area"),
                    format!(
                        "the rod-side (annular) area {a_r} m² must be smaller than the \
                         piston area {a_p} m²"
                    ),
                ));
            }
            check_trace(&who, "force", &c.force, n)?;
            let (is_position, motion) = one_of(
                &who,
                ("position", c.position.as_ref()),
                ("velocity", c.velocity.as_ref()),
                n,
            )?;
            let velocity = if is_position {
                gradient(times, motion)
            } else {
                motion.to_vec()
            };
            let mut q = Vec::with_capacity(n);
            let mut p = Vec::with_capacity(n);
            for (&v, &f) in velocity.iter().zip(&c.force) {
                let (flow, pressure) = if v > 0.0 {
                    (a_p * v, f.max(0.0) / a_p)
                } else if v < 0.0 {
                    (-a_r * v, (-f).max(0.0) / a_r)
                } else {
                    (0.0, 0.0)
                };
                q.push(flow);
                p.push(pressure);
            }
            Ok((q, p))
        }
        Actuator::Motor(m) => {
            let d = check_area(&who, "displacement", m.displacement)?;
            check_trace(&who, "speed", &m.speed, n)?;
            let (is_torque, load) = one_of(
                &who,
                ("torque", m.torque.as_ref()),
                ("pressure_difference", m.pressure_difference.as_ref()),
                n,
            )?;
            let scale = if is_torque { 1.0 / d } else { 1.0 };
            let mut q = Vec::with_capacity(n);
            let mut p = Vec::with_capacity(n);
            for (&w, &l) in m.speed.iter().zip(load) {
                let dp = l * scale;
                let (flow, pressure) = if w > 0.0 {
                    (d * w, dp.max(0.0))
                } else if w < 0.0 {
                    (-d * w, (-dp).max(0.0))
                } else {
                    (0.0, 0.0)
                };
                q.push(flow);
                p.push(pressure);
            }
            Ok((q, p))
        }
    }
}

/// The pump demand of `actuators` sampled at `times` (s, >= 0, strictly increasing, at
/// least two), under the load-sensing `settings` (see the module docs).
pub fn from_actuators(
    times: &[f64],
    actuators: &[Actuator],
    settings: &LoadSensing,
) -> Result<PumpDemand> {
    settings.validate()?;
    check_times(times)?;
    if actuators.is_empty() {
        return Err(CoreError::invalid(
            "actuators",
            "give at least one actuator",
        ));
    }
    for (i, a) in actuators.iter().enumerate() {
        if a.name().is_empty() {
            return Err(CoreError::invalid(
                format!("actuators[{i}].name"),
                "must not be empty (it labels the report)",
            ));
        }
        if let Some(j) = actuators[..i].iter().position(|b| b.name() == a.name()) {
            return Err(CoreError::invalid(
                format!("{}.name", label(i, a.name())),
                format!("actuators[{j}] has the same name; each labels its own report row"),
            ));
        }
    }
    let n = times.len();
    let mut traces = Vec::with_capacity(actuators.len());
    for (i, a) in actuators.iter().enumerate() {
        let (mut q, mut p) = supplied(i, a, times)?;
        for j in 0..n {
            if q[j] <= settings.moving_flow {
                q[j] = 0.0;
                p[j] = 0.0;
            }
        }
        traces.push((q, p));
    }
    let mut pump_q = vec![0.0; n];
    let mut pump_p = vec![settings.standby(); n];
    for (q, p) in &traces {
        for j in 0..n {
            if q[j] > 0.0 {
                pump_q[j] += q[j];
                pump_p[j] = pump_p[j].max(p[j] + settings.margin);
            }
        }
    }
    let power: Vec<f64> = (0..n).map(|j| pump_p[j] * pump_q[j]).collect();
    let pump_energy = trapezoid(times, &power);
    let mut demands = Vec::with_capacity(actuators.len());
    let mut used = vec![0.0; n];
    let mut metered = vec![0.0; n];
    for (a, (q, p)) in actuators.iter().zip(traces) {
        for j in 0..n {
            used[j] = p[j] * q[j];
            metered[j] = (pump_p[j] - p[j]) * q[j];
        }
        demands.push(ActuatorDemand {
            name: a.name().to_string(),
            kind: a.kind(),
            energy_used: trapezoid(times, &used),
            metering_loss: trapezoid(times, &metered),
            peak_flow: q.iter().copied().fold(0.0, f64::max),
            peak_pressure: p.iter().copied().fold(0.0, f64::max),
            flows: q,
            pressures: p,
        });
    }
    let cycle = Cycle::with_pressures(times.to_vec(), pump_q, pump_p, Interpolation::Linear)?;
    Ok(PumpDemand {
        cycle,
        actuators: demands,
        pump_energy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs().max(1.0)
    }

    fn cylinder(force: f64, velocity: f64, n: usize) -> Actuator {
        Actuator::Cylinder(Cylinder {
            name: "boom".into(),
            piston_area: 2e-3,
            rod_area: 1e-3,
            force: vec![force; n],
            position: None,
            velocity: Some(vec![velocity; n]),
        })
    }

    #[test]
    fn an_extending_cylinder_takes_piston_flow_at_its_load_plus_the_margin() {
        let t = [0.0, 1.0, 2.0];
        let out = from_actuators(&t, &[cylinder(2e4, 0.1, 3)], &LoadSensing::default()).unwrap();
        let a = &out.actuators[0];
        assert!(a.flows.iter().all(|&q| close(q, 2e-4)));
        assert!(a.pressures.iter().all(|&p| close(p, 1e7)));
        assert!(out
            .cycle
            .pressures()
            .unwrap()
            .iter()
            .all(|&p| close(p, 1.15e7)));
        assert!(close(a.energy_used, 1e7 * 2e-4 * 2.0));
        assert!(close(a.metering_loss, 1.5e6 * 2e-4 * 2.0));
        assert!(close(out.pump_energy, a.energy_used + a.metering_loss));
    }

    #[test]
    fn a_retracting_cylinder_uses_the_rod_side_and_an_assisting_load_needs_no_pressure() {
        let t = [0.0, 1.0];
        let pulled = from_actuators(&t, &[cylinder(-5e3, -0.2, 2)], &LoadSensing::default());
        let a = &pulled.unwrap().actuators[0];
        assert!(close(a.flows[0], 2e-4) && close(a.pressures[0], 5e6));
        let lowered = from_actuators(&t, &[cylinder(5e3, -0.2, 2)], &LoadSensing::default());
        let out = lowered.unwrap();
        assert_eq!(out.actuators[0].pressures, vec![0.0, 0.0]);
        assert!(close(out.cycle.pressures().unwrap()[0], 1.5e6));
    }

    #[test]
    fn velocity_from_position_matches_numpy_gradient_on_uneven_times() {
        let t = [0.0, 0.1, 0.3, 0.6];
        let x: Vec<f64> = t.iter().map(|&s| s * s).collect();
        let v = gradient(&t, &x);
        // Second order in the interior: exact for a parabola.
        assert!(close(v[1], 0.2) && close(v[2], 0.6));
        assert!(close(v[0], 0.1) && close(v[3], 0.9));
    }

    #[test]
    fn nothing_moving_holds_the_standby_pressure() {
        let t = [0.0, 1.0];
        let settings = LoadSensing {
            standby_pressure: Some(2e6),
            ..LoadSensing::default()
        };
        let out = from_actuators(&t, &[cylinder(1e4, 0.0, 2)], &settings).unwrap();
        assert_eq!(out.cycle.flows(), &[0.0, 0.0]);
        assert_eq!(out.cycle.pressures().unwrap(), &[2e6, 2e6]);
        assert_eq!(out.pump_energy, 0.0);
    }

    #[test]
    fn bad_inputs_name_the_actuator_and_the_argument() {
        let t = [0.0, 1.0];
        let mut c = cylinder(1.0, 0.1, 2);
        if let Actuator::Cylinder(ref mut cyl) = c {
            cyl.rod_area = 3e-3;
        }
        let e = from_actuators(&t, &[c], &LoadSensing::default()).unwrap_err();
        assert!(
            e.to_string().contains("actuators[0] (\"boom\").rod_area"),
            "{e}"
        );
        let m = Actuator::Motor(Motor {
            name: "swing".into(),
            displacement: 1e-6,
            speed: vec![1.0, f64::NAN],
            torque: Some(vec![1.0, 1.0]),
            pressure_difference: None,
        });
        let e = from_actuators(&t, &[m], &LoadSensing::default()).unwrap_err();
        assert!(
            e.to_string().contains("actuators[0] (\"swing\").speed[1]"),
            "{e}"
        );
    }
}
