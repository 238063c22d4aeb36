//! Settings of a digital pump and how they are checked: the speed range, standby, vent
//! pressure, and (optionally) a list of the only speeds the drive can run.

use crate::demand::check_speed;
use crate::error::{require_non_negative, require_positive, CoreError, Result};

/// Settings of a digital pump, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalPumpConfig {
    /// Lowest and highest shaft speed, rad/s.
    pub speed_min: f64,
    pub speed_max: f64,
    /// Shaft speed with no demand (all units vented), rad/s.
    pub standby_speed: f64,
    /// Pressure rise across vented units, Pa. They discharge through their open on/off
    /// valves to tank; with the paper's valve (d = 46 mm, x = 1 mm) that costs a few kPa
    /// at full flow, so 0 Pa (tank pressure) is the default.
    pub vent_pressure: f64,
    /// `Some(speeds)`: only these shaft speeds are available (a stepped motor, or one
    /// speed for the fixed-speed digital pump); `None`: any speed in the range.
    pub speeds: Option<Vec<f64>>,
    /// Inertia of the pump's rotating parts and its coupling, kg·m², added to a drive's
    /// rotor in the plant's shaft dynamics (default [`DEFAULT_PUMP_INERTIA`]).
    pub inertia: f64,
}

/// Inertia of a pump's rotating parts and its coupling, kg·m²: a gear unit of this
/// size is of order 1e-4 kg·m² a section on data sheets; the coupling dominates.
pub const DEFAULT_PUMP_INERTIA: f64 = 0.002;

impl Default for DigitalPumpConfig {
    fn default() -> Self {
        let rpm = std::f64::consts::PI / 30.0;
        DigitalPumpConfig {
            speed_min: 500.0 * rpm,
            speed_max: 1700.0 * rpm,
            standby_speed: 1000.0 * rpm,
            vent_pressure: 0.0,
            speeds: None,
            inertia: DEFAULT_PUMP_INERTIA,
        }
    }
}

/// How the shaft speed is chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedMode {
    /// Solved per combination so that the delivered flow equals the demand.
    Continuous,
    /// The lowest listed speed (sorted, within the range) that delivers at least the
    /// demand; the excess goes over the relief valve.
    Discrete(Vec<f64>),
}

impl DigitalPumpConfig {
    /// Checks every setting, naming the offending one, and returns the speed mode.
    pub fn validate(&self) -> Result<SpeedMode> {
        check_speed("speed_min", self.speed_min)?;
        check_speed("speed_max", self.speed_max)?;
        if self.speed_max <= self.speed_min {
            return Err(CoreError::invalid(
                "speed_range",
                format!(
                    "maximum speed {} rad/s must exceed minimum speed {} rad/s",
                    self.speed_max, self.speed_min
                ),
            ));
        }
        check_speed("standby_speed", self.standby_speed)?;
        if self.standby_speed < self.speed_min * (1.0 - 1e-12)
            || self.standby_speed > self.speed_max * (1.0 + 1e-12)
        {
            return Err(CoreError::invalid(
                "standby_speed",
                format!(
                    "{} rad/s lies outside the speed range {}–{} rad/s",
                    self.standby_speed, self.speed_min, self.speed_max
                ),
            ));
        }
        require_non_negative("vent_pressure", self.vent_pressure)?;
        require_non_negative("inertia", self.inertia)?;
        Ok(match &self.speeds {
            None => SpeedMode::Continuous,
            Some(list) => {
                if list.is_empty() {
                    return Err(CoreError::invalid("speeds", "give at least one speed"));
                }
                for (i, &s) in list.iter().enumerate() {
                    require_positive(&format!("speeds[{i}]"), s)?;
                    if s < self.speed_min * (1.0 - 1e-12) || s > self.speed_max * (1.0 + 1e-12) {
                        return Err(CoreError::invalid(
                            format!("speeds[{i}]"),
                            format!(
                                "{s} rad/s lies outside the speed range {}–{} rad/s",
                                self.speed_min, self.speed_max
                            ),
                        ));
                    }
                }
                let mut kept = list.clone();
                kept.sort_by(f64::total_cmp);
                kept.dedup();
                SpeedMode::Discrete(kept)
            }
        })
    }

    /// The lowest and highest speed the pump can run at in its mode.
    pub(crate) fn speed_span(&self, mode: &SpeedMode) -> (f64, f64) {
        match mode {
            SpeedMode::Continuous => (self.speed_min, self.speed_max),
            SpeedMode::Discrete(s) => (s[0], s[s.len() - 1]),
        }
    }
}
