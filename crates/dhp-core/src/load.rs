//! The load a pump works against, as the quasi-static scorer sees it: the pressure at
//! which the load takes a given flow in steady state. (The plant simulates the same
//! load's dynamics: [`crate::plant`].)

use crate::error::{require_positive, Result};
use crate::fluid::OIL_DENSITY;
use crate::plant::components::ReliefValve;

/// A load: today the paper's relief valve, cracking at the load pressure (Eq. 5–6).
#[derive(Debug, Clone, PartialEq)]
pub enum Load {
    Relief(ReliefValve),
}

impl Load {
    /// The paper's relief valve cracking at `cracking_pressure` (Pa, > 0).
    pub fn relief(cracking_pressure: f64) -> Result<Self> {
        require_positive("load_pressure", cracking_pressure)?;
        Ok(Load::Relief(ReliefValve::paper(cracking_pressure)))
    }

    /// The pressure (Pa) at which the load passes `flow` (m³/s) in steady state.
    pub fn steady_pressure(&self, flow: f64) -> f64 {
        match self {
            Load::Relief(valve) => valve.static_pressure(flow, OIL_DENSITY),
        }
    }

    /// The nominal load pressure: the relief valve's cracking pressure.
    pub fn nominal_pressure(&self) -> f64 {
        match self {
            Load::Relief(valve) => valve.cracking_pressure(),
        }
    }
}
