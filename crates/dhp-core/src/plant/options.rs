//! What to simulate and how finely: the controller's settings ([`ControlSettings`]),
//! the output sampling, the motor lag and the drive's dynamics, and the integrator's
//! settings — each checked here, so every caller (Python, a Rust program, an FMU) gets
//! the same errors.

use super::integrator::Settings;
use crate::controller::ControlSettings;
use crate::cycle::Cycle;
use crate::error::{require_finite, require_positive, CoreError, Result};

/// Most samples a trace may hold.
const MAX_SAMPLES: f64 = 5e7;
/// Loosest relative tolerance that still resolves the valves' transients.
const MAX_RTOL: f64 = 0.1;

/// What to simulate and how finely.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// The controller's settings (period, margin, policy, speed during a commutation).
    pub control: ControlSettings,
    /// Output sampling period, s (default 0.01).
    pub output_period: f64,
    /// First-order motor time constant, s; `None`: the speed follows its command at once.
    pub motor_tau: Option<f64>,
    /// With a drive on the digital pump: `true` (default) simulates the shaft (the
    /// drive's and the pump's inertia, the drive's speed loop and torque limit,
    /// [`super::shaft`]); `false` keeps the ideal speed source and counts only the
    /// drive's losses.
    pub drive_dynamics: bool,
    pub integrator: Settings,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            control: ControlSettings::default(),
            output_period: 0.01,
            motor_tau: None,
            drive_dynamics: true,
            integrator: Settings::default(),
        }
    }
}

impl SimulationOptions {
    /// Checks every setting, naming the offending one and its valid range.
    pub fn validate(&self) -> Result<()> {
        self.control.validate()?;
        require_positive("output_period", self.output_period)?;
        if let Some(tau) = self.motor_tau {
            require_positive("motor_tau", tau)?;
        }
        self.integrator.validate()
    }

    /// [`Self::validate`] plus what depends on the cycle (the number of samples).
    pub fn validate_for(&self, cycle: &Cycle) -> Result<()> {
        self.validate()?;
        let span = cycle.duration();
        if span / self.output_period > MAX_SAMPLES {
            return Err(CoreError::invalid(
                "output_period",
                format!(
                    "{} s over a {span} s cycle is more than {MAX_SAMPLES:e} samples",
                    self.output_period
                ),
            ));
        }
        Ok(())
    }
}

impl Settings {
    /// Checks the integrator's settings, naming the offending one and its valid range.
    pub fn validate(&self) -> Result<()> {
        require_positive("rtol", self.rtol)?;
        if self.rtol > MAX_RTOL {
            return Err(CoreError::invalid(
                "rtol",
                format!(
                    "{} is too loose to resolve the valves: use at most {MAX_RTOL}",
                    self.rtol
                ),
            ));
        }
        require_positive("atol_scale", self.atol_scale)?;
        if let Some(h) = self.fixed_step {
            require_positive("fixed_step", h)?;
        }
        require_positive("max_step", self.max_step)?;
        require_positive("min_step", self.min_step)?;
        require_positive("max_steps_per_second", self.max_steps_per_second)?;
        require_finite("min_step", self.min_step)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_bad_setting_is_named() {
        let bad = |f: fn(&mut SimulationOptions)| {
            let mut o = SimulationOptions::default();
            f(&mut o);
            o.validate().unwrap_err().to_string()
        };
        assert!(bad(|o| o.control.control_period = 0.0).starts_with("control_period"));
        assert!(bad(|o| o.output_period = f64::NAN).starts_with("output_period"));
        assert!(bad(|o| o.control.switch_margin = 1.5).starts_with("switch_margin"));
        assert!(bad(|o| o.motor_tau = Some(-1.0)).starts_with("motor_tau"));
        assert!(bad(|o| o.integrator.rtol = 0.5).starts_with("rtol"));
        assert!(bad(|o| o.integrator.rtol = 0.0).starts_with("rtol"));
        assert!(bad(|o| o.integrator.atol_scale = f64::INFINITY).starts_with("atol_scale"));
        assert!(bad(|o| o.integrator.fixed_step = Some(0.0)).starts_with("fixed_step"));
        assert!(bad(|o| o.integrator.max_step = -1.0).starts_with("max_step"));
        assert!(SimulationOptions::default().validate().is_ok());
    }
}
