//! `simulate` and `score`: a pump over a duty cycle, dynamically in its test circuit or
//! quasi-statically through the same controller.

pub mod circuit;
pub mod options;
pub mod summary;

use summary::summary_dict;

use crate::controller::settings::PyControlSettings;
use crate::cycle::load::PyLoadSensing;
use crate::cycle::PyCycle;
use crate::errors::{guarded, input_error, DhpErr};
use crate::plant::circuit::PyCircuit;
use crate::plant::options::PySimulationOptions;
use crate::pump::{PyDigitalPump, PyVariableDisplacementPump};
use dhp_core::controller::ControlSettings;
use dhp_core::cycle::load::Load;
use dhp_core::cycle::Cycle;
use dhp_core::plant::{
    simulate_digital, simulate_many as simulate_many_core, simulate_variable, CircuitParams,
    PlantPump, PlantRun, Pumps, SimulationOutput, Values, TRACE_COLUMNS,
};
use dhp_core::score::{score_digital, score_variable};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

fn wrong_pump() -> PyErr {
    input_error("pump: expected a DigitalPump or a VariableDisplacementPump")
}

/// The load a call names: the relief valve at `load_pressure`, or the load-sensing
/// load of `sensing` on the cycle's pressures (see `Load::for_cycle`).
fn load_for(
    cycle: &Cycle,
    circuit: Option<&CircuitParams>,
    load_pressure: Option<f64>,
    sensing: Option<PyRef<'_, PyLoadSensing>>,
) -> PyResult<Load> {
    let sensing = sensing.map(|s| s.inner);
    Ok(Load::for_cycle(circuit, cycle, load_pressure, sensing.as_ref()).map_err(DhpErr)?)
}

/// Simulates `pump` over `cycle` against its load (see `Load::for_cycle`); returns a
/// dict: `trace` (numpy columns), `energies`, `summary`, integrator counts.
#[pyfunction]
#[pyo3(signature = (pump, cycle, load_pressure, options, circuit=None, load_sensing=None))]
pub fn simulate<'py>(
    py: Python<'py>,
    pump: &Bound<'py, PyAny>,
    cycle: PyRef<'py, PyCycle>,
    load_pressure: Option<f64>,
    options: PyRef<'py, PySimulationOptions>,
    circuit: Option<PyRef<'py, PyCircuit>>,
    load_sensing: Option<PyRef<'py, PyLoadSensing>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let (cycle, opts) = (&cycle.inner, &options.inner);
        let params = circuit.map(|c| c.inner.clone());
        let load = load_for(cycle, params.as_ref(), load_pressure, load_sensing)?;
        let out: SimulationOutput = if let Ok(p) = pump.cast::<PyDigitalPump>() {
            let core = p.get().inner.clone();
            crate::pool::detach(py, || simulate_digital(&core, cycle, &load, params, opts))
                .map_err(DhpErr)?
        } else if let Ok(p) = pump.cast::<PyVariableDisplacementPump>() {
            let core = p.get().inner.clone();
            crate::pool::detach(py, || simulate_variable(&core, cycle, &load, params, opts))
                .map_err(DhpErr)?
        } else {
            return Err(wrong_pump());
        };
        output_dict(py, out)
    })
}

/// A run's output as `simulate` returns it: `trace` (numpy columns), `summary`,
/// integrator counts.
fn output_dict(py: Python<'_>, out: SimulationOutput) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let tr = out.trace;
    let trace = PyDict::new(py);
    for column in TRACE_COLUMNS {
        match (column.values)(&tr) {
            Values::Real(v) => trace.set_item(column.name, PyArray1::from_slice(py, v))?,
            Values::Mask(v) => trace.set_item(column.name, PyArray1::from_slice(py, v))?,
            Values::Flag(v) => trace.set_item(column.name, PyArray1::from_slice(py, v))?,
        }
    }
    let units: Vec<_> = tr
        .unit_flows
        .iter()
        .map(|c| PyArray1::from_slice(py, c))
        .collect();
    trace.set_item("unit_flows", units)?;
    d.set_item("trace", trace)?;
    d.set_item("summary", summary_dict(py, &out.summary)?)?;
    d.set_item("steps", out.steps)?;
    d.set_item("rejected_steps", out.rejected_steps)?;
    d.set_item("newton_failures", out.newton_failures)?;
    d.set_item("jacobians", out.jacobians)?;
    Ok(d)
}

/// Many plant runs on all cores (dhp-core `plant::simulate_many`): `runs` are (pump,
/// cycle, load_pressure) with one set of options, circuit and load sensing; returns, in
/// order, each run's dict as `simulate` gives it, or the error it raised (an exception
/// object, not raised: the other runs' results stand).
#[pyfunction]
#[pyo3(signature = (runs, options, circuit=None, load_sensing=None))]
pub fn simulate_many<'py>(
    py: Python<'py>,
    runs: Vec<(Bound<'py, PyAny>, PyRef<'py, PyCycle>, Option<f64>)>,
    options: PyRef<'py, PySimulationOptions>,
    circuit: Option<PyRef<'py, PyCircuit>>,
    load_sensing: Option<PyRef<'py, PyLoadSensing>>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    guarded(|| {
        let opts = &options.inner;
        let params = circuit.map(|c| c.inner.clone());
        let sensing = load_sensing.map(|s| s.inner);
        // The pumps shared with Python (their Arcs), the cycles borrowed from it.
        enum Owned {
            Digital(Arc<dhp_core::DigitalPump>),
            Variable(Arc<dhp_core::VariableDisplacementPump>),
        }
        let mut owned = Vec::with_capacity(runs.len());
        let mut loads = Vec::with_capacity(runs.len());
        for (k, (pump, cycle, load_pressure)) in runs.iter().enumerate() {
            let core = if let Ok(p) = pump.cast::<PyDigitalPump>() {
                Owned::Digital(p.get().inner.clone())
            } else if let Ok(p) = pump.cast::<PyVariableDisplacementPump>() {
                Owned::Variable(p.get().inner.clone())
            } else {
                return Err(input_error(format!(
                    "runs[{k}]: expected (pump, cycle, load_pressure) with a DigitalPump or a \
                     VariableDisplacementPump"
                )));
            };
            owned.push((core, &cycle.inner));
            loads.push(Load::for_cycle(
                params.as_ref(),
                &cycle.inner,
                *load_pressure,
                sensing.as_ref(),
            ));
        }
        let mut plan = Vec::with_capacity(runs.len());
        let mut refused = vec![None; runs.len()];
        for (k, ((pump, cycle), load)) in owned.iter().zip(loads).enumerate() {
            match load {
                Ok(load) => plan.push((
                    k,
                    PlantRun {
                        pump: match pump {
                            Owned::Digital(p) => PlantPump::Digital(p),
                            Owned::Variable(p) => PlantPump::Variable(p),
                        },
                        cycle,
                        load,
                        params: params.clone(),
                        opts,
                    },
                )),
                Err(e) => refused[k] = Some(e),
            }
        }
        let (order, plan): (Vec<usize>, Vec<PlantRun<'_>>) = plan.into_iter().unzip();
        let outputs = crate::pool::detach(py, || simulate_many_core(&plan));
        let mut results: Vec<Option<Result<SimulationOutput, dhp_core::CoreError>>> =
            refused.into_iter().map(|e| e.map(Err)).collect();
        for (k, out) in order.into_iter().zip(outputs) {
            results[k] = Some(out);
        }
        results
            .into_iter()
            .map(|r| match r.expect("every run answered") {
                Ok(out) => output_dict(py, out).map(Bound::into_any),
                Err(e) => Ok(PyErr::from(DhpErr(e))
                    .into_value(py)
                    .into_bound(py)
                    .into_any()),
            })
            .collect()
    })
}

/// The quasi-static summary of `pump` over `cycle` against its load (as `simulate`):
/// the plant's controller at every control instant, no dynamics.
#[pyfunction]
#[pyo3(signature = (pump, cycle, load_pressure, control=None, circuit=None, load_sensing=None))]
pub fn score<'py>(
    py: Python<'py>,
    pump: &Bound<'py, PyAny>,
    cycle: PyRef<'py, PyCycle>,
    load_pressure: Option<f64>,
    control: Option<PyRef<'py, PyControlSettings>>,
    circuit: Option<PyRef<'py, PyCircuit>>,
    load_sensing: Option<PyRef<'py, PyLoadSensing>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let cycle = &cycle.inner;
        let params = circuit.map(|c| c.inner.clone());
        let load = load_for(cycle, params.as_ref(), load_pressure, load_sensing)?;
        let opts = control.map_or_else(ControlSettings::default, |c| c.inner.clone());
        let summary = if let Ok(p) = pump.cast::<PyDigitalPump>() {
            let core = p.get().inner.clone();
            crate::pool::detach(py, || score_digital(&core, cycle, &load, &opts))
        } else if let Ok(p) = pump.cast::<PyVariableDisplacementPump>() {
            let core = p.get().inner.clone();
            crate::pool::detach(py, || score_variable(&core, cycle, &load, &opts))
        } else {
            return Err(wrong_pump());
        }
        .map_err(DhpErr)?;
        summary_dict(py, &summary)
    })
}

/// The trace's columns: (name, unit, meaning, pumps "both", "digital" or "variable"),
/// in order (dhp-core `plant::TRACE_COLUMNS`); `flow_unit_{i}` follow for the digital
/// pump.
#[pyfunction]
pub fn trace_schema() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
    TRACE_COLUMNS
        .iter()
        .map(|c| {
            let pumps = match c.pumps {
                Pumps::Both => "both",
                Pumps::Digital => "digital",
                Pumps::Variable => "variable",
            };
            (c.name, c.unit, c.meaning, pumps)
        })
        .collect()
}

/// System pressure (Pa) at which the paper's relief valve, cracking at `load_pressure`,
/// passes `flow` (m³/s) in steady state.
#[pyfunction]
pub fn relief_static_pressure(load_pressure: f64, flow: f64) -> PyResult<f64> {
    let load = Load::relief(load_pressure).map_err(DhpErr)?;
    dhp_core::error::require_non_negative("flow", flow).map_err(DhpErr)?;
    Ok(load.steady_pressure(flow))
}
