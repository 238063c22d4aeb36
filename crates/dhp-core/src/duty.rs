//! The drive's duty over a run: what heats the motor and what its limits see, in the
//! terms of IEC 60034-1's duty types (a duty cycle is judged by its RMS torque against
//! the rated torque, over the motor's thermal time constant, and by its peaks against
//! the limit).
//!
//! From the motor's torque T(t) (linear within each interval the caller adds: an
//! integrator step, or constant over a quasi-static hold) and, where the drive has a
//! [`Rating`], its rated torque and thermal time constant τ:
//!
//! - RMS torque over the run, √(∫T² dt / duration);
//! - the thermal torque: the largest RMS over any window of τ, the cycle repeated (a
//!   machine runs its cycle again and again, so a window longer than the cycle wraps
//!   round it); equal to the RMS when τ spans whole cycles, above it where a cycle is
//!   long against τ and heavy in one part;
//! - peak |T|, and the peak of |T| / T_max(ω) (1: on the limit);
//! - time above the rated torque.
//!
//! The thermal torque keeps ∫T² at instants at most τ/1000 apart (not per step), so an
//! hour of plant steps costs a few thousand samples.

use crate::drive::Drive;
use crate::error::{require_positive, Result};

/// A drive's rating, each part where known (data-sheet metadata the loss map does not
/// carry): what it may deliver continuously, at what speed, and how fast it heats.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Rating {
    /// Rated (continuous, S1) torque, N·m.
    pub torque: Option<f64>,
    /// Rated speed, rad/s.
    pub speed: Option<f64>,
    /// Thermal (heating) time constant of the motor, s.
    pub thermal_time_constant: Option<f64>,
}

impl Rating {
    /// Checks each value given (finite and > 0), naming the offending one.
    pub fn new(
        torque: Option<f64>,
        speed: Option<f64>,
        thermal_time_constant: Option<f64>,
    ) -> Result<Self> {
        for (name, v) in [
            ("rated_torque", torque),
            ("rated_speed", speed),
            ("thermal_time_constant", thermal_time_constant),
        ] {
            if let Some(v) = v {
                require_positive(name, v)?;
            }
        }
        Ok(Rating {
            torque,
            speed,
            thermal_time_constant,
        })
    }

    /// Rated power, W, where torque and speed are known.
    pub fn power(&self) -> Option<f64> {
        Some(self.torque? * self.speed?)
    }

    /// This rating where `other` gives nothing, the lower of the two where both do (a
    /// motor and its inverter in series: the weaker part rules, the faster heating).
    pub fn lower_of(&self, other: &Rating) -> Rating {
        let low = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        Rating {
            torque: low(self.torque, other.torque),
            speed: low(self.speed, other.speed),
            thermal_time_constant: low(self.thermal_time_constant, other.thermal_time_constant),
        }
    }
}

/// The duty figures of a run (see the module docs); all 0 for an empty run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Duty {
    pub torque_rms: f64,
    pub torque_thermal: f64,
    pub torque_peak: f64,
    pub peak_to_limit: f64,
    pub time_above_rated: f64,
}

/// Accumulates [`Duty`] from intervals of the motor's torque.
#[derive(Debug, Clone)]
pub struct DutyAccumulator {
    rated_torque: Option<f64>,
    thermal_time_constant: Option<f64>,
    start: Option<f64>,
    end: f64,
    square: f64,
    peak: f64,
    peak_to_limit: f64,
    above: f64,
    /// (t, ∫T² dt from the start) at least `spacing` apart, for the thermal window.
    samples: Vec<(f64, f64)>,
    spacing: f64,
}

impl DutyAccumulator {
    /// For a run on `drive` (its rating, if any, sets the thermal window).
    pub fn new(drive: Option<&Drive>) -> Self {
        let rating = drive.map(Drive::rating).unwrap_or_default();
        DutyAccumulator {
            rated_torque: rating.torque,
            thermal_time_constant: rating.thermal_time_constant,
            start: None,
            end: 0.0,
            square: 0.0,
            peak: 0.0,
            peak_to_limit: 0.0,
            above: 0.0,
            samples: Vec::new(),
            spacing: rating
                .thermal_time_constant
                .map_or(f64::INFINITY, |tau| tau / 1000.0),
        }
    }

    /// The torque going linearly from `t0` (s) to `t1` from `torque.0` to `torque.1`
    /// (N·m), against the limits `limit.0`, `limit.1` (N·m; 0: none) there.
    pub fn add(&mut self, (t0, t1): (f64, f64), torque: (f64, f64), limit: (f64, f64)) {
        if self.start.is_none() {
            self.start = Some(t0);
            self.samples.push((t0, 0.0));
        }
        let dt = t1 - t0;
        if dt.is_nan() || dt < 0.0 {
            return;
        }
        let (a, b) = torque;
        self.square += (a * a + a * b + b * b) / 3.0 * dt;
        for (t, lim) in [(a, limit.0), (b, limit.1)] {
            self.peak = self.peak.max(t.abs());
            if lim > 0.0 {
                self.peak_to_limit = self.peak_to_limit.max(t.abs() / lim);
            }
        }
        if let Some(rated) = self.rated_torque {
            self.above += dt * share_above(a.abs(), b.abs(), rated, a.signum() != b.signum());
        }
        self.end = t1;
        if t1 - self.samples.last().map_or(f64::NEG_INFINITY, |s| s.0) >= self.spacing {
            self.samples.push((t1, self.square));
        }
    }

    pub fn finish(mut self) -> Duty {
        let Some(start) = self.start else {
            return Duty::default();
        };
        let duration = self.end - start;
        if duration <= 0.0 {
            return Duty {
                torque_peak: self.peak,
                peak_to_limit: self.peak_to_limit,
                ..Duty::default()
            };
        }
        if self.samples.last().map(|s| s.0) != Some(self.end) {
            self.samples.push((self.end, self.square));
        }
        let rms = (self.square / duration).sqrt();
        let thermal = match self.thermal_time_constant {
            Some(tau) => worst_window_rms(&self.samples, tau).max(rms),
            None => rms,
        };
        Duty {
            torque_rms: rms,
            torque_thermal: thermal,
            torque_peak: self.peak,
            peak_to_limit: self.peak_to_limit,
            time_above_rated: self.above,
        }
    }
}

/// The share of an interval where |T|, linear from `a` to `b` (magnitudes; `crosses`:
/// T changes sign within it, so |T| dips to 0), exceeds `rated`.
fn share_above(a: f64, b: f64, rated: f64, crosses: bool) -> f64 {
    if crosses {
        // |T| falls linearly from a to 0, then rises to b, over shares a/(a+b), b/(a+b).
        let total = a + b;
        if total <= 0.0 {
            return 0.0;
        }
        let part = |m: f64| if m > rated { (m - rated) / m } else { 0.0 };
        return a / total * part(a) + b / total * part(b);
    }
    let (lo, hi) = (a.min(b), a.max(b));
    if hi <= rated {
        0.0
    } else if lo >= rated {
        1.0
    } else {
        (hi - rated) / (hi - lo)
    }
}

/// The largest RMS of T over a window of `tau` s, the run repeated (a window reaching
/// past either end wraps round), from the cumulative ∫T² at the samples (times
/// increasing); linear between samples. The window's ∫T² is then piecewise linear in its
/// position, with corners where either edge meets a sample: those are the candidates.
fn worst_window_rms(samples: &[(f64, f64)], tau: f64) -> f64 {
    let (t0, _) = samples[0];
    let (t_end, total) = *samples.last().expect("at least two samples");
    let period = t_end - t0;
    if period <= 0.0 {
        return 0.0;
    }
    // ∫T² from the start to t, for t anywhere (periodic extension).
    let cumulative = |t: f64| -> f64 {
        let cycles = ((t - t0) / period).floor();
        let local = t - t0 - cycles * period;
        let k = samples
            .partition_point(|s| s.0 - t0 <= local)
            .clamp(1, samples.len() - 1);
        let (ta, ca) = samples[k - 1];
        let (tb, cb) = samples[k];
        let inside = if tb > ta {
            ca + (cb - ca) * (local - (ta - t0)) / (tb - ta)
        } else {
            cb
        };
        cycles * total + inside
    };
    let ending = samples.iter().map(|&(t, c)| c - cumulative(t - tau));
    let starting = samples.iter().map(|&(t, c)| cumulative(t + tau) - c);
    let worst = ending.chain(starting).fold(0.0, f64::max);
    (worst / tau).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::induction_drive;

    fn rated(tau: f64) -> Drive {
        induction_drive().with_rating(Rating::new(Some(48.0), Some(154.0), Some(tau)).unwrap())
    }

    #[test]
    fn a_constant_torque_is_its_own_rms_peak_and_thermal_torque() {
        let mut acc = DutyAccumulator::new(Some(&rated(600.0)));
        for k in 0..100 {
            let t = k as f64 * 0.1;
            acc.add((t, t + 0.1), (30.0, 30.0), (96.0, 96.0));
        }
        let d = acc.finish();
        assert!((d.torque_rms - 30.0).abs() < 1e-12);
        assert!(
            (d.torque_thermal - 30.0).abs() < 1e-9,
            "{}",
            d.torque_thermal
        );
        assert_eq!(d.torque_peak, 30.0);
        assert!((d.peak_to_limit - 30.0 / 96.0).abs() < 1e-15);
        assert_eq!(d.time_above_rated, 0.0);
    }

    #[test]
    fn a_ramp_gives_the_hand_computed_rms_and_time_above_rated() {
        // T from 0 to 60 N·m over 10 s: ∫T² = 60²·10/3, RMS 60/√3; above 48 N·m for
        // the last 12/60 of it, 2 s.
        let mut acc = DutyAccumulator::new(Some(&rated(1e4)));
        acc.add((0.0, 10.0), (0.0, 60.0), (0.0, 0.0));
        let d = acc.finish();
        assert!((d.torque_rms - 60.0 / 3f64.sqrt()).abs() < 1e-12);
        assert!((d.time_above_rated - 2.0).abs() < 1e-12);
        // A torque through zero: |T| from 60 down to 0 and up to 20 over 4 s, above 48
        // N·m for 12/60 of the first 3 s.
        let mut acc = DutyAccumulator::new(Some(&rated(1e4)));
        acc.add((0.0, 4.0), (60.0, -20.0), (0.0, 0.0));
        assert!((acc.finish().time_above_rated - 0.6).abs() < 1e-12);
    }

    #[test]
    fn the_thermal_torque_sees_a_heavy_part_of_a_long_cycle() {
        // 50 s at 60 N·m, then 950 s at 10 N·m. The cycle's RMS is √((50·3600 +
        // 950·100)/1000); over a 100 s window the worst holds the 50 s heavy part and
        // 50 s of the light one: √((50·3600 + 50·100)/100). A window as long as the
        // cycle gives the cycle's RMS again.
        let run = |tau: f64| {
            let mut acc = DutyAccumulator::new(Some(&rated(tau)));
            acc.add((0.0, 50.0), (60.0, 60.0), (96.0, 96.0));
            acc.add((50.0, 1000.0), (10.0, 10.0), (96.0, 96.0));
            acc.finish()
        };
        let d = run(100.0);
        let rms = ((50.0 * 3600.0 + 950.0 * 100.0) / 1000.0f64).sqrt();
        assert!((d.torque_rms - rms).abs() < 1e-12);
        let worst = ((50.0 * 3600.0 + 50.0 * 100.0) / 100.0f64).sqrt();
        assert!(
            (d.torque_thermal - worst).abs() < 1e-9 * worst,
            "{} against {worst}",
            d.torque_thermal
        );
        let d = run(1000.0);
        assert!(
            (d.torque_thermal - rms).abs() < 1e-9 * rms,
            "{}",
            d.torque_thermal
        );
        // A window longer than the cycle wraps round it: two whole cycles and the
        // worst 500 s (the heavy 50 s and 450 s light), √((2·275 000 + 225 000)/2500).
        let d = run(2500.0);
        let wrapped = 310.0f64.sqrt();
        assert!(
            (d.torque_thermal - wrapped).abs() < 1e-9 * wrapped,
            "{}",
            d.torque_thermal
        );
    }

    #[test]
    fn without_a_rating_the_thermal_torque_is_the_rms_and_nothing_is_above_rated() {
        let mut acc = DutyAccumulator::new(Some(&induction_drive()));
        acc.add((0.0, 1.0), (100.0, 100.0), (96.0, 96.0));
        let d = acc.finish();
        assert_eq!(d.torque_thermal, d.torque_rms);
        assert_eq!(d.time_above_rated, 0.0);
        assert!(d.peak_to_limit > 1.0);
        assert_eq!(DutyAccumulator::new(None).finish(), Duty::default());
        let bad = |r: Result<Rating>| r.unwrap_err().to_string();
        assert!(bad(Rating::new(Some(0.0), None, None)).starts_with("rated_torque"));
        assert!(bad(Rating::new(None, None, Some(f64::NAN))).starts_with("thermal_time_constant"));
        let a = Rating::new(Some(48.0), None, Some(900.0)).unwrap();
        let b = Rating::new(Some(40.0), Some(150.0), None).unwrap();
        assert_eq!(
            a.lower_of(&b),
            Rating::new(Some(40.0), Some(150.0), Some(900.0)).unwrap()
        );
        assert_eq!(b.power(), Some(6000.0));
        assert_eq!(a.power(), None);
    }
}
