//! Integrator choice for the digital pump's plant: diffsol (BDF, TR-BDF2, ESDIRK34 on
//! nalgebra) against dhp's own TR-BDF2, on the same right-hand side (dhp-core's
//! `DigitalCircuit`, 19 states for 3 units), the same finite-difference Jacobian and the
//! same tolerances.
//!
//! (a) fixed inputs: 2 s of settling from a perturbed start (a pure stiff ODE);
//! (b) the switched plant: the paper-like 60 s cycle's inputs as dhp's closed loop commands
//!     them (speed every 10 ms, valve spools after their dead times), recorded once and
//!     replayed open loop, so every solver integrates the same piecewise-constant inputs
//!     and must restart at each change.
//!
//! `cargo run --release -- [--runs N]` (N timed runs per configuration, interleaved;
//! medians reported).

mod run;
mod setup;
mod shared;

use dhp_core::plant::{simulate_digital, SimulationOptions};
use run::{run_diffsol, run_ours, DiffsolOpts, Method, Run, Task};
use shared::Shared;
use std::time::Instant;

struct Config<'a> {
    solver: String,
    rtol: f64,
    go: Box<dyn Fn() -> Result<Run, String> + 'a>,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// (RMS difference / mean reference, max |difference| in kPa).
fn accuracy(samples: &[f64], reference: &[f64]) -> (f64, f64) {
    assert_eq!(samples.len(), reference.len(), "sample counts differ");
    let n = samples.len() as f64;
    let mean = reference.iter().map(|p| p.abs()).sum::<f64>() / n;
    let mut sq = 0.0;
    let mut max: f64 = 0.0;
    for (a, b) in samples.iter().zip(reference) {
        sq += (a - b) * (a - b);
        max = max.max((a - b).abs());
    }
    ((sq / n).sqrt() / mean, max / 1e3)
}

fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.1e}")
    }
}

/// With `DIFFSOL_EVAL_DUMP=dir`, the sampled pressures of every run go to CSV files there.
fn dump(tag: &str, name: &str, rtol: f64, samples: &[f64]) {
    if let Ok(dir) = std::env::var("DIFFSOL_EVAL_DUMP") {
        let file = format!(
            "{dir}/{tag}_{}_{rtol:.0e}.csv",
            name.replace([' ', '+', '/'], "")
        );
        let text: String = samples.iter().map(|p| format!("{p}\n")).collect();
        std::fs::write(file, text).expect("dump");
    }
}

/// (method, project, Jacobian every 20 steps, also for the switched case)
const DIFFSOL_CONFIGS: [(Method, bool, bool, bool); 7] = [
    (Method::Bdf, false, false, true),
    (Method::TrBdf2, false, false, true),
    (Method::Esdirk34, false, false, true),
    (Method::TrBdf2, true, false, true),
    (Method::TrBdf2, true, true, true),
    (Method::Esdirk34, true, true, true),
    // Projection through `state_mut` restarts BDF at order 1 every time: far too slow
    // for the 60 s cycle, shown on the window only.
    (Method::Bdf, true, false, false),
];

fn run_case(tag: &str, title: &str, task: &Task, shared: &Shared, runs: usize) {
    println!("\n### {title}\n");
    // Tight references for the two models: with the end-stop projection (the plant as dhp
    // defines it) and without (what diffsol integrates when nothing projects). For each,
    // the first candidate that completes is the reference; the next cross-checks it.
    type Candidate = (&'static str, f64, f64, Option<(Method, bool)>);
    let projected: [Candidate; 5] = [
        ("dhp TR-BDF2", 1e-9, 1e-5, None),
        (
            "diffsol ESDIRK34 + proj + jac/20",
            1e-9,
            1e-5,
            Some((Method::Esdirk34, true)),
        ),
        ("dhp TR-BDF2", 1e-8, 1e-4, None),
        (
            "diffsol ESDIRK34 + proj + jac/20",
            1e-8,
            1e-4,
            Some((Method::Esdirk34, true)),
        ),
        ("dhp TR-BDF2", 1e-7, 1e-3, None),
    ];
    let unprojected: [Candidate; 3] = [
        (
            "diffsol ESDIRK34",
            1e-9,
            1e-5,
            Some((Method::Esdirk34, false)),
        ),
        ("diffsol BDF", 1e-9, 1e-5, Some((Method::Bdf, false))),
        (
            "diffsol ESDIRK34",
            1e-8,
            1e-4,
            Some((Method::Esdirk34, false)),
        ),
    ];
    let mut references = Vec::new();
    for (family, candidates) in [
        ("with projection (the plant)", &projected[..]),
        ("without projection", &unprojected[..]),
    ] {
        let mut found: Vec<(String, Run, f64)> = Vec::new();
        for &(name, rtol, scale, method) in candidates {
            if found.len() == 2 {
                break;
            }
            let t = Instant::now();
            let r = match method {
                None => run_ours(shared, task, rtol, scale),
                Some((method, project)) => run_diffsol(
                    shared,
                    task,
                    &DiffsolOpts {
                        method,
                        rtol,
                        atol_scale: scale,
                        project,
                        jac_steps: project.then_some(20),
                        max_steps: Some(1_000_000),
                    },
                ),
            };
            let label = format!("{name} at rtol {rtol:.0e}, atol × {scale:.0e}");
            match r {
                Ok(r) => found.push((label, r, t.elapsed().as_secs_f64())),
                Err(e) => println!("- Reference candidate {label} failed: {e}."),
            }
        }
        let reference = found[0].1.samples.clone();
        println!(
            "- Reference {family}: {} ({} steps, {:.2} s).",
            found[0].0, found[0].1.steps, found[0].2
        );
        if let Some((label, r, secs)) = found.get(1) {
            let (rms, max) = accuracy(&r.samples, &reference);
            println!(
                "  Cross-check: {label} ({} steps, {secs:.2} s) differs from it by RMS {} of \
                 mean pressure, max {max:.3} kPa.",
                r.steps,
                sci(rms),
            );
        }
        references.push(reference);
    }
    let (rms, max) = accuracy(&references[1], &references[0]);
    println!(
        "- The two models differ by RMS {} of mean pressure, max {max:.1} kPa.",
        sci(rms)
    );
    dump(tag, "reference", 0.0, &references[0]);
    dump(tag, "reference-unprojected", 0.0, &references[1]);
    println!();

    let mut configs: Vec<Config> = Vec::new();
    for rtol in [1e-4, 1e-6] {
        configs.push(Config {
            solver: "dhp TR-BDF2".into(),
            rtol,
            go: Box::new(move || run_ours(shared, task, rtol, 1.0)),
        });
        for (method, project, jac20, switched) in DIFFSOL_CONFIGS {
            if !switched && matches!(task, Task::Replay(_)) {
                continue;
            }
            let o = DiffsolOpts {
                method,
                rtol,
                atol_scale: 1.0,
                project,
                jac_steps: jac20.then_some(20),
                max_steps: None,
            };
            configs.push(Config {
                solver: format!(
                    "{}{}{}",
                    method.name(),
                    if project { " + proj" } else { "" },
                    if jac20 { " + jac/20" } else { "" }
                ),
                rtol,
                go: Box::new(move || run_diffsol(shared, task, &o)),
            });
        }
    }

    // One untimed run each (warm-up, and failures are reported, not timed).
    // Configurations slower than 3 s are timed once (the warm-up run).
    let mut warm = Vec::new();
    let mut results: Vec<Result<Run, String>> = configs
        .iter()
        .map(|c| {
            let t = Instant::now();
            let r = (c.go)();
            warm.push(t.elapsed().as_secs_f64() * 1e3);
            r
        })
        .collect();
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); configs.len()];
    for _ in 0..runs {
        for (i, c) in configs.iter().enumerate() {
            if results[i].is_err() || warm[i] > 3000.0 {
                continue;
            }
            let t = Instant::now();
            let r = (c.go)();
            times[i].push(t.elapsed().as_secs_f64() * 1e3);
            results[i] = r;
        }
    }

    println!(
        "| solver | rtol | median (min–max), ms | × dhp | steps | rejected: error / Newton | \
         rhs evals | Jacobians | LU | restarts (+ projections) | max end-stop excursion | \
         p error vs plant ref: RMS / mean, max kPa | vs unprojected ref |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut ours_median = f64::NAN;
    for (i, c) in configs.iter().enumerate() {
        match &results[i] {
            Ok(r) => {
                if times[i].is_empty() {
                    times[i].push(warm[i]);
                }
                let (lo, hi) = (
                    times[i].iter().cloned().fold(f64::INFINITY, f64::min),
                    times[i].iter().cloned().fold(0.0, f64::max),
                );
                let count = times[i].len();
                let med = median(&mut times[i]);
                if c.solver.starts_with("dhp") {
                    ours_median = med;
                }
                let (rms, max) = accuracy(&r.samples, &references[0]);
                let (rms_u, max_u) = accuracy(&r.samples, &references[1]);
                dump(tag, &c.solver, c.rtol, &r.samples);
                println!(
                    "| {} | {:.0e} | {} | {:.2} | {} | {} / {} | {} | {} | {} | {}{} | {} | {}, {:.1} | {}, {:.1} |",
                    c.solver,
                    c.rtol,
                    if count > 1 {
                        format!("{med:.2} ({lo:.2}–{hi:.2})")
                    } else {
                        format!("{med:.0} (1 run)")
                    },
                    med / ours_median,
                    r.steps,
                    r.error_fails,
                    r.newton_fails,
                    r.rhs,
                    r.jacobians,
                    r.lu.map(|x| x.to_string()).unwrap_or_else(|| "–".into()),
                    r.restarts,
                    if r.projections > 0 {
                        format!(" + {}", r.projections)
                    } else {
                        String::new()
                    },
                    if c.solver.starts_with("dhp") {
                        "0 (projected)".to_string()
                    } else {
                        sci(r.max_violation)
                    },
                    sci(rms),
                    max,
                    sci(rms_u),
                    max_u
                );
            }
            Err(e) => println!(
                "| {} | {:.0e} | failed: {} | | | | | | | | | | |",
                c.solver,
                c.rtol,
                e.replace('|', "/")
            ),
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs = args
        .iter()
        .position(|a| a == "--runs")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(7usize);

    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let pump = setup::paper_pump();
    let cycle = setup::paper_like_cycle();
    let opts = SimulationOptions::default();

    // The closed loop, for the schedule, and dhp's real driver for context.
    let (schedule, closed) = setup::record_schedule(&pump, &cycle, &opts.integrator);
    let mut sim_times = Vec::new();
    let mut sim = None;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        sim = Some(simulate_digital(&pump, &cycle, &dhp_core::load::Load::relief(setup::LOAD).unwrap(), None, &opts).unwrap());
        sim_times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let sim = sim.unwrap();
    let traced = &sim.trace.pressure[1..=closed.len()];
    let mismatch = closed
        .iter()
        .zip(traced)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("## diffsol {} against dhp's TR-BDF2\n", "0.19");
    println!(
        "simulate_digital, paper-like 60 s cycle at 10 MPa (closed loop, rtol 1e-4): median {:.1} ms \
         over {} runs, {} steps, {} commutations.",
        median(&mut sim_times),
        sim_times.len(),
        sim.steps,
        sim.summary.commutations
    );
    println!(
        "Recorded schedule: {} integration stops, {} with input changes (restarts), {} of them \
         valve-spool changes; its closed-loop pressure matches simulate_digital's trace to {:.1e} Pa.",
        schedule.stops.len(),
        schedule.restarts(),
        schedule.valve_changes(),
        mismatch
    );

    let shared = Shared::new(setup::circuit(&pump));
    let (wy0, winputs) = setup::window_start(&pump);
    if let Some(i) = args.iter().position(|a| a == "--debug-window") {
        // --debug-window METHOD(ours|bdf|trbdf2|esdirk34) RTOL PROJECT(0|1) FROM TO
        let task = Task::Window {
            y0: &wy0,
            inputs: &winputs,
            t_end: 2.0,
            dt: 1e-3,
        };
        let rtol: f64 = args[i + 2].parse().unwrap();
        let project = args[i + 3] == "1";
        let (from, to): (usize, usize) =
            (args[i + 4].parse().unwrap(), args[i + 5].parse().unwrap());
        let method = match args[i + 1].as_str() {
            "bdf" => Some(Method::Bdf),
            "trbdf2" => Some(Method::TrBdf2),
            "esdirk34" => Some(Method::Esdirk34),
            _ => None,
        };
        let r = match method {
            None => run_ours(&shared, &task, rtol, 1.0),
            Some(method) => run_diffsol(
                &shared,
                &task,
                &DiffsolOpts {
                    method,
                    rtol,
                    atol_scale: 1.0,
                    project,
                    jac_steps: std::env::var("DIFFSOL_JSTEPS")
                        .ok()
                        .and_then(|s| s.parse().ok()),
                    max_steps: None,
                },
            ),
        }
        .unwrap();
        for k in from..to {
            let s = &r.states[k - 1];
            let row: Vec<String> = s.iter().map(|v| format!("{v:11.4e}")).collect();
            println!("{:.3} {}", k as f64 * 1e-3, row.join(" "));
        }
        return;
    }
    let window = Task::Window {
        y0: &wy0,
        inputs: &winputs,
        t_end: 2.0,
        dt: 1e-3,
    };
    if only.as_deref() != Some("b") {
        run_case(
            "a",
            "(a) Fixed inputs: units 1+2 at 1500 rpm, 2 s settling from a perturbed start \
         (p sampled every 1 ms from each solver's interpolant)",
            &window,
            &shared,
            runs.max(5) * 3,
        );
    }
    let replay = Task::Replay(&schedule);
    if let Some(i) = args.iter().position(|a| a == "--debug-replay") {
        // --debug-replay METHOD(bdf|trbdf2|esdirk34) RTOL PROJECT(0|1): one run, counts only
        let method = match args[i + 1].as_str() {
            "bdf" => Method::Bdf,
            "trbdf2" => Method::TrBdf2,
            _ => Method::Esdirk34,
        };
        let o = DiffsolOpts {
            method,
            rtol: args[i + 2].parse().unwrap(),
            atol_scale: 1.0,
            project: args[i + 3] == "1",
            jac_steps: std::env::var("DIFFSOL_JSTEPS")
                .ok()
                .and_then(|s| s.parse().ok()),
            max_steps: None,
        };
        let t = Instant::now();
        let r = run_diffsol(&shared, &replay, &o).unwrap();
        println!(
            "{:.1} ms, {} steps, {} error / {} Newton fails, {} rhs, {} jac, {:?} LU",
            t.elapsed().as_secs_f64() * 1e3,
            r.steps,
            r.error_fails,
            r.newton_fails,
            r.rhs,
            r.jacobians,
            r.lu
        );
        return;
    }
    if only.as_deref() != Some("a") {
        run_case(
            "b",
            "(b) Switched: the 60 s cycle's recorded inputs, changed every 10 ms \
         (p sampled at the 6000 control instants)",
            &replay,
            &shared,
            runs,
        );
    }
}
