//! Pump units: a displacement and its loss maps, evaluated per the paper's Eq. 1–3.
//!
//! Maps hold loss quantities, not efficiencies: leakage flow `q_loss` (m³/s) and loss
//! torque `T_loss` (N·m). Both stay finite at zero pressure, where a vented unit still
//! drags the shaft. Real flow `q = ω·D − q_loss`, real torque `T = Δp·D + T_loss`.
//!
//! Efficiencies follow the conventions of [`crate::point::Efficiency`] (no NaN ever).

use crate::error::{require_positive, CoreError, Result};
use crate::grid::{Grid2, Grid3};
use crate::point::Efficiency;

/// Largest displacement a unit may have, m³/rad (6.3 m³/rev: beyond any pump). With
/// [`MAX_LOSS`] and the demand and speed limits it keeps every power finite.
pub const MAX_DISPLACEMENT: f64 = 1.0;
/// Largest loss-map value (m³/s of leakage or N·m of loss torque).
pub const MAX_LOSS: f64 = 1e12;

fn require_displacement(name: &str, value: f64) -> Result<()> {
    require_positive(name, value)?;
    if value > MAX_DISPLACEMENT {
        return Err(CoreError::invalid(
            name,
            format!("{value:e} m³/rad is beyond any pump (at most {MAX_DISPLACEMENT} m³/rad)"),
        ));
    }
    Ok(())
}

fn require_non_negative_losses(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|&v| v < 0.0) {
        None => {}
        Some(i) => {
            return Err(CoreError::Map(format!(
                "{name} node {i} is {:.6e}: a loss below zero means an efficiency above 1",
                values[i]
            )))
        }
    }
    match values.iter().position(|&v| v > MAX_LOSS) {
        None => Ok(()),
        Some(i) => Err(CoreError::Map(format!(
            "{name} node {i} is {:.6e}: beyond any pump's losses (at most {MAX_LOSS:e})",
            values[i]
        ))),
    }
}

/// A fixed-displacement unit: loss maps over speed (rad/s) × pressure difference (Pa).
#[derive(Debug, Clone, PartialEq)]
pub struct FixedUnit {
    displacement: f64,
    leakage: Grid2,
    torque_loss: Grid2,
}

impl FixedUnit {
    /// `displacement` in m³/rad; `leakage` (m³/s) and `torque_loss` (N·m) over (ω, Δp).
    pub fn new(displacement: f64, leakage: Grid2, torque_loss: Grid2) -> Result<Self> {
        require_displacement("displacement", displacement)?;
        require_non_negative_losses("leakage map", leakage.values())?;
        require_non_negative_losses("torque-loss map", torque_loss.values())?;
        Ok(FixedUnit {
            displacement,
            leakage,
            torque_loss,
        })
    }

    /// A lossless unit: η_v = η_m = 1 wherever it runs.
    pub fn ideal(displacement: f64) -> Result<Self> {
        Self::new(displacement, Grid2::constant(0.0), Grid2::constant(0.0))
    }

    pub fn displacement(&self) -> f64 {
        self.displacement
    }
    pub fn leakage(&self) -> &Grid2 {
        &self.leakage
    }
    pub fn torque_loss(&self) -> &Grid2 {
        &self.torque_loss
    }

    #[inline]
    pub fn leakage_flow(&self, omega: f64, dp: f64) -> f64 {
        self.leakage.eval(omega, dp)
    }
    #[inline]
    pub fn loss_torque(&self, omega: f64, dp: f64) -> f64 {
        self.torque_loss.eval(omega, dp)
    }
    /// Real delivered flow (m³/s); negative when leakage exceeds the theoretical flow.
    #[inline]
    pub fn flow(&self, omega: f64, dp: f64) -> f64 {
        omega * self.displacement - self.leakage_flow(omega, dp)
    }
    /// Real shaft torque (N·m).
    #[inline]
    pub fn torque(&self, omega: f64, dp: f64) -> f64 {
        dp * self.displacement + self.loss_torque(omega, dp)
    }

    pub fn efficiency(&self, omega: f64, dp: f64) -> Efficiency {
        Efficiency::from_flows_and_torques(
            omega * self.displacement,
            self.flow(omega, dp),
            dp * self.displacement,
            self.torque(omega, dp),
        )
    }

    /// Whether either map had to extrapolate at (ω, Δp).
    pub fn is_extrapolated(&self, omega: f64, dp: f64) -> bool {
        self.leakage.is_extrapolated(omega, dp) || self.torque_loss.is_extrapolated(omega, dp)
    }
}

/// A variable-displacement unit: loss maps over speed × pressure × displacement fraction ε.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableUnit {
    max_displacement: f64,
    leakage: Grid3,
    torque_loss: Grid3,
}

impl VariableUnit {
    pub fn new(max_displacement: f64, leakage: Grid3, torque_loss: Grid3) -> Result<Self> {
        require_displacement("max_displacement", max_displacement)?;
        require_non_negative_losses("leakage map", leakage.values())?;
        require_non_negative_losses("torque-loss map", torque_loss.values())?;
        Ok(VariableUnit {
            max_displacement,
            leakage,
            torque_loss,
        })
    }

    pub fn ideal(max_displacement: f64) -> Result<Self> {
        Self::new(max_displacement, Grid3::constant(0.0), Grid3::constant(0.0))
    }

    pub fn max_displacement(&self) -> f64 {
        self.max_displacement
    }
    pub fn leakage(&self) -> &Grid3 {
        &self.leakage
    }
    pub fn torque_loss(&self) -> &Grid3 {
        &self.torque_loss
    }

    #[inline]
    pub fn leakage_flow(&self, omega: f64, dp: f64, eps: f64) -> f64 {
        self.leakage.eval(omega, dp, eps)
    }
    #[inline]
    pub fn loss_torque(&self, omega: f64, dp: f64, eps: f64) -> f64 {
        self.torque_loss.eval(omega, dp, eps)
    }
    #[inline]
    pub fn flow(&self, omega: f64, dp: f64, eps: f64) -> f64 {
        omega * eps * self.max_displacement - self.leakage_flow(omega, dp, eps)
    }
    #[inline]
    pub fn torque(&self, omega: f64, dp: f64, eps: f64) -> f64 {
        dp * eps * self.max_displacement + self.loss_torque(omega, dp, eps)
    }

    pub fn efficiency(&self, omega: f64, dp: f64, eps: f64) -> Efficiency {
        let d = eps * self.max_displacement;
        Efficiency::from_flows_and_torques(
            omega * d,
            self.flow(omega, dp, eps),
            dp * d,
            self.torque(omega, dp, eps),
        )
    }

    pub fn is_extrapolated(&self, omega: f64, dp: f64, eps: f64) -> bool {
        self.leakage.is_extrapolated(omega, dp, eps)
            || self.torque_loss.is_extrapolated(omega, dp, eps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Axis;

    #[test]
    fn ideal_unit_is_lossless() {
        let u = FixedUnit::ideal(6.36e-7).unwrap();
        let e = u.efficiency(100.0, 10e6);
        assert_eq!((e.volumetric, e.mechanical, e.global), (1.0, 1.0, 1.0));
        assert_eq!(u.flow(100.0, 10e6), 6.36e-5);
        assert!(!u.is_extrapolated(1e3, 1e8));
    }

    #[test]
    fn laminar_leakage_map_gives_hand_computed_efficiencies() {
        // q_loss = k·Δp with k = 1e-12 m³/(s·Pa); T_loss = 0.5 N·m constant.
        let s = Axis::uniform("speed", 0.0, 200.0, 3).unwrap();
        let p = Axis::uniform("pressure", 0.0, 30e6, 4).unwrap();
        let mut leak = vec![];
        for _ in 0..3 {
            for &dp in p.nodes() {
                leak.push(1e-12 * dp);
            }
        }
        let u = FixedUnit::new(
            1e-6,
            Grid2::new("leak", s.clone(), p.clone(), leak).unwrap(),
            Grid2::new("torque", s, p, vec![0.5; 12]).unwrap(),
        )
        .unwrap();
        let e = u.efficiency(100.0, 15e6);
        // η_v = (1e-4 − 1.5e-5)/1e-4 = 0.85 ; η_m = 15/(15 + 0.5) = 0.967741...
        assert!((e.volumetric - 0.85).abs() < 1e-12);
        assert!((e.mechanical - 15.0 / 15.5).abs() < 1e-12);
        assert!((e.global - 0.85 * 15.0 / 15.5).abs() < 1e-12);
        // Standing still and unloaded: zero, not NaN.
        let z = u.efficiency(0.0, 0.0);
        assert_eq!((z.volumetric, z.mechanical, z.global), (0.0, 0.0, 0.0));
    }

    #[test]
    fn negative_losses_are_refused() {
        let s = Axis::uniform("speed", 0.0, 1.0, 2).unwrap();
        let g = Grid2::new("g", s.clone(), s, vec![0.0, -1e-9, 0.0, 0.0]).unwrap();
        let e = FixedUnit::new(1e-6, g, Grid2::constant(0.0)).unwrap_err();
        assert!(e.to_string().contains("efficiency above 1"));
    }
}
