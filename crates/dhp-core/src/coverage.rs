//! Which grid nodes the data actually support (interpolation) and which the gridding
//! invented (extrapolation).
//!
//! - 1 axis: nodes within the data's range.
//! - 2 axes: nodes inside the convex hull of the data points (axes scaled to their span).
//! - 3 axes: data sheets give layers (curves at a few speeds or displacement settings).
//!   We take the axis with the fewest distinct data values as the layer axis; a node is
//!   supported when it lies between two layers and inside the 2-D hull of both. Data
//!   with no layering (more distinct values than half the points on every axis) fall
//!   back to the bounding box.

use crate::error::{CoreError, Result};
use crate::grid::Axis;

const TOL: f64 = 1e-9;

/// One flag per node (last axis fastest): is it inside the data?
pub fn coverage(axes: &[Axis], coords: &[&[f64]]) -> Result<Vec<bool>> {
    if axes.len() != coords.len() || !(1..=3).contains(&axes.len()) {
        return Err(CoreError::invalid(
            "coords",
            "1 to 3 axes, one coordinate array each",
        ));
    }
    let npts = coords[0].len();
    if npts == 0 || coords.iter().any(|c| c.len() != npts) {
        return Err(CoreError::invalid(
            "coords",
            "coordinate arrays must be non-empty and of one length",
        ));
    }
    let scale: Vec<(f64, f64)> = coords
        .iter()
        .map(|c| {
            let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo, if hi > lo { hi - lo } else { 1.0 })
        })
        .collect();
    let norm = |d: usize, x: f64| (x - scale[d].0) / scale[d].1;
    let nodes: Vec<&[f64]> = axes.iter().map(Axis::nodes).collect();
    match axes.len() {
        1 => Ok(nodes[0]
            .iter()
            .map(|&x| (-TOL..=1.0 + TOL).contains(&norm(0, x)))
            .collect()),
        2 => {
            let pts: Vec<(f64, f64)> = (0..npts)
                .map(|k| (norm(0, coords[0][k]), norm(1, coords[1][k])))
                .collect();
            let hull = Hull::new(pts);
            let mut out = Vec::with_capacity(nodes[0].len() * nodes[1].len());
            for &x in nodes[0] {
                for &y in nodes[1] {
                    out.push(hull.contains((norm(0, x), norm(1, y))));
                }
            }
            Ok(out)
        }
        _ => Ok(coverage3(&nodes, coords, &norm)),
    }
}

fn distinct(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let span = (v[v.len() - 1] - v[0]).abs().max(f64::MIN_POSITIVE);
    v.dedup_by(|a, b| (*a - *b).abs() <= TOL * span);
    v
}

fn coverage3(nodes: &[&[f64]], coords: &[&[f64]], norm: &dyn Fn(usize, f64) -> f64) -> Vec<bool> {
    let npts = coords[0].len();
    let levels: Vec<Vec<f64>> = coords.iter().map(|c| distinct(c)).collect();
    let layer_axis = (0..3).min_by_key(|&d| levels[d].len()).expect("three axes");
    let n_total = nodes[0].len() * nodes[1].len() * nodes[2].len();
    let index = |i: usize, j: usize, k: usize| (i * nodes[1].len() + j) * nodes[2].len() + k;

    if levels[layer_axis].len() * 2 > npts {
        // No layering: bounding box.
        let mut out = vec![false; n_total];
        for (i, &a) in nodes[0].iter().enumerate() {
            for (j, &b) in nodes[1].iter().enumerate() {
                for (k, &c) in nodes[2].iter().enumerate() {
                    out[index(i, j, k)] = [(0, a), (1, b), (2, c)]
                        .iter()
                        .all(|&(d, x)| (-TOL..=1.0 + TOL).contains(&norm(d, x)));
                }
            }
        }
        return out;
    }

    let others: Vec<usize> = (0..3).filter(|&d| d != layer_axis).collect();
    let layers = &levels[layer_axis];
    let span = (layers[layers.len() - 1] - layers[0])
        .abs()
        .max(f64::MIN_POSITIVE);
    let hulls: Vec<Hull> = layers
        .iter()
        .map(|&level| {
            let pts = (0..npts)
                .filter(|&k| (coords[layer_axis][k] - level).abs() <= TOL * span)
                .map(|k| {
                    (
                        norm(others[0], coords[others[0]][k]),
                        norm(others[1], coords[others[1]][k]),
                    )
                })
                .collect();
            Hull::new(pts)
        })
        .collect();

    let mut out = vec![false; n_total];
    for (i, &a) in nodes[0].iter().enumerate() {
        for (j, &b) in nodes[1].iter().enumerate() {
            for (k, &c) in nodes[2].iter().enumerate() {
                let x = [a, b, c];
                let level = x[layer_axis];
                let p = (norm(others[0], x[others[0]]), norm(others[1], x[others[1]]));
                let below = layers.iter().rposition(|&l| l <= level + TOL * span);
                let above = layers.iter().position(|&l| l >= level - TOL * span);
                out[index(i, j, k)] = match (below, above) {
                    (Some(lo), Some(hi)) => hulls[lo].contains(p) && hulls[hi].contains(p),
                    _ => false,
                };
            }
        }
    }
    out
}

/// Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise.
struct Hull {
    vertices: Vec<(f64, f64)>,
}

fn cross(o: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

impl Hull {
    fn new(mut pts: Vec<(f64, f64)>) -> Self {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        pts.dedup();
        if pts.len() < 3 {
            return Hull { vertices: pts };
        }
        let mut lower: Vec<(f64, f64)> = Vec::new();
        for &p in &pts {
            while lower.len() >= 2
                && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0
            {
                lower.pop();
            }
            lower.push(p);
        }
        let mut upper: Vec<(f64, f64)> = Vec::new();
        for &p in pts.iter().rev() {
            while upper.len() >= 2
                && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0
            {
                upper.pop();
            }
            upper.push(p);
        }
        lower.pop();
        upper.pop();
        lower.extend(upper);
        Hull { vertices: lower }
    }

    fn contains(&self, p: (f64, f64)) -> bool {
        let v = &self.vertices;
        match v.len() {
            0 => false,
            1 => (v[0].0 - p.0).abs() <= TOL && (v[0].1 - p.1).abs() <= TOL,
            2 => on_segment(v[0], v[1], p),
            n => {
                if (0..n).all(|i| cross(v[i], v[(i + 1) % n], p) >= -TOL) {
                    return true;
                }
                // Collinear data make a flat "polygon": accept points on its edges.
                (0..n).any(|i| on_segment(v[i], v[(i + 1) % n], p))
            }
        }
    }
}

fn on_segment(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> bool {
    let len2 = (b.0 - a.0).powi(2) + (b.1 - a.1).powi(2);
    if len2 == 0.0 {
        return (a.0 - p.0).abs() <= TOL && (a.1 - p.1).abs() <= TOL;
    }
    let t = ((p.0 - a.0) * (b.0 - a.0) + (p.1 - a.1) * (b.1 - a.1)) / len2;
    let d = cross(a, b, p).abs() / len2.sqrt();
    (-TOL..=1.0 + TOL).contains(&t) && d <= TOL
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_at_two_pressures_cover_the_band_between_them() {
        let (mut s, mut p) = (vec![], vec![]);
        for &pp in &[10.0, 20.0] {
            for k in 0..=10 {
                s.push(100.0 + 10.0 * k as f64);
                p.push(pp);
            }
        }
        let xs = Axis::uniform("s", 100.0, 200.0, 3).unwrap();
        let ys = Axis::uniform("p", 0.0, 20.0, 5).unwrap();
        let c = coverage(&[xs, ys], &[&s, &p]).unwrap();
        // p nodes 0, 5, 10, 15, 20: only 10..20 supported, at every speed node.
        let expected: Vec<bool> = (0..3)
            .flat_map(|_| [false, false, true, true, true])
            .collect();
        assert_eq!(c, expected);
    }

    #[test]
    fn layered_three_axis_data() {
        let (mut a, mut b, mut c) = (vec![], vec![], vec![]);
        for &layer in &[1.0, 2.0] {
            for &(x, y) in &[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)] {
                a.push(layer);
                b.push(x);
                c.push(y);
            }
        }
        let ax = [
            Axis::new("a", vec![1.0, 1.5, 3.0]).unwrap(),
            Axis::new("b", vec![0.0, 0.9]).unwrap(),
            Axis::new("c", vec![0.0, 0.9]).unwrap(),
        ];
        let cov = coverage(&ax, &[&a, &b, &c]).unwrap();
        // (b, c) = (0.9, 0.9) is outside the triangle; layer 3.0 is beyond the data.
        let expected = [
            true, true, true, false, // a = 1.0
            true, true, true, false, // a = 1.5
            false, false, false, false, // a = 3.0
        ];
        assert_eq!(cov, expected);
    }
}
