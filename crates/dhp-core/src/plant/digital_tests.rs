//! Tests of the digital pump's plant: conservation, control instants, efficiencies,
//! load sensing, the drive's dynamics, the stepper against the whole run.

mod runs {
    use super::super::*;
    use crate::controller::ControlSettings;
    use crate::cycle::Interpolation;
    use crate::fixtures::gear_unit;
    use crate::pump::DigitalPumpConfig;

    fn relief(p: f64) -> Load {
        Load::relief(p).unwrap()
    }

    #[test]
    fn energy_is_conserved_and_the_demand_is_tracked() {
        let pump = DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![0.0, 1.0, 2.5],
            vec![3.0 * lpm, 12.0 * lpm, 12.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let out = simulate_digital(
            &pump,
            &cycle,
            &relief(10e6),
            None,
            &SimulationOptions::default(),
        )
        .unwrap();
        let s = &out.summary;
        assert!(
            s.energy_balance_error().abs() < 1e-3,
            "{}",
            s.energy_balance_error()
        );
        assert!(s.commutations >= 1);
        let last = out.trace.flow.len() - 1;
        assert!((out.trace.flow[last] - 12.0 * lpm).abs() < 0.01 * 12.0 * lpm);
        // Samples every 10 ms from 0 to 2.5 s inclusive.
        assert_eq!(out.trace.t.len(), 251);
        assert!((s.time_by_status.iter().sum::<f64>() - 2.5).abs() < 1e-12);
        assert!(s.energy_useful <= s.energy_out * (1.0 + 1e-9));
    }

    /// The controller decides at start + k·period exactly: the instant meant for 6 s
    /// reads a step demand at its new value (accumulated instants fell at 5.99999 s and
    /// acted one period late).
    #[test]
    fn a_step_is_read_at_its_own_control_instant() {
        let pump = DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let lpm = 1.0 / 60_000.0;
        let cycle = Cycle::new(
            vec![5.5, 6.0, 7.0],
            vec![2.0 * lpm, 15.0 * lpm, 15.0 * lpm],
            Interpolation::Step,
        )
        .unwrap();
        let opts = SimulationOptions {
            output_period: 1e-3,
            ..Default::default()
        };
        let out = simulate_digital(&pump, &cycle, &relief(10e6), None, &opts).unwrap();
        let tr = &out.trace;
        let before = tr.active[0];
        let first_new = tr.active.iter().position(|&m| m != before).unwrap();
        // The sample at 6.000 s precedes the decision there; the next one follows it.
        assert!(
            (tr.t[first_new] - 6.001).abs() < 1e-9,
            "{}",
            tr.t[first_new]
        );
        // The commanded speed follows at the same instant.
        assert!(tr.speed[first_new] != tr.speed[first_new - 1]);
    }

    /// Efficiencies in the trace stay physical through commutations (the theoretical
    /// power is each unit's own, at its own outlet pressure).
    #[test]
    fn trace_efficiencies_stay_in_zero_one() {
        let pump = DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let lpm = 1.0 / 60_000.0;
        let levels = [2.0, 25.0, 5.0, 15.0, 2.0, 12.0, 0.0, 8.0];
        let times: Vec<f64> = (0..=levels.len()).map(|k| 0.5 * k as f64).collect();
        let mut flows: Vec<f64> = levels.iter().map(|q| q * lpm).collect();
        flows.push(flows[flows.len() - 1]);
        let cycle = Cycle::new(times, flows, Interpolation::Step).unwrap();
        let opts = SimulationOptions {
            output_period: 5e-4,
            ..Default::default()
        };
        for load in [10e6, 20e6] {
            let out = simulate_digital(&pump, &cycle, &relief(load), None, &opts).unwrap();
            let tr = &out.trace;
            assert!(out.summary.commutations >= 6);
            for (name, column) in [
                ("eta_v", &tr.eta_v),
                ("eta_m", &tr.eta_m),
                ("eta_g", &tr.eta_g),
                ("eta_system", &tr.eta_system),
            ] {
                for (k, &v) in column.iter().enumerate() {
                    assert!(
                        (0.0..=1.0).contains(&v),
                        "{name}[{k}] = {v} at {} s",
                        tr.t[k]
                    );
                }
            }
            // At the outlets the pump is at least as efficient as after the valves.
            let s = &out.summary;
            assert!(s.mean_eta_g > s.mean_eta_system);
            assert!(s.energy_pump_out > s.energy_out);
        }
    }

    /// A load-sensing load in steady windows: the system sits at the cycle's pressure,
    /// the pump delivers the demand, the energy balance closes with the metering loss
    /// and the actuators' work, and the metering loss is the margin times the flow.
    #[test]
    fn load_sensing_tracks_the_cycles_pressure_and_closes_the_balance() {
        let pump = DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let lpm = 1.0 / 60_000.0;
        // (flow L/min, pressure MPa) held for 2 s each.
        let levels = [(10.0, 12.0), (18.0, 20.0), (6.0, 5.0), (3.0, 1.5)];
        let times: Vec<f64> = (0..=levels.len()).map(|k| 2.0 * k as f64).collect();
        let mut flows: Vec<f64> = levels.iter().map(|l| l.0 * lpm).collect();
        let mut pressures: Vec<f64> = levels.iter().map(|l| l.1 * 1e6).collect();
        flows.push(flows[levels.len() - 1]);
        pressures.push(pressures[levels.len() - 1]);
        let cycle = Cycle::with_pressures(times, flows, pressures, Interpolation::Step).unwrap();
        let margin = 2e6;
        let load = Load::load_sensing_of(&CircuitParams::paper(1e7), margin, 25e6).unwrap();
        let out =
            simulate_digital(&pump, &cycle, &load, None, &SimulationOptions::default()).unwrap();
        let (s, tr) = (&out.summary, &out.trace);
        assert!(
            s.energy_balance_error().abs() < 1e-4,
            "{}",
            s.energy_balance_error()
        );
        assert!(s.energy_load > 0.0 && s.energy_metering > 0.0);
        // The safety valve stays shut (the pump is never far above the demand here).
        assert!(s.energy_relief < 1e-3 * s.energy_in, "{}", s.energy_relief);
        for (k, &(q, p)) in levels.iter().enumerate() {
            let window: Vec<usize> = (0..tr.t.len())
                .filter(|&j| tr.t[j] > 2.0 * k as f64 + 1.5 && tr.t[j] < 2.0 * (k + 1) as f64)
                .collect();
            let mean =
                |col: &[f64]| window.iter().map(|&j| col[j]).sum::<f64>() / window.len() as f64;
            let (ps, flow, metered) = (mean(&tr.pressure), mean(&tr.flow), mean(&tr.metering_flow));
            // The band: a flow error δ moves the pressure by about 2δ·Δ (Δ the metering
            // drop, min(margin, p_c)); the flow is held to 1 %, so 2 % of Δ.
            let drop = (p * 1e6).min(margin);
            assert!(
                (ps - p * 1e6).abs() < 0.02 * drop,
                "window {k}: {ps} Pa for {p} MPa"
            );
            assert!(
                (flow - q * lpm).abs() < 0.01 * q * lpm,
                "window {k}: {flow}"
            );
            assert!(
                (metered - q * lpm).abs() < 0.01 * q * lpm,
                "window {k}: {metered}"
            );
        }
        // A relief load refuses a cycle with pressures, and the other way round.
        let relief = Load::relief(10e6).unwrap();
        assert!(
            simulate_digital(&pump, &cycle, &relief, None, &SimulationOptions::default()).is_err()
        );
    }

    #[test]
    fn bad_options_are_errors() {
        let pump = DigitalPump::new(vec![gear_unit(4.0)], DigitalPumpConfig::default()).unwrap();
        let cycle = Cycle::new(vec![0.0, 1.0], vec![0.0, 0.0], Interpolation::Step).unwrap();
        let bad = SimulationOptions {
            control: ControlSettings {
                control_period: 0.0,
                ..Default::default()
            },
            ..Default::default()
        };
        assert!(simulate_digital(&pump, &cycle, &relief(10e6), None, &bad).is_err());
        assert!(Load::relief(-1.0).is_err());
    }
}

mod drive_tests {
    use super::super::*;
    use crate::cycle::Interpolation;
    use crate::fixtures::{gear_unit, induction_drive};
    use crate::pump::DigitalPumpConfig;

    fn driven() -> DigitalPump {
        DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap()
        .with_drive(Some(induction_drive()))
    }

    fn staircase() -> Cycle {
        let lpm = 1.0 / 60_000.0;
        Cycle::new(
            vec![0.0, 1.0, 2.0, 3.0, 4.0],
            vec![3.0 * lpm, 22.0 * lpm, 8.0 * lpm, 15.0 * lpm, 15.0 * lpm],
            Interpolation::Step,
        )
        .unwrap()
    }

    #[test]
    fn every_trace_column_has_a_sample_per_output_time() {
        let load = Load::relief(10e6).unwrap();
        let opts = SimulationOptions::default();
        let out = simulate_digital(&driven(), &staircase(), &load, None, &opts).unwrap();
        let n = out.trace.t.len();
        assert!(n > 10);
        for column in crate::plant::TRACE_COLUMNS {
            let len = match (column.values)(&out.trace) {
                crate::plant::Values::Real(v) => v.len(),
                crate::plant::Values::Mask(v) => v.len(),
                crate::plant::Values::Flag(v) => v.len(),
            };
            assert_eq!(len, n, "{}", column.name);
        }
    }

    #[test]
    fn both_balances_close_with_the_drive_dynamics() {
        // Hydraulic: shaft = pump + valves + relief + Δ stored. Drive: drawn − burnt =
        // shaft + drive loss + Δ kinetic. The speed follows each step's command.
        let load = Load::relief(10e6).unwrap();
        let opts = SimulationOptions::default();
        let out = simulate_digital(&driven(), &staircase(), &load, None, &opts).unwrap();
        let s = &out.summary;
        assert!(
            s.energy_balance_error().abs() < 1e-3,
            "{}",
            s.energy_balance_error()
        );
        assert!(
            s.drive_balance_error().abs() < 1e-4,
            "{}",
            s.drive_balance_error()
        );
        assert!(
            s.energy_electrical > s.energy_in * 1.02,
            "the drive loses something"
        );
        assert!(s.energy_drive_loss > 0.0);
        assert!(s.wire_to_oil_efficiency() < s.cycle_efficiency());
        // The 22 → 8 L/min step slows the shaft: with a non-regenerative drive, braking
        // energy is burnt (or the load alone slows it); either way it is booked.
        assert!(s.energy_brake >= 0.0);
        // Settled at the end on the demand and on the commanded speed.
        let last = out.trace.flow.len() - 1;
        let lpm = 1.0 / 60_000.0;
        assert!((out.trace.flow[last] - 15.0 * lpm).abs() < 0.01 * 15.0 * lpm);
    }

    #[test]
    fn an_ideal_source_with_a_drive_counts_its_losses_only() {
        let load = Load::relief(10e6).unwrap();
        let ideal = SimulationOptions {
            drive_dynamics: false,
            ..SimulationOptions::default()
        };
        let out = simulate_digital(&driven(), &staircase(), &load, None, &ideal).unwrap();
        let s = &out.summary;
        assert_eq!(s.energy_kinetic_change, 0.0);
        assert_eq!(s.energy_brake, 0.0);
        assert!(
            s.drive_balance_error().abs() < 1e-9,
            "{}",
            s.drive_balance_error()
        );
        // The same run without a drive has the same shaft energy: losses only.
        let bare = driven().with_drive(None);
        let plain = simulate_digital(&bare, &staircase(), &load, None, &ideal).unwrap();
        let rel = (plain.summary.energy_in - s.energy_in).abs() / s.energy_in;
        assert!(rel < 0.02, "shaft energy moved by {rel}");
        assert_eq!(plain.summary.energy_electrical, plain.summary.energy_in);
    }

    fn with_commutation(commutation: crate::controller::Commutation) -> SimulationOptions {
        let mut opts = SimulationOptions::default();
        opts.control.commutation = commutation;
        opts
    }

    #[test]
    fn a_coordinated_commutation_burns_nothing_in_the_brake_and_closes_both_balances() {
        // The staircase's 22 → 8 L/min step slows the shaft. Stepped, the speed loop
        // brakes at the torque limit and the non-regenerative drive burns that power;
        // coordinated, the reference ramps no faster than the pump's own torque brakes
        // the rotor, so (but for the loop's small overshoot) nothing is burnt.
        use crate::controller::Commutation;
        let load = Load::relief(10e6).unwrap();
        let run = |c| {
            simulate_digital(&driven(), &staircase(), &load, None, &with_commutation(c))
                .unwrap()
                .summary
        };
        let (stepped, coordinated) = (run(Commutation::Stepped), run(Commutation::Coordinated));
        assert!(stepped.energy_brake > 50.0, "{}", stepped.energy_brake);
        assert!(
            coordinated.energy_brake < 0.01 * stepped.energy_brake,
            "{} against {}",
            coordinated.energy_brake,
            stepped.energy_brake
        );
        for s in [&stepped, &coordinated] {
            assert!(
                s.energy_balance_error().abs() < 1e-3,
                "{}",
                s.energy_balance_error()
            );
            assert!(
                s.drive_balance_error().abs() < 1e-4,
                "{}",
                s.drive_balance_error()
            );
        }
    }

    #[test]
    fn a_coordinated_speed_change_waits_for_the_unit_that_connects() {
        // 3 → 22 L/min connects more units: their spools close after 30 ms and ~16 ms
        // of travel. Stepped, the speed drops at the decision while they are still
        // vented, so the pump falls short; coordinated, the speed waits for them.
        use crate::controller::Commutation;
        let load = Load::relief(10e6).unwrap();
        let bare = driven().with_drive(None);
        let run = |c| {
            simulate_digital(&bare, &staircase(), &load, None, &with_commutation(c))
                .unwrap()
                .summary
        };
        let (stepped, coordinated) = (run(Commutation::Stepped), run(Commutation::Coordinated));
        assert!(
            coordinated.shortfall() < stepped.shortfall(),
            "{} against {}",
            coordinated.shortfall(),
            stepped.shortfall()
        );
        assert_eq!(coordinated.commutations, stepped.commutations);
    }

    #[test]
    fn the_drive_s_duty_is_reported_and_agrees_with_the_scorer_s_when_steady() {
        // The motor's torque never exceeds the limit in the plant (the loop clamps it);
        // its RMS lies below its peak; on a staircase of 1 s holds the plant's RMS is
        // the scorer's plus what the speed steps add: each accelerates the rotor at up
        // to the 96 N·m limit for ~0.1 s, against ~27 N·m held (6 % here).
        use crate::duty::Rating;
        use crate::score::score_digital;
        let load = Load::relief(10e6).unwrap();
        let rated = driven();
        let drive = rated.drive().unwrap().clone();
        let rated = rated.with_drive(Some(
            drive.with_rating(Rating::new(Some(48.0), Some(154.0), Some(600.0)).unwrap()),
        ));
        // The paper's stepped speed: its steps accelerate the rotor at the limit.
        let opts = SimulationOptions {
            control: crate::controller::ControlSettings::paper(),
            ..SimulationOptions::default()
        };
        let plant = simulate_digital(&rated, &staircase(), &load, None, &opts)
            .unwrap()
            .summary;
        let quasi = score_digital(&rated, &staircase(), &load, &opts.control).unwrap();
        for s in [&plant, &quasi] {
            assert!(s.drive_torque_rms > 0.0 && s.drive_torque_rms <= s.drive_torque_peak);
            assert!(
                s.drive_peak_to_limit > 0.0 && s.drive_peak_to_limit <= 1.0 + 1e-9,
                "{}",
                s.drive_peak_to_limit
            );
            // A 4 s run in a 600 s window: the cycle repeated, its RMS.
            assert!(
                (s.drive_torque_thermal - s.drive_torque_rms).abs() < 1e-6 * s.drive_torque_rms
            );
        }
        let rel = (plant.drive_torque_rms - quasi.drive_torque_rms).abs() / quasi.drive_torque_rms;
        assert!(
            rel < 0.1,
            "plant {} against scorer {}",
            plant.drive_torque_rms,
            quasi.drive_torque_rms
        );
        // 22 L/min at 10 MPa needs ~40 N·m of the 48 rated: nothing above rated
        // quasi-statically; in the plant only while the rotor accelerates at a step (at
        // most ~0.1 s each of the four).
        assert_eq!(quasi.drive_time_above_rated, 0.0);
        assert!(
            plant.drive_time_above_rated > 0.0 && plant.drive_time_above_rated < 0.4,
            "{}",
            plant.drive_time_above_rated
        );
    }

    #[test]
    fn the_valve_travel_times_follow_the_second_order_step() {
        // First reaching 1: (π − acos ζ)/ω_d; early on, y ≈ (ω_n·t)²/2.
        let (wn, zeta) = (206.9, 0.7);
        let wd = wn * (1.0f64 - zeta * zeta).sqrt();
        let full = step_reaches(1.0, wn, zeta);
        assert!((full - (std::f64::consts::PI - zeta.acos()) / wd).abs() < 1e-15);
        assert!((full - 0.01588).abs() < 1e-4, "{full}");
        let small = step_reaches(1e-6, wn, zeta);
        let expected = (2e-6f64).sqrt() / wn;
        assert!(
            (small - expected).abs() < 1e-3 * expected,
            "{small} against {expected}"
        );
        assert_eq!(step_reaches(0.0, wn, zeta), 0.0);
    }

    #[test]
    fn motor_tau_and_drive_dynamics_exclude_each_other() {
        let load = Load::relief(10e6).unwrap();
        let opts = SimulationOptions {
            motor_tau: Some(0.05),
            ..SimulationOptions::default()
        };
        let err = simulate_digital(&driven(), &staircase(), &load, None, &opts).unwrap_err();
        assert!(err.to_string().starts_with("motor_tau"), "{err}");
    }
}

mod stepper_tests {
    use super::super::*;
    use crate::cycle::Interpolation;
    use crate::fixtures::{gear_unit, induction_drive};
    use crate::plant::Held;
    use crate::pump::DigitalPumpConfig;

    fn staircase() -> Cycle {
        let lpm = 1.0 / 60_000.0;
        let levels = [2.0, 25.0, 5.0, 15.0, 0.0, 8.0];
        let times: Vec<f64> = (0..=levels.len()).map(|k| 0.5 * k as f64).collect();
        let mut flows: Vec<f64> = levels.iter().map(|q| q * lpm).collect();
        flows.push(flows[flows.len() - 1]);
        Cycle::new(times, flows, Interpolation::Step).unwrap()
    }

    /// Advanced one control period at a time with the demand held from each instant,
    /// the plant is the whole run's to the last bit at every communication point.
    #[test]
    fn stepping_on_the_control_instants_is_the_whole_run() {
        let bare = DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let driven = bare.clone().with_drive(Some(induction_drive()));
        let cycle = staircase();
        let load = Load::relief(10e6).unwrap();
        for pump in [&bare, &driven] {
            let opts = SimulationOptions::default();
            let whole = simulate_digital(pump, &cycle, &load, None, &opts).unwrap();
            let held = |t: f64| Held {
                demand: cycle.demand(t),
                ..Held::default()
            };
            let mut plant =
                DigitalPlant::new(pump, &load, None, &opts, 0.0, 0.0, &held(0.0)).unwrap();
            let tr = &whole.trace;
            for k in 1..tr.t.len() {
                let inputs = held(tr.t[k - 1]);
                plant.advance_to(tr.t[k], &inputs).unwrap();
                let r = plant.reading();
                assert!((r.t - tr.t[k]).abs() <= 1e-12, "{} s", r.t);
                assert_eq!(r.pressure, tr.pressure[k], "at {} s", tr.t[k]);
                assert_eq!(r.flow, tr.flow[k], "at {} s", tr.t[k]);
                assert_eq!(r.speed, tr.speed[k]);
                assert_eq!(r.active, tr.active[k]);
                assert_eq!(r.eta_g, tr.eta_g[k]);
                assert_eq!(r.power_electrical, tr.power_electrical[k]);
            }
        }
    }

    /// A relief setting given as an input moves the system pressure; a bad one is an
    /// error naming it.
    #[test]
    fn the_relief_setting_is_an_input() {
        let pump = DigitalPump::new(
            [4.0, 5.5, 8.0].iter().map(|&c| gear_unit(c)).collect(),
            DigitalPumpConfig::default(),
        )
        .unwrap();
        let load = Load::relief(10e6).unwrap();
        let opts = SimulationOptions::default();
        let at = |p: f64| Held {
            demand: 10.0 / 60_000.0,
            pressure: None,
            relief_pressure: Some(p),
        };
        let mut plant = DigitalPlant::new(&pump, &load, None, &opts, 0.0, 0.0, &at(10e6)).unwrap();
        plant.advance_to(1.0, &at(10e6)).unwrap();
        let p10 = plant.reading().pressure;
        plant.advance_to(2.0, &at(15e6)).unwrap();
        let p15 = plant.reading().pressure;
        assert!((p10 - 10e6).abs() < 0.5e6, "{p10}");
        assert!((p15 - 15e6).abs() < 0.5e6, "{p15}");
        let err = plant.advance_to(2.5, &at(-1.0)).unwrap_err();
        assert!(err.to_string().starts_with("load_pressure"), "{err}");
    }
}

mod holding {
    use super::super::*;
    use crate::cycle::Interpolation;
    use crate::fixtures::gear_unit;
    use crate::pump::DigitalPumpConfig;

    /// Units resting vented are held out of the integration (most of an eight-unit
    /// pump's, on a staircase through its range) and that moves the run by less than
    /// its own reproducibility: the same decisions; energies within 2e-5 of the shaft
    /// energy (measured up to 5e-6; this run itself, without holding, moves by ±5e-6 of
    /// it between rtol 1e-8, 1e-9 and 1e-10, and by 9e-6 from the default rtol to 1e-7,
    /// so a change of rounding anywhere lands within that); the pressure trace within
    /// 5 kPa (measured 0.2–0.6 kPa; the default run's own error here is 3.4 kPa). Let
    /// back in at each commutation, the units deliver: with units never let back in
    /// the decisions differ.
    #[test]
    fn holding_resting_units_changes_nothing_but_the_work() {
        let units: Vec<_> = (0..8).map(|k| gear_unit(2.0 * 1.4f64.powi(k))).collect();
        let pump = DigitalPump::new(units, DigitalPumpConfig::default()).unwrap();
        let lpm = 1.0 / 60_000.0;
        let levels = [3.0, 40.0, 8.0, 25.0, 60.0, 12.0, 0.0, 30.0];
        let times: Vec<f64> = (0..=levels.len()).map(|k| 0.75 * k as f64).collect();
        let mut flows: Vec<f64> = levels.iter().map(|q| q * lpm).collect();
        flows.push(flows[flows.len() - 1]);
        let cycle = Cycle::new(times, flows, Interpolation::Step).unwrap();
        let load = Load::relief(10e6).unwrap();
        let opts = SimulationOptions::default();
        let run = |hold: bool| {
            let mut plant = DigitalPlant::new(&pump, &load, None, &opts, 0.0, 6.0, &cycle).unwrap();
            plant.hold_resting = hold;
            plant.limit_instants(cycle.instant_count(opts.control.control_period));
            let mut most_held = 0;
            for k in 1..=60 {
                plant.advance_to(0.1 * k as f64, &cycle).unwrap();
                most_held = most_held.max(plant.stepper.circuit.held.count_ones());
            }
            (plant.finish(&cycle), most_held)
        };
        let ((held, most_held), (free, never)) = (run(true), run(false));
        assert!(most_held >= 5, "{most_held} units held at most");
        assert_eq!(never, 0);
        let (a, b) = (&held.summary, &free.summary);
        assert!(a.commutations >= 6 && a.commutations == b.commutations);
        assert_eq!(held.trace.active, free.trace.active);
        let scale = b.energy_in;
        for (name, x, y) in [
            ("energy_in", a.energy_in, b.energy_in),
            ("energy_out", a.energy_out, b.energy_out),
            ("valve loss", a.energy_valve_loss, b.energy_valve_loss),
            ("pump loss", a.energy_pump_loss, b.energy_pump_loss),
        ] {
            assert!((x - y).abs() < 2e-5 * scale, "{name}: {x} vs {y}");
        }
        assert!(
            a.energy_balance_error().abs() < 1e-5,
            "{}",
            a.energy_balance_error()
        );
        let worst = held
            .trace
            .pressure
            .iter()
            .zip(&free.trace.pressure)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 5e3, "pressure traces differ by {worst} Pa");
        // About the same work for the integrator (2 984 against 2 946 steps here).
        assert!(held.steps > 0 && held.steps.abs_diff(free.steps) <= free.steps / 20);
    }
}
