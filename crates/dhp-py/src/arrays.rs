//! Borrowing numpy arrays without copying where they are contiguous.

use crate::errors::{input_error, DhpErr};
use dhp_core::error::{require_all_non_negative, require_same_len};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use std::borrow::Cow;

/// The array's data as a slice: borrowed when contiguous, copied otherwise.
pub fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>) -> Cow<'a, [f64]> {
    match a.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(a.as_array().iter().copied().collect()),
    }
}

/// An n-dimensional array flattened in C order, with its shape.
pub fn flat_dyn(a: &PyReadonlyArrayDyn<'_, f64>) -> (Vec<f64>, Vec<usize>) {
    let view = a.as_array();
    (view.iter().copied().collect(), view.shape().to_vec())
}

/// Checks named argument arrays: one length, finite and non-negative.
pub fn check_inputs(arrays: &[(&str, &[f64])]) -> Result<(), DhpErr> {
    let (first_name, first) = arrays[0];
    for &(name, values) in arrays {
        require_same_len((first_name, first.len()), (name, values.len()))?;
        require_all_non_negative(name, values)?;
    }
    Ok(())
}

/// Applies `f` pointwise over `N` named input arrays of one length (GIL released):
/// the one loop behind every batch evaluation of a unit or a drive.
pub fn pointwise<'py, const N: usize, T: Send>(
    py: Python<'py>,
    names: [&str; N],
    inputs: [PyReadonlyArray1<'py, f64>; N],
    f: impl Fn([f64; N]) -> T + Send + Sync,
) -> PyResult<Vec<T>> {
    let columns: Vec<Cow<'_, [f64]>> = inputs.iter().map(slice).collect();
    let named: Vec<(&str, &[f64])> = names
        .iter()
        .zip(&columns)
        .map(|(&n, c)| (n, c.as_ref()))
        .collect();
    check_inputs(&named)?;
    let len = columns[0].len();
    Ok(crate::pool::detach(py, || {
        (0..len)
            .map(|i| f(std::array::from_fn(|k| columns[k][i])))
            .collect()
    }))
}

/// [`pointwise`] into a new numpy array.
pub fn map_points<'py, const N: usize, T: numpy::Element + Send>(
    py: Python<'py>,
    names: [&str; N],
    inputs: [PyReadonlyArray1<'py, f64>; N],
    f: impl Fn([f64; N]) -> T + Send + Sync,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    Ok(PyArray1::from_vec(py, pointwise(py, names, inputs, f)?))
}

/// Fails unless `shape` equals `expected`, naming the argument.
pub fn check_shape(name: &str, shape: &[usize], expected: &[usize]) -> PyResult<()> {
    if shape == expected {
        Ok(())
    } else {
        Err(input_error(format!(
            "{name}: shape {shape:?} does not match the axes {expected:?}"
        )))
    }
}

/// An optional number argument: `None` stays `None`; a real number (int, float, a
/// numpy scalar) is its value; anything else (a string, a bool, a complex number) is an
/// `InputError` naming `name`, as the Python layer's own check says it.
pub fn optional_real(value: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<f64>> {
    let Some(v) = value else { return Ok(None) };
    if v.is_none() {
        return Ok(None);
    }
    let py = v.py();
    let kind = v.get_type().name()?.to_string();
    let real = py.import("numbers")?.getattr("Real")?;
    if kind == "bool" || kind == "bool_" || !v.is_instance(&real)? {
        let shown: String = v.repr()?.to_string().chars().take(40).collect();
        return Err(input_error(format!(
            "{name}: expected a real number, got {kind} {shown}"
        )));
    }
    Ok(Some(v.extract::<f64>()?))
}
