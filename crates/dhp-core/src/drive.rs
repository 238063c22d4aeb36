//! The electric drive: a motor and its inverter as one, between the grid and the pump's
//! shaft. It loses power over shaft speed × torque (copper, iron, friction, the
//! inverter's conduction and switching), gives at most a speed-dependent torque, and
//! its rotor adds inertia to the shaft.
//!
//! Electrical input P_e = ω·T + L(ω, |T|): the loss map is bilinear over its nodes and
//! clamped outside them (flagged as extrapolated, like the pump maps). Braking (T < 0)
//! loses the same as driving at |T|; what the shaft returns reaches the grid only through
//! a regenerative drive, else the brake resistor burns it (input 0).

use crate::duty::Rating;
use crate::error::{require_finite, require_positive, CoreError, Result};
use crate::grid::{Axis, Grid2};

/// A variable-frequency drive's speed loop: 20 Hz.
pub const DEFAULT_SPEED_BANDWIDTH: f64 = 2.0 * std::f64::consts::PI * 20.0;

/// The most torque the drive gives at each speed: piecewise linear over its
/// breakpoints, constant outside them (a base-speed plateau, then constant power as
/// the breakpoints fall off as 1/ω).
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueLimit {
    speeds: Vec<f64>,
    torques: Vec<f64>,
    /// `most_above[k]`: the greatest of `torques[k..]` ([`Self::most_from`]).
    most_above: Vec<f64>,
}

impl TorqueLimit {
    /// A limit through `(speeds[k], torques[k])`: speeds finite, >= 0 and strictly
    /// increasing, torques finite and > 0.
    pub fn new(speeds: Vec<f64>, torques: Vec<f64>) -> Result<Self> {
        if speeds.is_empty() || speeds.len() != torques.len() {
            return Err(CoreError::invalid(
                "limit_torques",
                format!(
                    "a torque limit needs one torque per speed (at least one), got {} speeds and {} torques",
                    speeds.len(),
                    torques.len()
                ),
            ));
        }
        Axis::new("limit_speeds", speeds.clone())?;
        if let Some(i) = speeds.iter().position(|&s| s < 0.0) {
            return Err(CoreError::invalid(
                format!("limit_speeds[{i}]"),
                format!("must be >= 0 rad/s, got {}", speeds[i]),
            ));
        }
        if let Some(i) = torques.iter().position(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(CoreError::invalid(
                format!("limit_torques[{i}]"),
                format!("must be finite and > 0 N·m, got {}", torques[i]),
            ));
        }
        Ok(TorqueLimit::through(speeds, torques))
    }

    /// The limit through checked breakpoints.
    fn through(speeds: Vec<f64>, torques: Vec<f64>) -> Self {
        let mut most_above = torques.clone();
        for k in (0..most_above.len().saturating_sub(1)).rev() {
            most_above[k] = most_above[k].max(most_above[k + 1]);
        }
        TorqueLimit {
            speeds,
            torques,
            most_above,
        }
    }

    /// The same torque at every speed.
    pub fn constant(torque: f64) -> Result<Self> {
        TorqueLimit::new(vec![0.0], vec![torque])
    }

    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }
    pub fn torques(&self) -> &[f64] {
        &self.torques
    }

    /// The most torque at `omega` (rad/s).
    #[inline(always)]
    pub fn at(&self, omega: f64) -> f64 {
        let s = &self.speeds;
        let last = s.len() - 1;
        if omega <= s[0] {
            return self.torques[0];
        }
        if omega >= s[last] {
            return self.torques[last];
        }
        let i = s.partition_point(|&v| v <= omega) - 1;
        let w = (omega - s[i]) / (s[i + 1] - s[i]);
        self.torques[i] * (1.0 - w) + self.torques[i + 1] * w
    }

    /// The most torque at any speed from `omega` up: the limit there or at a breakpoint
    /// above (constant beyond the last). A shaft torque above it needs a speed below
    /// `omega`.
    #[inline(always)]
    pub fn most_from(&self, omega: f64) -> f64 {
        let k = self.speeds.partition_point(|&s| s <= omega);
        let above = self.most_above.get(k).copied().unwrap_or(0.0);
        self.at(omega).max(above)
    }

    /// The least torque limit over speeds [a, b] (at an end or a breakpoint between).
    pub fn least_over(&self, a: f64, b: f64) -> f64 {
        let inner = self.speeds.iter().zip(&self.torques);
        inner
            .filter(|(&s, _)| s > a && s < b)
            .map(|(_, &t)| t)
            .fold(self.at(a).min(self.at(b)), f64::min)
    }

    /// The lower of two limits at every speed: exact, since it breaks at both limits'
    /// breakpoints and where they cross.
    pub fn lower_of(&self, other: &TorqueLimit) -> TorqueLimit {
        let mut at: Vec<f64> = self.speeds.iter().chain(&other.speeds).copied().collect();
        at.sort_by(f64::total_cmp);
        at.dedup();
        let mut speeds = Vec::with_capacity(at.len() * 2);
        for (k, &s) in at.iter().enumerate() {
            speeds.push(s);
            if let Some(&next) = at.get(k + 1) {
                // Both are linear on [s, next]: they cross there at most once.
                let (d0, d1) = (self.at(s) - other.at(s), self.at(next) - other.at(next));
                if d0 * d1 < 0.0 {
                    speeds.push(s + (next - s) * d0 / (d0 - d1));
                }
            }
        }
        let torques = speeds
            .iter()
            .map(|&s| self.at(s).min(other.at(s)))
            .collect();
        TorqueLimit::through(speeds, torques)
    }
}

/// A motor with its inverter: losses, torque limit, rotor inertia.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// Loss power (W) over shaft speed (rad/s) × shaft torque (N·m).
    loss: Grid2,
    limit: TorqueLimit,
    /// Rotor inertia, kg·m².
    inertia: f64,
    /// Whether braking power returns to the grid (an active front end) or is burnt.
    regenerative: bool,
    /// Bandwidth of the drive's speed loop, rad/s (its PI loop in the plant,
    /// [`crate::plant::shaft`]).
    speed_bandwidth: f64,
    /// `floor[i·nt + j]`: the least loss node at or above speed node i and torque node
    /// j, so no point at or above (ω, T) loses less (the search's pruning bound).
    floor: Vec<f64>,
    /// Per speed node of the loss map, the most torque the limit gives from it up.
    torque_ceiling: Vec<f64>,
    /// What it may deliver continuously and how fast it heats, where known (the duty
    /// is reported without the terms not known, [`crate::duty`]).
    rating: Rating,
}

impl Drive {
    /// A drive losing `loss` (W over speed × torque, nodes >= 0, values finite and
    /// >= 0), limited to `limit`, with rotor inertia `inertia` (kg·m², >= 0).
    pub fn new(loss: Grid2, limit: TorqueLimit, inertia: f64, regenerative: bool) -> Result<Self> {
        for (axis, name) in [(loss.x(), "speed_nodes"), (loss.y(), "torque_nodes")] {
            if axis.min() < 0.0 {
                return Err(CoreError::invalid(
                    name,
                    format!("must be >= 0, got {}", axis.min()),
                ));
            }
        }
        if let Some(i) = loss.values().iter().position(|&v| v < 0.0) {
            let nt = loss.y().len();
            return Err(CoreError::invalid(
                format!("loss[{}, {}]", i / nt, i % nt),
                format!("a loss power must be >= 0 W, got {}", loss.values()[i]),
            ));
        }
        require_finite("inertia", inertia)?;
        if inertia < 0.0 {
            return Err(CoreError::invalid(
                "inertia",
                format!("must be >= 0 kg·m², got {inertia}"),
            ));
        }
        let floor = suffix_minimum(loss.values(), loss.x().len(), loss.y().len());
        let torque_ceiling = loss
            .x()
            .nodes()
            .iter()
            .map(|&w| limit.most_from(w))
            .collect();
        Ok(Drive {
            loss,
            limit,
            inertia,
            regenerative,
            speed_bandwidth: DEFAULT_SPEED_BANDWIDTH,
            floor,
            torque_ceiling,
            rating: Rating::default(),
        })
    }

    /// The drive with `rating`.
    pub fn with_rating(mut self, rating: Rating) -> Self {
        self.rating = rating;
        self
    }

    /// Its rating (the parts known).
    pub fn rating(&self) -> Rating {
        self.rating
    }

    /// The drive with its speed loop's bandwidth `bandwidth` (rad/s, > 0; default
    /// [`DEFAULT_SPEED_BANDWIDTH`]).
    pub fn with_speed_bandwidth(mut self, bandwidth: f64) -> Result<Self> {
        require_positive("speed_bandwidth", bandwidth)?;
        self.speed_bandwidth = bandwidth;
        Ok(self)
    }

    /// Bandwidth of the drive's speed loop, rad/s.
    pub fn speed_bandwidth(&self) -> f64 {
        self.speed_bandwidth
    }

    pub fn loss(&self) -> &Grid2 {
        &self.loss
    }
    pub fn limit(&self) -> &TorqueLimit {
        &self.limit
    }
    pub fn inertia(&self) -> f64 {
        self.inertia
    }
    pub fn is_regenerative(&self) -> bool {
        self.regenerative
    }

    /// Power lost at shaft speed `omega` and torque `torque`, W.
    #[inline(always)]
    pub fn loss_power(&self, omega: f64, torque: f64) -> f64 {
        self.loss.eval(omega.abs(), torque.abs())
    }

    /// Electrical power drawn at (`omega`, `torque`), W: ω·T plus the loss; braking
    /// returns power only when the drive is regenerative (else 0 is drawn).
    #[inline(always)]
    pub fn electrical_power(&self, omega: f64, torque: f64) -> f64 {
        let power = omega * torque + self.loss_power(omega, torque);
        if self.regenerative {
            power
        } else {
            power.max(0.0)
        }
    }

    /// Shaft power over electrical power while driving (0 at standstill or no torque,
    /// and while braking).
    pub fn efficiency(&self, omega: f64, torque: f64) -> f64 {
        let shaft = omega * torque;
        let electrical = self.electrical_power(omega, torque);
        if shaft > 0.0 && electrical > 0.0 {
            (shaft / electrical).min(1.0)
        } else {
            0.0
        }
    }

    /// The most torque at `omega`, N·m.
    #[inline(always)]
    pub fn torque_max(&self, omega: f64) -> f64 {
        self.limit.at(omega)
    }

    /// Whether the loss map goes beyond its data at (`omega`, `torque`).
    #[inline]
    pub fn is_extrapolated(&self, omega: f64, torque: f64) -> bool {
        self.loss.is_extrapolated(omega.abs(), torque.abs())
    }

    /// What the search minimises: the electrical power to run at (`omega`, `torque`),
    /// or infinity past the torque limit (the drive cannot hold that point).
    #[inline(always)]
    pub fn input_power(&self, omega: f64, torque: f64) -> f64 {
        if torque > self.torque_max(omega) {
            f64::INFINITY
        } else {
            omega * torque + self.loss_power(omega, torque)
        }
    }

    /// A lower bound of the loss at every speed >= `omega` and torque >= `torque`.
    #[inline(always)]
    pub fn loss_floor(&self, omega: f64, torque: f64) -> f64 {
        let (i, _, _) = self.loss.x().cell(omega);
        let (j, _, _) = self.loss.y().cell(torque);
        self.floor[i * self.loss.y().len() + j]
    }

    /// [`Self::loss_floor`] for a bound of a point the drive must hold: infinite where
    /// no speed from `omega` up gives `torque` (past the most the limit gives from the
    /// loss map's speed node at or below `omega` up, with a relative margin of 1e-12
    /// for the rounding of bounds), so the bound says "cannot serve within the limit".
    #[inline(always)]
    pub fn loss_floor_within_limit(&self, omega: f64, torque: f64) -> f64 {
        let speeds = self.loss.x();
        let (i, _, _) = speeds.cell(omega);
        let most = if omega >= speeds.min() {
            self.torque_ceiling[i]
        } else {
            self.limit.most_from(omega)
        };
        if torque > most * (1.0 + 1e-12) {
            return f64::INFINITY;
        }
        let (j, _, _) = self.loss.y().cell(torque);
        self.floor[i * self.loss.y().len() + j]
    }

    /// The least and greatest loss over speeds [w0, w1] × torques [t0, t1] (exact for
    /// the bilinear map: the extremes lie at the box's corners, where its edges cross
    /// grid lines, or at nodes inside).
    pub fn loss_range(&self, (w0, w1): (f64, f64), (t0, t1): (f64, f64)) -> (f64, f64) {
        let (xa, ya) = (self.loss.x(), self.loss.y());
        let breaks = |axis: &Axis, a: f64, b: f64| {
            let (a, b) = (
                a.clamp(axis.min(), axis.max()),
                b.clamp(axis.min(), axis.max()),
            );
            let mut at = vec![a];
            at.extend(axis.nodes().iter().copied().filter(|&v| v > a && v < b));
            at.push(b);
            at
        };
        let (ws, ts) = (breaks(xa, w0, w1), breaks(ya, t0.max(0.0), t1.max(0.0)));
        let mut range = (f64::INFINITY, f64::NEG_INFINITY);
        for &w in &ws {
            for &t in &ts {
                let v = self.loss.eval(w, t);
                range = (range.0.min(v), range.1.max(v));
            }
        }
        range
    }

    /// A drive of the same design `ratio` times as powerful (rated torque × ratio at the
    /// same speeds): torques and the torque limit × ratio, losses × ratio^`loss_exponent`
    /// (larger machines lose a smaller share: ~0.7 across the IE3 class's sizes),
    /// inertia × ratio^`inertia_exponent` (~4/3 for a motor family).
    pub fn scaled(&self, ratio: f64, loss_exponent: f64, inertia_exponent: f64) -> Result<Drive> {
        require_finite("ratio", ratio)?;
        if ratio <= 0.0 {
            return Err(CoreError::invalid(
                "ratio",
                format!("must be > 0, got {ratio}"),
            ));
        }
        require_finite("loss_exponent", loss_exponent)?;
        require_finite("inertia_exponent", inertia_exponent)?;
        let torques: Vec<f64> = self.loss.y().nodes().iter().map(|t| t * ratio).collect();
        let y = Axis::new("torque_nodes", torques)?;
        let factor = ratio.powf(loss_exponent);
        let values = self.loss.values().iter().map(|v| v * factor).collect();
        let loss = Grid2::new("loss", self.loss.x().clone(), y, values)?
            .with_coverage(self.loss.covered().to_vec())?;
        let limit = TorqueLimit::new(
            self.limit.speeds.clone(),
            self.limit.torques.iter().map(|t| t * ratio).collect(),
        )?;
        Drive::new(
            loss,
            limit,
            self.inertia * ratio.powf(inertia_exponent),
            self.regenerative,
        )?
        .with_speed_bandwidth(self.speed_bandwidth)
        .map(|d| {
            // Rated torque × ratio at the same speed; the thermal time constant kept
            // (a larger frame heats more slowly: the estimate errs on the safe side).
            d.with_rating(Rating {
                torque: self.rating.torque.map(|t| t * ratio),
                ..self.rating
            })
        })
    }

    /// This drive and `other` in series as one (a motor and its inverter): losses added
    /// on the union of both grids (exact: each is bilinear on it), the lower torque
    /// limit, inertias added, regenerative only if both are, the slower speed loop.
    pub fn combined(&self, other: &Drive) -> Result<Drive> {
        let x = self.loss.x().union(other.loss.x());
        let y = self.loss.y().union(other.loss.y());
        let (a, b) = (self.loss.resample(&x, &y), other.loss.resample(&x, &y));
        let values = a.values().iter().zip(b.values()).map(|(u, v)| u + v);
        let covered = a.covered().iter().zip(b.covered()).map(|(u, v)| *u && *v);
        let loss = Grid2::new("loss", x, y, values.collect())?.with_coverage(covered.collect())?;
        Drive::new(
            loss,
            self.limit.lower_of(&other.limit),
            self.inertia + other.inertia,
            self.regenerative && other.regenerative,
        )?
        .with_speed_bandwidth(self.speed_bandwidth.min(other.speed_bandwidth))
        .map(|d| d.with_rating(self.rating.lower_of(&other.rating)))
    }
}

/// `out[i·ny + j]` = min of `values[k·ny + l]` over k >= i, l >= j.
fn suffix_minimum(values: &[f64], nx: usize, ny: usize) -> Vec<f64> {
    let mut out = values.to_vec();
    for i in (0..nx).rev() {
        for j in (0..ny).rev() {
            let mut v = out[i * ny + j];
            if i + 1 < nx {
                v = v.min(out[(i + 1) * ny + j]);
            }
            if j + 1 < ny {
                v = v.min(out[i * ny + j + 1]);
            }
            out[i * ny + j] = v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Loss 100 + 2·ω + 0.5·T² sampled on a grid (bilinear between nodes).
    fn drive() -> Drive {
        let x = Axis::uniform("speed", 0.0, 200.0, 5).unwrap();
        let y = Axis::uniform("torque", 0.0, 80.0, 5).unwrap();
        let mut values = Vec::new();
        for &w in x.nodes() {
            for &t in y.nodes() {
                values.push(100.0 + 2.0 * w + 0.5 * t * t);
            }
        }
        let loss = Grid2::new("loss", x, y, values).unwrap();
        let limit = TorqueLimit::new(vec![100.0, 200.0], vec![60.0, 30.0]).unwrap();
        Drive::new(loss, limit, 0.04, false).unwrap()
    }

    #[test]
    fn hand_computed_losses_and_powers() {
        let d = drive();
        // At a node: 100 + 2·100 + 0.5·40² = 1100 W.
        assert!((d.loss_power(100.0, 40.0) - 1100.0).abs() < 1e-9);
        // Between torque nodes 40 and 60 the map is linear: (1100 + 2100)/2.
        assert!((d.loss_power(100.0, 50.0) - 1600.0).abs() < 1e-9);
        assert!((d.electrical_power(100.0, 40.0) - 5100.0).abs() < 1e-9);
        assert!((d.efficiency(100.0, 40.0) - 4000.0 / 5100.0).abs() < 1e-12);
        // Braking loses as driving; a non-regenerative drive draws nothing.
        assert!((d.loss_power(100.0, -40.0) - 1100.0).abs() < 1e-9);
        assert_eq!(d.electrical_power(100.0, -40.0), 0.0);
        assert_eq!(d.efficiency(100.0, -40.0), 0.0);
    }

    #[test]
    fn torque_limit_interpolates_and_rejects() {
        let d = drive();
        assert_eq!(d.torque_max(50.0), 60.0);
        assert!((d.torque_max(150.0) - 45.0).abs() < 1e-12);
        assert_eq!(d.torque_max(500.0), 30.0);
        assert_eq!(d.input_power(150.0, 46.0), f64::INFINITY);
        assert!(d.input_power(150.0, 44.0).is_finite());
    }

    #[test]
    fn floor_bounds_every_point_above() {
        let d = drive();
        for &(w, t) in &[(0.0, 0.0), (33.0, 17.0), (120.0, 55.0), (250.0, 90.0)] {
            let floor = d.loss_floor(w, t);
            for k in 0..50 {
                let (w2, t2) = (w + 4.0 * k as f64, t + 1.7 * k as f64);
                assert!(d.loss_power(w2, t2) >= floor - 1e-9, "({w2}, {t2})");
            }
        }
    }

    #[test]
    fn the_most_torque_from_a_speed_up_is_the_greatest_limit_there_and_beyond() {
        // A limit that dips and recovers: the most from a speed up is not the limit there.
        let limit = TorqueLimit::new(
            vec![50.0, 100.0, 150.0, 200.0],
            vec![80.0, 40.0, 60.0, 30.0],
        )
        .unwrap();
        for k in 0..=300 {
            let omega = k as f64;
            let sampled = (0..=4000)
                .map(|j| limit.at(omega + 0.1 * j as f64))
                .fold(0.0, f64::max);
            assert!((limit.most_from(omega) - sampled).abs() < 1e-9, "ω {omega}");
        }
        let lowered = limit.lower_of(&TorqueLimit::constant(50.0).unwrap());
        assert_eq!(lowered.most_from(120.0), 50.0);
        assert_eq!(lowered.most_from(180.0), lowered.at(180.0));
    }

    #[test]
    fn range_holds_the_sampled_losses() {
        let d = drive();
        let (lo, hi) = d.loss_range((30.0, 130.0), (10.0, 45.0));
        assert!((lo - d.loss_power(30.0, 10.0)).abs() < 1e-9);
        assert!((hi - d.loss_power(130.0, 45.0)).abs() < 1e-9);
    }

    #[test]
    fn combined_adds_losses_and_takes_the_lower_limit() {
        let motor = drive();
        let x = Axis::uniform("speed", 0.0, 300.0, 4).unwrap();
        let y = Axis::uniform("torque", 0.0, 60.0, 3).unwrap();
        let values: Vec<f64> = (0..12).map(|k| 10.0 + k as f64).collect();
        let loss = Grid2::new("loss", x, y, values).unwrap();
        let inverter = Drive::new(loss, TorqueLimit::constant(50.0).unwrap(), 0.0, false).unwrap();
        let both = motor.combined(&inverter).unwrap();
        for &(w, t) in &[(10.0, 5.0), (120.0, 33.0), (190.0, 59.0)] {
            let sum = motor.loss_power(w, t) + inverter.loss_power(w, t);
            assert!((both.loss_power(w, t) - sum).abs() < 1e-9);
            let limit = motor.torque_max(w).min(inverter.torque_max(w));
            assert!((both.torque_max(w) - limit).abs() < 1e-9);
        }
        // They cross at 50 N·m: 60 → 30 between 100 and 200 rad/s passes 50 at 133.3.
        assert!((both.torque_max(400.0 / 3.0) - 50.0).abs() < 1e-9);
        assert_eq!(both.inertia(), 0.04);
    }

    #[test]
    fn a_scaled_drive_has_proportional_torques_and_its_share_of_losses() {
        let d = drive();
        let big = d.scaled(2.0, 0.7, 4.0 / 3.0).unwrap();
        let k = 2f64.powf(0.7);
        assert!((big.loss_power(100.0, 80.0) - k * d.loss_power(100.0, 40.0)).abs() < 1e-9);
        assert!((big.torque_max(150.0) - 2.0 * d.torque_max(150.0)).abs() < 1e-12);
        assert!((big.inertia() - 0.04 * 2f64.powf(4.0 / 3.0)).abs() < 1e-15);
        assert!(d
            .scaled(0.0, 0.7, 1.0)
            .unwrap_err()
            .to_string()
            .starts_with("ratio"));
    }

    #[test]
    fn bad_drives_are_refused_by_name() {
        let x = Axis::uniform("speed", 0.0, 100.0, 2).unwrap();
        let y = Axis::uniform("torque", 0.0, 10.0, 2).unwrap();
        let loss = Grid2::new("loss", x, y, vec![1.0, 2.0, -3.0, 4.0]).unwrap();
        let limit = TorqueLimit::constant(10.0).unwrap();
        let err = Drive::new(loss.clone(), limit.clone(), 0.0, false).unwrap_err();
        assert!(err.to_string().contains("loss[1, 0]"), "{err}");
        let ok = Grid2::new("loss", loss.x().clone(), loss.y().clone(), vec![1.0; 4]).unwrap();
        let err = Drive::new(ok, limit, -1.0, false).unwrap_err();
        assert!(err.to_string().contains("inertia"), "{err}");
        let err = TorqueLimit::new(vec![0.0, 10.0], vec![5.0, 0.0]).unwrap_err();
        assert!(err.to_string().contains("limit_torques[1]"), "{err}");
        let err = TorqueLimit::new(vec![10.0, 0.0], vec![5.0, 5.0]).unwrap_err();
        assert!(err.to_string().contains("limit_speeds"), "{err}");
    }
}
