//! The operating-point search of a digital pump: `DigitalPump::new` from 1–12 fuzzed
//! units (lossless, the fixtures' gear units, Wilson-form or raw tables on a shared or
//! an own grid) and settings, optionally with its shortlist built, then `best`,
//! `candidates`, `best_many`, `flow_range`, `evaluate` and `standby` on fuzzed demands
//! (NaN, ±inf and negatives included).
//!
//! Properties: nothing panics; invalid demands are refused with an error and valid
//! ones answered; a feasible point runs within the speed range (on a listed speed in
//! discrete mode), has efficiencies in [0, 1], > 0 under load, and its active units,
//! each evaluated on its own maps, deliver the demand (to 1e-9 of the size of the
//! flows involved in continuous mode, at least the demand in discrete mode); an
//! unserved point is all zeros; `best` matches the best of `candidates` in shaft
//! power, and `best_many` gives `best`'s answers (same status, power to 1e-9).
#![no_main]

use dhp_core::fixtures::gear_unit;
use dhp_core::pump::SpeedMode;
use dhp_core::{Axis, DigitalPump, DigitalPumpConfig, FixedUnit, Grid2, OperatingPoint, Status};
use dhp_fuzz::search::{GridSpec, SearchInput, UnitSpec, MAX_GRID_NODES};
use libfuzzer_sys::fuzz_target;
use std::sync::{Once, OnceLock};

/// `DHP_FUZZ_STRICT=1`: also fail on the known, reported issues exempted below (to
/// replay their reproducers in `fuzz/artifacts/search/`).
fn strict() -> bool {
    static STRICT: OnceLock<bool> = OnceLock::new();
    *STRICT.get_or_init(|| std::env::var_os("DHP_FUZZ_STRICT").is_some_and(|v| v != "0"))
}

/// Units with grids of their own only up to this many units (the combined table grows
/// as 2^N × the union grid), and the fixtures' 17×26 grid likewise.
const MAX_UNITS_OWN_GRID: usize = 4;
const MAX_UNITS_GEAR: usize = 6;
/// Building the shortlist is meant to pay off over 50 000 demands: it costs about a
/// second for 3 units and several for 8, too slow to fuzz beyond 2 units.
const MAX_UNITS_SHORTLIST: usize = 2;

fn axes(g: &GridSpec) -> Option<(Axis, Axis)> {
    let count = |n: u8| 2 + (n % (MAX_GRID_NODES - 1)) as usize;
    let (ns, np) = (count(g.speeds), count(g.pressures));
    let lo = g.speed_from.abs();
    let hi = lo + g.speed_span.abs();
    let mut s: Vec<f64> = (0..ns)
        .map(|i| lo + (hi - lo) * i as f64 / (ns - 1) as f64)
        .collect();
    let mut p: Vec<f64> = (0..np)
        .map(|j| g.pressure_max.abs() * j as f64 / (np - 1) as f64)
        .collect();
    if g.skew != 0 {
        // Pull interior nodes toward the lower neighbour by skew/256 of a step.
        let f = g.skew as f64 / 256.0;
        for v in [&mut s, &mut p] {
            let h = (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64;
            let last = v.len() - 1;
            for x in v.iter_mut().take(last).skip(1) {
                *x -= f * h * 0.9;
            }
        }
    }
    Some((Axis::new("speed", s).ok()?, Axis::new("pressure", p).ok()?))
}

fn table(s: &Axis, p: &Axis, values: &[f64]) -> Vec<f64> {
    let n = s.len() * p.len();
    if values.is_empty() {
        return vec![0.0; n];
    }
    (0..n).map(|k| values[k % values.len()].abs()).collect()
}

fn unit(
    spec: &UnitSpec,
    shared: Option<&(Axis, Axis)>,
    index: usize,
    count: usize,
) -> Option<FixedUnit> {
    let on_grid = |d: f64, s: &Axis, p: &Axis, leak: Vec<f64>, torque: Vec<f64>| {
        let l = Grid2::new("leakage", s.clone(), p.clone(), leak).ok()?;
        let t = Grid2::new("torque_loss", s.clone(), p.clone(), torque).ok()?;
        FixedUnit::new(d.abs(), l, t).ok()
    };
    match spec {
        UnitSpec::Ideal { d } => FixedUnit::ideal(d.abs()).ok(),
        UnitSpec::Gear { cc } if count <= MAX_UNITS_GEAR => {
            Some(gear_unit(1.0 + (*cc % 100) as f64))
        }
        UnitSpec::Gear { cc } => FixedUnit::ideal(1e-7 * (1.0 + *cc as f64)).ok(),
        UnitSpec::Wilson { d, k, kw, t0, c, f } => {
            let (s, p) = shared?;
            let (d, k, kw, t0, c, f) = (d.abs(), k.abs(), kw.abs(), t0.abs(), c.abs(), f.abs());
            let (mut leak, mut torque) = (vec![], vec![]);
            for &w in s.nodes() {
                for &dp in p.nodes() {
                    leak.push(k * dp * (1.0 + kw * w));
                    torque.push(t0 + c * w + f * dp * d);
                }
            }
            on_grid(d, s, p, leak, torque)
        }
        UnitSpec::Table { d, leak, torque } => {
            let (s, p) = shared?;
            on_grid(*d, s, p, table(s, p, leak), table(s, p, torque))
        }
        UnitSpec::OwnGrid {
            d,
            grid,
            leak,
            torque,
        } => {
            let own;
            let (s, p) = if index < MAX_UNITS_OWN_GRID {
                own = axes(grid)?;
                (&own.0, &own.1)
            } else {
                let (s, p) = shared?;
                (s, p)
            };
            on_grid(*d, s, p, table(s, p, leak), table(s, p, torque))
        }
    }
}

/// Magnitudes no pump has: beyond them f64 overflows (ω·D, p·D, summed losses) or
/// loses precision (subnormals), and the search's arithmetic is only checked for not
/// panicking and for refusing bad input. KNOWN (reported): there η_m = inf/inf = NaN,
/// the standby torque is NaN (inf·0 in the combined table), points of infinite power
/// are dropped so `best` may answer "unserved" (reproducers
/// artifacts/search/nan_efficiency_at_huge_pressure, continuous_unserved_when_power_overflows).
const EXTREME_ABOVE: f64 = 1e100;
const EXTREME_BELOW: f64 = 1e-100;

fn extreme(x: f64) -> bool {
    x != 0.0 && !(EXTREME_BELOW..=EXTREME_ABOVE).contains(&x.abs())
}

fn extreme_pump(pump: &DigitalPump) -> bool {
    let cfg = pump.config();
    let listed = cfg.speeds.iter().flatten().copied();
    let settings = [
        cfg.speed_min,
        cfg.speed_max,
        cfg.standby_speed,
        cfg.vent_pressure,
    ];
    pump.units().iter().any(|u| {
        extreme(u.displacement())
            || [u.leakage(), u.torque_loss()].iter().any(|g| {
                g.values().iter().any(|&v| extreme(v))
                    || g.x()
                        .nodes()
                        .iter()
                        .chain(g.y().nodes())
                        .any(|&v| extreme(v))
            })
    }) || settings.into_iter().chain(listed).any(extreme)
}

fn valid(q: f64, p: f64) -> bool {
    q.is_finite() && q >= 0.0 && p.is_finite() && p >= 0.0
}

/// Sum of the active units' own flows (each on its own maps) at `omega`, `p`; and the
/// size of the numbers that sum is made of: theoretical flow plus, per unit, the
/// largest leakage at the corners of its map cell and ω times the map's slope in ω
/// (rounding in the bilinear interpolation, in ω·D − L and in ω itself scales with
/// these, not with the demand).
fn delivered(pump: &DigitalPump, mask: u32, omega: f64, p: f64) -> (f64, f64) {
    let mut q = 0.0;
    let mut size = 0.0;
    for (i, u) in pump.units().iter().enumerate() {
        if mask & (1 << i) != 0 {
            q += u.flow(omega, p);
            let g = u.leakage();
            let (lx, ly) = (g.x().locate(omega), g.y().locate(p));
            let ny = g.y().len();
            let at = |a: usize, b: usize| g.values()[a * ny + b];
            let corner = [lx.lower, lx.upper]
                .iter()
                .flat_map(|&a| [ly.lower, ly.upper].map(|b| at(a, b)))
                .fold(0.0f64, f64::max);
            // A steep map turns the rounding of ω itself into flow: ω·|∂L/∂ω|, on the
            // cell and its neighbours (at a node the root may sit on either side).
            let xs = g.x().nodes();
            let slope_on = |i: usize| {
                if i + 1 >= xs.len() {
                    return 0.0;
                }
                [ly.lower, ly.upper]
                    .map(|b| (at(i + 1, b) - at(i, b)).abs() / (xs[i + 1] - xs[i]))
                    .into_iter()
                    .fold(0.0f64, f64::max)
            };
            let slope = [lx.lower.saturating_sub(1), lx.lower, lx.upper]
                .map(slope_on)
                .into_iter()
                .fold(0.0f64, f64::max);
            size += omega * u.displacement() + corner + omega * slope;
        }
    }
    (q, size)
}

fn check_served(pump: &DigitalPump, pt: &OperatingPoint, q: f64, p: f64, what: &str) {
    let n = pump.units().len();
    assert_eq!(pt.status, Status::Feasible, "{what}: {pt:?}");
    assert!(
        pt.combination != 0 && pt.combination < (1 << n),
        "{what}: mask {:#b}",
        pt.combination
    );
    check_flow_and_speed(pump, pt, q, p, what);
    if !(pt.torque.is_finite() && pt.power_in.is_finite()) && !strict() {
        // KNOWN (reported; reproducer artifacts/search/nan_efficiency_at_huge_pressure):
        // when p·D overflows, torque and power are inf and η_m = inf/inf = NaN. Only
        // the speed and the flow are checked then.
        return;
    }
    assert!(
        pt.torque.is_finite() && pt.power_in.is_finite(),
        "{what}: {pt:?}"
    );
    for (name, v) in [
        ("eta_v", pt.eta_v),
        ("eta_m", pt.eta_m),
        ("eta_g", pt.eta_g),
    ] {
        assert!(
            (0.0..=1.0).contains(&v),
            "{what}: {name} = {v} for q {q} p {p}: {pt:?}"
        );
    }
    assert_eq!(pt.eta_g, pt.eta_v * pt.eta_m, "{what}: {pt:?}");
    let d: f64 = (0..n)
        .filter(|i| pt.combination & (1 << i) != 0)
        .map(|i| pump.units()[i].displacement())
        .sum();
    // Under load both efficiencies are positive, unless the ratio itself underflows.
    if (p * d / pt.torque).is_normal() {
        assert!(
            pt.eta_m > 0.0,
            "{what}: η_m = 0 under load: q {q} p {p}: {pt:?}"
        );
    }
    if (pt.flow.min(q) / (pt.speed * d)).is_normal() {
        assert!(
            pt.eta_v > 0.0,
            "{what}: η_v = 0 under load: q {q} p {p}: {pt:?}"
        );
    }
}

/// The speed is allowed and the active units deliver the demand.
fn check_flow_and_speed(pump: &DigitalPump, pt: &OperatingPoint, q: f64, p: f64, what: &str) {
    let cfg = pump.config();
    let (flow, size) = delivered(pump, pt.combination, pt.speed, p);
    let tol = 1e-9 * q.max(size);
    if !(flow.is_finite() && size.is_finite() && pt.flow.is_finite()) && !strict() {
        // The overflow class below (ω·D beyond f64): flows do not compare.
        return;
    }
    match pump.mode() {
        SpeedMode::Continuous => {
            assert!(
                pt.speed >= cfg.speed_min && pt.speed <= cfg.speed_max,
                "{what}: speed {} outside [{}, {}]",
                pt.speed,
                cfg.speed_min,
                cfg.speed_max
            );
            assert!(
                (flow - q).abs() <= tol,
                "{what}: units deliver {flow} for demand {q} at p {p} (error {:e} of flows of size {size}): {pt:?}",
                (flow - q) / size
            );
            assert_eq!(pt.flow, q, "{what}: reported flow");
        }
        SpeedMode::Discrete(speeds) => {
            assert!(
                speeds.contains(&pt.speed),
                "{what}: speed {} not listed in {speeds:?}",
                pt.speed
            );
            assert!(
                flow >= q - tol,
                "{what}: units deliver {flow} < demand {q}: {pt:?}"
            );
            assert!(
                (pt.flow - flow).abs() <= tol,
                "{what}: reported flow {} vs units' {flow}",
                pt.flow
            );
        }
    }
}

fn check_unserved(pt: &OperatingPoint) {
    let zero = OperatingPoint::unserved(pt.status);
    assert_eq!(*pt, zero, "an unserved point carries numbers");
}

fuzz_target!(|input: SearchInput| {
    static ONE_THREAD: Once = Once::new();
    // One fuzz job means one core: keep best_many's rayon pool to one thread.
    ONE_THREAD.call_once(|| {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build_global();
    });

    let shared = axes(&input.grid);
    let count = input.units.len();
    let mut units = Vec::with_capacity(count);
    for (i, spec) in input.units.iter().enumerate() {
        match unit(spec, shared.as_ref(), i, count) {
            Some(u) => units.push(u),
            None => return,
        }
    }
    let config = DigitalPumpConfig {
        speed_min: input.speed_min,
        speed_max: input.speed_max,
        standby_speed: input.standby_speed,
        vent_pressure: input.vent_pressure,
        speeds: input.speeds.clone(),
    };
    let pump = match DigitalPump::new(units, config.clone()) {
        Ok(p) => p,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    assert!(
        (1..=12).contains(&count),
        "a pump of {count} units was built"
    );
    assert!(
        config.speed_min.is_finite()
            && config.speed_min > 0.0
            && config.speed_max > config.speed_min
    );
    assert_eq!(pump.combination_count(), (1 << count) - 1);

    if input.shortlist && count <= MAX_UNITS_SHORTLIST {
        // Continuous speed only; later searches then go through the shortlist.
        let used = pump.prepare_shortlist();
        assert!(!used || matches!(pump.mode(), SpeedMode::Continuous));
    }

    let pump_extreme = extreme_pump(&pump) && !strict();
    let out_there = |q: f64, p: f64| pump_extreme || (!strict() && (extreme(q) || extreme(p)));
    let standby = pump.standby();
    if !pump_extreme {
        assert!(
            standby.power_in.is_finite() && standby.power_in >= 0.0,
            "standby {standby:?}"
        );
    }
    assert_eq!(standby.speed, config.standby_speed);

    for &(q, p) in &input.demands {
        let ok = valid(q, p);
        let best = pump.best(q, p);
        let all = pump.candidates(q, p);
        assert_eq!(best.is_ok(), ok, "best({q}, {p}) = {best:?}");
        assert_eq!(all.is_ok(), ok, "candidates({q}, {p})");
        let range = pump.flow_range(p);
        assert_eq!(range.is_ok(), p.is_finite() && p >= 0.0, "flow_range({p})");
        if let Ok((lo, hi)) = range {
            assert!(
                lo.is_finite() && lo >= 0.0 && !hi.is_nan(),
                "flow_range({p}) = ({lo}, {hi})"
            );
        }
        let (Ok(best), Ok(all)) = (best, all) else {
            continue;
        };
        if out_there(q, p) {
            continue; // answered without a panic: all that is checked out there
        }
        if q == 0.0 {
            assert_eq!(best, standby);
            assert_eq!(all, vec![standby]);
            continue;
        }
        for c in &all {
            check_served(&pump, c, q, p, "candidate");
        }
        for w in all.windows(2) {
            assert!(w[0].power_in <= w[1].power_in, "candidates out of order");
        }
        match all.first() {
            None => {
                assert!(!best.status.is_served(), "best {best:?} but no candidate");
                check_unserved(&best);
            }
            Some(first) => {
                // (Discrete mode used to fail here: `best` pruned combinations to the
                // continuous band and missed larger ones serving at a listed speed;
                // fixed in d44f37b, reproducers artifacts/search/discrete_*.)
                let overflow = !(first.torque.is_finite() && first.power_in.is_finite());
                if overflow && !strict() {
                    // An overflowed candidate (see EXTREME_ABOVE) does not compare.
                    if !best.status.is_served() {
                        check_unserved(&best);
                    }
                    continue;
                }
                check_served(&pump, &best, q, p, "best");
                if !(first.power_in.is_finite() && best.power_in.is_finite()) && !strict() {
                    continue; // the overflow above: powers do not compare
                }
                let scale = first.power_in.abs().max(best.power_in.abs());
                assert!(
                    (best.power_in - first.power_in).abs() <= 1e-9 * scale,
                    "best {best:?} vs best candidate {first:?} (q {q}, p {p})"
                );
            }
        }
    }

    // The batch path: refused as a whole for any bad demand, else the same answers as
    // `best` (its own kernel, so equal up to rounding and ties).
    let (qs, ps): (Vec<f64>, Vec<f64>) = input.demands.iter().copied().unzip();
    let many = pump.best_many(&qs, &ps);
    assert_eq!(
        many.is_ok(),
        input.demands.iter().all(|&(q, p)| valid(q, p)),
        "best_many"
    );
    if let Ok(many) = many {
        assert_eq!(many.len(), qs.len());
        for k in 0..many.len() {
            let (pt, one) = (many.get(k), pump.best(qs[k], ps[k]).unwrap());
            if out_there(qs[k], ps[k]) {
                continue;
            }
            assert_eq!(
                pt.status, one.status,
                "best_many[{k}] {pt:?} vs best {one:?}"
            );
            match pt.status {
                Status::Feasible => {
                    check_served(&pump, &pt, qs[k], ps[k], "best_many");
                    if !(pt.power_in.is_finite() && one.power_in.is_finite()) && !strict() {
                        continue;
                    }
                    let scale = pt.power_in.abs().max(one.power_in.abs());
                    assert!(
                        (pt.power_in - one.power_in).abs() <= 1e-9 * scale,
                        "best_many[{k}] {pt:?} vs best {one:?}"
                    );
                }
                Status::Standby => assert_eq!(pt, one, "best_many[{k}]"),
                _ => check_unserved(&pt),
            }
        }
    }
    // Mismatched lengths are an error, not a panic.
    if !qs.is_empty() {
        assert!(pump.best_many(&qs, &ps[1..]).is_err());
    }

    for &(mask, omega, p) in &input.evaluations {
        let ok = omega.is_finite()
            && omega >= 0.0
            && p.is_finite()
            && p >= 0.0
            && (mask as u32) < (1 << count);
        let r = pump.evaluate(mask as u32, omega, p);
        assert_eq!(r.is_ok(), ok, "evaluate({mask:#b}, {omega}, {p}) = {r:?}");
    }
});
