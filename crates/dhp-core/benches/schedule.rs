//! The optimal schedule (issue 16): the DP over one hour of the synthetic fast-varying
//! cycle (`synthetic::random_cycle`, defaults but 3600 s: flow and pressure at 100 Hz,
//! seed 1) at a 10 ms control period, 360 000 instants, for the paper's three gear units
//! and for eight, with no switching cost and with a penalty of 5 J per commutation, and
//! with 5 J plus a bounded cost of 1 J per unit connected or released (the general
//! transitions).
//! Run with `cargo bench -p dhp-core --bench schedule` from the root.

use criterion::{criterion_group, criterion_main, Criterion};
use dhp_core::cycle::synthetic::{random_cycle, RandomCycleSpec};
use dhp_core::fixtures::gear_unit;
use dhp_core::schedule::{schedule_cycle, Bounded, NoSwitchingCost, ScheduleOptions};
use dhp_core::{DigitalPump, DigitalPumpConfig};
use std::hint::black_box;

fn pump(cc: &[f64]) -> DigitalPump {
    DigitalPump::new(
        cc.iter().map(|&c| gear_unit(c)).collect(),
        DigitalPumpConfig::default(),
    )
    .unwrap()
}

fn bench_schedule(c: &mut Criterion) {
    let spec = RandomCycleSpec {
        duration: 3600.0,
        ..RandomCycleSpec::default()
    };
    let cycle = random_cycle(&spec, 1).unwrap();
    let pumps = [
        ("N3", pump(&[4.0, 5.5, 8.0])),
        ("N8", pump(&[1.0, 1.5, 2.0, 3.0, 4.0, 5.5, 8.0, 11.0])),
    ];
    let mut group = c.benchmark_group("schedule");
    group.sample_size(10);
    for (name, pump) in &pumps {
        for lambda in [0.0, 5.0] {
            let opts = ScheduleOptions {
                commutation_penalty: lambda,
                prune: true,
            };
            let plan = schedule_cycle(
                pump,
                &cycle,
                0.01,
                None,
                None,
                None,
                &opts,
                &NoSwitchingCost,
            )
            .unwrap();
            eprintln!(
                "{name} λ = {lambda} J: {} instants, {} commutations, {:.1} kJ",
                plan.points.len(),
                plan.commutations,
                plan.energy_in / 1e3
            );
            group.bench_function(format!("1h_100Hz/{name}/lambda{lambda}"), |b| {
                b.iter(|| {
                    schedule_cycle(
                        black_box(pump),
                        &cycle,
                        0.01,
                        None,
                        None,
                        None,
                        &opts,
                        &NoSwitchingCost,
                    )
                    .unwrap()
                })
            });
        }
    }
    let per_unit = Bounded {
        cost: |a: u32, b: u32, _p: f64, _w: f64| (a ^ b).count_ones() as f64,
        bound: 8.0,
    };
    let opts = ScheduleOptions {
        commutation_penalty: 5.0,
        prune: true,
    };
    for (name, pump) in &pumps {
        let plan = schedule_cycle(pump, &cycle, 0.01, None, None, None, &opts, &per_unit).unwrap();
        eprintln!(
            "{name} λ = 5 J + 1 J/unit: {} commutations, {:.1} kJ, {:.1} kJ switching",
            plan.commutations,
            plan.energy_in / 1e3,
            plan.switching_energy / 1e3
        );
        group.bench_function(format!("1h_100Hz/{name}/lambda5_per_unit"), |b| {
            b.iter(|| {
                schedule_cycle(
                    black_box(pump),
                    &cycle,
                    0.01,
                    None,
                    None,
                    None,
                    &opts,
                    &per_unit,
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_schedule);
criterion_main!(benches);
