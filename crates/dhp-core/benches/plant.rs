//! Plant simulation: the paper-like 60 s cycle (2–25 L/min, long low-flow periods) with
//! full valve dynamics, for the digital pump (3 gear units) and the VDP, at 10 MPa; and
//! the synthetic fast-varying cycle (`synthetic::random_cycle` at its defaults: 100 s,
//! flow and pressure at 100 Hz, seed 1) against the load-sensing load (issue 15).
//! Wilson-form maps on the catalog's grid. Run with `cargo bench` from the root.

use criterion::{criterion_group, criterion_main, Criterion};
use dhp_core::cycle::load::Load;
use dhp_core::cycle::synthetic::{random_cycle, RandomCycleSpec};
use dhp_core::cycle::{Cycle, Interpolation};
use dhp_core::fixtures::gear_unit;
use dhp_core::plant::{simulate_digital, simulate_variable, SimulationOptions};
use dhp_core::{
    Axis, DigitalPump, DigitalPumpConfig, Grid3, VariableDisplacementPump, VariableUnit,
};
use std::hint::black_box;

const RPM: f64 = std::f64::consts::PI / 30.0;
const CC_REV: f64 = 1e-6 / (2.0 * std::f64::consts::PI);
const LPM: f64 = 1.0 / 60_000.0;
fn piston_unit() -> VariableUnit {
    let d = 28.0 * CC_REV;
    let s = Axis::uniform("speed", 700.0 * RPM, 1800.0 * RPM, 5).unwrap();
    let p = Axis::uniform("pressure", 0.0, 28e6, 15).unwrap();
    let f = Axis::uniform("fraction", 0.0, 1.0, 11).unwrap();
    let (mut leak, mut torque) = (vec![], vec![]);
    for &w in s.nodes() {
        for &pp in p.nodes() {
            for &e in f.nodes() {
                leak.push(pp / 0.026 * 7.5e-9 * d);
                torque.push(0.026 * w * 1.5e5 * d + pp * (0.004 + 0.011 * e) * d + 2.0);
            }
        }
    }
    VariableUnit::new(
        d,
        Grid3::new("leak", s.clone(), p.clone(), f.clone(), leak).unwrap(),
        Grid3::new("torque", s, p, f, torque).unwrap(),
    )
    .unwrap()
}

fn paper_like_cycle() -> Cycle {
    let steps = [
        2.0, 5.0, 2.0, 10.0, 15.0, 25.0, 2.0, 8.0, 20.0, 3.0, 12.0, 2.0,
    ];
    let starts = [
        0.0, 6.0, 10.0, 16.0, 20.0, 24.0, 28.0, 34.0, 38.0, 42.0, 48.0, 52.0,
    ];
    let mut times = starts.to_vec();
    times.push(60.0);
    let mut flows: Vec<f64> = steps.iter().map(|q| q * LPM).collect();
    flows.push(2.0 * LPM);
    Cycle::new(times, flows, Interpolation::Step).unwrap()
}

fn bench_plant(c: &mut Criterion) {
    let cycle = paper_like_cycle();
    let dhp = DigitalPump::new(
        [4.0, 5.5, 8.0].iter().map(|&cc| gear_unit(cc)).collect(),
        DigitalPumpConfig::default(),
    )
    .unwrap();
    let vdp = VariableDisplacementPump::new(piston_unit(), 1050.0 * RPM, 0.14).unwrap();
    let opts = SimulationOptions::default();
    let load = Load::relief(10e6).unwrap();
    let mut group = c.benchmark_group("plant_60s_cycle");
    group.sample_size(10);
    group.bench_function("dhp_10MPa", |b| {
        b.iter(|| black_box(simulate_digital(&dhp, &cycle, &load, None, &opts).unwrap()))
    });
    group.bench_function("vdp_10MPa", |b| {
        b.iter(|| black_box(simulate_variable(&vdp, &cycle, &load, None, &opts).unwrap()))
    });
    group.finish();

    // The fast-varying cycle: the speed changes at every 10 ms control instant.
    let random = random_cycle(&RandomCycleSpec::default(), 1).unwrap();
    let ls = Load::for_cycle(None, &random, None, None).unwrap();
    let mut group = c.benchmark_group("plant_random_100s");
    group.sample_size(10);
    group.bench_function("dhp_load_sensing", |b| {
        b.iter(|| black_box(simulate_digital(&dhp, &random, &ls, None, &opts).unwrap()))
    });
    group.bench_function("vdp_load_sensing", |b| {
        b.iter(|| black_box(simulate_variable(&vdp, &random, &ls, None, &opts).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench_plant);
criterion_main!(benches);
