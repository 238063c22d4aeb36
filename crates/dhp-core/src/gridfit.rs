//! Gridding scattered data: regularised least squares on a rectilinear grid.
//!
//! Catalogue data arrive as points along a few digitised curves, not on a grid. We
//! look for node values `z` whose multilinear interpolant passes close to every data
//! point while bending as little as possible:
//!
//! ```text
//! minimise  Σ_k (A_k·z − v_k)²  +  λ² Σ_axes Σ_nodes (second difference of z)²
//! ```
//!
//! (the "gridfit" idea of J. D'Errico). The curvature penalty fills cells with no data
//! smoothly and extends the map linearly beyond the data, which is what laminar
//! leakage (∝ Δp) and viscous drag (∝ ω) do. `λ = smoothing · ‖A‖_F / ‖R‖_F`, so
//! `smoothing` is relative and independent of the number of points; a small value
//! (default 1e-2) follows the data closely. The normal equations are banded (nodes are
//! numbered with the last axis fastest) and solved by a banded Cholesky factorisation.
//! [`eval_grid`] evaluates such node values at scattered points (the fit's residuals).

use crate::error::{CoreError, Result};
use crate::grid::{Axis, Located};

/// Default relative smoothing of [`fit_grid`].
pub const DEFAULT_SMOOTHING: f64 = 1e-2;

/// Node values (last axis fastest) of the regularised fit of `values` at `coords`.
///
/// `coords[d][k]` is the coordinate of point `k` on axis `d`; 1 to 3 axes.
pub fn fit_grid(
    axes: &[Axis],
    coords: &[&[f64]],
    values: &[f64],
    smoothing: f64,
) -> Result<Vec<f64>> {
    let dims = axes.len();
    if !(1..=3).contains(&dims) {
        return Err(CoreError::invalid(
            "axes",
            format!("1 to 3 axes supported, got {dims}"),
        ));
    }
    if coords.len() != dims {
        return Err(CoreError::invalid(
            "coords",
            format!("{} coordinate arrays for {dims} axes", coords.len()),
        ));
    }
    for (d, c) in coords.iter().enumerate() {
        crate::error::require_same_len(
            ("values", values.len()),
            (&format!("coords[{d}]"), c.len()),
        )?;
        if let Some(k) = c.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::invalid(
                format!("coords[{d}][{k}]"),
                "must be finite",
            ));
        }
    }
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::invalid(format!("values[{k}]"), "must be finite"));
    }
    if !(smoothing.is_finite() && smoothing > 0.0) {
        return Err(CoreError::invalid(
            "smoothing",
            format!("must be > 0, got {smoothing}"),
        ));
    }

    let lens: Vec<usize> = axes.iter().map(Axis::len).collect();
    let n: usize = lens.iter().product();
    let mut strides = vec![1usize; dims];
    for d in (0..dims.saturating_sub(1)).rev() {
        strides[d] = strides[d + 1] * lens[d + 1];
    }
    // Widest coupling: a cell's opposite corners, or a second difference along axis 0.
    let corner_span: usize = (0..dims).filter(|&d| lens[d] > 1).map(|d| strides[d]).sum();
    let curvature_span = (0..dims)
        .filter(|&d| lens[d] > 2)
        .map(|d| 2 * strides[d])
        .max()
        .unwrap_or(0);
    let band = corner_span.max(curvature_span);

    // The fit is linear in the values: solve for values / 2^k (an exact scaling) so
    // that data near f64::MAX cannot overflow the normal equations or the solve.
    let magnitude = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let unit = if magnitude.is_normal() {
        // 2^⌊log2 magnitude⌋: the exponent bits alone.
        f64::from_bits(magnitude.to_bits() & 0x7ff0_0000_0000_0000)
    } else {
        1.0
    };

    let mut normal = BandedSpd::zeros(n, band);
    let mut rhs = vec![0.0; n];
    let mut data_norm2 = 0.0;
    let mut corners: Vec<(usize, f64)> = Vec::with_capacity(8);
    for k in 0..values.len() {
        corners.clear();
        corners.push((0, 1.0));
        for d in 0..dims {
            let loc = axes[d].locate(coords[d][k]);
            let mut next = Vec::with_capacity(corners.len() * 2);
            for &(idx, w) in &corners {
                next.push((idx + loc.lower * strides[d], w * (1.0 - loc.weight)));
                if loc.upper != loc.lower {
                    next.push((idx + loc.upper * strides[d], w * loc.weight));
                }
            }
            corners = next;
        }
        corners.retain(|&(_, w)| w != 0.0);
        for &(a, wa) in &corners {
            rhs[a] += wa * (values[k] / unit);
            data_norm2 += wa * wa;
            for &(b, wb) in &corners {
                if b <= a {
                    normal.add(a, b, wa * wb);
                }
            }
        }
    }

    // Second differences along each axis, scaled to the axis' mean spacing so that
    // uneven axes are penalised like even ones.
    let mut rows: Vec<[(usize, f64); 3]> = Vec::new();
    for d in 0..dims {
        let nodes = axes[d].nodes();
        if nodes.len() < 3 {
            continue;
        }
        let mean_step = (nodes[nodes.len() - 1] - nodes[0]) / (nodes.len() - 1) as f64;
        for idx in 0..n {
            let i = (idx / strides[d]) % lens[d];
            if i == 0 || i == lens[d] - 1 {
                continue;
            }
            let (h1, h2) = (nodes[i] - nodes[i - 1], nodes[i + 1] - nodes[i]);
            let scale = 2.0 * mean_step * mean_step / (h1 + h2);
            rows.push([
                (idx - strides[d], scale / h1),
                (idx, -scale * (1.0 / h1 + 1.0 / h2)),
                (idx + strides[d], scale / h2),
            ]);
        }
    }
    let reg_norm2: f64 = rows.iter().flat_map(|r| r.iter()).map(|(_, c)| c * c).sum();
    if reg_norm2 > 0.0 {
        let lambda2 = smoothing * smoothing * data_norm2 / reg_norm2;
        for row in &rows {
            for &(a, ca) in row {
                for &(b, cb) in row {
                    if b <= a {
                        normal.add(a, b, lambda2 * ca * cb);
                    }
                }
            }
        }
    }

    normal.factor().map_err(|_| {
        CoreError::Map(format!(
            "{} points cannot determine a {} grid: too few points, or all on one line; \
             points must span every axis",
            values.len(),
            lens.iter()
                .map(|l| l.to_string())
                .collect::<Vec<_>>()
                .join("×")
        ))
    })?;
    let nodes: Vec<f64> = normal.solve(rhs).into_iter().map(|z| z * unit).collect();
    if let Some(i) = nodes.iter().position(|z| !z.is_finite()) {
        return Err(CoreError::Map(format!(
            "the fitted grid overflows at node {i} ({}): the values (up to {magnitude:e}) \
             are too large for the grid's extrapolation",
            nodes[i]
        )));
    }
    Ok(nodes)
}

/// Values at scattered points of the multilinear interpolant through `nodes` on `axes`
/// (node values with the last axis fastest, as [`fit_grid`] returns them), clamped to the
/// edge value outside the axes: the interpolation of [`crate::grid::Grid2::eval`] and
/// [`crate::grid::Grid3::eval`], in any number of dimensions.
///
/// `coords[d][k]` is the coordinate of point `k` on axis `d`. Used to measure a fit
/// against its data (the residuals) without building a pump unit.
pub fn eval_grid(axes: &[Axis], nodes: &[f64], coords: &[&[f64]]) -> Result<Vec<f64>> {
    let dims = axes.len();
    if dims == 0 {
        return Err(CoreError::invalid("axes", "at least one axis needed"));
    }
    if coords.len() != dims {
        return Err(CoreError::invalid(
            "coords",
            format!("{} coordinate arrays for {dims} axes", coords.len()),
        ));
    }
    let expected = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.len()))
        .ok_or_else(|| CoreError::invalid("axes", "too many nodes"))?;
    if nodes.len() != expected {
        return Err(CoreError::invalid(
            "nodes",
            format!(
                "the grid needs {expected} values (product of axis lengths), got {}",
                nodes.len()
            ),
        ));
    }
    if let Some(i) = nodes.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::invalid(
            format!("nodes[{i}]"),
            format!("must be finite, got {}", nodes[i]),
        ));
    }
    let points = coords[0].len();
    for (d, c) in coords.iter().enumerate() {
        crate::error::require_same_len(("coords[0]", points), (&format!("coords[{d}]"), c.len()))?;
        if let Some(k) = c.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::invalid(
                format!("coords[{d}][{k}]"),
                format!("must be finite, got {}", c[k]),
            ));
        }
    }
    let mut strides = vec![1usize; dims];
    for d in (0..dims - 1).rev() {
        strides[d] = strides[d + 1] * axes[d + 1].len();
    }
    let mut located = Vec::with_capacity(dims);
    let out = (0..points)
        .map(|k| {
            located.clear();
            located.extend((0..dims).map(|d| axes[d].locate(coords[d][k])));
            multilinear(nodes, &strides, &located, 0, 0)
        })
        .collect();
    Ok(out)
}

/// The interpolant from axis `d` on, at the cell whose corner on axes before `d` is at
/// `base`: the last axis is reduced first, as `Grid2::eval` does.
fn multilinear(
    nodes: &[f64],
    strides: &[usize],
    located: &[Located],
    d: usize,
    base: usize,
) -> f64 {
    if d == located.len() {
        return nodes[base];
    }
    let loc = located[d];
    let low = multilinear(
        nodes,
        strides,
        located,
        d + 1,
        base + loc.lower * strides[d],
    );
    if loc.upper == loc.lower {
        return low;
    }
    let high = multilinear(
        nodes,
        strides,
        located,
        d + 1,
        base + loc.upper * strides[d],
    );
    low * (1.0 - loc.weight) + high * loc.weight
}

/// A symmetric positive-definite matrix stored by its lower band, factored in place.
struct BandedSpd {
    n: usize,
    band: usize,
    /// `cells[i * (band + 1) + (i - j)]` holds entry `(i, j)` for `i - band <= j <= i`.
    cells: Vec<f64>,
}

impl BandedSpd {
    fn zeros(n: usize, band: usize) -> Self {
        BandedSpd {
            n,
            band,
            cells: vec![0.0; n * (band + 1)],
        }
    }

    #[inline]
    fn slot(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.band);
        i * (self.band + 1) + (i - j)
    }

    fn add(&mut self, i: usize, j: usize, v: f64) {
        let s = self.slot(i, j);
        self.cells[s] += v;
    }

    /// Cholesky `M = L·Lᵀ` within the band; fails if `M` is not positive definite.
    fn factor(&mut self) -> std::result::Result<(), ()> {
        let scale = (0..self.n)
            .map(|i| self.cells[self.slot(i, i)])
            .fold(0.0, f64::max);
        for i in 0..self.n {
            let first = i.saturating_sub(self.band);
            for j in first..=i {
                let mut sum = self.cells[self.slot(i, j)];
                for m in first.max(j.saturating_sub(self.band))..j {
                    sum -= self.cells[self.slot(i, m)] * self.cells[self.slot(j, m)];
                }
                if i == j {
                    if sum <= 1e-12 * scale || !sum.is_finite() {
                        return Err(());
                    }
                    let s = self.slot(i, i);
                    self.cells[s] = sum.sqrt();
                } else {
                    let s = self.slot(i, j);
                    self.cells[s] = sum / self.cells[self.slot(j, j)];
                }
            }
        }
        Ok(())
    }

    fn solve(&self, mut b: Vec<f64>) -> Vec<f64> {
        for i in 0..self.n {
            let first = i.saturating_sub(self.band);
            let mut sum = b[i];
            for (m, bm) in b.iter().enumerate().take(i).skip(first) {
                sum -= self.cells[self.slot(i, m)] * bm;
            }
            b[i] = sum / self.cells[self.slot(i, i)];
        }
        for i in (0..self.n).rev() {
            let last = (i + self.band).min(self.n - 1);
            let mut sum = b[i];
            for (m, bm) in b.iter().enumerate().take(last + 1).skip(i + 1) {
                sum -= self.cells[self.slot(m, i)] * bm;
            }
            b[i] = sum / self.cells[self.slot(i, i)];
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Grid2, Grid3};

    #[test]
    fn banded_cholesky_solves_a_known_system() {
        // Tridiagonal [4 1; 1 4 1; 1 4] x = b
        let mut m = BandedSpd::zeros(3, 1);
        for i in 0..3 {
            m.add(i, i, 4.0);
        }
        m.add(1, 0, 1.0);
        m.add(2, 1, 1.0);
        m.factor().unwrap();
        let x = m.solve(vec![5.0, 6.0, 5.0]);
        for v in x {
            assert!((v - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_bilinear_surface_is_fitted_exactly_from_scattered_curves() {
        // Curves at a few pressures, points not on grid nodes: the penalty vanishes on
        // (bi)linear functions, so the fit is exact up to rounding.
        let f = |s: f64, p: f64| 1e-6 * (2.0 + 0.01 * s + 3.0 * p + 0.02 * s * p);
        let (mut s, mut p, mut v) = (vec![], vec![], vec![]);
        for &pp in &[0.7, 3.3, 8.1] {
            for k in 0..13 {
                let ss = 40.0 + k as f64 * 11.7;
                s.push(ss);
                p.push(pp);
                v.push(f(ss, pp));
            }
        }
        let xs = Axis::uniform("speed", 30.0, 200.0, 12).unwrap();
        let ys = Axis::uniform("pressure", 0.0, 10.0, 9).unwrap();
        let z = fit_grid(&[xs.clone(), ys.clone()], &[&s, &p], &v, 0.05).unwrap();
        let g = Grid2::new("g", xs, ys, z).unwrap();
        for &(a, b) in &[(50.0, 1.0), (100.0, 5.0), (180.0, 9.5), (35.0, 0.1)] {
            assert!((g.eval(a, b) - f(a, b)).abs() < 1e-9 * f(a, b), "{a} {b}");
        }
    }

    #[test]
    fn a_smooth_surface_is_fitted_within_interpolation_error() {
        let f = |s: f64, p: f64| (s / 100.0).powi(2) + (p / 5.0).sqrt();
        let (mut s, mut p, mut v) = (vec![], vec![], vec![]);
        for &pp in &[1.0, 2.0, 4.0, 6.0, 8.0, 10.0] {
            for k in 0..30 {
                let ss = 50.0 + k as f64 * 5.0;
                s.push(ss);
                p.push(pp);
                v.push(f(ss, pp));
            }
        }
        let xs = Axis::uniform("speed", 50.0, 195.0, 30).unwrap();
        let ys = Axis::uniform("pressure", 1.0, 10.0, 19).unwrap();
        let z = fit_grid(&[xs.clone(), ys.clone()], &[&s, &p], &v, 1e-2).unwrap();
        let g = Grid2::new("g", xs, ys, z).unwrap();
        let worst = (0..s.len())
            .map(|k| (g.eval(s[k], p[k]) - v[k]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-3, "worst residual {worst}");
    }

    #[test]
    fn three_axes_and_too_few_points() {
        let f = |a: f64, b: f64, c: f64| a + 2.0 * b - c + 0.5 * a * c;
        let (mut x, mut y, mut z, mut v) = (vec![], vec![], vec![], vec![]);
        for &a in &[0.0, 1.0] {
            for &b in &[0.0, 0.5, 1.0] {
                for &c in &[0.1, 0.4, 0.9] {
                    x.push(a);
                    y.push(b);
                    z.push(c);
                    v.push(f(a, b, c));
                }
            }
        }
        let ax = [
            Axis::uniform("x", 0.0, 1.0, 2).unwrap(),
            Axis::uniform("y", 0.0, 1.0, 5).unwrap(),
            Axis::uniform("z", 0.0, 1.0, 6).unwrap(),
        ];
        let vals = fit_grid(&ax, &[&x, &y, &z], &v, 1e-2).unwrap();
        let g = Grid3::new("g", ax[0].clone(), ax[1].clone(), ax[2].clone(), vals).unwrap();
        assert!((g.eval(0.5, 0.3, 0.7) - f(0.5, 0.3, 0.7)).abs() < 1e-9);

        let err = fit_grid(&ax[..2], &[&[0.5], &[0.5]], &[1.0], 1e-2).unwrap_err();
        assert!(err.to_string().contains("too few points"), "{err}");
    }

    #[test]
    fn eval_grid_gives_hand_computed_values_clamped_at_the_edges() {
        // x = [0, 1, 3], y = [0, 2]; rows are x nodes: (1, 3), (2, 6), (5, 4).
        let ax = [
            Axis::new("x", vec![0.0, 1.0, 3.0]).unwrap(),
            Axis::new("y", vec![0.0, 2.0]).unwrap(),
        ];
        let nodes = [1.0, 3.0, 2.0, 6.0, 5.0, 4.0];
        let x = [0.5, 2.0, -1.0, 10.0, 1.0];
        let y = [1.0, 0.5, 5.0, -3.0, 2.0];
        let got = eval_grid(&ax, &nodes, &[&x, &y]).unwrap();
        // (0.5, 1): x0 -> 2, x1 -> 4, halfway: 3. (2, 0.5): x1 -> 2·0.75 + 6·0.25 = 3,
        // x2 -> 5·0.75 + 4·0.25 = 4.75, halfway: 3.875. Clamped: (0, 2) -> 3, (3, 0) -> 5.
        assert_eq!(got, vec![3.0, 3.875, 3.0, 5.0, 6.0]);

        let line = [Axis::new("t", vec![0.0, 10.0]).unwrap()];
        let got = eval_grid(&line, &[2.0, 4.0], &[&[2.5, 20.0, -1.0]]).unwrap();
        assert_eq!(got, vec![2.5, 4.0, 2.0]);
    }

    #[test]
    fn eval_grid_is_exact_on_multilinear_functions_in_four_dimensions() {
        let f =
            |p: [f64; 4]| 1.0 + 2.0 * p[0] - p[1] + 0.5 * p[2] * p[3] + p[0] * p[1] * p[2] * p[3];
        let ax = [
            Axis::new("a", vec![0.0, 0.3, 1.0]).unwrap(),
            Axis::new("b", vec![-1.0, 2.0]).unwrap(),
            Axis::new("c", vec![0.0, 1.0, 1.5, 4.0]).unwrap(),
            Axis::new("d", vec![1.0, 3.0]).unwrap(),
        ];
        let mut nodes = vec![];
        for &a in ax[0].nodes() {
            for &b in ax[1].nodes() {
                for &c in ax[2].nodes() {
                    for &d in ax[3].nodes() {
                        nodes.push(f([a, b, c, d]));
                    }
                }
            }
        }
        let pts = [
            [0.1, 0.0, 0.7, 2.9],
            [0.99, 1.5, 3.0, 1.2],
            [0.5, -0.5, 1.25, 2.0],
        ];
        let coords: Vec<Vec<f64>> = (0..4).map(|d| pts.iter().map(|p| p[d]).collect()).collect();
        let refs: Vec<&[f64]> = coords.iter().map(|c| c.as_slice()).collect();
        let got = eval_grid(&ax, &nodes, &refs).unwrap();
        for (g, p) in got.iter().zip(&pts) {
            assert!((g - f(*p)).abs() < 1e-12, "{g} vs {} at {p:?}", f(*p));
        }
    }

    #[test]
    fn eval_grid_agrees_with_grid2_and_grid3() {
        // A deterministic pseudo-random stream (no rand dependency in the core).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let xs = Axis::new("x", vec![0.0, 0.7, 1.1, 2.5, 4.0]).unwrap();
        let ys = Axis::uniform("y", -1.0, 1.0, 7).unwrap();
        let zs = Axis::new("z", vec![0.0, 0.05, 0.5, 1.0]).unwrap();
        let v2: Vec<f64> = (0..xs.len() * ys.len()).map(|_| 1e-5 * next()).collect();
        let v3: Vec<f64> = (0..xs.len() * ys.len() * zs.len())
            .map(|_| 20.0 * next())
            .collect();
        let g2 = Grid2::new("g2", xs.clone(), ys.clone(), v2.clone()).unwrap();
        let g3 = Grid3::new("g3", xs.clone(), ys.clone(), zs.clone(), v3.clone()).unwrap();
        // Inside and outside every axis.
        let n = 500;
        let x: Vec<f64> = (0..n).map(|_| -0.5 + 5.0 * next()).collect();
        let y: Vec<f64> = (0..n).map(|_| -1.3 + 2.6 * next()).collect();
        let z: Vec<f64> = (0..n).map(|_| -0.1 + 1.2 * next()).collect();
        let two = eval_grid(&[xs.clone(), ys.clone()], &v2, &[&x, &y]).unwrap();
        let three = eval_grid(&[xs, ys, zs], &v3, &[&x, &y, &z]).unwrap();
        for k in 0..n {
            let (a, b) = (g2.eval(x[k], y[k]), g3.eval(x[k], y[k], z[k]));
            assert_eq!(two[k], a, "point {k}");
            assert!(
                (three[k] - b).abs() <= 1e-14 * b.abs().max(1.0),
                "point {k}"
            );
        }
    }

    #[test]
    fn eval_grid_names_bad_input() {
        let ax = [Axis::uniform("x", 0.0, 1.0, 3).unwrap()];
        let err = eval_grid(&ax, &[1.0, 2.0], &[&[0.5]]).unwrap_err();
        assert!(err.to_string().contains("needs 3 values"), "{err}");
        let err = eval_grid(&ax, &[1.0, f64::NAN, 2.0], &[&[0.5]]).unwrap_err();
        assert!(err.to_string().starts_with("nodes[1]"), "{err}");
        let err = eval_grid(&ax, &[1.0, 2.0, 3.0], &[&[0.5, f64::INFINITY]]).unwrap_err();
        assert!(err.to_string().starts_with("coords[0][1]"), "{err}");
        let err = eval_grid(&ax, &[1.0, 2.0, 3.0], &[&[0.5], &[0.5]]).unwrap_err();
        assert!(
            err.to_string().contains("2 coordinate arrays for 1 axes"),
            "{err}"
        );
        let two = [ax[0].clone(), ax[0].clone()];
        let err = eval_grid(&two, &[0.0; 9], &[&[0.5, 0.1], &[0.5]]).unwrap_err();
        assert!(err.to_string().starts_with("coords[1]"), "{err}");
        assert!(eval_grid(&[], &[], &[]).is_err());
    }

    /// Found by `fuzz/` (map_from_table): values near f64::MAX overflowed the normal
    /// equations, and fit_grid returned Ok with NaN nodes.
    #[test]
    fn huge_values_fit_or_fail_but_never_give_nan() {
        let xs = Axis::uniform("speed", 0.0, 1.0, 4).unwrap();
        let ys = Axis::uniform("pressure", 0.0, 1.0, 3).unwrap();
        let (mut s, mut p) = (vec![], vec![]);
        for k in 0..20 {
            s.push((k % 5) as f64 / 4.0);
            p.push((k % 4) as f64 / 3.0);
        }
        // A constant just below f64::MAX: reproduced exactly (the penalty vanishes on it).
        let v = vec![1e308; s.len()];
        let z = fit_grid(&[xs.clone(), ys.clone()], &[&s, &p], &v, 1e-2).unwrap();
        assert!(
            z.iter().all(|&z| (z - 1e308).abs() <= 1e-9 * 1e308),
            "{z:?}"
        );
        // Tiny values scale the other way and fit just as well.
        for tiny in [1e-300, 5e-324] {
            let v = vec![tiny; s.len()];
            let z = fit_grid(&[xs.clone(), ys.clone()], &[&s, &p], &v, 1e-2).unwrap();
            assert!(z.iter().all(|&z| z.is_finite() && z >= 0.0), "{z:?}");
        }
        // The fuzzer's input: f64::MAX at a clamped point next to small values on a
        // tiny speed span, with dhp.maps' zero-leakage rows at Δp = 0.
        let xs = Axis::uniform("speed", 0.0, 1.52e-18, 6).unwrap();
        let ys = Axis::uniform("pressure", 0.0, 16.0, 23).unwrap();
        let mut s = vec![0.0, 0.0, 1.52e-18];
        let mut p = vec![-6.875073743334775e303, 1.3, 1.3];
        let mut v = vec![f64::MAX, 4.0, 0.0];
        for &x in xs.nodes() {
            s.push(x);
            p.push(0.0);
            v.push(0.0);
        }
        match fit_grid(&[xs, ys], &[&s, &p], &v, 0.104) {
            Ok(z) => assert!(z.iter().all(|z| z.is_finite()), "{z:?}"),
            Err(e) => assert!(matches!(e, CoreError::Map(_)), "{e}"),
        }
    }
}
