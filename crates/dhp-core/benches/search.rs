//! Operating-point search: one decision, and batches of 1 million, for the paper's three
//! units (N = 3, 7 combinations) and an eight-unit pump (N = 8, 255 combinations).
//!
//! Maps are Wilson-form losses on the grid the shipped catalog uses (17 speeds from 400
//! to 2000 rpm × 26 pressures from 0 to 250 bar), so the work per decision matches
//! `dhp.catalog` units. Run with `cargo bench` from the repository root.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dhp_core::fixtures::gear_unit;
use dhp_core::{DigitalPump, DigitalPumpConfig};
use std::hint::black_box;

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
        // The first batch builds the shortlist; the bench measures the calls after it.
        pump.prepare_shortlist();
        group.bench_function(BenchmarkId::new("best_many_1M", name), |b| {
            b.iter(|| black_box(pump.best_many(&q, &p).unwrap()))
        });
        group.throughput(Throughput::Elements(1));
        group.sample_size(50);
        group.bench_function(BenchmarkId::new("best_shortlisted", name), |b| {
            let mut k = 0usize;
            b.iter(|| {
                k = (k + 1) & ((1 << 20) - 1);
                black_box(pump.best(black_box(q[k]), black_box(p[k])).unwrap())
            })
        });
        group.bench_function(BenchmarkId::new("build_shortlist", name), |b| {
            b.iter(|| black_box(pump.clone_without_shortlist().prepare_shortlist()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_search);
criterion_main!(benches);
