//! `Cycle`: the core's duty cycle (validated in Rust, dhp-core `cycle`), with the cycles
//! the core builds (`actuators`, `synthetic`) and the load-sensing settings (`load`).

pub mod actuators;
pub mod load;
pub mod synthetic;

use crate::arrays::slice;
use crate::errors::{guarded, input_error, DhpErr};
use dhp_core::cycle::{Cycle, Interpolation};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

/// Demanded flow (m³/s), and optionally the pump pressure (Pa) it is wanted at, over
/// time (s), step or linear between the points.
#[pyclass(name = "Cycle", module = "dhp._dhp", frozen)]
pub struct PyCycle {
    pub inner: Cycle,
}

fn interpolation(name: &str) -> PyResult<Interpolation> {
    match name {
        "step" => Ok(Interpolation::Step),
        "linear" => Ok(Interpolation::Linear),
        other => Err(input_error(format!(
            "interpolation: must be 'step' or 'linear', got {other:?}"
        ))),
    }
}

#[pymethods]
impl PyCycle {
    #[new]
    #[pyo3(signature = (times, flows, interpolation="step", pressures=None))]
    fn new(
        times: PyReadonlyArray1<'_, f64>,
        flows: PyReadonlyArray1<'_, f64>,
        interpolation: &str,
        pressures: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<Self> {
        guarded(|| {
            let kind = self::interpolation(interpolation)?;
            let (times, flows) = (slice(&times).into_owned(), slice(&flows).into_owned());
            let inner = match pressures {
                None => Cycle::new(times, flows, kind),
                Some(p) => Cycle::with_pressures(times, flows, slice(&p).into_owned(), kind),
            }
            .map_err(DhpErr)?;
            Ok(PyCycle { inner })
        })
    }
    /// Pump pressures at the cycle's times (Pa), or None for a flow-only cycle.
    #[getter]
    fn pressures<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.pressures().map(|p| PyArray1::from_slice(py, p))
    }
    /// Pressure at each time (held constant outside the cycle), Pa; None without pressures.
    fn pressure<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.pressures()?;
        let t = slice(&t);
        let out: Vec<f64> = crate::pool::detach(py, || {
            t.iter()
                .map(|&x| self.inner.pressure(x).unwrap_or(0.0))
                .collect()
        });
        Some(PyArray1::from_vec(py, out))
    }
    /// The same cycle with its flows times `factor` (> 0).
    fn scaled(&self, factor: f64) -> PyResult<Self> {
        Ok(PyCycle {
            inner: self.inner.scaled(factor).map_err(DhpErr)?,
        })
    }
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.times())
    }
    #[getter]
    fn flows<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.flows())
    }
    #[getter]
    fn interpolation(&self) -> &'static str {
        match self.inner.interpolation() {
            Interpolation::Step => "step",
            Interpolation::Linear => "linear",
        }
    }
    #[getter]
    fn start(&self) -> f64 {
        self.inner.start()
    }
    #[getter]
    fn end(&self) -> f64 {
        self.inner.end()
    }
    /// Demand at each time (held constant outside the cycle), m³/s.
    fn demand<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        let t = slice(&t);
        let out: Vec<f64> =
            crate::pool::detach(py, || t.iter().map(|&x| self.inner.demand(x)).collect());
        PyArray1::from_vec(py, out)
    }
    /// The control instants `start + k·period` before the end.
    fn instants<'py>(&self, py: Python<'py>, period: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        dhp_core::error::require_positive("period", period).map_err(DhpErr)?;
        let n = self.inner.instant_count(period);
        Ok(PyArray1::from_vec(
            py,
            (0..n).map(|k| self.inner.instant(k, period)).collect(),
        ))
    }
}
