//! `dhp._dhp`: the thin binding of dhp-core. It converts arguments, releases the GIL
//! around core work, and maps core errors onto the dhp exception tree. No physics here.

mod alloc;
mod arrays;
mod circuit;
mod cycle;
mod errors;
mod maps;
mod plant;
mod pumps;
mod sweep;
mod units;

use pyo3::prelude::*;

/// Large freed blocks (result columns) are kept for the next batch: see [`alloc`].
#[global_allocator]
static ALLOCATOR: alloc::Retaining = alloc::Retaining::new();

#[pymodule]
fn _dhp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_function(wrap_pyfunction!(errors::_internal_error_for_tests, m)?)?;
    m.add_class::<units::PyFixedUnit>()?;
    m.add_class::<units::PyVariableUnit>()?;
    m.add_class::<pumps::PyOperatingPoint>()?;
    m.add_class::<pumps::PyDigitalPump>()?;
    m.add_class::<pumps::PyVariableDisplacementPump>()?;
    m.add_function(wrap_pyfunction!(pumps::status_names, m)?)?;
    m.add_class::<cycle::PyCycle>()?;
    m.add_class::<circuit::PyCircuit>()?;
    m.add_class::<cycle::PySimulationOptions>()?;
    m.add_function(wrap_pyfunction!(plant::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(plant::score, m)?)?;
    m.add_function(wrap_pyfunction!(plant::relief_static_pressure, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::family_unit, m)?)?;
    maps::register(m)?;
    Ok(())
}
