//! The pump an FMU carries, as `dhp.export.fmu` writes it into the FMU's `resources/`
//! folder (`pump.json`): the digital pump's units (loss tables on their grids), its
//! speed range and standby speed, the variable-displacement alternative, the drive if
//! there is one, and the defaults of the parameters the FMU exposes. Reading it builds
//! the core's objects through their own constructors, so every check they make holds.

use dhp_core::drive::{Drive, TorqueLimit};
use dhp_core::pump::DisplacementReference;
use dhp_core::{Axis, DigitalPump, DigitalPumpConfig, FixedUnit, Grid2, Grid3};
use dhp_core::{VariableDisplacementPump, VariableUnit};
use serde::Deserialize;

use crate::variables::VARIABLES_VERSION;

/// The file in `resources/` the FMU reads.
pub const SPEC_FILE: &str = "pump.json";

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Must be [`VARIABLES_VERSION`]: the value references this binary knows.
    pub format: u32,
    /// Must equal the instantiation token the importer passes.
    pub instantiation_token: String,
    /// `[value reference, name]` of every variable in the model description, each
    /// checked against the binary's own table.
    pub variables: Vec<(u32, String)>,
    pub digital: Option<DigitalSpec>,
    pub variable: Option<VariableSpec>,
    pub defaults: Defaults,
}

/// The parameters' start values (SI units).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Defaults {
    pub load_pressure: f64,
    pub switch_margin: f64,
    pub control_period: f64,
    pub rtol: f64,
    pub atol_scale: f64,
    pub load_sensing: bool,
    pub margin: f64,
    pub relief_pressure: f64,
    /// How the controller carries out a commutation, by name (`Commutation::name`);
    /// absent in FMUs written before it was carried: the paper's "stepped", which they
    /// ran.
    #[serde(default)]
    pub commutation: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DigitalSpec {
    pub units: Vec<FixedUnitSpec>,
    pub speed_min: f64,
    pub speed_max: f64,
    pub standby_speed: f64,
    pub vent_pressure: f64,
    pub speeds: Option<Vec<f64>>,
    pub drive: Option<DriveSpec>,
    /// The pump's rotating inertia, kg·m² (absent: the core's default).
    pub inertia: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedUnitSpec {
    pub name: String,
    pub displacement: f64,
    pub speed_nodes: Vec<f64>,
    pub pressure_nodes: Vec<f64>,
    /// Row per speed node, one value per pressure node.
    pub leakage: Vec<Vec<f64>>,
    pub torque_loss: Vec<Vec<f64>>,
    pub leakage_covered: Option<Vec<Vec<bool>>>,
    pub torque_covered: Option<Vec<Vec<bool>>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    pub name: String,
    pub max_displacement: f64,
    pub speed_nodes: Vec<f64>,
    pub pressure_nodes: Vec<f64>,
    pub fraction_nodes: Vec<f64>,
    /// `[speed][pressure][fraction]`.
    pub leakage: Vec<Vec<Vec<f64>>>,
    pub torque_loss: Vec<Vec<Vec<f64>>>,
    pub leakage_covered: Option<Vec<Vec<Vec<bool>>>>,
    pub torque_covered: Option<Vec<Vec<Vec<bool>>>>,
    pub speed: f64,
    pub tau: f64,
    /// "compensated" or "nominal".
    pub reference: String,
    pub drive: Option<DriveSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    pub speed_nodes: Vec<f64>,
    pub torque_nodes: Vec<f64>,
    pub loss: Vec<Vec<f64>>,
    pub covered: Option<Vec<Vec<bool>>>,
    pub limit_speeds: Vec<f64>,
    pub limit_torques: Vec<f64>,
    pub inertia: f64,
    pub regenerative: bool,
    /// The speed loop's bandwidth, rad/s (absent: the core's default).
    pub speed_bandwidth: Option<f64>,
}

/// An error reading the spec: what is wrong, naming the field.
pub type SpecResult<T> = std::result::Result<T, String>;

impl Spec {
    /// Parses `text` and checks its format, token and variables.
    pub fn parse(text: &str, token: &str, known: &[(u32, &str)]) -> SpecResult<Spec> {
        let spec: Spec = serde_json::from_str(text).map_err(|e| format!("{SPEC_FILE}: {e}"))?;
        if spec.format != VARIABLES_VERSION {
            return Err(format!(
                "{SPEC_FILE}: format {} is not this binary's ({VARIABLES_VERSION}): export the \
                 FMU again with this version of dhp",
                spec.format
            ));
        }
        if spec.instantiation_token != token {
            return Err(format!(
                "instantiationToken {token:?} does not match the FMU's resources ({:?})",
                spec.instantiation_token
            ));
        }
        for (vr, name) in &spec.variables {
            if !known.contains(&(*vr, name.as_str())) {
                return Err(format!(
                    "{SPEC_FILE}: variable {name:?} (value reference {vr}) is not this \
                     binary's: export the FMU again with this version of dhp"
                ));
            }
        }
        if spec.digital.is_none() && spec.variable.is_none() {
            return Err(format!(
                "{SPEC_FILE}: neither a digital nor a variable pump"
            ));
        }
        Ok(spec)
    }
}

fn rows<T: Copy>(name: &str, table: &[Vec<T>], cols: usize) -> SpecResult<Vec<T>> {
    let mut flat = Vec::with_capacity(table.len() * cols);
    for (i, row) in table.iter().enumerate() {
        if row.len() != cols {
            return Err(format!(
                "{name}[{i}]: {} values for {cols} nodes",
                row.len()
            ));
        }
        flat.extend_from_slice(row);
    }
    Ok(flat)
}

fn cube<T: Copy>(
    name: &str,
    table: &[Vec<Vec<T>>],
    (n1, n2): (usize, usize),
) -> SpecResult<Vec<T>> {
    let mut flat = Vec::new();
    for (i, plane) in table.iter().enumerate() {
        if plane.len() != n1 {
            return Err(format!("{name}[{i}]: {} rows for {n1} nodes", plane.len()));
        }
        flat.extend(rows(&format!("{name}[{i}]"), plane, n2)?);
    }
    Ok(flat)
}

fn core<T>(what: &str, r: dhp_core::Result<T>) -> SpecResult<T> {
    r.map_err(|e| format!("{what}: {e}"))
}

/// A grid named `name` over axes `(x name, nodes)` and `(y name, nodes)`.
fn grid2(
    what: &str,
    name: &str,
    (xn, x): (&str, &[f64]),
    (yn, y): (&str, &[f64]),
    values: &[Vec<f64>],
    covered: Option<&Vec<Vec<bool>>>,
) -> SpecResult<Grid2> {
    if values.len() != x.len() {
        return Err(format!(
            "{what}: {name} has {} rows for {} nodes",
            values.len(),
            x.len()
        ));
    }
    let (xa, ya) = (
        core(what, Axis::new(xn, x.to_vec()))?,
        core(what, Axis::new(yn, y.to_vec()))?,
    );
    let mut grid = core(what, Grid2::new(name, xa, ya, rows(name, values, y.len())?))?;
    if let Some(c) = covered {
        if c.len() != x.len() {
            return Err(format!("{what}: {name} coverage has {} rows", c.len()));
        }
        grid = core(what, grid.with_coverage(rows(name, c, y.len())?))?;
    }
    Ok(grid)
}

impl FixedUnitSpec {
    pub fn build(&self) -> SpecResult<FixedUnit> {
        let what = format!("unit {:?}", self.name);
        let (s, p) = (
            ("speed_nodes", &self.speed_nodes[..]),
            ("pressure_nodes", &self.pressure_nodes[..]),
        );
        let leak = grid2(
            &what,
            "leakage",
            s,
            p,
            &self.leakage,
            self.leakage_covered.as_ref(),
        )?;
        let torque = grid2(
            &what,
            "torque_loss",
            s,
            p,
            &self.torque_loss,
            self.torque_covered.as_ref(),
        )?;
        core(&what, FixedUnit::new(self.displacement, leak, torque))
    }
}

impl DriveSpec {
    pub fn build(&self) -> SpecResult<Drive> {
        let what = "drive";
        let grid = grid2(
            what,
            "loss",
            ("speed_nodes", &self.speed_nodes),
            ("torque_nodes", &self.torque_nodes),
            &self.loss,
            self.covered.as_ref(),
        )?;
        let limit = core(
            what,
            TorqueLimit::new(self.limit_speeds.clone(), self.limit_torques.clone()),
        )?;
        let drive = core(
            what,
            Drive::new(grid, limit, self.inertia, self.regenerative),
        )?;
        match self.speed_bandwidth {
            None => Ok(drive),
            Some(bandwidth) => core(what, drive.with_speed_bandwidth(bandwidth)),
        }
    }
}

impl DigitalSpec {
    /// The digital pump with the speed range and standby speed given (the parameters).
    pub fn build(&self, speed_min: f64, speed_max: f64, standby: f64) -> SpecResult<DigitalPump> {
        let units = self
            .units
            .iter()
            .map(FixedUnitSpec::build)
            .collect::<SpecResult<Vec<_>>>()?;
        let config = DigitalPumpConfig {
            speed_min,
            speed_max,
            standby_speed: standby,
            vent_pressure: self.vent_pressure,
            speeds: self.speeds.clone(),
            inertia: self.inertia.unwrap_or(DigitalPumpConfig::default().inertia),
        };
        let drive = self.drive.as_ref().map(DriveSpec::build).transpose()?;
        let pump = DigitalPump::new(units, config).map_err(|e| e.to_string())?;
        Ok(pump.with_drive(drive))
    }
}

impl VariableSpec {
    /// The variable pump at `speed` with swash-plate lag `tau` (the parameters).
    pub fn build(&self, speed: f64, tau: f64) -> SpecResult<VariableDisplacementPump> {
        let what = format!("variable unit {:?}", self.name);
        let (s, p, f) = (
            &self.speed_nodes,
            &self.pressure_nodes,
            &self.fraction_nodes,
        );
        let shape = (p.len(), f.len());
        let axes = || -> SpecResult<(Axis, Axis, Axis)> {
            Ok((
                core(&what, Axis::new("speed_nodes", s.clone()))?,
                core(&what, Axis::new("pressure_nodes", p.clone()))?,
                core(&what, Axis::new("fraction_nodes", f.clone()))?,
            ))
        };
        let table = |name: &str,
                     values: &[Vec<Vec<f64>>],
                     covered: Option<&Vec<Vec<Vec<bool>>>>|
         -> SpecResult<Grid3> {
            if values.len() != s.len() {
                return Err(format!("{what}: {name} has {} planes", values.len()));
            }
            let (x, y, z) = axes()?;
            let mut grid = core(&what, Grid3::new(name, x, y, z, cube(name, values, shape)?))?;
            if let Some(c) = covered {
                grid = core(&what, grid.with_coverage(cube(name, c, shape)?))?;
            }
            Ok(grid)
        };
        let leak = table("leakage", &self.leakage, self.leakage_covered.as_ref())?;
        let torque = table(
            "torque_loss",
            &self.torque_loss,
            self.torque_covered.as_ref(),
        )?;
        let unit = core(
            &what,
            VariableUnit::new(self.max_displacement, leak, torque),
        )?;
        let reference = match self.reference.as_str() {
            "compensated" => DisplacementReference::Compensated,
            "nominal" => DisplacementReference::Nominal,
            other => {
                return Err(format!(
                    "reference: 'compensated' or 'nominal', got {other:?}"
                ))
            }
        };
        let drive = self.drive.as_ref().map(DriveSpec::build).transpose()?;
        let pump = VariableDisplacementPump::new(unit, speed, tau).map_err(|e| e.to_string())?;
        Ok(pump.with_reference(reference).with_drive(drive))
    }
}
