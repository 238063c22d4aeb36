//! Pumps: several fixed units on one shaft ([`DigitalPump`]) or one variable unit at
//! fixed speed ([`VariableDisplacementPump`]), each answering "which operating point
//! serves this demand best?".

mod blocks;
mod combination;
mod digital;
mod shortlist;
mod variable;

pub use combination::{Combination, CombinationTable};
pub use digital::{DigitalPump, DigitalPumpConfig, SpeedMode, MAX_UNITS};
pub use shortlist::Shortlist;
pub use variable::{DisplacementReference, VariableDisplacementPump};
