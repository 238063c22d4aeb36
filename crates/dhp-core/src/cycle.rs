//! Duty cycles: demanded flow over time.

use crate::error::{CoreError, Result};

/// How the demand runs between the cycle's points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Each value holds until the next time (steps).
    Step,
    /// Straight lines between points.
    Linear,
}

/// Demanded flow (m³/s) against time (s).
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle {
    times: Vec<f64>,
    flows: Vec<f64>,
    interpolation: Interpolation,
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
        if times.len() < 2 {
            return Err(CoreError::invalid(
                "times",
                "a cycle needs at least two points",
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
            interpolation,
        })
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

    /// Demand at time `t` (held constant outside the cycle).
    pub fn demand(&self, t: f64) -> f64 {
        let k = self.times.partition_point(|&x| x <= t);
        if k == 0 {
            return self.flows[0];
        }
        if k >= self.times.len() {
            return self.flows[self.flows.len() - 1];
        }
        match self.interpolation {
            Interpolation::Step => self.flows[k - 1],
            Interpolation::Linear => {
                let (t0, t1) = (self.times[k - 1], self.times[k]);
                let w = (t - t0) / (t1 - t0);
                self.flows[k - 1] * (1.0 - w) + self.flows[k] * w
            }
        }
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
    fn bad_cycles_name_the_point() {
        let e = Cycle::new(vec![0.0, 1.0, 1.0], vec![0.0; 3], Interpolation::Step).unwrap_err();
        assert!(e.to_string().contains("times[2]"), "{e}");
        let e = Cycle::new(vec![0.0, 1.0], vec![0.0, -1.0], Interpolation::Step).unwrap_err();
        assert!(e.to_string().contains("flows[1]"), "{e}");
    }
}
