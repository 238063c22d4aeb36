//! Duty cycles: demanded flow over time, optionally the pressure the pump must deliver
//! it at (a machine's cycle: its actuators' highest pressure plus the load-sensing
//! margin), and the control instants at which a controller reads them.
//!
//! One cycle type serves the plant, the quasi-static scorer and sweeps. Control
//! instants are `start + k·period` for integer k (never accumulated, so the instant
//! meant for 6 s is 6 s to rounding and reads a step demand at its new value).

pub mod actuators;
pub mod load;
pub mod synthetic;

use crate::error::{CoreError, Result};

/// How the demand runs between the cycle's points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Each value holds until the next time (steps).
    Step,
    /// Straight lines between points.
    Linear,
}

/// Demanded flow (m³/s), and optionally pump pressure (Pa), against time (s).
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle {
    times: Vec<f64>,
    flows: Vec<f64>,
    pressures: Option<Vec<f64>>,
    interpolation: Interpolation,
}

/// Sample times of a cycle or a trace: at least two, finite, >= 0, strictly increasing;
/// the error names the first offending index.
pub fn check_times(times: &[f64]) -> Result<()> {
    if times.len() < 2 {
        return Err(CoreError::invalid(
            "times",
            format!("a cycle needs at least two points, got {}", times.len()),
        ));
    }
    for (i, &t) in times.iter().enumerate() {
        if !t.is_finite() || t < 0.0 {
            return Err(CoreError::invalid(
                format!("times[{i}]"),
                format!("must be finite and >= 0, got {t}"),
            ));
        }
        if i > 0 && t <= times[i - 1] {
            return Err(CoreError::invalid(
                format!("times[{i}]"),
                format!("time must increase: {t} s follows {} s", times[i - 1]),
            ));
        }
    }
    Ok(())
}

impl Cycle {
    /// Times must start at 0 or later and increase strictly; flows finite and >= 0.
    pub fn new(times: Vec<f64>, flows: Vec<f64>, interpolation: Interpolation) -> Result<Self> {
        if times.len() != flows.len() {
            return Err(CoreError::invalid(
                "flows",
                format!("{} flows for {} times", flows.len(), times.len()),
            ));
        }
        check_times(&times)?;
        for (i, &q) in flows.iter().enumerate() {
            if !q.is_finite() || q < 0.0 {
                return Err(CoreError::invalid(
                    format!("flows[{i}]"),
                    format!("must be finite and >= 0, got {q}"),
                ));
            }
        }
        Ok(Cycle {
            times,
            flows,
            pressures: None,
            interpolation,
        })
    }

    /// A cycle that also gives the pressure (Pa, finite and >= 0) the pump must deliver
    /// each flow at, interpolated as the flows are.
    pub fn with_pressures(
        times: Vec<f64>,
        flows: Vec<f64>,
        pressures: Vec<f64>,
        interpolation: Interpolation,
    ) -> Result<Self> {
        let mut cycle = Cycle::new(times, flows, interpolation)?;
        if pressures.len() != cycle.times.len() {
            return Err(CoreError::invalid(
                "pressures",
                format!(
                    "{} pressures for {} times",
                    pressures.len(),
                    cycle.times.len()
                ),
            ));
        }
        for (i, &p) in pressures.iter().enumerate() {
            if !p.is_finite() || p < 0.0 {
                return Err(CoreError::invalid(
                    format!("pressures[{i}]"),
                    format!("must be finite and >= 0, got {p}"),
                ));
            }
            if p > crate::demand::MAX_PRESSURE {
                return Err(CoreError::invalid(
                    format!("pressures[{i}]"),
                    format!("{p:e} Pa is beyond any hydraulic pressure"),
                ));
            }
        }
        cycle.pressures = Some(pressures);
        Ok(cycle)
    }

    /// The same cycle with its flows times `factor` (> 0): a machine's cycle put on a
    /// pump family of another size.
    pub fn scaled(&self, factor: f64) -> Result<Self> {
        crate::error::require_positive("factor", factor)?;
        let mut out = self.clone();
        for q in &mut out.flows {
            *q *= factor;
        }
        Ok(out)
    }

    pub fn pressures(&self) -> Option<&[f64]> {
        self.pressures.as_deref()
    }
    /// The greatest pressure the cycle asks for, if it gives pressures.
    pub fn max_pressure(&self) -> Option<f64> {
        self.pressures
            .as_ref()
            .map(|p| p.iter().copied().fold(0.0, f64::max))
    }

    pub fn times(&self) -> &[f64] {
        &self.times
    }
    pub fn flows(&self) -> &[f64] {
        &self.flows
    }
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }
    pub fn start(&self) -> f64 {
        self.times[0]
    }
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The greatest demanded flow, m³/s.
    pub fn max_flow(&self) -> f64 {
        self.flows.iter().copied().fold(0.0, f64::max)
    }

    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.end() - self.start()
    }

    /// Control instant `k` of a controller with `period`: `start + k·period`.
    #[inline]
    pub fn instant(&self, k: usize, period: f64) -> f64 {
        self.start() + k as f64 * period
    }

    /// How many control instants of `period` fall before the end (`t_k < end`); the last
    /// one holds until the end.
    pub fn instant_count(&self, period: f64) -> usize {
        let estimate = (self.duration() / period).ceil().max(1.0) as usize;
        // Rounding of k·period: settle the count on the instants themselves.
        let mut n = estimate.saturating_sub(1).max(1);
        while self.instant(n, period) < self.end() {
            n += 1;
        }
        while n > 1 && self.instant(n - 1, period) >= self.end() {
            n -= 1;
        }
        n
    }

    /// The first control instant at or after `t` (an index, possibly past the end).
    pub fn first_instant_from(&self, t: f64, period: f64) -> usize {
        let mut k = ((t - self.start()) / period).floor().max(0.0) as usize;
        while self.instant(k, period) < t {
            k += 1;
        }
        while k > 0 && self.instant(k - 1, period) >= t {
            k -= 1;
        }
        k
    }

    /// The time until which the demand stays at its value at `t` (`t` itself where it
    /// changes continuously; the cycle's end at most).
    pub fn hold_end(&self, t: f64) -> f64 {
        let k = self.times.partition_point(|&x| x <= t);
        if k >= self.times.len() {
            return self.end().max(t);
        }
        if k == 0 {
            return self.times[0];
        }
        match self.interpolation {
            Interpolation::Step => self.times[k],
            Interpolation::Linear => {
                // Constant on flat segments: look ahead over equal values (of the
                // pressures too, where the cycle gives them).
                let flat = |j: usize| {
                    self.flows[j] == self.flows[k - 1]
                        && self.pressures.as_ref().is_none_or(|p| p[j] == p[k - 1])
                };
                let mut j = k;
                while j < self.times.len() && flat(j) {
                    j += 1;
                }
                if j == k {
                    t
                } else {
                    self.times[j - 1]
                }
            }
        }
    }

    /// The control instants of a controller with `period`, grouped into holds: runs of
    /// instants over which the demand (and the pressure, where the cycle gives them) keep
    /// the value they have at the run's first instant. Each hold lasts from its first
    /// instant to the next hold's (the last one to the cycle's end). The scorer decides
    /// once per hold; the schedule expands each into its instants.
    pub fn holds(&self, period: f64) -> Holds<'_> {
        Holds {
            cycle: self,
            period,
            n: self.instant_count(period),
            k: 0,
        }
    }

    /// Demand at time `t` (held constant outside the cycle).
    pub fn demand(&self, t: f64) -> f64 {
        self.value(&self.flows, t)
    }

    /// The pump pressure the cycle asks for at time `t`, if it gives pressures.
    pub fn pressure(&self, t: f64) -> Option<f64> {
        self.pressures.as_ref().map(|p| self.value(p, t))
    }

    /// `values` (one per time) at `t`, interpolated as the cycle says.
    fn value(&self, values: &[f64], t: f64) -> f64 {
        let k = self.times.partition_point(|&x| x <= t);
        if k == 0 {
            return values[0];
        }
        if k >= self.times.len() {
            return values[values.len() - 1];
        }
        match self.interpolation {
            Interpolation::Step => values[k - 1],
            Interpolation::Linear => {
                let (t0, t1) = (self.times[k - 1], self.times[k]);
                let w = (t - t0) / (t1 - t0);
                values[k - 1] * (1.0 - w) + values[k] * w
            }
        }
    }
}

/// A run of control instants of one constant demand: see [`Cycle::holds`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// Index of its first control instant, and of the first instant after it.
    pub first: usize,
    pub next: usize,
    /// Time of the first instant, and until when the hold lasts, s.
    pub t: f64,
    pub until: f64,
    /// Demand over the hold, m³/s.
    pub q: f64,
    /// The cycle's pump pressure over the hold, Pa, if it gives pressures.
    pub pressure: Option<f64>,
}

/// The holds of a cycle: [`Cycle::holds`].
#[derive(Debug, Clone)]
pub struct Holds<'a> {
    cycle: &'a Cycle,
    period: f64,
    n: usize,
    k: usize,
}

impl Iterator for Holds<'_> {
    type Item = Hold;

    fn next(&mut self) -> Option<Hold> {
        let (cycle, period, n, k) = (self.cycle, self.period, self.n, self.k);
        if k >= n {
            return None;
        }
        let t = cycle.instant(k, period);
        let next = cycle
            .first_instant_from(cycle.hold_end(t), period)
            .clamp(k + 1, n);
        let until = if next >= n {
            cycle.end()
        } else {
            cycle.instant(next, period)
        };
        self.k = next;
        Some(Hold {
            first: k,
            next,
            t,
            until,
            q: cycle.demand(t),
            pressure: cycle.pressure(t),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_lines() {
        let s = Cycle::new(
            vec![0.0, 1.0, 2.0],
            vec![1.0, 3.0, 0.0],
            Interpolation::Step,
        )
        .unwrap();
        assert_eq!(s.demand(0.5), 1.0);
        assert_eq!(s.demand(1.0), 3.0);
        assert_eq!(s.demand(5.0), 0.0);
        let l = Cycle::new(
            vec![0.0, 1.0, 2.0],
            vec![1.0, 3.0, 0.0],
            Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(l.demand(0.5), 2.0);
        assert_eq!(l.demand(1.5), 1.5);
    }

    #[test]
    fn control_instants_are_exact_multiples() {
        let c = Cycle::new(
            vec![0.0, 6.0, 60.0],
            vec![1.0, 2.0, 2.0],
            Interpolation::Step,
        )
        .unwrap();
        let period = 0.01;
        assert_eq!(c.instant_count(period), 6000);
        // The instant meant for 6 s reads the new step (accumulating 0.01 s does not).
        let k = c.first_instant_from(6.0, period);
        assert_eq!(k, 600);
        assert_eq!(c.demand(c.instant(k, period)), 2.0);
        let mut t = 0.0;
        for _ in 0..600 {
            t += period;
        }
        assert!(t < 6.0, "accumulated {t}");
        // A cycle shorter than a period still has its first instant.
        let short = Cycle::new(vec![1.0, 1.005], vec![0.0, 0.0], Interpolation::Step).unwrap();
        assert_eq!(short.instant_count(period), 1);
        assert_eq!(short.first_instant_from(1.0, period), 0);
        // Off-grid ends: the count is the instants strictly before the end.
        let odd = Cycle::new(vec![0.0, 0.035], vec![0.0, 0.0], Interpolation::Step).unwrap();
        assert_eq!(odd.instant_count(period), 4);
    }

    #[test]
    fn pressures_interpolate_as_the_flows_and_bad_ones_are_named() {
        let c = Cycle::with_pressures(
            vec![0.0, 1.0, 2.0],
            vec![1.0, 1.0, 1.0],
            vec![5e6, 15e6, 15e6],
            Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(c.pressure(0.5), Some(10e6));
        assert_eq!(c.pressure(9.0), Some(15e6));
        assert_eq!(c.max_pressure(), Some(15e6));
        // Flat flow but a rising pressure: not a hold.
        assert_eq!(c.hold_end(0.25), 0.25);
        assert_eq!(c.hold_end(1.5), 2.0);
        let e = Cycle::with_pressures(
            vec![0.0, 1.0],
            vec![0.0; 2],
            vec![1e6, -1.0],
            Interpolation::Step,
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("pressures[1]"), "{e}");
        let e = Cycle::with_pressures(vec![0.0, 1.0], vec![0.0; 2], vec![1e6], Interpolation::Step)
            .unwrap_err();
        assert!(e.to_string().starts_with("pressures"), "{e}");
        assert_eq!(
            Cycle::new(vec![0.0, 1.0], vec![1.0, 1.0], Interpolation::Step)
                .unwrap()
                .pressure(0.5),
            None
        );
        let doubled = c.scaled(2.0).unwrap();
        assert_eq!(doubled.demand(0.5), 2.0);
        assert_eq!(doubled.pressure(0.5), Some(10e6));
        assert!(c.scaled(0.0).is_err());
    }

    #[test]
    fn bad_cycles_name_the_point() {
        let e = Cycle::new(vec![0.0, 1.0, 1.0], vec![0.0; 3], Interpolation::Step).unwrap_err();
        assert!(e.to_string().contains("times[2]"), "{e}");
        let e = Cycle::new(vec![0.0, 1.0], vec![0.0, -1.0], Interpolation::Step).unwrap_err();
        assert!(e.to_string().contains("flows[1]"), "{e}");
    }
}
