//! The variable-displacement pump's test circuit as a state-space system:
//! `ω·ε·D − q_loss(ω, p_s, ε)` straight into the system volume, discharging through the
//! relief valve; swash plate `τ·ε̇ = ε_ref − ε` (Eq. 10). State: `[p_s, x_r, v_r, ε]`.

use super::circuit::{end_stop, load_measures, project_pair, CircuitParams, Measures};
use super::integrator::System;
use super::shaft::drive_power;
use crate::cycle::load::Metering;
use crate::drive::Drive;
use crate::unit::VariableUnit;

/// The variable-displacement pump's circuit.
pub struct VariableCircuit {
    pub unit: VariableUnit,
    pub params: CircuitParams,
    pub speed: f64,
    pub tau: f64,
    pub fraction_ref: f64,
    /// A load-sensing load's metering orifice (see [`super::digital_circuit`]).
    pub metering: Metering,
    /// The motor at its fixed speed (on the grid, it holds the speed within its slip):
    /// its losses count, its inertia does not at constant speed. None: an ideal source.
    pub drive: Option<Drive>,
}

pub const VARIABLE_STATES: usize = 4;

impl VariableCircuit {
    pub fn measures(&self, y: &[f64]) -> Measures {
        let pr = &self.params;
        let (ps, xr, eps) = (y[0], y[1], y[3]);
        let omega = self.speed;
        let d = self.unit.max_displacement();
        let p_eval = ps.max(0.0);
        let flow = self.unit.flow(omega, p_eval, eps);
        let q_loss = self.unit.leakage_flow(omega, p_eval, eps);
        let t_loss = self.unit.loss_torque(omega, p_eval, eps);
        let mut m = Measures {
            flow,
            power_in: (ps * eps * d + t_loss) * omega,
            power_out: ps * flow,
            pump_loss: ps * q_loss + t_loss * omega,
            valve_loss: 0.0,
            stored: ps * ps * pr.system_volume / (2.0 * pr.fluid.bulk_modulus),
            pump_power_out: ps * flow,
            pump_power_theoretical: p_eval * omega * eps * d,
            unit_flows: vec![flow],
            ..Default::default()
        };
        load_measures(pr, &self.metering, ps, xr, &mut m);
        m.pump_torque = ps * eps * d + t_loss;
        m.motor_torque = m.pump_torque;
        m.torque_limit = self.drive.as_ref().map_or(0.0, |d| d.limit().at(omega));
        m.power_electrical = m.power_in;
        if let Some(drive) = &self.drive {
            let power = drive_power(drive, omega, m.motor_torque);
            (m.power_electrical, m.drive_loss, m.brake_power) =
                (power.electrical, power.loss, power.brake);
        }
        m
    }
}

impl System for VariableCircuit {
    fn dim(&self) -> usize {
        VARIABLE_STATES
    }

    fn rhs(&self, y: &[f64], dy: &mut [f64]) {
        let pr = &self.params;
        let (ps, xr, vr, eps) = (y[0], y[1], y[2], y[3]);
        let q = self.unit.flow(self.speed, ps.max(0.0), eps.clamp(0.0, 1.0));
        dy[0] = pr.fluid.bulk_modulus / pr.system_volume
            * (q - pr.relief.flow(xr, ps, pr.fluid.density) - self.metering.flow(ps));
        let a = pr.relief.acceleration(ps, xr, vr);
        (dy[1], dy[2]) = end_stop(xr, vr, a, 0.0, pr.relief.max_opening);
        dy[3] = (self.fraction_ref - eps) / self.tau;
    }

    fn atol(&self, i: usize) -> f64 {
        [10.0, 1e-9, 1e-6, 1e-7][i]
    }

    fn project(&self, y: &mut [f64]) {
        project_pair(y, 1, 0.0, self.params.relief.max_opening);
        y[3] = y[3].clamp(0.0, 1.0);
    }
}
