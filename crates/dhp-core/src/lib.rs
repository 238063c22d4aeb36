//! dhp-core: the numerics of dhp, free of Python and of I/O.
//!
//! Nouns of the domain, one module each:
//! - data: loss-map [`grid`]s built by [`gridfit`] from scattered data (with their data
//!   [`coverage`]), pump [`unit`]s that evaluate real flow and torque from those maps,
//!   unit [`family`]s, the [`fluid`];
//! - points: a [`demand`] and its limits, the [`delivery`] solve, the operating
//!   [`point`] and its one evaluation;
//! - pumps: [`pump`]s made of units answering "which point serves this demand best?",
//!   one demand or a [`batch`] on all cores;
//! - cycles: a duty [`cycle`] (with [`cycle::actuators`] traces turned into one,
//!   [`cycle::synthetic`] cycles, and the [`cycle::load`] it runs against), the
//!   [`controller`] that
//!   decides at every control instant, the quasi-static [`score`], the dynamic
//!   [`plant`], the [`summary`] both return, the optimal [`schedule`] over a known
//!   cycle, and [`sweep`]s over many designs;
//! - the [`error`] they all report through.

// Numerical loops index several arrays at once; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod batch;
pub mod controller;
pub mod coverage;
pub mod cycle;
pub mod delivery;
pub mod demand;
pub mod drive;
pub mod duty;
pub mod error;
pub mod family;
pub mod fixtures;
pub mod fluid;
pub mod grid;
pub mod gridfit;
pub mod plant;
pub mod point;
pub mod pump;
pub mod schedule;
pub mod score;
pub mod summary;
pub mod sweep;
pub mod unit;

pub use error::{CoreError, Result};
pub use grid::{Axis, Grid2, Grid3};
pub use point::{Efficiency, OperatingPoint, Status};
pub use pump::{DigitalPump, DigitalPumpConfig, VariableDisplacementPump};
pub use unit::{FixedUnit, VariableUnit};
