//! "Which speed delivers exactly q?": the solve at the heart of every operating point.
//!
//! Every loss map is piecewise linear in speed (or displacement fraction) once the
//! pressure is fixed, so the question has an exact answer found by walking the map's
//! segments: on each segment the delivered flow is linear, and the root is one division.
//! No iteration tolerance, no fixed-point error: the delivered flow equals the demand to
//! rounding.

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
