//! Representative units for tests, benchmarks and examples: Wilson-form losses
//! (laminar leakage ∝ Δp, viscous and Coulomb drag) on the shipped catalog's grid
//! (17 speeds from 400 to 2000 rpm × 26 pressures from 0 to 25 MPa). The coefficients
//! are those `dhp.synth` uses for the AZPW-type gear series.

use crate::grid::{Axis, Grid2};
use crate::unit::FixedUnit;

const RPM: f64 = std::f64::consts::PI / 30.0;

/// A gear unit of `cc` cm³/rev.
pub fn gear_unit(cc: f64) -> FixedUnit {
    let d = cc * 1e-6 / (2.0 * std::f64::consts::PI);
    let speed = Axis::uniform("speed", 400.0 * RPM, 2000.0 * RPM, 17).expect("valid axis");
    let pressure = Axis::uniform("pressure", 0.0, 25e6, 26).expect("valid axis");
    let (mut leak, mut torque) = (vec![], vec![]);
    for &w in speed.nodes() {
        for &p in pressure.nodes() {
            leak.push(p / 0.026 * (6.8e-9 * d + 4.3e-15));
            torque.push(0.026 * w * (6.0e4 * d + 0.025) + p * 0.21 * d + 0.35);
        }
    }
    FixedUnit::new(
        d,
        Grid2::new("leakage", speed.clone(), pressure.clone(), leak).expect("sized grid"),
        Grid2::new("torque_loss", speed, pressure, torque).expect("sized grid"),
    )
    .expect("non-negative losses")
}
