//! `Circuit`: the test circuit's parameters (the paper's by default), checked in the core.
//! The load pressure is set per run; everything else is here.

use crate::errors::DhpErr;
use dhp_core::plant::CircuitParams;
use pyo3::prelude::*;

/// The test circuit's parameters, SI units (see dhp-core `plant::components`).
#[pyclass(name = "Circuit", module = "dhp._dhp", frozen)]
#[derive(Clone)]
pub struct PyCircuit {
    pub inner: CircuitParams,
}

#[pymethods]
impl PyCircuit {
    #[new]
    #[pyo3(signature = (*, density=None, bulk_modulus=None, system_volume=None, unit_volume=None,
                        relief_diameter=None, relief_discharge=None, relief_damping=None,
                        relief_spring=None, relief_max_opening=None, relief_mass=None,
                        relief_jet_angle=None, check_flow_coefficient=None,
                        check_cracking_pressure=None, check_opening_range=None,
                        check_natural_frequency=None, check_damping_ratio=None,
                        on_off_delay_on=None, on_off_delay_off=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        density: Option<f64>,
        bulk_modulus: Option<f64>,
        system_volume: Option<f64>,
        unit_volume: Option<f64>,
        relief_diameter: Option<f64>,
        relief_discharge: Option<f64>,
        relief_damping: Option<f64>,
        relief_spring: Option<f64>,
        relief_max_opening: Option<f64>,
        relief_mass: Option<f64>,
        relief_jet_angle: Option<f64>,
        check_flow_coefficient: Option<f64>,
        check_cracking_pressure: Option<f64>,
        check_opening_range: Option<f64>,
        check_natural_frequency: Option<f64>,
        check_damping_ratio: Option<f64>,
        on_off_delay_on: Option<f64>,
        on_off_delay_off: Option<f64>,
    ) -> PyResult<Self> {
        // The paper's circuit; the load pressure is set per run.
        let mut c = CircuitParams::paper(1.0);
        let set = |target: &mut f64, value: Option<f64>| {
            if let Some(v) = value {
                *target = v;
            }
        };
        set(&mut c.fluid.density, density);
        set(&mut c.fluid.bulk_modulus, bulk_modulus);
        set(&mut c.system_volume, system_volume);
        set(&mut c.unit_volume, unit_volume);
        set(&mut c.relief.diameter, relief_diameter);
        set(&mut c.relief.discharge, relief_discharge);
        set(&mut c.relief.damping, relief_damping);
        set(&mut c.relief.spring, relief_spring);
        set(&mut c.relief.max_opening, relief_max_opening);
        set(&mut c.relief.mass, relief_mass);
        set(&mut c.relief.jet_angle, relief_jet_angle);
        set(&mut c.check.flow_coefficient, check_flow_coefficient);
        set(&mut c.check.cracking_pressure, check_cracking_pressure);
        set(&mut c.check.opening_range, check_opening_range);
        set(&mut c.check.natural_frequency, check_natural_frequency);
        set(&mut c.check.damping_ratio, check_damping_ratio);
        set(&mut c.on_off.delay_on, on_off_delay_on);
        set(&mut c.on_off.delay_off, on_off_delay_off);
        c.validate().map_err(DhpErr)?;
        Ok(PyCircuit { inner: c })
    }

    #[getter]
    fn density(&self) -> f64 {
        self.inner.fluid.density
    }
    #[getter]
    fn bulk_modulus(&self) -> f64 {
        self.inner.fluid.bulk_modulus
    }
    #[getter]
    fn system_volume(&self) -> f64 {
        self.inner.system_volume
    }
    #[getter]
    fn unit_volume(&self) -> f64 {
        self.inner.unit_volume
    }
    #[getter]
    fn relief_diameter(&self) -> f64 {
        self.inner.relief.diameter
    }
    #[getter]
    fn relief_discharge(&self) -> f64 {
        self.inner.relief.discharge
    }
    #[getter]
    fn relief_damping(&self) -> f64 {
        self.inner.relief.damping
    }
    #[getter]
    fn relief_spring(&self) -> f64 {
        self.inner.relief.spring
    }
    #[getter]
    fn relief_max_opening(&self) -> f64 {
        self.inner.relief.max_opening
    }
    #[getter]
    fn relief_mass(&self) -> f64 {
        self.inner.relief.mass
    }
    #[getter]
    fn relief_jet_angle(&self) -> f64 {
        self.inner.relief.jet_angle
    }
    #[getter]
    fn check_flow_coefficient(&self) -> f64 {
        self.inner.check.flow_coefficient
    }
    #[getter]
    fn check_cracking_pressure(&self) -> f64 {
        self.inner.check.cracking_pressure
    }
    #[getter]
    fn check_opening_range(&self) -> f64 {
        self.inner.check.opening_range
    }
    #[getter]
    fn check_natural_frequency(&self) -> f64 {
        self.inner.check.natural_frequency
    }
    #[getter]
    fn check_damping_ratio(&self) -> f64 {
        self.inner.check.damping_ratio
    }
    #[getter]
    fn on_off_delay_on(&self) -> f64 {
        self.inner.on_off.delay_on
    }
    #[getter]
    fn on_off_delay_off(&self) -> f64 {
        self.inner.on_off.delay_off
    }

    fn __repr__(&self) -> String {
        format!("Circuit({:?})", self.inner)
    }
}
