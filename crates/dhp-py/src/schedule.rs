//! `schedule`: the optimal sequence of combinations over a known cycle (issue 16), the
//! quasi-static bound every switching policy is measured against.

use crate::controller::settings::PyControlSettings;
use crate::cycle::PyCycle;
use crate::errors::{guarded, DhpErr};
use crate::pump::{columns, PyDigitalPump};
use dhp_core::controller::ControlSettings;
use dhp_core::schedule::{schedule_cycle, MeasuredCosts, NoSwitchingCost, ScheduleOptions};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The optimal plan of `pump` over `cycle`'s control instants (`control`'s period): a dict with the point
/// columns (as `best_many`'s, plus `n_active`), `time` and `dt` per instant, and the
/// totals `energy_in` (shaft), `energy_electrical`, `switching_energy`, `commutations`,
/// `cost`. Each commutation
/// costs the penalty `commutation_penalty` (J) plus, with `switching_costs` =
/// (pressures, flows, pairs, energies), the energy measured in the plant for its pair
/// (see dhp-core `MeasuredCosts`).
#[pyfunction]
#[pyo3(signature = (pump, cycle, load_pressure, control=None, commutation_penalty=0.0,
                    switching_costs=None, circuit=None, load_sensing=None))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn schedule<'py>(
    py: Python<'py>,
    pump: PyRef<'py, PyDigitalPump>,
    cycle: PyRef<'py, PyCycle>,
    load_pressure: Option<f64>,
    control: Option<PyRef<'py, PyControlSettings>>,
    commutation_penalty: f64,
    switching_costs: Option<(Vec<f64>, Vec<f64>, Vec<(u32, u32)>, Vec<Vec<f64>>)>,
    circuit: Option<PyRef<'py, crate::plant::circuit::PyCircuit>>,
    load_sensing: Option<PyRef<'py, crate::cycle::load::PyLoadSensing>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let core = pump.inner.clone();
        let cycle = &cycle.inner;
        // The plan's instants are the controller's (its period); its rule is the plan.
        let control_period = control.map_or_else(
            || ControlSettings::default().control_period,
            |c| c.inner.control_period,
        );
        let opts = ScheduleOptions {
            commutation_penalty,
            prune: true,
        };
        let measured = switching_costs
            .map(|(pressures, flows, pairs, energies)| {
                MeasuredCosts::new(&core, pressures, flows, &pairs, &energies)
            })
            .transpose()
            .map_err(DhpErr)?;
        let circuit = circuit.map(|c| c.inner.clone());
        let sensing = load_sensing.map(|s| s.inner);
        let (plan, counts) = crate::pool::detach(py, || {
            let (circuit, sensing) = (circuit.as_ref(), sensing.as_ref());
            let plan = match &measured {
                Some(costs) => schedule_cycle(
                    &core,
                    cycle,
                    control_period,
                    load_pressure,
                    circuit,
                    sensing,
                    &opts,
                    costs,
                ),
                None => schedule_cycle(
                    &core,
                    cycle,
                    control_period,
                    load_pressure,
                    circuit,
                    sensing,
                    &opts,
                    &NoSwitchingCost,
                ),
            }?;
            let counts = dhp_core::batch::unit_counts(&plan.points.combination);
            Ok((plan, counts))
        })
        .map_err(DhpErr)?;
        let out = columns(py, plan.points, false)?;
        out.set_item("n_active", PyArray1::from_vec(py, counts))?;
        out.set_item("time", PyArray1::from_vec(py, plan.time))?;
        out.set_item("dt", PyArray1::from_vec(py, plan.dt))?;
        out.set_item("energy_in", plan.energy_in)?;
        out.set_item("energy_electrical", plan.energy_electrical)?;
        out.set_item("switching_energy", plan.switching_energy)?;
        out.set_item("commutations", plan.commutations)?;
        out.set_item("cost", plan.cost)?;
        Ok(out)
    })
}
