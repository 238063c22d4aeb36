//! Gridding entry points of `dhp.maps`: `fit_grid`, `eval_grid`, `coverage`, the
//! default smoothing, and `scaled_unit` (a unit of another size from the same family).

use crate::arrays::slice;
use crate::errors::{guarded, DhpErr};
use crate::unit::PyFixedUnit;
use dhp_core::{coverage as core_coverage, family, gridfit, Axis};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use std::sync::Arc;

/// Adds this file's functions and `DEFAULT_SMOOTHING` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("DEFAULT_SMOOTHING", gridfit::DEFAULT_SMOOTHING)?;
    m.add_function(wrap_pyfunction!(fit_grid, m)?)?;
    m.add_function(wrap_pyfunction!(eval_grid, m)?)?;
    m.add_function(wrap_pyfunction!(coverage, m)?)?;
    m.add_function(wrap_pyfunction!(scaled_unit, m)?)?;
    Ok(())
}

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
        let out = crate::pool::detach(py, || gridfit::fit_grid(&axes, &refs, &values, smoothing))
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
        let out =
            crate::pool::detach(py, || core_coverage::coverage(&axes, &refs)).map_err(DhpErr)?;
        Ok(PyArray1::from_vec(py, out))
    })
}

/// The multilinear interpolant of `nodes` (C order) on `axes` at scattered `coords`,
/// clamped at the edges like the units' maps (see dhp-core `gridfit::eval_grid`).
#[pyfunction]
pub fn eval_grid<'py>(
    py: Python<'py>,
    axes: Vec<Vec<f64>>,
    nodes: PyReadonlyArray1<'py, f64>,
    coords: Vec<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guarded(|| {
        let axes = axes_from(axes)?;
        let nodes = slice(&nodes);
        let coords: Vec<_> = coords.iter().map(slice).collect();
        let refs: Vec<&[f64]> = coords.iter().map(|c| c.as_ref()).collect();
        let out =
            crate::pool::detach(py, || gridfit::eval_grid(&axes, &nodes, &refs)).map_err(DhpErr)?;
        Ok(PyArray1::from_vec(py, out))
    })
}

/// `unit` at `displacement` m³/rad, its losses scaled ∝ displacement (dhp-core
/// `family::scaled_unit`).
#[pyfunction]
pub fn scaled_unit(
    py: Python<'_>,
    unit: PyRef<'_, PyFixedUnit>,
    displacement: f64,
) -> PyResult<PyFixedUnit> {
    guarded(|| {
        let base = unit.inner.clone();
        let scaled =
            crate::pool::detach(py, || family::scaled_unit(&base, displacement)).map_err(DhpErr)?;
        Ok(PyFixedUnit {
            inner: Arc::new(scaled),
        })
    })
}
