//! Tests of the engine's answers where the demand is not served as asked: the
//! below-minimum and torque-limited commands and the unserved classification, each
//! against evaluating every combination.

use super::*;

/// By brute force at `p`: the least positive flow any combination delivers at the
/// lowest speed and the most any delivers at the highest.
fn flow_extremes(pump: &DigitalPump, p: f64) -> (f64, f64) {
    let (slow, fast) = pump.speed_span();
    let flows = |w: f64| {
        let combos = pump.table().combinations.iter();
        combos.map(move |c| pump.evaluate_unchecked(c, w, p).flow)
    };
    let least = flows(slow)
        .filter(|&f| f > 0.0)
        .fold(f64::INFINITY, f64::min);
    (least, flows(fast).fold(0.0, f64::max))
}

/// A gear-like unit of `cc` cm³/rev whose loss torque has the constant part `t0` N·m
/// and whose leakage is `leaky` times the others'.
fn frictional_unit(cc: f64, t0: f64, leaky: f64) -> FixedUnit {
    use crate::grid::{Axis, Grid2};
    let d = cc * 1e-6 / (2.0 * std::f64::consts::PI);
    let speed = Axis::uniform("speed", 40.0, 210.0, 9).unwrap();
    let pressure = Axis::uniform("pressure", 0.0, 25e6, 11).unwrap();
    let (mut leak, mut torque) = (vec![], vec![]);
    for &w in speed.nodes() {
        for &p in pressure.nodes() {
            leak.push(leaky * p * d * 1e-7);
            torque.push(t0 + 1e-3 * w + p * 0.15 * d);
        }
    }
    FixedUnit::new(
        d,
        Grid2::new("leakage", speed.clone(), pressure.clone(), leak).unwrap(),
        Grid2::new("torque_loss", speed, pressure, torque).unwrap(),
    )
    .unwrap()
}

/// Five units whose friction does not follow their size; with `leaky` > 1 the 3 and 9
/// cm³/rev ones leak `leaky` times as much as the others (so neither the least nor the
/// most flow follows displacement either).
fn uneven(leaky: f64) -> DigitalPump {
    let units = [
        (2.0, 2.0, 1.0),
        (3.0, 0.1, leaky),
        (4.5, 1.5, 1.0),
        (7.0, 0.2, 1.0),
        (9.0, 0.3, leaky),
    ]
    .map(|(cc, t0, leaks)| frictional_unit(cc, t0, leaks))
    .to_vec();
    DigitalPump::new(units, DigitalPumpConfig::default()).unwrap()
}

#[test]
fn the_least_power_delivering_is_the_best_of_every_evaluated_point() {
    // Brute force: every combination's full point at the speed, the least electrical
    // power among those delivering the demand (ties to fewer units) — bit for bit, on
    // the paper's three units, on ten, and on units whose friction does not follow
    // their size (a larger combination often takes less power than the first that
    // delivers, so the scan in displacement order must not end too early).
    let units = || PAPER.iter().map(|&d| lossy_unit(d)).collect::<Vec<_>>();
    let plain = DigitalPump::new(units(), DigitalPumpConfig::default()).unwrap();
    let ten = || geometric(10);
    let drive = crate::fixtures::induction_drive;
    for (pump, count) in [
        (plain, 3000),
        (driven(units()), 3000),
        (ten(), 400),
        (ten().with_drive(Some(drive())), 400),
        (uneven(1.0), 2000),
    ] {
        let slow = pump.speed_span().0;
        let q_max = pump.flow_range(0.0).unwrap().1;
        let mut found = 0;
        for (q, p) in demands(count, q_max) {
            let q = 0.2 * q; // around the lowest speed's flows
            let mut best: Option<OperatingPoint> = None;
            for c in &pump.table().combinations {
                let point = pump.evaluate_unchecked(c, slow, p);
                let better = best.is_none_or(|b| {
                    point.power_electrical < b.power_electrical
                        || (point.power_electrical == b.power_electrical
                            && point.active_units() < b.active_units())
                });
                if point.flow >= q && better {
                    best = Some(point);
                }
            }
            let fast = pump.least_power_delivering(q, slow, p);
            assert_eq!(fast, best, "q = {q:e}, p = {p:e}");
            found += usize::from(best.is_some());
        }
        assert!(found > count / 3, "{found}");
    }
}

#[test]
fn the_classification_finds_the_least_and_the_most_flow_exactly() {
    // Just below the least flow any combination delivers at the lowest speed, a demand
    // is below the minimum; just above the most at the highest, above the maximum; just
    // inside either, served. On units whose leakage and friction do not follow their
    // size, and on ten geometric ones (all delivering at the lowest speed, else a
    // combination that delivers nothing there serves less at a higher speed).
    for pump in [uneven(8.0), geometric(10)] {
        for k in 0..=25 {
            let p = k as f64 * 1e6;
            let (least, most) = flow_extremes(&pump, p);
            let status = |q: f64| pump.best_unchecked(q, p).status;
            assert_eq!(status(least * (1.0 - 1e-9)), Status::BelowMinimum, "{p:e}");
            assert!(status(least * (1.0 + 1e-9)).is_served(), "{p:e}");
            assert_eq!(status(most * (1.0 + 1e-9)), Status::AboveMaximum, "{p:e}");
            assert!(status(most * (1.0 - 1e-9)).is_served(), "{p:e}");
        }
    }
}

#[test]
fn unserved_demands_are_classified_as_every_combination_says() {
    // Above the maximum is decided from per-node maxima when it clearly is; the status
    // must be the one evaluating every combination at both ends of the speed range gives
    // (above the most any delivers first: at high pressure the small combinations
    // deliver nothing at the lowest speed, and a large demand is still too large).
    for pump in [
        geometric(10),
        DigitalPump::new(
            PAPER.iter().map(|&d| lossy_unit(d)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap(),
    ] {
        let q_max = pump.flow_range(0.0).unwrap().1;
        let mut seen = [0usize; 3];
        for (q, p) in demands(4000, q_max) {
            let status = pump.best_unchecked(q, p).status;
            if status.is_served() || q == 0.0 {
                continue;
            }
            let (least, most) = flow_extremes(&pump, p);
            let expected = if q > most {
                Status::AboveMaximum
            } else if q < least {
                Status::BelowMinimum
            } else {
                Status::Unreachable
            };
            assert_eq!(status, expected, "q {q:e}, p {p:e}");
            seen[[
                Status::BelowMinimum,
                Status::AboveMaximum,
                Status::Unreachable,
            ]
            .iter()
            .position(|&s| s == status)
            .unwrap()] += 1;
        }
        assert!(seen[1] > 50, "{seen:?}");
    }
}

#[test]
fn the_most_within_torque_is_the_first_best_of_a_full_scan() {
    // Brute force, as the controller's torque-limited fallback scanned before: every
    // combination (by displacement) at the lowest and highest speed and the map's
    // speeds between, the first point of most flow within the drive's torque limit —
    // bit for bit, on three and ten units with the induction drive.
    let drive = || Some(crate::fixtures::induction_drive());
    let paper = DigitalPump::new(
        PAPER.iter().map(|&d| lossy_unit(d)).collect(),
        DigitalPumpConfig::default(),
    )
    .unwrap()
    .with_drive(drive());
    for pump in [paper, geometric(10).with_drive(drive())] {
        let (slow, fast) = pump.speed_span();
        let nodes = pump.table().speed.nodes().iter().copied();
        let between: Vec<f64> = nodes.filter(|&w| w > slow && w < fast).collect();
        let limit = |w: f64| pump.drive().map_or(f64::INFINITY, |d| d.torque_max(w));
        let mut limited = 0;
        for k in 0..=60 {
            let p = k as f64 * 0.5e6;
            let mut expected: Option<OperatingPoint> = None;
            for c in &pump.table().combinations {
                for &w in [slow, fast].iter().chain(&between) {
                    let point = pump.evaluate_unchecked(c, w, p);
                    let more = expected.as_ref().is_none_or(|b| point.flow > b.flow);
                    if point.torque <= limit(w) && more {
                        expected = Some(point);
                    }
                }
            }
            let found = pump.most_within_torque(p);
            assert_eq!(found, expected, "p = {p:e}");
            let full = pump.table().find(pump.all_units()).unwrap();
            limited +=
                usize::from(found.is_some_and(|f| f.combination != full.mask || f.speed < fast));
        }
        assert!(limited >= 5, "{limited} pressures where the limit binds");
    }
}
