//! What a demand may be: finite, non-negative, and within magnitudes beyond which powers
//! overflow (no hydraulic system comes near them).

use crate::error::{require_non_negative, CoreError, Result};

/// Highest load pressure of a demand, Pa (10 GPa: ten times the bulk modulus of oil).
pub const MAX_PRESSURE: f64 = 1e10;
/// Highest demanded flow, m³/s.
pub const MAX_FLOW: f64 = 1e3;
/// Highest shaft speed a pump may be given, rad/s (about 955 000 rpm).
pub const MAX_SPEED: f64 = 1e5;

/// A demand must be finite, non-negative and within [`MAX_FLOW`] and [`MAX_PRESSURE`].
pub fn check_demand(q: f64, p: f64) -> Result<()> {
    require_non_negative("q", q)?;
    require_non_negative("p", p)?;
    check_demand_limits(None, q, p)
}

/// The magnitude part of [`check_demand`]; `index` names the array entry.
pub fn check_demand_limits(index: Option<usize>, q: f64, p: f64) -> Result<()> {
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
