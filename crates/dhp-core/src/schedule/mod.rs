//! The optimal schedule over a known cycle (quasi-static): the sequence of combinations
//! and speeds that minimises the energy drawn plus what the commutations cost,
//!
//! ```text
//! J = Σ_k P_in(k)·Δt_k + Σ_{k: m_k ≠ m_{k−1}} [cost(m_{k−1}, m_k, p_k, ω_k) + λ]
//! ```
//!
//! found exactly by dynamic programming (a Viterbi pass over instants × combinations).
//! It is the bound every online policy is measured against: on the same instants and
//! the same cost model no sequence of commands costs less (and the greedy controller's
//! sequence in particular costs at least as much).
//!
//! **Candidates.** At instant k, with demand q_k and pump pressure p_k, the states are
//! the combinations that serve the demand, each at its own best point: the speed at
//! which it delivers q_k and that speed's shaft power, solved as the engine solves it
//! ([`DigitalPump::serving`]), so with nothing to pay for switching the plan is the
//! engine's best at every instant. A standby instant (q_k = 0) has one state: all units
//! vented at the standby speed (mask 0, [`DigitalPump::standby`]). A demand no
//! combination serves has one state too: the controller's fallback
//! ([`DigitalController::decision`]: every unit at full speed above the maximum, the
//! least-power combination delivering at least the demand at the lowest speed below it
//! or in a gap), so the plan is always complete and every instant counts.
//!
//! **Commutations.** A commutation is a change of combination mask between consecutive
//! instants, mask 0 (standby) included: going into standby and coming out of it are a
//! commutation each, as [`crate::score`] counts them (those at standby instants are
//! forced, a plan only chooses which combination to leave to). A speed change within one
//! combination is not a commutation and costs nothing. Each commutation from `a` into
//! `b` at instant k costs `cost(a, b, p_k, ω_k)` ([`SwitchingCost`]: p_k and ω_k are the
//! pressure and the speed of the new point; default [`NoSwitchingCost`], zero) plus the
//! penalty λ (`commutation_penalty`, J), whose sweep traces the Pareto front of energy
//! against commutations: a larger λ never gives more commutations nor less energy.
//!
//! **Ties** (exactly equal cost-to-here) go to staying on the combination, then to the
//! predecessor with fewer units, then the lower speed, then the lower mask. (Where two
//! combinations give the very same point, equal displacements of like units, the plan
//! may hold the lower mask where the engine's search keeps the one it meets first.)
//!
//! **Pruning.** After instant k only the states that can lie on an optimal path are
//! kept: see [`prune_bound`] for the bound and its proof. With λ = 0 and no switching
//! cost only the best state survives; the work per instant is then the engine's search.
//!
//! The cost of a commutation measured in the plant (`dhp.switching.switching_costs`, a
//! table over pressure × flow per ordered pair of combinations) enters as
//! [`MeasuredCosts`]; online policies and the plant following a plan live in
//! [`crate::controller`].

use crate::batch::PointColumns;
use crate::controller::{settle, DigitalController};
use crate::cycle::load::{Load, LoadSensing};
use crate::cycle::Cycle;
use crate::demand::check_cycle_flow;
use crate::error::{require_all_non_negative, require_non_negative, require_positive};
use crate::error::{require_same_len, CoreError, Result};
use crate::plant::CircuitParams;
use crate::point::OperatingPoint;
use crate::pump::DigitalPump;
use rayon::prelude::*;
use std::cmp::Ordering;

mod costs;
pub use costs::{Bounded, MeasuredCosts, NoSwitchingCost, SwitchingCost};

/// How the schedule is searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduleOptions {
    /// λ, J per commutation (>= 0).
    pub commutation_penalty: f64,
    /// Drop the states that cannot be on an optimal path ([`prune_bound`]); the plan is
    /// the same either way, only slower without.
    pub prune: bool,
}

impl Default for ScheduleOptions {
    fn default() -> Self {
        ScheduleOptions {
            commutation_penalty: 0.0,
            prune: true,
        }
    }
}

/// The optimal plan: what the pump runs at every instant, and what it costs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// Start of each instant, s, and how long it holds.
    pub time: Vec<f64>,
    pub dt: Vec<f64>,
    /// The point run at each instant (status: the demand's, as the controller's).
    pub points: PointColumns,
    /// Σ P_in·Δt, J: the shaft energy.
    pub energy_in: f64,
    /// Σ P_electrical·Δt, J: what the drive draws (the shaft energy from an ideal
    /// source), the energy the plan minimises.
    pub energy_electrical: f64,
    /// Σ of the switching costs of the commutations, J (the penalty λ not included).
    pub switching_energy: f64,
    pub commutations: usize,
    /// The objective: `energy_electrical + switching_energy + λ·commutations`, J.
    pub cost: f64,
}

/// The optimal schedule of `pump` over the demands `(q[k], p[k])`, instant k lasting
/// `dt[k]` s (see the module docs). The demands are checked as `best_many` checks them,
/// each `dt` must be finite and > 0; the instants start at 0.
pub fn schedule(
    pump: &DigitalPump,
    q: &[f64],
    p: &[f64],
    dt: &[f64],
    opts: &ScheduleOptions,
    cost: &impl SwitchingCost,
) -> Result<Plan> {
    require_same_len(("q", q.len()), ("p", p.len()))?;
    require_same_len(("q", q.len()), ("dt", dt.len()))?;
    require_all_non_negative("q", q)?;
    require_all_non_negative("p", p)?;
    for (i, (&q, &p)) in q.iter().zip(p).enumerate() {
        pump.limits().check(Some(i), q, p)?;
    }
    if let Some(i) = dt.iter().position(|&d| !(d.is_finite() && d > 0.0)) {
        return Err(CoreError::invalid(
            format!("dt[{i}]"),
            format!("must be finite and > 0, got {}", dt[i]),
        ));
    }
    let mut time = Vec::with_capacity(dt.len());
    let mut t = 0.0;
    for &d in dt {
        time.push(t);
        t += d;
    }
    plan(pump, time, q, p, dt.to_vec(), opts, cost)
}

/// The optimal schedule of `pump` over `cycle`'s control instants at `control_period`
/// (those of [`crate::score`]: [`Cycle::holds`], each expanded into its instants), the
/// demand at each instant against the scorer's load ([`Load::for_cycle`] in `circuit`,
/// default the paper's: the load-sensing load of `sensing` on the cycle's pressures, or
/// the relief valve cracking at `load_pressure`, Pa, for a flow-only cycle), at the
/// pressure that load settles to when the demand is delivered — the pressure every
/// candidate that serves the demand sees, so the plan's energies are the scorer's.
#[allow(clippy::too_many_arguments)]
pub fn schedule_cycle(
    pump: &DigitalPump,
    cycle: &Cycle,
    control_period: f64,
    load_pressure: Option<f64>,
    circuit: Option<&CircuitParams>,
    sensing: Option<&LoadSensing>,
    opts: &ScheduleOptions,
    cost: &impl SwitchingCost,
) -> Result<Plan> {
    require_positive("control_period", control_period)?;
    let load = Load::for_cycle(circuit, cycle, load_pressure, sensing)?;
    schedule_load(pump, cycle, &load, control_period, opts, cost)
}

/// [`schedule_cycle`] against a given `load` (the one a sweep or a scorer uses).
pub fn schedule_load(
    pump: &DigitalPump,
    cycle: &Cycle,
    load: &Load,
    control_period: f64,
    opts: &ScheduleOptions,
    cost: &impl SwitchingCost,
) -> Result<Plan> {
    require_positive("control_period", control_period)?;
    load.check(pump.limits(), cycle)?;
    check_cycle_flow(cycle.max_flow(), pump.max_flow())?;
    let n = cycle.instant_count(control_period);
    let (mut time, mut q, mut p, mut dt) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    // Each hold at the pressure the scorer settles to: the load's steady pressure for
    // the flow the controller's decision delivers (above the demand where no
    // combination serves it exactly and the fallback oversupplies), so the plan prices
    // every instant as `score` would run it.
    let holds: Vec<_> = cycle.holds(control_period).collect();
    let settler = DigitalController::new(pump, 0.0)?;
    let pressures: Vec<f64> = holds
        .par_iter()
        .map(|hold| {
            settle(
                &mut settler.clone(),
                &load.at(hold.q, hold.pressure),
                hold.q,
            )
            .1
        })
        .collect();
    for (hold, &pressure) in holds.iter().zip(&pressures) {
        for k in hold.first..hold.next {
            let t = cycle.instant(k, control_period);
            let until = if k + 1 < hold.next {
                cycle.instant(k + 1, control_period)
            } else {
                hold.until
            };
            time.push(t);
            q.push(hold.q);
            p.push(pressure);
            dt.push(until - t);
        }
    }
    plan(pump, time, &q, &p, dt, opts, cost)
}

/// The largest cost a transition into any state at an instant of pressure `p` can
/// carry: `B(p) = λ + cost.bound(p)`.
///
/// **Pruning rule.** After instant k, with V_k(s) the least cost of any plan up to k
/// ending in state s and m_k = min_s V_k(s) (reached by a state a), a state j with
/// V_k(j) > m_k + B(p_{k+1}) is dropped.
///
/// **Proof that the plan is unchanged.** Take any state s at instant k+1. Reaching it
/// through j costs V_k(j) + c(j, s) >= V_k(j), transition costs being >= 0 (and zero
/// for j = s). Reaching it through a costs V_k(a) + c(a, s) <= m_k + B(p_{k+1}),
/// since c(a, s) = 0 if a = s and c(a, s) = λ + cost(a, s, p_{k+1}, ω) <= B(p_{k+1})
/// otherwise. So V_k(j) + c(j, s) >= V_k(j) > m_k + B >= V_k(a) + c(a, s): j is
/// strictly worse than a as a predecessor of every state s, so it is never the
/// predecessor chosen (not even on a tie), V_{k+1} and every backpointer are the same
/// with or without j, and so are the plan and its cost. The bound holds for every
/// `cost` that keeps within its `bound`, which the DP checks on every cost it asks
/// for. (`schedule_prunes_without_changing_the_plan` holds it on random cases.)
pub fn prune_bound(commutation_penalty: f64, cost: &impl SwitchingCost, p: f64) -> f64 {
    commutation_penalty + cost.bound(p)
}

/// A state of one instant: a combination at its best point there.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    mask: u32,
    speed: f64,
    power: f64,
}

/// Instants whose candidates are made in one parallel pass.
const BLOCK: usize = 16_384;
/// Instants per parallel task within a block.
const TASK: usize = 1024;

/// The candidates of every instant of `range`, flat, with each instant's end offset.
fn candidates_of(
    pump: &DigitalPump,
    fallback: &DigitalController<'_>,
    q: &[f64],
    p: &[f64],
) -> (Vec<Candidate>, Vec<u32>) {
    let mut out = Vec::with_capacity(q.len() * 4);
    let mut ends = Vec::with_capacity(q.len());
    let mut last = (f64::NAN, f64::NAN, 0, 0);
    for k in 0..q.len() {
        let (qk, pk) = (q[k], p[k]);
        if (qk, pk) == (last.0, last.1) {
            // A hold: the same candidates again.
            let (a, b) = (last.2, last.3);
            out.extend_from_within(a..b);
        } else {
            let start = out.len();
            if qk == 0.0 {
                let s = pump.standby();
                out.push(Candidate {
                    mask: 0,
                    speed: s.speed,
                    power: s.power_electrical,
                });
            } else {
                pump.serving(qk, pk, |mask, speed, power| {
                    out.push(Candidate { mask, speed, power })
                });
                if out.len() == start {
                    let f = fallback.decision(qk, pk, None).point;
                    out.push(Candidate {
                        mask: f.combination,
                        speed: f.speed,
                        power: f.power_electrical,
                    });
                }
            }
            last = (qk, pk, start, out.len());
        }
        ends.push(out.len() as u32);
    }
    (out, ends)
}

/// A kept state: its combination, speed and cost-to-here (less the instant's least).
#[derive(Debug, Clone, Copy)]
struct State {
    mask: u32,
    speed: f64,
    value: f64,
}

/// The DP's order on states: lower cost-to-here, then fewer units, the lower speed, the
/// lower mask.
fn order(a: &State, b: &State) -> Ordering {
    a.value
        .total_cmp(&b.value)
        .then(a.mask.count_ones().cmp(&b.mask.count_ones()))
        .then(a.speed.total_cmp(&b.speed))
        .then(a.mask.cmp(&b.mask))
}

/// Checks one switching cost the DP asked for.
fn checked_cost(
    cost: &impl SwitchingCost,
    (from, to): (u32, u32),
    p: f64,
    speed: f64,
    bound: f64,
    k: usize,
) -> Result<f64> {
    let c = cost.cost(from, to, p, speed);
    if !(c.is_finite() && c >= 0.0 && c <= bound) {
        let why = if c <= bound || c.is_nan() {
            "a switching cost must be finite and >= 0"
        } else {
            "above the cost's own bound, which pruning relies on"
        };
        return Err(CoreError::invalid(
            "switching_cost",
            format!(
                "{c} J from {from:#b} to {to:#b} at instant {k} (p = {p:e} Pa, speed {speed} \
                 rad/s): {why}"
            ),
        ));
    }
    Ok(c)
}

/// The DP proper over checked instants.
fn plan(
    pump: &DigitalPump,
    time: Vec<f64>,
    q: &[f64],
    p: &[f64],
    dt: Vec<f64>,
    opts: &ScheduleOptions,
    cost: &impl SwitchingCost,
) -> Result<Plan> {
    let lambda = require_non_negative("commutation_penalty", opts.commutation_penalty)?;
    let n = q.len();
    if n == 0 {
        return Ok(Plan::default());
    }
    let fallback = DigitalController::new(pump, 0.0)?;
    let zero = cost.is_zero();
    let masks = pump.all_units() as usize + 1;
    // Survivors of the previous instant, where each mask stands among them.
    let mut prev: Vec<State> = Vec::new();
    let mut index = vec![u32::MAX; masks];
    let mut next: Vec<State> = Vec::new();
    let mut backs: Vec<u16> = Vec::new();
    let mut scratch: Vec<(State, [u16; 2])> = Vec::new();
    // Per instant, the kept states as (mask, predecessor's position in the previous
    // instant's kept states), flat, and where each instant's run ends.
    let mut links: Vec<[u16; 2]> = Vec::with_capacity(n);
    let mut ends: Vec<usize> = Vec::with_capacity(n);
    let bounds_at = |k: usize| -> Result<f64> {
        if !opts.prune || k >= n {
            return Ok(f64::INFINITY);
        }
        let b = prune_bound(lambda, cost, p[k]);
        if b.is_nan() || b < 0.0 {
            return Err(CoreError::invalid(
                "switching_cost",
                format!("its bound at {:e} Pa is {b}: must be >= 0", p[k]),
            ));
        }
        Ok(b)
    };
    for block in (0..n).step_by(BLOCK) {
        let end = (block + BLOCK).min(n);
        let parts: Vec<(Vec<Candidate>, Vec<u32>)> = (block..end)
            .step_by(TASK)
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(|s| {
                let e = (s + TASK).min(end);
                candidates_of(pump, &fallback, &q[s..e], &p[s..e])
            })
            .collect();
        let mut k = block;
        for (cands, cand_ends) in &parts {
            let mut from = 0usize;
            for &to in cand_ends {
                let here = &cands[from..to as usize];
                from = to as usize;
                let check_bound = cost.bound(p[k]);
                next.clear();
                backs.clear();
                for c in here {
                    let energy = c.power * dt[k];
                    let (mut best, mut back) = (f64::INFINITY, u16::MAX);
                    if k > 0 {
                        if let Some(&i) = index.get(c.mask as usize).filter(|&&i| i != u32::MAX) {
                            best = prev[i as usize].value;
                            back = i as u16;
                        }
                        if zero {
                            // The least of the others: the first or the second.
                            let j = usize::from(prev[0].mask == c.mask);
                            if let Some(a) = prev.get(j) {
                                if a.value + lambda < best {
                                    best = a.value + lambda;
                                    back = j as u16;
                                }
                            }
                        } else {
                            for (j, a) in prev.iter().enumerate() {
                                if a.value + lambda >= best {
                                    break;
                                }
                                if a.mask == c.mask {
                                    continue;
                                }
                                let s = checked_cost(
                                    cost,
                                    (a.mask, c.mask),
                                    p[k],
                                    c.speed,
                                    check_bound,
                                    k,
                                )?;
                                let v = a.value + lambda + s;
                                if v < best {
                                    best = v;
                                    back = j as u16;
                                }
                            }
                        }
                    } else {
                        best = 0.0;
                    }
                    next.push(State {
                        mask: c.mask,
                        speed: c.speed,
                        value: energy + best,
                    });
                    backs.push(back);
                }
                // Keep what can be on an optimal path (the best alone at the end).
                let least = next
                    .iter()
                    .enumerate()
                    .min_by(|a, b| order(a.1, b.1))
                    .map(|(i, _)| i)
                    .expect("every instant has a candidate");
                let m = next[least].value;
                let last = k + 1 == n;
                let keep = if last { m } else { m + bounds_at(k + 1)? };
                for s in &prev {
                    index[s.mask as usize] = u32::MAX;
                }
                prev.clear();
                for (i, s) in next.iter().enumerate() {
                    let kept = if last { i == least } else { s.value <= keep };
                    if kept {
                        prev.push(State {
                            value: s.value - m,
                            ..*s
                        });
                        links.push([s.mask as u16, backs[i]]);
                    }
                }
                if !zero {
                    // The scan over predecessors stops at the first too dear: sorted
                    // (states and their links together; scratch reused across instants).
                    let start = links.len() - prev.len();
                    scratch.clear();
                    scratch.extend(prev.iter().copied().zip(links[start..].iter().copied()));
                    scratch.sort_unstable_by(|a, b| order(&a.0, &b.0));
                    for (i, (state, link)) in scratch.iter().enumerate() {
                        prev[i] = *state;
                        links[start + i] = *link;
                    }
                } else if let Some(pos) = prev.iter().enumerate().min_by(|a, b| order(a.1, b.1)) {
                    // The least first, then the second least, for the O(1) transitions.
                    let pos = pos.0;
                    prev.swap(0, pos);
                    let start = links.len() - prev.len();
                    links.swap(start, start + pos);
                    if prev.len() > 2 {
                        let second = (1..prev.len())
                            .min_by(|&a, &b| order(&prev[a], &prev[b]))
                            .expect("at least two");
                        prev.swap(1, second);
                        links.swap(start + 1, start + second);
                    }
                }
                for (i, s) in prev.iter().enumerate() {
                    index[s.mask as usize] = i as u32;
                }
                ends.push(links.len());
                k += 1;
            }
        }
    }
    // Back from the one state kept at the last instant.
    let mut chosen = vec![0u32; n];
    let mut at = ends[n - 1] - 1;
    for k in (0..n).rev() {
        let [mask, back] = links[at];
        chosen[k] = u32::from(mask);
        if k > 0 {
            let start = if k >= 2 { ends[k - 2] } else { 0 };
            at = start + usize::from(back);
        }
    }
    finish(pump, &fallback, time, q, p, dt, chosen, lambda, cost)
}

/// The plan's points and totals from its masks.
#[allow(clippy::too_many_arguments)]
fn finish(
    pump: &DigitalPump,
    fallback: &DigitalController<'_>,
    time: Vec<f64>,
    q: &[f64],
    p: &[f64],
    dt: Vec<f64>,
    chosen: Vec<u32>,
    lambda: f64,
    cost: &impl SwitchingCost,
) -> Result<Plan> {
    let points: Vec<OperatingPoint> = (0..chosen.len())
        .into_par_iter()
        .map(|k| point_of(pump, fallback, chosen[k], q[k], p[k]))
        .collect();
    let energy = |power: fn(&OperatingPoint) -> f64| -> f64 {
        points.iter().zip(&dt).map(|(x, d)| power(x) * d).sum()
    };
    let mut plan = Plan {
        energy_in: energy(|x| x.power_in),
        energy_electrical: energy(|x| x.power_electrical),
        time,
        dt,
        ..Plan::default()
    };
    for k in 1..points.len() {
        let (a, b) = (points[k - 1].combination, points[k].combination);
        if a != b {
            plan.commutations += 1;
            plan.switching_energy += cost.cost(a, b, p[k], points[k].speed);
        }
    }
    plan.cost = plan.energy_electrical + plan.switching_energy + lambda * plan.commutations as f64;
    plan.points = points.into_iter().collect();
    Ok(plan)
}

/// The point of combination `mask` at instant `(q, p)`, as its candidate was made.
fn point_of(
    pump: &DigitalPump,
    fallback: &DigitalController<'_>,
    mask: u32,
    q: f64,
    p: f64,
) -> OperatingPoint {
    if q == 0.0 {
        return pump.standby();
    }
    pump.serve_with(mask, q, p)
        .unwrap_or_else(|| fallback.decision(q, p, None).point)
}

#[cfg(test)]
mod tests;
