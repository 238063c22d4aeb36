//! The digital pump: N fixed units on one shaft, each delivering to the system or
//! vented to tank, the shaft speed free within a range (or restricted to a set).
//!
//! This file holds the pump and its single-demand API; the rest lives by concept:
//! [`config`] (settings and their checks), `kernel` (one combination's solve), `search`
//! (the best over combinations), `batch` (many demands, the shortlist).

mod batch;
mod config;
mod kernel;
mod search;
#[cfg(test)]
mod tests;

pub use config::{DigitalPumpConfig, SpeedMode};

use super::blocks::SearchBlocks;
use super::combination::{Combination, CombinationTable};
use super::shortlist::Shortlist;
use crate::batch::PointColumns;
use crate::demand::{check_demand_within, check_speed_within, Limits, MAX_SPEED};
use crate::drive::Drive;
use crate::error::{require_non_negative, require_same_len, CoreError, Result};
use crate::point::{OperatingPoint, PointState, Status};
use crate::unit::{join, FixedUnit};
use std::sync::OnceLock;

/// Most units a digital pump may have (4095 combinations).
pub const MAX_UNITS: usize = 12;

/// N fixed units on one shaft.
#[derive(Debug, Clone)]
pub struct DigitalPump {
    units: Vec<FixedUnit>,
    config: DigitalPumpConfig,
    mode: SpeedMode,
    table: CombinationTable,
    /// The table's combinations in blocks for the search's bounds (boxed: the pump is
    /// moved around by value).
    blocks: Box<SearchBlocks>,
    /// Per pressure node, the greatest leakage of any combination (pruning bound).
    leakage_max: Vec<f64>,
    /// Per pressure node, the most flow any combination delivers at the highest speed
    /// ([`most_flow`]).
    most_flow: Vec<f64>,
    /// Per pressure node, the least leakage and the least loss torque of any
    /// combination at any speed (bounds that end scans in displacement order early).
    leakage_least: Vec<f64>,
    torque_loss_least: Vec<f64>,
    /// Built on the first large batch (continuous speed only); `None` inside: not worth it.
    shortlist: OnceLock<Option<Shortlist>>,
    /// The pressures it answers for (a margin past its maps' data).
    limits: Limits,
    /// The electric drive: with one, the search minimises electrical power and respects
    /// its torque limit; without, an ideal speed source (shaft power).
    drive: Option<Drive>,
    /// The standby point (every demand of 0 answers it: a fifth of a machine's cycle).
    standby: OnceLock<OperatingPoint>,
}

impl DigitalPump {
    pub fn new(units: Vec<FixedUnit>, config: DigitalPumpConfig) -> Result<Self> {
        if units.is_empty() || units.len() > MAX_UNITS {
            return Err(CoreError::invalid(
                "units",
                format!(
                    "a digital pump has 1 to {MAX_UNITS} units, got {}",
                    units.len()
                ),
            ));
        }
        let mode = config.validate()?;
        let extent = units.iter().fold(None, |acc, u| join(acc, u.data_extent()));
        let speeds = extent.map(|e| e[0]);
        check_speed_within("speed_min", config.speed_min, speeds)?;
        check_speed_within("speed_max", config.speed_max, speeds)?;
        if let SpeedMode::Discrete(list) = &mode {
            for &s in list {
                check_speed_within("speeds", s, speeds)?;
            }
        }
        let limits = Limits::of_data(extent.map(|e| e[1].1));
        let table = CombinationTable::build(&units, config.vent_pressure)?;
        let np = table.pressure.len();
        let leakage_max = (0..np)
            .map(|j| {
                table
                    .combinations
                    .iter()
                    .map(|c| table.bounds(c).1[j])
                    .fold(0.0, f64::max)
            })
            .collect();
        let most_flow = most_flow(&table, config.speed_span(&mode).1);
        // Per pressure node, the least of a per-combination bound over all of them.
        let node_least = |which: usize| -> Vec<f64> {
            (0..np)
                .map(|j| {
                    table
                        .combinations
                        .iter()
                        .map(|c| {
                            let (lmin, _, tmin) = table.bounds(c);
                            [lmin, tmin][which][j]
                        })
                        .fold(f64::INFINITY, f64::min)
                })
                .collect()
        };
        let (leakage_least, torque_loss_least) = (node_least(0), node_least(1));
        Ok(DigitalPump {
            units,
            config,
            mode,
            blocks: Box::new(SearchBlocks::build(&table)),
            table,
            leakage_max,
            most_flow,
            leakage_least,
            torque_loss_least,
            shortlist: OnceLock::new(),
            limits,
            drive: None,
            standby: OnceLock::new(),
        })
    }

    /// This pump driven by `drive` (a motor and inverter) instead of an ideal source.
    pub fn with_drive(self, drive: Option<Drive>) -> Self {
        DigitalPump {
            drive,
            shortlist: OnceLock::new(),
            standby: OnceLock::new(),
            ..self
        }
    }

    /// The drive, if any (None: an ideal speed source).
    pub fn drive(&self) -> Option<&Drive> {
        self.drive.as_ref()
    }

    /// What the search minimises at shaft speed `omega` and torque `torque`: the shaft
    /// power, or with a drive its electrical power (infinite past its torque limit).
    #[inline(always)]
    pub(crate) fn input_power(&self, omega: f64, torque: f64) -> f64 {
        match &self.drive {
            None => torque * omega,
            Some(d) => d.input_power(omega, torque),
        }
    }

    /// The drive's loss at (`omega`, `torque`) and whether its map extrapolates there.
    #[inline(always)]
    pub(crate) fn drive_terms(&self, omega: f64, torque: f64) -> (f64, bool) {
        match &self.drive {
            None => (0.0, false),
            Some(d) => (
                d.loss_power(omega, torque),
                d.is_extrapolated(omega, torque),
            ),
        }
    }

    /// The pressures this pump answers for: [`Limits`].
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The most it delivers: every unit at the highest speed, unloaded, m³/s.
    pub fn max_flow(&self) -> f64 {
        let all = self
            .table
            .find(self.all_units())
            .expect("the full combination");
        self.evaluate_unchecked(all, self.speed_span().1, 0.0).flow
    }

    pub fn units(&self) -> &[FixedUnit] {
        &self.units
    }
    pub fn config(&self) -> &DigitalPumpConfig {
        &self.config
    }
    pub fn mode(&self) -> &SpeedMode {
        &self.mode
    }
    pub fn table(&self) -> &CombinationTable {
        &self.table
    }
    /// Number of non-empty combinations, 2^N − 1.
    pub fn combination_count(&self) -> usize {
        self.table.combinations.len()
    }
    /// The mask with every unit active.
    pub fn all_units(&self) -> u32 {
        (1u32 << self.units.len()) - 1
    }
    /// The lowest and highest speed the pump can run at (the listed ones in discrete mode).
    pub fn speed_span(&self) -> (f64, f64) {
        self.config.speed_span(&self.mode)
    }

    /// The best operating point for demand `q` (m³/s) at load pressure `p` (Pa).
    pub fn best(&self, q: f64, p: f64) -> Result<OperatingPoint> {
        check_demand_within(&self.limits, q, p)?;
        Ok(self.best_unchecked(q, p))
    }

    /// Every feasible operating point for the demand, best first.
    pub fn candidates(&self, q: f64, p: f64) -> Result<Vec<OperatingPoint>> {
        check_demand_within(&self.limits, q, p)?;
        if q == 0.0 {
            return Ok(vec![self.standby()]);
        }
        let ly = self.table.pressure.locate(p);
        let mut out: Vec<OperatingPoint> = self
            .table
            .combinations
            .iter()
            .filter_map(|c| {
                let (omega, delivered, lx) = self.speed_for(c, q, ly)?;
                let point = self.point(c, omega, delivered, p, lx, ly);
                self.within_torque_limit(&point).then_some(point)
            })
            .collect();
        out.sort_by(|a, b| {
            a.power_electrical
                .total_cmp(&b.power_electrical)
                .then(a.active_units().cmp(&b.active_units()))
                .then(a.speed.total_cmp(&b.speed))
        });
        Ok(out)
    }

    /// The point at which combination `mask` serves `q` (> 0) at `p`: the speed, power
    /// and losses from the search's own solve ([`Self::serving`]'s numbers), so a
    /// combination held by the controller and the engine's best compare like for like.
    /// `None` if it cannot serve the demand within the speed range and the drive's
    /// torque limit (or `mask` is 0 or not this pump's). `q` and `p` must be finite and
    /// >= 0.
    pub fn serve_with(&self, mask: u32, q: f64, p: f64) -> Option<OperatingPoint> {
        let c = self.combination(mask).filter(|_| mask != 0 && q > 0.0)?;
        self.solved_for(c, q, p)
    }

    /// Whether the drive (if any) can give the point's shaft torque at its speed.
    fn within_torque_limit(&self, point: &OperatingPoint) -> bool {
        self.drive
            .as_ref()
            .is_none_or(|d| point.torque <= d.torque_max(point.speed))
    }

    /// Combination `mask` (0: all vented), if it names units of this pump.
    fn combination(&self, mask: u32) -> Option<&Combination> {
        (mask <= self.all_units())
            .then(|| self.table.find(mask))
            .flatten()
    }

    /// The operating point of combination `mask` at speed `omega` and pressure `p`,
    /// whatever it delivers (no solve, no range check): for plots, tables and the
    /// controller's fallbacks.
    pub fn evaluate(&self, mask: u32, omega: f64, p: f64) -> Result<OperatingPoint> {
        require_non_negative("omega", omega)?;
        require_non_negative("p", p)?;
        self.limits.check(None, 0.0, p)?;
        if omega > MAX_SPEED {
            return Err(CoreError::invalid(
                "omega",
                format!("{omega} rad/s is beyond any shaft (at most {MAX_SPEED} rad/s)"),
            ));
        }
        let n = self.units.len();
        let combo = self.combination(mask).ok_or_else(|| {
            CoreError::invalid(
                "combination",
                format!("mask {mask:#b} names a unit beyond the pump's {n} units"),
            )
        })?;
        Ok(self.evaluate_unchecked(combo, omega, p))
    }

    /// [`Self::evaluate`] of a combination of this pump, `omega` and `p` already checked.
    pub(crate) fn evaluate_unchecked(
        &self,
        combo: &Combination,
        omega: f64,
        p: f64,
    ) -> OperatingPoint {
        let (lx, ly) = (
            self.table.speed.locate(omega),
            self.table.pressure.locate(p),
        );
        let q = omega * combo.displacement - self.bilinear(self.table.leakage(combo), lx, ly);
        let mut point = self.point(combo, omega, q, p, lx, ly);
        if combo.mask == 0 {
            point.status = Status::Standby;
            point.power_out = 0.0;
        }
        point
    }

    /// The point of most flow against `p` within the drive's torque limit, over every
    /// combination at the lowest and highest speed and the maps' speeds between (the
    /// controller's command when no combination serves the demand within the limit):
    /// the first such point a scan in displacement order meets, as evaluating them all
    /// would choose, but found from the largest displacements down, where a scan ends as
    /// soon as no smaller combination can deliver more even at the top speed. `None`
    /// when no point is within the limit.
    pub(crate) fn most_within_torque(&self, p: f64) -> Option<OperatingPoint> {
        let (slow, fast) = self.speed_span();
        let ly = self.table.pressure.locate(p);
        let between = self.table.speed.nodes().iter().copied();
        let speeds: Vec<(f64, crate::grid::Located, f64)> = [slow, fast]
            .into_iter()
            .chain(between.filter(|&w| w > slow && w < fast))
            .map(|w| {
                let limit = self
                    .drive
                    .as_ref()
                    .map_or(f64::INFINITY, |d| d.torque_max(w));
                (w, self.table.speed.locate(w), limit)
            })
            .collect();
        // The point's own arithmetic (`evaluate_unchecked`), so values compare exactly.
        let within = |c: &Combination, &(w, lx, limit): &(f64, crate::grid::Located, f64)| {
            let flow = w * c.displacement - self.bilinear(self.table.leakage(c), lx, ly);
            let torque = p * c.displacement + self.bilinear(self.table.torque_loss(c), lx, ly);
            (torque <= limit).then_some(flow)
        };
        let l_least = self.leakage_least[ly.lower].min(self.leakage_least[ly.upper]);
        let cannot_reach = |c: &Combination, flow: f64| fast * c.displacement - l_least < flow;
        // No combination's loss torque lies below this here: one whose p·D plus it is past
        // a speed's limit is past it there (the margin covers interpolation's rounding),
        // and past the greatest limit it is past every speed's, so it is passed over
        // without evaluating (the largest displacements, often most of them).
        let t_least = self.torque_loss_least[ly.lower].min(self.torque_loss_least[ly.upper]);
        let past = |c: &Combination, limit: f64| {
            p * c.displacement + t_least > limit * (1.0 + 1e-12) + 1e-12
        };
        let limit_most = speeds.iter().map(|s| s.2).fold(0.0, f64::max);
        let combos = &self.table.combinations;
        let mut most = f64::NEG_INFINITY;
        for c in combos.iter().rev() {
            if cannot_reach(c, most) {
                break;
            }
            if past(c, limit_most) {
                continue;
            }
            for s in speeds.iter().filter(|s| !past(c, s.2)) {
                most = within(c, s).map_or(most, |f| f.max(most));
            }
        }
        combos
            .iter()
            .filter(|c| !cannot_reach(c, most))
            .find_map(|c| {
                let s = speeds
                    .iter()
                    .find(|s| !past(c, s.2) && within(c, s) == Some(most))?;
                Some(self.evaluate_unchecked(c, s.0, p))
            })
    }

    /// The combination of least input power delivering at least `q` at speed `omega`
    /// against `p` (ties to fewer units), with its point: what evaluating every
    /// combination there and comparing would choose, but only the winner's point is
    /// built (the controller's fallback below the minimum flow).
    pub(crate) fn least_power_delivering(
        &self,
        q: f64,
        omega: f64,
        p: f64,
    ) -> Option<OperatingPoint> {
        let (lx, ly) = (
            self.table.speed.locate(omega),
            self.table.pressure.locate(p),
        );
        let mut chosen: Option<(&Combination, f64)> = None;
        // No combination's loss torque lies below this here, so a larger displacement
        // (they come in increasing order) needs at least (p·D + least)·ω.
        let t_least = self.torque_loss_least[ly.lower].min(self.torque_loss_least[ly.upper]);
        for c in &self.table.combinations {
            if chosen.is_some_and(|(_, least)| (p * c.displacement + t_least) * omega > least) {
                break;
            }
            let flow = omega * c.displacement - self.bilinear(self.table.leakage(c), lx, ly);
            if flow < q {
                continue;
            }
            // The point's own arithmetic (`OperatingPoint::evaluate`), so the choice is
            // the one full evaluations would make.
            let torque = p * c.displacement + self.bilinear(self.table.torque_loss(c), lx, ly);
            let power = torque * omega + self.drive_terms(omega, torque).0;
            let better = chosen.is_none_or(|(b, least)| {
                power < least || (power == least && c.units() < b.units())
            });
            if better {
                chosen = Some((c, power));
            }
        }
        chosen.map(|(c, _)| self.evaluate_unchecked(c, omega, p))
    }

    /// [`Self::evaluate`] of combination `mask` at every pair `(omega[i], p[i])`, as
    /// columns (for plots and tables: a combination's curve over speed or pressure).
    ///
    /// The slices must have one length. Each pair goes through the one point
    /// evaluation; an error names the first offending index (`omega[3]: must be >= 0`),
    /// a mask naming no combination of this pump is refused before any point.
    pub fn evaluate_many(&self, mask: u32, omega: &[f64], p: &[f64]) -> Result<PointColumns> {
        require_same_len(("omega", omega.len()), ("p", p.len()))?;
        if self.combination(mask).is_none() {
            let n = self.units.len();
            return Err(CoreError::invalid(
                "combination",
                format!("mask {mask:#b} names a unit beyond the pump's {n} units"),
            ));
        }
        omega
            .iter()
            .zip(p)
            .enumerate()
            .map(|(i, (&w, &p))| self.evaluate(mask, w, p).map_err(|e| e.at_index(i)))
            .collect()
    }

    /// All units vented at the standby speed.
    pub fn standby(&self) -> OperatingPoint {
        *self.standby.get_or_init(|| self.standby_point())
    }

    fn standby_point(&self) -> OperatingPoint {
        let omega = self.config.standby_speed;
        let lx = self.table.speed.locate(omega);
        let ly = self.table.pressure.locate(0.0);
        let torque_loss = self.bilinear(self.table.torque_loss(&self.table.vented), lx, ly);
        let (drive_loss, drive_extrapolated) = self.drive_terms(omega, torque_loss);
        let extrapolated =
            self.table.extrapolated(&self.table.vented, lx, ly) || drive_extrapolated;
        OperatingPoint::evaluate(PointState {
            status: Status::Standby,
            combination: 0,
            speed: omega,
            displacement_fraction: 0.0,
            displacement: 0.0,
            flow: 0.0,
            pressure: 0.0,
            torque_loss,
            drive_loss,
            extrapolated,
        })
    }

    /// Delivered flow range at pressure `p`: (least positive flow at the lowest speed,
    /// greatest flow at the highest speed).
    pub fn flow_range(&self, p: f64) -> Result<(f64, f64)> {
        require_non_negative("p", p)?;
        self.limits.check(None, 0.0, p)?;
        let (slowest, fastest) = self.speed_span();
        let flow = |c: &Combination, omega: f64| self.evaluate_unchecked(c, omega, p).flow;
        let least = self
            .table
            .combinations
            .iter()
            .map(|c| flow(c, slowest))
            .filter(|&f| f > 0.0)
            .fold(f64::INFINITY, f64::min);
        let most = self
            .table
            .combinations
            .iter()
            .map(|c| flow(c, fastest))
            .fold(0.0, f64::max);
        Ok((if least.is_finite() { least } else { 0.0 }, most))
    }
}

/// Per pressure node, the most flow any combination delivers at the highest speed,
/// `fastest`. Between two nodes no combination delivers more than the greater
/// (interpolation in pressure is a convex combination), so a demand above it is above
/// the maximum without evaluating every combination.
fn most_flow(table: &CombinationTable, fastest: f64) -> Vec<f64> {
    let np = table.pressure.len();
    let lx = table.speed.locate(fastest);
    (0..np)
        .map(|j| {
            let flow = |c: &Combination| {
                let at = |i: usize| table.leakage(c)[i * np + j];
                fastest * c.displacement
                    - (at(lx.lower) * (1.0 - lx.weight) + at(lx.upper) * lx.weight)
            };
            table.combinations.iter().map(flow).fold(0.0, f64::max)
        })
        .collect()
}

#[cfg(test)]
mod evaluate_many_tests {
    use super::*;
    use crate::fixtures::gear_unit;

    fn pump() -> DigitalPump {
        let units = [4.0, 5.5, 8.0].map(gear_unit).to_vec();
        DigitalPump::new(units, DigitalPumpConfig::default()).unwrap()
    }

    #[test]
    fn evaluate_many_is_evaluate_at_every_pair() {
        let pump = pump();
        let omega: Vec<f64> = (0..50).map(|k| 40.0 + 3.0 * k as f64).collect();
        let p: Vec<f64> = (0..50).map(|k| 1e6 * (k % 7) as f64).collect();
        for mask in [0, 1, 0b101, 0b111] {
            let columns = pump.evaluate_many(mask, &omega, &p).unwrap();
            assert_eq!(columns.len(), omega.len());
            for k in 0..omega.len() {
                assert_eq!(columns.get(k), pump.evaluate(mask, omega[k], p[k]).unwrap());
            }
        }
        assert!(pump.evaluate_many(0b11, &[], &[]).unwrap().is_empty());
    }

    #[test]
    fn evaluate_many_names_the_offending_index() {
        let pump = pump();
        let e = pump
            .evaluate_many(1, &[100.0, 100.0, -1.0, f64::NAN], &[1e7; 4])
            .unwrap_err();
        assert!(e.to_string().starts_with("omega[2]: must be >= 0"), "{e}");
        let e = pump
            .evaluate_many(1, &[100.0; 3], &[1e7, 1e7, f64::INFINITY])
            .unwrap_err();
        assert!(e.to_string().starts_with("p[2]:"), "{e}");
        let e = pump.evaluate_many(1, &[100.0; 3], &[1e7; 2]).unwrap_err();
        assert!(e.to_string().starts_with("p: length 2"), "{e}");
        // A mask beyond the units is refused even with no points to evaluate.
        let e = pump.evaluate_many(0b1000, &[], &[]).unwrap_err();
        assert!(e.to_string().starts_with("combination:"), "{e}");
        let e = pump.evaluate_many(1, &[2e5], &[1e7]).unwrap_err();
        assert!(e.to_string().starts_with("omega[0]:"), "{e}");
    }
}
