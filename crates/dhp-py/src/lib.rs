//! `dhp._dhp`: the thin binding of dhp-core. It converts arguments, releases the GIL
//! around core work, and maps core errors onto the dhp exception tree. No physics here.

mod arrays;
mod controller;
mod cycle;
mod drive;
mod errors;
mod fmu;
mod maps;
mod plant;
mod pool;
mod pump;
mod schedule;
mod sweep;
mod unit;

use pyo3::prelude::*;

/// The extension's own allocations (result columns above all) go to mimalloc, which keeps
/// freed memory mapped for a while before giving it back to the kernel, so repeated
/// batches do not pay first-touch page faults again. The `mimalloc` feature (on by
/// default) selects it; without it, the system allocator.
#[cfg(feature = "mimalloc")]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[pymodule]
fn _dhp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    pool::init();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("LS_MARGIN", dhp_core::cycle::load::DEFAULT_MARGIN)?;
    errors::register(m)?;
    m.add_function(wrap_pyfunction!(errors::_internal_error_for_tests, m)?)?;
    m.add_class::<unit::PyFixedUnit>()?;
    m.add_class::<unit::PyVariableUnit>()?;
    m.add_class::<drive::PyDrive>()?;
    m.add_class::<pump::PyOperatingPoint>()?;
    m.add_class::<pump::PyDigitalPump>()?;
    m.add_class::<pump::PyVariableDisplacementPump>()?;
    m.add_function(wrap_pyfunction!(pump::status_names, m)?)?;
    m.add_class::<cycle::PyCycle>()?;
    m.add_class::<plant::circuit::PyCircuit>()?;
    m.add_class::<controller::settings::PyControlSettings>()?;
    m.add_class::<plant::options::PyIntegratorSettings>()?;
    m.add_class::<cycle::load::PyLoadSensing>()?;
    m.add_class::<plant::options::PySimulationOptions>()?;
    m.add_class::<controller::policy::PyPolicy>()?;
    m.add_function(wrap_pyfunction!(plant::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(fmu::fmu_binary, m)?)?;
    m.add_function(wrap_pyfunction!(plant::score, m)?)?;
    m.add_function(wrap_pyfunction!(plant::relief_static_pressure, m)?)?;
    m.add_function(wrap_pyfunction!(plant::trace_schema, m)?)?;
    m.add_function(wrap_pyfunction!(plant::simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(plant::summary::summary_schema, m)?)?;
    m.add_function(wrap_pyfunction!(schedule::schedule, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::family_unit, m)?)?;
    m.add_function(wrap_pyfunction!(cycle::actuators::from_actuators, m)?)?;
    m.add_function(wrap_pyfunction!(cycle::synthetic::random_cycle, m)?)?;
    maps::register(m)?;
    Ok(())
}
