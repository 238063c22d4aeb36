//! The digital pump's test circuit as a state-space system.
//!
//! Per unit i: flow source `ω·D_i − q_loss,i(ω, p_i)` into an outlet volume V_o at
//! pressure p_i, a check valve into the system volume V_s, and a normally-open on/off
//! valve to tank. The system volume discharges through the relief valve.
//! State: `[p_s, x_r, v_r, ω, (p_i, y_i, ẏ_i, c_i, ċ_i) for each unit]`: system pressure,
//! relief opening (m) and velocity, shaft speed, unit pressure, on/off spool (0 open … 1
//! closed) and velocity, check-valve opening (0 … 1) and velocity.

use super::circuit::{end_stop, load_measures, project_pair, CircuitParams, Measures};
use super::integrator::System;
use crate::load::Metering;
use crate::unit::FixedUnit;

pub const UNIT_STATES: usize = 5;
pub const DIGITAL_OFFSET: usize = 4;

/// The digital pump's circuit.
pub struct DigitalCircuit {
    pub units: Vec<FixedUnit>,
    pub params: CircuitParams,
    /// Commanded shaft speed and the motor time constant (None: the speed is ideal and
    /// held as a state that only jumps at commands).
    pub speed_command: f64,
    pub motor_tau: Option<f64>,
    /// Spool reference per unit (0 open, 1 closed) and the natural frequency it moves with.
    pub spool_ref: Vec<f64>,
    pub spool_wn: Vec<f64>,
    /// Units commanded active (for η_v).
    pub active: u32,
    /// A load-sensing load's metering orifice as set at the last control instant
    /// (closed for the relief-valve load).
    pub metering: Metering,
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
            motor_tau,
            active: 0,
            metering: Metering::default(),
        }
    }

    #[inline]
    fn unit_flow(&self, i: usize, omega: f64, p: f64) -> f64 {
        self.units[i].flow(omega, p.max(0.0))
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
            m.power_in += (pi * unit.displacement() + t_loss) * omega;
            m.pump_loss += pi * q_loss + t_loss * omega;
            m.valve_loss += (pi - ps) * q_check + pi * q_tank;
            m.stored += pi * pi * pr.unit_volume / (2.0 * pr.fluid.bulk_modulus);
            m.pump_power_out += pi * (omega * unit.displacement() - q_loss);
            m.pump_power_theoretical += p_eval * omega * unit.displacement();
        }
        m.power_out = ps * m.flow;
    }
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
        dy[3] = match self.motor_tau {
            Some(tau) => (self.speed_command - omega) / tau,
            None => 0.0,
        };
    }

    fn atol(&self, i: usize) -> f64 {
        match i {
            0 => 10.0,
            1 => 1e-9,
            2 => 1e-6,
            3 => 1e-6,
            _ => match (i - DIGITAL_OFFSET) % UNIT_STATES {
                0 => 10.0,
                1 | 3 => 1e-6,
                _ => 1e-3,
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
