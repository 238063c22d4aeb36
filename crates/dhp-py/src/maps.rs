//! Gridding entry points: `fit_grid` and `coverage`.

use crate::arrays::slice;
use crate::errors::{guarded, DhpErr};
use dhp_core::{coverage as core_coverage, gridfit, Axis};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

fn axes_from(nodes: Vec<Vec<f64>>) -> Result<Vec<Axis>, DhpErr> {
    nodes
        .into_iter()
        .enumerate()
        .map(|(d, n)| Axis::new(&format!("axes[{d}]"), n).map_err(DhpErr))
        .collect()
}

/// Regularised least-squares node values (C order) of scattered `values` at `coords`.
#[pyfunction]
#[pyo3(signature = (axes, coords, values, smoothing=gridfit::DEFAULT_SMOOTHING))]
pub fn fit_grid<'py>(
    py: Python<'py>,
    axes: Vec<Vec<f64>>,
    coords: Vec<PyReadonlyArray1<'py, f64>>,
    values: PyReadonlyArray1<'py, f64>,
    smoothing: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guarded(|| {
        let axes = axes_from(axes)?;
        let coords: Vec<_> = coords.iter().map(slice).collect();
        let values = slice(&values);
        let refs: Vec<&[f64]> = coords.iter().map(|c| c.as_ref()).collect();
        let out = py
            .detach(|| gridfit::fit_grid(&axes, &refs, &values, smoothing))
            .map_err(DhpErr)?;
        Ok(PyArray1::from_vec(py, out))
    })
}

/// One flag per node (C order): whether the data support it (see dhp-core `coverage`).
#[pyfunction]
pub fn coverage<'py>(
    py: Python<'py>,
    axes: Vec<Vec<f64>>,
    coords: Vec<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    guarded(|| {
        let axes = axes_from(axes)?;
        let coords: Vec<_> = coords.iter().map(slice).collect();
        let refs: Vec<&[f64]> = coords.iter().map(|c| c.as_ref()).collect();
        let out = py
            .detach(|| core_coverage::coverage(&axes, &refs))
            .map_err(DhpErr)?;
        Ok(PyArray1::from_vec(py, out))
    })
}
