//! The "light plant": the paper's test circuits, their controller, and an implicit
//! integrator fit for them. Pure computation: a cycle in, traces and energies out.

pub mod arrow;
pub mod circuit;
pub mod components;
pub mod integrator;
pub mod linear;
mod simulate;

pub use circuit::{CircuitParams, Measures};
pub use integrator::Settings;
pub use simulate::{
    simulate_digital, simulate_variable, Energies, SimulationOptions, SimulationOutput, Trace,
};
