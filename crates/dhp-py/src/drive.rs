//! `Drive`: a motor and its inverter (loss map over speed × torque, torque limit, inertia).

use crate::arrays::{check_inputs, check_shape, flat_dyn, map_points, optional_real, slice};
use crate::errors::{guarded, input_error, DhpErr};
use dhp_core::drive::{Drive, TorqueLimit};
use dhp_core::duty::Rating;
use dhp_core::{Axis, Grid2};
use numpy::{
    PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use std::sync::Arc;

/// An electric drive (compiled core). Use `dhp.drives.Drive` from Python.
#[pyclass(name = "Drive", module = "dhp._dhp", frozen)]
pub struct PyDrive {
    pub inner: Arc<Drive>,
}

#[pymethods]
impl PyDrive {
    #[new]
    #[pyo3(signature = (speed_nodes, torque_nodes, loss, covered, limit_speeds, limit_torques, inertia, regenerative=false, speed_bandwidth=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        speed_nodes: Vec<f64>,
        torque_nodes: Vec<f64>,
        loss: PyReadonlyArrayDyn<'_, f64>,
        covered: Option<PyReadonlyArrayDyn<'_, bool>>,
        limit_speeds: Vec<f64>,
        limit_torques: Vec<f64>,
        inertia: f64,
        regenerative: bool,
        speed_bandwidth: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let speed_bandwidth = optional_real(speed_bandwidth, "speed_bandwidth")?;
        guarded(|| {
            let shape = [speed_nodes.len(), torque_nodes.len()];
            let (values, found) = flat_dyn(&loss);
            check_shape("loss", &found, &shape)?;
            let x = Axis::new("speed_nodes", speed_nodes).map_err(DhpErr)?;
            let y = Axis::new("torque_nodes", torque_nodes).map_err(DhpErr)?;
            let mut grid = Grid2::new("loss", x, y, values).map_err(DhpErr)?;
            if let Some(c) = covered {
                check_shape("covered", c.shape(), &shape)?;
                let flags = c.as_array().iter().copied().collect();
                grid = grid.with_coverage(flags).map_err(DhpErr)?;
            }
            let limit = TorqueLimit::new(limit_speeds, limit_torques).map_err(DhpErr)?;
            let mut drive = Drive::new(grid, limit, inertia, regenerative).map_err(DhpErr)?;
            if let Some(bandwidth) = speed_bandwidth {
                drive = drive.with_speed_bandwidth(bandwidth).map_err(DhpErr)?;
            }
            Ok(PyDrive {
                inner: Arc::new(drive),
            })
        })
    }

    /// Loss power (W) at shaft speed `omega` (rad/s) and torque `torque` (N·m).
    fn loss_power<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        torque: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = &self.inner;
        guarded(|| {
            map_points(py, ["omega", "torque"], [omega, torque], |[w, t]| {
                d.loss_power(w, t)
            })
        })
    }
    /// Electrical input power (W): ω·T plus the loss.
    fn electrical_power<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        torque: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = &self.inner;
        guarded(|| {
            map_points(py, ["omega", "torque"], [omega, torque], |[w, t]| {
                d.electrical_power(w, t)
            })
        })
    }
    /// Shaft over electrical power (0 where no shaft power is given).
    fn efficiency<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        torque: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let d = &self.inner;
        guarded(|| {
            map_points(py, ["omega", "torque"], [omega, torque], |[w, t]| {
                d.efficiency(w, t)
            })
        })
    }
    /// Whether the loss map goes beyond its data at each point.
    fn extrapolated<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        torque: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        guarded(|| {
            let (w, t) = (slice(&omega), slice(&torque));
            check_inputs(&[("omega", &w), ("torque", &t)])?;
            let d = &self.inner;
            let out: Vec<bool> = crate::pool::detach(py, || {
                w.iter()
                    .zip(t.iter())
                    .map(|(&w, &t)| d.is_extrapolated(w, t))
                    .collect()
            });
            Ok(PyArray1::from_vec(py, out))
        })
    }
    /// The most torque (N·m) at each speed `omega` (rad/s).
    fn torque_max<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guarded(|| {
            let w = slice(&omega);
            check_inputs(&[("omega", &w)])?;
            let out = w.iter().map(|&w| self.inner.torque_max(w)).collect();
            Ok(PyArray1::from_vec(py, out))
        })
    }
    /// This drive and `other` as one: losses added, the lower torque limit, inertias added.
    fn combined(&self, other: PyRef<'_, PyDrive>) -> PyResult<PyDrive> {
        guarded(|| {
            let both = self.inner.combined(&other.inner).map_err(DhpErr)?;
            Ok(PyDrive {
                inner: Arc::new(both),
            })
        })
    }

    /// The same design `ratio` times as powerful (see dhp-core `Drive::scaled`).
    fn scaled(&self, ratio: f64, loss_exponent: f64, inertia_exponent: f64) -> PyResult<PyDrive> {
        guarded(|| {
            let drive = self
                .inner
                .scaled(ratio, loss_exponent, inertia_exponent)
                .map_err(DhpErr)?;
            Ok(PyDrive {
                inner: Arc::new(drive),
            })
        })
    }

    #[getter]
    fn speed_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.loss().x().nodes())
    }
    #[getter]
    fn torque_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.loss().y().nodes())
    }
    #[getter]
    fn loss_table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let g = self.inner.loss();
        PyArray1::from_slice(py, g.values()).reshape(vec![g.x().len(), g.y().len()])
    }
    #[getter]
    fn covered<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let g = self.inner.loss();
        PyArray1::from_slice(py, g.covered()).reshape(vec![g.x().len(), g.y().len()])
    }
    #[getter]
    fn limit_speeds(&self) -> Vec<f64> {
        self.inner.limit().speeds().to_vec()
    }
    #[getter]
    fn limit_torques(&self) -> Vec<f64> {
        self.inner.limit().torques().to_vec()
    }
    #[getter]
    fn inertia(&self) -> f64 {
        self.inner.inertia()
    }
    /// The speed loop's bandwidth, rad/s.
    #[getter]
    fn speed_bandwidth(&self) -> f64 {
        self.inner.speed_bandwidth()
    }
    /// This drive with its speed loop's bandwidth `speed_bandwidth` (rad/s).
    fn with_speed_bandwidth(&self, speed_bandwidth: &Bound<'_, PyAny>) -> PyResult<Self> {
        let bandwidth = optional_real(Some(speed_bandwidth), "speed_bandwidth")?
            .ok_or_else(|| input_error("speed_bandwidth: expected a real number, got None"))?;
        let drive = (*self.inner)
            .clone()
            .with_speed_bandwidth(bandwidth)
            .map_err(DhpErr)?;
        Ok(PyDrive {
            inner: Arc::new(drive),
        })
    }
    #[getter]
    fn regenerative(&self) -> bool {
        self.inner.is_regenerative()
    }
    /// This drive with the given parts of its rating replaced (the others kept): rated
    /// torque (N·m), rated speed (rad/s), thermal time constant (s); each > 0.
    #[pyo3(signature = (*, rated_torque=None, rated_speed=None, thermal_time_constant=None))]
    fn with_rating(
        &self,
        rated_torque: Option<&Bound<'_, PyAny>>,
        rated_speed: Option<&Bound<'_, PyAny>>,
        thermal_time_constant: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let old = self.inner.rating();
        let rating = Rating::new(
            optional_real(rated_torque, "rated_torque")?.or(old.torque),
            optional_real(rated_speed, "rated_speed")?.or(old.speed),
            optional_real(thermal_time_constant, "thermal_time_constant")?
                .or(old.thermal_time_constant),
        )
        .map_err(DhpErr)?;
        Ok(PyDrive {
            inner: Arc::new((*self.inner).clone().with_rating(rating)),
        })
    }
    #[getter]
    fn rated_torque(&self) -> Option<f64> {
        self.inner.rating().torque
    }
    #[getter]
    fn rated_speed(&self) -> Option<f64> {
        self.inner.rating().speed
    }
    #[getter]
    fn thermal_time_constant(&self) -> Option<f64> {
        self.inner.rating().thermal_time_constant
    }
}
