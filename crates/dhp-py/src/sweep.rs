//! Design sweeps: many digital-pump designs scored over a duty cycle.

use crate::errors::{guarded, DhpErr};
use crate::pumps::PyDigitalPump;
use crate::units::PyFixedUnit;
use dhp_core::cycle::{Cycle, Interpolation};
use dhp_core::sweep::{
    family_unit as core_family_unit, score, sweep as core_sweep, DesignScore, DutySamples,
};
use dhp_core::DigitalPumpConfig;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

fn samples(times: Vec<f64>, flows: Vec<f64>, linear: bool, dt: f64) -> Result<DutySamples, DhpErr> {
    let interpolation = if linear {
        Interpolation::Linear
    } else {
        Interpolation::Step
    };
    let cycle = Cycle::new(times, flows, interpolation)?;
    Ok(DutySamples::from_cycle(&cycle, dt)?)
}

fn columns<'py>(py: Python<'py>, scores: &[DesignScore]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&DesignScore) -> f64| PyArray1::from_vec(py, scores.iter().map(f).collect());
    d.set_item("energy_in", col(|s| s.energy_in))?;
    d.set_item("energy_out", col(|s| s.energy_out))?;
    d.set_item("energy_useful", col(|s| s.energy_useful))?;
    d.set_item("mean_eta_g", col(|s| s.mean_eta_g))?;
    d.set_item("unserved_time", col(|s| s.unserved_time))?;
    d.set_item("flow_min", col(|s| s.flow_min))?;
    d.set_item("flow_max", col(|s| s.flow_max))?;
    d.set_item("flow_resolution", col(|s| s.flow_resolution))?;
    d.set_item(
        "commutations",
        PyArray1::from_vec(py, scores.iter().map(|s| s.commutations).collect()),
    )?;
    Ok(d)
}

/// Scores each design (list of displacements, m³/rad; units from `family`) at each
/// load over the cycle; columns in design-major order. GIL released, all cores.
#[pyfunction]
#[pyo3(signature = (family, designs, speed_min, speed_max, standby_speed, times, flows, linear, loads, dt=0.1))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    family: Vec<PyRef<'py, PyFixedUnit>>,
    designs: Vec<Vec<f64>>,
    speed_min: f64,
    speed_max: f64,
    standby_speed: f64,
    times: Vec<f64>,
    flows: Vec<f64>,
    linear: bool,
    loads: Vec<f64>,
    dt: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let samples = samples(times, flows, linear, dt)?;
        let config = DigitalPumpConfig {
            speed_min,
            speed_max,
            standby_speed,
            ..Default::default()
        };
        let family: Vec<_> = family.iter().map(|u| (*u.inner).clone()).collect();
        let scores = py
            .detach(|| core_sweep(&family, &designs, &config, &samples, &loads))
            .map_err(DhpErr)?;
        columns(py, &scores)
    })
}

/// Scores one pump at one load over the cycle (the study's quasi-static mode).
#[pyfunction]
#[pyo3(signature = (pump, times, flows, linear, load, dt=0.1))]
pub fn score_cycle<'py>(
    py: Python<'py>,
    pump: PyRef<'py, PyDigitalPump>,
    times: Vec<f64>,
    flows: Vec<f64>,
    linear: bool,
    load: f64,
    dt: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        if !(load.is_finite() && load > 0.0) {
            return Err(crate::errors::input_error(format!(
                "load: must be > 0 Pa, got {load}"
            )));
        }
        let samples = samples(times, flows, linear, dt)?;
        let core = pump.inner.clone();
        let s = py.detach(|| score(&core, &samples, load));
        columns(py, &[s])
    })
}

/// The unit of `displacement` a sweep builds from `family` (see dhp-core `sweep`).
#[pyfunction]
pub fn family_unit(
    family: Vec<PyRef<'_, PyFixedUnit>>,
    displacement: f64,
) -> PyResult<PyFixedUnit> {
    guarded(|| {
        let mut members: Vec<_> = family.iter().map(|u| (*u.inner).clone()).collect();
        members.sort_by(|a, b| a.displacement().total_cmp(&b.displacement()));
        let unit = core_family_unit(&members, displacement).map_err(DhpErr)?;
        Ok(PyFixedUnit {
            inner: Arc::new(unit),
        })
    })
}
