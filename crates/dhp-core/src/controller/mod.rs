//! The controller: for each demand and measured pressure, what the pump is commanded to
//! do. The plant, the quasi-static scorer, sweeps and the study all decide through it,
//! so a design's score and its simulation never disagree on what the pump does.
//!
//! The digital pump runs the engine's best point, kept on its current combination
//! unless the best saves more than `switch_margin` of that combination's shaft power
//! (near-ties would otherwise make it hunt between combinations on every wobble of the
//! measured pressure). Demands no combination serves exactly get the nearest thing the
//! pump can do:
//! - above the maximum: every unit at the highest speed (it delivers what it can);
//! - below the minimum or in a gap of the design's coverage: the combination that
//!   delivers at least the demand at the lowest speed with the least shaft power (the
//!   excess raises the load's pressure), or, if none does, every unit at the highest
//!   speed.
//!
//! How the digital pump weighs a change of combination is its [`Policy`]: the margin
//! above (`Greedy`, the default), a least dwell time, the energy a commutation costs
//! against the saving over a horizon, or a precomputed plan (`crate::schedule`) to
//! follow. One controller serves them all, so the plant and the scorer run the same
//! policy.
//!
//! The variable pump sets the displacement that delivers the demand (ε = 1 above its
//! maximum); where that needs more torque than its drive has, the largest displacement
//! within the drive's limit (the most flow it can deliver).

use std::sync::{Arc, Mutex};

use crate::batch::{fill_parallel, map_parallel, PointColumns, CHUNK};
use crate::cycle::load::LoadAt;
use crate::error::{require_finite, require_non_negative, CoreError, Result};
use crate::point::{OperatingPoint, Status};
use crate::pump::{DigitalPump, VariableDisplacementPump};

mod settings;
pub use settings::{Commutation, ControlSettings};

/// A decision: how the engine classified the demand, and what the pump then does.
///
/// `point` is the steady point of the command at the decision's pressure: for a served
/// demand the engine's point; for an unserved one the fallback's combination, speed,
/// delivered flow and powers, with `point.status` the demand's status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub point: OperatingPoint,
}

impl Decision {
    pub fn status(&self) -> Status {
        self.point.status
    }
}

/// How the digital controller weighs a change of combination when the demand is served.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Policy {
    /// The best point, unless it saves no more than `switch_margin` of the current
    /// combination's shaft power (hysteresis against hunting).
    #[default]
    Greedy,
    /// As `Greedy`, but a combination is kept for at least `dwell` s after the switch
    /// to it while it can serve the demand.
    MinDwell { dwell: f64 },
    /// Switch only when the shaft power saved, held over `horizon` s, exceeds
    /// `switch_energy` J (what a commutation costs: valve throttling, compressing the
    /// outlet volume); while the current combination can serve, it stays otherwise.
    CostAware { horizon: f64, switch_energy: f64 },
    /// Follow a plan: from `times[k]` on, the combination `masks[k]` at the speed that
    /// serves the demand with it; where it cannot (or the plan says 0 while there is a
    /// demand), the greedy decision.
    Follow { times: Vec<f64>, masks: Vec<u32> },
}

impl Policy {
    /// Checks the policy's settings against `pump`, naming the offending one.
    pub fn validate(&self, pump: &DigitalPump) -> Result<()> {
        match self {
            Policy::Greedy => Ok(()),
            Policy::MinDwell { dwell } => require_non_negative("dwell", *dwell).map(|_| ()),
            Policy::CostAware {
                horizon,
                switch_energy,
            } => {
                crate::error::require_positive("horizon", *horizon)?;
                require_non_negative("switch_energy", *switch_energy).map(|_| ())
            }
            Policy::Follow { times, masks } => {
                if times.len() != masks.len() || times.is_empty() {
                    return Err(CoreError::invalid(
                        "plan",
                        format!(
                            "one combination per time and at least one: {} times, {} \
                             combinations",
                            times.len(),
                            masks.len()
                        ),
                    ));
                }
                for (k, w) in times.windows(2).enumerate() {
                    if w[1] <= w[0] || !w[0].is_finite() || !w[1].is_finite() {
                        return Err(CoreError::invalid(
                            format!("plan.times[{}]", k + 1),
                            format!(
                                "times must be finite and increase, got {} after {}",
                                w[1], w[0]
                            ),
                        ));
                    }
                }
                let all = pump.all_units();
                if let Some(k) = masks.iter().position(|&m| m & !all != 0) {
                    return Err(CoreError::invalid(
                        format!("plan.masks[{k}]"),
                        format!(
                            "combination {:#b} names a unit the pump does not have ({} units)",
                            masks[k],
                            all.count_ones()
                        ),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// What the plant and the scorer ask of a controller.
pub trait Controller {
    /// The time of the decisions that follow, s (the control instant); policies with a
    /// memory of time read it. Call once per instant, before deciding.
    fn at_time(&mut self, _t: f64) {}
    /// Decides for demand `q` (m³/s) at measured pressure `p` (Pa); negative or
    /// non-finite readings are taken as 0. The decision becomes the current state.
    fn decide(&mut self, q: f64, p: f64) -> Decision;
    /// The combination currently commanded (1 for the variable pump).
    fn combination(&self) -> u32;
}

/// The decision for `q` and the pressure it settles at: the load's steady pressure for
/// the flow the decision delivers (a few fixed-point passes: the delivered flow depends
/// on the pressure only through leakage).
pub fn settle(
    controller: &mut impl Controller,
    load: &LoadAt<'_>,
    q: f64,
) -> (OperatingPoint, f64) {
    let mut p = load.steady_pressure(q);
    let mut point = controller.decide(q, p).point;
    for _ in 0..4 {
        if (point.flow - q).abs() <= 1e-12 * q.max(1e-300) {
            break;
        }
        let next = load.steady_pressure(point.flow.max(0.0));
        if (next - p).abs() <= 1e-9 * p {
            break;
        }
        p = next;
        point = controller.decide(q, p).point;
    }
    (point, p)
}

/// Checks a switching margin: a share of shaft power in [0, 1).
pub fn check_margin(margin: f64) -> Result<f64> {
    require_finite("switch_margin", margin)?;
    if !(0.0..1.0).contains(&margin) {
        return Err(CoreError::invalid(
            "switch_margin",
            format!("a share of shaft power in [0, 1), got {margin}"),
        ));
    }
    Ok(margin)
}

#[inline]
fn reading(v: f64) -> f64 {
    if v.is_finite() {
        v.max(0.0)
    } else {
        0.0
    }
}

/// The digital controller's memory: the combination it runs and when it chose it.
#[derive(Debug, Clone, Copy)]
struct Memory {
    current: Option<u32>,
    since: f64,
}

impl Default for Memory {
    fn default() -> Self {
        Memory {
            current: None,
            since: f64::NEG_INFINITY,
        }
    }
}

/// How a policy treats the running combination ([`DigitalController::hold_rule`]).
enum Hold {
    Always,
    Unless(f64),
    Search,
}

/// The digital pump's controller (see the module docs).
#[derive(Debug, Clone)]
pub struct DigitalController<'a> {
    pump: &'a DigitalPump,
    margin: f64,
    /// Shared, so a copy of the controller per batch task costs nothing (a plan holds
    /// one entry per instant).
    policy: Arc<Policy>,
    /// The combination it runs and when it chose it.
    memory: Memory,
    /// The time of the decision at hand.
    now: f64,
}

impl<'a> DigitalController<'a> {
    pub fn new(pump: &'a DigitalPump, switch_margin: f64) -> Result<Self> {
        Ok(DigitalController {
            pump,
            margin: check_margin(switch_margin)?,
            policy: Arc::new(Policy::Greedy),
            memory: Memory::default(),
            now: 0.0,
        })
    }

    /// The controller under `policy` (checked against the pump).
    pub fn with_policy(mut self, policy: Policy) -> Result<Self> {
        policy.validate(self.pump)?;
        self.policy = Arc::new(policy);
        Ok(self)
    }

    pub fn pump(&self) -> &DigitalPump {
        self.pump
    }

    /// The decision for `q` at `p` with the current combination `current` (no state).
    pub fn decision(&self, q: f64, p: f64, current: Option<u32>) -> Decision {
        let (q, p) = (reading(q), reading(p));
        self.decision_for(q, p, current)
    }

    /// [`Self::decision_from`] on the engine's best point for `q` at `p` (read: finite
    /// and not negative), to the bit, with less search where the policy holds `current`
    /// unless another combination beats it by a threshold. The engine is then asked only for
    /// a winner below that threshold ([`DigitalPump::best_below`]): on a demand the
    /// running combination still serves well, as at most control instants, that prunes
    /// nearly every combination of a pump of many units from the start.
    fn decision_for(&self, q: f64, p: f64, current: Option<u32>) -> Decision {
        let running = current.filter(|&m| m != 0);
        if let Some(stay) = running.and_then(|m| self.pump.serve_with(m, q, p)) {
            match self.hold_rule(&stay) {
                Hold::Always => return Decision { point: stay },
                Hold::Unless(threshold) => {
                    return match self.pump.best_below(q, p, threshold) {
                        Some(best) => self.decision_from(best, q, p, current),
                        // The winner needs more than the threshold: the policy keeps
                        // `current` (or `current` is the winner, the same point).
                        None => Decision { point: stay },
                    };
                }
                Hold::Search => {}
            }
        }
        self.decision_from(self.pump.best_near(q, p, current), q, p, current)
    }

    /// How the policy treats the running combination's point `stay` (it serves the
    /// demand): kept whatever the best, kept unless the best needs less than a
    /// threshold (W, with a margin against rounding in how the policy compares), or
    /// neither (a plan; no margin): the search decides.
    fn hold_rule(&self, stay: &OperatingPoint) -> Hold {
        let greedy = || match self.margin > 0.0 {
            true => Hold::Unless(stay.power_electrical * (1.0 - self.margin)),
            false => Hold::Search,
        };
        let rule = match &*self.policy {
            Policy::Greedy => greedy(),
            Policy::MinDwell { dwell } if self.now - self.memory.since < *dwell => Hold::Always,
            Policy::MinDwell { .. } => greedy(),
            Policy::CostAware {
                horizon,
                switch_energy,
            } => {
                // Kept while (stay − best)·horizon <= switch_energy. The threshold form
                // rounds differently; a threshold far from zero leaves that rounding
                // well inside best_below's margin (1e-12 of it).
                let threshold = stay.power_electrical - switch_energy / horizon;
                match threshold > 1e-3 * stay.power_electrical {
                    true => Hold::Unless(threshold),
                    false => Hold::Search,
                }
            }
            Policy::Follow { .. } => Hold::Search,
        };
        match rule {
            Hold::Unless(t) if !(t.is_finite() && t > 0.0) => Hold::Search,
            rule => rule,
        }
    }

    /// The decision given the engine's `best` point for `q` at `p` (finite, >= 0).
    #[inline]
    fn decision_from(
        &self,
        best: OperatingPoint,
        q: f64,
        p: f64,
        current: Option<u32>,
    ) -> Decision {
        let point = match best.status {
            Status::Feasible => self.keep_or_switch(best, q, p, current),
            Status::Standby => best,
            Status::AboveMaximum => self.everything(p, Status::AboveMaximum),
            Status::BelowMinimum | Status::Unreachable => self.least_excess(q, p, best.status),
            Status::TorqueLimited => self.most_within_torque(p),
        };
        Decision { point }
    }

    /// The command for every demand `(q[i], p[i])`, with no memory (no current
    /// combination, so no hysteresis): the engine's best point where it serves the
    /// demand, the fallback where it does not, the status saying which. What `score`
    /// and the plant run there, batched on all cores; the demands are checked as
    /// `best_many` checks them.
    pub fn commanded_many(&self, q: &[f64], p: &[f64]) -> Result<PointColumns> {
        crate::error::require_same_len(("q", q.len()), ("p", p.len()))?;
        self.pump.prepare_for_batch(q.len());
        fill_parallel(q, p, self.pump.limits(), |_, q, p, rows| {
            // The engine's batch kernel for the best points (checked demands).
            self.pump.best_each(q, p, |k, best| {
                rows.push(&self.decision_from(best, q[k], p[k], None).point);
            })
        })
    }

    /// The commands along a sequence of demands, one per control instant `k·period`,
    /// the controller keeping its memory from one to the next (the current combination,
    /// how long it has held it, a plan's time): what the plant and `score` run, where
    /// [`Self::commanded_many`] answers each demand alone. Demands checked as
    /// `best_many` checks them. The controller starts with no memory.
    ///
    /// Each decision depends on the one before, yet the memory is short: two runs of
    /// the controller that once agree on the combination (and, for a least dwell, on
    /// when it was chosen) decide alike from there on. So every task of the batch runs
    /// the controller from no memory, in parallel; then, in order, each task's first
    /// instants are decided again from the memory the task before it really ended
    /// with, until the two runs agree. The result is that of one serial pass, decision
    /// for decision.
    pub fn commanded_sequence(self, q: &[f64], p: &[f64], period: f64) -> Result<PointColumns> {
        crate::error::require_positive("control_period", period)?;
        let time = |k: usize| k as f64 * period;
        let mut fresh = self;
        fresh.memory = Memory::default();
        let tasks = q.len().div_ceil(CHUNK);
        // The memory each task's run from no memory ended with.
        let ended: Vec<Mutex<Memory>> = (0..tasks).map(|_| Mutex::default()).collect();
        crate::error::require_same_len(("q", q.len()), ("p", p.len()))?;
        fresh.pump.prepare_for_batch(q.len());
        let mut columns = fill_parallel(q, p, fresh.pump.limits(), |start, q, p, rows| {
            let mut run = fresh.clone();
            if fresh.pump.has_shortlist() {
                // The engine's batch kernel for the best points.
                fresh.pump.best_each(q, p, |k, best| {
                    run.at_time(time(start + k));
                    rows.push(&run.decide_from(best, q[k], p[k]).point);
                });
            } else {
                // One by one, each search guided by the running combination.
                for k in 0..q.len() {
                    run.at_time(time(start + k));
                    rows.push(&run.decide(q[k], p[k]).point);
                }
            }
            *ended[start / CHUNK].lock().expect("not poisoned") = run.memory;
        })?;
        let dwell_matters = matches!(*fresh.policy, Policy::MinDwell { .. });
        let mut memory = Memory::default();
        for (task, ended) in ended.into_iter().enumerate() {
            let ended = ended.into_inner().expect("not poisoned");
            if task == 0 {
                memory = ended;
                continue;
            }
            let mut run = fresh.clone();
            run.memory = memory;
            // The run from no memory's combination and switch time at each instant.
            let start = task * CHUNK;
            let mut guessed_since = time(start);
            let mut agreed = false;
            for k in start..(start + CHUNK).min(q.len()) {
                let guessed = columns.combination[k];
                if k > start && guessed != columns.combination[k - 1] {
                    guessed_since = time(k);
                }
                run.at_time(time(k));
                let point = run.decide(q[k], p[k]).point;
                columns.set(k, &point);
                if point.combination == guessed
                    && (!dwell_matters || run.memory.since == guessed_since)
                {
                    agreed = true;
                    break;
                }
            }
            memory = if agreed { ended } else { run.memory };
        }
        Ok(columns)
    }

    /// The best point, or the current combination's if switching saves no more than the
    /// margin.
    fn keep_or_switch(
        &self,
        best: OperatingPoint,
        q: f64,
        p: f64,
        current: Option<u32>,
    ) -> OperatingPoint {
        if let Policy::Follow { times, masks } = &*self.policy {
            // The plan's combination from the latest of its times at or before now.
            let k = times.partition_point(|&t| t <= self.now + 1e-9).max(1) - 1;
            let planned = masks[k];
            if planned == best.combination {
                return best;
            }
            return match planned {
                0 => best,
                m => self.pump.serve_with(m, q, p).unwrap_or(best),
            };
        }
        let Some(mask) = current.filter(|&m| m != 0 && m != best.combination) else {
            return best;
        };
        let may_keep = match &*self.policy {
            Policy::Greedy | Policy::Follow { .. } => self.margin > 0.0,
            Policy::MinDwell { dwell } => {
                self.now - self.memory.since < *dwell || self.margin > 0.0
            }
            Policy::CostAware { .. } => true,
        };
        if !may_keep {
            return best; // nothing could keep the current combination: no need to solve it
        }
        let Some(stay) = self.pump.serve_with(mask, q, p) else {
            return best;
        };
        let keep = match &*self.policy {
            Policy::Greedy | Policy::Follow { .. } => {
                self.margin > 0.0
                    && best.power_electrical >= stay.power_electrical * (1.0 - self.margin)
            }
            Policy::MinDwell { dwell } => {
                self.now - self.memory.since < *dwell
                    || (self.margin > 0.0
                        && best.power_electrical >= stay.power_electrical * (1.0 - self.margin))
            }
            Policy::CostAware {
                horizon,
                switch_energy,
            } => (stay.power_electrical - best.power_electrical) * horizon <= *switch_energy,
        };
        if keep {
            stay
        } else {
            best
        }
    }

    /// Every unit at the highest speed.
    fn everything(&self, p: f64, status: Status) -> OperatingPoint {
        let table = self.pump.table();
        let all = table
            .find(self.pump.all_units())
            .expect("the full combination exists");
        let mut point = self
            .pump
            .evaluate_unchecked(all, self.pump.speed_span().1, p);
        point.status = status;
        point
    }

    /// Past the drive's torque limit: the most flow any combination delivers within it
    /// (checked at the speed axis' nodes and the range's ends), or everything at the
    /// lowest speed if none is within it even there.
    fn most_within_torque(&self, p: f64) -> OperatingPoint {
        let pump = self.pump;
        let slow = pump.speed_span().0;
        let all = pump
            .table()
            .find(pump.all_units())
            .expect("the full combination");
        let chosen = pump.most_within_torque(p);
        let mut point = chosen.unwrap_or_else(|| pump.evaluate_unchecked(all, slow, p));
        point.status = Status::TorqueLimited;
        point
    }

    /// The least-power combination delivering at least `q` at the lowest speed.
    fn least_excess(&self, q: f64, p: f64, status: Status) -> OperatingPoint {
        let slow = self.pump.speed_span().0;
        match self.pump.least_power_delivering(q, slow, p) {
            Some(mut point) => {
                point.status = status;
                point
            }
            None => self.everything(p, status),
        }
    }
}

impl Controller for DigitalController<'_> {
    fn at_time(&mut self, t: f64) {
        self.now = t;
    }
    fn decide(&mut self, q: f64, p: f64) -> Decision {
        let (q, p) = (reading(q), reading(p));
        let d = self.decision_for(q, p, self.memory.current);
        self.remember(d)
    }
    fn combination(&self) -> u32 {
        self.memory.current.unwrap_or(0)
    }
}

impl DigitalController<'_> {
    /// [`Controller::decide`] given the engine's `best` point for `q` at `p`.
    #[inline]
    fn decide_from(&mut self, best: OperatingPoint, q: f64, p: f64) -> Decision {
        let d = self.decision_from(best, q, p, self.memory.current);
        self.remember(d)
    }

    /// Takes decision `d` as the running one.
    #[inline]
    fn remember(&mut self, d: Decision) -> Decision {
        if self.memory.current != Some(d.point.combination) {
            self.memory.since = self.now;
        }
        self.memory.current = Some(d.point.combination);
        d
    }
}

/// The variable pump's controller: the displacement for the demand.
#[derive(Debug, Clone)]
pub struct VariableController<'a> {
    pump: &'a VariableDisplacementPump,
}

impl<'a> VariableController<'a> {
    pub fn new(pump: &'a VariableDisplacementPump) -> Self {
        VariableController { pump }
    }

    /// The command for every demand (see [`DigitalController::commanded_many`]).
    pub fn commanded_many(&self, q: &[f64], p: &[f64]) -> Result<PointColumns> {
        map_parallel(q, p, self.pump.limits(), |q, p| self.decision(q, p).point)
    }

    pub fn decision(&self, q: f64, p: f64) -> Decision {
        let (q, p) = (reading(q), reading(p));
        let best = self.pump.best_unchecked(q, p);
        let point = match best.status {
            // Full displacement, or as much of it as the drive's torque allows.
            Status::AboveMaximum => self.pump.most_within_torque(p, 1.0).unwrap_or_else(|| {
                let mut full = self.pump.evaluate_unchecked(1.0, p);
                full.status = Status::AboveMaximum;
                full
            }),
            // The demand needs more torque than the drive has: the most flow within it
            // (not nothing), or nothing where even the drag is past the limit.
            Status::TorqueLimited => self.pump.most_within_torque(p, 1.0).unwrap_or(best),
            _ => best,
        };
        Decision { point }
    }
}

impl Controller for VariableController<'_> {
    fn decide(&mut self, q: f64, p: f64) -> Decision {
        self.decision(q, p)
    }
    fn combination(&self) -> u32 {
        1
    }
}

#[cfg(test)]
mod tests;
