//! `from_actuators`: the cycle the core builds from actuator traces. Arguments are
//! converted here; the physics is in dhp-core's `cycle::actuators`.

use crate::arrays::slice;
use crate::cycle::PyCycle;
use crate::errors::{guarded, input_error, DhpErr};
use dhp_core::cycle::actuators::{self, Actuator, Cylinder, Motor};
use dhp_core::cycle::load::LoadSensing;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

type Trace<'py> = PyReadonlyArray1<'py, f64>;
/// (index among all actuators, name, piston area, rod area, force, position, velocity)
type CylinderArgs<'py> = (
    usize,
    String,
    f64,
    f64,
    Trace<'py>,
    Option<Trace<'py>>,
    Option<Trace<'py>>,
);
/// (index among all actuators, name, displacement, speed, torque, pressure difference)
type MotorArgs<'py> = (
    usize,
    String,
    f64,
    Trace<'py>,
    Option<Trace<'py>>,
    Option<Trace<'py>>,
);

fn owned(a: &Option<Trace<'_>>) -> Option<Vec<f64>> {
    a.as_ref().map(|a| slice(a).into_owned())
}

/// The pump demand of cylinders and motors on one time base, under load sensing.
/// Returns the cycle (pump flow and pressure) and a dict of the per-actuator report.
#[pyfunction]
#[pyo3(signature = (times, cylinders, motors, load_sensing=None))]
pub fn from_actuators<'py>(
    py: Python<'py>,
    times: Trace<'py>,
    cylinders: Vec<CylinderArgs<'py>>,
    motors: Vec<MotorArgs<'py>>,
    load_sensing: Option<PyRef<'py, crate::cycle::load::PyLoadSensing>>,
) -> PyResult<(PyCycle, Bound<'py, PyDict>)> {
    guarded(|| {
        let total = cylinders.len() + motors.len();
        let mut slots: Vec<Option<Actuator>> = (0..total).map(|_| None).collect();
        let mut place = |i: usize, a: Actuator| -> PyResult<()> {
            match slots.get_mut(i) {
                Some(slot @ None) => {
                    *slot = Some(a);
                    Ok(())
                }
                _ => Err(input_error(format!(
                    "actuators: index {i} is out of range or given twice"
                ))),
            }
        };
        for (i, name, piston_area, rod_area, force, position, velocity) in &cylinders {
            place(
                *i,
                Actuator::Cylinder(Cylinder {
                    name: name.clone(),
                    piston_area: *piston_area,
                    rod_area: *rod_area,
                    force: slice(force).into_owned(),
                    position: owned(position),
                    velocity: owned(velocity),
                }),
            )?;
        }
        for (i, name, displacement, speed, torque, dp) in &motors {
            place(
                *i,
                Actuator::Motor(Motor {
                    name: name.clone(),
                    displacement: *displacement,
                    speed: slice(speed).into_owned(),
                    torque: owned(torque),
                    pressure_difference: owned(dp),
                }),
            )?;
        }
        let list: Vec<Actuator> = slots.into_iter().flatten().collect();
        let settings = load_sensing.map_or_else(LoadSensing::default, |s| s.inner);
        let times = slice(&times);
        let out = crate::pool::detach(py, || actuators::from_actuators(&times, &list, &settings))
            .map_err(DhpErr)?;
        let report = PyDict::new(py);
        let names: Vec<&str> = out.actuators.iter().map(|a| a.name.as_str()).collect();
        let kinds: Vec<&str> = out.actuators.iter().map(|a| a.kind).collect();
        report.set_item("actuator", PyList::new(py, names)?)?;
        report.set_item("kind", PyList::new(py, kinds)?)?;
        for (key, f) in [
            (
                "energy_used",
                (|a| a.energy_used) as fn(&actuators::ActuatorDemand) -> f64,
            ),
            ("metering_loss", |a| a.metering_loss),
            ("peak_flow", |a| a.peak_flow),
            ("peak_pressure", |a| a.peak_pressure),
        ] {
            let col: Vec<f64> = out.actuators.iter().map(f).collect();
            report.set_item(key, PyArray1::from_vec(py, col))?;
        }
        let flows = PyList::empty(py);
        let pressures = PyList::empty(py);
        for a in &out.actuators {
            flows.append(PyArray1::from_slice(py, &a.flows))?;
            pressures.append(PyArray1::from_slice(py, &a.pressures))?;
        }
        report.set_item("flows", flows)?;
        report.set_item("pressures", pressures)?;
        report.set_item("pump_energy", out.pump_energy)?;
        Ok((PyCycle { inner: out.cycle }, report))
    })
}
