//! Design sweeps: many digital-pump designs scored over a duty cycle.

use crate::controller::settings::PyControlSettings;
use crate::cycle::PyCycle;
use crate::errors::{guarded, DhpErr};
use crate::unit::PyFixedUnit;
use dhp_core::controller::ControlSettings;
use dhp_core::cycle::load::Load;
use dhp_core::family::Family;
use dhp_core::summary::{Kind, FIGURES};
use dhp_core::sweep::{sweep as core_sweep, DesignScore};
use dhp_core::DigitalPumpConfig;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

fn family_of(members: &[PyRef<'_, PyFixedUnit>]) -> Result<Family, DhpErr> {
    Ok(Family::new(
        members.iter().map(|u| (*u.inner).clone()).collect(),
    )?)
}

/// Every summary figure of the scores (the core's one list, `summary::FIGURES`; counts
/// as whole numbers), and what the sweep adds: each design's flow range and resolution.
fn columns<'py>(py: Python<'py>, scores: &[DesignScore]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for figure in FIGURES {
        let values = scores.iter().map(|s| (figure.value)(&s.summary));
        match figure.kind {
            Kind::Real => d.set_item(figure.name, PyArray1::from_vec(py, values.collect()))?,
            Kind::Count => d.set_item(
                figure.name,
                PyArray1::from_vec(py, values.map(|v| v as u64).collect()),
            )?,
        }
    }
    let col = |f: fn(&DesignScore) -> f64| PyArray1::from_vec(py, scores.iter().map(f).collect());
    d.set_item("flow_min", col(|s| s.flow_min))?;
    d.set_item("flow_max", col(|s| s.flow_max))?;
    d.set_item("flow_resolution", col(|s| s.flow_resolution))?;
    Ok(d)
}

/// Scores each design (list of displacements, m³/rad; units from `family`) at each
/// load pressure over the cycle; columns in design-major order. GIL released, all cores.
#[pyfunction]
#[pyo3(signature = (family, designs, speed_min, speed_max, standby_speed, cycle, load_pressures,
                    control=None, optimum_penalty=None, drives=None, load_sensing=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    family: Vec<PyRef<'py, PyFixedUnit>>,
    designs: Vec<Vec<f64>>,
    speed_min: f64,
    speed_max: f64,
    standby_speed: f64,
    cycle: PyRef<'py, PyCycle>,
    load_pressures: Vec<f64>,
    control: Option<PyRef<'py, PyControlSettings>>,
    optimum_penalty: Option<f64>,
    drives: Option<Vec<PyRef<'py, crate::drive::PyDrive>>>,
    load_sensing: Option<PyRef<'py, crate::cycle::load::PyLoadSensing>>,
) -> PyResult<Bound<'py, PyDict>> {
    let sensing = load_sensing.map(|s| s.inner);
    guarded(|| {
        let family = family_of(&family)?;
        let drives: Vec<_> = drives
            .unwrap_or_default()
            .iter()
            .map(|d| (*d.inner).clone())
            .collect();
        let cycle = &cycle.inner;
        // A cycle with pressures is its own load (load sensing as `load_sensing` says);
        // a flow-only cycle runs against a relief valve at each load pressure.
        let loads = if cycle.max_pressure().is_some() {
            if !load_pressures.is_empty() {
                return Err(DhpErr(dhp_core::CoreError::invalid(
                    "load_pressures",
                    "the cycle gives its own pressures; give no load pressures for it",
                ))
                .into());
            }
            vec![Load::for_cycle(None, cycle, None, sensing.as_ref()).map_err(DhpErr)?]
        } else {
            if sensing.is_some() {
                return Err(DhpErr(dhp_core::CoreError::invalid(
                    "load_sensing",
                    "only a cycle with pressures runs against a load-sensing load; this \
                     cycle gives flows only",
                ))
                .into());
            }
            load_pressures
                .iter()
                .enumerate()
                .map(|(j, &p)| {
                    Load::relief(p).map_err(|e| {
                        DhpErr(dhp_core::CoreError::invalid(
                            format!("load_pressures[{j}]"),
                            e.to_string(),
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?
        };
        let config = DigitalPumpConfig {
            speed_min,
            speed_max,
            standby_speed,
            ..Default::default()
        };
        let control = control.map_or_else(ControlSettings::default, |c| c.inner.clone());
        if matches!(control.policy, dhp_core::controller::Policy::Follow { .. }) {
            return Err(DhpErr(dhp_core::CoreError::invalid(
                "policy",
                "a plan is one design's; a sweep scores each design under an online \
                 policy (greedy, min_dwell or cost_aware)",
            ))
            .into());
        }
        let scores = crate::pool::detach(py, || {
            core_sweep(
                &family,
                &designs,
                &drives,
                &config,
                cycle,
                &loads,
                &control,
                optimum_penalty,
            )
        })
        .map_err(DhpErr)?;
        let d = columns(py, &scores)?;
        if optimum_penalty.is_some() {
            // Asked for: the columns exist even for no designs (a chunk's schema).
            let part = |f: fn(&(f64, usize, f64)) -> f64| {
                let values = scores
                    .iter()
                    .map(|s| s.optimum.as_ref().map_or(f64::NAN, f));
                PyArray1::from_vec(py, values.collect())
            };
            d.set_item("optimal_energy_in", part(|o| o.0))?;
            d.set_item("optimal_commutations", part(|o| o.1 as f64))?;
            d.set_item("optimal_cost", part(|o| o.2))?;
        }
        Ok(d)
    })
}

/// The unit of `displacement` a sweep builds from `family` (see dhp-core `family`).
#[pyfunction]
pub fn family_unit(
    family: Vec<PyRef<'_, PyFixedUnit>>,
    displacement: f64,
) -> PyResult<PyFixedUnit> {
    guarded(|| {
        let unit = family_of(&family)?.unit(displacement).map_err(DhpErr)?;
        Ok(PyFixedUnit {
            inner: Arc::new(unit),
        })
    })
}
