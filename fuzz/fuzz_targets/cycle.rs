//! Duty-cycle construction (`cycle::Cycle::new`) from fuzzed times and flows, and
//! reading the demand at fuzzed times.
//!
//! Properties: nothing panics; a cycle is accepted exactly when its points pair up,
//! number two or more, times are finite, >= 0 and strictly increasing and flows finite
//! and >= 0; the demand anywhere (NaN included) is a finite flow between the cycle's
//! least and greatest, equal to the point's own flow at each point time.
#![no_main]

use dhp_core::cycle::{Cycle, Interpolation};
use dhp_fuzz::cycle::CycleInput;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|input: CycleInput| {
    let times: Vec<f64> = if input.cumulative {
        let mut t = 0.0;
        input
            .times
            .iter()
            .map(|&dt| {
                t += dt;
                t
            })
            .collect()
    } else {
        input.times.clone()
    };
    let flows = input.flows.clone();
    let interp = if input.linear {
        Interpolation::Linear
    } else {
        Interpolation::Step
    };
    let valid = times.len() == flows.len()
        && times.len() >= 2
        && times.iter().all(|t| t.is_finite() && *t >= 0.0)
        && times.windows(2).all(|w| w[1] > w[0])
        && flows.iter().all(|q| q.is_finite() && *q >= 0.0);
    let cycle = Cycle::new(times.clone(), flows.clone(), interp);
    assert_eq!(cycle.is_ok(), valid, "{cycle:?}");
    let Ok(cycle) = cycle else { return };
    let lo = flows.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = flows.iter().copied().fold(0.0f64, f64::max);
    let mut probes = input.probes.clone();
    probes.extend_from_slice(&times);
    for &t in &probes {
        let q = cycle.demand(t);
        assert!(
            q.is_finite() && q >= lo * (1.0 - 1e-15) && q <= hi * (1.0 + 1e-15),
            "demand({t}) = {q} outside [{lo}, {hi}]"
        );
    }
    for (i, &t) in times.iter().enumerate() {
        assert_eq!(cycle.demand(t), flows[i], "demand at point {i}");
    }
    assert_eq!(cycle.start(), times[0]);
    assert_eq!(cycle.end(), times[times.len() - 1]);
});
