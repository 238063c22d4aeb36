//! Tests of the optimal schedule: the pointwise best, exhaustive search, pruning, the
//! greedy controller, the penalty's front, measured costs.
use super::*;
use crate::controller::Controller;
use crate::cycle::synthetic::{random_cycle, RandomCycleSpec, SplitMix64};
use crate::cycle::Interpolation;
use crate::fixtures::gear_unit;
use crate::pump::DigitalPumpConfig;

const LPM: f64 = 1.0 / 60_000.0;

fn pump(cc: &[f64]) -> DigitalPump {
    DigitalPump::new(
        cc.iter().map(|&c| gear_unit(c)).collect(),
        DigitalPumpConfig::default(),
    )
    .unwrap()
}

/// Random demands over the pump's range and past it (some zero, some beyond the
/// most it delivers, some below the least), pressures 1–25 MPa, steps 5–20 ms;
/// each value repeated now and then (holds).
fn demands(pump: &DigitalPump, n: usize, rng: &mut SplitMix64) -> [Vec<f64>; 3] {
    let q_max = pump.max_flow();
    let (mut q, mut p, mut dt) = (vec![], vec![], vec![]);
    for k in 0..n {
        if k > 0 && rng.uniform() < 0.15 {
            q.push(q[k - 1]);
            p.push(p[k - 1]);
        } else {
            let u = rng.uniform();
            q.push(if u < 0.1 {
                0.0
            } else if u < 0.15 {
                0.2 * LPM * rng.uniform()
            } else {
                1.08 * q_max * rng.uniform()
            });
            p.push(1e6 + 24e6 * rng.uniform());
        }
        dt.push(0.005 + 0.015 * rng.uniform());
    }
    [q, p, dt]
}

/// A random switching cost table: J per (from, to), scaled by p / 10 MPa.
fn table_cost(n_masks: usize, rng: &mut SplitMix64, scale: f64) -> (Vec<f64>, f64) {
    let table: Vec<f64> = (0..n_masks * n_masks)
        .map(|_| scale * rng.uniform())
        .collect();
    (table, scale * 2.5)
}

/// The objective of a sequence of points, as the DP defines it.
fn objective(
    points: &[OperatingPoint],
    p: &[f64],
    dt: &[f64],
    lambda: f64,
    cost: &impl SwitchingCost,
) -> f64 {
    let mut j: f64 = points
        .iter()
        .zip(dt)
        .map(|(x, d)| x.power_electrical * d)
        .sum();
    for k in 1..points.len() {
        let (a, b) = (points[k - 1].combination, points[k].combination);
        if a != b {
            j += lambda + cost.cost(a, b, p[k], points[k].speed);
        }
    }
    j
}

fn points(plan: &Plan) -> Vec<OperatingPoint> {
    (0..plan.points.len()).map(|k| plan.points.get(k)).collect()
}

#[test]
fn without_switching_costs_the_plan_is_the_pointwise_best() {
    let mut rng = SplitMix64::new(7);
    for cc in [
        &[4.0, 5.5, 8.0][..],
        &[1.0, 1.5, 2.0, 3.0, 4.0, 5.5, 8.0, 11.0],
    ] {
        let pump = pump(cc);
        let control = DigitalController::new(&pump, 0.0).unwrap();
        let [q, p, dt] = demands(&pump, 400, &mut rng);
        let plan = schedule(
            &pump,
            &q,
            &p,
            &dt,
            &ScheduleOptions::default(),
            &NoSwitchingCost,
        )
        .unwrap();
        for k in 0..q.len() {
            let best = pump.best(q[k], p[k]).unwrap();
            let expected = if best.status.is_served() {
                best
            } else {
                control.decision(q[k], p[k], None).point
            };
            let mut got = plan.points.get(k);
            if got.combination != expected.combination {
                // An exact tie (equal displacements of like units): same point.
                assert_eq!(
                    got.combination.count_ones(),
                    expected.combination.count_ones()
                );
                got.combination = expected.combination;
            }
            assert_eq!(got, expected, "instant {k}");
        }
        let energy = |power: fn(&OperatingPoint) -> f64| -> f64 {
            points(&plan)
                .iter()
                .zip(&dt)
                .map(|(x, d)| power(x) * d)
                .sum()
        };
        assert_eq!(plan.energy_electrical, energy(|x| x.power_electrical));
        assert_eq!(plan.energy_in, energy(|x| x.power_in));
        assert_eq!(plan.cost, plan.energy_electrical);
        assert_eq!(plan.switching_energy, 0.0);
        assert_eq!(plan.time[1], dt[0]);
    }
}

/// The least objective over every plan through the instants' candidates.
fn exhaustive(
    pump: &DigitalPump,
    [q, p, dt]: &[Vec<f64>; 3],
    lambda: f64,
    cost: &impl SwitchingCost,
) -> f64 {
    let fallback = DigitalController::new(pump, 0.0).unwrap();
    let (cands, ends) = candidates_of(pump, &fallback, q, p);
    let mut lists = vec![];
    let mut from = 0;
    for &to in &ends {
        lists.push(cands[from..to as usize].to_vec());
        from = to as usize;
    }
    #[allow(clippy::too_many_arguments)]
    fn walk(
        k: usize,
        prev: Option<u32>,
        so_far: f64,
        lists: &[Vec<Candidate>],
        p: &[f64],
        dt: &[f64],
        lambda: f64,
        cost: &dyn Fn(u32, u32, f64, f64) -> f64,
    ) -> f64 {
        if k == lists.len() {
            return so_far;
        }
        let mut best = f64::INFINITY;
        for c in &lists[k] {
            let switch = match prev {
                Some(a) if a != c.mask => lambda + cost(a, c.mask, p[k], c.speed),
                _ => 0.0,
            };
            let v = so_far + c.power * dt[k] + switch;
            best = best.min(walk(k + 1, Some(c.mask), v, lists, p, dt, lambda, cost));
        }
        best
    }
    let f = |a: u32, b: u32, p: f64, w: f64| cost.cost(a, b, p, w);
    walk(0, None, 0.0, &lists, p, dt, lambda, &f)
}

#[test]
fn schedule_equals_the_exhaustive_search_on_small_cases() {
    let mut rng = SplitMix64::new(11);
    for case in 0..40 {
        let cc: &[f64] = if case % 2 == 0 {
            &[4.0, 8.0]
        } else {
            &[4.0, 5.5, 8.0]
        };
        let pump = pump(cc);
        let mut n = 6 + (rng.next_u64() % 5) as usize;
        let mut rows = demands(&pump, n, &mut rng);
        // Keep the search small: at most ~2 M plans.
        loop {
            let fallback = DigitalController::new(&pump, 0.0).unwrap();
            let (_, ends) = candidates_of(&pump, &fallback, &rows[0], &rows[1]);
            let mut plans = 1.0;
            let mut from = 0;
            for &to in &ends {
                plans *= (to - from) as f64;
                from = to;
            }
            if plans <= 2e6 || n == 6 {
                break;
            }
            n -= 1;
            rows.iter_mut().for_each(|r| r.truncate(n));
        }
        let lambda = [0.0, 0.3, 3.0, 30.0][case % 4];
        let masks = pump.all_units() as usize + 1;
        let (table, bound) = table_cost(masks, &mut rng, 2.0);
        let priced = Bounded {
            cost: move |a: u32, b: u32, p: f64, _w: f64| {
                table[a as usize * masks + b as usize] * p / 25e6
            },
            bound,
        };
        let opts = ScheduleOptions {
            commutation_penalty: lambda,
            prune: true,
        };
        let [q, p, dt] = &rows;
        let plan = schedule(&pump, q, p, dt, &opts, &NoSwitchingCost).unwrap();
        let best = exhaustive(&pump, &rows, lambda, &NoSwitchingCost);
        assert!(
            (plan.cost - best).abs() <= 1e-9 * best,
            "case {case}: {} vs {best}",
            plan.cost
        );
        let plan = schedule(&pump, q, p, dt, &opts, &priced).unwrap();
        let best = exhaustive(&pump, &rows, lambda, &priced);
        assert!(
            (plan.cost - best).abs() <= 1e-9 * best,
            "case {case} priced: {} vs {best}",
            plan.cost
        );
        let again = objective(&points(&plan), p, dt, lambda, &priced);
        assert!((again - plan.cost).abs() <= 1e-12 * again);
    }
}

#[test]
fn measured_costs_interpolate_fill_and_price_the_plan() {
    let pump = pump(&[4.0, 5.5, 8.0]);
    // One pair measured at three of four nodes of a 2 × 2 grid, its reverse at all.
    let nan = f64::NAN;
    let costs = MeasuredCosts::new(
        &pump,
        vec![10e6, 20e6],
        vec![1e-4, 3e-4],
        &[(0b001, 0b011), (0b011, 0b001)],
        &[vec![10.0, 30.0, 20.0, nan], vec![60.0, 60.0, 80.0, 100.0]],
    )
    .unwrap();
    // Bilinear inside; the missing node is the pair's mean (20 J).
    assert!((costs.energy(0b001, 0b011, 2e-4, 15e6) - 20.0).abs() < 1e-12);
    assert!((costs.energy(0b011, 0b001, 2e-4, 15e6) - 75.0).abs() < 1e-12);
    // Held at the edges; a pair never measured costs the mean of all (360/7 J).
    assert_eq!(costs.energy(0b011, 0b001, 9e-4, 30e6), 100.0);
    assert!((costs.energy(0b100, 0b110, 2e-4, 15e6) - 360.0 / 7.0).abs() < 1e-12);
    assert_eq!(costs.bound(10e6), 100.0);
    // The DP under these costs is the exhaustive search's optimum.
    let mut rng = SplitMix64::new(23);
    for lambda in [0.0, 5.0] {
        let rows = demands(&pump, 7, &mut rng);
        let [q, p, dt] = &rows;
        let opts = ScheduleOptions {
            commutation_penalty: lambda,
            prune: true,
        };
        let plan = schedule(&pump, q, p, dt, &opts, &costs).unwrap();
        let best = exhaustive(&pump, &rows, lambda, &costs);
        assert!(
            (plan.cost - best).abs() <= 1e-9 * best,
            "{} vs {best}",
            plan.cost
        );
    }
    let bad = |pairs: &[(u32, u32)], energies: &[Vec<f64>]| {
        MeasuredCosts::new(&pump, vec![1e6, 2e6], vec![1e-4, 2e-4], pairs, energies)
            .unwrap_err()
            .to_string()
    };
    assert!(bad(&[(1, 1)], &[vec![1.0; 4]]).starts_with("pairs[0]"));
    assert!(bad(&[(1, 16)], &[vec![1.0; 4]]).starts_with("pairs[0]"));
    assert!(bad(&[(1, 2)], &[vec![1.0; 3]]).starts_with("energies[0]"));
    assert!(bad(&[(1, 2)], &[vec![1.0, f64::INFINITY, 1.0, 1.0]]).starts_with("energies[0][1]"));
    // A switch measured to save energy (delivering less) is priced at zero.
    let gain = MeasuredCosts::new(
        &pump,
        vec![1e6, 2e6],
        vec![1e-4, 2e-4],
        &[(1, 2)],
        &[vec![-5.0; 4]],
    );
    assert_eq!(gain.unwrap().energy(1, 2, 1.5e-4, 1.5e6), 0.0);
}

#[test]
fn schedule_prunes_without_changing_the_plan() {
    let mut rng = SplitMix64::new(5);
    for case in 0..30 {
        let cc: &[f64] = match case % 3 {
            0 => &[4.0, 8.0],
            1 => &[4.0, 5.5, 8.0],
            _ => &[1.0, 2.0, 4.0, 5.5, 8.0],
        };
        let pump = pump(cc);
        let [q, p, dt] = demands(&pump, 300, &mut rng);
        let lambda = [0.0, 0.5, 5.0, 50.0, 500.0][case % 5];
        let masks = pump.all_units() as usize + 1;
        let (table, bound) = table_cost(masks, &mut rng, 3.0);
        let priced = Bounded {
            cost: move |a: u32, b: u32, _p: f64, w: f64| {
                table[a as usize * masks + b as usize] * (0.5 + 0.5 * (w / 200.0).min(1.0))
            },
            bound,
        };
        let run = |prune: bool, cost: &dyn Fn(&ScheduleOptions) -> Plan| {
            cost(&ScheduleOptions {
                commutation_penalty: lambda,
                prune,
            })
        };
        let zero = |o: &ScheduleOptions| schedule(&pump, &q, &p, &dt, o, &NoSwitchingCost).unwrap();
        let general = |o: &ScheduleOptions| {
            schedule(&pump, &q, &p, &dt, o, &|_: u32, _: u32, _: f64, _: f64| 0.0).unwrap()
        };
        let dear = |o: &ScheduleOptions| schedule(&pump, &q, &p, &dt, o, &priced).unwrap();
        assert_eq!(run(true, &zero), run(false, &zero), "case {case}");
        // The O(1) transitions of a zero cost and the general scan agree.
        assert_eq!(run(true, &zero), run(false, &general), "case {case}");
        assert_eq!(run(true, &dear), run(false, &dear), "case {case}");
    }
}

#[test]
fn schedule_never_costs_more_than_the_greedy_controller() {
    let mut rng = SplitMix64::new(3);
    let pump = pump(&[4.0, 5.5, 8.0]);
    let masks = pump.all_units() as usize + 1;
    let (table, bound) = table_cost(masks, &mut rng, 4.0);
    let priced = Bounded {
        cost: move |a: u32, b: u32, _p: f64, _w: f64| table[a as usize * masks + b as usize],
        bound,
    };
    for case in 0..12 {
        let [q, p, dt] = demands(&pump, 500, &mut rng);
        let lambda = [0.0, 1.0, 10.0, 100.0][case % 4];
        let opts = ScheduleOptions {
            commutation_penalty: lambda,
            prune: true,
        };
        let plans = [
            schedule(&pump, &q, &p, &dt, &opts, &NoSwitchingCost).unwrap(),
            schedule(&pump, &q, &p, &dt, &opts, &priced).unwrap(),
        ];
        for margin in [0.0, 0.01, 0.05, 0.3] {
            let mut greedy = DigitalController::new(&pump, margin).unwrap();
            let run: Vec<OperatingPoint> = (0..q.len())
                .map(|k| greedy.decide(q[k], p[k]).point)
                .collect();
            let free = objective(&run, &p, &dt, lambda, &NoSwitchingCost);
            assert!(
                plans[0].cost <= free * (1.0 + 1e-12),
                "{} > {free}",
                plans[0].cost
            );
            let dear = objective(&run, &p, &dt, lambda, &priced);
            assert!(
                plans[1].cost <= dear * (1.0 + 1e-12),
                "{} > {dear}",
                plans[1].cost
            );
        }
    }
}

#[test]
fn a_larger_penalty_never_commutes_more() {
    let spec = RandomCycleSpec {
        duration: 20.0,
        ..RandomCycleSpec::default()
    };
    let cycle = random_cycle(&spec, 2).unwrap();
    let pump = pump(&[4.0, 5.5, 8.0]);
    let mut last: Option<Plan> = None;
    for lambda in [0.0, 0.1, 0.5, 2.0, 5.0, 20.0, 100.0, 1e3, 1e5] {
        let opts = ScheduleOptions {
            commutation_penalty: lambda,
            prune: true,
        };
        let plan = schedule_cycle(
            &pump,
            &cycle,
            0.01,
            None,
            None,
            None,
            &opts,
            &NoSwitchingCost,
        )
        .unwrap();
        assert_eq!(plan.points.len(), cycle.instant_count(0.01));
        if let Some(prev) = &last {
            assert!(plan.commutations <= prev.commutations, "λ = {lambda}");
            assert!(
                plan.energy_electrical >= prev.energy_electrical * (1.0 - 1e-12),
                "λ = {lambda}"
            );
        }
        last = Some(plan);
    }
    // The cheapest plan at λ = 0 commutes; a huge penalty leaves only the forced ones
    // (in and out of standby, and where the combination cannot serve).
    let free = schedule_cycle(
        &pump,
        &cycle,
        0.01,
        None,
        None,
        None,
        &ScheduleOptions::default(),
        &NoSwitchingCost,
    )
    .unwrap();
    assert!(free.commutations > 2 * last.as_ref().unwrap().commutations);
}

#[test]
fn a_cycle_is_scheduled_at_its_control_instants() {
    let pump = pump(&[4.0, 5.5, 8.0]);
    let cycle = Cycle::new(
        vec![0.0, 0.05, 0.1, 0.125],
        vec![6.0 * LPM, 0.0, 20.0 * LPM, 20.0 * LPM],
        Interpolation::Step,
    )
    .unwrap();
    let plan = schedule_cycle(
        &pump,
        &cycle,
        0.01,
        Some(1e7),
        None,
        None,
        &ScheduleOptions::default(),
        &NoSwitchingCost,
    )
    .unwrap();
    assert_eq!(plan.points.len(), 13);
    assert!((plan.time[5] - 0.05).abs() < 1e-15);
    assert!((plan.dt[12] - 0.005).abs() < 1e-12);
    assert!((plan.dt.iter().sum::<f64>() - 0.125).abs() < 1e-12);
    assert_eq!(plan.points.combination[6], 0);
    // At the pressure the scorer's relief valve settles to for the demand.
    let relief = Load::relief(1e7).unwrap();
    let at = |q: f64| pump.best(q, relief.steady_pressure(q)).unwrap();
    assert_eq!(plan.points.get(2), at(6.0 * LPM));
    assert_eq!(plan.points.get(11), at(20.0 * LPM));
    // In and out of standby: two commutations.
    assert_eq!(plan.commutations, 2);
}

#[test]
fn bad_inputs_are_named() {
    let pump = pump(&[4.0, 8.0]);
    let (q, p, dt) = (vec![5.0 * LPM; 3], vec![1e7; 3], vec![0.01; 3]);
    let opts = |l: f64| ScheduleOptions {
        commutation_penalty: l,
        prune: true,
    };
    let err = |r: Result<Plan>| r.unwrap_err().to_string();
    let e = err(schedule(&pump, &q, &p, &dt, &opts(-1.0), &NoSwitchingCost));
    assert!(e.starts_with("commutation_penalty: must be >= 0"), "{e}");
    let e = err(schedule(
        &pump,
        &q,
        &p,
        &dt,
        &opts(f64::NAN),
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("commutation_penalty: must be finite"), "{e}");
    let e = err(schedule(
        &pump,
        &q,
        &p,
        &dt,
        &opts(f64::INFINITY),
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("commutation_penalty"), "{e}");
    let e = err(schedule(
        &pump,
        &[1e-4, f64::NAN],
        &[1e7; 2],
        &[0.01; 2],
        &opts(0.0),
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("q[1]"), "{e}");
    let e = err(schedule(
        &pump,
        &q,
        &[1e7, -1.0, 1e7],
        &dt,
        &opts(0.0),
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("p[1]"), "{e}");
    let e = err(schedule(
        &pump,
        &q,
        &p,
        &[0.01, 0.0, 0.01],
        &opts(0.0),
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("dt[1]: must be finite and > 0"), "{e}");
    let e = err(schedule(
        &pump,
        &q,
        &p,
        &dt[..2],
        &opts(0.0),
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("dt: length 2"), "{e}");
    // A cost that is negative, not finite, or beyond its own bound.
    let q = vec![5.0 * LPM, 9.0 * LPM, 5.0 * LPM, 0.0];
    let (p, dt) = (vec![1e7; 4], vec![0.01; 4]);
    for (c, what) in [
        (-1.0, "must be finite and >= 0"),
        (f64::NAN, "must be finite"),
        (9.0, "above the cost's own bound"),
    ] {
        let bad = Bounded {
            cost: move |_: u32, _: u32, _: f64, _: f64| c,
            bound: 5.0,
        };
        let e = err(schedule(&pump, &q, &p, &dt, &opts(0.0), &bad));
        assert!(e.starts_with("switching_cost:") && e.contains(what), "{e}");
    }
    let negative_bound = Bounded {
        cost: |_: u32, _: u32, _: f64, _: f64| 0.0,
        bound: -1.0,
    };
    let e = err(schedule(&pump, &q, &p, &dt, &opts(0.0), &negative_bound));
    assert!(e.starts_with("switching_cost:"), "{e}");
    // Cycles: the pump pressure from the cycle or given, not both, not neither.
    let flows = Cycle::new(vec![0.0, 1.0], vec![LPM * 5.0; 2], Interpolation::Step).unwrap();
    let d = ScheduleOptions::default();
    let e = err(schedule_cycle(
        &pump,
        &flows,
        0.01,
        None,
        None,
        None,
        &d,
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("load_pressure:"), "{e}");
    let e = err(schedule_cycle(
        &pump,
        &flows,
        0.0,
        Some(1e7),
        None,
        None,
        &d,
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("control_period:"), "{e}");
    let e = err(schedule_cycle(
        &pump,
        &flows,
        0.01,
        Some(-1.0),
        None,
        None,
        &d,
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("load_pressure:"), "{e}");
    let with = Cycle::with_pressures(
        vec![0.0, 1.0],
        vec![LPM; 2],
        vec![1e7; 2],
        Interpolation::Step,
    )
    .unwrap();
    let e = err(schedule_cycle(
        &pump,
        &with,
        0.01,
        Some(1e7),
        None,
        None,
        &d,
        &NoSwitchingCost,
    ));
    assert!(e.starts_with("load_pressure: the cycle gives"), "{e}");
    assert!(schedule(&pump, &[], &[], &[], &d, &NoSwitchingCost)
        .unwrap()
        .points
        .is_empty());
}

/// What the plan costs is what the scorer measures when it follows the plan, below the
/// pumps' minimum flow too (there the fallback oversupplies and the load's pressure
/// rises with the flow delivered; the plan priced those instants at the demanded flow's
/// pressure, 0.5–1.9 % below the scorer, before each hold was settled as the scorer
/// settles it), with and without a drive (shaft and electrical energy each).
#[test]
fn the_plan_costs_what_the_scorer_measures_following_it() {
    use crate::controller::{ControlSettings, Policy};
    use crate::score::score_digital;
    let units = vec![gear_unit(4.0), gear_unit(8.0)];
    let lpm = 1.0 / 60_000.0;
    // Down to 0.3 L/min: far below 4 cm³/rev at 500 rpm (about 1.9 L/min).
    let cycle = Cycle::new(
        vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
        vec![
            0.3 * lpm,
            6.0 * lpm,
            0.8 * lpm,
            12.0 * lpm,
            0.3 * lpm,
            0.3 * lpm,
        ],
        Interpolation::Step,
    )
    .unwrap();
    let times = vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
    let flows = vec![
        0.3 * lpm,
        6.0 * lpm,
        0.8 * lpm,
        12.0 * lpm,
        0.3 * lpm,
        0.3 * lpm,
    ];
    let sensing = Cycle::with_pressures(
        times,
        flows,
        vec![8e6, 12e6, 6e6, 15e6, 9e6, 9e6],
        Interpolation::Step,
    )
    .unwrap();
    let ls = Load::for_cycle(None, &sensing, None, None).unwrap();
    for drive in [None, Some(crate::fixtures::induction_drive())] {
        let pump = DigitalPump::new(units.clone(), DigitalPumpConfig::default())
            .unwrap()
            .with_drive(drive);
        let runs = [
            (&cycle, Load::relief(10e6).unwrap()),
            (&cycle, Load::relief(20e6).unwrap()),
            // Under load sensing an oversupply raises the pressure as (q/q_d)²: the
            // case the unsettled plan priced 0.5–1.9 % low.
            (&sensing, ls.clone()),
        ];
        for (cycle, load) in runs {
            let opts = ScheduleOptions::default();
            let plan = schedule_load(&pump, cycle, &load, 0.01, &opts, &NoSwitchingCost).unwrap();
            assert!(plan
                .points
                .status
                .contains(&(crate::point::Status::BelowMinimum as u8)));
            let follow = ControlSettings {
                policy: Policy::Follow {
                    times: plan.time.clone(),
                    masks: plan.points.combination.clone(),
                },
                ..ControlSettings::default()
            };
            let s = score_digital(&pump, cycle, &load, &follow).unwrap();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
            assert!(
                close(plan.energy_in, s.energy_in),
                "{} vs {}",
                plan.energy_in,
                s.energy_in
            );
            assert!(
                close(plan.energy_electrical, s.energy_electrical),
                "{} vs {}",
                plan.energy_electrical,
                s.energy_electrical
            );
            assert_eq!(plan.commutations, s.commutations);
        }
    }
}
