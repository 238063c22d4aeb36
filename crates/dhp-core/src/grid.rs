//! Regular rectilinear grids and their multilinear interpolation.
//!
//! Outside its axes a grid clamps to the edge value (constant extension): loss maps
//! built from data sheets must not blow up when a controller probes past them. Callers
//! learn that a point was clamped, or fell in a cell that no data supports, through
//! [`Grid2::is_extrapolated`] / [`Grid3::is_extrapolated`].

use crate::error::{CoreError, Result};

/// One strictly increasing axis. Uniform axes are located by index arithmetic.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    nodes: Vec<f64>,
    /// `Some((first node, 1 / spacing))` when the nodes are evenly spaced.
    uniform: Option<(f64, f64)>,
}

/// Where a coordinate falls on an axis: the interpolation weight `w` applies to
/// node `upper`, `1 - w` to node `lower`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Located {
    pub lower: usize,
    pub upper: usize,
    pub weight: f64,
    /// The coordinate lay outside the axis and was clamped to its edge.
    pub clamped: bool,
}

impl Axis {
    /// An axis through `nodes`, which must be finite and strictly increasing.
    pub fn new(name: &str, nodes: Vec<f64>) -> Result<Self> {
        if nodes.is_empty() {
            return Err(CoreError::invalid(name, "axis needs at least one node"));
        }
        if let Some(i) = nodes.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::invalid(
                format!("{name}[{i}]"),
                format!("axis node must be finite, got {}", nodes[i]),
            ));
        }
        if let Some(i) = nodes.windows(2).position(|w| w[1] <= w[0]) {
            return Err(CoreError::invalid(
                name,
                format!(
                    "axis nodes must increase strictly, but node {} ({}) >= node {} ({})",
                    i,
                    nodes[i],
                    i + 1,
                    nodes[i + 1]
                ),
            ));
        }
        let uniform = Self::detect_uniform(&nodes);
        Ok(Axis { nodes, uniform })
    }

    /// `n` evenly spaced nodes from `start` to `stop` inclusive.
    pub fn uniform(name: &str, start: f64, stop: f64, n: usize) -> Result<Self> {
        if n < 2 {
            return Err(CoreError::invalid(name, "a uniform axis needs n >= 2"));
        }
        let step = (stop - start) / (n - 1) as f64;
        Self::new(name, (0..n).map(|i| start + step * i as f64).collect())
    }

    fn detect_uniform(nodes: &[f64]) -> Option<(f64, f64)> {
        if nodes.len() < 2 {
            return None;
        }
        let span = nodes[nodes.len() - 1] - nodes[0];
        let step = span / (nodes.len() - 1) as f64;
        // Evenly spaced to rounding: index arithmetic then lands in the right cell.
        let even = nodes
            .iter()
            .enumerate()
            .all(|(i, &x)| (x - (nodes[0] + step * i as f64)).abs() <= 1e-9 * span);
        even.then_some((nodes[0], 1.0 / step))
    }

    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    pub fn min(&self) -> f64 {
        self.nodes[0]
    }
    pub fn max(&self) -> f64 {
        self.nodes[self.nodes.len() - 1]
    }
    pub fn is_uniform(&self) -> bool {
        self.uniform.is_some()
    }

    /// Locates `x` on the axis, clamping outside it. A NaN gets a cell in range and a
    /// NaN weight.
    #[inline(always)]
    pub fn locate(&self, x: f64) -> Located {
        let n = self.nodes.len();
        if n == 1 {
            return Located {
                lower: 0,
                upper: 0,
                weight: 0.0,
                clamped: x != self.nodes[0],
            };
        }
        let last = n - 1;
        if x <= self.nodes[0] {
            return Located {
                lower: 0,
                upper: 1,
                weight: 0.0,
                clamped: x < self.nodes[0],
            };
        }
        if x >= self.nodes[last] {
            return Located {
                lower: last - 1,
                upper: last,
                weight: 1.0,
                clamped: x > self.nodes[last],
            };
        }
        match self.uniform {
            // Uniform: index and weight by arithmetic, no division.
            Some((x0, inv_step)) => {
                let t = (x - x0) * inv_step;
                let lower = (t as usize).min(last - 1);
                Located {
                    lower,
                    upper: lower + 1,
                    weight: (t - lower as f64).clamp(0.0, 1.0),
                    clamped: false,
                }
            }
            None => {
                // A NaN passes the edge tests above; keep its cell in range (its weight
                // stays NaN, so NaN propagates rather than panicking).
                let lower = self
                    .nodes
                    .partition_point(|&v| v <= x)
                    .saturating_sub(1)
                    .min(last - 1);
                let (a, b) = (self.nodes[lower], self.nodes[lower + 1]);
                Located {
                    lower,
                    upper: lower + 1,
                    weight: ((x - a) / (b - a)).clamp(0.0, 1.0),
                    clamped: false,
                }
            }
        }
    }

    /// The cell of `x` clamped into the axis, as (lower node, upper node, weight toward
    /// the upper): weight 0 below the first node, 1 above the last (a single node: (0, 0,
    /// 0)).
    /// On a uniform axis by arithmetic alone, without branches: for loops that place
    /// hundreds of values per call. A NaN gets the first cell and a NaN weight.
    #[inline(always)]
    pub fn cell(&self, x: f64) -> (usize, usize, f64) {
        let n = self.nodes.len();
        match self.uniform {
            Some((x0, inv_step)) if n >= 2 => {
                let last = (n - 1) as f64;
                let t = ((x - x0) * inv_step).clamp(0.0, last);
                // Truncation is the floor of t >= 0 (and through i32 one instruction each
                // way, where f64::floor may be a library call).
                let lower = t.min(last - 1.0) as i32;
                (lower as usize, lower as usize + 1, t - f64::from(lower))
            }
            _ => {
                let l = self.locate(x);
                (l.lower, l.upper, l.weight)
            }
        }
    }

    /// `1 / spacing` of a uniform axis.
    #[inline]
    pub fn inverse_step(&self) -> Option<f64> {
        self.uniform.map(|(_, inv)| inv)
    }

    /// The union of two axes' nodes (merging nodes that agree to 1e-12 of their
    /// magnitude, i.e. to rounding). A piecewise-linear function on either axis is
    /// exactly piecewise linear on the union, so maps resampled onto it interpolate to
    /// the same values. The tolerance is relative to the nodes themselves, not to the
    /// union's span: an axis of a far narrower span (0–25 MPa next to one reaching
    /// 1e17 Pa) keeps all its nodes.
    pub fn union(&self, other: &Axis) -> Axis {
        let mut all: Vec<f64> = self.nodes.iter().chain(&other.nodes).copied().collect();
        all.sort_by(f64::total_cmp);
        let mut nodes: Vec<f64> = Vec::with_capacity(all.len());
        for x in all {
            if nodes
                .last()
                .is_none_or(|&l| x - l > 1e-12 * l.abs().max(x.abs()))
            {
                nodes.push(x);
            }
        }
        let uniform = Self::detect_uniform(&nodes);
        Axis { nodes, uniform }
    }
}

fn check_values(name: &str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() != expected {
        return Err(CoreError::invalid(
            name,
            format!(
                "grid needs {expected} values (product of axis lengths), got {}",
                values.len()
            ),
        ));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::invalid(
            format!("{name}[{i}]"),
            format!("grid value must be finite, got {}", values[i]),
        ));
    }
    Ok(())
}

/// Values on a 2-D grid, `values[i * ny + j]` at `(x[i], y[j])`, bilinear in between.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid2 {
    x: Axis,
    y: Axis,
    values: Vec<f64>,
    /// Per node: does data support it? `is_extrapolated` reports cells with unsupported corners.
    covered: Vec<bool>,
    /// Made by [`Grid2::constant`] (no data, nothing to extrapolate), unlike a one-node
    /// grid built from data, which is extrapolated everywhere but at its node.
    constant: bool,
}

impl Grid2 {
    pub fn new(name: &str, x: Axis, y: Axis, values: Vec<f64>) -> Result<Self> {
        check_values(name, &values, x.len() * y.len())?;
        let covered = vec![true; values.len()];
        Ok(Grid2 {
            x,
            y,
            values,
            covered,
            constant: false,
        })
    }

    /// Replaces the data-support mask (one flag per node, same order as the values).
    pub fn with_coverage(mut self, covered: Vec<bool>) -> Result<Self> {
        if covered.len() != self.values.len() {
            return Err(CoreError::invalid(
                "covered",
                format!("needs {} flags, got {}", self.values.len(), covered.len()),
            ));
        }
        self.covered = covered;
        Ok(self)
    }

    /// A grid of one value everywhere (ideal, lossless units).
    pub fn constant(value: f64) -> Self {
        Grid2 {
            x: Axis::new("x", vec![0.0]).expect("one finite node"),
            y: Axis::new("y", vec![0.0]).expect("one finite node"),
            values: vec![value],
            covered: vec![true],
            constant: true,
        }
    }

    pub fn x(&self) -> &Axis {
        &self.x
    }
    pub fn y(&self) -> &Axis {
        &self.y
    }
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    pub fn covered(&self) -> &[bool] {
        &self.covered
    }

    /// The range of each axis that the data support (the covered nodes; all nodes if
    /// none is), or None for a grid without a range of data (constant, or one node on an
    /// axis).
    pub fn data_extent(&self) -> Option<[(f64, f64); 2]> {
        if self.is_constant() || self.x.len() < 2 || self.y.len() < 2 {
            return None;
        }
        let ny = self.y.len();
        Some(extent(&self.covered, |k| {
            [self.x.nodes()[k / ny], self.y.nodes()[k % ny]]
        }))
    }
    /// True for the grids of [`Grid2::constant`]: no axis, nothing to extrapolate.
    pub fn is_constant(&self) -> bool {
        self.constant
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.values[i * self.y.len() + j]
    }

    #[inline]
    pub fn eval_located(&self, lx: Located, ly: Located) -> f64 {
        let (wx, wy) = (lx.weight, ly.weight);
        let low = self.at(lx.lower, ly.lower) * (1.0 - wy) + self.at(lx.lower, ly.upper) * wy;
        let high = self.at(lx.upper, ly.lower) * (1.0 - wy) + self.at(lx.upper, ly.upper) * wy;
        low * (1.0 - wx) + high * wx
    }

    /// Bilinear value at `(x, y)`, clamped to the edge outside the axes.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        self.eval_located(self.x.locate(x), self.y.locate(y))
    }

    /// Whether `(x, y)` lies outside the axes or in a cell with a corner no data supports.
    pub fn is_extrapolated(&self, x: f64, y: f64) -> bool {
        self.is_extrapolated_located(self.x.locate(x), self.y.locate(y))
    }

    /// [`Self::is_extrapolated`] of a located point.
    #[inline]
    pub fn is_extrapolated_located(&self, lx: Located, ly: Located) -> bool {
        if self.is_constant() {
            return false;
        }
        if lx.clamped || ly.clamped {
            return true;
        }
        let ny = self.y.len();
        [lx.lower, lx.upper].iter().any(|&i| {
            [ly.lower, ly.upper]
                .iter()
                .any(|&j| !self.covered[i * ny + j])
        })
    }

    /// This grid's interpolant sampled on other axes (exact when they refine these).
    pub fn resample(&self, x: &Axis, y: &Axis) -> Grid2 {
        let mut values = Vec::with_capacity(x.len() * y.len());
        let mut covered = Vec::with_capacity(x.len() * y.len());
        for &xi in x.nodes() {
            for &yj in y.nodes() {
                values.push(self.eval(xi, yj));
                covered.push(!self.is_extrapolated(xi, yj));
            }
        }
        Grid2 {
            x: x.clone(),
            y: y.clone(),
            values,
            covered,
            constant: false,
        }
    }
}

/// Per axis, the least and greatest coordinate of the covered nodes (all nodes if none
/// is covered); `at(k)` gives node k's coordinates.
fn extent<const D: usize>(covered: &[bool], at: impl Fn(usize) -> [f64; D]) -> [(f64, f64); D] {
    let any = covered.iter().any(|&c| c);
    let mut out = [(f64::INFINITY, f64::NEG_INFINITY); D];
    for (k, &c) in covered.iter().enumerate() {
        if c || !any {
            for (d, v) in at(k).into_iter().enumerate() {
                out[d] = (out[d].0.min(v), out[d].1.max(v));
            }
        }
    }
    out
}

/// Values on a 3-D grid, `values[(i * ny + j) * nz + k]`, trilinear in between.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid3 {
    x: Axis,
    y: Axis,
    z: Axis,
    values: Vec<f64>,
    covered: Vec<bool>,
    /// Made by [`Grid3::constant`] (see [`Grid2`]'s flag).
    constant: bool,
}

impl Grid3 {
    pub fn new(name: &str, x: Axis, y: Axis, z: Axis, values: Vec<f64>) -> Result<Self> {
        check_values(name, &values, x.len() * y.len() * z.len())?;
        let covered = vec![true; values.len()];
        Ok(Grid3 {
            x,
            y,
            z,
            values,
            covered,
            constant: false,
        })
    }

    pub fn with_coverage(mut self, covered: Vec<bool>) -> Result<Self> {
        if covered.len() != self.values.len() {
            return Err(CoreError::invalid(
                "covered",
                format!("needs {} flags, got {}", self.values.len(), covered.len()),
            ));
        }
        self.covered = covered;
        Ok(self)
    }

    pub fn constant(value: f64) -> Self {
        let axis = || Axis::new("axis", vec![0.0]).expect("one finite node");
        Grid3 {
            x: axis(),
            y: axis(),
            z: axis(),
            values: vec![value],
            covered: vec![true],
            constant: true,
        }
    }

    pub fn x(&self) -> &Axis {
        &self.x
    }
    pub fn y(&self) -> &Axis {
        &self.y
    }
    pub fn z(&self) -> &Axis {
        &self.z
    }
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    pub fn covered(&self) -> &[bool] {
        &self.covered
    }

    /// The range of each axis that the data support (see [`Grid2::data_extent`]).
    pub fn data_extent(&self) -> Option<[(f64, f64); 3]> {
        if self.is_constant() || self.x.len() < 2 || self.y.len() < 2 {
            return None;
        }
        let (ny, nz) = (self.y.len(), self.z.len());
        Some(extent(&self.covered, |k| {
            [
                self.x.nodes()[k / (ny * nz)],
                self.y.nodes()[(k / nz) % ny],
                self.z.nodes()[k % nz],
            ]
        }))
    }
    /// True for the grids of [`Grid3::constant`].
    pub fn is_constant(&self) -> bool {
        self.constant
    }

    #[inline]
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.y.len() + j) * self.z.len() + k
    }

    /// Trilinear value at `(x, y, z)`, clamped to the edge outside the axes.
    #[inline]
    pub fn eval(&self, x: f64, y: f64, z: f64) -> f64 {
        let (lx, ly, lz) = (self.x.locate(x), self.y.locate(y), self.z.locate(z));
        let mut total = 0.0;
        for (i, wi) in [(lx.lower, 1.0 - lx.weight), (lx.upper, lx.weight)] {
            for (j, wj) in [(ly.lower, 1.0 - ly.weight), (ly.upper, ly.weight)] {
                for (k, wk) in [(lz.lower, 1.0 - lz.weight), (lz.upper, lz.weight)] {
                    total += wi * wj * wk * self.values[self.index(i, j, k)];
                }
            }
        }
        total
    }

    /// The 2-D slice over `(y, z)` at a fixed `x` (a variable unit at one speed).
    pub fn slice_x(&self, x: f64) -> Grid2 {
        let lx = self.x.locate(x);
        let mut values = Vec::with_capacity(self.y.len() * self.z.len());
        let mut covered = Vec::with_capacity(values.capacity());
        for j in 0..self.y.len() {
            for k in 0..self.z.len() {
                let (a, b) = (self.index(lx.lower, j, k), self.index(lx.upper, j, k));
                values.push(self.values[a] * (1.0 - lx.weight) + self.values[b] * lx.weight);
                covered.push(!lx.clamped && self.covered[a] && self.covered[b]);
            }
        }
        Grid2 {
            x: self.y.clone(),
            y: self.z.clone(),
            values,
            covered,
            constant: self.constant,
        }
    }

    pub fn is_extrapolated(&self, x: f64, y: f64, z: f64) -> bool {
        if self.is_constant() {
            return false;
        }
        let (lx, ly, lz) = (self.x.locate(x), self.y.locate(y), self.z.locate(z));
        if lx.clamped || ly.clamped || lz.clamped {
            return true;
        }
        for i in [lx.lower, lx.upper] {
            for j in [ly.lower, ly.upper] {
                for k in [lz.lower, lz.upper] {
                    if !self.covered[self.index(i, j, k)] {
                        return true;
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_is_where_locate_puts_a_value_clamped_to_the_axis() {
        let uniform = Axis::uniform("s", 10.0, 50.0, 5).unwrap();
        let uneven = Axis::new("s", vec![10.0, 12.0, 20.0, 45.0, 50.0]).unwrap();
        for axis in [&uniform, &uneven] {
            for k in 0..=120 {
                let x = 5.0 + 0.4 * k as f64;
                let (lower, upper, weight) = axis.cell(x);
                let l = axis.locate(x);
                assert_eq!((lower, upper), (l.lower, l.upper), "x {x}");
                assert!(
                    (weight - l.weight).abs() < 1e-12,
                    "x {x}: {weight} vs {}",
                    l.weight
                );
                // The cell's interpolation lands on the clamped value.
                let at = axis.nodes()[lower] * (1.0 - weight) + axis.nodes()[upper] * weight;
                assert!((at - x.clamp(10.0, 50.0)).abs() < 1e-9, "x {x}: {at}");
            }
        }
        let single = Axis::new("s", vec![3.0]).unwrap();
        assert_eq!(single.cell(7.0), (0, 0, 0.0));
    }

    fn plane(x: f64, y: f64) -> f64 {
        3.0 + 2.0 * x - 0.5 * y + 0.25 * x * y
    }

    #[test]
    fn bilinear_reproduces_a_bilinear_function_exactly() {
        let x = Axis::uniform("x", 0.0, 4.0, 5).unwrap();
        let y = Axis::new("y", vec![-1.0, 0.0, 2.5, 7.0]).unwrap();
        let mut v = vec![];
        for &xi in x.nodes() {
            for &yj in y.nodes() {
                v.push(plane(xi, yj));
            }
        }
        let g = Grid2::new("g", x, y, v).unwrap();
        for &(px, py) in &[(0.3, -0.7), (3.99, 6.9), (2.0, 2.5), (1.234, 4.321)] {
            assert!((g.eval(px, py) - plane(px, py)).abs() < 1e-12);
            assert!(!g.is_extrapolated(px, py));
        }
    }

    #[test]
    fn clamps_outside_and_says_so() {
        let x = Axis::uniform("x", 0.0, 1.0, 2).unwrap();
        let y = Axis::uniform("y", 0.0, 1.0, 2).unwrap();
        let g = Grid2::new("g", x, y, vec![0.0, 1.0, 2.0, 3.0]).unwrap();
        assert_eq!(g.eval(-5.0, 0.0), 0.0);
        assert_eq!(g.eval(5.0, 5.0), 3.0);
        assert!(g.is_extrapolated(-5.0, 0.5));
        assert!(!g.is_extrapolated(1.0, 1.0));
    }

    /// Found by `fuzz/` (map_from_table): a one-node grid built from data was taken for
    /// a constant one and never reported extrapolation, however far from its node.
    #[test]
    fn a_one_node_data_grid_is_extrapolated_off_its_node() {
        let x = Axis::new("speed", vec![1.8247e23]).unwrap();
        let y = Axis::new("pressure", vec![0.0]).unwrap();
        let g = Grid2::new("g", x.clone(), y.clone(), vec![20.0]).unwrap();
        assert!(!g.is_constant());
        assert!(g.is_extrapolated(0.0, 0.0));
        assert!(!g.is_extrapolated(1.8247e23, 0.0));
        assert_eq!(g.eval(0.0, 0.0), 20.0);
        let z = Axis::new("fraction", vec![1.0]).unwrap();
        let g3 = Grid3::new("g", x, y, z, vec![20.0]).unwrap();
        assert!(g3.is_extrapolated(0.0, 0.0, 1.0));
        // Sliced off its one speed node the grid is clamped: the slice's node has no data
        // behind it, so evaluating the slice even at its own node is extrapolation.
        let off = g3.slice_x(0.0);
        assert!(!off.covered()[0]);
        assert!(off.is_extrapolated(0.0, 1.0));
        // Sliced at that node the slice is the data itself.
        let on = g3.slice_x(1.8247e23);
        assert!(on.covered()[0]);
        assert!(!on.is_extrapolated(0.0, 1.0));
        assert!(on.is_extrapolated(0.5, 1.0));
        // The ideal units' grids stay constant: never extrapolated.
        assert!(!Grid2::constant(0.0).is_extrapolated(1e9, -1e9));
        assert!(!Grid3::constant(0.0).is_extrapolated(1e9, -1e9, 5.0));
        assert!(!Grid3::constant(0.0).slice_x(3.0).is_extrapolated(1e9, 2.0));
    }

    /// Found by `fuzz/` (search, through the shortlist build): locating NaN on an
    /// uneven axis underflowed `partition_point(..) - 1` and panicked.
    #[test]
    fn locating_nan_does_not_panic() {
        let even = Axis::uniform("e", 0.0, 1.0, 5).unwrap();
        let uneven = Axis::new("u", vec![0.0, 0.1, 0.5, 1.0]).unwrap();
        for axis in [&even, &uneven] {
            let l = axis.locate(f64::NAN);
            assert!(l.upper < axis.len() && l.upper == l.lower + 1, "{l:?}");
            assert!(
                l.weight.is_nan() || (0.0..=1.0).contains(&l.weight),
                "{l:?}"
            );
        }
        let g = Grid2::new("g", uneven.clone(), even, vec![1.0; 20]).unwrap();
        let _ = g.eval(f64::NAN, 0.5);
        let _ = g.is_extrapolated(0.5, f64::NAN);
    }

    #[test]
    fn uniform_and_nonuniform_locate_agree() {
        let u = Axis::uniform("u", 1.0, 10.0, 10).unwrap();
        assert!(u.is_uniform());
        let mut nodes = u.nodes().to_vec();
        nodes[3] += 1e-3; // no longer uniform
        let n = Axis::new("n", nodes).unwrap();
        assert!(!n.is_uniform());
        for k in 0..200 {
            let x = 0.5 + k as f64 * 0.05;
            let (a, b) = (u.locate(x), n.locate(x));
            if (x - 4.0).abs() > 0.01 {
                assert_eq!(a.lower, b.lower, "x = {x}");
            }
        }
    }

    #[test]
    fn rejects_bad_axes() {
        assert!(Axis::new("a", vec![]).is_err());
        assert!(Axis::new("a", vec![1.0, 1.0]).is_err());
        assert!(Axis::new("a", vec![0.0, f64::NAN]).is_err());
        let e = Axis::new("speed", vec![2.0, 1.0]).unwrap_err().to_string();
        assert!(e.contains("speed") && e.contains("increase"), "{e}");
    }

    #[test]
    fn union_refines_exactly() {
        let a = Axis::uniform("a", 0.0, 10.0, 3).unwrap();
        let b = Axis::new("b", vec![0.0, 2.0, 5.0, 12.0]).unwrap();
        let y = Axis::uniform("y", 0.0, 1.0, 2).unwrap();
        let g = Grid2::new(
            "g",
            a.clone(),
            y.clone(),
            vec![1.0, 2.0, 5.0, -1.0, 0.0, 4.0],
        )
        .unwrap();
        let u = a.union(&b);
        assert_eq!(u.nodes(), &[0.0, 2.0, 5.0, 10.0, 12.0]);
        let r = g.resample(&u, &y);
        for k in 0..=130 {
            let x = k as f64 * 0.1;
            for &yy in &[0.0, 0.3, 1.0] {
                assert!((g.eval(x, yy) - r.eval(x, yy)).abs() < 1e-12);
            }
        }
    }

    /// Found by `fuzz/` (search): merging union nodes closer than 1e-9 of the union's
    /// span collapsed a 0–25 MPa axis into one node next to an axis reaching 1.6e17 Pa,
    /// so a digital pump's combined table lost that unit's pressure dependence.
    #[test]
    fn union_keeps_a_narrow_axis_beside_a_wide_one() {
        let narrow = Axis::uniform("p", 0.0, 25e6, 26).unwrap();
        let wide = Axis::uniform("p", 0.0, 1.6388e17, 6).unwrap();
        let u = narrow.union(&wide);
        assert_eq!(u.len(), 26 + 5);
        let s = Axis::new("s", vec![0.0]).unwrap();
        let values: Vec<f64> = narrow.nodes().iter().map(|&p| 2.5e-12 * p).collect();
        let g = Grid2::new("g", s.clone(), narrow, values).unwrap();
        let r = g.resample(&s, &u);
        for &p in &[78.0, 1.5e6, 24.9e6, 1e12] {
            assert!((r.eval(0.0, p) - g.eval(0.0, p)).abs() <= 1e-12 * g.eval(0.0, p));
        }
        // Nodes that agree to rounding still merge.
        let a = Axis::new("a", vec![0.1 + 0.2, 1.0]).unwrap();
        let b = Axis::new("b", vec![0.3, 1.0]).unwrap();
        assert_eq!(a.union(&b).len(), 2);
    }

    #[test]
    fn trilinear_reproduces_a_trilinear_function() {
        let f = |x: f64, y: f64, z: f64| 1.0 + x - 2.0 * y + 0.5 * z + x * y * z;
        let x = Axis::uniform("x", 0.0, 1.0, 3).unwrap();
        let y = Axis::uniform("y", 0.0, 2.0, 4).unwrap();
        let z = Axis::new("z", vec![0.0, 0.5, 3.0]).unwrap();
        let mut v = vec![];
        for &a in x.nodes() {
            for &b in y.nodes() {
                for &c in z.nodes() {
                    v.push(f(a, b, c));
                }
            }
        }
        let g = Grid3::new("g", x, y, z, v).unwrap();
        assert!((g.eval(0.3, 1.1, 2.2) - f(0.3, 1.1, 2.2)).abs() < 1e-12);
        let s = g.slice_x(0.3);
        assert!((s.eval(1.1, 2.2) - f(0.3, 1.1, 2.2)).abs() < 1e-12);
    }
}
