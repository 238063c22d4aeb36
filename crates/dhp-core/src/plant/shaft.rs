//! The shaft between the electric drive and the pump: its inertia, the drive's speed
//! controller, and the electrical power the drive draws.
//!
//! J·dω/dt = T_m − T_pump, with J the rotor's and the pump's inertia. The drive's speed
//! loop is a PI controller on the speed error e = ω_ref − ω, its output limited to the
//! drive's torque limit ±T_max(ω):
//!
//!   T_m = clamp(K_p·e + I, −T_max, T_max),   dI/dt = K_i·e + (T_m − (K_p·e + I))/T_t
//!
//! tuned from the loop's bandwidth ω_c: K_p = J·ω_c (the plant J·s then crosses over at
//! ω_c), K_i = K_p·ω_c/4 (the PI zero a quarter of the crossover below it, a phase margin
//! of ~76°), and back-calculation anti-windup with tracking time T_t = 1/ω_c: while the
//! torque is limited, the integral follows the limit instead of winding up, so the speed
//! does not overshoot once it comes off it.
//!
//! Without dynamics (an ideal speed source) the drive gives exactly the pump's torque at
//! the commanded speed; either way the drive draws P_e = ω·T_m + L(ω, T_m), and what a
//! braking drive returns (P_e < 0) reaches the grid only if it is regenerative, else a
//! brake resistor burns it.

use crate::drive::{Drive, TorqueLimit};
use crate::error::{require_non_negative, require_positive, Result};

/// The drive's speed loop and the shaft it turns.
#[derive(Debug, Clone)]
pub struct Shaft {
    /// The drive's torque limit (its losses are the circuit's drive's).
    limit: TorqueLimit,
    /// Total inertia (rotor and pump), kg·m².
    pub inertia: f64,
    kp: f64,
    ki: f64,
    /// 1 / tracking time of the anti-windup.
    tracking: f64,
}

/// The drive's power at a state: (electrical drawn, loss, braking power burnt), W.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DrivePower {
    pub electrical: f64,
    pub loss: f64,
    pub brake: f64,
}

impl Shaft {
    /// `drive` on a shaft with the pump's inertia `pump_inertia` (kg·m², >= 0), its
    /// speed loop closed at the drive's bandwidth.
    pub fn new(drive: &Drive, pump_inertia: f64) -> Result<Self> {
        require_non_negative("inertia", pump_inertia)?;
        let bandwidth = drive.speed_bandwidth();
        require_positive("speed_bandwidth", bandwidth)?;
        let inertia = drive.inertia() + pump_inertia;
        require_positive("inertia (the drive's and the pump's)", inertia)?;
        let kp = inertia * bandwidth;
        Ok(Shaft {
            limit: drive.limit().clone(),
            inertia,
            kp,
            ki: kp * bandwidth / 4.0,
            tracking: bandwidth,
        })
    }

    /// The unlimited and the limited motor torque at speed `omega` for reference
    /// `reference`, integral `integral` and the reference's slope `slope` (rad/s²),
    /// whose torque J·slope the loop feeds forward (a ramped reference is then tracked
    /// without the PI's lag; 0 for a reference that steps or holds).
    #[inline]
    pub fn motor_torque(
        &self,
        omega: f64,
        reference: f64,
        integral: f64,
        slope: f64,
    ) -> (f64, f64) {
        let wanted = self.kp * (reference - omega) + integral + self.inertia * slope;
        let limit = self.limit.at(omega);
        (wanted, wanted.clamp(-limit, limit))
    }

    /// (dω/dt, dI/dt) against the pump's torque `pump_torque`, the reference moving at
    /// `slope` rad/s².
    #[inline]
    pub fn derivatives(
        &self,
        omega: f64,
        (reference, slope): (f64, f64),
        integral: f64,
        pump_torque: f64,
    ) -> (f64, f64) {
        let (wanted, torque) = self.motor_torque(omega, reference, integral, slope);
        let d_omega = (torque - pump_torque) / self.inertia;
        let d_integral = self.ki * (reference - omega) + (torque - wanted) * self.tracking;
        (d_omega, d_integral)
    }

    /// The integral that holds `pump_torque` at zero speed error (a settled start).
    pub fn settled_integral(&self, pump_torque: f64) -> f64 {
        pump_torque
    }

    /// The reference's slopes (rad/s², up, down) that the drive can follow at `omega`
    /// against the pump's torque `pump_torque`, with a share `headroom` of the torque
    /// left to the speed loop: up, what the torque limit leaves above the load; down,
    /// with a drive that cannot regenerate, what the load's own torque brakes (the
    /// motor's torque stays positive, so no power reaches a brake resistor: the rotor's
    /// kinetic energy goes into the pump's flow), else what the limit brakes besides.
    pub fn slopes(
        &self,
        omega: f64,
        pump_torque: f64,
        regenerative: bool,
        headroom: f64,
    ) -> (f64, f64) {
        let limit = self.limit.at(omega);
        let load = pump_torque.max(0.0);
        let use_share = 1.0 - headroom;
        let up = use_share * (limit - load).max(0.0) / self.inertia;
        let down = match regenerative {
            true => use_share * (limit + load) / self.inertia,
            false => use_share * load / self.inertia,
        };
        (up, down)
    }

    /// The speed loop's bandwidth, rad/s.
    pub fn bandwidth(&self) -> f64 {
        self.tracking
    }

    /// Kinetic energy of the shaft at `omega`, J.
    pub fn kinetic(&self, omega: f64) -> f64 {
        0.5 * self.inertia * omega * omega
    }
}

/// What `drive` draws giving `torque` at `omega`.
#[inline]
pub fn drive_power(drive: &Drive, omega: f64, torque: f64) -> DrivePower {
    let loss = drive.loss_power(omega, torque);
    let power = omega * torque + loss;
    let (electrical, brake) = if drive.is_regenerative() || power >= 0.0 {
        (power, 0.0)
    } else {
        (0.0, -power)
    };
    DrivePower {
        electrical,
        loss,
        brake,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::induction_drive;

    #[test]
    fn the_loop_settles_on_the_reference_without_overshoot_past_the_limit() {
        // Explicit Euler at 10 µs (far below 1/ω_c) on a constant load of 30 N·m: from
        // 100 to 150 rad/s the torque saturates at the limit, then the speed settles on
        // the reference; anti-windup keeps the overshoot within a percent.
        let shaft = Shaft::new(&induction_drive(), 0.01).unwrap();
        let (mut w, mut i) = (100.0, shaft.settled_integral(30.0));
        let mut peak: f64 = 0.0;
        let mut saturated = false;
        let h = 1e-5;
        for _ in 0..50_000 {
            let (wanted, torque) = shaft.motor_torque(w, 150.0, i, 0.0);
            saturated |= wanted != torque;
            let (dw, di) = shaft.derivatives(w, (150.0, 0.0), i, 30.0);
            w += h * dw;
            i += h * di;
            peak = peak.max(w);
        }
        assert!(saturated, "a 50 rad/s step must hit the torque limit");
        assert!((w - 150.0).abs() < 1e-3, "settled at {w}");
        assert!(peak < 151.5, "overshoot to {peak}");
        assert!(
            (i - 30.0).abs() < 1e-3,
            "the integral carries the load: {i}"
        );
    }

    #[test]
    fn braking_power_is_burnt_unless_regenerative() {
        let drive = induction_drive();
        let p = drive_power(&drive, 150.0, -40.0);
        assert_eq!(p.electrical, 0.0);
        let expected = 150.0 * 40.0 - drive.loss_power(150.0, 40.0);
        assert!((p.brake - expected).abs() < 1e-9);
        let p = drive_power(&drive, 150.0, 40.0);
        assert!((p.electrical - 6000.0 - drive.loss_power(150.0, 40.0)).abs() < 1e-9);
        assert_eq!(p.brake, 0.0);
    }
}
