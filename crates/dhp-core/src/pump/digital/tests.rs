//! Tests of the digital pump: the search against brute force and the shortlist against
//! the full search, bit for bit.

use super::*;
use crate::grid::{Axis, Grid2};

mod bounds;
mod fallbacks;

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
            standby_speed: low,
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
    let point = big.best(100.0, crate::demand::MAX_PRESSURE).unwrap();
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

/// Beyond the maps' data a point is flagged; more than twice past it, an error naming
/// the argument and the data's range (a unit mistake, not a question for the maps).
#[test]
fn extrapolation_is_flagged_and_far_beyond_is_an_error() {
    let units = [4.0, 5.5, 8.0].map(crate::fixtures::gear_unit).to_vec();
    let pump = DigitalPump::new(units.clone(), DigitalPumpConfig::default()).unwrap();
    let q = 10.0 / 60_000.0;
    // The catalog-style grid reaches 25 MPa and 2000 rpm.
    assert!(!pump.best(q, 20e6).unwrap().extrapolated);
    let beyond = pump.best(q, 30e6).unwrap();
    assert!(beyond.extrapolated && beyond.status == Status::Feasible);
    let err = pump.best(q, 60e6).unwrap_err().to_string();
    assert!(
        err.starts_with("p:") && err.contains("25.0000 MPa"),
        "{err}"
    );
    let batch = pump.best_many(&[q, q, q], &[1e7, 3e7, 4.9e7]).unwrap();
    assert_eq!(batch.extrapolated, vec![false, true, true]);
    let err = pump
        .best_many(&[q, q], &[1e7, 1e9])
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("p[1]:"), "{err}");
    // Speeds in rpm taken as rad/s (500–1700 "rad/s" = 4775–16234 rpm).
    let rpm_mistake = DigitalPumpConfig {
        speed_min: 500.0,
        speed_max: 1700.0,
        standby_speed: 1000.0,
        ..Default::default()
    };
    let err = DigitalPump::new(units.clone(), rpm_mistake)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("speed_min:") && err.contains("rpm"),
        "{err}"
    );
    // A standby speed outside the range is refused, not run.
    let standby = DigitalPumpConfig {
        standby_speed: 10.0,
        ..Default::default()
    };
    let err = DigitalPump::new(units.clone(), standby)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("standby_speed:"), "{err}");
    // A speed range reaching past the data (but within twice it) is flagged, not refused.
    let fast = DigitalPumpConfig {
        speed_max: 2500.0 * std::f64::consts::PI / 30.0,
        ..Default::default()
    };
    let fast = DigitalPump::new(units, fast).unwrap();
    let top = fast
        .best(fast.flow_range(1e7).unwrap().1 * 0.999, 1e7)
        .unwrap();
    assert!(top.extrapolated, "{top:?}");
    // Ideal units have no data: never extrapolated, no data limits.
    let ideal = ideal_pump();
    assert!(!ideal.best(1e-4, 5e8).unwrap().extrapolated);
}

fn driven(units: Vec<FixedUnit>) -> DigitalPump {
    DigitalPump::new(units, DigitalPumpConfig::default())
        .unwrap()
        .with_drive(Some(crate::fixtures::induction_drive()))
}

#[test]
fn with_a_drive_the_best_is_the_least_electrical_power_of_all_candidates() {
    // Brute force: every combination's point (speed solved, torque within the limit)
    // sorted by electrical power; the search must pick the first.
    let pump = driven(PAPER.iter().map(|&d| lossy_unit(d)).collect());
    let q_max = pump.flow_range(0.0).unwrap().1;
    let mut served = 0;
    for (q, p) in demands(3000, q_max) {
        let best = pump.best_unchecked(q, p);
        let all = pump.candidates(q, p).unwrap();
        match all.first() {
            None => assert!(!best.status.is_served(), "q = {q:e}, p = {p:e}: {best:?}"),
            Some(first) if q > 0.0 => {
                served += 1;
                assert_eq!(best.combination, first.combination, "q = {q:e}, p = {p:e}");
                let (e, f) = (best.power_electrical, first.power_electrical);
                assert!(
                    (e - f).abs() <= 1e-12 * f,
                    "q = {q:e}, p = {p:e}: {e} vs {f}"
                );
                let drive = pump.drive().unwrap();
                let loss = drive.loss_power(best.speed, best.torque);
                assert!((best.power_electrical - best.power_in - loss).abs() <= 1e-9 * e);
                assert!(best.torque <= drive.torque_max(best.speed));
            }
            Some(_) => {}
        }
    }
    assert!(served > 1000, "{served} served");
}

#[test]
fn the_drive_changes_the_best_choice() {
    // The drive's iron and windage losses grow with ω²: somewhere a larger combination
    // at a lower speed wins on electrical power although it loses on shaft power.
    let units: Vec<FixedUnit> = [4.0, 5.5, 8.0].map(crate::fixtures::gear_unit).to_vec();
    let shaft = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
    let wired = shaft
        .clone()
        .with_drive(Some(crate::fixtures::induction_drive()));
    let mut changed = 0;
    for k in 1..400 {
        let q = k as f64 * 1e-6;
        for p in [5e6, 10e6, 15e6] {
            let (a, b) = (shaft.best_unchecked(q, p), wired.best_unchecked(q, p));
            if !(a.status.is_served() && b.status.is_served()) || a.combination == b.combination {
                continue;
            }
            changed += 1;
            // Each is the better of the two by its own measure.
            let a_wired = wired.serve_with(a.combination, q, p).unwrap();
            let b_shaft = shaft.serve_with(b.combination, q, p).unwrap();
            assert!(b.power_electrical <= a_wired.power_electrical);
            assert!(a.power_in <= b_shaft.power_in);
        }
    }
    assert!(changed > 0, "the drive never changed the choice");
}

#[test]
fn past_the_torque_limit_the_demand_is_torque_limited() {
    // 8 cm³/rev alone at 25 MPa needs ~32 N·m of theoretical torque; a drive limited
    // to 20 N·m cannot hold it, a larger combination even less.
    use crate::drive::{Drive, TorqueLimit};
    let drive = crate::fixtures::induction_drive();
    let weak = Drive::new(
        drive.loss().clone(),
        TorqueLimit::constant(20.0).unwrap(),
        0.0,
        false,
    )
    .unwrap();
    let units: Vec<FixedUnit> = [4.0, 5.5, 8.0].map(crate::fixtures::gear_unit).to_vec();
    let pump = DigitalPump::new(units, DigitalPumpConfig::default())
        .unwrap()
        .with_drive(Some(weak));
    let q = 20.0 / 60_000.0;
    assert_eq!(pump.best_unchecked(q, 24e6).status, Status::TorqueLimited);
    let low = pump.best_unchecked(q, 5e6);
    assert_eq!(low.status, Status::Feasible);
    assert!(low.torque <= 20.0);
}

#[test]
fn shortlist_agrees_with_the_full_search_with_a_drive() {
    let units = [4.0, 5.5, 8.0].map(crate::fixtures::gear_unit).to_vec();
    assert_shortlist_agrees(driven(units), 100_000);
    let units = [1e-7, 1.5e-7, 2e-7, 3e-7, 4e-7, 6e-7, 8e-7, 1.2e-6]
        .iter()
        .map(|&d| lossy_unit(d))
        .collect();
    assert_shortlist_agrees(driven(units), 60_000);
}

/// Geometric units 2 cm³/rev × 1.4^k, k < n (issue 19's designs).
fn geometric(n: i32) -> DigitalPump {
    let units = (0..n)
        .map(|k| crate::fixtures::gear_unit(2.0 * 1.4f64.powi(k)))
        .collect();
    DigitalPump::new(units, DigitalPumpConfig::default()).unwrap()
}

#[test]
fn the_full_search_is_the_best_of_every_candidate_up_to_n12() {
    // Block bounds skip whole runs of combinations; the winner must stay the one of
    // brute force over every combination (speed solved, power compared).
    for (pump, points) in [(geometric(10), 400), (geometric(12), 150)] {
        let q_max = pump.flow_range(0.0).unwrap().1;
        for (q, p) in demands(points, q_max) {
            let best = pump.best_unchecked(q, p);
            let all = pump.candidates(q, p).unwrap();
            match all.first() {
                None => assert!(!best.status.is_served(), "q {q:e}, p {p:e}"),
                Some(first) if q > 0.0 => {
                    let (a, b) = (best.power_in, first.power_in);
                    assert!((a - b).abs() <= 1e-12 * b, "q {q:e}, p {p:e}: {a} vs {b}");
                    if best.combination != first.combination {
                        // A tie within 1e-12: fewer units, then the lower speed.
                        assert!((all[1].power_in - b).abs() <= 1e-12 * b);
                    }
                }
                Some(_) => {}
            }
        }
    }
}

#[test]
fn batches_in_sorted_order_answer_as_one_by_one() {
    // N = 8 and 10 below the shortlist's batch size: the batch visits the demands in
    // (pressure cell, flow) order and must give each its own point, in place.
    for pump in [geometric(8), geometric(10)] {
        let q_max = pump.flow_range(0.0).unwrap().1;
        let (q, p): (Vec<f64>, Vec<f64>) = demands(20_000, q_max).into_iter().unzip();
        let columns = pump.best_many(&q, &p).unwrap();
        for k in 0..q.len() {
            assert_eq!(columns.get(k), pump.best_unchecked(q[k], p[k]), "row {k}");
        }
        let mut bad = q.clone();
        bad[12_345] = f64::NAN;
        let e = pump.best_many(&bad, &p).unwrap_err();
        assert!(e.to_string().starts_with("q[12345]"), "{e}");
    }
}

#[test]
fn a_guess_at_the_winner_changes_nothing_but_the_work() {
    // Every guess — the winner, a neighbour, a poor one, one that cannot serve — gives
    // the point of the unguided search, bit for bit (N = 10 and 12, with and without a
    // drive).
    let driven12 = geometric(12).with_drive(Some(crate::fixtures::induction_drive()));
    for pump in [geometric(10), geometric(12), driven12] {
        let q_max = pump.flow_range(0.0).unwrap().1;
        let all = pump.all_units();
        let mut guided = 0;
        for (k, (q, p)) in demands(300, q_max).into_iter().enumerate() {
            let plain = pump.best_unchecked(q, p);
            let winner = plain.combination;
            let guesses = [
                winner,
                winner ^ 1,
                winner.rotate_left(1) & all,
                all,
                1,
                (k as u32).wrapping_mul(2_654_435_761) & all,
            ];
            for near in guesses {
                assert_eq!(
                    pump.best_near(q, p, Some(near)),
                    plain,
                    "q {q:e}, p {p:e}, {near:#b}"
                );
            }
            guided += usize::from(plain.status.is_served());
        }
        assert!(guided > 90, "{guided}");
    }
}
