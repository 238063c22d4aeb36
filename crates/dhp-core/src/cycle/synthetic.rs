//! A reproducible, fast-varying synthetic duty cycle: flow and pressure as a machine's
//! load-sensing pump sees them, for tests and benchmarks that must not depend on a
//! measured file.
//!
//! The construction, each piece chosen so that the same seed gives the same cycle on
//! every platform and the statistics are known in advance:
//!
//! - **Random numbers**: SplitMix64 (Steele, Lea & Flood 2014), one stream each for the
//!   flow noise, the pressure noise and the idle chain, seeded from the user's seed
//!   through SplitMix64 itself. Integer arithmetic only, so every platform draws the same
//!   bits; normals by Box–Muller.
//! - **Band-limited noise**: a second-order Butterworth low-pass (ζ = 1/√2, corner
//!   `bandwidth` Hz, falling 40 dB per decade above it; 1.1 % of its power lies above
//!   three times the corner) driven by continuous white noise, discretised exactly: the
//!   state advances by `e^{A·h}` and the noise added over a step has the covariance
//!   `P∞ − Φ·P∞·Φᵀ`, `P∞` the process's stationary covariance. The process starts in its
//!   stationary distribution and has unit variance at every sample, with no transient
//!   and no variance lost to the discretisation.
//! - **Mapping**: flow `mean_flow + flow_std·z₁` clipped to `[0, max_flow]`; pressure
//!   `mean_pressure + pressure_std·z₂` clipped to `[min_pressure, max_pressure]`, with
//!   `z₂ = ρ·z₁ + √(1−ρ²)·z′` so the two correlate by `ρ` (`correlation`) before
//!   clipping: in an LS machine more actuators at work means more flow and higher load.
//! - **Idle periods**: a two-state Markov chain (working, idle), advanced each sample,
//!   whose dwell times are geometric with means `mean_idle` and
//!   `mean_idle·(1 − idle_share)/idle_share`, so the chain is idle for `idle_share` of
//!   the time on average. While idle, flow is exactly 0 and pressure the standby
//!   pressure. Into and out of idle the working values are faded by a raised cosine over
//!   half a period of the bandwidth, inside the working time, so idle periods do not
//!   put steps into an otherwise band-limited cycle.

use crate::cycle::{Cycle, Interpolation};
use crate::error::{require_finite, require_non_negative, require_positive, CoreError, Result};

/// The most points a synthetic cycle may have (28 h at 100 Hz, 240 MB of three
/// columns): a cap so that a unit mistake (a duration in ms) fails with a message
/// instead of exhausting memory.
pub const MAX_POINTS: f64 = 1e7;

/// What the synthetic cycle looks like. SI units: s, Hz, m³/s, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomCycleSpec {
    /// Length of the cycle, s.
    pub duration: f64,
    /// Spacing of the points, s; the step used is the nearest that divides `duration`.
    pub output_period: f64,
    /// Mean and standard deviation of the working flow before clipping, m³/s.
    pub mean_flow: f64,
    pub flow_std: f64,
    /// Flow is clipped to `[0, max_flow]`.
    pub max_flow: f64,
    /// Mean and standard deviation of the working pressure before clipping, Pa.
    pub mean_pressure: f64,
    pub pressure_std: f64,
    /// Pressure is clipped to `[min_pressure, max_pressure]`.
    pub min_pressure: f64,
    pub max_pressure: f64,
    /// Pressure while idle, Pa, in `[min_pressure, max_pressure]`.
    pub standby_pressure: f64,
    /// Corner of the low-pass, Hz.
    pub bandwidth: f64,
    /// Correlation of flow and pressure before clipping, in [−1, 1].
    pub correlation: f64,
    /// Share of time idle, in [0, 1).
    pub idle_share: f64,
    /// Mean length of an idle period, s.
    pub mean_idle: f64,
}

impl Default for RandomCycleSpec {
    /// A mini-excavator-like LS pump cycle scaled to the catalog pumps: flow 0–32 L/min
    /// around 14 ± 7 L/min, pressure 2–27 MPa around 14 ± 6 MPa, several changes a
    /// second (1.5 Hz), idle a fifth of the time in pauses of 1.5 s, at 100 Hz.
    fn default() -> Self {
        let lpm = 1e-3 / 60.0;
        RandomCycleSpec {
            duration: 100.0,
            output_period: 0.01,
            mean_flow: 14.0 * lpm,
            flow_std: 7.0 * lpm,
            max_flow: 32.0 * lpm,
            mean_pressure: 14e6,
            pressure_std: 6e6,
            min_pressure: 2e6,
            max_pressure: 27e6,
            standby_pressure: 2e6,
            bandwidth: 1.5,
            correlation: 0.4,
            idle_share: 0.2,
            mean_idle: 1.5,
        }
    }
}

/// SplitMix64: a 64-bit state advanced by a constant, output through a bijective mixer.
/// Small, fast, statistically sound for this use, and defined on integers alone.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1): the top 53 bits, centred in their interval (never 0, for ln).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }
    /// Two independent standard normals (Box–Muller).
    pub fn normals(&mut self) -> (f64, f64) {
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let angle = std::f64::consts::TAU * self.uniform();
        (r * angle.cos(), r * angle.sin())
    }
}

/// Unit-variance Butterworth-filtered white noise, exactly discretised (module docs).
/// State: the output `x` and its rate scaled by the natural frequency, `ẋ/ω`, so the
/// stationary covariance is the identity.
struct LowPass {
    phi: [[f64; 2]; 2],
    /// Lower Cholesky factor of the step's noise covariance `I − Φ·Φᵀ`.
    chol: [f64; 3],
    state: [f64; 2],
}

impl LowPass {
    fn new(bandwidth: f64, h: f64, rng: &mut SplitMix64) -> Self {
        let omega = std::f64::consts::TAU * bandwidth;
        let zeta = std::f64::consts::FRAC_1_SQRT_2;
        let alpha = zeta * omega;
        let omega_d = omega * (1.0 - zeta * zeta).sqrt();
        let (s, c) = (omega_d * h).sin_cos();
        let decay = (-alpha * h).exp();
        // e^{A·h} for ẍ = −ω²x − 2ζωẋ, in the scaled state (x, ẋ/ω).
        let phi = [
            [
                decay * (c + alpha / omega_d * s),
                decay * omega / omega_d * s,
            ],
            [
                -decay * omega / omega_d * s,
                decay * (c - alpha / omega_d * s),
            ],
        ];
        let q11 = 1.0 - (phi[0][0] * phi[0][0] + phi[0][1] * phi[0][1]);
        let q12 = -(phi[0][0] * phi[1][0] + phi[0][1] * phi[1][1]);
        let q22 = 1.0 - (phi[1][0] * phi[1][0] + phi[1][1] * phi[1][1]);
        let l11 = q11.max(0.0).sqrt();
        let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        let (a, b) = rng.normals();
        LowPass {
            phi,
            chol: [l11, l21, l22],
            state: [a, b],
        }
    }

    fn value(&self) -> f64 {
        self.state[0]
    }

    fn step(&mut self, rng: &mut SplitMix64) {
        let (n1, n2) = rng.normals();
        let [x, v] = self.state;
        let [l11, l21, l22] = self.chol;
        self.state = [
            self.phi[0][0] * x + self.phi[0][1] * v + l11 * n1,
            self.phi[1][0] * x + self.phi[1][1] * v + l21 * n1 + l22 * n2,
        ];
    }
}

fn require_range(name: &str, value: f64, low: f64, high: f64) -> Result<f64> {
    require_finite(name, value)?;
    if (low..=high).contains(&value) {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            name,
            format!("must be in [{low}, {high}], got {value}"),
        ))
    }
}

impl RandomCycleSpec {
    /// Checks every field, naming it; returns the number of steps and their length.
    pub fn validate(&self) -> Result<(usize, f64)> {
        let duration = require_positive("duration", self.duration)?;
        let period = require_positive("output_period", self.output_period)?;
        let steps = (duration / period).round().max(1.0);
        if steps + 1.0 > MAX_POINTS {
            return Err(CoreError::invalid(
                "output_period",
                format!(
                    "{duration} s every {period} s would be {steps:e} points; at most \
                     {MAX_POINTS:e} (is the duration in seconds?)"
                ),
            ));
        }
        let h = duration / steps;
        let max_flow = require_positive("max_flow", self.max_flow)?;
        require_range("mean_flow", self.mean_flow, 0.0, max_flow)?;
        require_non_negative("flow_std", self.flow_std)?;
        let min_p = require_non_negative("min_pressure", self.min_pressure)?;
        let max_p = require_finite("max_pressure", self.max_pressure)?;
        if max_p < min_p {
            return Err(CoreError::invalid(
                "max_pressure",
                format!("{max_p} Pa is below min_pressure {min_p} Pa"),
            ));
        }
        if max_p > crate::demand::MAX_PRESSURE {
            return Err(CoreError::invalid(
                "max_pressure",
                format!("{max_p:e} Pa is beyond any hydraulic pressure"),
            ));
        }
        require_range("mean_pressure", self.mean_pressure, min_p, max_p)?;
        require_non_negative("pressure_std", self.pressure_std)?;
        require_range("standby_pressure", self.standby_pressure, min_p, max_p)?;
        let bandwidth = require_positive("bandwidth", self.bandwidth)?;
        // Below 1e-4 cycles per step the step's noise covariance (of order (ω·h)³) is
        // lost to rounding; above a quarter of the sampling rate the points no longer
        // draw the band.
        let per_step = bandwidth * h;
        if !(1e-4..=0.25).contains(&per_step) {
            return Err(CoreError::invalid(
                "bandwidth",
                format!(
                    "{bandwidth} Hz at a step of {h} s is {per_step:e} cycles per step; \
                     it must be between 1e-4 and 0.25 (between {:e} and {:e} Hz)",
                    1e-4 / h,
                    0.25 / h
                ),
            ));
        }
        require_range("correlation", self.correlation, -1.0, 1.0)?;
        let share = require_finite("idle_share", self.idle_share)?;
        if !(0.0..1.0).contains(&share) {
            return Err(CoreError::invalid(
                "idle_share",
                format!("must be in [0, 1), got {share}"),
            ));
        }
        let mean_idle = require_positive("mean_idle", self.mean_idle)?;
        if share > 0.0 {
            if mean_idle < h {
                return Err(CoreError::invalid(
                    "mean_idle",
                    format!("{mean_idle} s is shorter than the step {h} s"),
                ));
            }
            let mean_work = mean_idle * (1.0 - share) / share;
            if mean_work < h {
                return Err(CoreError::invalid(
                    "idle_share",
                    format!(
                        "{share} with mean_idle {mean_idle} s leaves working periods of \
                         {mean_work} s, shorter than the step {h} s"
                    ),
                ));
            }
        }
        Ok((steps as usize, h))
    }
}

/// The idle chain's states, one per point (true: idle), from its stationary start.
fn idle_chain(spec: &RandomCycleSpec, points: usize, h: f64, rng: &mut SplitMix64) -> Vec<bool> {
    let share = spec.idle_share;
    if share == 0.0 {
        return vec![false; points];
    }
    let to_work = h / spec.mean_idle;
    let to_idle = h / (spec.mean_idle * (1.0 - share) / share);
    let mut idle = rng.uniform() < share;
    let mut out = Vec::with_capacity(points);
    for k in 0..points {
        if k > 0 {
            let u = rng.uniform();
            idle = if idle { u >= to_work } else { u < to_idle };
        }
        out.push(idle);
    }
    out
}

/// The fade of the working values near idle periods: 1 far from them, a raised cosine
/// over `ramp` seconds next to them (inside the working time), 0 while idle.
fn fade(idle: &[bool], h: f64, ramp: f64) -> Vec<f64> {
    let n = idle.len();
    // Time from the last idle sample before k (infinite when none), forward then back.
    let mut since = vec![f64::INFINITY; n];
    let mut last: Option<usize> = None;
    for k in 0..n {
        if idle[k] {
            last = Some(k);
        } else if let Some(j) = last {
            since[k] = (k - j) as f64 * h;
        }
    }
    let mut next: Option<usize> = None;
    let mut gate = vec![0.0; n];
    for k in (0..n).rev() {
        if idle[k] {
            next = Some(k);
            continue;
        }
        let until = next.map_or(f64::INFINITY, |j| (j - k) as f64 * h);
        let x = (since[k].min(until) / ramp).min(1.0);
        gate[k] = 0.5 - 0.5 * (std::f64::consts::PI * x).cos();
    }
    gate
}

/// The synthetic cycle of `spec` for `seed`: flow and pressure at `steps + 1` evenly
/// spaced points from 0 to `duration`, linear between them.
pub fn random_cycle(spec: &RandomCycleSpec, seed: u64) -> Result<Cycle> {
    let (steps, h) = spec.validate()?;
    let points = steps + 1;
    let mut seeder = SplitMix64::new(seed);
    let mut flow_rng = SplitMix64::new(seeder.next_u64());
    let mut pressure_rng = SplitMix64::new(seeder.next_u64());
    let mut idle_rng = SplitMix64::new(seeder.next_u64());
    let idle = idle_chain(spec, points, h, &mut idle_rng);
    let gate = fade(&idle, h, 0.5 / spec.bandwidth);
    let mut z1 = LowPass::new(spec.bandwidth, h, &mut flow_rng);
    let mut z2 = LowPass::new(spec.bandwidth, h, &mut pressure_rng);
    let rho = spec.correlation;
    let rho_c = (1.0 - rho * rho).max(0.0).sqrt();
    let mut times = Vec::with_capacity(points);
    let mut flows = Vec::with_capacity(points);
    let mut pressures = Vec::with_capacity(points);
    for k in 0..points {
        if k > 0 {
            z1.step(&mut flow_rng);
            z2.step(&mut pressure_rng);
        }
        let (a, b) = (z1.value(), rho * z1.value() + rho_c * z2.value());
        let q = (spec.mean_flow + spec.flow_std * a).clamp(0.0, spec.max_flow);
        let p = (spec.mean_pressure + spec.pressure_std * b)
            .clamp(spec.min_pressure, spec.max_pressure);
        let g = gate[k];
        // Exactly the duration at the end, whatever the rounding of k·h.
        times.push(if k == steps {
            spec.duration
        } else {
            k as f64 * h
        });
        flows.push(g * q);
        pressures.push(spec.standby_pressure + g * (p - spec.standby_pressure));
    }
    Cycle::with_pressures(times, flows, pressures, Interpolation::Linear)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        (mean, var.sqrt())
    }

    #[test]
    fn splitmix64_matches_its_reference_sequence() {
        // The first outputs for seed 1234567 from the reference C implementation.
        let mut rng = SplitMix64::new(1234567);
        assert_eq!(rng.next_u64(), 6457827717110365317);
        assert_eq!(rng.next_u64(), 3203168211198807973);
    }

    #[test]
    fn the_low_pass_has_unit_variance_from_the_first_sample() {
        let mut rng = SplitMix64::new(7);
        let mut xs = Vec::new();
        for _ in 0..400 {
            let mut f = LowPass::new(1.5, 0.01, &mut rng);
            for _ in 0..5 {
                f.step(&mut rng);
            }
            xs.push(f.value());
        }
        let (mean, std) = stats(&xs);
        assert!(mean.abs() < 0.2 && (std - 1.0).abs() < 0.1, "{mean} {std}");
    }

    #[test]
    fn the_working_values_have_the_stated_moments() {
        let spec = RandomCycleSpec {
            duration: 2000.0,
            idle_share: 0.0,
            max_flow: 1.0,
            min_pressure: 0.0,
            max_pressure: 1e9,
            ..RandomCycleSpec::default()
        };
        let cycle = random_cycle(&spec, 3).unwrap();
        let (mean, std) = stats(cycle.flows());
        assert!((mean / spec.mean_flow - 1.0).abs() < 0.05, "{mean}");
        assert!((std / spec.flow_std - 1.0).abs() < 0.05, "{std}");
    }

    #[test]
    fn the_same_seed_gives_the_same_cycle() {
        let spec = RandomCycleSpec::default();
        assert_eq!(
            random_cycle(&spec, 5).unwrap(),
            random_cycle(&spec, 5).unwrap()
        );
        assert_ne!(
            random_cycle(&spec, 5).unwrap(),
            random_cycle(&spec, 6).unwrap()
        );
    }

    #[test]
    fn bad_fields_are_named() {
        for (spec, name) in [
            (
                RandomCycleSpec {
                    duration: 0.0,
                    ..RandomCycleSpec::default()
                },
                "duration",
            ),
            (
                RandomCycleSpec {
                    bandwidth: 40.0,
                    ..RandomCycleSpec::default()
                },
                "bandwidth",
            ),
            (
                RandomCycleSpec {
                    idle_share: 1.0,
                    ..RandomCycleSpec::default()
                },
                "idle_share",
            ),
        ] {
            let e = random_cycle(&spec, 0).unwrap_err();
            assert!(e.to_string().starts_with(name), "{e}");
        }
    }
}
