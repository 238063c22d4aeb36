//! The digital pump: N fixed units on one shaft, each delivering to the system or
//! vented to tank, the shaft speed free within a range (or restricted to a set).

use super::combination::{Combination, CombinationTable};
use crate::error::{require_finite, require_non_negative, require_positive, CoreError, Result};
use crate::grid::Located;
use crate::search::{solve_delivery, OperatingPoint, Status};
use crate::unit::FixedUnit;

/// Most units a digital pump may have (4095 combinations).
pub const MAX_UNITS: usize = 12;

/// Relative power difference below which two candidates tie (then fewer units win,
/// then the lower speed).
const TIE: f64 = 1e-12;

/// Settings of a digital pump, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalPumpConfig {
    /// Lowest and highest shaft speed, rad/s.
    pub speed_min: f64,
    pub speed_max: f64,
    /// Shaft speed with no demand (all units vented), rad/s.
    pub standby_speed: f64,
    /// Pressure rise across vented units, Pa. They discharge through their open on/off
    /// valves to tank; with the paper's valve (d = 46 mm, x = 1 mm) that costs a few kPa
    /// at full flow, so 0 Pa (tank pressure) is the default.
    pub vent_pressure: f64,
    /// `Some(speeds)`: only these shaft speeds are available (a stepped motor, or one
    /// speed for the fixed-speed digital pump); `None`: any speed in the range.
    pub speeds: Option<Vec<f64>>,
}

impl Default for DigitalPumpConfig {
    fn default() -> Self {
        let rpm = std::f64::consts::PI / 30.0;
        DigitalPumpConfig {
            speed_min: 500.0 * rpm,
            speed_max: 1700.0 * rpm,
            standby_speed: 1000.0 * rpm,
            vent_pressure: 0.0,
            speeds: None,
        }
    }
}

/// How the shaft speed is chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedMode {
    /// Solved per combination so that the delivered flow equals the demand.
    Continuous,
    /// The lowest listed speed (sorted, within the range) that delivers at least the
    /// demand; the excess goes over the relief valve.
    Discrete(Vec<f64>),
}

/// N fixed units on one shaft.
#[derive(Debug, Clone)]
pub struct DigitalPump {
    units: Vec<FixedUnit>,
    config: DigitalPumpConfig,
    mode: SpeedMode,
    table: CombinationTable,
    /// Largest combination leakage anywhere (pruning bound).
    leakage_max: f64,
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
        require_positive("speed_min", config.speed_min)?;
        require_positive("speed_max", config.speed_max)?;
        if config.speed_max <= config.speed_min {
            return Err(CoreError::invalid(
                "speed_range",
                format!(
                    "maximum speed {} rad/s must exceed minimum speed {} rad/s",
                    config.speed_max, config.speed_min
                ),
            ));
        }
        require_positive("standby_speed", config.standby_speed)?;
        require_non_negative("vent_pressure", config.vent_pressure)?;
        let mode = match &config.speeds {
            None => SpeedMode::Continuous,
            Some(list) => {
                for (i, &s) in list.iter().enumerate() {
                    require_positive(&format!("speeds[{i}]"), s)?;
                }
                let mut kept: Vec<f64> = list
                    .iter()
                    .copied()
                    .filter(|&s| {
                        s >= config.speed_min * (1.0 - 1e-12)
                            && s <= config.speed_max * (1.0 + 1e-12)
                    })
                    .collect();
                kept.sort_by(f64::total_cmp);
                kept.dedup();
                if kept.is_empty() {
                    return Err(CoreError::invalid(
                        "speeds",
                        format!(
                            "none of the {} speeds lies in the speed range {}–{} rad/s",
                            list.len(),
                            config.speed_min,
                            config.speed_max
                        ),
                    ));
                }
                SpeedMode::Discrete(kept)
            }
        };
        let table = CombinationTable::build(&units, config.vent_pressure)?;
        let leakage_max = table
            .combinations
            .iter()
            .map(|c| c.leakage_max)
            .fold(0.0, f64::max);
        Ok(DigitalPump {
            units,
            config,
            mode,
            table,
            leakage_max,
        })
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

    fn check_demand(q: f64, p: f64) -> Result<()> {
        require_non_negative("q", q)?;
        require_non_negative("p", p)?;
        Ok(())
    }

    /// The best operating point for demand `q` (m³/s) at load pressure `p` (Pa).
    pub fn best(&self, q: f64, p: f64) -> Result<OperatingPoint> {
        Self::check_demand(q, p)?;
        Ok(self.best_unchecked(q, p))
    }

    /// Every feasible operating point for the demand, best first.
    pub fn candidates(&self, q: f64, p: f64) -> Result<Vec<OperatingPoint>> {
        Self::check_demand(q, p)?;
        if q == 0.0 {
            return Ok(vec![self.standby()]);
        }
        let ly = self.table.pressure.locate(p);
        let mut out: Vec<OperatingPoint> = self
            .table
            .combinations
            .iter()
            .filter_map(|c| self.serve(c, q, p, ly))
            .collect();
        out.sort_by(|a, b| {
            a.power_in
                .total_cmp(&b.power_in)
                .then(a.active_units().cmp(&b.active_units()))
                .then(a.speed.total_cmp(&b.speed))
        });
        Ok(out)
    }

    /// The operating point of combination `mask` at speed `omega` and pressure `p`,
    /// whatever it delivers (no solve, no range check): for plots and tables.
    pub fn evaluate(&self, mask: u32, omega: f64, p: f64) -> Result<OperatingPoint> {
        require_non_negative("omega", omega)?;
        require_non_negative("p", p)?;
        let n = self.units.len();
        if mask >= (1u32 << n) {
            return Err(CoreError::invalid(
                "combination",
                format!("mask {mask:#b} names a unit beyond the pump's {n} units"),
            ));
        }
        let combo = if mask == 0 {
            &self.table.vented
        } else {
            self.table
                .combinations
                .iter()
                .find(|c| c.mask == mask)
                .expect("every non-empty mask is tabulated")
        };
        let (lx, ly) = (
            self.table.speed.locate(omega),
            self.table.pressure.locate(p),
        );
        let leak = self.bilinear(&combo.leakage, lx, ly);
        let q = omega * combo.displacement - leak;
        let mut point = self.point(combo, omega, q, p, lx, ly);
        if mask == 0 {
            point.status = Status::Standby;
            point.power_out = 0.0;
        }
        Ok(point)
    }

    /// All units vented at the standby speed.
    pub fn standby(&self) -> OperatingPoint {
        let omega = self.config.standby_speed;
        let lx = self.table.speed.locate(omega);
        let ly = self.table.pressure.locate(0.0);
        let torque = self.bilinear(&self.table.vented.torque_loss, lx, ly);
        OperatingPoint {
            status: Status::Standby,
            combination: 0,
            speed: omega,
            displacement_fraction: 0.0,
            flow: 0.0,
            eta_v: 0.0,
            eta_m: 0.0,
            eta_g: 0.0,
            torque,
            power_in: torque * omega,
            power_out: 0.0,
        }
    }

    #[inline]
    fn bilinear(&self, table: &[f64], lx: Located, ly: Located) -> f64 {
        let np = self.table.pressure.len();
        let at = |i: usize| {
            table[i * np + ly.lower] * (1.0 - ly.weight) + table[i * np + ly.upper] * ly.weight
        };
        at(lx.lower) * (1.0 - lx.weight) + at(lx.upper) * lx.weight
    }

    /// Builds the point of combination `c` running at `omega`, delivering `q`.
    #[inline]
    fn point(
        &self,
        c: &Combination,
        omega: f64,
        q: f64,
        p: f64,
        lx: Located,
        ly: Located,
    ) -> OperatingPoint {
        let torque_loss = self.bilinear(&c.torque_loss, lx, ly);
        let t_th = p * c.displacement;
        let torque = t_th + torque_loss;
        let q_th = omega * c.displacement;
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
            status: Status::Feasible,
            combination: c.mask,
            speed: omega,
            displacement_fraction: 1.0,
            flow: q,
            eta_v,
            eta_m,
            eta_g: eta_v * eta_m,
            torque,
            power_in: torque * omega,
            power_out: p * q,
        }
    }

    /// Combination `c` serving demand `q` at `p`, if it can within the speed limits.
    #[inline]
    fn serve(&self, c: &Combination, q: f64, p: f64, ly: Located) -> Option<OperatingPoint> {
        let np = self.table.pressure.len();
        let (lo, hi, w) = (ly.lower, ly.upper, ly.weight);
        let leak_row = |i: usize| c.leakage[i * np + lo] * (1.0 - w) + c.leakage[i * np + hi] * w;
        match &self.mode {
            SpeedMode::Continuous => {
                let omega = solve_delivery(
                    self.table.speed.nodes(),
                    leak_row,
                    c.displacement,
                    q,
                    self.config.speed_max,
                )?;
                if omega < self.config.speed_min {
                    return None;
                }
                let lx = self.table.speed.locate(omega);
                Some(self.point(c, omega, q, p, lx, ly))
            }
            SpeedMode::Discrete(speeds) => {
                let start = speeds.partition_point(|&s| s * c.displacement < q);
                speeds[start..].iter().find_map(|&omega| {
                    let lx = self.table.speed.locate(omega);
                    let delivered = omega * c.displacement - self.bilinear(&c.leakage, lx, ly);
                    (delivered >= q).then(|| self.point(c, omega, delivered, p, lx, ly))
                })
            }
        }
    }

    /// `best` without input checks: `q` and `p` must be finite and >= 0.
    #[inline]
    pub fn best_unchecked(&self, q: f64, p: f64) -> OperatingPoint {
        if q == 0.0 {
            return self.standby();
        }
        let ly = self.table.pressure.locate(p);
        let combos = &self.table.combinations;
        // Only combinations with q/ω_max <= D <= (q + max leakage)/ω_min can deliver q.
        let d_lo = q / self.config.speed_max;
        let d_hi = (q + self.leakage_max) / self.config.speed_min;
        let start = combos.partition_point(|c| c.displacement < d_lo * (1.0 - 1e-12));
        let mut best: Option<OperatingPoint> = None;
        for c in &combos[start..] {
            if c.displacement > d_hi * (1.0 + 1e-12) {
                break;
            }
            if let Some(b) = &best {
                // Shaft power is at least p·q + T_loss,min·q/D (speed >= q/D).
                let bound = p * q + c.torque_loss_min * q / c.displacement;
                if bound > b.power_in * (1.0 + TIE) {
                    continue;
                }
            }
            if let Some(candidate) = self.serve(c, q, p, ly) {
                best = Some(match best {
                    Some(b) if !better(&candidate, &b) => b,
                    _ => candidate,
                });
            }
        }
        best.unwrap_or_else(|| OperatingPoint::unserved(self.classify_unserved(q, ly)))
    }

    /// Why no combination serves `q`: too little, too much, or a gap in coverage.
    fn classify_unserved(&self, q: f64, ly: Located) -> Status {
        let flows_at = |omega: f64| {
            let lx = self.table.speed.locate(omega);
            self.table
                .combinations
                .iter()
                .map(move |c| omega * c.displacement - self.bilinear(&c.leakage, lx, ly))
        };
        let (slowest, fastest) = match &self.mode {
            SpeedMode::Continuous => (self.config.speed_min, self.config.speed_max),
            SpeedMode::Discrete(s) => (s[0], s[s.len() - 1]),
        };
        let least = flows_at(slowest)
            .filter(|&f| f > 0.0)
            .fold(f64::INFINITY, f64::min);
        let most = flows_at(fastest).fold(0.0, f64::max);
        if q < least {
            Status::BelowMinimum
        } else if q > most {
            Status::AboveMaximum
        } else {
            Status::Unreachable
        }
    }

    /// Best points for many demands, in parallel over all cores.
    pub fn best_many(&self, q: &[f64], p: &[f64]) -> Result<Vec<OperatingPoint>> {
        crate::batch::check_demands(q, p)?;
        Ok(crate::batch::map_parallel(q, p, |q, p| {
            self.best_unchecked(q, p)
        }))
    }

    /// Delivered flow range at pressure `p`: (least positive flow at the lowest speed,
    /// greatest flow at the highest speed).
    pub fn flow_range(&self, p: f64) -> Result<(f64, f64)> {
        require_finite("p", p)?;
        require_non_negative("p", p)?;
        let ly = self.table.pressure.locate(p);
        let (slowest, fastest) = match &self.mode {
            SpeedMode::Continuous => (self.config.speed_min, self.config.speed_max),
            SpeedMode::Discrete(s) => (s[0], s[s.len() - 1]),
        };
        let flow = |c: &Combination, omega: f64| {
            omega * c.displacement - self.bilinear(&c.leakage, self.table.speed.locate(omega), ly)
        };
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

/// Lower shaft power wins; within a tie, fewer active units, then the lower speed.
#[inline]
fn better(a: &OperatingPoint, b: &OperatingPoint) -> bool {
    let scale = a.power_in.abs().max(b.power_in.abs());
    if (a.power_in - b.power_in).abs() > TIE * scale {
        return a.power_in < b.power_in;
    }
    (a.active_units(), a.speed) < (b.active_units(), b.speed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Axis, Grid2};

    const PAPER: [f64; 3] = [6.36e-7, 8.75e-7, 1.27e-6];

    fn ideal_pump() -> DigitalPump {
        let units = PAPER
            .iter()
            .map(|&d| FixedUnit::ideal(d).unwrap())
            .collect();
        DigitalPump::new(units, DigitalPumpConfig::default()).unwrap()
    }

    /// Laminar leakage k·Δp·(1 + ω/400) and drag T0 + c·ω + f·Δp·D, on a coarse grid.
    fn lossy_unit(d: f64) -> FixedUnit {
        let s = Axis::uniform("speed", 0.0, 250.0, 11).unwrap();
        let p = Axis::uniform("pressure", 0.0, 30e6, 7).unwrap();
        let (mut leak, mut torque) = (vec![], vec![]);
        for &w in s.nodes() {
            for &dp in p.nodes() {
                leak.push(2e-12 * dp * (d / 1e-6) * (1.0 + w / 400.0));
                torque.push(0.3 + 0.004 * w + 0.08 * dp * d);
            }
        }
        FixedUnit::new(
            d,
            Grid2::new("leak", s.clone(), p.clone(), leak).unwrap(),
            Grid2::new("torque", s, p, torque).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn worked_check_five_feasible_combinations_at_6_lpm() {
        let pump = ideal_pump();
        let q = 1e-4;
        let c = pump.candidates(q, 10e6).unwrap();
        let mut masks: Vec<u32> = c.iter().map(|p| p.combination).collect();
        masks.sort();
        assert_eq!(masks, vec![0b001, 0b010, 0b011, 0b100, 0b101]);
        for point in &c {
            let d: f64 = (0..3)
                .filter(|i| point.combination & (1 << i) != 0)
                .map(|i| PAPER[i])
                .sum();
            assert!((point.speed - q / d).abs() < 1e-12 * point.speed);
            assert!((point.eta_v - 1.0).abs() < 1e-15 && point.eta_m == 1.0);
        }
    }

    #[test]
    fn delivered_flow_equals_demand_and_speed_stays_in_range() {
        let pump = DigitalPump::new(
            PAPER.iter().map(|&d| lossy_unit(d)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let cfg = pump.config().clone();
        for k in 0..200 {
            let q = 2e-5 + k as f64 * 2.1e-6;
            let p = 1e6 + (k % 23) as f64 * 1e6;
            let best = pump.best(q, p).unwrap();
            if best.status != Status::Feasible {
                continue;
            }
            let delivered: f64 = (0..3)
                .filter(|i| best.combination & (1 << i) != 0)
                .map(|i| pump.units()[i].flow(best.speed, p))
                .sum();
            assert!(
                (delivered - q).abs() <= 1e-9 * q,
                "q {q} delivered {delivered}"
            );
            assert!(best.speed >= cfg.speed_min && best.speed <= cfg.speed_max);
            assert!(best.eta_g > 0.0 && best.eta_g <= 1.0);
            // Torque counts vented units' drag at the vent pressure.
            let torque: f64 = (0..3)
                .map(|i| {
                    let dp = if best.combination & (1 << i) != 0 {
                        p
                    } else {
                        0.0
                    };
                    pump.units()[i].torque(best.speed, dp)
                })
                .sum();
            assert!((torque - best.torque).abs() < 1e-9 * torque);
        }
    }

    #[test]
    fn pruned_best_equals_the_best_candidate() {
        let pump = DigitalPump::new(
            PAPER.iter().map(|&d| lossy_unit(d)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        for k in 0..300 {
            let q = 1e-5 + k as f64 * 1.7e-6;
            let p = (k % 29) as f64 * 1e6;
            let best = pump.best(q, p).unwrap();
            let all = pump.candidates(q, p).unwrap();
            match all.first() {
                None => assert!(!best.status.is_served()),
                Some(first) => assert_eq!(best, *first),
            }
        }
    }

    #[test]
    fn statuses_for_zero_tiny_and_huge_demands() {
        let pump = ideal_pump();
        assert_eq!(pump.best(0.0, 1e7).unwrap().status, Status::Standby);
        assert_eq!(pump.best(1e-6, 1e7).unwrap().status, Status::BelowMinimum);
        assert_eq!(pump.best(1.0, 1e7).unwrap().status, Status::AboveMaximum);
        assert!(pump.best(f64::NAN, 1e7).is_err());
        assert!(pump.best(1e-4, -1.0).is_err());
        let sb = pump.best(0.0, 1e7).unwrap();
        assert_eq!(sb.speed, DigitalPumpConfig::default().standby_speed);
    }

    #[test]
    fn a_gap_in_coverage_is_reported() {
        // 1 and 10 cm³/rev over 1000–1200 rpm: flows between the two bands are unreachable.
        let units = vec![
            FixedUnit::ideal(1.59e-7).unwrap(),
            FixedUnit::ideal(1.59e-6).unwrap(),
        ];
        let rpm = std::f64::consts::PI / 30.0;
        let cfg = DigitalPumpConfig {
            speed_min: 1000.0 * rpm,
            speed_max: 1200.0 * rpm,
            ..Default::default()
        };
        let pump = DigitalPump::new(units, cfg).unwrap();
        assert_eq!(pump.best(5e-5, 1e7).unwrap().status, Status::Unreachable);
    }

    #[test]
    fn discrete_speeds_meet_or_exceed_the_demand() {
        let rpm = std::f64::consts::PI / 30.0;
        let cfg = DigitalPumpConfig {
            speeds: Some(vec![1500.0 * rpm]),
            ..Default::default()
        };
        let pump = DigitalPump::new(
            PAPER
                .iter()
                .map(|&d| FixedUnit::ideal(d).unwrap())
                .collect(),
            cfg,
        )
        .unwrap();
        let q = 1e-4;
        let best = pump.best(q, 1e7).unwrap();
        assert!(best.flow >= q);
        assert_eq!(best.speed, 1500.0 * rpm);
        // The least excess: {P1} at 1500 rpm gives 0.9993e-4 < q, so {P2} (1.374e-4) wins.
        assert_eq!(best.combination, 0b010);
    }

    #[test]
    fn reordering_units_changes_only_the_indices() {
        let a = DigitalPump::new(
            PAPER.iter().map(|&d| lossy_unit(d)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let b = DigitalPump::new(
            PAPER.iter().rev().map(|&d| lossy_unit(d)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let flip = |m: u32| ((m & 1) << 2) | (m & 2) | ((m & 4) >> 2);
        for k in 0..100 {
            let (q, p) = (3e-5 + k as f64 * 3e-6, 5e6 + k as f64 * 1.5e5);
            let (x, y) = (a.best(q, p).unwrap(), b.best(q, p).unwrap());
            assert_eq!(x.combination, flip(y.combination));
            assert!((x.power_in - y.power_in).abs() <= 1e-12 * x.power_in.max(1.0));
        }
    }
}
