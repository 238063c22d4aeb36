//! The controller's settings (dhp-core `controller::ControlSettings`): one object taken
//! by `simulate`, `score`, `schedule`, sweeps, the study and the FMU export. A setting
//! not given is the core's default, so no default is written here.

use crate::arrays::optional_real;
use crate::controller::policy::PyPolicy;
use crate::errors::{input_error, DhpErr};
use dhp_core::controller::{Commutation, ControlSettings};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// How the controller decides (compiled core; defaults from the core).
#[pyclass(name = "ControlSettings", module = "dhp._dhp", frozen)]
#[derive(Clone)]
pub struct PyControlSettings {
    pub inner: ControlSettings,
}

fn commutation_named(name: &str) -> PyResult<Commutation> {
    Commutation::from_name(name).ok_or_else(|| {
        let names: Vec<_> = Commutation::ALL
            .iter()
            .map(|m| format!("{:?}", m.name()))
            .collect();
        input_error(format!(
            "commutation: one of {}, got {name:?}",
            names.join(", ")
        ))
    })
}

/// A policy argument: a `dhp.Policy`, or None; anything else named.
fn policy_arg<'py>(policy: Option<&Bound<'py, PyAny>>) -> PyResult<Option<PyRef<'py, PyPolicy>>> {
    match policy {
        None => Ok(None),
        Some(p) if p.is_none() => Ok(None),
        Some(p) => p.extract::<PyRef<'py, PyPolicy>>().map(Some).map_err(|_| {
            let kind = p
                .get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string());
            input_error(format!(
                "policy: expected a dhp.Policy (Policy.greedy(), Policy.min_dwell(s), \
                 Policy.cost_aware(horizon, switch_energy), Schedule.policy()), got {kind}"
            ))
        }),
    }
}

impl PyControlSettings {
    /// `base` with each given setting replaced, checked by the core.
    fn with(
        base: &ControlSettings,
        control_period: Option<f64>,
        switch_margin: Option<f64>,
        policy: Option<PyRef<'_, PyPolicy>>,
        commutation: Option<&str>,
        margin_bandwidth: Option<f64>,
    ) -> PyResult<Self> {
        let mut inner = base.clone();
        if let Some(w) = margin_bandwidth {
            // 0: the loop open (the core's None).
            inner.margin_bandwidth = (w != 0.0).then_some(w);
        }
        if let Some(v) = control_period {
            inner.control_period = v;
        }
        if let Some(v) = switch_margin {
            inner.switch_margin = v;
        }
        if let Some(p) = policy {
            inner.policy = p.inner.clone();
        }
        if let Some(s) = commutation {
            inner.commutation = commutation_named(s)?;
        }
        inner.validate().map_err(DhpErr)?;
        Ok(PyControlSettings { inner })
    }
}

#[pymethods]
impl PyControlSettings {
    #[new]
    #[pyo3(signature = (*, control_period=None, switch_margin=None, policy=None, commutation=None, margin_bandwidth=None))]
    fn new(
        control_period: Option<&Bound<'_, PyAny>>,
        switch_margin: Option<&Bound<'_, PyAny>>,
        policy: Option<&Bound<'_, PyAny>>,
        commutation: Option<&str>,
        margin_bandwidth: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::with(
            &ControlSettings::default(),
            optional_real(control_period, "control_period")?,
            optional_real(switch_margin, "switch_margin")?,
            policy_arg(policy)?,
            commutation,
            optional_real(margin_bandwidth, "margin_bandwidth")?,
        )
    }
    /// A copy with the given settings replaced (the others kept).
    #[pyo3(signature = (*, control_period=None, switch_margin=None, policy=None, commutation=None, margin_bandwidth=None))]
    fn replace(
        &self,
        control_period: Option<&Bound<'_, PyAny>>,
        switch_margin: Option<&Bound<'_, PyAny>>,
        policy: Option<&Bound<'_, PyAny>>,
        commutation: Option<&str>,
        margin_bandwidth: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::with(
            &self.inner,
            optional_real(control_period, "control_period")?,
            optional_real(switch_margin, "switch_margin")?,
            policy_arg(policy)?,
            commutation,
            optional_real(margin_bandwidth, "margin_bandwidth")?,
        )
    }
    /// The paper's controller (10 ms, greedy with a 1 % margin, the speed stepped at the
    /// decision, no margin loop): what the paper's study runs; the default differs from it
    /// only in coordinating commutations.
    #[staticmethod]
    fn paper() -> Self {
        PyControlSettings {
            inner: ControlSettings::paper(),
        }
    }
    /// The names `commutation` takes.
    #[staticmethod]
    fn commutations() -> Vec<&'static str> {
        Commutation::ALL.iter().map(|m| m.name()).collect()
    }
    #[getter]
    fn control_period(&self) -> f64 {
        self.inner.control_period
    }
    #[getter]
    fn switch_margin(&self) -> f64 {
        self.inner.switch_margin
    }
    #[getter]
    fn policy(&self) -> PyPolicy {
        PyPolicy {
            inner: self.inner.policy.clone(),
        }
    }
    #[getter]
    fn commutation(&self) -> &'static str {
        self.inner.commutation.name()
    }
    /// The load-sensing margin loop's bandwidth, rad/s (0: open, the demand alone).
    #[getter]
    fn margin_bandwidth(&self) -> f64 {
        self.inner.margin_bandwidth.unwrap_or(0.0)
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyControlSettings>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> PyResult<isize> {
        Err(pyo3::exceptions::PyTypeError::new_err(
            "unhashable type: 'ControlSettings'",
        ))
    }
    /// Pickles as the call that makes it (workers of a sweep).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let class = py.get_type::<PyControlSettings>();
        let args = (
            self.inner.control_period,
            self.inner.switch_margin,
            self.policy(),
            self.commutation(),
            self.margin_bandwidth(),
        );
        (class.getattr("_restore")?, args).into_pyobject(py)
    }
    #[staticmethod]
    fn _restore(
        control_period: f64,
        switch_margin: f64,
        policy: PyRef<'_, PyPolicy>,
        commutation: &str,
        margin_bandwidth: f64,
    ) -> PyResult<Self> {
        Self::with(
            &ControlSettings::default(),
            Some(control_period),
            Some(switch_margin),
            Some(policy),
            Some(commutation),
            Some(margin_bandwidth),
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "ControlSettings(control_period={}, switch_margin={}, policy={}, commutation={:?}, \
             margin_bandwidth={})",
            self.inner.control_period,
            self.inner.switch_margin,
            self.policy().__repr__(),
            self.commutation(),
            self.margin_bandwidth()
        )
    }
}
