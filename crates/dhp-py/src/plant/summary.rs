//! A run's summary as a dict, and the list of its figures (dhp-core `summary`).

use dhp_core::summary::{Kind, Summary, FIGURES};
use dhp_core::Status;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A summary as a dict of its figures (dhp-core `summary::FIGURES`, the one list of
/// them) and its time by status.
pub fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for figure in FIGURES {
        let value = (figure.value)(s);
        match figure.kind {
            Kind::Real => d.set_item(figure.name, value)?,
            Kind::Count => d.set_item(figure.name, value as u64)?,
        }
    }
    let times = PyDict::new(py);
    for status in Status::ALL {
        times.set_item(status.name(), s.time_by_status[status as usize])?;
    }
    d.set_item("time_by_status", times)?;
    Ok(d)
}

/// The summary's figures: (name, unit, meaning, kind "real" or "count"), in order.
#[pyfunction]
pub fn summary_schema() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
    FIGURES
        .iter()
        .map(|f| {
            let kind = match f.kind {
                Kind::Real => "real",
                Kind::Count => "count",
            };
            (f.name, f.unit, f.meaning, kind)
        })
        .collect()
}
