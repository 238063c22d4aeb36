//! Operating points and the solve at their heart.
//!
//! Every loss map is piecewise linear in speed (or displacement fraction) once the
//! pressure is fixed, so "which speed delivers exactly q?" has an exact answer found by
//! walking the map's segments: on each segment the delivered flow is linear, and the
//! root is one division. No iteration tolerance, no fixed-point error: the delivered
//! flow equals the demand to rounding.

/// Highest load pressure of a demand, Pa (10 GPa: ten times the bulk modulus of oil).
pub const MAX_PRESSURE: f64 = 1e10;
/// Highest demanded flow, m³/s.
pub const MAX_FLOW: f64 = 1e3;
/// Highest shaft speed a pump may be given, rad/s (about 955 000 rpm).
pub const MAX_SPEED: f64 = 1e5;

/// A demand must be finite, non-negative and within [`MAX_FLOW`] and [`MAX_PRESSURE`]
/// (beyond them powers overflow; no hydraulic system comes near).
pub fn check_demand(q: f64, p: f64) -> crate::Result<()> {
    crate::error::require_non_negative("q", q)?;
    crate::error::require_non_negative("p", p)?;
    check_demand_limits(None, q, p)
}

/// The magnitude part of [`check_demand`]; `index` names the array entry.
pub fn check_demand_limits(index: Option<usize>, q: f64, p: f64) -> crate::Result<()> {
    let at = |name: &str| match index {
        Some(i) => format!("{name}[{i}]"),
        None => name.to_string(),
    };
    if q > MAX_FLOW {
        return Err(crate::CoreError::invalid(
            at("q"),
            format!("{q:e} m³/s is beyond any hydraulic flow (at most {MAX_FLOW:e} m³/s)"),
        ));
    }
    if p > MAX_PRESSURE {
        return Err(crate::CoreError::invalid(
            at("p"),
            format!("{p:e} Pa is beyond any hydraulic pressure (at most {MAX_PRESSURE:e} Pa)"),
        ));
    }
    Ok(())
}

/// How a demand was met.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Status {
    /// A combination (or displacement) delivers the demand within the speed range.
    Feasible = 0,
    /// Zero demand: all units vented at the standby speed (the VDP swivelled back).
    Standby = 1,
    /// The demand is below what any combination delivers at the lowest speed.
    BelowMinimum = 2,
    /// The demand is above what the pump delivers at the highest speed (or ε = 1).
    AboveMaximum = 3,
    /// Between the pump's least and greatest flow, yet no combination reaches it
    /// (a gap in the flow coverage of the design).
    Unreachable = 4,
}

impl Status {
    /// Every status, in code order.
    pub const ALL: [Status; 5] = [
        Status::Feasible,
        Status::Standby,
        Status::BelowMinimum,
        Status::AboveMaximum,
        Status::Unreachable,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Status::Feasible => "feasible",
            Status::Standby => "standby",
            Status::BelowMinimum => "below_minimum",
            Status::AboveMaximum => "above_maximum",
            Status::Unreachable => "unreachable",
        }
    }
    /// Whether the point has a speed and efficiencies (feasible or standby).
    pub fn is_served(self) -> bool {
        matches!(self, Status::Feasible | Status::Standby)
    }
}

/// The chosen operating point for one demand. For points that are not served, the
/// numeric fields are zero and `combination` is empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    pub status: Status,
    /// Bit i set: unit i is active (delivering to the system).
    pub combination: u32,
    /// Shaft speed, rad/s.
    pub speed: f64,
    /// Displacement fraction ε (variable pump); 1 for a digital pump.
    pub displacement_fraction: f64,
    /// Delivered flow, m³/s (equals the demand in continuous speed mode).
    pub flow: f64,
    pub eta_v: f64,
    pub eta_m: f64,
    pub eta_g: f64,
    /// Shaft torque, N·m (including the drag of vented units).
    pub torque: f64,
    /// Shaft power, W.
    pub power_in: f64,
    /// Hydraulic power delivered, W (pressure × delivered flow).
    pub power_out: f64,
}

impl OperatingPoint {
    pub fn unserved(status: Status) -> Self {
        OperatingPoint {
            status,
            combination: 0,
            speed: 0.0,
            displacement_fraction: 0.0,
            flow: 0.0,
            eta_v: 0.0,
            eta_m: 0.0,
            eta_g: 0.0,
            torque: 0.0,
            power_in: 0.0,
            power_out: 0.0,
        }
    }

    pub fn active_units(&self) -> u32 {
        self.combination.count_ones()
    }
}

/// The smallest `x >= q/d` with `x·d − L(x) = q`, where `L` is piecewise linear
/// through `(nodes[i], loss(i))` and constant beyond the end nodes (as the maps clamp).
/// Returns `None` when that `x` exceeds `x_max`. Needs `d > 0`, `q >= 0`, `L >= 0`.
#[inline]
pub fn solve_delivery(
    nodes: &[f64],
    loss: impl Fn(usize) -> f64,
    d: f64,
    q: f64,
    x_max: f64,
) -> Option<f64> {
    let x0 = q / d;
    if x0 > x_max {
        return None;
    }
    let n = nodes.len();
    let residual = |x: f64, l: f64| x * d - l - q;
    // Before the first node the loss is constant at loss(0).
    let mut left_x = x0;
    let mut k = if n == 1 || x0 < nodes[0] {
        let x = (q + loss(0)) / d;
        if n == 1 || x <= nodes[0] {
            return (x <= x_max).then_some(x);
        }
        left_x = nodes[0];
        0
    } else {
        nodes
            .partition_point(|&v| v <= x0)
            .saturating_sub(1)
            .min(n - 1)
    };
    // Loss at left_x on segment k (interpolated).
    let loss_at = |k: usize, x: f64| -> f64 {
        if k + 1 >= n {
            return loss(n - 1);
        }
        let (a, b) = (nodes[k], nodes[k + 1]);
        let w = ((x - a) / (b - a)).clamp(0.0, 1.0);
        loss(k) * (1.0 - w) + loss(k + 1) * w
    };
    let mut left_r = residual(left_x, loss_at(k, left_x));
    loop {
        if left_x > x_max {
            return None;
        }
        if k + 1 >= n {
            // Beyond the last node: constant loss.
            let x = (q + loss(n - 1)) / d;
            let x = x.max(left_x);
            return (x <= x_max).then_some(x);
        }
        let right_x = nodes[k + 1];
        let right_r = residual(right_x, loss(k + 1));
        if right_r >= 0.0 {
            let x = if right_r > left_r {
                left_x + (right_x - left_x) * (-left_r / (right_r - left_r))
            } else {
                left_x
            };
            return (x <= x_max).then_some(x);
        }
        left_x = right_x;
        left_r = right_r;
        k += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_loss_gives_q_over_d() {
        let x = solve_delivery(&[0.0], |_| 0.0, 2.0, 10.0, 100.0).unwrap();
        assert_eq!(x, 5.0);
        assert!(solve_delivery(&[0.0], |_| 0.0, 2.0, 10.0, 4.0).is_none());
    }

    #[test]
    fn exact_on_a_piecewise_linear_loss() {
        let nodes = [0.0, 10.0, 20.0, 40.0];
        let losses = [1.0, 2.0, 6.0, 7.0];
        let l = |x: f64| {
            let k = nodes.partition_point(|&v| v <= x).clamp(1, 3) - 1;
            let w = ((x - nodes[k]) / (nodes[k + 1] - nodes[k])).clamp(0.0, 1.0);
            losses[k] * (1.0 - w) + losses[k + 1] * w
        };
        for &q in &[0.0, 1.0, 5.0, 17.0, 30.0, 60.0, 200.0] {
            let x = solve_delivery(&nodes, |i| losses[i], 1.5, q, 1e9).unwrap();
            let delivered = x * 1.5 - l(x);
            assert!(
                (delivered - q).abs() < 1e-12 * q.max(1.0),
                "q {q}: x {x} gives {delivered}"
            );
        }
    }

    #[test]
    fn smallest_root_when_the_loss_rises_steeply() {
        // Loss grows faster than d on [10, 20]: the residual dips; the first root counts.
        let nodes = [0.0, 10.0, 20.0, 30.0];
        let losses = [0.0, 0.0, 30.0, 30.0];
        let x = solve_delivery(&nodes, |i| losses[i], 1.0, 5.0, 1e9).unwrap();
        assert!((x - 5.0).abs() < 1e-12);
        let x = solve_delivery(&nodes, |i| losses[i], 1.0, 12.0, 1e9).unwrap();
        assert!((x - 42.0).abs() < 1e-12, "{x}");
    }
}
