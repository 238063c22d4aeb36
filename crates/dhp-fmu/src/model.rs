//! What an initialised instance runs: the pump it built from the spec and the
//! parameters, its load and options (the owner), and the stepped plant borrowing them
//! (the dependent), held together as one value.

use dhp_core::cycle::load::Load;
use dhp_core::plant::{DigitalPlant, Held, Reading, SimulationOptions, VariablePlant};
use dhp_core::{CoreError, DigitalPump, VariableDisplacementPump};
use self_cell::self_cell;

/// The pump the FMU simulates.
pub enum Pump {
    Digital(DigitalPump),
    Variable(VariableDisplacementPump),
}

/// Everything the plant borrows.
pub struct Setup {
    pub pump: Pump,
    pub load: Load,
    pub opts: SimulationOptions,
}

/// The stepped plant of either pump.
pub enum Plant<'a> {
    Digital(Box<DigitalPlant<'a>>),
    Variable(Box<VariablePlant<'a>>),
}

self_cell!(
    /// The setup and its plant.
    pub struct Model {
        owner: Setup,
        #[not_covariant]
        dependent: Plant,
    }
);

impl Model {
    /// The plant settled at `t0` on `inputs`.
    pub fn start(setup: Setup, t0: f64, inputs: &Held) -> Result<Model, CoreError> {
        Model::try_new(setup, |s| {
            Ok(match &s.pump {
                Pump::Digital(p) => Plant::Digital(Box::new(DigitalPlant::new(
                    p, &s.load, None, &s.opts, t0, t0, inputs,
                )?)),
                Pump::Variable(p) => Plant::Variable(Box::new(VariablePlant::new(
                    p, &s.load, None, &s.opts, t0, t0, inputs,
                )?)),
            })
        })
    }

    /// Advances the plant to `until` with `inputs` held.
    pub fn advance_to(&mut self, until: f64, inputs: &Held) -> Result<(), CoreError> {
        self.with_dependent_mut(|_, plant| match plant {
            Plant::Digital(p) => p.advance_to(until, inputs),
            Plant::Variable(p) => p.advance_to(until, inputs),
        })
    }

    pub fn reading(&self) -> Reading {
        self.with_dependent(|_, plant| match plant {
            Plant::Digital(p) => p.reading(),
            Plant::Variable(p) => p.reading(),
        })
    }

    /// The pressure range the pump's maps answer for.
    pub fn check_pressure(&self, name: &str, p: f64) -> Result<(), CoreError> {
        match &self.borrow_owner().pump {
            Pump::Digital(d) => d.limits().check_pressure(name, p),
            Pump::Variable(v) => v.limits().check_pressure(name, p),
        }
    }
}
