//! `DigitalPump`, `VariableDisplacementPump` and the `OperatingPoint` they return.

use crate::arrays::{optional_real, slice};
use crate::drive::PyDrive;
use crate::errors::{guarded, input_error, DhpErr};
use crate::unit::{PyFixedUnit, PyVariableUnit};
use dhp_core::batch::PointColumns;
use dhp_core::controller::{ControlSettings, DigitalController, VariableController};
use dhp_core::point::share;
use dhp_core::pump::{DisplacementReference, SpeedMode};
use dhp_core::{DigitalPump, DigitalPumpConfig, OperatingPoint, Status, VariableDisplacementPump};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::Arc;

/// One chosen operating point (immutable).
#[pyclass(name = "OperatingPoint", module = "dhp", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyOperatingPoint {
    point: OperatingPoint,
    /// A variable pump reports its displacement fraction; a digital pump has none.
    variable: bool,
}

#[pymethods]
impl PyOperatingPoint {
    /// "feasible", "standby", "below_minimum", "above_maximum", "unreachable" or
    /// "torque_limited".
    #[getter]
    fn status(&self) -> &'static str {
        self.point.status.name()
    }
    /// Indices of the active units, ascending (empty when vented or not served).
    #[getter]
    fn combination<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let mask = self.point.combination;
        let indices: Vec<u32> = (0..32).filter(|i| mask & (1 << i) != 0).collect();
        PyTuple::new(py, if self.variable { vec![] } else { indices })
    }
    /// Bit i set: unit i active.
    #[getter]
    fn combination_mask(&self) -> u32 {
        if self.variable {
            0
        } else {
            self.point.combination
        }
    }
    /// Shaft speed, rad/s.
    #[getter]
    fn speed(&self) -> f64 {
        self.point.speed
    }
    /// Displacement fraction ε (variable pump), else None.
    #[getter]
    fn displacement_fraction(&self) -> Option<f64> {
        self.variable.then_some(self.point.displacement_fraction)
    }
    /// Delivered flow, m³/s.
    #[getter]
    fn flow(&self) -> f64 {
        self.point.flow
    }
    #[getter]
    fn eta_v(&self) -> f64 {
        self.point.eta_v
    }
    #[getter]
    fn eta_m(&self) -> f64 {
        self.point.eta_m
    }
    #[getter]
    fn eta_g(&self) -> f64 {
        self.point.eta_g
    }
    /// Shaft torque, N·m.
    #[getter]
    fn torque(&self) -> f64 {
        self.point.torque
    }
    /// Shaft power, W.
    #[getter]
    fn power_in(&self) -> f64 {
        self.point.power_in
    }
    /// Electrical power the drive draws, W (the shaft power without a drive).
    #[getter]
    fn power_electrical(&self) -> f64 {
        self.point.power_electrical
    }
    /// Hydraulic power delivered, W.
    #[getter]
    fn power_out(&self) -> f64 {
        self.point.power_out
    }
    /// The drive's efficiency: shaft over electrical power (1 without a drive).
    #[getter]
    fn eta_drive(&self) -> f64 {
        self.point.eta_drive()
    }
    /// Wire to oil: hydraulic power delivered over electrical power drawn.
    #[getter]
    fn eta_wire_to_oil(&self) -> f64 {
        self.point.eta_wire_to_oil()
    }
    /// Whether the demand is served (feasible or standby).
    #[getter]
    fn served(&self) -> bool {
        self.point.status.is_served()
    }
    /// Whether a loss map went beyond its data for this point.
    #[getter]
    fn extrapolated(&self) -> bool {
        self.point.extrapolated
    }

    /// The fields as a dict.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("status", self.status())?;
        d.set_item("combination", self.combination(py)?)?;
        d.set_item("speed", self.point.speed)?;
        d.set_item("displacement_fraction", self.displacement_fraction())?;
        d.set_item("flow", self.point.flow)?;
        d.set_item("eta_v", self.point.eta_v)?;
        d.set_item("eta_m", self.point.eta_m)?;
        d.set_item("eta_g", self.point.eta_g)?;
        d.set_item("torque", self.point.torque)?;
        d.set_item("power_in", self.point.power_in)?;
        d.set_item("power_electrical", self.point.power_electrical)?;
        d.set_item("power_out", self.point.power_out)?;
        d.set_item("eta_drive", self.point.eta_drive())?;
        d.set_item("eta_wire_to_oil", self.point.eta_wire_to_oil())?;
        d.set_item("extrapolated", self.point.extrapolated)?;
        Ok(d)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let p = &self.point;
        let what = if self.variable {
            format!("displacement_fraction={:.4}", p.displacement_fraction)
        } else {
            format!("combination={}", self.combination(py)?.repr()?)
        };
        Ok(format!(
            "OperatingPoint(status='{}', {what}, speed={:.3} rad/s ({:.0} rpm), flow={:.4e} m³/s, \
             eta_v={:.4}, eta_m={:.4}, eta_g={:.4}, torque={:.3} N·m, power_in={:.1} W, \
             power_electrical={:.1} W, power_out={:.1} W)",
            p.status.name(),
            p.speed,
            p.speed * 30.0 / std::f64::consts::PI,
            p.flow,
            p.eta_v,
            p.eta_m,
            p.eta_g,
            p.torque,
            p.power_in,
            p.power_electrical,
            p.power_out
        ))
    }
}

/// A digital pump's batch, run without the GIL, as [`columns`] with each row's number
/// of active units (`n_active`).
fn digital_columns<'py>(
    py: Python<'py>,
    batch: impl FnOnce() -> dhp_core::error::Result<PointColumns> + Send,
) -> PyResult<Bound<'py, PyDict>> {
    let (points, counts) = crate::pool::detach(py, || {
        let points = batch()?;
        let counts = dhp_core::batch::unit_counts(&points.combination);
        Ok((points, counts))
    })
    .map_err(DhpErr)?;
    let out = columns(py, points, false)?;
    out.set_item("n_active", PyArray1::from_vec(py, counts))?;
    Ok(out)
}

/// Columns of many operating points, as numpy arrays keyed by field name (moved, not
/// copied).
pub(crate) fn columns<'py>(
    py: Python<'py>,
    points: PointColumns,
    variable: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("status", PyArray1::from_vec(py, points.status))?;
    let mask = if variable {
        vec![0u32; points.combination.len()]
    } else {
        points.combination
    };
    d.set_item("combination", PyArray1::from_vec(py, mask))?;
    d.set_item("extrapolated", PyArray1::from_vec(py, points.extrapolated))?;
    let shares = |part: &[f64], whole: &[f64]| -> Vec<f64> {
        part.iter().zip(whole).map(|(&a, &b)| share(a, b)).collect()
    };
    let eta_drive = shares(&points.power_in, &points.power_electrical);
    let eta_wire_to_oil = shares(&points.power_out, &points.power_electrical);
    let named = [
        ("speed", points.speed),
        ("displacement_fraction", points.displacement_fraction),
        ("flow", points.flow),
        ("eta_v", points.eta_v),
        ("eta_m", points.eta_m),
        ("eta_g", points.eta_g),
        ("torque", points.torque),
        ("power_in", points.power_in),
        ("power_electrical", points.power_electrical),
        ("power_out", points.power_out),
        ("eta_drive", eta_drive),
        ("eta_wire_to_oil", eta_wire_to_oil),
    ];
    for (name, col) in named {
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

/// N fixed units on one shaft (compiled core). Use `dhp.DigitalPump` from Python.
#[pyclass(name = "DigitalPump", module = "dhp._dhp", frozen)]
pub struct PyDigitalPump {
    pub inner: Arc<DigitalPump>,
}

#[pymethods]
impl PyDigitalPump {
    #[new]
    #[pyo3(signature = (units, speed_min, speed_max, standby_speed, vent_pressure=0.0, speeds=None, drive=None, inertia=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        units: Vec<PyRef<'_, PyFixedUnit>>,
        speed_min: f64,
        speed_max: f64,
        standby_speed: f64,
        vent_pressure: f64,
        speeds: Option<Vec<f64>>,
        drive: Option<PyRef<'_, PyDrive>>,
        inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let inertia = optional_real(inertia, "inertia")?;
        guarded(|| {
            let units: Vec<_> = units.iter().map(|u| (*u.inner).clone()).collect();
            let config = DigitalPumpConfig {
                speed_min,
                speed_max,
                standby_speed,
                vent_pressure,
                speeds,
                inertia: inertia.unwrap_or(DigitalPumpConfig::default().inertia),
            };
            let drive = drive.map(|d| (*d.inner).clone());
            let pump = crate::pool::detach(py, || DigitalPump::new(units, config))
                .map_err(DhpErr)?
                .with_drive(drive);
            Ok(PyDigitalPump {
                inner: Arc::new(pump),
            })
        })
    }

    /// The core's defaults of a digital pump's settings: (lowest speed, highest speed,
    /// standby speed, vent pressure), rad/s and Pa.
    #[staticmethod]
    fn defaults() -> (f64, f64, f64, f64) {
        let d = DigitalPumpConfig::default();
        (d.speed_min, d.speed_max, d.standby_speed, d.vent_pressure)
    }
    /// Inertia of the pump's rotating parts and coupling, kg·m².
    #[getter]
    fn inertia(&self) -> f64 {
        self.inner.config().inertia
    }
    /// The drive (None: an ideal speed source).
    #[getter]
    fn drive(&self) -> Option<PyDrive> {
        self.inner.drive().map(|d| PyDrive {
            inner: Arc::new(d.clone()),
        })
    }
    #[getter]
    fn n_units(&self) -> usize {
        self.inner.units().len()
    }
    #[getter]
    fn speed_min(&self) -> f64 {
        self.inner.config().speed_min
    }
    #[getter]
    fn speed_max(&self) -> f64 {
        self.inner.config().speed_max
    }
    #[getter]
    fn standby_speed(&self) -> f64 {
        self.inner.config().standby_speed
    }
    #[getter]
    fn vent_pressure(&self) -> f64 {
        self.inner.config().vent_pressure
    }
    /// The usable discrete speeds (sorted, within the range), or None in continuous mode.
    #[getter]
    fn speeds(&self) -> Option<Vec<f64>> {
        match self.inner.mode() {
            SpeedMode::Continuous => None,
            SpeedMode::Discrete(s) => Some(s.clone()),
        }
    }
    /// Masks of all non-empty combinations, by displacement.
    fn combinations(&self) -> Vec<u32> {
        self.inner
            .table()
            .combinations
            .iter()
            .map(|c| c.mask)
            .collect()
    }
    /// Total displacement of the combination `mask`, m³/rad.
    fn displacement_of(&self, mask: u32) -> PyResult<f64> {
        self.inner
            .table()
            .combinations
            .iter()
            .find(|c| c.mask == mask)
            .map(|c| c.displacement)
            .ok_or_else(|| input_error(format!("combination: no combination with mask {mask}")))
    }

    fn best(&self, q: f64, p: f64) -> PyResult<PyOperatingPoint> {
        guarded(|| {
            let point = self.inner.best(q, p).map_err(DhpErr)?;
            Ok(PyOperatingPoint {
                point,
                variable: false,
            })
        })
    }

    fn candidates(&self, py: Python<'_>, q: f64, p: f64) -> PyResult<Vec<PyOperatingPoint>> {
        guarded(|| {
            let points = crate::pool::detach(py, || self.inner.candidates(q, p)).map_err(DhpErr)?;
            Ok(points
                .into_iter()
                .map(|point| PyOperatingPoint {
                    point,
                    variable: false,
                })
                .collect())
        })
    }

    fn evaluate(&self, mask: u32, omega: f64, p: f64) -> PyResult<PyOperatingPoint> {
        let point = self.inner.evaluate(mask, omega, p).map_err(DhpErr)?;
        Ok(PyOperatingPoint {
            point,
            variable: false,
        })
    }

    /// `evaluate` of combination `mask` at every pair `(omega[i], p[i])`: a dict of
    /// numpy columns (as `best_many`). GIL released; errors name the offending index.
    fn evaluate_many<'py>(
        &self,
        py: Python<'py>,
        mask: u32,
        omega: PyReadonlyArray1<'py, f64>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let (omega, p) = (slice(&omega), slice(&p));
            let pump = &self.inner;
            digital_columns(py, || pump.evaluate_many(mask, &omega, &p))
        })
    }

    fn standby(&self) -> PyOperatingPoint {
        PyOperatingPoint {
            point: self.inner.standby(),
            variable: false,
        }
    }

    /// (least, greatest) deliverable flow at pressure `p`, m³/s.
    fn flow_range(&self, p: f64) -> PyResult<(f64, f64)> {
        Ok(self.inner.flow_range(p).map_err(DhpErr)?)
    }

    /// Best points for arrays of demands: a dict of numpy columns. GIL released.
    fn best_many<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let (q, p) = (slice(&q), slice(&p));
            let pump = &self.inner;
            digital_columns(py, || pump.best_many(&q, &p))
        })
    }
    /// The controller's commands along a sequence of demands, one per control instant
    /// (`control`'s period apart), with its memory (margin, policy): a dict of numpy
    /// columns.
    #[pyo3(signature = (q, p, control=None))]
    fn commanded_sequence<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        p: PyReadonlyArray1<'py, f64>,
        control: Option<PyRef<'py, crate::controller::settings::PyControlSettings>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let (q, p) = (slice(&q), slice(&p));
            let pump = &self.inner;
            let control = control.map_or_else(ControlSettings::default, |c| c.inner.clone());
            digital_columns(py, || {
                let period = control.control_period;
                control.digital(pump)?.commanded_sequence(&q, &p, period)
            })
        })
    }
    /// The controller's command for every pair `(q[i], p[i])` (`best_many` where the
    /// demand is served, the fallback where not): a dict of numpy columns.
    fn commanded_many<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let (q, p) = (slice(&q), slice(&p));
            let pump = &self.inner;
            digital_columns(py, || {
                let controller = DigitalController::new(pump, 0.0)?;
                controller.commanded_many(&q, &p)
            })
        })
    }
}

/// A variable-displacement unit at fixed speed (compiled core).
#[pyclass(name = "VariableDisplacementPump", module = "dhp._dhp", frozen)]
pub struct PyVariableDisplacementPump {
    pub inner: Arc<VariableDisplacementPump>,
}

#[pymethods]
impl PyVariableDisplacementPump {
    /// The core's defaults of a variable pump: (shaft speed rad/s, swash-plate time
    /// constant s), the paper's.
    #[staticmethod]
    fn defaults() -> (f64, f64) {
        (
            VariableDisplacementPump::PAPER_SPEED,
            VariableDisplacementPump::PAPER_TAU,
        )
    }
    #[new]
    #[pyo3(signature = (unit, speed, tau, reference="compensated", drive=None))]
    fn new(
        unit: PyRef<'_, PyVariableUnit>,
        speed: f64,
        tau: f64,
        reference: &str,
        drive: Option<PyRef<'_, PyDrive>>,
    ) -> PyResult<Self> {
        guarded(|| {
            let reference = match reference {
                "compensated" => DisplacementReference::Compensated,
                "nominal" => DisplacementReference::Nominal,
                other => {
                    return Err(input_error(format!(
                        "reference: 'compensated' or 'nominal', got {other:?}"
                    )))
                }
            };
            let pump = VariableDisplacementPump::new((*unit.inner).clone(), speed, tau)
                .map_err(DhpErr)?
                .with_reference(reference)
                .with_drive(drive.map(|d| (*d.inner).clone()));
            Ok(PyVariableDisplacementPump {
                inner: Arc::new(pump),
            })
        })
    }
    /// "compensated" or "nominal": how the controller sets ε for a demand.
    #[getter]
    fn reference(&self) -> &'static str {
        match self.inner.reference() {
            DisplacementReference::Compensated => "compensated",
            DisplacementReference::Nominal => "nominal",
        }
    }
    #[getter]
    fn speed(&self) -> f64 {
        self.inner.speed()
    }
    #[getter]
    fn tau(&self) -> f64 {
        self.inner.tau()
    }
    /// The drive (None: an ideal speed source).
    #[getter]
    fn drive(&self) -> Option<PyDrive> {
        self.inner.drive().map(|d| PyDrive {
            inner: Arc::new(d.clone()),
        })
    }
    fn best(&self, q: f64, p: f64) -> PyResult<PyOperatingPoint> {
        let point = self.inner.best(q, p).map_err(DhpErr)?;
        Ok(PyOperatingPoint {
            point,
            variable: true,
        })
    }
    fn evaluate(&self, eps: f64, p: f64) -> PyResult<PyOperatingPoint> {
        let point = self.inner.evaluate(eps, p).map_err(DhpErr)?;
        Ok(PyOperatingPoint {
            point,
            variable: true,
        })
    }
    fn best_many<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let (q, p) = (slice(&q), slice(&p));
            let pump = &self.inner;
            let points = crate::pool::detach(py, || pump.best_many(&q, &p)).map_err(DhpErr)?;
            columns(py, points, true)
        })
    }
    /// The controller's command for every pair (see the digital pump's).
    fn commanded_many<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let (q, p) = (slice(&q), slice(&p));
            let pump = &self.inner;
            let points =
                crate::pool::detach(py, || VariableController::new(pump).commanded_many(&q, &p))
                    .map_err(DhpErr)?;
            columns(py, points, true)
        })
    }
    /// `evaluate` at every pair `(eps[i], p[i])`: a dict of numpy columns. GIL
    /// released; errors name the offending index.
    fn evaluate_many<'py>(
        &self,
        py: Python<'py>,
        eps: PyReadonlyArray1<'py, f64>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        guarded(|| {
            let (eps, p) = (slice(&eps), slice(&p));
            let pump = &self.inner;
            let points =
                crate::pool::detach(py, || pump.evaluate_many(&eps, &p)).map_err(DhpErr)?;
            columns(py, points, true)
        })
    }
}

/// Status names in code order.
#[pyfunction]
pub fn status_names() -> Vec<&'static str> {
    Status::ALL.iter().map(|s| s.name()).collect()
}
