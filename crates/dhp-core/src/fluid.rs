//! The hydraulic fluid: one definition of its properties for every model that needs them.

/// Density of the paper's oil, kg/m³ (paper §3.3: 870).
pub const OIL_DENSITY: f64 = 870.0;
/// Effective bulk modulus, Pa. Not given in the paper; 1 GPa is typical of mineral oil in
/// steel lines with a little entrained air.
pub const BULK_MODULUS: f64 = 1e9;

/// Fluid properties of a circuit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fluid {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Effective bulk modulus β, Pa.
    pub bulk_modulus: f64,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid {
            density: OIL_DENSITY,
            bulk_modulus: BULK_MODULUS,
        }
    }
}
