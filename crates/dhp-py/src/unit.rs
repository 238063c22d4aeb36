//! `FixedUnit` and `VariableUnit`: pump units with loss maps (dhp-core `unit`). The two
//! differ only in their maps' axes (speed × pressure, and × displacement fraction);
//! what is read from them is written once below, each method a line naming the core's.

use crate::arrays::{check_shape, flat_dyn, map_points, pointwise};
use crate::errors::{guarded, DhpErr};
use dhp_core::{Axis, FixedUnit, Grid2, Grid3, VariableUnit};
use numpy::PyUntypedArrayMethods;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use std::sync::Arc;

type Array<'py, T> = Bound<'py, PyArray1<T>>;
type Input<'py> = PyReadonlyArray1<'py, f64>;
type Table<'py, T> = PyResult<Bound<'py, PyArrayDyn<T>>>;
type Efficiencies<'py> = (Array<'py, f64>, Array<'py, f64>, Array<'py, f64>);
type Peak = (f64, f64, f64, f64);

/// The axes named `names` over `nodes`.
fn axes<const N: usize>(names: [&str; N], nodes: [Vec<f64>; N]) -> PyResult<[Axis; N]> {
    let mut out = Vec::with_capacity(N);
    for (name, nodes) in names.into_iter().zip(nodes) {
        out.push(Axis::new(name, nodes).map_err(DhpErr)?);
    }
    Ok(out.try_into().expect("one axis per name"))
}

/// A map's values and its coverage flags, checked against the axes' `shape`.
fn map_values(
    name: &str,
    values: &PyReadonlyArrayDyn<'_, f64>,
    covered: (&str, Option<PyReadonlyArrayDyn<'_, bool>>),
    shape: &[usize],
) -> PyResult<(Vec<f64>, Option<Vec<bool>>)> {
    let (v, found) = flat_dyn(values);
    check_shape(name, &found, shape)?;
    let flags = covered
        .1
        .map(|c| {
            check_shape(covered.0, c.shape(), shape)?;
            Ok::<_, PyErr>(c.as_array().iter().copied().collect())
        })
        .transpose()?;
    Ok((v, flags))
}

/// `values` as a numpy array of `shape`.
fn table<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    values: &[T],
    shape: &[usize],
) -> Table<'py, T> {
    PyArray1::from_slice(py, values).reshape(shape.to_vec())
}

/// The three efficiencies of each operating point.
fn efficiencies<'py, const N: usize>(
    py: Python<'py>,
    names: [&str; N],
    inputs: [PyReadonlyArray1<'py, f64>; N],
    f: impl Fn([f64; N]) -> dhp_core::Efficiency + Send + Sync,
) -> PyResult<Efficiencies<'py>> {
    let all = pointwise(py, names, inputs, |x| {
        let e = f(x);
        (e.volumetric, e.mechanical, e.global)
    })?;
    let column =
        |k: fn(&(f64, f64, f64)) -> f64| PyArray1::from_vec(py, all.iter().map(k).collect());
    Ok((column(|e| e.0), column(|e| e.1), column(|e| e.2)))
}

/// The methods both unit classes have, written once: the loss maps' tables and
/// coverage, and every pointwise evaluation at operating points `($($c),+)` (the
/// fixed unit's speed and pressure, the variable unit's and its displacement
/// fraction), each naming the core's method. `$specific` holds the class's own.
macro_rules! unit_methods {
    ($class:ident, [$($c:ident),+], { $($specific:tt)* }) => {
        #[pymethods]
        impl $class {
            $($specific)*

            #[getter]
            fn speed_nodes<'py>(&self, py: Python<'py>) -> Array<'py, f64> {
                PyArray1::from_slice(py, self.inner.leakage().x().nodes())
            }
            #[getter]
            fn pressure_nodes<'py>(&self, py: Python<'py>) -> Array<'py, f64> {
                PyArray1::from_slice(py, self.inner.leakage().y().nodes())
            }
            #[getter]
            fn leakage<'py>(&self, py: Python<'py>) -> Table<'py, f64> {
                table(py, self.inner.leakage().values(), &self.shape())
            }
            #[getter]
            fn torque_loss<'py>(&self, py: Python<'py>) -> Table<'py, f64> {
                table(py, self.inner.torque_loss().values(), &self.shape())
            }
            #[getter]
            fn leakage_covered<'py>(&self, py: Python<'py>) -> Table<'py, bool> {
                table(py, self.inner.leakage().covered(), &self.shape())
            }
            #[getter]
            fn torque_covered<'py>(&self, py: Python<'py>) -> Table<'py, bool> {
                table(py, self.inner.torque_loss().covered(), &self.shape())
            }

            /// Real delivered flow, m³/s.
            fn flow<'py>(&self, py: Python<'py>, $($c: Input<'py>),+) -> PyResult<Array<'py, f64>> {
                let names = [$(stringify!($c)),+];
                guarded(|| map_points(py, names, [$($c),+], |[$($c),+]| self.inner.flow($($c),+)))
            }
            /// Real shaft torque, N·m.
            fn torque<'py>(&self, py: Python<'py>, $($c: Input<'py>),+) -> PyResult<Array<'py, f64>> {
                let names = [$(stringify!($c)),+];
                guarded(|| map_points(py, names, [$($c),+], |[$($c),+]| self.inner.torque($($c),+)))
            }
            /// Leakage flow q_loss, m³/s.
            fn leakage_flow<'py>(&self, py: Python<'py>, $($c: Input<'py>),+) -> PyResult<Array<'py, f64>> {
                let names = [$(stringify!($c)),+];
                guarded(|| {
                    map_points(py, names, [$($c),+], |[$($c),+]| self.inner.leakage_flow($($c),+))
                })
            }
            /// Loss torque T_loss, N·m.
            fn loss_torque<'py>(&self, py: Python<'py>, $($c: Input<'py>),+) -> PyResult<Array<'py, f64>> {
                let names = [$(stringify!($c)),+];
                guarded(|| {
                    map_points(py, names, [$($c),+], |[$($c),+]| self.inner.loss_torque($($c),+))
                })
            }
            /// (η_v, η_m, η_g) arrays.
            fn efficiency<'py>(&self, py: Python<'py>, $($c: Input<'py>),+) -> PyResult<Efficiencies<'py>> {
                let names = [$(stringify!($c)),+];
                guarded(|| {
                    efficiencies(py, names, [$($c),+], |[$($c),+]| self.inner.efficiency($($c),+))
                })
            }
            /// True where either map had to extrapolate.
            fn extrapolated<'py>(&self, py: Python<'py>, $($c: Input<'py>),+) -> PyResult<Array<'py, bool>> {
                let names = [$(stringify!($c)),+];
                guarded(|| {
                    map_points(py, names, [$($c),+], |[$($c),+]| self.inner.is_extrapolated($($c),+))
                })
            }
        }
    };
}

/// A fixed-displacement pump unit (compiled core). Use `dhp.FixedUnit` from Python.
#[pyclass(name = "FixedUnit", module = "dhp._dhp", frozen)]
pub struct PyFixedUnit {
    pub inner: Arc<FixedUnit>,
}

impl PyFixedUnit {
    /// The maps' shape: speed × pressure nodes.
    fn shape(&self) -> Vec<usize> {
        let g = self.inner.leakage();
        vec![g.x().len(), g.y().len()]
    }
}

unit_methods!(PyFixedUnit, [omega, dp], {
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
            let leak = map_values(
                "leakage",
                &leakage,
                ("leakage_covered", leakage_covered),
                &shape,
            )?;
            let loss = map_values(
                "torque_loss",
                &torque_loss,
                ("torque_covered", torque_covered),
                &shape,
            )?;
            let [s, p] = axes(
                ["speed_nodes", "pressure_nodes"],
                [speed_nodes, pressure_nodes],
            )?;
            let grid = |name: &str, (values, covered): (Vec<f64>, Option<Vec<bool>>)| {
                let g = Grid2::new(name, s.clone(), p.clone(), values)?;
                match covered {
                    Some(c) => g.with_coverage(c),
                    None => Ok(g),
                }
            };
            let (leak, loss) = (grid("leakage", leak), grid("torque_loss", loss));
            let unit = FixedUnit::new(displacement, leak.map_err(DhpErr)?, loss.map_err(DhpErr)?)
                .map_err(DhpErr)?;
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

    /// The best global efficiency over speed × pressure (an `n` × `n` grid, refined):
    /// `(eta_g, speed, pressure, displacement_fraction)`. GIL released.
    fn peak_efficiency(
        &self,
        py: Python<'_>,
        speed_range: (f64, f64),
        pressure_range: (f64, f64),
        n: usize,
    ) -> PyResult<Peak> {
        let u = &self.inner;
        guarded(|| {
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
});

/// A variable-displacement pump unit (compiled core). Use `dhp.VariableUnit` from Python.
#[pyclass(name = "VariableUnit", module = "dhp._dhp", frozen)]
pub struct PyVariableUnit {
    pub inner: Arc<VariableUnit>,
}

impl PyVariableUnit {
    /// The maps' shape: speed × pressure × fraction nodes.
    fn shape(&self) -> Vec<usize> {
        let g = self.inner.leakage();
        vec![g.x().len(), g.y().len(), g.z().len()]
    }
}

unit_methods!(PyVariableUnit, [omega, dp, eps], {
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
            let leak = map_values(
                "leakage",
                &leakage,
                ("leakage_covered", leakage_covered),
                &shape,
            )?;
            let loss = map_values(
                "torque_loss",
                &torque_loss,
                ("torque_covered", torque_covered),
                &shape,
            )?;
            let [s, p, f] = axes(
                ["speed_nodes", "pressure_nodes", "fraction_nodes"],
                [speed_nodes, pressure_nodes, fraction_nodes],
            )?;
            let grid = |name: &str, (values, covered): (Vec<f64>, Option<Vec<bool>>)| {
                let g = Grid3::new(name, s.clone(), p.clone(), f.clone(), values)?;
                match covered {
                    Some(c) => g.with_coverage(c),
                    None => Ok(g),
                }
            };
            let (leak, loss) = (grid("leakage", leak), grid("torque_loss", loss));
            let unit = VariableUnit::new(
                max_displacement,
                leak.map_err(DhpErr)?,
                loss.map_err(DhpErr)?,
            )
            .map_err(DhpErr)?;
            Ok(PyVariableUnit {
                inner: Arc::new(unit),
            })
        })
    }

    /// A lossless unit of `max_displacement` m³/rad.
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
    fn fraction_nodes<'py>(&self, py: Python<'py>) -> Array<'py, f64> {
        PyArray1::from_slice(py, self.inner.leakage().z().nodes())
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
    ) -> PyResult<Peak> {
        let u = &self.inner;
        guarded(|| {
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
});
