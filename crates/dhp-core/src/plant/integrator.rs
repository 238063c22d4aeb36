//! TR-BDF2: a one-step, L-stable, second-order implicit Runge–Kutta method for the stiff,
//! switched plant (Hosea & Shampine 1996).
//!
//! Why this method: the circuits mix microsecond spool poles (the relief spool's −B/M,
//! the stiff outlet volumes) with second-long swash-plate and relief-valve dynamics, and
//! their inputs jump at every controller decision and valve dead time. A one-step
//! method restarts cleanly at each jump (no history to rebuild, unlike BDF), both
//! stages share one iteration matrix `I − d·h·J` (one LU per Jacobian), and L-stability
//! damps the fast poles instead of ringing on them. The error estimate is filtered
//! through the iteration matrix, as Hosea & Shampine recommend for stiff problems.
//! Steps land exactly on the event times the caller passes. The iteration matrix is
//! factorised by a [`LinearSolver`]: dense LU in general, block-wise for the digital
//! circuit's arrow-shaped Jacobian (`super::arrow`).
//!
//! Fixed steps use BDF2 instead (backward Euler after an input change, a state jump or
//! an end-stop projection, where the multistep history no longer holds). BDF2 is
//! G-stable, hence contractive on dissipative nonlinear problems such as the orifice
//! laws (q ∝ √Δp) of a vented unit's outlet volume, whose time constant (~0.1 µs) is far
//! below any useful fixed step; it needs no error estimate. (The fixed-step TR-BDF2 this
//! replaces rang at ±150 kPa on that volume at h = 2e-5 s, and its valve losses came out
//! nine times too large: a 16 % energy-balance error.)

use super::linear::LinearSolver;
use nalgebra::DMatrix;

/// A continuous system with piecewise-constant inputs held by the implementor.
pub trait System {
    fn dim(&self) -> usize;
    /// `dy = f(y)` for the current inputs.
    fn rhs(&self, y: &[f64], dy: &mut [f64]);
    /// Absolute tolerance per component (its natural scale).
    fn atol(&self, i: usize) -> f64;
    /// How many components the error norm averages over (the last `dim − error_dim`
    /// are exact by construction and left out).
    fn error_dim(&self) -> usize {
        self.dim()
    }
    /// Puts the state back inside its bounds (spools at their end stops).
    fn project(&self, y: &mut [f64]);
    /// Whether state `j` drives no derivative for the current inputs (its Jacobian column
    /// is zero, so it is not differenced).
    fn inert(&self, _j: usize) -> bool {
        false
    }
}

/// Step-size and accuracy settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Relative tolerance of the local error.
    pub rtol: f64,
    /// Multiplies the system's absolute tolerances (its natural scales, e.g. 10 Pa for
    /// pressures): below rtol ≈ 1e-6 they, not `rtol`, bound the error of the plant's
    /// states, so tighter runs lower both.
    pub atol_scale: f64,
    /// `Some(h)`: fixed steps of `h` seconds (no error control).
    pub fixed_step: Option<f64>,
    /// Largest step, s.
    pub max_step: f64,
    /// Smallest step before giving up, s.
    pub min_step: f64,
    /// Step budget: at most this many steps (accepted and rejected) per simulated
    /// second, beyond a first 100 000 (fixed steps: at least four times 1/h). The paper's cycle takes ~250 per second and a
    /// fast 100 Hz machine cycle ~2 000; a run far past the budget is not making
    /// progress (a valve ringing at the integrator's resolution), and ends with an error
    /// instead of running for hours.
    pub max_steps_per_second: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            rtol: 1e-4,
            atol_scale: 1.0,
            fixed_step: None,
            max_step: 0.05,
            min_step: 1e-12,
            max_steps_per_second: 50_000.0,
        }
    }
}

/// Fixed steps that Newton cannot take are split into at most 4^MAX_SPLIT substeps.
const MAX_SPLIT: i32 = 8;

const GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
const D: f64 = GAMMA / 2.0;
/// Error constant of the embedded estimate.
const ERROR_K: f64 = (-3.0 * GAMMA * GAMMA + 4.0 * GAMMA - 2.0) / (12.0 * (2.0 - GAMMA));

/// Integrator state carried between calls: step size, Jacobian and its factorisation
/// (by `L`: dense, or block-wise for a structured Jacobian).
pub struct Integrator<L: LinearSolver> {
    pub settings: Settings,
    h: f64,
    jacobian: Option<DMatrix<f64>>,
    /// The factors of `I − D·h·J` and the step `h` they are for (None: stale).
    lu: L,
    factored_for: Option<f64>,
    /// `System::atol` per component (an integrator serves one system), and the
    /// components the error norm averages over.
    atol: Vec<f64>,
    error_dim: usize,
    pub steps: usize,
    pub rejected: usize,
    /// Rejections because Newton did not converge (the rest failed the error test).
    pub newton_failures: usize,
    pub jacobians: usize,
    /// Fixed steps: the step size, the state one step back and the state the last step
    /// ended on, for BDF2.
    history: Option<(f64, Vec<f64>, Vec<f64>)>,
    /// The time of the first call (for the step budget).
    started: Option<f64>,
}

/// One accepted step: endpoint state and derivatives, for dense output and quadrature.
pub struct Step<'a> {
    pub t0: f64,
    pub t1: f64,
    pub y0: &'a [f64],
    pub y1: &'a [f64],
    pub f0: &'a [f64],
    pub f1: &'a [f64],
}

impl Step<'_> {
    /// Cubic Hermite interpolation of the state at `t` in [t0, t1].
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let h = self.t1 - self.t0;
        let s = if h > 0.0 {
            ((t - self.t0) / h).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let (h00, h10, h01, h11) = (
            (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s),
            s * (1.0 - s) * (1.0 - s),
            s * s * (3.0 - 2.0 * s),
            s * s * (s - 1.0),
        );
        for i in 0..out.len() {
            out[i] =
                h00 * self.y0[i] + h10 * h * self.f0[i] + h01 * self.y1[i] + h11 * h * self.f1[i];
        }
    }
}

impl<L: LinearSolver> Integrator<L> {
    /// Fails when more steps were spent than the budget allows since the first call
    /// (see [`Settings::max_steps_per_second`]), saying where.
    fn check_budget(&mut self, t: f64) -> Result<(), String> {
        let start = *self.started.get_or_insert(t);
        let elapsed = t - start;
        let spent = (self.steps + self.rejected) as f64;
        // Fixed steps set their own count: the budget grants it four times over.
        let rate = match self.settings.fixed_step {
            Some(h) => self.settings.max_steps_per_second.max(4.0 / h),
            None => self.settings.max_steps_per_second,
        };
        let budget = 1e5 + rate * elapsed.max(0.0);
        if spent > budget {
            return Err(format!(
                "no progress: {spent:.0} steps ({} rejected, {} Newton failures) for \
                 {elapsed:.4} s simulated, up to t = {t:.6} s; the circuit rings at the \
                 integrator's resolution there (a saturated pump or a valve at its \
                 cracking point?); a tighter rtol or a smaller max_step may get through",
                self.rejected, self.newton_failures
            ));
        }
        Ok(())
    }

    pub fn new(settings: Settings) -> Self {
        let h = settings.fixed_step.unwrap_or(1e-5);
        Integrator {
            settings,
            h,
            jacobian: None,
            lu: L::default(),
            factored_for: None,
            atol: Vec::new(),
            error_dim: 0,
            steps: 0,
            rejected: 0,
            newton_failures: 0,
            jacobians: 0,
            history: None,
            started: None,
        }
    }

    /// Inputs changed: the Jacobian is stale and the next step starts small.
    pub fn reset(&mut self) {
        self.stale_jacobian();
        self.history = None;
        if self.settings.fixed_step.is_none() {
            self.h = self.h.min(1e-4);
        }
    }

    /// The system's equations changed form, not its inputs or state (states held out of
    /// it or let back in): the Jacobian is stale, the step size and history stand.
    pub fn stale_jacobian(&mut self) {
        self.jacobian = None;
        self.factored_for = None;
    }

    fn jacobian<S: System>(&mut self, sys: &S, y: &[f64], f: &[f64]) -> DMatrix<f64> {
        let n = y.len();
        let mut jac = DMatrix::zeros(n, n);
        let mut yp = y.to_vec();
        let mut fp = vec![0.0; n];
        for j in 0..n {
            if sys.inert(j) {
                continue;
            }
            let delta = (1e-7 * y[j].abs()).max(1e-3 * sys.atol(j));
            yp[j] = y[j] + delta;
            sys.rhs(&yp, &mut fp);
            for i in 0..n {
                jac[(i, j)] = (fp[i] - f[i]) / delta;
            }
            yp[j] = y[j];
        }
        self.jacobians += 1;
        self.lu.analyse(&jac);
        jac
    }

    fn factor(&mut self, h: f64) -> bool {
        let Some(jac) = &self.jacobian else {
            return false;
        };
        if self.factored_for == Some(h) {
            return true;
        }
        let ok = self.lu.factor(jac, D * h);
        self.factored_for = ok.then_some(h);
        ok
    }

    /// The system's absolute tolerances, asked once (the norm runs every Newton iterate).
    fn load_atol<S: System>(&mut self, sys: &S) {
        if self.atol.len() != sys.dim() {
            let scale = self.settings.atol_scale;
            self.atol = (0..sys.dim()).map(|i| scale * sys.atol(i)).collect();
            self.error_dim = sys.error_dim();
        }
    }

    /// Weighted RMS norm of `e` at state `y`.
    fn norm(&self, e: &[f64], y: &[f64]) -> f64 {
        let sum: f64 = e
            .iter()
            .zip(y)
            .zip(&self.atol)
            .map(|((e, y), atol)| (e / (atol + self.settings.rtol * y.abs())).powi(2))
            .sum();
        (sum / self.error_dim as f64).sqrt()
    }

    /// Solves `z = c + d·h·f(z)` by modified Newton from `z` (in place). Stops when the
    /// predicted remaining error θ/(1−θ)·‖Δz‖ (θ the observed contraction) is below a
    /// hundredth of the tolerance; fails when the iteration stops contracting.
    fn newton<S: System>(
        &mut self,
        sys: &S,
        c: &[f64],
        z: &mut [f64],
        fz: &mut [f64],
        h: f64,
    ) -> bool {
        let n = z.len();
        let mut previous = f64::INFINITY;
        // With fixed steps, a slow contraction (the Jacobian far from the iterate's after a
        // jump through a nonlinear valve law) re-evaluates the Jacobian there, a few times
        // at most; adaptive steps rather retry smaller.
        let mut refreshes = 0;
        let mut dz = vec![0.0; n];
        for _ in 0..12 {
            sys.rhs(z, fz);
            for i in 0..n {
                dz[i] = c[i] + D * h * fz[i] - z[i];
            }
            if self.factored_for.is_none() || !self.lu.solve(&mut dz) {
                return false;
            }
            for i in 0..n {
                z[i] += dz[i];
            }
            let size = self.norm(&dz, z);
            if !size.is_finite() {
                return false;
            }
            // The first iterate after a (re)factorisation has no contraction rate yet: it
            // must itself be small. (Taking θ = 0 there once accepted a diverging
            // iterate right after a Jacobian refresh.)
            let first = previous.is_infinite();
            let theta = size / previous;
            let converged = if first {
                size < 1e-3
            } else {
                theta < 1.0 && theta / (1.0 - theta) * size < 1e-2
            };
            if converged || size < 1e-10 {
                sys.rhs(z, fz);
                return true;
            }
            if !first && theta >= 1.0 && self.settings.fixed_step.is_none() {
                // Adaptive steps: cheaper to retry with a smaller step.
                return false;
            }
            if !first && theta > 0.5 && self.settings.fixed_step.is_some() {
                if refreshes == 3 {
                    return false;
                }
                refreshes += 1;
                sys.rhs(z, fz);
                self.jacobian = Some(self.jacobian(sys, z, fz));
                self.factored_for = None;
                if !self.factor(h) {
                    return false;
                }
                previous = f64::INFINITY;
                continue;
            }
            previous = size;
        }
        false
    }

    /// Advances `y` (with `f = f(y)` on entry and exit) from `t` to exactly `t_end`,
    /// calling `on_step` after every accepted step. Fails with the time where the step
    /// size collapsed.
    pub fn advance<S: System>(
        &mut self,
        sys: &S,
        t: &mut f64,
        t_end: f64,
        y: &mut Vec<f64>,
        f: &mut Vec<f64>,
        mut on_step: impl FnMut(&Step<'_>),
    ) -> Result<(), String> {
        self.load_atol(sys);
        if let Some(h) = self.settings.fixed_step {
            return self.advance_fixed(sys, t, t_end, y, f, h, on_step);
        }
        let n = y.len();
        let (mut yg, mut fg, mut y1, mut f1) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut c, mut error) = (vec![0.0; n], vec![0.0; n]);
        while *t < t_end - 1e-15 * t_end.abs().max(1.0) {
            self.check_budget(*t)?;
            let h = self.h.min(self.settings.max_step).min(t_end - *t);
            if self.jacobian.is_none() {
                self.jacobian = Some(self.jacobian(sys, y, f));
                self.factored_for = None;
            }
            if !self.factor(h) {
                return Err(format!("singular iteration matrix at t = {t:.6} s"));
            }
            // Stage 1, trapezoidal rule to t + γh.
            for i in 0..n {
                c[i] = y[i] + D * h * f[i];
                yg[i] = y[i] + GAMMA * h * f[i];
            }
            let mut ok = self.newton(sys, &c, &mut yg, &mut fg, h);
            // Stage 2, BDF2 to t + h.
            if ok {
                let a = 1.0 / (GAMMA * (2.0 - GAMMA));
                let b = (1.0 - GAMMA) * (1.0 - GAMMA) / (GAMMA * (2.0 - GAMMA));
                for i in 0..n {
                    c[i] = a * yg[i] - b * y[i];
                    y1[i] = yg[i] + (1.0 - GAMMA) * h * fg[i];
                }
                ok = self.newton(sys, &c, &mut y1, &mut f1, h);
            }
            if !ok {
                // Refresh the Jacobian at this state and try again, smaller.
                self.rejected += 1;
                self.newton_failures += 1;
                self.jacobian = Some(self.jacobian(sys, y, f));
                self.factored_for = None;
                let smaller = h * 0.25;
                if smaller < self.settings.min_step {
                    return Err(format!(
                        "Newton iteration failed at t = {t:.6} s with step {h:.3e} s"
                    ));
                }
                self.h = smaller;
                continue;
            }
            let error_ratio = {
                for i in 0..n {
                    error[i] = ERROR_K
                        * h
                        * (f[i] / GAMMA - fg[i] / (GAMMA * (1.0 - GAMMA)) + f1[i] / (1.0 - GAMMA));
                }
                if !self.lu.solve(&mut error) {
                    error.fill(0.0);
                }
                let error_ratio = self.norm(&error, &y1);
                if error_ratio > 1.0 {
                    self.rejected += 1;
                    let shrink = (0.9 * error_ratio.powf(-1.0 / 3.0)).clamp(0.1, 0.9);
                    self.h = h * shrink;
                    if self.h < self.settings.min_step {
                        return Err(format!(
                            "step size fell below {:.1e} s at t = {t:.6} s",
                            self.settings.min_step
                        ));
                    }
                    continue;
                }
                error_ratio
            };
            // Newton left f1 = f(y1); only a projected state needs it again.
            c.copy_from_slice(&y1);
            sys.project(&mut y1);
            if c != y1 {
                sys.rhs(&y1, &mut f1);
            }
            self.accept(t, t_end, h, (y, f), (&mut y1, &mut f1), &mut on_step);
            let grow = if error_ratio > 0.0 {
                0.9 * error_ratio.powf(-1.0 / 3.0)
            } else {
                4.0
            };
            // Small growth is not worth a new factorisation of the iteration matrix.
            let grow = grow.clamp(0.2, 2.5);
            if !(1.0..1.5).contains(&grow) {
                self.h = h * grow;
            } else if h >= self.h * (1.0 - 1e-12) {
                self.h = h;
            }
            // A fresh Jacobian every so often keeps Newton fast as the state moves.
            if self.steps.is_multiple_of(20) {
                self.jacobian = None;
            }
        }
        Ok(())
    }

    /// Accepts the step from `t` by `h` to `(y1, f1)`: lands exactly on `t_end` when
    /// within rounding, reports it, and makes it the current state (`y1`, `f1` then hold
    /// the previous one).
    fn accept(
        &mut self,
        t: &mut f64,
        t_end: f64,
        h: f64,
        (y, f): (&mut Vec<f64>, &mut Vec<f64>),
        (y1, f1): (&mut Vec<f64>, &mut Vec<f64>),
        on_step: &mut impl FnMut(&Step<'_>),
    ) {
        let t1 = if (t_end - (*t + h)).abs() <= 1e-12 * t_end.abs().max(1.0) {
            t_end
        } else {
            *t + h
        };
        on_step(&Step {
            t0: *t,
            t1,
            y0: y,
            y1,
            f0: f,
            f1,
        });
        *t = t1;
        std::mem::swap(y, y1);
        std::mem::swap(f, f1);
        self.steps += 1;
    }

    /// [`Self::advance`] with fixed steps of `h_fixed` (shorter only to land on `t_end`):
    /// BDF2, y₁ − 4/3·y₀ + 1/3·y₋₁ = 2/3·h·f(y₁), started by backward Euler after a reset
    /// or a change of step.
    #[allow(clippy::too_many_arguments)]
    fn advance_fixed<S: System>(
        &mut self,
        sys: &S,
        t: &mut f64,
        t_end: f64,
        y: &mut Vec<f64>,
        f: &mut Vec<f64>,
        h_fixed: f64,
        mut on_step: impl FnMut(&Step<'_>),
    ) -> Result<(), String> {
        let n = y.len();
        let (mut z, mut fz, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut unprojected = vec![0.0; n];
        // A state the caller changed since the last step (a speed jump) has no history.
        if matches!(&self.history, Some((_, _, last)) if last != y) {
            self.history = None;
        }
        // Where Newton cannot follow a jump of the inputs (the ideal motor dropping from
        // 1500 to 500 rpm stalls a unit's outlet within microseconds), the step is split:
        // substeps of h/4^level up to the grid point the fixed step was meant to reach,
        // then back to h. `grid_end` is that point while splitting.
        let mut level: i32 = 0;
        let mut grid_end: Option<f64> = None;
        while *t < t_end - 1e-15 * t_end.abs().max(1.0) {
            self.check_budget(*t)?;
            let h = match grid_end {
                Some(g) => (h_fixed / 4f64.powi(level)).min(g - *t),
                None => h_fixed.min(t_end - *t),
            };
            // Taken out for the step (Newton borrows the integrator), put back after it.
            let history = self.history.take();
            let previous = match &history {
                Some((hh, prev, _)) if (hh - h).abs() <= 1e-12 * h => Some(prev),
                _ => None,
            };
            for i in 0..n {
                c[i] = match previous {
                    Some(prev) => (4.0 * y[i] - prev[i]) / 3.0,
                    None => y[i],
                };
            }
            // Newton solves z = c + D·h'·f(z): h' carries BDF2's 2/3·h (or Euler's h).
            let h_newton = if previous.is_some() { 2.0 / 3.0 } else { 1.0 } * h / D;
            let mut solved = false;
            for attempt in 0..2 {
                if self.jacobian.is_none() || attempt == 1 {
                    self.jacobian = Some(self.jacobian(sys, y, f));
                    self.factored_for = None;
                }
                if !self.factor(h_newton) {
                    return Err(format!("singular iteration matrix at t = {t:.6} s"));
                }
                // Predictor: linear extrapolation for BDF2 (Newton then corrects only
                // its O(h²) error, so stopping at a fraction of the tolerance leaves no
                // drift); the current state after a reset.
                for i in 0..n {
                    z[i] = match previous {
                        Some(prev) => 2.0 * y[i] - prev[i],
                        None => y[i],
                    };
                }
                sys.project(&mut z);
                if self.newton(sys, &c, &mut z, &mut fz, h_newton) {
                    solved = true;
                    break;
                }
                self.rejected += 1;
                self.newton_failures += 1;
            }
            if !solved {
                if level < MAX_SPLIT {
                    level += 1;
                    grid_end.get_or_insert(*t + h_fixed.min(t_end - *t));
                    self.history = None;
                    continue;
                }
                return Err(format!(
                    "fixed_step: Newton iteration failed at t = {t:.6} s even with the step \
                     {h_fixed:.3e} s split into {:.0} substeps; use the adaptive default \
                     (fixed_step=None)",
                    4f64.powi(MAX_SPLIT)
                ));
            }
            unprojected.copy_from_slice(&z);
            sys.project(&mut z);
            // A spool stopped at its end stop has lost the velocity BDF2's history still
            // carries: extrapolating it would bounce the spool off the stop. Restart.
            let stopped = unprojected != z;
            sys.rhs(&z, &mut fz);
            let landing = grid_end.unwrap_or(t_end);
            self.accept(t, landing, h, (y, f), (&mut z, &mut fz), &mut on_step);
            if grid_end.is_some_and(|g| *t >= g - 1e-12 * g.abs().max(1.0)) {
                // Through the jump: back to the fixed step, restarted by backward Euler.
                (grid_end, level) = (None, 0);
                self.history = None;
                continue;
            }
            // The state one step back (now in z) and the new one, reusing the buffers.
            self.history = match history {
                _ if stopped => None,
                Some((_, mut prev, mut last)) => {
                    prev.copy_from_slice(&z);
                    last.copy_from_slice(y);
                    Some((h, prev, last))
                }
                None => Some((h, z.clone(), y.clone())),
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::linear::DenseLu;

    /// y' = −k (y − cos t) with k = 1e4: stiff, with known smooth solution ~ cos t.
    struct Prothero {
        k: f64,
        t: std::cell::Cell<f64>,
    }
    impl System for Prothero {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, y: &[f64], dy: &mut [f64]) {
            // y[1] is time itself, so the system is autonomous.
            dy[0] = -self.k * (y[0] - y[1].cos()) - y[1].sin();
            dy[1] = 1.0;
            let _ = self.t.get();
        }
        fn atol(&self, _: usize) -> f64 {
            1e-9
        }
        fn project(&self, _: &mut [f64]) {}
    }

    #[test]
    fn stiff_problem_is_solved_accurately_in_few_steps() {
        let sys = Prothero {
            k: 1e4,
            t: Default::default(),
        };
        let mut it = Integrator::<DenseLu>::new(Settings {
            rtol: 1e-8,
            max_step: 1.0,
            ..Default::default()
        });
        let mut y = vec![1.0, 0.0];
        let mut f = vec![0.0; 2];
        sys.rhs(&y, &mut f);
        let mut t = 0.0;
        it.advance(&sys, &mut t, 10.0, &mut y, &mut f, |_| {})
            .unwrap();
        assert_eq!(t, 10.0);
        assert!((y[0] - 10f64.cos()).abs() < 1e-6, "{}", y[0]);
        assert!(it.steps < 2000, "{} steps", it.steps);
    }

    #[test]
    fn second_order_convergence_with_fixed_steps() {
        // y' = −y: error ratio for h and h/2 should be ~4.
        struct Decay;
        impl System for Decay {
            fn dim(&self) -> usize {
                1
            }
            fn rhs(&self, y: &[f64], dy: &mut [f64]) {
                dy[0] = -y[0];
            }
            fn atol(&self, _: usize) -> f64 {
                1e-12
            }
            fn project(&self, _: &mut [f64]) {}
        }
        let run = |h: f64| {
            let mut it = Integrator::<DenseLu>::new(Settings {
                fixed_step: Some(h),
                max_step: 1.0,
                ..Default::default()
            });
            let (mut y, mut f, mut t) = (vec![1.0], vec![-1.0], 0.0);
            it.advance(&Decay, &mut t, 1.0, &mut y, &mut f, |_| {})
                .unwrap();
            (y[0] - (-1f64).exp()).abs()
        };
        let ratio = run(0.02) / run(0.01);
        assert!((ratio - 4.0).abs() < 0.2, "ratio {ratio}");
    }
}
