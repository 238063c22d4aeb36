//! The load a pump works against: the paper's relief valve at one pressure, or a
//! load-sensing machine whose pressure follows the cycle. Its steady laws serve the
//! quasi-static scorer; the plant ([`crate::plant`]) simulates the same laws' dynamics
//! with the same valve and orifice.
//!
//! **Load sensing.** A single-pump load-sensing machine meters the pump's flow into its
//! actuators through a valve whose drop the pump regulator holds at the margin Δp_LS.
//! The cycle gives the pump pressure `p_c(t)` (the highest actuator pressure plus the
//! margin, as [`Cycle::pressure`] documents) and the demanded flow
//! `q_d(t)`. At every control instant the metering orifice is set so that `q_d` passes
//! at the margin into the load pressure `p_L = p_c − Δ`, `Δ = min(Δp_LS, p_c)` (a cycle
//! pressure below the margin is a machine at standby, draining to tank):
//!
//! `q_m = K·√(p_s − p_L)` for p_s > p_L (regularised as every orifice law in
//! [`crate::plant::components`]), 0 otherwise (each section's load-holding check valve),
//! with `K = q_d / √Δ`. The relief valve stays as the safety valve at its own setting.
//! In steady state at the demanded flow the system sits at `p_c`; a pump delivering
//! more than `q_d` (a digital pump below its range) raises the pressure as
//! `p_L + Δ·(q/q_d)²` until the safety valve opens; one delivering less sees
//! less. Energy: `p_L·q_m` is the work the actuators take, `(p_s − p_L)·q_m` the metering
//! loss, `p_s·q_relief` the safety valve's.

use crate::cycle::Cycle;
use crate::demand::Limits;
use crate::error::{require_non_negative, require_positive, CoreError, Result};
use crate::fluid::OIL_DENSITY;
use crate::plant::components::{signed_sqrt, ReliefValve, DP_EPS};
use crate::plant::CircuitParams;

/// The smallest metering drop, Pa: the orifice is never sized for a drop the
/// regularised law does not resolve (16 kPa: the law is the square root to 0.1 %).
pub const MIN_METERING_DROP: f64 = 16.0 * DP_EPS;

/// The load-sensing margin, Pa: the pump pressure above the highest load, both when
/// actuator traces become a cycle (`actuators`) and when the plant's metering orifice
/// is sized (so one default describes one machine). 1.5 MPa: the low end of mobile LS
/// margins (1.4–2.5 MPa in catalogues of LS pumps), enough for the metering valves and
/// lines of a compact machine; a larger margin raises every metering loss by margin·q.
pub const DEFAULT_MARGIN: f64 = 1.5e6;

/// The load-sensing system's settings: one value for the machine, read both where
/// actuator traces become a cycle ([`crate::cycle::actuators`]: margin, standby, moving flow)
/// and where the plant and the scorer run against a load-sensing load (margin, safety
/// valve). Its defaults are written here once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadSensing {
    /// Pump pressure above the highest load, Pa (default [`DEFAULT_MARGIN`]); in the
    /// plant, the metering orifice's drop.
    pub margin: f64,
    /// The least pump pressure, Pa, held also when nothing moves (the LS pump's
    /// standby); `None`: the margin (an LS pump with no load signal regulates to it).
    pub standby_pressure: Option<f64>,
    /// An actuator moves when its supplied flow exceeds this, m³/s; below it, it takes
    /// no flow and sets no pressure (it is held by its valve). A flow threshold is one
    /// number for cylinders and motors alike, where a speed could not be (m/s, rad/s).
    /// 1e-7 m³/s (0.006 L/min): far below any working flow, above the noise of a
    /// velocity differentiated from a measured position.
    pub moving_flow: f64,
    /// The safety valve's cracking pressure, Pa; `None`: 10 % above the cycle's
    /// highest pressure and at least 1 MPa.
    pub relief_pressure: Option<f64>,
}

impl Default for LoadSensing {
    fn default() -> Self {
        LoadSensing {
            margin: DEFAULT_MARGIN,
            standby_pressure: None,
            moving_flow: 1e-7,
            relief_pressure: None,
        }
    }
}

impl LoadSensing {
    /// Checks every setting, naming the offending one.
    pub fn validate(&self) -> Result<()> {
        require_non_negative("margin", self.margin)?;
        if let Some(p) = self.standby_pressure {
            require_non_negative("standby_pressure", p)?;
        }
        require_non_negative("moving_flow", self.moving_flow)?;
        if let Some(p) = self.relief_pressure {
            require_positive("relief_pressure", p)?;
        }
        Ok(())
    }

    /// The standby pressure, Pa (the margin unless given).
    pub fn standby(&self) -> f64 {
        self.standby_pressure.unwrap_or(self.margin)
    }

    /// The safety valve's cracking pressure for a cycle whose highest pressure is
    /// `highest`, Pa: the one given, else 10 % above it and at least 1 MPa.
    pub fn relief_for(&self, highest: f64) -> f64 {
        self.relief_pressure.unwrap_or((1.1 * highest).max(1e6))
    }
}

/// A load.
#[derive(Debug, Clone, PartialEq)]
pub enum Load {
    /// The paper's load: a relief valve (Eq. 5–6) and the density of the oil it passes.
    Relief { valve: ReliefValve, density: f64 },
    /// A load-sensing machine following the cycle's pressures (see the module docs):
    /// its margin (Pa), its safety relief valve and the oil's density.
    LoadSensing {
        margin: f64,
        safety: ReliefValve,
        density: f64,
    },
}

/// The metering orifice as set at one control instant: `q = K·√(p − p_L)`, one way.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Metering {
    /// K, m³/s per √Pa (0: closed).
    pub coefficient: f64,
    /// Load pressure p_L downstream of the orifice, Pa.
    pub load_pressure: f64,
}

impl Metering {
    /// Flow (m³/s) from the system at `p` into the load.
    #[inline]
    pub fn flow(&self, p: f64) -> f64 {
        let dp = p - self.load_pressure;
        if dp > 0.0 {
            self.coefficient * signed_sqrt(dp, DP_EPS)
        } else {
            0.0
        }
    }
}

/// A load as it stands at one instant: the laws the scorer settles against.
#[derive(Debug, Clone, Copy)]
pub struct LoadAt<'a> {
    valve: &'a ReliefValve,
    density: f64,
    metering: Metering,
    /// The pressure the demand is wanted at (None: whatever the relief valve sets).
    wanted: Option<f64>,
}

impl LoadAt<'_> {
    /// The metering orifice in force (closed for a relief-valve load).
    pub fn metering(&self) -> Metering {
        self.metering
    }

    /// The safety (or load) relief valve.
    pub fn valve(&self) -> &ReliefValve {
        self.valve
    }

    /// Flow the relief valve passes at `p` in steady state, m³/s.
    pub fn relief_flow(&self, p: f64) -> f64 {
        self.valve
            .flow(self.valve.static_opening(p), p, self.density)
    }

    /// The pressure (Pa) at which the load takes `flow` (m³/s) in steady state.
    pub fn steady_pressure(&self, flow: f64) -> f64 {
        let m = self.metering;
        if m.coefficient == 0.0 {
            return if flow > 0.0 || self.wanted.is_none() {
                self.valve.static_pressure(flow, self.density)
            } else {
                self.wanted
                    .unwrap_or(0.0)
                    .min(self.valve.cracking_pressure())
            };
        }
        let excess = |p: f64| m.flow(p) + self.relief_flow(p) - flow;
        if flow <= 0.0 {
            return m.load_pressure;
        }
        // Bracket: the orifice alone passes `flow` at p_L + (q/K)² (a little more with
        // the regularisation); the relief valve only adds flow.
        let (mut lo, mut hi) = (m.load_pressure, m.load_pressure + 1e5);
        while excess(hi) < 0.0 && hi < 1e11 {
            hi = m.load_pressure + 2.0 * (hi - m.load_pressure);
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if excess(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-13 * hi {
                break;
            }
        }
        0.5 * (lo + hi)
    }

    /// The pressure credited to the flow that meets the demand: the cycle's (no more
    /// than the system had), or the system pressure for a relief-valve load.
    pub fn useful_pressure(&self, p: f64) -> f64 {
        match self.wanted {
            Some(w) => w.min(p),
            None => p,
        }
    }

    /// Steady split of `flow` at `p`: (load work, metering loss, relief) powers, W.
    pub fn powers(&self, p: f64, flow: f64) -> (f64, f64, f64) {
        let q_m = self.metering.flow(p).min(flow.max(0.0));
        let q_r = (flow - q_m).max(0.0);
        let p_l = self.metering.load_pressure;
        (p_l * q_m, (p - p_l) * q_m, p * q_r)
    }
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

    /// A load-sensing machine with `margin` (Pa, > 0) and `circuit`'s relief valve as
    /// its safety valve, cracking at `relief_pressure` (Pa, > 0).
    pub fn load_sensing_of(
        circuit: &CircuitParams,
        margin: f64,
        relief_pressure: f64,
    ) -> Result<Self> {
        require_positive("margin", margin)?;
        require_positive("relief_pressure", relief_pressure)?;
        circuit.validate()?;
        let circuit = circuit.clone().with_load(relief_pressure);
        Ok(Load::LoadSensing {
            margin,
            safety: circuit.relief,
            density: circuit.fluid.density,
        })
    }

    /// The load a run of `cycle` in `circuit` (default: the paper's) is against: a
    /// load-sensing load following the cycle's pressures when it gives them (`sensing`,
    /// default [`LoadSensing::default`]), else the relief valve cracking at
    /// `load_pressure`. Settings that do not fit the cycle are errors naming them.
    pub fn for_cycle(
        circuit: Option<&CircuitParams>,
        cycle: &Cycle,
        load_pressure: Option<f64>,
        sensing: Option<&LoadSensing>,
    ) -> Result<Self> {
        let paper;
        let circuit = match circuit {
            Some(c) => c,
            None => {
                // The valve's geometry is the paper's; its setting is the load's own.
                paper = CircuitParams::paper(1e7);
                &paper
            }
        };
        match cycle.max_pressure() {
            Some(highest) => {
                if load_pressure.is_some() {
                    return Err(CoreError::invalid(
                        "load_pressure",
                        "the cycle gives its own pressures; leave load_pressure out (or \
                         give a flow-only cycle)",
                    ));
                }
                let sensing = sensing.copied().unwrap_or_default();
                sensing.validate()?;
                let relief = sensing.relief_for(highest);
                if relief < highest {
                    return Err(CoreError::invalid(
                        "relief_pressure",
                        format!(
                            "{relief:e} Pa is below the cycle's highest pressure \
                             ({highest:e} Pa): the safety valve would carry the load"
                        ),
                    ));
                }
                Load::load_sensing_of(circuit, sensing.margin, relief)
            }
            None => {
                if sensing.is_some() {
                    return Err(CoreError::invalid(
                        "load_sensing",
                        "only a cycle with pressures runs against a load-sensing load (its \
                         margin, its safety valve's relief_pressure); this cycle gives \
                         flows only: its load is the relief valve at load_pressure",
                    ));
                }
                let p = load_pressure.ok_or_else(|| {
                    CoreError::invalid(
                        "load_pressure",
                        "a flow-only cycle runs against a relief valve: give its \
                         cracking pressure (Pa), or a cycle with pressures",
                    )
                })?;
                Load::relief_of(circuit, p)
            }
        }
    }

    /// The relief valve: the load itself, or the load-sensing machine's safety valve.
    pub fn valve(&self) -> &ReliefValve {
        match self {
            Load::Relief { valve, .. } => valve,
            Load::LoadSensing { safety, .. } => safety,
        }
    }

    /// The density of the oil the load passes, kg/m³.
    pub fn density(&self) -> f64 {
        match self {
            Load::Relief { density, .. } | Load::LoadSensing { density, .. } => *density,
        }
    }

    /// Whether the load follows the cycle's pressures.
    pub fn follows_cycle(&self) -> bool {
        matches!(self, Load::LoadSensing { .. })
    }

    /// Checks that `cycle` gives what this load reads: pressures for a load-sensing
    /// load, and none for a relief valve (whose pressure is its own), naming the
    /// mismatch.
    pub fn check_cycle(&self, cycle: &Cycle) -> Result<()> {
        match (self, cycle.pressures().is_some()) {
            (Load::LoadSensing { .. }, false) => Err(CoreError::invalid(
                "cycle",
                "a load-sensing load follows the cycle's pressures, and this cycle gives none",
            )),
            (Load::Relief { .. }, true) => Err(CoreError::invalid(
                "load_pressure",
                "the cycle gives its own pressures: run it against them (a load-sensing \
                 load) or drop them for a constant load pressure",
            )),
            _ => Ok(()),
        }
    }

    /// Checks that `cycle` suits this load ([`Self::check_cycle`]) and that the
    /// pressures asked for are within what a pump with `limits` answers for.
    pub fn check(&self, limits: &Limits, cycle: &Cycle) -> Result<()> {
        self.check_cycle(cycle)?;
        if self.follows_cycle() {
            limits.check_pressure("cycle pressures", self.design_pressure(cycle))
        } else {
            limits.check_pressure("load_pressure", self.nominal_pressure())
        }
    }

    /// The same load in `circuit`: its relief valve set to this load's pressure, its oil.
    pub fn in_circuit(&self, circuit: &CircuitParams) -> Result<Load> {
        match self {
            Load::Relief { valve, .. } => Load::relief_of(circuit, valve.cracking_pressure()),
            Load::LoadSensing { margin, safety, .. } => {
                Load::load_sensing_of(circuit, *margin, safety.cracking_pressure())
            }
        }
    }

    /// The load at an instant with demand `flow` (m³/s) wanted at `pressure` (Pa; the
    /// cycle's, None for a flow-only cycle).
    pub fn at(&self, flow: f64, pressure: Option<f64>) -> LoadAt<'_> {
        match self {
            Load::Relief { valve, density } => LoadAt {
                valve,
                density: *density,
                metering: Metering::default(),
                wanted: None,
            },
            Load::LoadSensing {
                margin,
                safety,
                density,
            } => {
                let p_c = pressure.unwrap_or(0.0).max(0.0);
                let drop = margin.min(p_c).max(MIN_METERING_DROP);
                let load_pressure = (p_c - drop).max(0.0);
                let coefficient = if flow > 0.0 {
                    flow / signed_sqrt(drop, DP_EPS)
                } else {
                    0.0
                };
                LoadAt {
                    valve: safety,
                    density: *density,
                    metering: Metering {
                        coefficient,
                        load_pressure,
                    },
                    wanted: Some(p_c),
                }
            }
        }
    }

    /// The highest pressure the load asks of the pump in steady state at demand, Pa:
    /// the relief valve's cracking pressure, or the cycle's highest pressure.
    pub fn design_pressure(&self, cycle: &Cycle) -> f64 {
        match self {
            Load::Relief { valve, .. } => valve.cracking_pressure(),
            Load::LoadSensing { .. } => cycle.max_pressure().unwrap_or(0.0),
        }
    }

    /// The nominal load pressure: the relief valve's cracking pressure (for a
    /// load-sensing load, its safety valve's).
    pub fn nominal_pressure(&self) -> f64 {
        self.valve().cracking_pressure()
    }

    /// The pressure (Pa) at which a relief-valve load passes `flow` (m³/s) in steady
    /// state (a load-sensing load at a demand of `flow` at its safety setting).
    pub fn steady_pressure(&self, flow: f64) -> f64 {
        self.at(flow, Some(self.nominal_pressure()))
            .steady_pressure(flow)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Interpolation;

    const LPM: f64 = 1.0 / 60_000.0;

    fn ls(margin: f64, relief: f64) -> Load {
        Load::load_sensing_of(&CircuitParams::paper(relief), margin, relief).unwrap()
    }

    #[test]
    fn load_sensing_settings_default_and_name_what_is_wrong() {
        let d = LoadSensing::default();
        assert_eq!((d.margin, d.standby()), (DEFAULT_MARGIN, DEFAULT_MARGIN));
        assert_eq!(d.relief_for(20e6), 22e6);
        assert_eq!(d.relief_for(0.5e6), 1e6); // at least 1 MPa
        let given = LoadSensing {
            relief_pressure: Some(30e6),
            standby_pressure: Some(2e6),
            ..d
        };
        assert_eq!((given.relief_for(20e6), given.standby()), (30e6, 2e6));
        let bad = |s: LoadSensing| s.validate().unwrap_err().to_string();
        assert!(bad(LoadSensing { margin: -1.0, ..d }).starts_with("margin"));
        assert!(bad(LoadSensing {
            relief_pressure: Some(0.0),
            ..d
        })
        .starts_with("relief_pressure"));
        assert!(bad(LoadSensing {
            moving_flow: f64::NAN,
            ..d
        })
        .starts_with("moving_flow"));
    }

    #[test]
    fn at_the_demanded_flow_the_system_sits_at_the_cycle_pressure() {
        let load = ls(2e6, 30e6);
        for (q, p) in [(10.0, 12e6), (1.0, 3e6), (30.0, 26e6), (5.0, 1e6)] {
            let at = load.at(q * LPM, Some(p));
            let steady = at.steady_pressure(q * LPM);
            assert!((steady - p).abs() < 1e-7 * p, "{q} L/min at {p}: {steady}");
            let (work, metering, relief) = at.powers(steady, q * LPM);
            assert!(relief.abs() < 1e-9 * work.max(1.0), "closed safety valve");
            // Metering loss: the margin (or the whole pressure below it) times the flow.
            let drop = p.min(2e6);
            assert!((metering - drop * q * LPM).abs() < 1e-6 * metering);
            assert!((work - (p - drop) * q * LPM).abs() < 1e-6 * work.max(1.0));
        }
    }

    #[test]
    fn oversupply_raises_the_pressure_by_the_square_of_the_ratio() {
        let load = ls(2e6, 40e6);
        let at = load.at(4.0 * LPM, Some(12e6));
        // Hand check: p_L + Δ·(q/q_d)², the regularisation within 1e-4.
        let p = at.steady_pressure(8.0 * LPM);
        assert!((p - (10e6 + 2e6 * 4.0)).abs() < 1e-4 * p, "{p}");
        // Far above: the safety valve takes the rest at about its setting.
        let p = at.steady_pressure(40.0 * LPM);
        assert!(p > 40e6 && p < 45e6, "{p}");
        let (work, metering, relief) = at.powers(p, 40.0 * LPM);
        assert!(relief > 0.0 && work > 0.0 && metering > 0.0);
        assert!(((work + metering + relief) - p * 40.0 * LPM).abs() < 1e-9 * p * 40.0 * LPM);
        // No demand: the orifice is shut, any flow goes over the safety valve.
        let closed = load.at(0.0, Some(5e6));
        let valve = ReliefValve::paper(40e6);
        assert_eq!(
            closed.steady_pressure(2.0 * LPM),
            valve.static_pressure(2.0 * LPM, OIL_DENSITY)
        );
        assert_eq!(closed.steady_pressure(0.0), 5e6);
    }

    #[test]
    fn the_useful_pressure_is_the_cycles_as_far_as_the_system_reached_it() {
        let load = ls(2e6, 30e6);
        let at = load.at(10.0 * LPM, Some(12e6));
        assert_eq!(at.useful_pressure(14e6), 12e6);
        assert_eq!(at.useful_pressure(11e6), 11e6);
        let relief = Load::relief(10e6).unwrap();
        assert_eq!(relief.at(LPM, None).useful_pressure(10.3e6), 10.3e6);
    }

    #[test]
    fn a_load_and_its_cycle_must_agree_on_who_sets_the_pressure() {
        let flow_only = Cycle::new(vec![0.0, 1.0], vec![LPM, LPM], Interpolation::Step).unwrap();
        let with_p = Cycle::with_pressures(
            vec![0.0, 1.0],
            vec![LPM, LPM],
            vec![5e6, 6e6],
            Interpolation::Step,
        )
        .unwrap();
        assert!(ls(2e6, 30e6).check_cycle(&with_p).is_ok());
        assert!(ls(2e6, 30e6).check_cycle(&flow_only).is_err());
        assert!(Load::relief(10e6).unwrap().check_cycle(&with_p).is_err());
        assert!(Load::relief(10e6).unwrap().check_cycle(&flow_only).is_ok());
        assert!(Load::load_sensing_of(&CircuitParams::paper(1e7), 0.0, 1e7).is_err());
        assert!(Load::load_sensing_of(&CircuitParams::paper(1e7), 1e6, -1.0).is_err());
    }
}
