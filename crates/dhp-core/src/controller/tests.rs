//! Tests of the controller: each status's command, the policies, and sequences (the
//! memory kept from one instant to the next, the batched pass equal to the serial one).

use super::*;
use crate::pump::DigitalPumpConfig;
use crate::unit::FixedUnit;

fn rpm(v: f64) -> f64 {
    v * std::f64::consts::PI / 30.0
}

/// Ideal 1 and 10 cm³/rev units over 1000–1200 rpm: a gap between the bands.
fn gapped() -> DigitalPump {
    let cc = 1e-6 / (2.0 * std::f64::consts::PI);
    let units = vec![
        FixedUnit::ideal(cc).unwrap(),
        FixedUnit::ideal(10.0 * cc).unwrap(),
    ];
    let config = DigitalPumpConfig {
        speed_min: rpm(1000.0),
        speed_max: rpm(1200.0),
        ..Default::default()
    };
    DigitalPump::new(units, config).unwrap()
}

#[test]
fn every_status_has_its_command() {
    let pump = gapped();
    let c = DigitalController::new(&pump, 0.01).unwrap();
    let lpm = 1.0 / 60_000.0;
    // Feasible: the engine's point.
    let d = c.decision(0.6 * lpm / 0.55, 1e7, None);
    assert_eq!(d.status(), Status::Feasible);
    assert_eq!(d.point.combination, 0b01);
    // Standby: all vented at the standby speed.
    let d = c.decision(0.0, 1e7, Some(0b10));
    assert_eq!((d.status(), d.point.combination), (Status::Standby, 0));
    // Below the least flow (1 L/min at 1000 rpm): the small unit at 1000 rpm.
    let d = c.decision(0.5 * lpm, 1e7, None);
    assert_eq!(d.status(), Status::BelowMinimum);
    assert_eq!(d.point.combination, 0b01);
    assert!((d.point.speed - rpm(1000.0)).abs() < 1e-12);
    assert!((d.point.flow - lpm).abs() < 1e-15);
    // In the gap (1.2–10 L/min): the large unit at 1000 rpm, 10 L/min.
    let d = c.decision(5.0 * lpm, 1e7, None);
    assert_eq!(d.status(), Status::Unreachable);
    assert_eq!(d.point.combination, 0b10);
    assert!((d.point.flow - 10.0 * lpm).abs() < 1e-12);
    // Above the most (13.2 L/min at 1200 rpm): everything at 1200 rpm.
    let d = c.decision(20.0 * lpm, 1e7, None);
    assert_eq!(d.status(), Status::AboveMaximum);
    assert_eq!(d.point.combination, 0b11);
    assert!((d.point.speed - rpm(1200.0)).abs() < 1e-12);
}

#[test]
fn the_margin_keeps_a_near_tie() {
    // Two equal ideal units: either serves alone; a third, double, also can.
    let cc = 1e-6 / (2.0 * std::f64::consts::PI);
    let units = [4.0, 4.0]
        .map(|d| FixedUnit::ideal(d * cc).unwrap())
        .to_vec();
    let pump = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
    let mut c = DigitalController::new(&pump, 0.05).unwrap();
    let q = 3.0 / 60_000.0;
    let first = c.decide(q, 1e7).point.combination;
    assert!(first == 0b01 || first == 0b10, "{first:#b}");
    // With the other unit running, an equally good one is no reason to switch.
    let other = first ^ 0b11;
    let kept = c.decision(q, 1e7, Some(other));
    assert_eq!(kept.point.combination, other);
    // Without a margin the engine's choice stands.
    let greedy = DigitalController::new(&pump, 0.0).unwrap();
    assert_eq!(
        greedy.decision(q, 1e7, Some(other)).point.combination,
        first
    );
    assert!(check_margin(1.0).is_err() && check_margin(f64::NAN).is_err());
    assert!(DigitalController::new(&pump, -0.1).is_err());
}

/// Gear-like units with leakage: 4, 5.5, 8 cm³/rev at 500–1700 rpm, so combinations
/// differ in power and a demand ramp makes the greedy policy switch.
fn three() -> DigitalPump {
    let units = [4.0, 5.5, 8.0]
        .iter()
        .map(|&d| crate::fixtures::gear_unit(d))
        .collect();
    DigitalPump::new(units, DigitalPumpConfig::default()).unwrap()
}

/// Runs `c` over a demand ramp at one decision per 10 ms; the masks chosen.
fn run(c: &mut DigitalController<'_>, demands: &[f64]) -> Vec<u32> {
    demands
        .iter()
        .enumerate()
        .map(|(k, &q)| {
            c.at_time(0.01 * k as f64);
            c.decide(q, 1e7).point.combination
        })
        .collect()
}

fn switches(masks: &[u32]) -> usize {
    masks.windows(2).filter(|w| w[0] != w[1]).count()
}

#[test]
fn policies_weigh_a_switch_as_they_say() {
    let pump = three();
    let lpm = 1.0 / 60_000.0;
    // A slow triangle of demand: 4 → 26 → 4 L/min over 4 s.
    let demands: Vec<f64> = (0..400)
        .map(|k| {
            let x = k as f64 / 200.0;
            lpm * (4.0 + 22.0 * if x < 1.0 { x } else { 2.0 - x })
        })
        .collect();
    let greedy0 = run(&mut DigitalController::new(&pump, 0.0).unwrap(), &demands);
    assert!(switches(&greedy0) >= 4, "{}", switches(&greedy0));
    // No cost: cost-aware is greedy without a margin.
    let free = Policy::CostAware {
        horizon: 1.0,
        switch_energy: 0.0,
    };
    let mut c = DigitalController::new(&pump, 0.0)
        .unwrap()
        .with_policy(free)
        .unwrap();
    assert_eq!(run(&mut c, &demands), greedy0);
    // A large cost: a combination is left only when it cannot serve.
    let dear = Policy::CostAware {
        horizon: 1.0,
        switch_energy: 1e9,
    };
    let mut c = DigitalController::new(&pump, 0.0)
        .unwrap()
        .with_policy(dear)
        .unwrap();
    let stubborn = run(&mut c, &demands);
    for (k, w) in stubborn.windows(2).enumerate() {
        if w[0] != w[1] {
            assert!(
                pump.serve_with(w[0], demands[k + 1], 1e7).is_none(),
                "step {k}"
            );
        }
    }
    assert!(switches(&stubborn) < switches(&greedy0));
    // A dwell longer than the run: the same, the first choice kept while it serves.
    let mut c = DigitalController::new(&pump, 0.0)
        .unwrap()
        .with_policy(Policy::MinDwell { dwell: 10.0 })
        .unwrap();
    assert_eq!(run(&mut c, &demands), stubborn);
    // A zero dwell is greedy.
    let mut c = DigitalController::new(&pump, 0.0)
        .unwrap()
        .with_policy(Policy::MinDwell { dwell: 0.0 })
        .unwrap();
    assert_eq!(run(&mut c, &demands), greedy0);
    // Between: no combination is left within 0.5 s of the switch to it while it serves.
    let mut c = DigitalController::new(&pump, 0.0)
        .unwrap()
        .with_policy(Policy::MinDwell { dwell: 0.5 })
        .unwrap();
    let dwelt = run(&mut c, &demands);
    let mut since = 0;
    for k in 1..dwelt.len() {
        if dwelt[k] != dwelt[k - 1] {
            let forced = pump.serve_with(dwelt[k - 1], demands[k], 1e7).is_none();
            assert!(
                forced || k - since >= 50,
                "switch at {k} after {}",
                k - since
            );
            since = k;
        }
    }
}

#[test]
fn a_plan_is_followed_where_it_can_serve() {
    let pump = three();
    let lpm = 1.0 / 60_000.0;
    let demands = vec![5.0 * lpm; 30];
    // The plan: 4 cm³ alone, then 5.5 alone, then both (all serve 5 L/min within
    // 500–1700 rpm).
    let plan = Policy::Follow {
        times: vec![0.0, 0.1, 0.2],
        masks: vec![0b001, 0b010, 0b011],
    };
    let mut c = DigitalController::new(&pump, 0.01)
        .unwrap()
        .with_policy(plan)
        .unwrap();
    let masks = run(&mut c, &demands);
    assert!(masks[..10].iter().all(|&m| m == 0b001), "{masks:?}");
    assert!(masks[10..20].iter().all(|&m| m == 0b010), "{masks:?}");
    assert!(masks[20..].iter().all(|&m| m == 0b011), "{masks:?}");
    // At a demand the planned combination cannot serve, the greedy decision.
    let plan = Policy::Follow {
        times: vec![0.0],
        masks: vec![0b001],
    };
    let mut c = DigitalController::new(&pump, 0.01)
        .unwrap()
        .with_policy(plan)
        .unwrap();
    c.at_time(0.0);
    let d = c.decide(25.0 * lpm, 1e7);
    assert_eq!(d.point, pump.best(25.0 * lpm, 1e7).unwrap());
}

#[test]
fn bad_policies_are_named() {
    let pump = three();
    let bad = |p: Policy| {
        DigitalController::new(&pump, 0.0)
            .unwrap()
            .with_policy(p)
            .err()
            .unwrap()
            .to_string()
    };
    assert!(bad(Policy::MinDwell { dwell: -1.0 }).starts_with("dwell:"));
    assert!(bad(Policy::MinDwell { dwell: f64::NAN }).starts_with("dwell:"));
    let e = bad(Policy::CostAware {
        horizon: 0.0,
        switch_energy: 1.0,
    });
    assert!(e.starts_with("horizon:"), "{e}");
    let e = bad(Policy::CostAware {
        horizon: 1.0,
        switch_energy: -1.0,
    });
    assert!(e.starts_with("switch_energy:"), "{e}");
    let e = bad(Policy::Follow {
        times: vec![0.0, 0.0],
        masks: vec![1, 2],
    });
    assert!(e.starts_with("plan.times[1]:"), "{e}");
    let e = bad(Policy::Follow {
        times: vec![0.0],
        masks: vec![0b1000],
    });
    assert!(e.starts_with("plan.masks[0]:"), "{e}");
    let e = bad(Policy::Follow {
        times: vec![0.0],
        masks: vec![],
    });
    assert!(e.starts_with("plan:"), "{e}");
}

mod sequence_tests {
    use super::*;
    use crate::pump::DigitalPumpConfig;

    #[test]
    fn a_sequence_keeps_the_controllers_memory() {
        let units = [4.0, 5.5, 8.0].map(crate::fixtures::gear_unit).to_vec();
        let pump = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
        // Demands hovering at a boundary: greedy without margin switches back and forth,
        // min_dwell holds its combination for the dwell.
        let lpm = 1.0 / 60_000.0;
        let q: Vec<f64> = (0..200)
            .map(|k| (3.6 + 0.3 * ((k % 7) as f64 / 6.0)) * lpm)
            .collect();
        let p = vec![8e6; q.len()];
        let count = |c: &PointColumns| c.combination.windows(2).filter(|w| w[0] != w[1]).count();
        let free = DigitalController::new(&pump, 0.0).unwrap();
        let alone = free.commanded_many(&q, &p).unwrap();
        let greedy = free.clone().commanded_sequence(&q, &p, 0.01).unwrap();
        assert_eq!(greedy.combination, alone.combination); // no margin: no memory effect
        let dwell = DigitalController::new(&pump, 0.0)
            .unwrap()
            .with_policy(Policy::MinDwell { dwell: 0.5 })
            .unwrap()
            .commanded_sequence(&q, &p, 0.01)
            .unwrap();
        assert!(count(&greedy) > 20, "{}", count(&greedy));
        // A combination that cannot serve the demand is left whatever the dwell, so
        // min_dwell still switches a few times: far fewer than greedy.
        assert!(
            4 * count(&dwell) < count(&greedy),
            "{} vs {}",
            count(&dwell),
            count(&greedy)
        );
        let bad = DigitalController::new(&pump, 0.0).unwrap();
        let e = bad.commanded_sequence(&q, &p[..3], 0.01).unwrap_err();
        assert!(e.to_string().starts_with("p: length"), "{e}");
    }
}

mod batched_sequence_tests {
    use super::*;
    use crate::cycle::synthetic::{random_cycle, RandomCycleSpec};
    use crate::pump::DigitalPumpConfig;

    /// The sequence decided one instant after the other, as the plant decides it.
    fn serial(mut controller: DigitalController<'_>, q: &[f64], p: &[f64]) -> PointColumns {
        (0..q.len())
            .map(|k| {
                controller.at_time(k as f64 * 0.01);
                controller.decide(q[k], p[k]).point
            })
            .collect()
    }

    #[test]
    fn the_batched_sequence_is_one_serial_pass() {
        let units = [4.0, 5.5, 8.0].map(crate::fixtures::gear_unit).to_vec();
        let pump = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
        // 200 s at 100 Hz: five batch tasks, flow and pressure moving several times a
        // second, pauses of standby.
        let spec = RandomCycleSpec {
            duration: 200.0,
            ..RandomCycleSpec::default()
        };
        let cycle = random_cycle(&spec, 7).unwrap();
        let n = cycle.instant_count(0.01);
        assert!(n > 4 * CHUNK, "{n}");
        let t: Vec<f64> = (0..n).map(|k| cycle.instant(k, 0.01)).collect();
        let q: Vec<f64> = t.iter().map(|&t| cycle.demand(t)).collect();
        let p: Vec<f64> = t.iter().map(|&t| cycle.pressure(t).unwrap()).collect();
        let plan = Policy::Follow {
            times: (0..400).map(|k| k as f64 * 0.5).collect(),
            masks: (0..400).map(|k| [0b011, 0b100, 0, 0b111][k % 4]).collect(),
        };
        let policies = [
            (0.01, Policy::Greedy),
            (0.05, Policy::Greedy),
            (0.0, Policy::MinDwell { dwell: 0.3 }),
            // Held longer than a task: the runs from no memory never agree with it.
            (0.0, Policy::MinDwell { dwell: 1e9 }),
            (
                0.0,
                Policy::CostAware {
                    horizon: 1.0,
                    switch_energy: 20.0,
                },
            ),
            (0.01, plan),
        ];
        let shortlisted = pump.clone();
        assert!(shortlisted.prepare_shortlist()); // the batch kernel's path
        for ((margin, policy), pump) in policies
            .iter()
            .cloned()
            .flat_map(|case| [(case.clone(), &pump), (case, &shortlisted)])
        {
            let controller = DigitalController::new(pump, margin)
                .unwrap()
                .with_policy(policy.clone())
                .unwrap();
            let batched = controller.clone().commanded_sequence(&q, &p, 0.01).unwrap();
            let one_by_one = serial(controller, &q, &p);
            let switches = batched.combination.windows(2).filter(|w| w[0] != w[1]);
            assert!(switches.count() > 20, "{policy:?}");
            // Equal decision for decision: combination, speed and every power.
            assert!(batched == one_by_one, "{policy:?}");
        }
    }
}

mod held_decision_tests {
    use super::*;
    use crate::cycle::synthetic::{random_cycle, RandomCycleSpec};
    use crate::fixtures::{gear_unit, induction_drive};
    use crate::pump::DigitalPumpConfig;

    /// Where the policy holds the running combination unless a combination beats it by
    /// a threshold, the controller asks the engine only for a winner below that
    /// threshold. Its decisions along a fast-varying sequence are those of the full
    /// search followed by the policy, to the bit (combination, speed, every power), on
    /// pumps of 3, 10 and 12 units, 8 with a drive, for every policy with a
    /// threshold and for those without one.
    #[test]
    fn asking_for_a_winner_below_the_threshold_decides_as_the_full_search() {
        let geometric = |n: i32| (0..n).map(|k| gear_unit(2.0 * 1.4f64.powi(k))).collect();
        let paper = [4.0, 5.5, 8.0].map(gear_unit).to_vec();
        let cases: [(Vec<FixedUnit>, bool, usize); 4] = [
            (paper, false, 3000),
            (geometric(10), false, 1500),
            (geometric(8), true, 300),
            (geometric(12), false, 600),
        ];
        let spec = RandomCycleSpec {
            duration: 30.0,
            ..RandomCycleSpec::default()
        };
        let cycle = random_cycle(&spec, 3).unwrap();
        let policies = [
            (0.01, Policy::Greedy),
            (0.05, Policy::Greedy),
            (0.0, Policy::Greedy), // no threshold: the full search
            (0.02, Policy::MinDwell { dwell: 0.3 }),
            (
                0.0,
                Policy::CostAware {
                    horizon: 1.0,
                    switch_energy: 20.0,
                },
            ),
        ];
        for (units, driven, instants) in cases {
            let n = units.len();
            let pump = DigitalPump::new(units, DigitalPumpConfig::default())
                .unwrap()
                .with_drive(driven.then(induction_drive));
            let t: Vec<f64> = (0..instants).map(|k| cycle.instant(k, 0.01)).collect();
            let q_max = t.iter().map(|&t| cycle.demand(t)).fold(0.0, f64::max);
            let scale = 0.9 * pump.max_flow() / q_max;
            for (margin, policy) in &policies {
                let controller = DigitalController::new(&pump, *margin)
                    .unwrap()
                    .with_policy(policy.clone())
                    .unwrap();
                let (mut fast, mut reference) = (controller.clone(), controller);
                let mut kept = 0;
                for (k, &t) in t.iter().enumerate() {
                    let (q, p) = (scale * cycle.demand(t), cycle.pressure(t).unwrap());
                    fast.at_time(t);
                    reference.at_time(t);
                    let before = fast.memory.current;
                    let a = fast.decide(q, p).point;
                    let best = pump.best_near(q, p, reference.memory.current);
                    let b = reference.decide_from(best, q, p).point;
                    assert!(a == b, "N = {n}, {policy:?}, instant {k}: {a:?} vs {b:?}");
                    kept += usize::from(
                        before == Some(a.combination) && best.combination != a.combination,
                    );
                }
                // The threshold decided something: instants where the controller held
                // a combination that was not the best.
                if *margin > 0.0 || matches!(policy, Policy::CostAware { .. }) {
                    assert!(kept > instants / 50, "N = {n}, {policy:?}: {kept} held");
                }
            }
        }
    }
}

#[test]
fn a_torque_limited_variable_pump_delivers_the_most_flow_within_the_limit() {
    // An ideal 28 cm³/rev unit at 1050 rpm on a drive limited to 96 N·m: at 25 MPa full
    // displacement needs 111 N·m, so a demand above ~86 % of the maximum is limited.
    // The command is the largest ε within the limit (p·ε·D = 96 N·m), not ε = 0.
    let d = 4.45e-6;
    let pump = VariableDisplacementPump::new(
        crate::unit::VariableUnit::ideal(d).unwrap(),
        rpm(1050.0),
        0.14,
    )
    .unwrap()
    .with_drive(Some(crate::fixtures::induction_drive()));
    let (p, limit) = (25e6, 96.0);
    let expected = limit / (p * d);
    for reference in [
        crate::pump::DisplacementReference::Compensated,
        crate::pump::DisplacementReference::Nominal,
    ] {
        let pump = pump.clone().with_reference(reference);
        let c = VariableController::new(&pump);
        for q in [0.95, 1.5].map(|share| share * rpm(1050.0) * d) {
            let point = c.decision(q, p).point;
            assert_eq!(point.status, Status::TorqueLimited, "{reference:?}, q {q}");
            assert!(point.torque <= limit, "{} N·m", point.torque);
            assert!(
                (point.displacement_fraction - expected).abs() < 1e-12,
                "{point:?}"
            );
            let flow = rpm(1050.0) * point.displacement_fraction * d;
            assert!(
                (point.flow - flow).abs() < 1e-15,
                "{} vs {flow}",
                point.flow
            );
        }
        // Within the limit the demand is served as before.
        let served = c.decision(0.5 * rpm(1050.0) * d, p).point;
        assert_eq!(served.status, Status::Feasible);
        assert!((served.displacement_fraction - 0.5).abs() < 1e-9);
    }
}
