//! Raw scattered loss tables through the core's map construction, as `dhp.maps.read`
//! drives it: axes, `gridfit::fit_grid`, `coverage::coverage`, `Grid2`/`Grid3` with
//! their coverage masks, `FixedUnit`/`VariableUnit`.
//!
//! Properties: nothing panics; every step returns Ok or a `CoreError`; a fit that
//! succeeds is finite; finite nodes always make a grid; the unit is refused exactly
//! for a bad displacement or a negative node; and a unit that is built interpolates
//! to finite, non-negative losses anywhere, inside or far outside its axes, with
//! efficiencies in [0, 1] and probes outside the axes flagged as extrapolated.
#![no_main]

use dhp_core::grid::Located;
use dhp_core::{coverage, gridfit, Axis, FixedUnit, Grid2, Grid3, VariableUnit};
use dhp_fuzz::map::{AxisSpec, Coord, MapInput, MAX_NODES_2D, MAX_NODES_3D};
use libfuzzer_sys::fuzz_target;

/// min and max, NaN if any value is NaN (as numpy's are).
fn range(v: &[f64]) -> (f64, f64) {
    if v.iter().any(|x| x.is_nan()) {
        return (f64::NAN, f64::NAN);
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo, hi)
}

fn build_axis(
    name: &str,
    spec: &AxisSpec,
    data: &[f64],
    from_zero: bool,
    cap: usize,
) -> Option<Axis> {
    let count = |n: u8| 2 + n as usize % (cap - 1);
    let axis = match spec {
        AxisSpec::FromData { n } => {
            if data.is_empty() {
                return None;
            }
            let (lo, hi) = range(data);
            Axis::uniform(name, if from_zero { 0.0 } else { lo }, hi, count(*n))
        }
        AxisSpec::Uniform { start, stop, n } => Axis::uniform(name, *start, *stop, count(*n)),
        AxisSpec::Nodes(v) => Axis::new(name, v[..v.len().min(cap)].to_vec()),
    };
    axis.ok()
}

fn check_located(axis: &Axis, x: f64, l: Located) {
    let n = axis.len();
    assert!(
        l.lower < n && l.upper < n,
        "located outside the axis: {l:?}"
    );
    if n > 1 {
        assert_eq!(l.upper, l.lower + 1, "{l:?}");
    }
    assert!((0.0..=1.0).contains(&l.weight), "weight {l:?} at {x}");
    assert_eq!(
        l.clamped,
        x < axis.min() || x > axis.max(),
        "clamp flag {l:?} at {x} on [{}, {}]",
        axis.min(),
        axis.max()
    );
}

/// `dhp.maps._fit_quantity`'s treatment of fitted nodes.
fn clip(nodes: &mut [f64], values: &[f64]) {
    let scale = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for v in nodes {
        if v.abs() <= 1e-6 * scale {
            *v = v.abs();
        }
        if *v < 0.0 {
            *v = 0.0;
        }
    }
}

struct Fitted {
    nodes: Vec<f64>,
    covered: Vec<bool>,
}

/// One quantity through fit and coverage; None when the core refuses the data.
fn fit(
    axes: &[Axis],
    coords: &[Vec<f64>],
    values: &[f64],
    extra: Option<(&[Vec<f64>], &[f64])>,
    smoothing: f64,
    do_clip: bool,
) -> Option<Fitted> {
    let n: usize = axes.iter().map(Axis::len).product();
    let refs: Vec<&[f64]> = coords.iter().map(|c| c.as_slice()).collect();
    // Coverage runs on the raw data whatever it holds: never a panic, one flag per node.
    let covered = coverage::coverage(axes, &refs);
    match &covered {
        Ok(c) => assert_eq!(c.len(), n),
        Err(_) => assert!(
            values.is_empty(),
            "coverage refused {} points",
            values.len()
        ),
    }
    let (fit_coords, fit_values): (Vec<Vec<f64>>, Vec<f64>) = match extra {
        None => (coords.to_vec(), values.to_vec()),
        Some((ec, ev)) => (
            coords
                .iter()
                .zip(ec)
                .map(|(c, e)| c.iter().chain(e).copied().collect())
                .collect(),
            values.iter().chain(ev).copied().collect(),
        ),
    };
    let fit_refs: Vec<&[f64]> = fit_coords.iter().map(|c| c.as_slice()).collect();
    let mut nodes = match gridfit::fit_grid(axes, &fit_refs, &fit_values, smoothing) {
        Ok(v) => v,
        Err(e) => {
            // Refusals say why; they are never empty.
            assert!(!e.to_string().is_empty());
            return None;
        }
    };
    assert_eq!(nodes.len(), n);
    if let Some(i) = nodes.iter().position(|v| !v.is_finite()) {
        panic!(
            "fit_grid returned Ok with node {i} = {} (smoothing {smoothing}, {} points)",
            nodes[i],
            fit_values.len()
        );
    }
    if do_clip {
        clip(&mut nodes, values);
    }
    Some(Fitted {
        nodes,
        covered: covered.ok()?,
    })
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

fn expect_unit_result<T>(result: &dhp_core::Result<T>, displacement: f64, maps: [&[f64]; 2]) {
    let valid = displacement.is_finite()
        && displacement > 0.0
        && displacement <= dhp_core::unit::MAX_DISPLACEMENT
        && maps
            .iter()
            .all(|m| m.iter().all(|&v| (0.0..=dhp_core::unit::MAX_LOSS).contains(&v)));
    assert_eq!(
        result.is_ok(),
        valid,
        "unit accepted = {}, expected {valid}",
        result.is_ok()
    );
}

fn check_fixed(unit: &FixedUnit, probes: &[[f64; 3]]) {
    let leak_max = max_abs(unit.leakage().values());
    let torque_max = max_abs(unit.torque_loss().values());
    let d = unit.displacement();
    for &[w, dp, _] in probes {
        if !(w.is_finite() && dp.is_finite()) {
            continue; // the maps take finite coordinates (callers check them)
        }
        for g in [unit.leakage(), unit.torque_loss()] {
            check_located(g.x(), w, g.x().locate(w));
            check_located(g.y(), dp, g.y().locate(dp));
            let outside =
                w < g.x().min() || w > g.x().max() || dp < g.y().min() || dp > g.y().max();
            if outside {
                assert!(
                    g.is_extrapolated(w, dp),
                    "({w}, {dp}) outside the axes but not extrapolated"
                );
            }
        }
        let l = unit.leakage_flow(w, dp);
        let t = unit.loss_torque(w, dp);
        assert!(
            l.is_finite() && l >= 0.0 && l <= leak_max * (1.0 + 1e-12),
            "leakage {l} at ({w}, {dp})"
        );
        assert!(
            t.is_finite() && t >= 0.0 && t <= torque_max * (1.0 + 1e-12),
            "torque loss {t} at ({w}, {dp})"
        );
        let _ = unit.is_extrapolated(w, dp);
        if (w * d).is_finite() && (dp * d).is_finite() && (dp * d + t).is_finite() {
            let e = unit.efficiency(w, dp);
            for (name, v) in [
                ("volumetric", e.volumetric),
                ("mechanical", e.mechanical),
                ("global", e.global),
            ] {
                assert!(
                    (0.0..=1.0).contains(&v),
                    "{name} efficiency {v} at ({w}, {dp})"
                );
            }
        }
    }
}

fn check_variable(unit: &VariableUnit, probes: &[[f64; 3]]) {
    let leak_max = max_abs(unit.leakage().values());
    let torque_max = max_abs(unit.torque_loss().values());
    for &[w, dp, eps] in probes {
        if !(w.is_finite() && dp.is_finite() && eps.is_finite()) {
            continue;
        }
        let l = unit.leakage_flow(w, dp, eps);
        let t = unit.loss_torque(w, dp, eps);
        assert!(
            l.is_finite() && l >= 0.0 && l <= leak_max * (1.0 + 1e-12),
            "leakage {l} at ({w}, {dp}, {eps})"
        );
        assert!(
            t.is_finite() && t >= 0.0 && t <= torque_max * (1.0 + 1e-12),
            "torque loss {t}"
        );
        let _ = unit.is_extrapolated(w, dp, eps);
        // A slice at one speed interpolates like the 3-D map there.
        let s = unit.leakage().slice_x(w);
        let v = s.eval(dp, eps);
        assert!(
            (v - l).abs() <= 1e-12 * leak_max.max(f64::MIN_POSITIVE) * 8.0,
            "slice {v} vs map {l}"
        );
        let d = eps * unit.max_displacement();
        if (w * d).is_finite() && (dp * d).is_finite() && (dp * d + t).is_finite() {
            let e = unit.efficiency(w, dp, eps);
            for v in [e.volumetric, e.mechanical, e.global] {
                assert!(
                    (0.0..=1.0).contains(&v),
                    "efficiency {v} at ({w}, {dp}, {eps})"
                );
            }
        }
    }
}

fuzz_target!(|input: MapInput| {
    let dims = if input.variable { 3 } else { 2 };
    let cap = if input.variable {
        MAX_NODES_3D
    } else {
        MAX_NODES_2D
    };
    // Resolve the rows' coordinates against the data levels.
    let mut coords: Vec<Vec<f64>> = vec![Vec::new(); dims];
    let (mut leak, mut torque) = (Vec::new(), Vec::new());
    for row in &input.rows {
        for d in 0..dims {
            coords[d].push(match row.coords[d] {
                Coord::Level(i) => {
                    let l = &input.levels[d];
                    if l.is_empty() {
                        0.0
                    } else {
                        l[i as usize % l.len()]
                    }
                }
                Coord::Free(v) => v,
            });
        }
        leak.push(row.leakage);
        torque.push(row.torque_loss);
    }
    let names = ["speed", "pressure", "fraction"];
    let mut axes = Vec::with_capacity(dims);
    for d in 0..dims {
        match build_axis(names[d], &input.axes[d], &coords[d], d == 1, cap) {
            Some(a) => axes.push(a),
            None => return,
        }
    }
    // dhp.maps' zero-leakage rows: Δp = 0 at every speed (× fraction) node.
    let mut zero_coords: Vec<Vec<f64>> = vec![Vec::new(); dims];
    if input.zero_leak_at_no_pressure {
        let fractions: Vec<f64> = if dims == 3 {
            axes[2].nodes().to_vec()
        } else {
            vec![0.0]
        };
        for &s in axes[0].nodes() {
            for &f in &fractions {
                zero_coords[0].push(s);
                zero_coords[1].push(0.0);
                if dims == 3 {
                    zero_coords[2].push(f);
                }
            }
        }
    }
    let zeros = vec![0.0; zero_coords[0].len()];
    let extra = input
        .zero_leak_at_no_pressure
        .then_some((zero_coords.as_slice(), zeros.as_slice()));
    let leak_fit = fit(&axes, &coords, &leak, extra, input.smoothing, input.clip);
    let torque_fit = fit(&axes, &coords, &torque, None, input.smoothing, input.clip);
    let (Some(lf), Some(tf)) = (leak_fit, torque_fit) else {
        return;
    };

    let dmax = input.displacement;
    if dims == 2 {
        let grid = |name: &str, f: &Fitted| {
            Grid2::new(name, axes[0].clone(), axes[1].clone(), f.nodes.clone())
                .expect("finite nodes of the right count make a grid")
                .with_coverage(f.covered.clone())
                .expect("one coverage flag per node")
        };
        let unit = FixedUnit::new(dmax, grid("leakage", &lf), grid("torque_loss", &tf));
        expect_unit_result(&unit, dmax, [&lf.nodes, &tf.nodes]);
        if let Ok(unit) = unit {
            check_fixed(&unit, &input.probes);
        }
    } else {
        let grid = |name: &str, f: &Fitted| {
            Grid3::new(
                name,
                axes[0].clone(),
                axes[1].clone(),
                axes[2].clone(),
                f.nodes.clone(),
            )
            .expect("finite nodes of the right count make a grid")
            .with_coverage(f.covered.clone())
            .expect("one coverage flag per node")
        };
        let unit = VariableUnit::new(dmax, grid("leakage", &lf), grid("torque_loss", &tf));
        expect_unit_result(&unit, dmax, [&lf.nodes, &tf.nodes]);
        if let Ok(unit) = unit {
            check_variable(&unit, &input.probes);
        }
    }
});
