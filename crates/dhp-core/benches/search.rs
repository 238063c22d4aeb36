//! Operating-point search: one decision, and batches of 1 million, for the paper's three
//! units (N = 3, 7 combinations) and an eight-unit pump (N = 8, 255 combinations).
//!
//! Maps are Wilson-form losses on the grid the shipped catalog uses (17 speeds from 400
//! to 2000 rpm × 26 pressures from 0 to 250 bar), so the work per decision matches
//! `dhp.catalog` units. Run with `cargo bench` from the repository root.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dhp_core::{Axis, DigitalPump, DigitalPumpConfig, FixedUnit, Grid2};
use std::hint::black_box;

const RPM: f64 = std::f64::consts::PI / 30.0;
const CC_REV: f64 = 1e-6 / (2.0 * std::f64::consts::PI);

/// A gear unit of `cc` cm³/rev with laminar leakage and viscous + Coulomb drag.
fn gear_unit(cc: f64) -> FixedUnit {
    let d = cc * CC_REV;
    let speed = Axis::uniform("speed", 400.0 * RPM, 2000.0 * RPM, 17).unwrap();
    let pressure = Axis::uniform("pressure", 0.0, 25e6, 26).unwrap();
    let (mut leak, mut torque) = (vec![], vec![]);
    for &w in speed.nodes() {
        for &p in pressure.nodes() {
            leak.push(p / 0.026 * (6.8e-9 * d + 4.3e-15));
            torque.push(0.026 * w * (6.0e4 * d + 0.025) + p * 0.21 * d + 0.35);
        }
    }
    FixedUnit::new(
        d,
        Grid2::new("leak", speed.clone(), pressure.clone(), leak).unwrap(),
        Grid2::new("torque", speed, pressure, torque).unwrap(),
    )
    .unwrap()
}

/// Deterministic demands spread over the pump's range (a simple LCG, no extra crates).
fn demands(n: usize, q_max: f64) -> (Vec<f64>, Vec<f64>) {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let q = (0..n).map(|_| q_max * next()).collect();
    let p = (0..n).map(|_| 1e6 + 24e6 * next()).collect();
    (q, p)
}

fn pumps() -> Vec<(&'static str, DigitalPump, f64)> {
    let three = DigitalPump::new(
        [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
        DigitalPumpConfig::default(),
    )
    .unwrap();
    let eight = DigitalPump::new(
        [1.0, 1.5, 2.0, 3.0, 4.0, 5.5, 8.0, 11.0]
            .iter()
            .map(|&c| gear_unit(c))
            .collect(),
        DigitalPumpConfig::default(),
    )
    .unwrap();
    // q_max: what all units deliver at 1700 rpm (L/min → m³/s).
    vec![
        ("N3", three, 17.5 * 1.7 / 60e3 * 1.05),
        ("N8", eight, 36.0 * 1.7 / 60e3 * 1.05),
    ]
}

fn bench_search(c: &mut Criterion) {
    let mut group = c.benchmark_group("search");
    for (name, pump, q_max) in pumps() {
        let (q, p) = demands(1 << 20, q_max);
        group.throughput(Throughput::Elements(1));
        group.bench_function(BenchmarkId::new("best", name), |b| {
            let mut k = 0usize;
            b.iter(|| {
                k = (k + 1) & ((1 << 20) - 1);
                black_box(pump.best(black_box(q[k]), black_box(p[k])).unwrap())
            })
        });
        group.throughput(Throughput::Elements(q.len() as u64));
        group.sample_size(10);
        group.bench_function(BenchmarkId::new("best_many_1M", name), |b| {
            b.iter(|| black_box(pump.best_many(&q, &p).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_search);
criterion_main!(benches);
