//! dhp-core: the numerics of dhp, free of Python and of I/O.
//!
//! Nouns of the domain, one module each: loss-map [`grid`]s built by [`gridfit`] from
//! scattered data (with their data [`coverage`]), pump [`unit`]s that evaluate real
//! flow and torque from those maps, [`pump`]s made of units, the operating-point
//! [`search`] (one demand, or a [`batch`] on all cores), and the [`error`] they all
//! report through. The [`plant`] simulates pumps in their test circuits over a
//! [`cycle`]; [`sweep`] scores many designs over a cycle.

// Numerical loops index several arrays at once; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod batch;
pub mod coverage;
pub mod cycle;
pub mod error;
pub mod fixtures;
pub mod grid;
pub mod gridfit;
pub mod plant;
pub mod pump;
pub mod search;
pub mod sweep;
pub mod unit;

pub use error::{CoreError, Result};
pub use grid::{Axis, Grid2, Grid3};
pub use pump::{DigitalPump, DigitalPumpConfig, VariableDisplacementPump};
pub use search::{OperatingPoint, Status};
pub use unit::{Efficiency, FixedUnit, VariableUnit};
