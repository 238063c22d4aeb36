//! The digital pump's test circuit as a state-space system.
//!
//! Per unit i: flow source `ω·D_i − q_loss,i(ω, p_i)` into an outlet volume V_o at
//! pressure p_i, a check valve into the system volume V_s, and a normally-open on/off
//! valve to tank. The system volume discharges through the relief valve.
//! State: `[p_s, x_r, v_r, ω, I, ω_ref, (p_i, y_i, ẏ_i, c_i, ċ_i) for each unit]`: system
//! pressure, relief opening (m) and velocity, shaft speed, the drive's speed-loop integral
//! (N·m; constant without drive dynamics), the speed reference (rad/s: it steps, or
//! ramps at [`DigitalCircuit::speed_rate`] in a coordinated commutation), unit pressure, on/off spool (0 open … 1
//! closed) and velocity, check-valve opening (0 … 1) and velocity.
//!
//! Units resting vented (spool open on its stop, check valve shut, the shaft speed a
//! source held between control instants) are held out of the integration
//! ([`DigitalCircuit::held`]): their five states stand still, they cost the
//! right-hand side, the Jacobian and the iteration matrix nothing, and at a speed step
//! their outlet is put on its new quasi-steady pressure. On a pump of many units most
//! are vented, so the cost of a step follows the units that work.

use super::circuit::{end_stop, load_measures, project_pair, CircuitParams, Measures, STOP_BAND};
use super::integrator::System;
use super::shaft::{drive_power, Shaft};
use crate::cycle::load::Metering;
use crate::drive::Drive;
use crate::unit::FixedUnit;

pub const UNIT_STATES: usize = 5;
pub const DIGITAL_OFFSET: usize = 6;
/// Index of the drive's speed-loop integral in the state.
pub const SPEED_LOOP: usize = 4;
/// Index of the speed reference in the state.
pub const SPEED_REF: usize = 5;

/// The digital pump's circuit.
pub struct DigitalCircuit {
    pub units: Vec<FixedUnit>,
    pub params: CircuitParams,
    /// Commanded shaft speed (where the reference goes: it is there unless it ramps)
    /// and the motor time constant (None: the speed is ideal, a state that jumps at
    /// commands or ramps with the reference).
    pub speed_command: f64,
    /// The reference's slope, rad/s² (0: it holds; a ramp towards `speed_command`).
    pub speed_rate: f64,
    pub motor_tau: Option<f64>,
    /// Spool reference per unit (0 open, 1 closed) and the natural frequency it moves with.
    pub spool_ref: Vec<f64>,
    pub spool_wn: Vec<f64>,
    /// Units commanded active (for η_v).
    pub active: u32,
    /// A load-sensing load's metering orifice as set at the last control instant
    /// (closed for the relief-valve load).
    pub metering: Metering,
    /// The electric drive: its losses (and with `shaft`, its dynamics); None: an ideal
    /// source giving the shaft power.
    pub drive: Option<Drive>,
    /// The drive's speed loop and the shaft's inertia (None: the speed is a source).
    pub shaft: Option<Shaft>,
    /// Units held out of the integration (bit i): see [`Self::resting_vented`].
    pub held: u32,
}

impl DigitalCircuit {
    pub fn new(units: Vec<FixedUnit>, params: CircuitParams, motor_tau: Option<f64>) -> Self {
        let n = units.len();
        DigitalCircuit {
            units,
            spool_ref: vec![0.0; n],
            spool_wn: vec![params.on_off.natural_frequency_off; n],
            params,
            speed_command: 0.0,
            speed_rate: 0.0,
            motor_tau,
            active: 0,
            metering: Metering::default(),
            drive: None,
            shaft: None,
            held: 0,
        }
    }

    /// The units whose states do not move until an input changes (bit i), at state `y`
    /// with derivatives `f`: vented (the spool commanded open and resting on its stop),
    /// the check valve resting shut, below the system pressure, and the shaft speed a
    /// source held between control instants. Such a unit's outlet follows its flow
    /// through the open spool within ~10 ns, so its pressure is the quasi-steady value
    /// set at the last speed step ([`Self::settle_outlets`]) and stays there; it passes
    /// nothing into the system. Holding it keeps its five states, its flow-map calls and
    /// its block of the iteration matrix out of every step: on a pump of many units
    /// most are vented, and the plant's cost per step grows with the units that work.
    pub fn resting_vented(&self, y: &[f64], f: &[f64]) -> u32 {
        if self.motor_tau.is_some() || self.shaft.is_some() || self.speed_rate != 0.0 {
            return 0;
        }
        // Both valves travel 0 … 1: resting on the closed (spool: open) stop as
        // `end_stop` counts it.
        (0..self.units.len())
            .filter(|&i| {
                let b = DIGITAL_OFFSET + UNIT_STATES * i;
                self.spool_ref[i] == 0.0
                    && y[b + 1] <= STOP_BAND
                    && y[b + 3] <= STOP_BAND
                    && y[b] <= y[0]
                    && f[b + 1..b + UNIT_STATES].iter().all(|&d| d == 0.0)
            })
            .fold(0, |mask, i| mask | (1 << i))
    }

    /// Puts held unit `i`'s outlet on its quasi-steady pressure (what the integrator
    /// left it within its tolerance of). Returns the stored energy's change, J.
    pub fn settle_held(&self, i: usize, y: &mut [f64]) -> f64 {
        let pr = &self.params;
        let b = DIGITAL_OFFSET + UNIT_STATES * i;
        let p = y[b];
        let settled = self.vented_pressure(i, y[3], p);
        y[b] = settled;
        (settled * settled - p * p) * pr.unit_volume / (2.0 * pr.fluid.bulk_modulus)
    }

    /// The outlet pressure at which vented unit `i` (its spool resting open, its check
    /// valve shut) passes its whole flow at speed `omega` to tank, from `p`: Newton's
    /// method on the valve's law with the leakage's slope left out (five orders of
    /// magnitude below the valve's at a few hundred pascals), so one flow-map call per
    /// iterate; it contracts by that ratio and stops at 1e-12 of the pressure.
    fn vented_pressure(&self, i: usize, omega: f64, p: f64) -> f64 {
        let pr = &self.params;
        let rho = pr.fluid.density;
        let mut p = p;
        for _ in 0..8 {
            let excess = self.unit_flow(i, omega, p) - pr.on_off.flow(0.0, p, rho);
            let step = excess / pr.on_off.flow_slope(0.0, p, rho);
            if !step.is_finite() {
                break;
            }
            p += step;
            if step.abs() <= 1e-12 * p.abs().max(1.0) {
                break;
            }
        }
        p
    }

    /// The pump's shaft torque at state `y`, N·m: each unit's Δp·D plus its loss torque
    /// at its outlet pressure (vented units' drag included).
    pub fn pump_torque(&self, y: &[f64]) -> f64 {
        let omega = y[3];
        let mut torque = 0.0;
        for (i, unit) in self.units.iter().enumerate() {
            let pi = y[DIGITAL_OFFSET + UNIT_STATES * i];
            torque += pi * unit.displacement() + unit.loss_torque(omega, pi.max(0.0));
        }
        torque
    }

    /// The motor's torque at state `y`: the speed loop's (limited) output, or the pump's
    /// torque from an ideal source.
    pub fn motor_torque(&self, y: &[f64], pump_torque: f64) -> f64 {
        match &self.shaft {
            Some(shaft) => {
                shaft
                    .motor_torque(y[3], y[SPEED_REF], y[SPEED_LOOP], self.speed_rate)
                    .1
            }
            None => pump_torque,
        }
    }

    #[inline]
    fn unit_flow(&self, i: usize, omega: f64, p: f64) -> f64 {
        self.units[i].flow(omega, p.max(0.0))
    }

    /// Puts every outlet pressure that its open valves hold within microseconds back on
    /// that quasi-steady value, at the current spool and check-valve openings: what the
    /// outlet volume reaches a few of its time constants after an ideal speed jump,
    /// which changes each unit's flow at once. Returns the stored energy's change, J.
    ///
    /// An outlet volume behind an open check or on/off valve follows the unit's flow with
    /// the time constant V_o / (β·∂q_out/∂p_i): 4–12 µs through a check valve that is a
    /// fifth to fully open, ~10 ns through an open on/off valve, while the slowest of what
    /// follows, the check valve's ring, has a period of 5 ms. Only outlets whose time
    /// constant is below [`SLAVED_TAU`] are moved (a unit whose valves are both shut, or
    /// nearly, keeps its pressure: it has no quasi-steady value). The volume the outlets
    /// take up or give back, V_o·Δp_i/β, is taken from (given to) the system volume, so
    /// the oil is conserved; the stored energy it moves is what the check valves did not
    /// pass (passed) during the transient, and the caller books it against their loss.
    pub fn settle_outlets(&self, y: &mut [f64]) -> f64 {
        let pr = &self.params;
        let (beta, rho) = (pr.fluid.bulk_modulus, pr.fluid.density);
        let (vo, vs) = (pr.unit_volume, pr.system_volume);
        let stored = |p: f64, v: f64| p * p * v / (2.0 * beta);
        let (ps, omega) = (y[0], y[3]);
        let before: Vec<f64> = (0..self.units.len())
            .map(|i| y[DIGITAL_OFFSET + UNIT_STATES * i])
            .collect();
        // Twice: the oil the outlets take moves p_s (by ~V_o/V_s of their change), and
        // the outlets then settle again against the moved p_s (leaving ~1e-3 Pa).
        let mut ps_new = ps;
        for pass in 0..2 {
            let mut taken = 0.0;
            for (i, &p) in before.iter().enumerate() {
                let b = DIGITAL_OFFSET + UNIT_STATES * i;
                if self.held & (1 << i) != 0 {
                    // Its check valve rests shut: p_s does not move it.
                    if pass == 0 {
                        y[b] = self.vented_pressure(i, omega, y[b]);
                    }
                    taken += vo / beta * (y[b] - p);
                    continue;
                }
                let (spool, check) = (y[b + 1], y[b + 3]);
                let excess = |p: f64| {
                    self.unit_flow(i, omega, p)
                        - pr.check.flow(check, p - ps_new)
                        - pr.on_off.flow(spool, p, rho)
                };
                if let Some(settled) = slaved_root(excess, y[b], vo / beta) {
                    y[b] = settled;
                }
                taken += vo / beta * (y[b] - p);
            }
            ps_new = ps - beta / vs * taken;
        }
        y[0] = ps_new;
        let units: f64 = before
            .iter()
            .enumerate()
            .map(|(i, &p)| stored(y[DIGITAL_OFFSET + UNIT_STATES * i], vo) - stored(p, vo))
            .sum();
        units + stored(ps_new, vs) - stored(ps, vs)
    }

    pub fn measures(&self, y: &[f64]) -> Measures {
        let mut m = Measures::default();
        self.measure_into(y, &mut m);
        m
    }

    /// [`Self::measures`] into an existing buffer (no allocation in the step loop).
    pub fn measure_into(&self, y: &[f64], m: &mut Measures) {
        let pr = &self.params;
        let (ps, xr, omega) = (y[0], y[1], y[3]);
        let rho = pr.fluid.density;
        let mut unit_flows = std::mem::take(&mut m.unit_flows);
        unit_flows.clear();
        *m = Measures {
            stored: ps * ps * pr.system_volume / (2.0 * pr.fluid.bulk_modulus),
            unit_flows,
            ..Default::default()
        };
        load_measures(pr, &self.metering, ps, xr, m);
        for (i, unit) in self.units.iter().enumerate() {
            let b = DIGITAL_OFFSET + UNIT_STATES * i;
            let (pi, spool, check) = (y[b], y[b + 1], y[b + 3]);
            let q_check = pr.check.flow(check, pi - ps);
            let q_tank = pr.on_off.flow(spool, pi, rho);
            let p_eval = pi.max(0.0);
            let q_loss = unit.leakage_flow(omega, p_eval);
            let t_loss = unit.loss_torque(omega, p_eval);
            m.flow += q_check;
            m.unit_flows.push(q_check);
            m.pump_torque += pi * unit.displacement() + t_loss;
            m.power_in += (pi * unit.displacement() + t_loss) * omega;
            m.pump_loss += pi * q_loss + t_loss * omega;
            m.valve_loss += (pi - ps) * q_check + pi * q_tank;
            m.stored += pi * pi * pr.unit_volume / (2.0 * pr.fluid.bulk_modulus);
            m.pump_power_out += pi * (omega * unit.displacement() - q_loss);
            m.pump_power_theoretical += p_eval * omega * unit.displacement();
        }
        m.power_out = ps * m.flow;
        m.motor_torque = self.motor_torque(y, m.pump_torque);
        m.torque_limit = self.drive.as_ref().map_or(0.0, |d| d.limit().at(omega));
        let power = match &self.drive {
            Some(d) => drive_power(d, omega, m.motor_torque),
            // An ideal source gives the pump's shaft power, exactly.
            None => super::shaft::DrivePower {
                electrical: m.power_in,
                ..Default::default()
            },
        };
        (m.power_electrical, m.drive_loss, m.brake_power) =
            (power.electrical, power.loss, power.brake);
        m.kinetic = self.shaft.as_ref().map_or(0.0, |s| s.kinetic(omega));
    }
}

/// Largest time constant of an outlet volume that [`DigitalCircuit::settle_outlets`]
/// treats as instantaneous, s (a hundredth of the check valve's ring period).
pub const SLAVED_TAU: f64 = 5e-5;

/// The pressure where `excess` (inflow minus outflow of an outlet volume, decreasing in
/// the pressure) vanishes, starting from `p`, if the volume's time constant there,
/// `compliance / −excess'`, is below [`SLAVED_TAU`]: Newton's method kept inside a
/// bracket that bisection shrinks whenever a Newton step would leave it.
fn slaved_root(excess: impl Fn(f64) -> f64, p: f64, compliance: f64) -> Option<f64> {
    let slope = |p: f64| {
        let d = 1e-6 * p.abs().max(1e4);
        (excess(p + d) - excess(p - d)) / (2.0 * d)
    };
    let s0 = slope(p);
    // (A NaN slope fails `s0 < 0.0`.)
    if s0.partial_cmp(&0.0) != Some(std::cmp::Ordering::Less) || compliance / -s0 > SLAVED_TAU {
        return None;
    }
    let f0 = excess(p);
    if f0 == 0.0 {
        return Some(p);
    }
    // Bracket the root: step away from p in the direction Newton points until the sign flips.
    let mut step = (f0 / -s0).abs().max(1.0) * f0.signum();
    let (mut lo, mut hi) = (p, p);
    for _ in 0..60 {
        let q = p + step;
        if (excess(q) > 0.0) == (f0 > 0.0) {
            if f0 > 0.0 {
                lo = q
            } else {
                hi = q
            }
            step *= 2.0;
        } else {
            if f0 > 0.0 {
                hi = q
            } else {
                lo = q
            }
            break;
        }
    }
    if excess(lo) <= 0.0 || excess(hi) >= 0.0 {
        return None;
    }
    let mut x = p;
    for _ in 0..60 {
        let f = excess(x);
        if f > 0.0 {
            lo = x
        } else {
            hi = x
        }
        let s = slope(x);
        let newton = x - f / s;
        let next = if s < 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-9 * x.abs().max(1e3) {
            return Some(next);
        }
        x = next;
    }
    Some(x)
}

impl System for DigitalCircuit {
    fn dim(&self) -> usize {
        DIGITAL_OFFSET + UNIT_STATES * self.units.len()
    }

    fn rhs(&self, y: &[f64], dy: &mut [f64]) {
        let pr = &self.params;
        let rho = pr.fluid.density;
        let (ps, xr, vr, omega) = (y[0], y[1], y[2], y[3]);
        let beta = pr.fluid.bulk_modulus;
        let mut into_system = 0.0;
        let (cw, cz) = (pr.check.natural_frequency, pr.check.damping_ratio);
        for i in 0..self.units.len() {
            let b = DIGITAL_OFFSET + UNIT_STATES * i;
            if self.held & (1 << i) != 0 {
                // Its check valve rests shut: it passes nothing into the system.
                dy[b..b + UNIT_STATES].fill(0.0);
                continue;
            }
            let (pi, spool, spool_v, check, check_v) =
                (y[b], y[b + 1], y[b + 2], y[b + 3], y[b + 4]);
            let q_check = pr.check.flow(check, pi - ps);
            let q_tank = pr.on_off.flow(spool, pi, rho);
            into_system += q_check;
            dy[b] = beta / pr.unit_volume * (self.unit_flow(i, omega, pi) - q_check - q_tank);
            let (wn, z) = (self.spool_wn[i], pr.on_off.damping_ratio);
            let a = wn * wn * (self.spool_ref[i] - spool) - 2.0 * z * wn * spool_v;
            (dy[b + 1], dy[b + 2]) = end_stop(spool, spool_v, a, 0.0, 1.0);
            let target = pr.check.static_opening(pi - ps);
            let a = cw * cw * (target - check) - 2.0 * cz * cw * check_v;
            (dy[b + 3], dy[b + 4]) = end_stop(check, check_v, a, 0.0, 1.0);
        }
        let out_of_system = pr.relief.flow(xr, ps, rho) + self.metering.flow(ps);
        dy[0] = beta / pr.system_volume * (into_system - out_of_system);
        let a = pr.relief.acceleration(ps, xr, vr);
        (dy[1], dy[2]) = end_stop(xr, vr, a, 0.0, pr.relief.max_opening);
        let reference = (y[SPEED_REF], self.speed_rate);
        (dy[3], dy[SPEED_LOOP]) = match (&self.shaft, self.motor_tau) {
            (Some(shaft), _) => {
                let load = self.pump_torque(y);
                shaft.derivatives(omega, reference, y[SPEED_LOOP], load)
            }
            (None, Some(tau)) => ((reference.0 - omega) / tau, 0.0),
            // The ideal source is the reference.
            (None, None) => (self.speed_rate, 0.0),
        };
        dy[SPEED_REF] = self.speed_rate;
    }

    fn inert(&self, j: usize) -> bool {
        if j >= DIGITAL_OFFSET {
            return self.held & (1 << ((j - DIGITAL_OFFSET) / UNIT_STATES)) != 0;
        }
        // A held reference is a constant (its row is zero); the ideal source's speed
        // is the reference itself.
        (j == SPEED_LOOP && self.shaft.is_none())
            || (j == SPEED_REF
                && (self.speed_rate == 0.0 || self.shaft.is_none() && self.motor_tau.is_none()))
    }

    fn error_dim(&self) -> usize {
        // The reference moves exactly (a constant slope): no error of its own.
        self.dim() - 1
    }

    fn atol(&self, i: usize) -> f64 {
        match i {
            0 => 10.0,
            1 => 1e-9,
            2 => 1e-6,
            3 => 1e-6,
            SPEED_LOOP => 1e-3,
            SPEED_REF => 1e-6,
            _ => match (i - DIGITAL_OFFSET) % UNIT_STATES {
                0 => 10.0,
                1 | 3 => 1e-6,
                // Valve velocities (opening fraction per second): 1e-2 keeps the
                // check valve's 200 Hz ring as accurate relative to the rtol-1e-6
                // answer as 1e-3 did (energies within 5e-6, valve loss within 2e-4 on
                // the paper and random cycles: benches/RESULTS.md 2026-12-21) in 60 %
                // of the steps; 1e-1 starts to move the valve loss.
                _ => 1e-2,
            },
        }
    }

    fn project(&self, y: &mut [f64]) {
        project_pair(y, 1, 0.0, self.params.relief.max_opening);
        for i in 0..self.units.len() {
            let b = DIGITAL_OFFSET + UNIT_STATES * i;
            project_pair(y, b + 1, 0.0, 1.0);
            project_pair(y, b + 3, 0.0, 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::gear_unit;
    use crate::plant::arrow::ArrowLu;
    use nalgebra::DMatrix;

    /// After a speed step, settling the outlets puts every unit whose valves hold its
    /// pressure on the flow balance of its outlet volume (dp_i/dt ≈ 0), leaves a unit with
    /// both valves shut alone, conserves the oil (Σ V·Δp/β = 0 over all volumes) and
    /// reports the stored energy's change.
    #[test]
    fn settling_the_outlets_balances_their_flows_and_conserves_oil() {
        let units: Vec<FixedUnit> = [4.0, 5.5, 8.0].iter().map(|&cc| gear_unit(cc)).collect();
        let circuit = DigitalCircuit::new(units, CircuitParams::paper(10e6), None);
        let n = circuit.dim();
        let mut y = vec![0.0; n];
        (y[0], y[3]) = (12e6, 150.0);
        // Unit 0 active, check partly open; unit 1 vented; unit 2 with both valves shut.
        let b = |i: usize| DIGITAL_OFFSET + UNIT_STATES * i;
        (y[b(0)], y[b(0) + 1], y[b(0) + 3]) = (12.21e6, 1.0, 0.3);
        (y[b(1)], y[b(1) + 1]) = (2e3, 0.0);
        (y[b(2)], y[b(2) + 1], y[b(2) + 3]) = (12.1e6, 1.0, 0.0);
        let before = y.clone();
        let stored = |y: &[f64]| circuit.measures(y).stored;
        let moved = circuit.settle_outlets(&mut y);
        assert!((moved - (stored(&y) - stored(&before))).abs() < 1e-12);
        let pr = &circuit.params;
        let compliance = |v: f64| v / pr.fluid.bulk_modulus;
        let taken: f64 = (0..3)
            .map(|i| compliance(pr.unit_volume) * (y[b(i)] - before[b(i)]))
            .sum();
        let given = compliance(pr.system_volume) * (before[0] - y[0]);
        // To the rounding of p_s (12 MPa in f64: 2e-9 Pa).
        assert!(
            (taken - given).abs() < 1e-3 * taken.abs(),
            "{taken} vs {given}"
        );
        let mut f = vec![0.0; n];
        circuit.rhs(&y, &mut f);
        for i in 0..2 {
            assert!(y[b(i)] != before[b(i)], "unit {i} moved");
            // Inflow − outflow vanishes to 1e-7 of the unit's flow (what is left: p_s moved
            // by the second pass, ~1e-2 Pa here, after a 45 kPa settling).
            let imbalance = f[b(i)] * compliance(pr.unit_volume);
            assert!(
                imbalance.abs() < 1e-7 * 150.0 * circuit.units[i].displacement(),
                "unit {i}: {imbalance} m³/s"
            );
        }
        assert_eq!(y[b(2)], before[b(2)]);
        // The vented unit held out of the integration settles to the same pressure
        // through its own solve (the valve's law inverted by Newton's method).
        let mut held = DigitalCircuit::new(circuit.units.clone(), circuit.params.clone(), None);
        held.held = 0b010;
        let mut y_held = before.clone();
        held.settle_outlets(&mut y_held);
        let settled = y[b(1)];
        assert!(
            (y_held[b(1)] - settled).abs() <= 1e-9 * settled,
            "{} vs {settled}",
            y_held[b(1)]
        );
        assert!((y_held[0] - y[0]).abs() <= 1e-9 * y[0]);
    }

    /// The integrator factorises the digital circuit block-wise only if its Jacobian is
    /// an arrow (units coupled through p_s, the relief spool and ω alone): check that at
    /// states where every valve law is active, with a motor lag so ω is a live state.
    #[test]
    fn digital_jacobian_is_a_block_arrow() {
        let units: Vec<FixedUnit> = [4.0, 5.5, 8.0, 11.0]
            .iter()
            .map(|&cc| gear_unit(cc))
            .collect();
        let mut circuit = DigitalCircuit::new(units, CircuitParams::paper(10e6), Some(0.05));
        circuit.speed_command = 140.0;
        circuit.spool_ref = vec![1.0, 0.0, 1.0, 0.3];
        let n = circuit.dim();
        for (k, &ps) in [10.2e6, 3e5, 14e6].iter().enumerate() {
            let mut y = vec![0.0; n];
            (y[0], y[1], y[2], y[3]) = (ps, 2e-4, 1e-3, 120.0 + k as f64);
            for i in 0..circuit.units.len() {
                let b = DIGITAL_OFFSET + UNIT_STATES * i;
                let spread = i as f64 / 4.0;
                y[b] = ps + (spread + 0.3) * 1e6; // check valves passing
                (y[b + 1], y[b + 2]) = (0.2 + 0.6 * spread, 0.5 - spread);
                (y[b + 3], y[b + 4]) = (0.1 + 0.8 * spread, spread - 0.4);
            }
            let mut f = vec![0.0; n];
            circuit.rhs(&y, &mut f);
            let mut jac = DMatrix::zeros(n, n);
            let mut fp = vec![0.0; n];
            for j in 0..n {
                let mut yp = y.clone();
                yp[j] += 1e-6 * y[j].abs().max(1e-3);
                circuit.rhs(&yp, &mut fp);
                for i in 0..n {
                    jac[(i, j)] = (fp[i] - f[i]) / (yp[j] - y[j]);
                }
            }
            assert!(
                ArrowLu::<DIGITAL_OFFSET, UNIT_STATES>::fits(&jac),
                "state {k}"
            );
            // …and the coupling is real: p_s feels every unit, every unit feels p_s.
            for i in 0..circuit.units.len() {
                let b = DIGITAL_OFFSET + UNIT_STATES * i;
                assert!(
                    jac[(0, b)] != 0.0 && jac[(b, 0)] != 0.0,
                    "unit {i}, state {k}"
                );
            }
        }
    }
}
