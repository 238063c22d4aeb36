//! What a demand may be: finite, non-negative, and within magnitudes beyond which powers
//! overflow (no hydraulic system comes near them).

use crate::error::{require_non_negative, CoreError, Result};

/// Highest load pressure of a demand, Pa (10 GPa: ten times the bulk modulus of oil).
pub const MAX_PRESSURE: f64 = 1e10;
/// Highest demanded flow, m³/s.
pub const MAX_FLOW: f64 = 1e3;
/// Highest shaft speed a pump may be given, rad/s (about 955 000 rpm).
pub const MAX_SPEED: f64 = 1e5;

/// How far past its data a pump's maps are trusted: pressures beyond this many times the
/// highest pressure the maps' data reach are errors, not extrapolation (a pressure in
/// bar read as MPa, or in Pa as bar, lands far beyond).
pub const DATA_MARGIN: f64 = 2.0;

/// The pressures a pump answers for: [`MAX_PRESSURE`] for any pump, and for one whose
/// maps come from data, [`DATA_MARGIN`] times the highest pressure of the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub pressure: f64,
    /// The highest pressure of the maps' data (None: maps without data, e.g. ideal).
    pub data_pressure: Option<f64>,
}

impl Limits {
    /// Only the physical magnitudes.
    pub const ANY: Limits = Limits {
        pressure: MAX_PRESSURE,
        data_pressure: None,
    };

    /// The limits of maps whose data reach `data_pressure` (Pa).
    pub fn of_data(data_pressure: Option<f64>) -> Limits {
        match data_pressure {
            Some(top) if top > 0.0 => Limits {
                pressure: (DATA_MARGIN * top).min(MAX_PRESSURE),
                data_pressure: Some(top),
            },
            _ => Limits::ANY,
        }
    }

    /// Whether a finite, non-negative demand lies within the limits.
    #[inline(always)]
    pub fn admits(&self, q: f64, p: f64) -> bool {
        (0.0..=MAX_FLOW).contains(&q) & (0.0..=self.pressure).contains(&p)
    }

    /// The magnitude checks of a demand; `index` names the array entry.
    pub fn check(&self, index: Option<usize>, q: f64, p: f64) -> Result<()> {
        let at = |name: &str| match index {
            Some(i) => format!("{name}[{i}]"),
            None => name.to_string(),
        };
        if q > MAX_FLOW {
            return Err(CoreError::invalid(
                at("q"),
                format!("{q:e} m³/s is beyond any hydraulic flow (at most {MAX_FLOW:e} m³/s)"),
            ));
        }
        if p > MAX_PRESSURE {
            return Err(CoreError::invalid(
                at("p"),
                format!("{p:e} Pa is beyond any hydraulic pressure (at most {MAX_PRESSURE:e} Pa)"),
            ));
        }
        if p > self.pressure {
            // Named only on failure: the check runs once per demand of every batch.
            return self.check_pressure(&at("p"), p);
        }
        Ok(())
    }

    /// Fails for a pressure `p` named `name` beyond the data's margin.
    pub fn check_pressure(&self, name: &str, p: f64) -> Result<()> {
        match self.data_pressure {
            Some(top) if p > self.pressure => Err(CoreError::invalid(
                name,
                format!(
                    "{p:e} Pa ({:.4} MPa) is more than {DATA_MARGIN} times the maps' data, \
                     which reach {:.4} MPa (a pressure in bar or kPa given as MPa or Pa?)",
                    p / 1e6,
                    top / 1e6
                ),
            )),
            _ => Ok(()),
        }
    }
}

/// A demand must be finite, non-negative and within [`MAX_FLOW`] and [`MAX_PRESSURE`].
pub fn check_demand(q: f64, p: f64) -> Result<()> {
    check_demand_within(&Limits::ANY, q, p)
}

/// [`check_demand`] within a pump's [`Limits`].
pub fn check_demand_within(limits: &Limits, q: f64, p: f64) -> Result<()> {
    require_non_negative("q", q)?;
    require_non_negative("p", p)?;
    limits.check(None, q, p)
}

/// The magnitude part of [`check_demand`]; `index` names the array entry.
pub fn check_demand_limits(index: Option<usize>, q: f64, p: f64) -> Result<()> {
    Limits::ANY.check(index, q, p)
}

/// Fails for a speed named `name` more than [`DATA_MARGIN`] times past the maps' data
/// (`data`: the lowest and highest speed of the data, rad/s).
pub fn check_speed_within(name: &str, omega: f64, data: Option<(f64, f64)>) -> Result<()> {
    let Some((lo, hi)) = data else {
        return Ok(());
    };
    let rpm = 30.0 / std::f64::consts::PI;
    if omega > DATA_MARGIN * hi || omega < lo / DATA_MARGIN {
        return Err(CoreError::invalid(
            name,
            format!(
                "{omega} rad/s ({:.0} rpm) is more than {DATA_MARGIN} times outside the maps' \
                 data, {:.0}–{:.0} rpm (speeds are rad/s: a speed in rpm given as rad/s?)",
                omega * rpm,
                lo * rpm,
                hi * rpm
            ),
        ));
    }
    Ok(())
}

/// Fails when a cycle's flows are beyond any use of a pump: more than 100 times its
/// greatest flow, which is a unit mistake (L/min read as m³/s), not a demand.
pub fn check_cycle_flow(cycle_max: f64, pump_max: f64) -> Result<()> {
    if pump_max > 0.0 && cycle_max > 100.0 * pump_max {
        return Err(CoreError::invalid(
            "cycle",
            format!(
                "flows up to {cycle_max:e} m³/s ({:.4} L/min) are {:.0} times the most this \
                 pump delivers ({:.4} L/min): flows in L/min given as m³/s?",
                cycle_max * 60_000.0,
                cycle_max / pump_max,
                pump_max * 60_000.0
            ),
        ));
    }
    Ok(())
}

/// A shaft speed named `name` must be finite, positive and at most [`MAX_SPEED`].
pub fn check_speed(name: &str, omega: f64) -> Result<f64> {
    crate::error::require_positive(name, omega)?;
    if omega > MAX_SPEED {
        return Err(CoreError::invalid(
            name,
            format!("{omega} rad/s is beyond any shaft (at most {MAX_SPEED} rad/s)"),
        ));
    }
    Ok(omega)
}
