//! Writes the hand-made seed inputs to `seeds/<target>/` (run from `fuzz/`:
//! `cargo +nightly run --example write_seeds`). Each seed is a small valid input
//! that reaches the deep end of its target: a unit that builds, a pump that serves.

use dhp_fuzz::cycle::CycleInput;
use dhp_fuzz::map::{AxisSpec, Coord, MapInput, Row};
use dhp_fuzz::search::{GridSpec, SearchInput, UnitSpec};
use dhp_fuzz::Codec;
use std::path::Path;

const RPM: f64 = std::f64::consts::PI / 30.0;

fn write(target: &str, name: &str, input: &impl Codec) {
    let dir = Path::new("seeds").join(target);
    std::fs::create_dir_all(&dir).expect("seed folder");
    std::fs::write(dir.join(name), input.encode()).expect("seed file");
}

/// Digitised curves: leakage and loss torque at a few pressures (× fractions).
fn map_seed(variable: bool, clip: bool, from_data: bool) -> MapInput {
    let speeds: Vec<f64> = vec![100.0, 150.0, 200.0, 250.0];
    let pressures: Vec<f64> = vec![5e6, 1e7, 2e7];
    let fractions: Vec<f64> = vec![0.25, 1.0];
    let mut rows = vec![];
    for (k, _) in fractions
        .iter()
        .enumerate()
        .take(if variable { 2 } else { 1 })
    {
        for (j, &p) in pressures.iter().enumerate() {
            for (i, &s) in speeds.iter().enumerate() {
                rows.push(Row {
                    coords: [
                        Coord::Level(i as u8),
                        Coord::Level(j as u8),
                        Coord::Level(k as u8),
                    ],
                    leakage: (1e-12 * p * (1.0 + s / 400.0) * 1e9).round() / 1e9,
                    torque_loss: 0.3 + 0.004 * s + 1e-8 * p,
                });
            }
        }
    }
    let axes = if from_data {
        [
            AxisSpec::FromData { n: 5 },
            AxisSpec::FromData { n: 24 },
            AxisSpec::Nodes(vec![0.0, 0.5, 1.0]),
        ]
    } else {
        [
            AxisSpec::Uniform {
                start: 50.0,
                stop: 300.0,
                n: 8,
            },
            AxisSpec::Nodes(vec![0.0, 5e6, 1e7, 2e7, 3e7]),
            AxisSpec::Uniform {
                start: 0.0,
                stop: 1.0,
                n: 3,
            },
        ]
    };
    MapInput {
        variable,
        clip,
        zero_leak_at_no_pressure: true,
        smoothing: 0.01,
        displacement: 1e-6,
        axes,
        levels: [speeds, pressures, fractions],
        rows,
        probes: vec![
            [120.0, 7e6, 0.5],
            [0.0, 0.0, 0.0],
            [1e4, 1e9, 2.0],
            [-5.0, -1.0, -1.0],
        ],
    }
}

fn main() {
    write(
        "map_from_table",
        "fixed_curves",
        &map_seed(false, true, true),
    );
    write(
        "map_from_table",
        "fixed_given_axes",
        &map_seed(false, true, false),
    );
    // Raw fitted nodes (no clipping): the unit may be refused for round-off negatives.
    write(
        "map_from_table",
        "fixed_raw_nodes",
        &map_seed(false, false, false),
    );
    write(
        "map_from_table",
        "variable_layers",
        &map_seed(true, true, true),
    );
    // Scattered free points (no shared levels), one of them a duplicate.
    let mut scattered = map_seed(false, true, true);
    scattered.rows = (0..12)
        .map(|k| Row {
            coords: [
                Coord::Free(100.0 + 13.0 * (k % 5) as f64),
                Coord::Free(1e6 * (1 + (k * 7) % 11) as f64),
                Coord::Level(0),
            ],
            leakage: 1e-6 * (k % 3) as f64,
            torque_loss: 1.0 + 0.5 * (k % 4) as f64,
        })
        .collect();
    write("map_from_table", "fixed_scattered", &scattered);

    let paper = [6.36e-7, 8.75e-7, 1.27e-6];
    let grid = GridSpec {
        speed_from: 0.0,
        speed_span: 250.0,
        pressure_max: 3e7,
        speeds: 9,    // 2 + 9 % 7 = 4 nodes
        pressures: 3, // 5 nodes
        skew: 0,
    };
    let demands = vec![
        (1e-4, 1e7),
        (0.0, 5e6),
        (3e-5, 2e7),
        (1.0, 1e7),
        (f64::NAN, 1e7),
        (2e-4, -1.0),
    ];
    let base = SearchInput {
        grid: grid.clone(),
        units: paper
            .iter()
            .map(|&d| UnitSpec::Wilson {
                d,
                k: 2e-12,
                kw: 2.5e-3,
                t0: 0.3,
                c: 0.004,
                f: 0.08,
            })
            .collect(),
        speed_min: 500.0 * RPM,
        speed_max: 1700.0 * RPM,
        standby_speed: 1000.0 * RPM,
        vent_pressure: 0.0,
        speeds: None,
        demands: demands.clone(),
        evaluations: vec![(0b101, 100.0, 1e7), (0, 50.0, 0.0)],
        shortlist: false,
    };
    write("search", "paper_wilson", &base);
    let mut ideal = base.clone();
    ideal.units = paper.iter().map(|&d| UnitSpec::Ideal { d }).collect();
    write("search", "paper_ideal", &ideal);
    let mut discrete = base.clone();
    discrete.speeds = Some(vec![1000.0 * RPM, 1500.0 * RPM]);
    write("search", "paper_discrete", &discrete);
    let mut gears = base.clone();
    gears.units = [4u8, 7, 10, 15]
        .iter()
        .map(|&cc| UnitSpec::Gear { cc })
        .collect();
    write("search", "gears", &gears);
    let mut mixed = base.clone();
    mixed.units = vec![
        UnitSpec::Gear { cc: 3 },
        UnitSpec::OwnGrid {
            d: 1e-6,
            grid: GridSpec {
                skew: 100,
                speeds: 4,
                ..grid.clone()
            },
            leak: vec![0.0, 1e-6, 2e-6],
            torque: vec![0.5, 1.0],
        },
        UnitSpec::Table {
            d: 2e-6,
            leak: vec![0.0, 5e-7],
            torque: vec![0.4],
        },
    ];
    write("search", "mixed_grids", &mixed);
    let mut eight = base.clone();
    eight.units = (0..8)
        .map(|i| UnitSpec::Wilson {
            d: 1e-7 * (1 << i) as f64,
            k: 1e-12,
            kw: 0.0,
            t0: 0.1,
            c: 0.002,
            f: 0.05,
        })
        .collect();
    eight.demands = (1..12).map(|k| (2e-5 * k as f64, 2e6 * k as f64)).collect();
    write("search", "eight_units", &eight);
    // The shortlist is built for at most 2 units (see the target).
    let mut shortlisted = base.clone();
    shortlisted.units.truncate(2);
    shortlisted.shortlist = true;
    write("search", "two_units_shortlist", &shortlisted);

    write(
        "cycle",
        "steps",
        &CycleInput {
            linear: false,
            cumulative: false,
            times: vec![0.0, 1.0, 2.5, 6.0],
            flows: vec![1e-4, 0.0, 3e-4, 3e-4],
            probes: vec![-1.0, 0.5, 2.5, 10.0, f64::NAN],
        },
    );
    write(
        "cycle",
        "ramps",
        &CycleInput {
            linear: true,
            cumulative: true,
            times: vec![0.0, 2.0, 2.0, 5.0],
            flows: vec![0.0, 2e-4, 1e-4, 0.0],
            probes: vec![1.0, 3.0, 4.0, 100.0],
        },
    );
}
