//! `simulate`: a pump in its test circuit over a duty cycle.

use crate::errors::{guarded, input_error, DhpErr};
use crate::pumps::{PyDigitalPump, PyVariableDisplacementPump};
use dhp_core::cycle::{Cycle, Interpolation};
use dhp_core::plant::components::ReliefValve;
use dhp_core::plant::{
    simulate_digital, simulate_variable, Settings, SimulationOptions, SimulationOutput,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Simulates `pump` (a compiled DigitalPump or VariableDisplacementPump) over the cycle;
/// returns a dict of numpy columns (`trace`), energies and integrator statistics.
#[pyfunction]
#[pyo3(signature = (pump, times, flows, linear, load_pressure, control_period=0.01, output_period=0.01,
                    motor_tau=None, switch_margin=0.01, rtol=1e-4, fixed_step=None, max_step=0.05,
                    atol_scale=1.0))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    pump: &Bound<'py, PyAny>,
    times: Vec<f64>,
    flows: Vec<f64>,
    linear: bool,
    load_pressure: f64,
    control_period: f64,
    output_period: f64,
    motor_tau: Option<f64>,
    switch_margin: f64,
    rtol: f64,
    fixed_step: Option<f64>,
    max_step: f64,
    atol_scale: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let interpolation = if linear {
            Interpolation::Linear
        } else {
            Interpolation::Step
        };
        let cycle = Cycle::new(times, flows, interpolation).map_err(DhpErr)?;
        if !(rtol.is_finite() && rtol > 0.0) {
            return Err(input_error(format!("rtol: must be > 0, got {rtol}")));
        }
        if !(atol_scale.is_finite() && atol_scale > 0.0) {
            return Err(input_error(format!(
                "atol_scale: must be > 0, got {atol_scale}"
            )));
        }
        if let Some(h) = fixed_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(input_error(format!("fixed_step: must be > 0, got {h}")));
            }
        }
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(input_error(format!(
                "max_step: must be > 0, got {max_step}"
            )));
        }
        let opts = SimulationOptions {
            control_period,
            output_period,
            motor_tau,
            switch_margin,
            integrator: Settings {
                rtol,
                atol_scale,
                fixed_step,
                max_step,
                ..Settings::default()
            },
        };
        let out: SimulationOutput = if let Ok(p) = pump.cast::<PyDigitalPump>() {
            let core = p.get().inner.clone();
            py.detach(|| simulate_digital(&core, &cycle, load_pressure, None, &opts))
                .map_err(DhpErr)?
        } else if let Ok(p) = pump.cast::<PyVariableDisplacementPump>() {
            let core = p.get().inner.clone();
            py.detach(|| simulate_variable(&core, &cycle, load_pressure, None, &opts))
                .map_err(DhpErr)?
        } else {
            return Err(input_error(
                "pump: expected a DigitalPump or a VariableDisplacementPump",
            ));
        };
        let d = PyDict::new(py);
        let tr = out.trace;
        let trace = PyDict::new(py);
        for (name, col) in [
            ("t", tr.t),
            ("demand", tr.demand),
            ("flow", tr.flow),
            ("relief_flow", tr.relief_flow),
            ("pressure", tr.pressure),
            ("speed", tr.speed),
            ("displacement_fraction", tr.displacement_fraction),
            ("eta_v", tr.eta_v),
            ("eta_m", tr.eta_m),
            ("eta_g", tr.eta_g),
            ("power_in", tr.power_in),
            ("power_out", tr.power_out),
        ] {
            trace.set_item(name, PyArray1::from_vec(py, col))?;
        }
        trace.set_item("active", PyArray1::from_vec(py, tr.active))?;
        let units: Vec<_> = tr
            .unit_flows
            .into_iter()
            .map(|c| PyArray1::from_vec(py, c))
            .collect();
        trace.set_item("unit_flows", units)?;
        d.set_item("trace", trace)?;
        let e = out.energies;
        let energies = PyDict::new(py);
        for (name, v) in [
            ("shaft", e.shaft),
            ("output", e.output),
            ("pump_loss", e.pump_loss),
            ("valve_loss", e.valve_loss),
            ("relief", e.relief),
            ("stored_change", e.stored_change),
            ("demanded", e.demanded),
        ] {
            energies.set_item(name, v)?;
        }
        d.set_item("energies", energies)?;
        d.set_item("commutations", out.commutations)?;
        d.set_item("steps", out.steps)?;
        d.set_item("rejected_steps", out.rejected_steps)?;
        d.set_item("newton_failures", out.newton_failures)?;
        d.set_item("jacobians", out.jacobians)?;
        Ok(d)
    })
}

/// System pressure (Pa) at which the paper's relief valve, cracking at
/// `cracking_pressure`, passes `flow` (m³/s) in steady state.
#[pyfunction]
pub fn relief_static_pressure(cracking_pressure: f64, flow: f64) -> PyResult<f64> {
    if !(cracking_pressure.is_finite() && cracking_pressure > 0.0) {
        return Err(input_error(format!(
            "cracking_pressure: must be > 0 Pa, got {cracking_pressure}"
        )));
    }
    if !(flow.is_finite() && flow >= 0.0) {
        return Err(input_error(format!(
            "flow: must be finite and >= 0, got {flow}"
        )));
    }
    Ok(ReliefValve::paper(cracking_pressure).static_pressure(flow, 870.0))
}
