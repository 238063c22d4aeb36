//! The search over combinations for one demand: every candidate in the flow band
//! (branch-free for a handful, branch and bound for many), or the shortlisted ones, and
//! why a demand no combination serves is unserved.

use super::super::blocks::{lerp_floor, BLOCK};
use super::super::combination::Combination;
use super::super::shortlist::Lookup;
use super::{DigitalPump, SpeedMode};
use crate::grid::Located;
use crate::point::{OperatingPoint, Status};

/// Relative power difference below which two candidates tie (then fewer units win,
/// then the lower speed).
pub(super) const TIE: f64 = 1e-12;

/// Bands of more combinations than this take a guess at the winner first
/// ([`DigitalPump::best_near`]); on fewer the extra solve costs more than it prunes.
const NEAR_MIN_BAND: usize = 16;

std::thread_local! {
    /// The search's queue of blocks (bound, block, members), kept per thread so a
    /// search allocates nothing.
    static BLOCK_QUEUE: std::cell::RefCell<Vec<(f64, u32, u32, u32)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// The best candidate so far.
#[derive(Debug, Clone, Copy)]
pub(super) struct Best {
    /// Combination slot; `usize::MAX` while there is none.
    slot: usize,
    omega: f64,
    delivered: f64,
    power: f64,
    /// Loss torque at the point (kept, so the point is built from the same numbers).
    torque_loss: f64,
}

impl Best {
    pub(super) const NONE: Best = Best {
        slot: usize::MAX,
        omega: 0.0,
        delivered: 0.0,
        power: f64::INFINITY,
        torque_loss: 0.0,
    };
    pub(super) fn found(&self) -> bool {
        self.slot != usize::MAX
    }
}

impl DigitalPump {
    /// `best` without input checks: `q` and `p` must be finite and >= 0.
    ///
    /// Only combinations with q/ω_max <= D <= (q + L_max)/ω_min can deliver q. A single
    /// one is evaluated directly; more go through branch and bound over the blocks of
    /// `pump/blocks.rs` (combinations of one unit count, near in displacement),
    /// visited from the least block bound up, solving a combination only when its own
    /// lower bound on input power, (p·D + floor)·(q + L_min(p))/D, can beat the best so
    /// far. Lower power wins; within a relative 1e-12, fewer units, then the lower speed.
    #[inline]
    pub fn best_unchecked(&self, q: f64, p: f64) -> OperatingPoint {
        self.best_near(q, p, None)
    }

    /// [`Self::best_unchecked`] with a guess at the winner: the combination `near` (a
    /// mask: the one running, the previous demand's best) is solved first and its power
    /// bounds the search from the start, so far fewer combinations need solving on
    /// pumps of many units. The answer is the same whatever the guess: a combination is
    /// passed over only when its lower bound exceeds a power some candidate reaches.
    #[inline]
    pub fn best_near(&self, q: f64, p: f64, near: Option<u32>) -> OperatingPoint {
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
        let near = near
            .and_then(|mask| self.combination(mask))
            .filter(|c| c.mask != 0);
        self.full_search(q, p, ly, near)
    }

    /// The engine's best point for `q` (> 0) at `p` (what [`Self::best_unchecked`]
    /// answers, to the bit) if it needs at most `ceiling` W; `None` if it needs more
    /// (at least `ceiling`·(1 − 1e-12)) or nothing serves the demand. What a controller
    /// asks to learn whether any combination beats the running one by its margin: the
    /// ceiling prunes from the start, so when none does, few are solved.
    ///
    /// The search runs with a ceiling of `ceiling`·(1 + 4e-12), above which it passes
    /// over whatever cannot reach below it: with the winner below that, the answer is
    /// the winner (the ceiling only prunes candidates that would lose); a best found
    /// at or below `ceiling` is therefore the winner.
    pub fn best_below(&self, q: f64, p: f64, ceiling: f64) -> Option<OperatingPoint> {
        if !(q > 0.0 && ceiling > 0.0) {
            return None;
        }
        let ly = self.table.pressure.locate(p);
        let cap = ceiling * (1.0 + 4.0 * TIE);
        let best = self.search(q, p, ly, None, cap);
        (best.found() && best.power <= cap * (1.0 - TIE)).then(|| self.best_point(&best, p, ly))
    }

    /// The search over every combination that can deliver `q` (`q` > 0); `near`, if
    /// given, solved first to bound the rest. An unserved demand is classified.
    pub(super) fn full_search(
        &self,
        q: f64,
        p: f64,
        ly: Located,
        near: Option<&Combination>,
    ) -> OperatingPoint {
        let best = self.search(q, p, ly, near, f64::INFINITY);
        if !best.found() {
            return OperatingPoint::unserved(self.classify_unserved(q, ly));
        }
        self.best_point(&best, p, ly)
    }

    /// [`Self::full_search`]'s search: the best of the combinations that can deliver
    /// `q`, passing over any whose power cannot come below `cap` W (none found: none
    /// serves, or none below the cap).
    fn search(&self, q: f64, p: f64, ly: Located, near: Option<&Combination>, cap: f64) -> Best {
        let combos = &self.table.combinations;
        let (start, end) = self.band(q, ly);
        let prune = end - start > 1;
        let uniform = self.uniform_speed();
        let mut best = Best::NONE;
        // A power a candidate of the band reaches (the guess's): nothing whose lower
        // bound lies above it can win. Worth its solve only on wide bands.
        let ceiling = match near {
            Some(c) if end - start > NEAR_MIN_BAND && (start..end).contains(&c.slot) => {
                self.solve(c, q, p, ly).map_or(f64::INFINITY, |s| s.2)
            }
            _ => f64::INFINITY,
        }
        .min(cap);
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
            _ if self.blocks.blocks.len() == 1 => {
                // One block (N <= 5): its bound would only repeat its members'.
                let members = self.blocks.band_in(0, (start, end));
                self.search_members(0, members, q, p, ly, ceiling, prune, &mut best);
            }
            _ => {
                // Every block's bound first, then the blocks from the least bound up:
                // the best found early prunes the rest, which are passed over at once
                // when the next bound exceeds it.
                let blocks = &self.blocks;
                BLOCK_QUEUE.with_borrow_mut(|queue| {
                    queue.clear();
                    for (k, g) in blocks.groups.iter().enumerate() {
                        let (m0, m1) = blocks.band_in(k, (start, end));
                        if m0 == m1 {
                            continue;
                        }
                        let first = g.blocks.0 as usize + (m0 - g.start as usize) / BLOCK;
                        let last = g.blocks.0 as usize + (m1 - 1 - g.start as usize) / BLOCK;
                        for b in first..=last {
                            let block = blocks.blocks[b];
                            let members =
                                ((block.start as usize).max(m0), (block.end as usize).min(m1));
                            if self.too_slow(b, members.0, q, ly) {
                                continue;
                            }
                            let bound = if prune {
                                self.block_bound(b, members, q, p, ly)
                            } else {
                                0.0
                            };
                            if bound < f64::INFINITY && bound <= ceiling * (1.0 + TIE) {
                                let (m0, m1) = (members.0 as u32, members.1 as u32);
                                queue.push((bound, b as u32, m0, m1));
                            }
                        }
                    }
                    queue.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
                    for &(bound, b, m0, m1) in queue.iter() {
                        if bound > best.power.min(ceiling) * (1.0 + TIE) {
                            break; // and every block after it
                        }
                        let (b, members) = (b as usize, (m0 as usize, m1 as usize));
                        self.search_members(b, members, q, p, ly, ceiling, prune, &mut best);
                    }
                });
            }
        }
        best
    }

    /// The members `m0..m1` of block `b` (at most [`BLOCK`]) into `best`: each one's
    /// bound first (they do not depend on the best so far, so the CPU overlaps them
    /// instead of waiting on each test), then a solve for each whose bound is finite and
    /// could beat the best so far and `ceiling`. With continuous speed a member that
    /// would need a speed below the range even at the block's greatest leakage cannot
    /// serve ([`Self::too_slow`]) and is not solved: the
    /// largest combinations of a band, whose solve takes the general path to reject.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn search_members(
        &self,
        b: usize,
        (m0, m1): (usize, usize),
        q: f64,
        p: f64,
        ly: Located,
        ceiling: f64,
        prune: bool,
        best: &mut Best,
    ) {
        let combos = &self.table.combinations;
        let uniform = self.uniform_speed();
        let blocks = &self.blocks;
        let members = &blocks.slots[m0..m1];
        let mut bounds = [0.0; BLOCK];
        if prune {
            for (k, bound) in bounds[..members.len()].iter_mut().enumerate() {
                *bound = self.member_bound(m0 + k, q, p, ly);
            }
        }
        for (k, bound) in bounds[..members.len()].iter_mut().enumerate() {
            if self.too_slow(b, m0 + k, q, ly) {
                *bound = f64::INFINITY;
            }
        }
        for (k, &slot) in members.iter().enumerate().rev() {
            let bound = bounds[k];
            if bound == f64::INFINITY || bound > best.power.min(ceiling) * (1.0 + TIE) {
                continue; // infeasible, or cannot win
            }
            let c = &combos[slot as usize];
            let solved = match uniform {
                Some(u) => self.fast_power(c, q, p, ly, u),
                None => (f64::NAN, 0.0, 0.0),
            };
            self.take_solved(c, q, p, ly, solved, best);
        }
    }

    /// A lower bound of the input power of member `m` of the blocks serving `q` at `p`:
    /// its speed is at least ω_lb = (q + L_min(p))/D, its loss torque at or above that
    /// speed at least its floor there, so power >= (p·D + floor)·ω_lb (plus, with a
    /// drive, its least loss there; infinite where that torque is past the limit at
    /// every speed from ω_lb up, so it cannot serve within it). The floor is
    /// interpolated in speed too (`lerp_floor`): where the torque grows with speed that
    /// is the torque at ω_lb itself, so with leakage that does not vary with speed the
    /// bound is the power.
    #[inline(always)]
    pub(super) fn member_bound(&self, m: usize, q: f64, p: f64, ly: Located) -> f64 {
        let (lo, hi, w) = (ly.lower, ly.upper, ly.weight);
        let blocks = &self.blocks;
        let l_min = blocks.member_leakage(m, lo) * (1.0 - w) + blocks.member_leakage(m, hi) * w;
        let omega_lb = (q + l_min) * blocks.inverse_displacement[m];
        let (i, upper, wx) = self.table.speed.cell(omega_lb);
        let at = |i| blocks.member_floor(m, i, lo) * (1.0 - w) + blocks.member_floor(m, i, hi) * w;
        let t_floor = lerp_floor(at(i), at(upper), wx);
        let torque_lb = p * blocks.displacement[m] + t_floor;
        let mut bound = torque_lb * omega_lb;
        if let Some(d) = &self.drive {
            bound += d.loss_floor_within_limit(omega_lb, torque_lb);
        }
        bound
    }

    /// Whether member `m` of block `b` needs a speed below the range to deliver `q`
    /// (continuous speed): its smallest root of ω·D − L(ω) = q lies at or below
    /// (q + L_max)/D (the residual is >= 0 there, L_max the block's), and that is below
    /// the lowest speed. For a block's least displacement, true of all its members.
    #[inline(always)]
    fn too_slow(&self, b: usize, m: usize, q: f64, ly: Located) -> bool {
        if !matches!(self.mode, SpeedMode::Continuous) {
            return false;
        }
        let l_max = self.blocks.leakage_max(b, ly);
        (q + l_max) * self.blocks.inverse_displacement[m] < self.config.speed_min * (1.0 - 1e-12)
    }

    /// A lower bound of the input power of members `m0..m1` of block `b` serving `q` at
    /// `p` (`SearchBlocks::bound`); with a drive, plus its least loss at or above their
    /// least speed and torque, or infinite where that torque is past the drive's limit
    /// at every speed from theirs up (none of them serves within it).
    #[inline(always)]
    pub(super) fn block_bound(
        &self,
        b: usize,
        members: (usize, usize),
        q: f64,
        p: f64,
        ly: Located,
    ) -> f64 {
        let speed = &self.table.speed;
        let bound = self
            .blocks
            .bound(b, members, q, p, ly, |omega| speed.cell(omega));
        match &self.drive {
            Some(d) => bound.shaft_power + d.loss_floor_within_limit(bound.omega, bound.torque),
            None => bound.shaft_power,
        }
    }

    /// The least and greatest displacement of a combination that can deliver `q`
    /// (`q` > 0) at the pressure located at `ly`: q/ω_max and (q + L_max)/ω_min (no
    /// greatest with listed speeds: a larger one serves at the lowest, the excess over
    /// the relief valve).
    #[inline(always)]
    fn band_displacements(&self, q: f64, ly: Located) -> (f64, f64) {
        let d_hi = match self.mode {
            SpeedMode::Continuous => {
                (q + self.leakage_max[ly.lower].max(self.leakage_max[ly.upper]))
                    / self.config.speed_min
            }
            SpeedMode::Discrete(_) => f64::INFINITY,
        };
        (q / self.config.speed_max, d_hi)
    }

    /// The slots `start..end` of the combinations that can deliver `q` (`q` > 0) at the
    /// pressure located at `ly`: q/ω_max <= D <= (q + L_max)/ω_min (sorted by D).
    #[inline(always)]
    pub(super) fn band(&self, q: f64, ly: Located) -> (usize, usize) {
        let combos = &self.table.combinations;
        let (d_lo, d_hi) = self.band_displacements(q, ly);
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
        (start, end.max(start))
    }

    #[inline(always)]
    pub(super) fn best_point(&self, best: &Best, p: f64, ly: Located) -> OperatingPoint {
        let c = &self.table.combinations[best.slot];
        let lx = self.table.speed.locate(best.omega);
        let extrapolated = self.table.extrapolated(c, lx, ly);
        self.solved_point(
            c,
            best.omega,
            best.delivered,
            p,
            best.torque_loss,
            extrapolated,
        )
    }

    /// Keeps candidate `c` if it beats `best`: lower power, or within a relative
    /// [`TIE`] fewer units, then the lower speed. Symmetric, so the order of
    /// candidates does not change the winner.
    #[inline(always)]
    pub(super) fn consider(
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
    pub(super) fn general(&self, c: &Combination, q: f64, p: f64, ly: Located, best: &mut Best) {
        if let Some((omega, delivered, lx)) = self.speed_for(c, q, ly) {
            let t_loss = self.bilinear(self.table.torque_loss(c), lx, ly);
            let power = self.input_power(omega, p * c.displacement + t_loss);
            if power.is_finite() {
                self.consider(c, omega, delivered, power, t_loss, best);
            }
        }
    }

    /// Takes a [`Self::fast_power`] answer for `c` into `best`: a finite power is a
    /// candidate, infinite is rejected, NaN leaves it to the general path.
    #[inline(always)]
    pub(super) fn take_solved(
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
    pub(super) fn best_of_shortlist(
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
        best.found().then(|| self.best_point(&best, p, ly))
    }

    /// Every combination that serves `q` at `p`, as `f(mask, speed, shaft power)`, from
    /// the same solve and the same numbers as [`Self::best_unchecked`]: the engine's
    /// best is the least power among them (ties within a relative 1e-12 to fewer units,
    /// then the lower speed). None for `q` = 0 (standby). `q` and `p` must be finite
    /// and >= 0.
    #[inline]
    pub fn serving(&self, q: f64, p: f64, mut f: impl FnMut(u32, f64, f64)) {
        if q == 0.0 {
            return;
        }
        let ly = self.table.pressure.locate(p);
        let (start, end) = self.band(q, ly);
        for c in &self.table.combinations[start..end] {
            if let Some((omega, _, power, _)) = self.solve(c, q, p, ly) {
                f(c.mask, omega, power);
            }
        }
    }

    /// Combination `c`'s point serving `q` (> 0) at `p` from [`Self::solve`].
    pub(super) fn solved_for(&self, c: &Combination, q: f64, p: f64) -> Option<OperatingPoint> {
        let ly = self.table.pressure.locate(p);
        let (omega, delivered, power, torque_loss) = self.solve(c, q, p, ly)?;
        let best = Best {
            slot: c.slot,
            omega,
            delivered,
            power,
            torque_loss,
        };
        Some(self.best_point(&best, p, ly))
    }

    /// One combination's `(speed, delivered, power, loss torque)` as the search takes it
    /// ([`Self::take_solved`]): the fast kernel, or the general path where it does not
    /// apply; `None` when `c` cannot serve `q`.
    #[inline(always)]
    pub(super) fn solve(
        &self,
        c: &Combination,
        q: f64,
        p: f64,
        ly: Located,
    ) -> Option<(f64, f64, f64, f64)> {
        let (power, omega, t_loss) = match self.uniform_speed() {
            Some(u) => self.fast_power(c, q, p, ly, u),
            None => (f64::NAN, 0.0, 0.0),
        };
        if power.is_nan() {
            let (omega, delivered, lx) = self.speed_for(c, q, ly)?;
            let t_loss = self.bilinear(self.table.torque_loss(c), lx, ly);
            let power = self.input_power(omega, p * c.displacement + t_loss);
            power
                .is_finite()
                .then_some((omega, delivered, power, t_loss))
        } else if power.is_finite() {
            Some((omega, q, power, t_loss))
        } else {
            None
        }
    }

    /// Why no combination serves `q`: too little, too much, a gap in coverage, or the
    /// drive's torque limit (combinations deliver it, none within the limit).
    pub(super) fn classify_unserved(&self, q: f64, ly: Located) -> Status {
        if self.drive.is_some() {
            let (start, end) = self.band(q, ly);
            let delivers = self.table.combinations[start..end]
                .iter()
                .any(|c| self.speed_for(c, q, ly).is_some());
            if delivers {
                return Status::TorqueLimited;
            }
        }
        self.classify_flow(q, ly)
    }

    /// Why no combination delivers `q`: too much (more than any delivers at the top
    /// speed, whatever the least), too little, or a gap in coverage.
    fn classify_flow(&self, q: f64, ly: Located) -> Status {
        // Clearly above every combination's flow at the top speed (the margin covers
        // the rounding of interpolation): no need to evaluate them.
        let most_bound = self.most_flow[ly.lower].max(self.most_flow[ly.upper]);
        if q > most_bound * (1.0 + 1e-9) + 1e-15 {
            return Status::AboveMaximum;
        }
        let combos = &self.table.combinations;
        let flow = |c: &Combination, omega: f64, lx: Located| {
            omega * c.displacement - self.bilinear(self.table.leakage(c), lx, ly)
        };
        let (slowest, fastest) = self.speed_span();
        // Scans in displacement order, ended where no further combination can change
        // the answer: its flow lies within the node bounds of any leakage.
        let (l_least, l_most) = (
            self.leakage_least[ly.lower].min(self.leakage_least[ly.upper]),
            self.leakage_max[ly.lower].max(self.leakage_max[ly.upper]),
        );
        let lx = self.table.speed.locate(fastest);
        let mut most = 0.0_f64;
        for c in combos.iter().rev() {
            if fastest * c.displacement - l_least < most {
                break;
            }
            most = most.max(flow(c, fastest, lx));
        }
        if q > most {
            return Status::AboveMaximum;
        }
        let lx = self.table.speed.locate(slowest);
        let mut least = f64::INFINITY;
        for c in combos {
            if slowest * c.displacement - l_most > least {
                break;
            }
            let f = flow(c, slowest, lx);
            if f > 0.0 {
                least = least.min(f);
            }
        }
        if q < least {
            Status::BelowMinimum
        } else {
            Status::Unreachable
        }
    }
}
