//! The conventional baseline: one variable-displacement unit at a fixed speed.

use crate::error::{require_non_negative, require_positive, CoreError, Result};
use crate::grid::{Grid2, Located};
use crate::search::{solve_delivery, OperatingPoint, Status};
use crate::unit::VariableUnit;

/// A variable-displacement pump at fixed speed whose controller sets ε for the demand.
#[derive(Debug, Clone)]
pub struct VariableDisplacementPump {
    unit: VariableUnit,
    speed: f64,
    /// Swash-plate time constant τ_p of Eq. 10, s (used by the plant).
    tau: f64,
    /// The unit's loss maps at this speed, over pressure × ε.
    leakage: Grid2,
    torque_loss: Grid2,
}

impl VariableDisplacementPump {
    pub fn new(unit: VariableUnit, speed: f64, tau: f64) -> Result<Self> {
        require_positive("speed", speed)?;
        if speed > crate::search::MAX_SPEED {
            return Err(CoreError::invalid(
                "speed",
                format!(
                    "{speed} rad/s is beyond any shaft (at most {} rad/s)",
                    crate::search::MAX_SPEED
                ),
            ));
        }
        require_non_negative("tau", tau)?;
        let leakage = unit.leakage().slice_x(speed);
        let torque_loss = unit.torque_loss().slice_x(speed);
        Ok(VariableDisplacementPump {
            unit,
            speed,
            tau,
            leakage,
            torque_loss,
        })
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

    /// The operating point at displacement fraction `eps` and pressure `p`.
    pub fn evaluate(&self, eps: f64, p: f64) -> Result<OperatingPoint> {
        require_non_negative("eps", eps)?;
        require_non_negative("p", p)?;
        crate::search::check_demand_limits(None, 0.0, p)?;
        let (lp, le) = (self.leakage.x().locate(p), self.leakage.y().locate(eps));
        let q = self.speed * eps * self.unit.max_displacement() - self.leakage.eval_located(lp, le);
        Ok(self.point(eps, q, p, lp, le, Status::Feasible))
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
        let d = eps * self.unit.max_displacement();
        let t_th = p * d;
        let torque = t_th + self.torque_loss.eval_located(lp, le);
        let q_th = self.speed * d;
        let eta_v = if q_th > 0.0 {
            (q / q_th).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let eta_m = if t_th > 0.0 && torque > 0.0 {
            t_th / torque
        } else {
            0.0
        };
        OperatingPoint {
            status,
            combination: 1,
            speed: self.speed,
            displacement_fraction: eps,
            flow: q,
            eta_v,
            eta_m,
            eta_g: eta_v * eta_m,
            torque,
            power_in: torque * self.speed,
            power_out: p * q,
        }
    }

    pub fn best(&self, q: f64, p: f64) -> Result<OperatingPoint> {
        crate::search::check_demand(q, p)?;
        Ok(self.best_unchecked(q, p))
    }

    /// The displacement that delivers `q` at `p` (ε solved against the leakage map);
    /// zero demand holds pressure at the ε that just covers the leakage (`Standby`).
    #[inline]
    pub fn best_unchecked(&self, q: f64, p: f64) -> OperatingPoint {
        let lp = self.leakage.x().locate(p);
        let ne = self.leakage.y().len();
        let values = self.leakage.values();
        let row = |k: usize| {
            let (a, b) = (lp.lower * ne + k, lp.upper * ne + k);
            values[a] * (1.0 - lp.weight) + values[b] * lp.weight
        };
        let d = self.speed * self.unit.max_displacement();
        match solve_delivery(self.leakage.y().nodes(), row, d, q, 1.0) {
            None => OperatingPoint::unserved(Status::AboveMaximum),
            Some(eps) => {
                let le = self.leakage.y().locate(eps);
                let status = if q == 0.0 {
                    Status::Standby
                } else {
                    Status::Feasible
                };
                self.point(eps, q, p, lp, le, status)
            }
        }
    }

    pub fn best_many(&self, q: &[f64], p: &[f64]) -> Result<crate::batch::PointColumns> {
        crate::batch::map_parallel(q, p, |q, p| self.best_unchecked(q, p))
    }
}
