//! `FixedUnit` and `VariableUnit`: pump units with loss maps.

use crate::arrays::{check_inputs, check_shape, flat_dyn, map2, map3, slice};
use crate::errors::{guarded, DhpErr};
use dhp_core::{Axis, FixedUnit, Grid2, Grid3, VariableUnit};
use numpy::{
    PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use std::sync::Arc;

fn axis(name: &str, nodes: Vec<f64>) -> Result<Axis, DhpErr> {
    Ok(Axis::new(name, nodes)?)
}

fn mask(
    name: &str,
    covered: Option<PyReadonlyArrayDyn<'_, bool>>,
    expected: &[usize],
) -> PyResult<Option<Vec<bool>>> {
    covered
        .map(|c| {
            check_shape(name, c.shape(), expected)?;
            Ok(c.as_array().iter().copied().collect())
        })
        .transpose()
}

fn dyn_array<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    values: &[T],
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    PyArray1::from_slice(py, values).reshape(shape.to_vec())
}

/// A fixed-displacement pump unit (compiled core). Use `dhp.FixedUnit` from Python.
#[pyclass(name = "FixedUnit", module = "dhp._dhp", frozen)]
pub struct PyFixedUnit {
    pub inner: Arc<FixedUnit>,
}

#[pymethods]
impl PyFixedUnit {
    #[new]
    #[pyo3(signature = (displacement, speed_nodes, pressure_nodes, leakage, torque_loss, leakage_covered=None, torque_covered=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        displacement: f64,
        speed_nodes: Vec<f64>,
        pressure_nodes: Vec<f64>,
        leakage: PyReadonlyArrayDyn<'_, f64>,
        torque_loss: PyReadonlyArrayDyn<'_, f64>,
        leakage_covered: Option<PyReadonlyArrayDyn<'_, bool>>,
        torque_covered: Option<PyReadonlyArrayDyn<'_, bool>>,
    ) -> PyResult<Self> {
        guarded(|| {
            let shape = [speed_nodes.len(), pressure_nodes.len()];
            let (lv, ls) = flat_dyn(&leakage);
            let (tv, ts) = flat_dyn(&torque_loss);
            check_shape("leakage", &ls, &shape)?;
            check_shape("torque_loss", &ts, &shape)?;
            let (s, p) = (
                axis("speed_nodes", speed_nodes)?,
                axis("pressure_nodes", pressure_nodes)?,
            );
            let mut leak = Grid2::new("leakage", s.clone(), p.clone(), lv).map_err(DhpErr)?;
            let mut torque = Grid2::new("torque_loss", s, p, tv).map_err(DhpErr)?;
            if let Some(m) = mask("leakage_covered", leakage_covered, &shape)? {
                leak = leak.with_coverage(m).map_err(DhpErr)?;
            }
            if let Some(m) = mask("torque_covered", torque_covered, &shape)? {
                torque = torque.with_coverage(m).map_err(DhpErr)?;
            }
            let unit = FixedUnit::new(displacement, leak, torque).map_err(DhpErr)?;
            Ok(PyFixedUnit {
                inner: Arc::new(unit),
            })
        })
    }

    /// A lossless unit of `displacement` m³/rad.
    #[staticmethod]
    fn ideal(displacement: f64) -> PyResult<Self> {
        let unit = FixedUnit::ideal(displacement).map_err(DhpErr)?;
        Ok(PyFixedUnit {
            inner: Arc::new(unit),
        })
    }

    #[getter]
    fn displacement(&self) -> f64 {
        self.inner.displacement()
    }
    #[getter]
    fn speed_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.leakage().x().nodes())
    }
    #[getter]
    fn pressure_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.leakage().y().nodes())
    }
    #[getter]
    fn leakage<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let g = self.inner.leakage();
        dyn_array(py, g.values(), &[g.x().len(), g.y().len()])
    }
    #[getter]
    fn torque_loss<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let g = self.inner.torque_loss();
        dyn_array(py, g.values(), &[g.x().len(), g.y().len()])
    }
    #[getter]
    fn leakage_covered<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let g = self.inner.leakage();
        dyn_array(py, g.covered(), &[g.x().len(), g.y().len()])
    }
    #[getter]
    fn torque_covered<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let g = self.inner.torque_loss();
        dyn_array(py, g.covered(), &[g.x().len(), g.y().len()])
    }

    /// Real delivered flow (m³/s) at speed `omega` (rad/s) and pressure difference `dp` (Pa).
    fn flow<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| map2(py, ("omega", "dp"), omega, dp, |w, p| u.flow(w, p)))
    }
    /// Real shaft torque (N·m).
    fn torque<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| map2(py, ("omega", "dp"), omega, dp, |w, p| u.torque(w, p)))
    }
    /// Leakage flow q_loss (m³/s).
    fn leakage_flow<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| map2(py, ("omega", "dp"), omega, dp, |w, p| u.leakage_flow(w, p)))
    }
    /// Loss torque T_loss (N·m).
    fn loss_torque<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| map2(py, ("omega", "dp"), omega, dp, |w, p| u.loss_torque(w, p)))
    }
    /// (η_v, η_m, η_g) arrays.
    #[allow(clippy::type_complexity)]
    fn efficiency<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        guarded(|| {
            let (w, p) = (slice(&omega), slice(&dp));
            check_inputs(&[("omega", &w), ("dp", &p)])?;
            let u = &self.inner;
            let (v, (m, g)): (Vec<f64>, (Vec<f64>, Vec<f64>)) = crate::pool::detach(py, || {
                w.iter()
                    .zip(p.iter())
                    .map(|(&w, &p)| {
                        let e = u.efficiency(w, p);
                        (e.volumetric, (e.mechanical, e.global))
                    })
                    .unzip()
            });
            Ok((
                PyArray1::from_vec(py, v),
                PyArray1::from_vec(py, m),
                PyArray1::from_vec(py, g),
            ))
        })
    }
    /// The best global efficiency over speed × pressure (an `n` × `n` grid, refined):
    /// `(eta_g, speed, pressure, displacement_fraction)`. GIL released.
    fn peak_efficiency(
        &self,
        py: Python<'_>,
        speed_range: (f64, f64),
        pressure_range: (f64, f64),
        n: usize,
    ) -> PyResult<(f64, f64, f64, f64)> {
        guarded(|| {
            let u = &self.inner;
            let peak =
                crate::pool::detach(py, || u.peak_efficiency(speed_range, pressure_range, n))
                    .map_err(DhpErr)?;
            Ok((
                peak.eta_g,
                peak.speed,
                peak.pressure,
                peak.displacement_fraction,
            ))
        })
    }
    /// True where either map had to extrapolate.
    fn extrapolated<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        guarded(|| {
            let (w, p) = (slice(&omega), slice(&dp));
            check_inputs(&[("omega", &w), ("dp", &p)])?;
            let u = &self.inner;
            let out: Vec<bool> = crate::pool::detach(py, || {
                w.iter()
                    .zip(p.iter())
                    .map(|(&w, &p)| u.is_extrapolated(w, p))
                    .collect()
            });
            Ok(PyArray1::from_vec(py, out))
        })
    }
}

/// A variable-displacement pump unit (compiled core). Use `dhp.VariableUnit` from Python.
#[pyclass(name = "VariableUnit", module = "dhp._dhp", frozen)]
pub struct PyVariableUnit {
    pub inner: Arc<VariableUnit>,
}

#[pymethods]
impl PyVariableUnit {
    #[new]
    #[pyo3(signature = (max_displacement, speed_nodes, pressure_nodes, fraction_nodes, leakage, torque_loss, leakage_covered=None, torque_covered=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        max_displacement: f64,
        speed_nodes: Vec<f64>,
        pressure_nodes: Vec<f64>,
        fraction_nodes: Vec<f64>,
        leakage: PyReadonlyArrayDyn<'_, f64>,
        torque_loss: PyReadonlyArrayDyn<'_, f64>,
        leakage_covered: Option<PyReadonlyArrayDyn<'_, bool>>,
        torque_covered: Option<PyReadonlyArrayDyn<'_, bool>>,
    ) -> PyResult<Self> {
        guarded(|| {
            let shape = [
                speed_nodes.len(),
                pressure_nodes.len(),
                fraction_nodes.len(),
            ];
            let (lv, ls) = flat_dyn(&leakage);
            let (tv, ts) = flat_dyn(&torque_loss);
            check_shape("leakage", &ls, &shape)?;
            check_shape("torque_loss", &ts, &shape)?;
            let s = axis("speed_nodes", speed_nodes)?;
            let p = axis("pressure_nodes", pressure_nodes)?;
            let f = axis("fraction_nodes", fraction_nodes)?;
            let mut leak =
                Grid3::new("leakage", s.clone(), p.clone(), f.clone(), lv).map_err(DhpErr)?;
            let mut torque = Grid3::new("torque_loss", s, p, f, tv).map_err(DhpErr)?;
            if let Some(m) = mask("leakage_covered", leakage_covered, &shape)? {
                leak = leak.with_coverage(m).map_err(DhpErr)?;
            }
            if let Some(m) = mask("torque_covered", torque_covered, &shape)? {
                torque = torque.with_coverage(m).map_err(DhpErr)?;
            }
            let unit = VariableUnit::new(max_displacement, leak, torque).map_err(DhpErr)?;
            Ok(PyVariableUnit {
                inner: Arc::new(unit),
            })
        })
    }

    #[staticmethod]
    fn ideal(max_displacement: f64) -> PyResult<Self> {
        let unit = VariableUnit::ideal(max_displacement).map_err(DhpErr)?;
        Ok(PyVariableUnit {
            inner: Arc::new(unit),
        })
    }

    #[getter]
    fn max_displacement(&self) -> f64 {
        self.inner.max_displacement()
    }
    #[getter]
    fn speed_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.leakage().x().nodes())
    }
    #[getter]
    fn pressure_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.leakage().y().nodes())
    }
    #[getter]
    fn fraction_nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.leakage().z().nodes())
    }
    #[getter]
    fn leakage<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let g = self.inner.leakage();
        dyn_array(py, g.values(), &[g.x().len(), g.y().len(), g.z().len()])
    }
    #[getter]
    fn torque_loss<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let g = self.inner.torque_loss();
        dyn_array(py, g.values(), &[g.x().len(), g.y().len(), g.z().len()])
    }
    #[getter]
    fn leakage_covered<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let g = self.inner.leakage();
        dyn_array(py, g.covered(), &[g.x().len(), g.y().len(), g.z().len()])
    }
    #[getter]
    fn torque_covered<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let g = self.inner.torque_loss();
        dyn_array(py, g.covered(), &[g.x().len(), g.y().len(), g.z().len()])
    }

    fn flow<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
        eps: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| {
            map3(py, ("omega", "dp", "eps"), omega, dp, eps, |w, p, e| {
                u.flow(w, p, e)
            })
        })
    }
    fn torque<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
        eps: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| {
            map3(py, ("omega", "dp", "eps"), omega, dp, eps, |w, p, e| {
                u.torque(w, p, e)
            })
        })
    }
    fn leakage_flow<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
        eps: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| {
            map3(py, ("omega", "dp", "eps"), omega, dp, eps, |w, p, e| {
                u.leakage_flow(w, p, e)
            })
        })
    }
    fn loss_torque<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
        eps: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = &self.inner;
        guarded(|| {
            map3(py, ("omega", "dp", "eps"), omega, dp, eps, |w, p, e| {
                u.loss_torque(w, p, e)
            })
        })
    }
    #[allow(clippy::type_complexity)]
    fn efficiency<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
        eps: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        guarded(|| {
            let (w, p, e) = (slice(&omega), slice(&dp), slice(&eps));
            check_inputs(&[("omega", &w), ("dp", &p), ("eps", &e)])?;
            let u = &self.inner;
            let (v, (m, g)): (Vec<f64>, (Vec<f64>, Vec<f64>)) = crate::pool::detach(py, || {
                (0..w.len())
                    .map(|i| {
                        let x = u.efficiency(w[i], p[i], e[i]);
                        (x.volumetric, (x.mechanical, x.global))
                    })
                    .unzip()
            });
            Ok((
                PyArray1::from_vec(py, v),
                PyArray1::from_vec(py, m),
                PyArray1::from_vec(py, g),
            ))
        })
    }
    /// The best global efficiency over speed × pressure × displacement fraction:
    /// `(eta_g, speed, pressure, displacement_fraction)`. GIL released.
    fn peak_efficiency(
        &self,
        py: Python<'_>,
        speed_range: (f64, f64),
        pressure_range: (f64, f64),
        fraction_range: (f64, f64),
        n: usize,
    ) -> PyResult<(f64, f64, f64, f64)> {
        guarded(|| {
            let u = &self.inner;
            let peak = crate::pool::detach(py, || {
                u.peak_efficiency(speed_range, pressure_range, fraction_range, n)
            })
            .map_err(DhpErr)?;
            Ok((
                peak.eta_g,
                peak.speed,
                peak.pressure,
                peak.displacement_fraction,
            ))
        })
    }
    fn extrapolated<'py>(
        &self,
        py: Python<'py>,
        omega: PyReadonlyArray1<'py, f64>,
        dp: PyReadonlyArray1<'py, f64>,
        eps: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        guarded(|| {
            let (w, p, e) = (slice(&omega), slice(&dp), slice(&eps));
            check_inputs(&[("omega", &w), ("dp", &p), ("eps", &e)])?;
            let u = &self.inner;
            let out: Vec<bool> = crate::pool::detach(py, || {
                (0..w.len())
                    .map(|i| u.is_extrapolated(w[i], p[i], e[i]))
                    .collect()
            });
            Ok(PyArray1::from_vec(py, out))
        })
    }
}
