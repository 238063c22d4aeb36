//! The load-sensing system's settings (dhp-core `load::LoadSensing`): one object for
//! the machine, taken where actuator traces become a cycle and where a run is against a
//! load-sensing load. A setting not given is the core's default.

use crate::arrays::optional_real;
use crate::errors::DhpErr;
use dhp_core::cycle::load::LoadSensing;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The load-sensing system's settings (compiled core; defaults from the core).
#[pyclass(name = "LoadSensing", module = "dhp._dhp", frozen)]
#[derive(Clone)]
pub struct PyLoadSensing {
    pub inner: LoadSensing,
}

impl PyLoadSensing {
    fn of(
        margin: Option<f64>,
        standby_pressure: Option<f64>,
        moving_flow: Option<f64>,
        relief_pressure: Option<f64>,
    ) -> PyResult<Self> {
        let d = LoadSensing::default();
        let inner = LoadSensing {
            margin: margin.unwrap_or(d.margin),
            standby_pressure: standby_pressure.or(d.standby_pressure),
            moving_flow: moving_flow.unwrap_or(d.moving_flow),
            relief_pressure: relief_pressure.or(d.relief_pressure),
        };
        inner.validate().map_err(DhpErr)?;
        Ok(PyLoadSensing { inner })
    }
}

#[pymethods]
impl PyLoadSensing {
    #[new]
    #[pyo3(signature = (*, margin=None, standby_pressure=None, moving_flow=None, relief_pressure=None))]
    fn new(
        margin: Option<&Bound<'_, PyAny>>,
        standby_pressure: Option<&Bound<'_, PyAny>>,
        moving_flow: Option<&Bound<'_, PyAny>>,
        relief_pressure: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::of(
            optional_real(margin, "margin")?,
            optional_real(standby_pressure, "standby_pressure")?,
            optional_real(moving_flow, "moving_flow")?,
            optional_real(relief_pressure, "relief_pressure")?,
        )
    }
    /// Pump pressure above the highest load, Pa (the plant's metering drop).
    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }
    /// The least pump pressure, Pa (None: the margin).
    #[getter]
    fn standby_pressure(&self) -> Option<f64> {
        self.inner.standby_pressure
    }
    /// An actuator moves when its supplied flow exceeds this, m³/s.
    #[getter]
    fn moving_flow(&self) -> f64 {
        self.inner.moving_flow
    }
    /// The safety valve's cracking pressure, Pa (None: 10 % above the cycle's highest
    /// pressure, at least 1 MPa).
    #[getter]
    fn relief_pressure(&self) -> Option<f64> {
        self.inner.relief_pressure
    }
    /// The safety valve's cracking pressure for a cycle whose highest pressure is
    /// `highest`, Pa (the one given, else the core's rule).
    fn relief_for(&self, highest: f64) -> f64 {
        self.inner.relief_for(highest)
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyLoadSensing>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> PyResult<isize> {
        Err(pyo3::exceptions::PyTypeError::new_err(
            "unhashable type: 'LoadSensing'",
        ))
    }
    /// Pickles as the call that makes it.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let s = &self.inner;
        let args = (
            s.margin,
            s.standby_pressure,
            s.moving_flow,
            s.relief_pressure,
        );
        (py.get_type::<PyLoadSensing>().getattr("_restore")?, args).into_pyobject(py)
    }
    #[staticmethod]
    fn _restore(
        margin: f64,
        standby_pressure: Option<f64>,
        moving_flow: f64,
        relief_pressure: Option<f64>,
    ) -> PyResult<Self> {
        Self::of(
            Some(margin),
            standby_pressure,
            Some(moving_flow),
            relief_pressure,
        )
    }
    fn __repr__(&self) -> String {
        let s = &self.inner;
        let opt = |v: Option<f64>| v.map_or("None".to_string(), |x| x.to_string());
        format!(
            "LoadSensing(margin={}, standby_pressure={}, moving_flow={}, relief_pressure={})",
            s.margin,
            opt(s.standby_pressure),
            s.moving_flow,
            opt(s.relief_pressure)
        )
    }
}
