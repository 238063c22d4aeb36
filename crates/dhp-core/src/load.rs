//! The load a pump works against, as the quasi-static scorer sees it: the pressure at
//! which the load takes a given flow in steady state. (The plant simulates the same
//! load's dynamics: [`crate::plant`].)

use crate::error::{require_positive, Result};
use crate::fluid::OIL_DENSITY;
use crate::plant::components::ReliefValve;
use crate::plant::CircuitParams;

/// A load: today a relief valve, cracking at the load pressure (Eq. 5–6).
#[derive(Debug, Clone, PartialEq)]
pub enum Load {
    /// The relief valve and the density of the oil it passes.
    Relief { valve: ReliefValve, density: f64 },
}

impl Load {
    /// The paper's relief valve cracking at `cracking_pressure` (Pa, > 0).
    pub fn relief(cracking_pressure: f64) -> Result<Self> {
        require_positive("load_pressure", cracking_pressure)?;
        Ok(Load::Relief {
            valve: ReliefValve::paper(cracking_pressure),
            density: OIL_DENSITY,
        })
    }

    /// The relief valve of `circuit`, set to crack at `cracking_pressure` (Pa, > 0).
    pub fn relief_of(circuit: &CircuitParams, cracking_pressure: f64) -> Result<Self> {
        require_positive("load_pressure", cracking_pressure)?;
        circuit.validate()?;
        let circuit = circuit.clone().with_load(cracking_pressure);
        Ok(Load::Relief {
            valve: circuit.relief,
            density: circuit.fluid.density,
        })
    }

    /// The pressure (Pa) at which the load passes `flow` (m³/s) in steady state.
    pub fn steady_pressure(&self, flow: f64) -> f64 {
        match self {
            Load::Relief { valve, density } => valve.static_pressure(flow, *density),
        }
    }

    /// The nominal load pressure: the relief valve's cracking pressure.
    pub fn nominal_pressure(&self) -> f64 {
        match self {
            Load::Relief { valve, .. } => valve.cracking_pressure(),
        }
    }
}
