//! Representative units for tests, benchmarks and examples: Wilson-form losses
//! (laminar leakage ∝ Δp, viscous and Coulomb drag) on the shipped catalog's grid
//! (17 speeds from 400 to 2000 rpm × 26 pressures from 0 to 25 MPa). The coefficients
//! are `dhp.synth`'s for the AZPW-type gear series, read from their one source,
//! `python/dhp/synth/loss_models.toml`, embedded at compile time.

use crate::grid::{Axis, Grid2};
use crate::unit::FixedUnit;

const RPM: f64 = std::f64::consts::PI / 30.0;

/// `dhp.synth`'s loss models, the file it reads them from.
const LOSS_MODELS: &str = include_str!("../../../python/dhp/synth/loss_models.toml");

/// Coefficient `key` of family `family` in [`LOSS_MODELS`] (its `[family]` section of
/// `key = number` lines; a coefficient not given is 0, as in `dhp.synth`).
pub fn loss_coefficient(family: &str, key: &str) -> f64 {
    let mut section = "";
    for line in LOSS_MODELS.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = name.trim();
        } else if let Some((k, v)) = line.split_once('=') {
            if section == family && k.trim() == key {
                return v.trim().parse().expect("a number in loss_models.toml");
            }
        }
    }
    0.0
}

/// A gear unit of `cc` cm³/rev.
pub fn gear_unit(cc: f64) -> FixedUnit {
    let c = |key| loss_coefficient("azpw", key);
    let (mu, c_s, k_s, c_v, k_v, c_f, t_0) = (
        c("mu"),
        c("c_s"),
        c("k_s"),
        c("c_v"),
        c("k_v"),
        c("c_f"),
        c("t_0"),
    );
    let d = cc * 1e-6 / (2.0 * std::f64::consts::PI);
    let speed = Axis::uniform("speed", 400.0 * RPM, 2000.0 * RPM, 17).expect("valid axis");
    let pressure = Axis::uniform("pressure", 0.0, 25e6, 26).expect("valid axis");
    let (mut leak, mut torque) = (vec![], vec![]);
    for &w in speed.nodes() {
        for &p in pressure.nodes() {
            leak.push(p / mu * (c_s * d + k_s));
            torque.push(mu * w * (c_v * d + k_v) + p * c_f * d + t_0);
        }
    }
    FixedUnit::new(
        d,
        Grid2::new("leakage", speed.clone(), pressure.clone(), leak).expect("sized grid"),
        Grid2::new("torque_loss", speed, pressure, torque).expect("sized grid"),
    )
    .expect("non-negative losses")
}

/// A motor-and-inverter drive of about 7.5 kW rated (48 N·m at 1475 rpm): constant
/// (inverter standby, magnetising), friction ∝ ω, iron and windage ∝ ω², copper ∝ T²
/// and inverter conduction ∝ T, over 0–2000 rpm × 0–120 N·m; torque limit 96 N·m to
/// 1475 rpm, then constant power.
pub fn induction_drive() -> crate::drive::Drive {
    use crate::drive::{Drive, TorqueLimit};
    let speed = Axis::uniform("speed", 0.0, 2000.0 * RPM, 21).expect("valid axis");
    let torque = Axis::uniform("torque", 0.0, 120.0, 25).expect("valid axis");
    let mut loss = vec![];
    for &w in speed.nodes() {
        for &t in torque.nodes() {
            loss.push(120.0 + 0.9 * w + 2.0e-3 * w * w + 0.17 * t * t + 2.5 * t);
        }
    }
    let grid = Grid2::new("loss", speed, torque, loss).expect("sized grid");
    let base = 1475.0 * RPM;
    let speeds: Vec<f64> = (0..=6).map(|k| base * (1.0 + 0.1 * k as f64)).collect();
    let torques = speeds.iter().map(|&w| 96.0 * base / w).collect();
    let limit = TorqueLimit::new(speeds, torques).expect("valid limit");
    Drive::new(grid, limit, 0.04, false).expect("non-negative losses")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gear_coefficients_are_read_from_synth_s_file() {
        assert_eq!(loss_coefficient("azpw", "c_s"), 6.8e-9);
        assert_eq!(loss_coefficient("azpw", "t_0"), 0.35);
        assert_eq!(loss_coefficient("a10vo", "c_h_eps"), 6.0e-9);
        assert_eq!(loss_coefficient("azpw", "c_h_eps"), 0.0);
        // The unit at 1500 rpm, 10 MPa, as the formula gives it by hand.
        let u = gear_unit(8.0);
        let (d, w, p) = (8e-6 / (2.0 * std::f64::consts::PI), 1500.0 * RPM, 10e6);
        let leak = p / 0.026 * (6.8e-9 * d + 4.3e-15);
        assert!((u.leakage_flow(w, p) - leak).abs() <= 1e-12 * leak);
    }
}
