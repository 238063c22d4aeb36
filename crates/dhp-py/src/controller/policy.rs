//! The digital controller's switching policies (see dhp-core `controller::Policy`).

use crate::errors::DhpErr;
use dhp_core::controller::Policy;
use dhp_core::error::{require_finite, require_non_negative, require_positive};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// How the digital controller weighs a change of combination (compiled core).
#[pyclass(name = "Policy", module = "dhp._dhp", frozen)]
#[derive(Clone)]
pub struct PyPolicy {
    pub inner: Policy,
}

#[pymethods]
impl PyPolicy {
    /// The best point unless it saves no more than the switching margin (the default).
    #[staticmethod]
    fn greedy() -> Self {
        PyPolicy {
            inner: Policy::Greedy,
        }
    }
    /// Greedy, but a combination is kept at least `dwell` s while it can serve.
    #[staticmethod]
    fn min_dwell(dwell: f64) -> PyResult<Self> {
        require_non_negative("dwell", dwell).map_err(DhpErr)?;
        Ok(PyPolicy {
            inner: Policy::MinDwell { dwell },
        })
    }
    /// Switch only when the power saved over `horizon` s exceeds `switch_energy` J.
    #[staticmethod]
    fn cost_aware(horizon: f64, switch_energy: f64) -> PyResult<Self> {
        require_positive("horizon", horizon).map_err(DhpErr)?;
        require_non_negative("switch_energy", switch_energy).map_err(DhpErr)?;
        Ok(PyPolicy {
            inner: Policy::CostAware {
                horizon,
                switch_energy,
            },
        })
    }
    /// Follow a plan: from `times[k]` (s) on, combination `masks[k]` (bit masks).
    #[staticmethod]
    fn follow(times: Vec<f64>, masks: Vec<u32>) -> PyResult<Self> {
        for (k, &t) in times.iter().enumerate() {
            require_finite(&format!("plan.times[{k}]"), t).map_err(DhpErr)?;
        }
        Ok(PyPolicy {
            inner: Policy::Follow { times, masks },
        })
    }
    /// The policy's kind: greedy, min_dwell, cost_aware or follow.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            Policy::Greedy => "greedy",
            Policy::MinDwell { .. } => "min_dwell",
            Policy::CostAware { .. } => "cost_aware",
            Policy::Follow { .. } => "follow",
        }
    }
    /// Pickles as the constructor call that makes it (workers of a Dask sweep).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let class = py.get_type::<PyPolicy>();
        let (name, args): (&str, Bound<'py, PyTuple>) = match &self.inner {
            Policy::Greedy => ("greedy", PyTuple::empty(py)),
            Policy::MinDwell { dwell } => ("min_dwell", (*dwell,).into_pyobject(py)?),
            Policy::CostAware {
                horizon,
                switch_energy,
            } => ("cost_aware", (*horizon, *switch_energy).into_pyobject(py)?),
            Policy::Follow { times, masks } => {
                ("follow", (times.clone(), masks.clone()).into_pyobject(py)?)
            }
        };
        (class.getattr(name)?, args)
            .into_pyobject(py)
            .map(|t| t.into_any())
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyPolicy>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __hash__(&self) -> PyResult<isize> {
        Err(pyo3::exceptions::PyTypeError::new_err(
            "unhashable type: 'Policy'",
        ))
    }
    pub fn __repr__(&self) -> String {
        match &self.inner {
            Policy::Greedy => "Policy.greedy()".into(),
            Policy::MinDwell { dwell } => format!("Policy.min_dwell({dwell})"),
            Policy::CostAware {
                horizon,
                switch_energy,
            } => format!("Policy.cost_aware({horizon}, {switch_energy})"),
            Policy::Follow { times, .. } => format!("Policy.follow(<{} steps>)", times.len()),
        }
    }
}
