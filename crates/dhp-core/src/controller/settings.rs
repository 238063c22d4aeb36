//! The controller's settings, in one place: every caller (the plant, the quasi-static
//! scorer, sweeps, the schedule's period, the FMU, Python) takes this one value, and its
//! defaults are written here once ([`ControlSettings::default`]).

use super::{check_margin, DigitalController, Policy};
use crate::error::{require_positive, Result};
use crate::pump::DigitalPump;

/// How a commutation is carried out: what the digital pump's speed does while the
/// on/off valves travel.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Commutation {
    /// The paper's controller: the speed steps to the new combination's at the decision
    /// while the valves lag by their dead times.
    #[default]
    Stepped,
    /// The speed stays at what the units actually connected need for the demand until
    /// each valve has moved.
    FollowsValves,
    /// Speed and valves move together: the speed serves the demand with the units that
    /// deliver, changing when the plant's valve model says each unit starts or stops
    /// delivering (its dead time and its spool's travel); with the drive's dynamics the
    /// speed reference ramps instead of stepping, as fast as the drive's torque allows
    /// and, on a drive that cannot regenerate, no faster than the pump's own torque can
    /// brake the rotor (no power into a brake resistor).
    Coordinated,
}

impl Commutation {
    /// Every mode, in the order of [`Self::name`]'s documentation.
    pub const ALL: [Commutation; 3] = [
        Commutation::Stepped,
        Commutation::FollowsValves,
        Commutation::Coordinated,
    ];

    /// The mode's name as the Python API and files spell it.
    pub fn name(self) -> &'static str {
        match self {
            Commutation::Stepped => "stepped",
            Commutation::FollowsValves => "follows_valves",
            Commutation::Coordinated => "coordinated",
        }
    }

    /// The mode named `name` ([`Self::name`]), or `None`.
    pub fn from_name(name: &str) -> Option<Commutation> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// How the controller decides: when, by which rule, and how the speed follows.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlSettings {
    /// Controller period, s: decisions at `start + k·control_period` (default 0.01, a
    /// 100 Hz controller).
    pub control_period: f64,
    /// The digital controller changes combination only to save more than this share of
    /// the running combination's input power, in [0, 1) (default 0.01: hysteresis
    /// against hunting between near-ties).
    pub switch_margin: f64,
    /// How the digital controller weighs a change of combination (default `Greedy`,
    /// with the margin).
    pub policy: Policy,
    /// How a commutation is carried out: the speed while the valves travel (plant
    /// only; the quasi-static scorer has no valve travel). Default `Coordinated`; the
    /// paper's is `Stepped` ([`ControlSettings::paper`]).
    pub commutation: Commutation,
    /// Against a load-sensing load, the bandwidth (rad/s) of the loop that holds the
    /// pump pressure on the load's wanted pressure (`crate::plant::margin`); None (the
    /// paper's) commands the demand alone. Plant only: the scorer's pressures are
    /// settled.
    pub margin_bandwidth: Option<f64>,
}

impl Default for ControlSettings {
    /// The paper's controller with its commutations coordinated: the measured best of
    /// the controllers dhp has (`benches/controllers.py`, docs/switching.md). On a drive
    /// it burns next to nothing in the brake and needs 11–15 points less wire energy per
    /// useful joule than the paper's stepped speed, with no more shortfall; with an ideal
    /// source it is within a point of `FollowsValves`, with less shortfall. The
    /// quasi-static scorer has no valve travel: its answers are the paper's controller's.
    fn default() -> Self {
        ControlSettings {
            commutation: Commutation::Coordinated,
            ..ControlSettings::paper()
        }
    }
}

impl ControlSettings {
    /// The paper's controller: decisions every 10 ms, greedy with a 1 % switching
    /// margin, the speed stepped at the decision, the load-sensing pump commanding the
    /// demand alone. The paper's study runs it.
    pub fn paper() -> Self {
        ControlSettings {
            control_period: 0.01,
            switch_margin: 0.01,
            policy: Policy::Greedy,
            commutation: Commutation::Stepped,
            margin_bandwidth: None,
        }
    }

    /// Checks every setting that does not depend on the pump, naming the offending one.
    pub fn validate(&self) -> Result<()> {
        require_positive("control_period", self.control_period)?;
        check_margin(self.switch_margin)?;
        if let Some(w) = self.margin_bandwidth {
            require_positive("margin_bandwidth", w)?;
            // The sampled loop turns unstable towards π/T.
            if w * self.control_period > 1.0 {
                return Err(crate::error::CoreError::invalid(
                    "margin_bandwidth",
                    format!(
                        "{w} rad/s is beyond what a controller sampling every {} s can \
                         close (at most 1/control_period = {} rad/s)",
                        self.control_period,
                        1.0 / self.control_period
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The digital controller for `pump` under these settings (the policy checked
    /// against the pump).
    pub fn digital<'a>(&self, pump: &'a DigitalPump) -> Result<DigitalController<'a>> {
        self.validate()?;
        DigitalController::new(pump, self.switch_margin)?.with_policy(self.policy.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_bad_setting_is_named() {
        let bad = |f: fn(&mut ControlSettings)| {
            let mut s = ControlSettings::default();
            f(&mut s);
            s.validate().unwrap_err().to_string()
        };
        assert!(bad(|s| s.control_period = 0.0).starts_with("control_period"));
        assert!(bad(|s| s.control_period = f64::NAN).starts_with("control_period"));
        assert!(bad(|s| s.switch_margin = 1.0).starts_with("switch_margin"));
        assert!(bad(|s| s.switch_margin = -0.1).starts_with("switch_margin"));
        assert!(bad(|s| s.margin_bandwidth = Some(0.0)).starts_with("margin_bandwidth"));
        assert!(bad(|s| s.margin_bandwidth = Some(500.0)).starts_with("margin_bandwidth"));
        assert!(ControlSettings::default().validate().is_ok());
    }

    #[test]
    fn commutations_round_trip_their_names() {
        for m in Commutation::ALL {
            assert_eq!(Commutation::from_name(m.name()), Some(m));
        }
        assert_eq!(Commutation::from_name("planned"), None);
    }
}
