//! The digital pump: N fixed units on one shaft, each delivering to the system or
//! vented to tank, the shaft speed free within a range (or restricted to a set).

use super::combination::{Combination, CombinationTable};
use super::shortlist::{Lookup, Shortlist, INLINE};
use crate::batch::{ColumnsMut, PointColumns};
use crate::error::{require_finite, require_non_negative, require_positive, CoreError, Result};
use crate::grid::Located;
use crate::search::{solve_delivery, OperatingPoint, Status};
use crate::unit::FixedUnit;
use std::sync::OnceLock;

/// Most units a digital pump may have (4095 combinations).
pub const MAX_UNITS: usize = 12;

/// Relative power difference below which two candidates tie (then fewer units win,
/// then the lower speed).
const TIE: f64 = 1e-12;

/// Batches of at least this many demands per combination (and at least
/// [`SHORTLIST_BATCH_MIN`]) build the pump's shortlist first: its cost grows with the
/// number of combinations, and it is kept for every later call.
const SHORTLIST_BATCH_PER_COMBINATION: usize = 2_000;
const SHORTLIST_BATCH_MIN: usize = 50_000;

/// Points per block of the batch kernel, and the candidate evaluations it holds.
const BLOCK: usize = 256;
const BLOCK_PAIRS: usize = 8 * BLOCK;

/// The best candidate so far.
#[derive(Debug, Clone, Copy)]
struct Best {
    /// Combination slot; `usize::MAX` while there is none.
    slot: usize,
    omega: f64,
    delivered: f64,
    power: f64,
    /// Loss torque at the point (kept, so the point is built from the same numbers).
    torque_loss: f64,
}

impl Best {
    const NONE: Best = Best {
        slot: usize::MAX,
        omega: 0.0,
        delivered: 0.0,
        power: f64::INFINITY,
        torque_loss: 0.0,
    };
    fn found(&self) -> bool {
        self.slot != usize::MAX
    }
}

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
    /// Per pressure node, the greatest leakage of any combination (pruning bound).
    leakage_max: Vec<f64>,
    /// Built on the first large batch (continuous speed only); `None` inside: not worth it.
    shortlist: OnceLock<Option<Shortlist>>,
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
        if config.speed_max > crate::search::MAX_SPEED {
            return Err(CoreError::invalid(
                "speed_max",
                format!(
                    "{} rad/s is beyond any shaft (at most {} rad/s)",
                    config.speed_max,
                    crate::search::MAX_SPEED
                ),
            ));
        }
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
        Ok(DigitalPump {
            units,
            config,
            mode,
            table,
            leakage_max,
            shortlist: OnceLock::new(),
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
        crate::search::check_demand(q, p)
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
            .filter_map(|c| {
                let (omega, delivered, lx) = self.speed_for(c, q, ly)?;
                Some(self.point(c, omega, delivered, p, lx, ly))
            })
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
        crate::search::check_demand_limits(None, 0.0, p)?;
        if omega > crate::search::MAX_SPEED {
            return Err(CoreError::invalid(
                "omega",
                format!("{omega} rad/s is beyond any shaft"),
            ));
        }
        let n = self.units.len();
        let combo = (mask < (1u32 << n))
            .then(|| self.table.find(mask))
            .flatten()
            .ok_or_else(|| {
                CoreError::invalid(
                    "combination",
                    format!("mask {mask:#b} names a unit beyond the pump's {n} units"),
                )
            })?;
        let (lx, ly) = (
            self.table.speed.locate(omega),
            self.table.pressure.locate(p),
        );
        let q = omega * combo.displacement - self.bilinear(self.table.leakage(combo), lx, ly);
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
        let torque = self.bilinear(self.table.torque_loss(&self.table.vented), lx, ly);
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

    #[inline(always)]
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
        let torque_loss = self.bilinear(self.table.torque_loss(c), lx, ly);
        self.solved_point(c, omega, q, p, torque_loss)
    }

    /// The point of combination `c` at `omega`, delivering `q` against `p`, with loss
    /// torque `torque_loss`.
    #[inline(always)]
    fn solved_point(
        &self,
        c: &Combination,
        omega: f64,
        q: f64,
        p: f64,
        torque_loss: f64,
    ) -> OperatingPoint {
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

    /// The speed at which `c` serves `q` (and the flow it then delivers), if any.
    #[inline(always)]
    fn speed_for(&self, c: &Combination, q: f64, ly: Located) -> Option<(f64, f64, Located)> {
        let np = self.table.pressure.len();
        let leakage = self.table.leakage(c);
        let (lo, hi, w) = (ly.lower, ly.upper, ly.weight);
        let leak_row = |i: usize| leakage[i * np + lo] * (1.0 - w) + leakage[i * np + hi] * w;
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
                Some((omega, q, self.table.speed.locate(omega)))
            }
            SpeedMode::Discrete(speeds) => {
                let start = speeds.partition_point(|&s| s * c.displacement < q);
                speeds[start..].iter().find_map(|&omega| {
                    let lx = self.table.speed.locate(omega);
                    let delivered = omega * c.displacement - self.bilinear(leakage, lx, ly);
                    (delivered >= q).then_some((omega, delivered, lx))
                })
            }
        }
    }

    /// Shaft power of combination `c` serving `q` in continuous mode, without branches
    /// on the data: `(power, speed, loss torque)`, power infinite when `c` cannot serve `q`, or NaN
    /// when the fast path does not apply and [`Self::speed_for`] must decide.
    ///
    /// The delivered flow F(ω) = ω·D − L(ω) is piecewise linear with F <= ω·D, so the
    /// root lies at or above ω₀ = q/D: on ω₀'s segment if F(next node) >= q, else
    /// usually on the one after; there F is linear and one division is exact.
    #[inline(always)]
    fn fast_power(
        &self,
        c: &Combination,
        q: f64,
        p: f64,
        ly: Located,
        uniform: (f64, f64),
    ) -> (f64, f64, f64) {
        let (s_first, inv_h) = uniform;
        let nodes = self.table.speed.nodes();
        let ns = nodes.len();
        let np = self.table.pressure.len();
        let leakage = self.table.leakage(c);
        let (lo, hi, w) = (ly.lower, ly.upper, ly.weight);
        let leak_row = |i: usize| leakage[i * np + lo] * (1.0 - w) + leakage[i * np + hi] * w;
        let d = c.displacement;
        let omega0 = q * c.inverse_displacement;
        let t = (omega0 - s_first) * inv_h;
        // Two segments must fit after ω₀'s node, else leave it to the general walk.
        let inside = t >= 0.0 && t < (ns - 2) as f64;
        let i = if inside { t as usize } else { 0 };
        let b = leak_row(i + 1);
        let first = nodes[i + 1] * d - b >= q;
        // The segment by index arithmetic, not a branch: which one holds the root is a
        // coin toss on random demands, and a mispredicted branch costs more than
        // re-reading two rows the line above brought into cache.
        let i = i + usize::from(!first);
        let (a, b) = (leak_row(i), leak_row(i + 1));
        let slope = (b - a) * inv_h;
        let reached = nodes[i + 1] * d - b >= q;
        let omega = ((q + a - slope * nodes[i]) / (d - slope)).clamp(nodes[i], nodes[i + 1]);
        let solved = inside && reached && d > slope;
        // Torque at ω on segment i.
        let wx = ((omega - nodes[i]) * inv_h).clamp(0.0, 1.0);
        let torque = self.table.torque_loss(c);
        let row = |k: usize| torque[k * np + lo] * (1.0 - w) + torque[k * np + hi] * w;
        let t_loss = row(i) * (1.0 - wx) + row(i + 1) * wx;
        let power = (p * d + t_loss) * omega;
        let in_range = omega >= self.config.speed_min && omega <= self.config.speed_max;
        let too_fast = omega0 > self.config.speed_max;
        let rejected = if too_fast || !in_range {
            f64::INFINITY
        } else {
            power
        };
        (
            if solved || too_fast {
                rejected
            } else {
                f64::NAN
            },
            omega,
            t_loss,
        )
    }

    /// `best` without input checks: `q` and `p` must be finite and >= 0.
    ///
    /// Only combinations with q/ω_max <= D <= (q + L_max)/ω_min can deliver q. Few of
    /// them (the paper's 7) are all evaluated branch-free; many (N = 8: 255) go through
    /// branch and bound, largest displacement (lowest speed, usually the winner) first,
    /// solving a combination only when its lower bound on shaft power,
    /// (p·D + T_min(p))·(q + L_min(p))/D, can beat the best so far.
    /// Lower power wins; within a relative 1e-12, fewer units, then the lower speed.
    #[inline]
    pub fn best_unchecked(&self, q: f64, p: f64) -> OperatingPoint {
        if q == 0.0 {
            return self.standby();
        }
        let ly = self.table.pressure.locate(p);
        if let Some(Some(shortlist)) = self.shortlist.get() {
            match shortlist.lookup(q, p) {
                Lookup::Candidates(slots) => {
                    if let Some(point) = self.best_of_shortlist(slots, q, p, ly) {
                        return point;
                    }
                }
                Lookup::Unserved(status) => return OperatingPoint::unserved(status),
                Lookup::Search => {}
            }
        }
        self.full_search(q, p, ly)
    }

    /// The search over every combination that can deliver `q` (`q` > 0).
    fn full_search(&self, q: f64, p: f64, ly: Located) -> OperatingPoint {
        let (lo, hi, w) = (ly.lower, ly.upper, ly.weight);
        let combos = &self.table.combinations;
        // A handful of combinations: evaluate them all (the kernel rejects the ones out of
        // range); searching for the band would cost more than it saves.
        let d_lo = q / self.config.speed_max;
        // Continuous speed: a larger combination would need a speed below the range. Listed
        // speeds: it serves at the lowest one, the excess over the relief valve.
        let d_hi = match self.mode {
            SpeedMode::Continuous => {
                (q + self.leakage_max[lo].max(self.leakage_max[hi])) / self.config.speed_min
            }
            SpeedMode::Discrete(_) => f64::INFINITY,
        };
        let (start, end) = if combos.len() <= 16 {
            // Counting beats binary search on a handful: no unpredictable branches.
            let below = combos
                .iter()
                .map(|c| (c.displacement < d_lo * (1.0 - 1e-12)) as usize)
                .sum();
            let within = combos
                .iter()
                .map(|c| (c.displacement <= d_hi * (1.0 + 1e-12)) as usize)
                .sum();
            (below, within)
        } else {
            let start = combos.partition_point(|c| c.displacement < d_lo * (1.0 - 1e-12));
            let end = combos.partition_point(|c| c.displacement <= d_hi * (1.0 + 1e-12));
            (start, end)
        };
        let end = end.max(start);
        let prune = end - start > 1;
        let uniform = self.uniform_speed();
        let mut best = Best::NONE;
        match uniform {
            Some(u) if !prune => {
                // Lockstep: every combination's solve is independent of the others, so
                // computing them all before comparing lets the CPU overlap them.
                const LANES: usize = 16;
                let mut solved = [(f64::INFINITY, 0.0, 0.0); LANES];
                for chunk_start in (start..end).step_by(LANES) {
                    let chunk = &combos[chunk_start..end.min(chunk_start + LANES)];
                    for (k, c) in chunk.iter().enumerate() {
                        solved[k] = self.fast_power(c, q, p, ly, u);
                    }
                    for (k, c) in chunk.iter().enumerate() {
                        self.take_solved(c, q, p, ly, solved[k], &mut best);
                    }
                }
            }
            _ => {
                for c in combos[start..end].iter().rev() {
                    if prune && best.power.is_finite() {
                        // Speed is at least ω_lb = (q + L_min(p))/D; the loss torque at
                        // or above it at least its floor: power >= (p·D + floor)·ω_lb.
                        let (lmin, _, _) = self.table.bounds(c);
                        let at_p = |v: &[f64]| v[lo] * (1.0 - w) + v[hi] * w;
                        let omega_lb = (q + at_p(lmin)) * c.inverse_displacement;
                        let np = self.table.pressure.len();
                        let floor = self.table.torque_loss_floor(c);
                        let i = self.table.speed.locate(omega_lb).lower;
                        let t_floor = floor[i * np + lo] * (1.0 - w) + floor[i * np + hi] * w;
                        let bound = (p * c.displacement + t_floor) * omega_lb;
                        if bound > best.power * (1.0 + TIE) {
                            continue;
                        }
                    }
                    let solved = match uniform {
                        Some(u) => self.fast_power(c, q, p, ly, u),
                        None => (f64::NAN, 0.0, 0.0),
                    };
                    self.take_solved(c, q, p, ly, solved, &mut best);
                }
            }
        }
        if !best.found() {
            return OperatingPoint::unserved(self.classify_unserved(q, ly));
        }
        self.best_point(&best, p)
    }

    #[inline(always)]
    fn best_point(&self, best: &Best, p: f64) -> OperatingPoint {
        let c = &self.table.combinations[best.slot];
        self.solved_point(c, best.omega, best.delivered, p, best.torque_loss)
    }

    /// The fast kernel's grid parameters (first node, 1/step) when it applies.
    #[inline(always)]
    fn uniform_speed(&self) -> Option<(f64, f64)> {
        match (&self.mode, self.table.speed.inverse_step()) {
            (SpeedMode::Continuous, Some(inv_h)) if self.table.speed.len() >= 3 => {
                Some((self.table.speed.min(), inv_h))
            }
            _ => None,
        }
    }

    /// Keeps candidate `c` if it beats `best`: lower power, or within a relative
    /// [`TIE`] fewer units, then the lower speed. Symmetric, so the order of
    /// candidates does not change the winner.
    #[inline(always)]
    fn consider(
        &self,
        c: &Combination,
        omega: f64,
        delivered: f64,
        power: f64,
        torque_loss: f64,
        best: &mut Best,
    ) {
        let first = !best.found();
        let scale = power.max(best.power);
        let lower = power < best.power - TIE * scale;
        let tie = !first && (power - best.power).abs() <= TIE * scale;
        let fewer =
            tie && (c.units(), omega) < (self.table.combinations[best.slot].units(), best.omega);
        if first || lower || fewer {
            *best = Best {
                slot: c.slot,
                omega,
                delivered,
                power,
                torque_loss,
            };
        }
    }

    /// General path: discrete speeds, uneven axes, roots off the fast segments.
    #[inline]
    fn general(&self, c: &Combination, q: f64, p: f64, ly: Located, best: &mut Best) {
        if let Some((omega, delivered, lx)) = self.speed_for(c, q, ly) {
            let t_loss = self.bilinear(self.table.torque_loss(c), lx, ly);
            let power = (p * c.displacement + t_loss) * omega;
            self.consider(c, omega, delivered, power, t_loss, best);
        }
    }

    /// Takes a [`Self::fast_power`] answer for `c` into `best`: a finite power is a
    /// candidate, infinite is rejected, NaN leaves it to the general path.
    #[inline(always)]
    fn take_solved(
        &self,
        c: &Combination,
        q: f64,
        p: f64,
        ly: Located,
        (power, omega, t_loss): (f64, f64, f64),
        best: &mut Best,
    ) {
        if power.is_nan() {
            self.general(c, q, p, ly, best);
        } else if power.is_finite() {
            self.consider(c, omega, q, power, t_loss, best);
        }
    }

    /// The best of the shortlisted `slots` (certified to contain the winner, see
    /// [`Shortlist`]), or `None` if none of them serves the demand.
    #[inline(always)]
    fn best_of_shortlist(
        &self,
        slots: &[u16],
        q: f64,
        p: f64,
        ly: Located,
    ) -> Option<OperatingPoint> {
        let combos = &self.table.combinations;
        let uniform = self.uniform_speed();
        let mut best = Best::NONE;
        for &slot in slots {
            let c = &combos[slot as usize];
            let solved = match uniform {
                Some(u) => self.fast_power(c, q, p, ly, u),
                None => (f64::NAN, 0.0, 0.0),
            };
            self.take_solved(c, q, p, ly, solved, &mut best);
        }
        best.found().then(|| self.best_point(&best, p))
    }

    /// Best points for a task's demands (checked) into `rows`.
    ///
    /// With a shortlist on a uniform speed axis, a block of demands is answered in three
    /// passes: look up every demand's candidates, solve all (demand, candidate) pairs in
    /// one branch-free loop (the pairs are independent, so the CPU overlaps them), then
    /// pick each demand's winner. Demands the shortlist does not cover take the one-by-one
    /// path. Results are those of [`Self::best_unchecked`], bit for bit.
    fn best_rows(&self, q: &[f64], p: &[f64], rows: &mut ColumnsMut<'_>) {
        let (Some(Some(shortlist)), Some(u)) = (self.shortlist.get(), self.uniform_speed()) else {
            for k in 0..q.len() {
                rows.push(&self.best_unchecked(q[k], p[k]));
            }
            return;
        };
        let combos = &self.table.combinations;
        let mut located = [self.table.pressure.locate(0.0); BLOCK];
        // Per demand, its pairs are first[k]..first[k + 1]; u32::MAX: one by one.
        let mut first = [0u32; BLOCK + 1];
        let mut pair_slot = [0u16; BLOCK_PAIRS];
        let mut pair_demand = [0u16; BLOCK_PAIRS];
        let mut solved = [(0.0, 0.0, 0.0); BLOCK_PAIRS];
        // Per demand: answered by the pairs (None), or one by one / already (Some).
        let mut alone: [Option<Option<Status>>; BLOCK] = [None; BLOCK];
        for block in (0..q.len()).step_by(BLOCK) {
            let n = (q.len() - block).min(BLOCK);
            let (q, p) = (&q[block..block + n], &p[block..block + n]);
            let mut pairs = 0usize;
            for k in 0..n {
                first[k] = pairs as u32;
                let answer = if q[k] > 0.0 {
                    shortlist.answer(q[k], p[k])
                } else {
                    None
                };
                alone[k] = match answer {
                    Some(a) if a.len() > 0 => {
                        // Only demands answered by pairs need their pressure cell.
                        located[k] = self.table.pressure.locate(p[k]);
                        let len = a.len();
                        if len <= INLINE && pairs + INLINE <= BLOCK_PAIRS {
                            // Short lists (nearly all) in one fixed-size move.
                            pair_slot[pairs..pairs + INLINE].copy_from_slice(a.head());
                            pair_demand[pairs..pairs + INLINE].fill(k as u16);
                            pairs += len;
                            None
                        } else if pairs + len <= BLOCK_PAIRS {
                            for &slot in shortlist.candidates_of(a) {
                                pair_slot[pairs] = slot;
                                pair_demand[pairs] = k as u16;
                                pairs += 1;
                            }
                            None
                        } else {
                            Some(None)
                        }
                    }
                    // Unserved for a reason (Some), or undecided: the full search.
                    Some(a) => Some(a.unserved()),
                    None => Some(None),
                };
            }
            first[n] = pairs as u32;
            for j in 0..pairs {
                let k = pair_demand[j] as usize;
                let c = &combos[pair_slot[j] as usize];
                solved[j] = self.fast_power(c, q[k], p[k], located[k], u);
            }
            for k in 0..n {
                let point = if let Some(answer) = alone[k] {
                    match answer {
                        Some(status) => OperatingPoint::unserved(status),
                        None => self.best_unchecked(q[k], p[k]),
                    }
                } else {
                    let mut best = Best::NONE;
                    for j in first[k] as usize..first[k + 1] as usize {
                        let c = &combos[pair_slot[j] as usize];
                        self.take_solved(c, q[k], p[k], located[k], solved[j], &mut best);
                    }
                    if best.found() {
                        self.best_point(&best, p[k])
                    } else {
                        self.full_search(q[k], p[k], located[k])
                    }
                };
                rows.push(&point);
            }
        }
    }

    /// Builds the shortlist now (continuous speed only); later searches use it. Returns
    /// whether one is in use.
    pub fn prepare_shortlist(&self) -> bool {
        self.shortlist
            .get_or_init(|| match self.mode {
                SpeedMode::Continuous => {
                    Shortlist::build(&self.table, self.config.speed_min, self.config.speed_max)
                }
                SpeedMode::Discrete(_) => None,
            })
            .is_some()
    }

    /// A copy that has not built its shortlist (for benchmarks of the build).
    pub fn clone_without_shortlist(&self) -> Self {
        DigitalPump {
            shortlist: OnceLock::new(),
            ..self.clone()
        }
    }

    /// Why no combination serves `q`: too little, too much, or a gap in coverage.
    fn classify_unserved(&self, q: f64, ly: Located) -> Status {
        let flows_at = |omega: f64| {
            let lx = self.table.speed.locate(omega);
            self.table
                .combinations
                .iter()
                .map(move |c| omega * c.displacement - self.bilinear(self.table.leakage(c), lx, ly))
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

    /// Best points for many demands, in parallel over all cores, as columns.
    /// Demands are checked inside the parallel pass ([`crate::batch::fill_parallel`]);
    /// only their lengths first, so a mismatched call does not build the shortlist.
    pub fn best_many(&self, q: &[f64], p: &[f64]) -> Result<PointColumns> {
        crate::error::require_same_len(("q", q.len()), ("p", p.len()))?;
        let worth =
            SHORTLIST_BATCH_MIN.max(SHORTLIST_BATCH_PER_COMBINATION * self.combination_count());
        if q.len() >= worth {
            self.prepare_shortlist();
        }
        crate::batch::fill_parallel(q, p, |q, p, rows| self.best_rows(q, p, rows))
    }

    /// Delivered flow range at pressure `p`: (least positive flow at the lowest speed,
    /// greatest flow at the highest speed).
    pub fn flow_range(&self, p: f64) -> Result<(f64, f64)> {
        require_finite("p", p)?;
        require_non_negative("p", p)?;
        crate::search::check_demand_limits(None, 0.0, p)?;
        let ly = self.table.pressure.locate(p);
        let (slowest, fastest) = match &self.mode {
            SpeedMode::Continuous => (self.config.speed_min, self.config.speed_max),
            SpeedMode::Discrete(s) => (s[0], s[s.len() - 1]),
        };
        let flow = |c: &Combination, omega: f64| {
            omega * c.displacement
                - self.bilinear(self.table.leakage(c), self.table.speed.locate(omega), ly)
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

    /// Deterministic demands over the whole flow range (and beyond), 0–30 MPa.
    fn demands(n: usize, q_max: f64) -> Vec<(f64, f64)> {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                // Half uniform, half log-uniform, so low flows are well represented.
                let u = next();
                let q = if next() < 0.5 {
                    1.05 * q_max * u
                } else {
                    q_max * 10f64.powf(-3.5 * u)
                };
                (q, 30e6 * next())
            })
            .collect()
    }

    fn assert_shortlist_agrees(pump: DigitalPump, points: usize) {
        let full = pump.clone();
        assert!(pump.prepare_shortlist(), "shortlist built");
        let q_max = full.flow_range(0.0).unwrap().1;
        let mut shortlisted = 0;
        for (q, p) in demands(points, q_max) {
            let expected = full.best_unchecked(q, p);
            let got = pump.best_unchecked(q, p);
            assert_eq!(got, expected, "q = {q:e} m³/s, p = {p:e} Pa");
            let list = pump.shortlist.get().unwrap().as_ref().unwrap();
            shortlisted += list.candidates(q, p).is_some() as usize;
        }
        // The shortlist must actually serve most demands, or it is not doing its job.
        assert!(
            shortlisted > points / 3,
            "{shortlisted} of {points} shortlisted"
        );
        // The batch kernel (blocks of pairs) answers exactly the same.
        let (q, p): (Vec<f64>, Vec<f64>) = demands(points, q_max).into_iter().unzip();
        let columns = pump.best_many(&q, &p).unwrap();
        for k in 0..points {
            assert_eq!(
                columns.get(k),
                full.best_unchecked(q[k], p[k]),
                "batch row {k}"
            );
        }
    }

    #[test]
    fn shortlist_agrees_with_the_full_search_n3() {
        let units = [4.0, 5.5, 8.0].map(crate::fixtures::gear_unit).to_vec();
        let pump = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
        assert_shortlist_agrees(pump, 200_000);
    }

    #[test]
    fn shortlist_agrees_with_the_full_search_n8_coarse_maps() {
        let units = [1e-7, 1.5e-7, 2e-7, 3e-7, 4e-7, 6e-7, 8e-7, 1.2e-6]
            .iter()
            .map(|&d| lossy_unit(d))
            .collect();
        let pump = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
        assert!(pump.clone().prepare_shortlist());
        assert_shortlist_agrees(pump, 100_000);
    }

    #[test]
    fn shortlist_agrees_on_ideal_units_with_exact_ties() {
        // Ideal units: combinations of equal displacement tie exactly.
        let lossless = |d: f64| {
            let s = Axis::uniform("speed", 0.0, 300.0, 2).unwrap();
            let p = Axis::uniform("pressure", 0.0, 30e6, 2).unwrap();
            let zero = |name| Grid2::new(name, s.clone(), p.clone(), vec![0.0; 4]).unwrap();
            FixedUnit::new(d, zero("leakage"), zero("torque_loss")).unwrap()
        };
        let units = [1e-6, 1e-6, 2e-6].map(lossless).to_vec();
        let pump = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
        assert_shortlist_agrees(pump, 50_000);
    }

    #[test]
    fn shortlist_agrees_on_random_pumps() {
        // Random sizes, loss levels (up to leakage that eats the whole flow at low
        // speed), grids and speed ranges.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..12 {
            let n = 1 + case % 6;
            let ns = 3 + (next() * 20.0) as usize;
            let np = 2 + (next() * 20.0) as usize;
            let leak_k = 10f64.powf(-13.0 + 2.5 * next());
            let drag = 2.0 * next();
            let units: Vec<FixedUnit> = (0..n)
                .map(|_| {
                    let d = 1e-7 + 2e-6 * next();
                    let s = Axis::uniform("speed", 0.0, 250.0, ns).unwrap();
                    let p = Axis::uniform("pressure", 0.0, 30e6, np).unwrap();
                    let (mut leak, mut torque) = (vec![], vec![]);
                    for &w in s.nodes() {
                        for &dp in p.nodes() {
                            let wiggle = 1.0 + 0.3 * next();
                            leak.push(leak_k * dp * (d / 1e-6) * (1.0 + w / 300.0) * wiggle);
                            torque.push(drag * (0.2 + 0.003 * w) * wiggle + 0.1 * dp * d);
                        }
                    }
                    FixedUnit::new(
                        d,
                        Grid2::new("leakage", s.clone(), p.clone(), leak).unwrap(),
                        Grid2::new("torque_loss", s, p, torque).unwrap(),
                    )
                    .unwrap()
                })
                .collect();
            let low = 20.0 + 80.0 * next();
            let config = DigitalPumpConfig {
                speed_min: low,
                speed_max: low + 20.0 + 150.0 * next(),
                ..Default::default()
            };
            let pump = DigitalPump::new(units, config).unwrap();
            let full = pump.clone();
            pump.prepare_shortlist();
            let q_max = 1.2 * full.flow_range(0.0).unwrap().1;
            let (q, p): (Vec<f64>, Vec<f64>) = demands(20_000, q_max).into_iter().unzip();
            let columns = pump.best_many(&q, &p).unwrap();
            for k in 0..q.len() {
                let expected = full.best_unchecked(q[k], p[k]);
                assert_eq!(
                    pump.best_unchecked(q[k], p[k]),
                    expected,
                    "case {case}, {k}"
                );
                assert_eq!(columns.get(k), expected, "case {case}, batch row {k}");
            }
        }
    }

    /// Found by fuzz/search (artifacts discrete_small_demand,
    /// discrete_misses_cheaper_larger_combination): with listed speeds, a combination
    /// too large for the continuous band still serves a small demand at the lowest
    /// listed speed (the excess over the relief valve), and `best` must see it.
    #[test]
    fn discrete_best_is_the_best_candidate_for_small_demands() {
        let units: Vec<FixedUnit> = [1e-6, 2e-6].iter().map(|&d| lossy_unit(d)).collect();
        let config = DigitalPumpConfig {
            speeds: Some(vec![150.0]),
            ..Default::default()
        };
        let pump = DigitalPump::new(units, config).unwrap();
        for q in [1e-6, 5e-5, 1.2e-4, 2e-4, 3e-4, 4e-4] {
            for p in [1e6, 1e7, 2.5e7] {
                let best = pump.best(q, p).unwrap();
                let candidates = pump.candidates(q, p).unwrap();
                match candidates.first() {
                    Some(first) => assert_eq!(&best, first, "q {q} p {p}"),
                    None => assert!(!best.status.is_served(), "q {q} p {p}"),
                }
            }
        }
        // 1e-6 m³/s is far below the smallest unit's flow at 150 rad/s: served with excess.
        assert_eq!(pump.best(1e-6, 1e7).unwrap().status, Status::Feasible);
    }

    /// Found by fuzz/search (nan_efficiency_at_huge_pressure,
    /// continuous_unserved_when_power_overflows): beyond physical magnitudes powers
    /// overflowed to inf and η_m to NaN. Such inputs are now errors naming themselves.
    #[test]
    fn magnitudes_beyond_any_pump_are_errors() {
        let pump = ideal_pump();
        let message = |r: Result<OperatingPoint>| r.unwrap_err().to_string();
        assert!(message(pump.best(1e-4, f64::MAX)).contains("beyond any hydraulic pressure"));
        assert!(message(pump.best(1e9, 1e7)).contains("beyond any hydraulic flow"));
        let err = pump.best_many(&[1e-4, 1e-4], &[1e7, 1e300]).unwrap_err();
        assert!(err.to_string().contains("p[1]"), "{err}");
        assert!(FixedUnit::ideal(1e17).is_err());
        let fast = DigitalPumpConfig {
            speed_max: 1e300,
            ..Default::default()
        };
        assert!(DigitalPump::new(vec![FixedUnit::ideal(1e-6).unwrap()], fast).is_err());
        // At the limits every field stays finite.
        let big = DigitalPump::new(
            vec![FixedUnit::ideal(crate::unit::MAX_DISPLACEMENT).unwrap()],
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let point = big.best(100.0, crate::search::MAX_PRESSURE).unwrap();
        assert!(point.power_in.is_finite() && point.eta_g.is_finite());
    }

    #[test]
    fn discrete_speeds_build_no_shortlist() {
        let config = DigitalPumpConfig {
            speeds: Some(vec![100.0, 150.0]),
            ..Default::default()
        };
        let pump = DigitalPump::new(vec![lossy_unit(1e-6)], config).unwrap();
        assert!(!pump.prepare_shortlist());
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
                // Same choice; the fast path and the segment walk agree to rounding.
                Some(first) => {
                    assert_eq!(best.combination, first.combination);
                    assert!((best.speed - first.speed).abs() <= 1e-12 * first.speed);
                    assert!((best.power_in - first.power_in).abs() <= 1e-12 * first.power_in);
                }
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

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// For any finite demand: no panic, efficiencies in [0, 1], and a feasible point
        /// runs within the speed range delivering the demand.
        #[test]
        fn search_invariants(q in 0.0f64..1e-3, p in 0.0f64..4e7) {
            let pump = DigitalPump::new(PAPER.iter().map(|&d| lossy_unit(d)).collect(), DigitalPumpConfig::default()).unwrap();
            let best = pump.best(q, p).unwrap();
            proptest::prop_assert!((0.0..=1.0).contains(&best.eta_g));
            proptest::prop_assert!(best.eta_v <= 1.0 && best.eta_m <= 1.0);
            if best.status == Status::Feasible {
                let cfg = pump.config();
                proptest::prop_assert!(best.speed >= cfg.speed_min && best.speed <= cfg.speed_max);
                let delivered: f64 = (0..3)
                    .filter(|i| best.combination & (1 << i) != 0)
                    .map(|i| pump.units()[i].flow(best.speed, p))
                    .sum();
                proptest::prop_assert!((delivered - q).abs() <= 1e-9 * q);
            }
        }
    }
}
