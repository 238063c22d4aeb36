//! The two tasks and the two drivers: dhp's TR-BDF2 and diffsol's solvers, on the same
//! counted right-hand side and finite-difference Jacobian.

use dhp_core::plant::arrow::ArrowLu;
use dhp_core::plant::digital_circuit::{DIGITAL_OFFSET, UNIT_STATES};
use dhp_core::plant::integrator::{Integrator, Settings, System};
use diffsol::{
    NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquationsImplicit, OdeSolverMethod,
    OdeSolverStopReason, Vector,
};

use crate::setup::{Inputs, Schedule, Stop};
use crate::shared::{OursSys, Shared};

type M = NalgebraMat<f64>;
type LS = NalgebraLU<f64>;

pub enum Task<'a> {
    /// Constant inputs from `y0`, sampled every `dt` by each solver's own interpolant.
    Window {
        y0: &'a [f64],
        inputs: &'a Inputs,
        t_end: f64,
        dt: f64,
    },
    /// The recorded closed-loop inputs replayed open loop; sampled at every control instant.
    Replay(&'a Schedule),
}

#[derive(Debug, Default, Clone)]
pub struct Run {
    pub samples: Vec<f64>,
    pub steps: usize,
    /// Steps rejected by the error test.
    pub error_fails: usize,
    /// Step attempts whose Newton iteration failed.
    pub newton_fails: usize,
    pub rhs: usize,
    pub jacobians: usize,
    /// LU factorisations (diffsol's `number_of_linear_solver_setups`); not counted by dhp.
    pub lu: Option<usize>,
    /// Input changes the solver was restarted / re-initialised for.
    pub restarts: usize,
    /// Extra restarts for projecting a state back inside its end stops (diffsol + proj).
    pub projections: usize,
    /// Largest excursion of a bounded state (relief opening as a share of its stroke,
    /// spools and check valves in [0, 1]) seen at a step end; dhp projects every step.
    pub max_violation: f64,
    /// Full interpolated states at the window's sample times (debugging; only when
    /// `DIFFSOL_EVAL_STATES` is set).
    pub states: Vec<Vec<f64>>,
}

fn keep_states() -> bool {
    std::env::var_os("DIFFSOL_EVAL_STATES").is_some()
}

fn apply_stop(shared: &Shared, stop: &Stop) {
    {
        let mut c = shared.circuit.borrow_mut();
        for &(unit, reference, wn) in &stop.valves {
            c.spool_ref[unit] = reference;
            c.spool_wn[unit] = wn;
        }
        if let Some(speed) = stop.speed {
            c.speed_command = speed;
        }
    }
    shared.bump();
}

fn window_times(t_end: f64, dt: f64) -> usize {
    (t_end / dt).round() as usize
}

// ---------------------------------------------------------------------------------------
// dhp's integrator

pub fn run_ours(shared: &Shared, task: &Task, rtol: f64, atol_scale: f64) -> Result<Run, String> {
    shared.reset_counters();
    let sys = OursSys { shared, atol_scale };
    let mut run = Run::default();
    let (steps, rejected, newton, jacobians) = match task {
        Task::Window {
            y0,
            inputs,
            t_end,
            dt,
        } => {
            shared.set_inputs(inputs);
            // No step cap for the pure ODE (diffsol has none either).
            let mut it = Integrator::<ArrowLu<DIGITAL_OFFSET, UNIT_STATES>>::new(Settings {
                rtol,
                max_step: *t_end,
                ..Default::default()
            });
            let mut y = y0.to_vec();
            let mut f = vec![0.0; y.len()];
            sys.rhs(&y, &mut f);
            let mut t = 0.0;
            let mut buf = vec![0.0; y.len()];
            let mut k = 1;
            let last = window_times(*t_end, *dt);
            run.samples.push(y[0]);
            let keep = keep_states();
            let samples = &mut run.samples;
            let states = &mut run.states;
            it.advance(&sys, &mut t, *t_end, &mut y, &mut f, |step| {
                while k <= last && k as f64 * dt <= step.t1 + 1e-12 {
                    step.interpolate(k as f64 * dt, &mut buf);
                    samples.push(buf[0]);
                    if keep {
                        states.push(buf.clone());
                    }
                    k += 1;
                }
            })?;
            (it.steps, it.rejected, it.newton_failures, it.jacobians)
        }
        Task::Replay(s) => {
            shared.set_inputs(&s.inputs0);
            let mut it = Integrator::<ArrowLu<DIGITAL_OFFSET, UNIT_STATES>>::new(Settings {
                rtol,
                ..Default::default()
            });
            let mut y = s.y0.clone();
            let mut f = vec![0.0; y.len()];
            sys.rhs(&y, &mut f);
            let mut t = s.t0;
            for stop in &s.stops {
                it.advance(&sys, &mut t, stop.t, &mut y, &mut f, |_| {})?;
                if stop.control {
                    run.samples.push(y[0]);
                }
                if stop.changes() {
                    apply_stop(shared, stop);
                    if let Some(speed) = stop.speed {
                        y[3] = speed;
                    }
                    if !stop.valves.is_empty() {
                        it.reset();
                    }
                    sys.rhs(&y, &mut f);
                    run.restarts += 1;
                }
            }
            (it.steps, it.rejected, it.newton_failures, it.jacobians)
        }
    };
    run.steps = steps;
    run.error_fails = rejected - newton;
    run.newton_fails = newton;
    run.jacobians = jacobians;
    run.rhs = shared.rhs_calls.get();
    Ok(run)
}

// ---------------------------------------------------------------------------------------
// diffsol

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    Bdf,
    TrBdf2,
    Esdirk34,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Bdf => "diffsol BDF",
            Method::TrBdf2 => "diffsol TR-BDF2",
            Method::Esdirk34 => "diffsol ESDIRK34",
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub struct DiffsolOpts {
    pub method: Method,
    pub rtol: f64,
    pub atol_scale: f64,
    /// Project the spools back inside their end stops after a step that left them
    /// (through `state_mut`, which restarts the solver), as dhp does every step.
    pub project: bool,
    /// `Some(k)`: re-evaluate the Jacobian (and refactor) at least every k steps, as dhp
    /// does with k = 20 (diffsol's defaults: 50 and 20).
    pub jac_steps: Option<usize>,
    /// Give up after this many steps (`None`: no limit).
    pub max_steps: Option<usize>,
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

pub fn run_diffsol(shared: &Shared, task: &Task, o: &DiffsolOpts) -> Result<Run, String> {
    shared.reset_counters();
    let (y0, inputs, t0) = match task {
        Task::Window { y0, inputs, .. } => (y0.to_vec(), (*inputs).clone(), 0.0),
        Task::Replay(s) => (s.y0.clone(), s.inputs0.clone(), s.t0),
    };
    shared.set_inputs(&inputs);
    let n = shared.dim();
    let atol: Vec<f64> = shared.atols().iter().map(|a| a * o.atol_scale).collect();
    let mut problem = OdeBuilder::<M>::new()
        .t0(t0)
        .rtol(o.rtol)
        .atol(atol)
        .rhs_implicit(
            |x: &[f64], _p: &[f64], _t: f64, y: &mut [f64]| shared.rhs(x, y),
            |x: &[f64], _p: &[f64], _t: f64, v: &[f64], y: &mut [f64]| shared.jac_mul(x, v, y),
        )
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0),
            n,
        )
        .build()
        .map_err(err)?;
    // The default cap is 5000 steps per solver.
    problem.ode_options.max_number_timesteps = o.max_steps.unwrap_or(usize::MAX);
    // Knobs for experiments (see README.md): none is set for the reported table.
    if let Some(v) = std::env::var("DIFFSOL_MAXIT")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        problem.ode_options.max_nonlinear_solver_iterations = v;
    }
    if let Some(v) = std::env::var("DIFFSOL_NLTOL")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        problem.ode_options.nonlinear_solver_tolerance = v;
    }
    if let Some(k) = o.jac_steps {
        problem.ode_options.update_rhs_jacobian_after_steps = k;
        problem.ode_options.update_jacobian_after_steps = k;
    }
    match o.method {
        Method::Bdf => {
            let mut s = problem.bdf::<LS>().map_err(err)?;
            drive(&mut s, shared, task, o)
        }
        Method::TrBdf2 => {
            let mut s = problem.tr_bdf2::<LS>().map_err(err)?;
            drive(&mut s, shared, task, o)
        }
        Method::Esdirk34 => {
            let mut s = problem.esdirk34::<LS>().map_err(err)?;
            drive(&mut s, shared, task, o)
        }
    }
}

/// How far the bounded states are outside their ranges (0 inside).
fn violation(shared: &Shared, y: &[f64]) -> f64 {
    let c = shared.circuit.borrow();
    let xmax = c.params.relief.max_opening;
    let mut v: f64 = ((-y[1]).max(y[1] - xmax).max(0.0)) / xmax;
    for i in 0..c.units.len() {
        let b = DIGITAL_OFFSET + UNIT_STATES * i;
        for k in [b + 1, b + 3] {
            v = v.max((-y[k]).max(y[k] - 1.0).max(0.0));
        }
    }
    v
}

fn after_step<'a, Eqn, S>(solver: &mut S, shared: &Shared, o: &DiffsolOpts, run: &mut Run)
where
    Eqn: OdeEquationsImplicit<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let v = violation(shared, solver.state().y.batch_as_slice(0));
    run.max_violation = run.max_violation.max(v);
    if o.project && v > 0.0 {
        let st = solver.state_mut();
        shared.project(st.y.batch_as_mut_slice(0));
        shared.rhs(st.y.batch_as_slice(0), st.dy.batch_as_mut_slice(0));
        run.projections += 1;
    }
}

fn drive<'a, Eqn, S>(
    solver: &mut S,
    shared: &Shared,
    task: &Task,
    o: &DiffsolOpts,
) -> Result<Run, String>
where
    Eqn: OdeEquationsImplicit<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let mut run = Run::default();
    match task {
        Task::Window { t_end, dt, .. } => {
            let n = shared.dim();
            let mut buf = NalgebraVec::zeros(n, solver.state().y.context().clone());
            run.samples.push(solver.state().y[0]);
            let last = window_times(*t_end, *dt);
            let mut k = 1;
            solver.set_stop_time(*t_end).map_err(err)?;
            loop {
                let reason = solver.step().map_err(err)?;
                let t = solver.state().t;
                while k <= last && k as f64 * dt <= t + 1e-12 {
                    solver
                        .interpolate_inplace((k as f64 * dt).min(t), &mut buf)
                        .map_err(err)?;
                    run.samples.push(buf[0]);
                    if keep_states() {
                        run.states.push(buf.batch_as_slice(0).to_vec());
                    }
                    k += 1;
                }
                after_step(solver, shared, o, &mut run);
                if matches!(reason, OdeSolverStopReason::TstopReached) {
                    break;
                }
            }
        }
        Task::Replay(s) => {
            for stop in &s.stops {
                let t = solver.state().t;
                if stop.t > t + 1e-12 * t.abs().max(1.0) {
                    solver.set_stop_time(stop.t).map_err(err)?;
                    loop {
                        let reason = solver.step().map_err(|e| format!("{e} (t = {t:.4} s)"))?;
                        after_step(solver, shared, o, &mut run);
                        if matches!(reason, OdeSolverStopReason::TstopReached) {
                            break;
                        }
                    }
                }
                if stop.control {
                    run.samples.push(solver.state().y[0]);
                }
                if stop.changes() {
                    apply_stop(shared, stop);
                    {
                        // The right-hand side changed: dy must be recomputed (SDIRK's first
                        // stage and BDF's restart at order 1 both start from it).
                        let st = solver.state_mut();
                        if let Some(speed) = stop.speed {
                            st.y[3] = speed;
                        }
                        shared.rhs(st.y.batch_as_slice(0), st.dy.batch_as_mut_slice(0));
                        if !stop.valves.is_empty() {
                            // As dhp does: the next step starts small.
                            *st.h = st.h.min(1e-4);
                        }
                        if let Some(cap) = std::env::var("DIFFSOL_HCAP")
                            .ok()
                            .and_then(|s| s.parse::<f64>().ok())
                        {
                            *st.h = st.h.min(cap);
                        }
                    }
                    if !stop.valves.is_empty() {
                        // A checkpoint forces a fresh Jacobian (and LU) at the new inputs.
                        let _ = solver.checkpoint();
                    }
                    run.restarts += 1;
                }
            }
        }
    }
    let st = solver.get_statistics();
    run.steps = st.number_of_steps;
    run.error_fails = st.number_of_error_test_failures;
    run.newton_fails = st.number_of_nonlinear_solver_fails;
    run.lu = Some(st.number_of_linear_solver_setups);
    run.rhs = shared.rhs_calls.get();
    run.jacobians = shared.jacobians.get();
    Ok(run)
}
