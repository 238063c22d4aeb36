//! How a simulation runs (dhp-core `plant::options`): the integrator's settings and the
//! whole run's options, each setting not given the core's default (none is written
//! here), every one checked by the core when made.

use crate::arrays::optional_real;
use crate::controller::settings::PyControlSettings;
use crate::errors::DhpErr;
use dhp_core::plant::{Settings, SimulationOptions};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The plant integrator's settings (compiled core; defaults from the core).
#[pyclass(name = "IntegratorSettings", module = "dhp._dhp", frozen)]
#[derive(Clone)]
pub struct PyIntegratorSettings {
    pub inner: Settings,
}

impl PyIntegratorSettings {
    /// The core's defaults with each given setting replaced, checked by the core.
    fn of(
        rtol: Option<f64>,
        atol_scale: Option<f64>,
        fixed_step: Option<f64>,
        max_step: Option<f64>,
    ) -> PyResult<Self> {
        let d = Settings::default();
        let inner = Settings {
            rtol: rtol.unwrap_or(d.rtol),
            atol_scale: atol_scale.unwrap_or(d.atol_scale),
            fixed_step: fixed_step.or(d.fixed_step),
            max_step: max_step.unwrap_or(d.max_step),
            ..d
        };
        inner.validate().map_err(DhpErr)?;
        Ok(PyIntegratorSettings { inner })
    }
}

#[pymethods]
impl PyIntegratorSettings {
    #[new]
    #[pyo3(signature = (*, rtol=None, atol_scale=None, fixed_step=None, max_step=None))]
    fn new(
        rtol: Option<&Bound<'_, PyAny>>,
        atol_scale: Option<&Bound<'_, PyAny>>,
        fixed_step: Option<&Bound<'_, PyAny>>,
        max_step: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::of(
            optional_real(rtol, "rtol")?,
            optional_real(atol_scale, "atol_scale")?,
            optional_real(fixed_step, "fixed_step")?,
            optional_real(max_step, "max_step")?,
        )
    }
    #[getter]
    fn rtol(&self) -> f64 {
        self.inner.rtol
    }
    #[getter]
    fn atol_scale(&self) -> f64 {
        self.inner.atol_scale
    }
    #[getter]
    fn fixed_step(&self) -> Option<f64> {
        self.inner.fixed_step
    }
    #[getter]
    fn max_step(&self) -> f64 {
        self.inner.max_step
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyIntegratorSettings>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> PyResult<isize> {
        Err(pyo3::exceptions::PyTypeError::new_err(
            "unhashable type: 'IntegratorSettings'",
        ))
    }
    /// Pickles as the call that makes it.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let s = &self.inner;
        let args = (s.rtol, s.atol_scale, s.fixed_step, s.max_step);
        (
            py.get_type::<PyIntegratorSettings>().getattr("_restore")?,
            args,
        )
            .into_pyobject(py)
    }
    #[staticmethod]
    fn _restore(
        rtol: f64,
        atol_scale: f64,
        fixed_step: Option<f64>,
        max_step: f64,
    ) -> PyResult<Self> {
        Self::of(Some(rtol), Some(atol_scale), fixed_step, Some(max_step))
    }
    fn __repr__(&self) -> String {
        let s = &self.inner;
        let fixed = s.fixed_step.map_or("None".to_string(), |h| h.to_string());
        format!(
            "IntegratorSettings(rtol={}, atol_scale={}, fixed_step={fixed}, max_step={})",
            s.rtol, s.atol_scale, s.max_step
        )
    }
}

/// How a simulation runs (checked in the core when made).
#[pyclass(name = "SimulationOptions", module = "dhp._dhp", frozen)]
#[derive(Clone)]
pub struct PySimulationOptions {
    pub inner: SimulationOptions,
}

#[pymethods]
impl PySimulationOptions {
    #[new]
    #[pyo3(signature = (*, control=None, integrator=None, output_period=None, motor_tau=None,
                        drive_dynamics=None))]
    fn new(
        control: Option<PyRef<'_, PyControlSettings>>,
        integrator: Option<PyRef<'_, PyIntegratorSettings>>,
        output_period: Option<&Bound<'_, PyAny>>,
        motor_tau: Option<&Bound<'_, PyAny>>,
        drive_dynamics: Option<bool>,
    ) -> PyResult<Self> {
        let output_period = optional_real(output_period, "output_period")?;
        let motor_tau = optional_real(motor_tau, "motor_tau")?;
        let d = SimulationOptions::default();
        let inner = SimulationOptions {
            control: control.map_or(d.control.clone(), |c| c.inner.clone()),
            integrator: integrator.map_or(d.integrator.clone(), |i| i.inner.clone()),
            output_period: output_period.unwrap_or(d.output_period),
            motor_tau: motor_tau.or(d.motor_tau),
            drive_dynamics: drive_dynamics.unwrap_or(d.drive_dynamics),
        };
        inner.validate().map_err(DhpErr)?;
        Ok(PySimulationOptions { inner })
    }
    #[getter]
    fn control(&self) -> PyControlSettings {
        PyControlSettings {
            inner: self.inner.control.clone(),
        }
    }
    #[getter]
    fn integrator(&self) -> PyIntegratorSettings {
        PyIntegratorSettings {
            inner: self.inner.integrator.clone(),
        }
    }
    #[getter]
    fn output_period(&self) -> f64 {
        self.inner.output_period
    }
    #[getter]
    fn motor_tau(&self) -> Option<f64> {
        self.inner.motor_tau
    }
    #[getter]
    fn drive_dynamics(&self) -> bool {
        self.inner.drive_dynamics
    }
}
