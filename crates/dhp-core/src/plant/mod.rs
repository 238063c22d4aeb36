//! The "light plant": the paper's test circuits and an implicit integrator fit for them,
//! with the controller ([`crate::controller`]) in the loop. Pure computation: a cycle in,
//! traces, energies and a [`crate::summary::Summary`] out.
//!
//! By concept: [`components`] (valve and volume laws), [`circuit`] (what both circuits
//! share), [`digital_circuit`] and [`variable_circuit`] (the state-space systems),
//! [`integrator`] with its linear solvers ([`linear`], [`arrow`]), [`options`],
//! `recorder` (trace, energies, summary), the two stepped plants `digital` and `variable`
//! ([`DigitalPlant`], [`VariablePlant`]: advanced to a time with [`inputs`] held) and
//! what they show at their time (`reading`).

pub mod arrow;
pub mod circuit;
pub mod components;
mod digital;
pub mod digital_circuit;
pub mod inputs;
pub mod integrator;
pub mod linear;
mod many;
pub mod margin;
pub mod options;
mod reading;
mod recorder;
pub mod shaft;
mod stepper;
mod variable;
pub mod variable_circuit;

pub use circuit::{CircuitParams, Measures};
pub use digital::{simulate_digital, DigitalPlant};
pub use inputs::{Held, Inputs};
pub use integrator::Settings;
pub use many::{simulate_many, PlantPump, PlantRun};
pub use options::SimulationOptions;
pub use reading::Reading;
pub use recorder::{Column, Energies, Pumps, SimulationOutput, Trace, Values, TRACE_COLUMNS};
pub use variable::{simulate_variable, VariablePlant};
