//! The conventional baseline: one variable-displacement unit at a fixed speed.

use crate::delivery::solve_delivery;
use crate::demand::{check_demand_within, check_speed, check_speed_within, Limits};
use crate::drive::Drive;
use crate::error::{require_non_negative, Result};
use crate::grid::{Grid2, Located};
use crate::point::{OperatingPoint, PointState, Status};
use crate::unit::VariableUnit;

/// How the controller sets the displacement reference ε_ref for a demand q.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisplacementReference {
    /// ε solved against the leakage map so the delivered flow equals the demand.
    Compensated,
    /// ε_ref = q/(ω·D_max), the paper's: the leakage is not compensated, so the pump
    /// delivers less than the demand, the more so at small ε and high pressure (its
    /// Fig. 11a). Zero demand still holds the pressure (the compensated standby).
    Nominal,
}

/// A variable-displacement pump at fixed speed whose controller sets ε for the demand.
#[derive(Debug, Clone)]
pub struct VariableDisplacementPump {
    unit: VariableUnit,
    speed: f64,
    /// Swash-plate time constant τ_p of Eq. 10, s (used by the plant).
    tau: f64,
    reference: DisplacementReference,
    /// The unit's loss maps at this speed, over pressure × ε.
    leakage: Grid2,
    torque_loss: Grid2,
    /// The pressures it answers for (a margin past its maps' data).
    limits: Limits,
    /// The motor at its fixed speed (None: an ideal source).
    drive: Option<Drive>,
}

impl VariableDisplacementPump {
    /// The paper's VDP: its shaft speed, 1050 rpm (§4: 25 L/min at ε ≈ 0.85 of 28 cm³/rev),
    /// rad/s, and its swash plate's time constant τ_p (Eq. 10), 0.14 s.
    pub const PAPER_SPEED: f64 = 1050.0 * std::f64::consts::PI / 30.0;
    pub const PAPER_TAU: f64 = 0.14;

    pub fn new(unit: VariableUnit, speed: f64, tau: f64) -> Result<Self> {
        check_speed("speed", speed)?;
        let extent = unit.data_extent();
        check_speed_within("speed", speed, extent.map(|e| e[0]))?;
        require_non_negative("tau", tau)?;
        let leakage = unit.leakage().slice_x(speed);
        let torque_loss = unit.torque_loss().slice_x(speed);
        Ok(VariableDisplacementPump {
            unit,
            speed,
            tau,
            reference: DisplacementReference::Compensated,
            leakage,
            torque_loss,
            limits: Limits::of_data(extent.map(|e| e[1].1)),
            drive: None,
        })
    }

    /// This pump driven by `drive` (its motor, e.g. on the grid) instead of an ideal source.
    pub fn with_drive(mut self, drive: Option<Drive>) -> Self {
        self.drive = drive;
        self
    }

    /// The drive, if any (None: an ideal speed source).
    pub fn drive(&self) -> Option<&Drive> {
        self.drive.as_ref()
    }

    /// The pressures this pump answers for: [`Limits`].
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The most it delivers: full displacement, unloaded, m³/s.
    pub fn max_flow(&self) -> f64 {
        self.evaluate_unchecked(1.0, 0.0).flow
    }

    pub fn unit(&self) -> &VariableUnit {
        &self.unit
    }
    pub fn speed(&self) -> f64 {
        self.speed
    }
    pub fn tau(&self) -> f64 {
        self.tau
    }
    pub fn reference(&self) -> DisplacementReference {
        self.reference
    }
    /// The same pump with its controller setting ε by `reference`.
    pub fn with_reference(mut self, reference: DisplacementReference) -> Self {
        self.reference = reference;
        self
    }

    /// The operating point at displacement fraction `eps` and pressure `p`.
    pub fn evaluate(&self, eps: f64, p: f64) -> Result<OperatingPoint> {
        require_non_negative("eps", eps)?;
        require_non_negative("p", p)?;
        self.limits.check(None, 0.0, p)?;
        Ok(self.evaluate_unchecked(eps, p))
    }

    /// [`Self::evaluate`] at every pair `(eps[i], p[i])`, as columns (for plots and
    /// tables). The slices must have one length; each pair goes through the one point
    /// evaluation and an error names the first offending index (`eps[2]: must be >= 0`).
    pub fn evaluate_many(&self, eps: &[f64], p: &[f64]) -> Result<crate::batch::PointColumns> {
        crate::error::require_same_len(("eps", eps.len()), ("p", p.len()))?;
        eps.iter()
            .zip(p)
            .enumerate()
            .map(|(i, (&e, &p))| self.evaluate(e, p).map_err(|err| err.at_index(i)))
            .collect()
    }

    /// [`Self::evaluate`] without input checks (`eps`, `p` finite and >= 0).
    pub(crate) fn evaluate_unchecked(&self, eps: f64, p: f64) -> OperatingPoint {
        let (lp, le) = (self.leakage.x().locate(p), self.leakage.y().locate(eps));
        let q = self.speed * eps * self.unit.max_displacement() - self.leakage.eval_located(lp, le);
        self.point(eps, q, p, lp, le, Status::Feasible)
    }

    #[inline]
    fn point(
        &self,
        eps: f64,
        q: f64,
        p: f64,
        lp: Located,
        le: Located,
        status: Status,
    ) -> OperatingPoint {
        let displacement = eps * self.unit.max_displacement();
        let torque_loss = self.torque_loss.eval_located(lp, le);
        let torque = p * displacement + torque_loss;
        let (drive_loss, drive_extrapolated) = match &self.drive {
            None => (0.0, false),
            Some(d) => (
                d.loss_power(self.speed, torque),
                d.is_extrapolated(self.speed, torque),
            ),
        };
        OperatingPoint::evaluate(PointState {
            status,
            combination: 1,
            speed: self.speed,
            displacement_fraction: eps,
            displacement,
            flow: q,
            pressure: p,
            torque_loss,
            drive_loss,
            extrapolated: self.leakage.is_extrapolated_located(lp, le)
                || self.torque_loss.is_extrapolated_located(lp, le)
                || drive_extrapolated,
        })
    }

    /// `point`, or unserved for the drive's torque limit if it needs more torque.
    fn within_torque_limit(&self, point: OperatingPoint) -> OperatingPoint {
        match &self.drive {
            Some(d) if point.torque > d.torque_max(point.speed) => {
                OperatingPoint::unserved(Status::TorqueLimited)
            }
            _ => point,
        }
    }

    /// The most flow the pump delivers at `p` within the drive's torque limit: the
    /// largest displacement fraction up to `eps_max` whose shaft torque stays within it
    /// (status `TorqueLimited`). None without a drive, where `eps_max` is within the
    /// limit already, or where even ε = 0 (the drag alone) is past it.
    pub fn most_within_torque(&self, p: f64, eps_max: f64) -> Option<OperatingPoint> {
        let limit = self.drive.as_ref()?.torque_max(self.speed);
        let within = |eps: f64| self.evaluate_unchecked(eps, p).torque <= limit;
        if within(eps_max) || !within(0.0) {
            return None;
        }
        // Bracket on the map's fraction nodes (the torque is bilinear between them, so
        // the first node past the limit bounds the last displacement within it), then
        // bisect to the float's resolution.
        let (mut lo, mut hi) = (0.0, eps_max);
        for &eps in self.torque_loss.y().nodes() {
            if eps > 0.0 && eps < eps_max {
                if within(eps) {
                    lo = eps;
                } else {
                    hi = eps;
                    break;
                }
            }
        }
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if within(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let mut point = self.evaluate_unchecked(lo, p);
        point.status = Status::TorqueLimited;
        Some(point)
    }

    pub fn best(&self, q: f64, p: f64) -> Result<OperatingPoint> {
        check_demand_within(&self.limits, q, p)?;
        Ok(self.best_unchecked(q, p))
    }

    /// The displacement the controller sets for `q` at `p` (see [`DisplacementReference`]:
    /// by default ε solved against the leakage map); zero demand holds pressure at the ε
    /// that just covers the leakage (`Standby`).
    #[inline]
    pub fn best_unchecked(&self, q: f64, p: f64) -> OperatingPoint {
        let d = self.speed * self.unit.max_displacement();
        if self.reference == DisplacementReference::Nominal && q > 0.0 {
            let eps = q / d;
            if eps > 1.0 {
                return OperatingPoint::unserved(Status::AboveMaximum);
            }
            return self.within_torque_limit(self.evaluate_unchecked(eps, p));
        }
        let lp = self.leakage.x().locate(p);
        let ne = self.leakage.y().len();
        let values = self.leakage.values();
        let row = |k: usize| {
            let (a, b) = (lp.lower * ne + k, lp.upper * ne + k);
            values[a] * (1.0 - lp.weight) + values[b] * lp.weight
        };
        match solve_delivery(self.leakage.y().nodes(), row, d, q, 1.0) {
            None => OperatingPoint::unserved(Status::AboveMaximum),
            Some(eps) => {
                let le = self.leakage.y().locate(eps);
                let status = if q == 0.0 {
                    Status::Standby
                } else {
                    Status::Feasible
                };
                self.within_torque_limit(self.point(eps, q, p, lp, le, status))
            }
        }
    }

    pub fn best_many(&self, q: &[f64], p: &[f64]) -> Result<crate::batch::PointColumns> {
        crate::batch::map_parallel(q, p, &self.limits, |q, p| self.best_unchecked(q, p))
    }
}

#[cfg(test)]
mod evaluate_many_tests {
    use super::*;
    use crate::grid::{Axis, Grid3};

    fn pump() -> VariableDisplacementPump {
        let s = Axis::uniform("speed", 50.0, 200.0, 4).unwrap();
        let p = Axis::uniform("pressure", 0.0, 30e6, 7).unwrap();
        let e = Axis::uniform("fraction", 0.0, 1.0, 6).unwrap();
        let (mut leak, mut torque) = (vec![], vec![]);
        for &w in s.nodes() {
            for &dp in p.nodes() {
                for &eps in e.nodes() {
                    leak.push(3e-12 * dp * (1.0 + eps) * (1.0 + w / 500.0));
                    torque.push(2.0 + 0.02 * w + 1e-7 * dp * eps);
                }
            }
        }
        let unit = VariableUnit::new(
            4.45e-6,
            Grid3::new("leak", s.clone(), p.clone(), e.clone(), leak).unwrap(),
            Grid3::new("torque", s, p, e, torque).unwrap(),
        )
        .unwrap();
        VariableDisplacementPump::new(unit, 110.0, 0.14).unwrap()
    }

    #[test]
    fn evaluate_many_is_evaluate_at_every_pair() {
        let pump = pump();
        let eps: Vec<f64> = (0..40).map(|k| k as f64 / 39.0).collect();
        let p: Vec<f64> = (0..40).map(|k| 0.7e6 * k as f64).collect();
        let columns = pump.evaluate_many(&eps, &p).unwrap();
        assert_eq!(columns.len(), eps.len());
        for k in 0..eps.len() {
            assert_eq!(columns.get(k), pump.evaluate(eps[k], p[k]).unwrap());
        }
        assert!(pump.evaluate_many(&[], &[]).unwrap().is_empty());
    }

    #[test]
    fn evaluate_many_names_the_offending_index() {
        let pump = pump();
        let e = pump.evaluate_many(&[0.5, -0.1], &[1e7; 2]).unwrap_err();
        assert!(e.to_string().starts_with("eps[1]: must be >= 0"), "{e}");
        let e = pump
            .evaluate_many(&[0.5; 3], &[1e7, f64::NAN, 1e7])
            .unwrap_err();
        assert!(e.to_string().starts_with("p[1]:"), "{e}");
        let e = pump.evaluate_many(&[0.5; 2], &[1e7; 3]).unwrap_err();
        assert!(e.to_string().starts_with("p: length 3"), "{e}");
    }
}
