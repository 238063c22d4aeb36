//! The dhp exception tree and the mapping from core errors onto it.
//!
//! `DhpError(Exception)` is the root; the bad-input errors are also `ValueError`s
//! (`MapError`, `InputError`, `InfeasibleError`), a failed simulation is also a
//! `RuntimeError`. The classes are made once, at import, with two bases each, which
//! `create_exception!` cannot do.

use dhp_core::CoreError;
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use std::panic::{catch_unwind, AssertUnwindSafe};

type TypeCell = PyOnceLock<Py<PyType>>;

static DHP_ERROR: TypeCell = PyOnceLock::new();
static MAP_ERROR: TypeCell = PyOnceLock::new();
static INPUT_ERROR: TypeCell = PyOnceLock::new();
static INFEASIBLE_ERROR: TypeCell = PyOnceLock::new();
static SIMULATION_ERROR: TypeCell = PyOnceLock::new();

fn make_type<'py>(
    py: Python<'py>,
    name: &str,
    doc: &str,
    bases: Vec<Bound<'py, PyAny>>,
) -> PyResult<Py<PyType>> {
    let namespace = PyDict::new(py);
    namespace.set_item("__doc__", doc)?;
    namespace.set_item("__module__", "dhp")?;
    let bases = PyTuple::new(py, bases)?;
    let made = py
        .get_type::<PyType>()
        .call1((name, bases, namespace))?
        .cast_into::<PyType>()?;
    Ok(made.unbind())
}

/// Creates the exception classes and adds them to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let root = DHP_ERROR.get_or_try_init(py, || {
        make_type(
            py,
            "DhpError",
            "Base class of every error dhp raises.",
            vec![py.get_type::<PyException>().into_any()],
        )
    })?;
    m.add("DhpError", root.bind(py))?;
    let value = || py.get_type::<PyValueError>().into_any();
    let table: [(&TypeCell, &str, &str, Bound<'_, PyAny>); 4] = [
        (
            &MAP_ERROR,
            "MapError",
            "A loss map or data file is invalid; the message names file, row and column.",
            value(),
        ),
        (
            &INPUT_ERROR,
            "InputError",
            "An argument is outside its valid domain; the message names it.",
            value(),
        ),
        (
            &INFEASIBLE_ERROR,
            "InfeasibleError",
            "No operating point satisfies the request.",
            value(),
        ),
        (
            &SIMULATION_ERROR,
            "SimulationError",
            "The plant simulation could not proceed.",
            py.get_type::<PyRuntimeError>().into_any(),
        ),
    ];
    for (cell, name, doc, base) in table {
        let made = cell.get_or_try_init(py, || {
            make_type(py, name, doc, vec![root.bind(py).clone().into_any(), base])
        })?;
        m.add(name, made.bind(py))?;
    }
    Ok(())
}

fn raise(cell: &TypeCell, message: String) -> PyErr {
    Python::attach(|py| match cell.get(py) {
        Some(t) => PyErr::from_type(t.bind(py).clone(), message),
        None => PyValueError::new_err(message),
    })
}

/// A core error on its way to Python (the orphan rule forbids `From<CoreError> for PyErr`).
pub struct DhpErr(pub CoreError);

impl From<CoreError> for DhpErr {
    fn from(e: CoreError) -> Self {
        DhpErr(e)
    }
}

impl From<DhpErr> for PyErr {
    fn from(e: DhpErr) -> PyErr {
        let message = e.0.to_string();
        match e.0 {
            CoreError::InvalidInput { .. } => raise(&INPUT_ERROR, message),
            CoreError::Map(_) => raise(&MAP_ERROR, message),
            CoreError::Infeasible(_) => raise(&INFEASIBLE_ERROR, message),
            CoreError::Simulation(_) => raise(&SIMULATION_ERROR, message),
        }
    }
}

/// An input error raised from the binding itself (argument shapes and types).
pub fn input_error(message: impl Into<String>) -> PyErr {
    raise(&INPUT_ERROR, message.into())
}

/// Runs `f`, turning a Rust panic into a `DhpError` instead of letting it cross into Python.
pub fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(raise(
                &DHP_ERROR,
                format!("internal error in dhp (please report): {what}"),
            ))
        }
    }
}

/// Panics inside [`guarded`], for the test that proves a Rust panic reaches Python as a
/// `DhpError` (never a `PanicException`). Not part of the API.
#[pyfunction]
pub fn _internal_error_for_tests() -> PyResult<()> {
    guarded(|| {
        let empty: Vec<f64> = Vec::new();
        let index = empty.len() + 1;
        Ok(empty[index] as i64).map(|_| ())
    })
}
