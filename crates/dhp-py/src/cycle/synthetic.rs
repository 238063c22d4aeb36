//! `random_cycle`: the cycle the core builds from a seed (dhp-core `cycle::synthetic`).

use crate::cycle::PyCycle;
use crate::errors::{guarded, DhpErr};
use dhp_core::cycle::synthetic::{random_cycle as core_random_cycle, RandomCycleSpec};
use pyo3::prelude::*;

/// The reproducible synthetic cycle of dhp-core's `synthetic` module for `seed`; each
/// setting not given is the core's default (`RandomCycleSpec::default`), the standby
/// pressure the least pressure.
#[pyfunction]
#[pyo3(signature = (duration, seed, *, output_period=None, mean_flow=None, flow_std=None,
                    max_flow=None, mean_pressure=None, pressure_std=None, min_pressure=None,
                    max_pressure=None, standby_pressure=None, bandwidth=None,
                    correlation=None, idle_share=None, mean_idle=None))]
#[allow(clippy::too_many_arguments)]
pub fn random_cycle(
    py: Python<'_>,
    duration: f64,
    seed: u64,
    output_period: Option<f64>,
    mean_flow: Option<f64>,
    flow_std: Option<f64>,
    max_flow: Option<f64>,
    mean_pressure: Option<f64>,
    pressure_std: Option<f64>,
    min_pressure: Option<f64>,
    max_pressure: Option<f64>,
    standby_pressure: Option<f64>,
    bandwidth: Option<f64>,
    correlation: Option<f64>,
    idle_share: Option<f64>,
    mean_idle: Option<f64>,
) -> PyResult<PyCycle> {
    guarded(|| {
        let d = RandomCycleSpec::default();
        let min_pressure = min_pressure.unwrap_or(d.min_pressure);
        let spec = RandomCycleSpec {
            duration,
            output_period: output_period.unwrap_or(d.output_period),
            mean_flow: mean_flow.unwrap_or(d.mean_flow),
            flow_std: flow_std.unwrap_or(d.flow_std),
            max_flow: max_flow.unwrap_or(d.max_flow),
            mean_pressure: mean_pressure.unwrap_or(d.mean_pressure),
            pressure_std: pressure_std.unwrap_or(d.pressure_std),
            min_pressure,
            max_pressure: max_pressure.unwrap_or(d.max_pressure),
            standby_pressure: standby_pressure.unwrap_or(min_pressure),
            bandwidth: bandwidth.unwrap_or(d.bandwidth),
            correlation: correlation.unwrap_or(d.correlation),
            idle_share: idle_share.unwrap_or(d.idle_share),
            mean_idle: mean_idle.unwrap_or(d.mean_idle),
        };
        let inner = crate::pool::detach(py, || core_random_cycle(&spec, seed)).map_err(DhpErr)?;
        Ok(PyCycle { inner })
    })
}
