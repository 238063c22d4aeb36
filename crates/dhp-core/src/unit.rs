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

    /// The speeds (rad/s) and pressures (Pa) the unit's data cover, or None for maps
    /// without data (an ideal unit).
    pub fn data_extent(&self) -> Option<[(f64, f64); 2]> {
        join(self.leakage.data_extent(), self.torque_loss.data_extent())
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

    /// The speeds, pressures and displacement fractions the unit's data cover.
    pub fn data_extent(&self) -> Option<[(f64, f64); 3]> {
        join(self.leakage.data_extent(), self.torque_loss.data_extent())
    }

    pub fn is_extrapolated(&self, omega: f64, dp: f64, eps: f64) -> bool {
        self.leakage.is_extrapolated(omega, dp, eps)
            || self.torque_loss.is_extrapolated(omega, dp, eps)
    }
}

/// The best global efficiency found in a region of a unit's operating range, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub eta_g: f64,
    /// Shaft speed, rad/s.
    pub speed: f64,
    /// Pressure rise, Pa.
    pub pressure: f64,
    /// Displacement fraction ε (1 for a fixed unit).
    pub displacement_fraction: f64,
}

/// Most grid points a peak search evaluates before refining.
pub const PEAK_MAX_GRID: usize = 20_000_000;

/// The maximum of `f` over the box `ranges`: the best of an `n`-per-axis grid (the first
/// in index order among equals), then refined by a compass search from it (steps start
/// at the grid spacing and halve when no move along any axis improves), never leaving
/// the box. A range of zero width is that value.
fn peak_over<const D: usize>(
    names: [&str; D],
    ranges: [(f64, f64); D],
    n: usize,
    f: impl Fn([f64; D]) -> f64,
) -> Result<([f64; D], f64)> {
    for (name, &(lo, hi)) in names.iter().zip(&ranges) {
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi) {
            return Err(CoreError::invalid(
                *name,
                format!("needs finite 0 <= low <= high, got ({lo}, {hi})"),
            ));
        }
    }
    let total = (0..D).try_fold(1usize, |acc, _| acc.checked_mul(n));
    if n < 2 || total.is_none_or(|t| t > PEAK_MAX_GRID) {
        return Err(CoreError::invalid(
            "n",
            format!("needs 2 <= n and n^{D} <= {PEAK_MAX_GRID} grid points, got n = {n}"),
        ));
    }
    let node = |axis: usize, k: usize| {
        let (lo, hi) = ranges[axis];
        if k + 1 == n {
            hi
        } else {
            lo + (hi - lo) * k as f64 / (n - 1) as f64
        }
    };
    let (mut best_x, mut best) = ([0.0; D], f64::NEG_INFINITY);
    let mut index = [0usize; D];
    'grid: loop {
        let x: [f64; D] = std::array::from_fn(|a| node(a, index[a]));
        let value = f(x);
        if value > best {
            (best_x, best) = (x, value);
        }
        // The next index, last axis fastest.
        for a in (0..D).rev() {
            index[a] += 1;
            if index[a] < n {
                continue 'grid;
            }
            index[a] = 0;
        }
        break;
    }
    let mut step: [f64; D] = std::array::from_fn(|a| (ranges[a].1 - ranges[a].0) / (n - 1) as f64);
    let tolerance: [f64; D] = std::array::from_fn(|a| 1e-9 * (ranges[a].1 - ranges[a].0));
    for _ in 0..10_000 {
        if (0..D).all(|a| step[a] <= tolerance[a]) {
            break;
        }
        let mut moved = false;
        for a in 0..D {
            for sign in [-1.0, 1.0] {
                let mut x = best_x;
                x[a] = (x[a] + sign * step[a]).clamp(ranges[a].0, ranges[a].1);
                let value = f(x);
                if value > best {
                    (best_x, best) = (x, value);
                    moved = true;
                }
            }
        }
        if !moved {
            step = step.map(|s| 0.5 * s);
        }
    }
    Ok((best_x, best))
}

impl FixedUnit {
    /// The best global efficiency over `speed_range` (rad/s) × `pressure_range` (Pa):
    /// an `n` × `n` grid, refined from its best node (see the summary of `dhp maps`).
    pub fn peak_efficiency(
        &self,
        speed_range: (f64, f64),
        pressure_range: (f64, f64),
        n: usize,
    ) -> Result<Peak> {
        let ([speed, pressure], eta_g) = peak_over(
            ["speed_range", "pressure_range"],
            [speed_range, pressure_range],
            n,
            |[w, p]| self.efficiency(w, p).global,
        )?;
        Ok(Peak {
            eta_g,
            speed,
            pressure,
            displacement_fraction: 1.0,
        })
    }
}

impl VariableUnit {
    /// The best global efficiency over speed × pressure × displacement fraction, as
    /// [`FixedUnit::peak_efficiency`] finds it (an `n`-per-axis grid, then refined).
    pub fn peak_efficiency(
        &self,
        speed_range: (f64, f64),
        pressure_range: (f64, f64),
        fraction_range: (f64, f64),
        n: usize,
    ) -> Result<Peak> {
        let ([speed, pressure, displacement_fraction], eta_g) = peak_over(
            ["speed_range", "pressure_range", "fraction_range"],
            [speed_range, pressure_range, fraction_range],
            n,
            |[w, p, e]| self.efficiency(w, p, e).global,
        )?;
        Ok(Peak {
            eta_g,
            speed,
            pressure,
            displacement_fraction,
        })
    }
}

/// The union of two optional extents.
pub fn join<const D: usize>(
    a: Option<[(f64, f64); D]>,
    b: Option<[(f64, f64); D]>,
) -> Option<[(f64, f64); D]> {
    match (a, b) {
        (Some(a), Some(b)) => Some(std::array::from_fn(|d| {
            (a[d].0.min(b[d].0), a[d].1.max(b[d].1))
        })),
        (a, None) => a,
        (None, b) => b,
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

    /// The brute-force maximum of `f` over an `m`-per-axis grid of the box.
    fn brute<const D: usize>(
        ranges: [(f64, f64); D],
        m: usize,
        f: impl Fn([f64; D]) -> f64,
    ) -> f64 {
        let mut best = f64::NEG_INFINITY;
        let total = m.pow(D as u32);
        for flat in 0..total {
            let mut rest = flat;
            let x: [f64; D] = std::array::from_fn(|a| {
                let k = rest % m;
                rest /= m;
                let (lo, hi) = ranges[a];
                lo + (hi - lo) * k as f64 / (m - 1) as f64
            });
            best = best.max(f(x));
        }
        best
    }

    /// A variable unit with Wilson-form losses over speed × pressure × ε.
    fn lossy_variable() -> VariableUnit {
        let s = Axis::uniform("speed", 50.0, 200.0, 7).unwrap();
        let p = Axis::uniform("pressure", 0.0, 30e6, 13).unwrap();
        let e = Axis::uniform("fraction", 0.0, 1.0, 11).unwrap();
        let (mut leak, mut torque) = (vec![], vec![]);
        for &w in s.nodes() {
            for &dp in p.nodes() {
                for &eps in e.nodes() {
                    leak.push(3e-12 * dp * (1.0 + 0.5 * eps) * (1.0 + w / 500.0));
                    torque.push(2.0 + 0.02 * w + 0.05 * dp * 4.45e-6 * (0.3 + eps));
                }
            }
        }
        VariableUnit::new(
            4.45e-6,
            Grid3::new("leak", s.clone(), p.clone(), e.clone(), leak).unwrap(),
            Grid3::new("torque", s, p, e, torque).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn fixed_peak_efficiency_is_no_worse_than_brute_force_and_is_where_it_says() {
        let u = crate::fixtures::gear_unit(5.5);
        let (speeds, pressures) = ((52.36, 178.02), (1e5, 25e6));
        let eta = |[w, p]: [f64; 2]| u.efficiency(w, p).global;
        let peak = u.peak_efficiency(speeds, pressures, 97).unwrap();
        // The value is the unit's efficiency at the point reported, inside the box.
        assert_eq!(peak.eta_g, eta([peak.speed, peak.pressure]));
        assert!((speeds.0..=speeds.1).contains(&peak.speed), "{peak:?}");
        assert!(
            (pressures.0..=pressures.1).contains(&peak.pressure),
            "{peak:?}"
        );
        assert_eq!(peak.displacement_fraction, 1.0);
        // At least the best of its own grid, and of a grid ten times finer.
        assert!(peak.eta_g >= brute([speeds, pressures], 97, eta));
        let fine = brute([speeds, pressures], 971, eta);
        assert!(peak.eta_g >= fine - 1e-9, "{} < {fine}", peak.eta_g);
        // A box of one point is that point.
        let one = u.peak_efficiency((100.0, 100.0), (1e7, 1e7), 2).unwrap();
        assert_eq!(
            (one.speed, one.pressure, one.eta_g),
            (100.0, 1e7, eta([100.0, 1e7]))
        );
    }

    #[test]
    fn variable_peak_efficiency_is_no_worse_than_brute_force() {
        let u = lossy_variable();
        let ranges = [(60.0, 190.0), (1e6, 28e6), (0.05, 1.0)];
        let eta = |[w, p, e]: [f64; 3]| u.efficiency(w, p, e).global;
        let peak = u
            .peak_efficiency(ranges[0], ranges[1], ranges[2], 25)
            .unwrap();
        assert_eq!(
            peak.eta_g,
            eta([peak.speed, peak.pressure, peak.displacement_fraction])
        );
        for (value, (lo, hi)) in [peak.speed, peak.pressure, peak.displacement_fraction]
            .into_iter()
            .zip(ranges)
        {
            assert!((lo..=hi).contains(&value), "{peak:?}");
        }
        assert!(peak.eta_g >= brute(ranges, 25, eta));
        let fine = brute(ranges, 121, eta);
        assert!(peak.eta_g >= fine - 1e-9, "{} < {fine}", peak.eta_g);
    }

    #[test]
    fn peak_efficiency_names_its_bad_arguments() {
        let u = FixedUnit::ideal(1e-6).unwrap();
        let e = u.peak_efficiency((2.0, 1.0), (0.0, 1e7), 10).unwrap_err();
        assert!(e.to_string().starts_with("speed_range:"), "{e}");
        let e = u
            .peak_efficiency((1.0, 2.0), (0.0, f64::NAN), 10)
            .unwrap_err();
        assert!(e.to_string().starts_with("pressure_range:"), "{e}");
        let e = u.peak_efficiency((1.0, 2.0), (0.0, 1e7), 1).unwrap_err();
        assert!(e.to_string().starts_with("n:"), "{e}");
        let e = u
            .peak_efficiency((1.0, 2.0), (0.0, 1e7), 1 << 40)
            .unwrap_err();
        assert!(e.to_string().starts_with("n:"), "{e}");
        let v = lossy_variable();
        let e = v
            .peak_efficiency((1.0, 2.0), (0.0, 1e7), (-0.5, 1.0), 5)
            .unwrap_err();
        assert!(e.to_string().starts_with("fraction_range:"), "{e}");
        // An ideal unit peaks at 1 wherever it turns against a pressure.
        let ideal = u.peak_efficiency((10.0, 20.0), (1e6, 2e6), 3).unwrap();
        assert_eq!(ideal.eta_g, 1.0);
    }
}
