//! One FMU instance: its state in the FMI co-simulation state machine, its parameters
//! and inputs, and once initialised its [`Model`]. Every method returns what went wrong
//! as a message; [`crate::fmi3`] logs it and turns it into `fmi3Error`.

use dhp_core::controller::{Commutation, ControlSettings};
use dhp_core::cycle::load::Load;
use dhp_core::plant::{CircuitParams, Held, Reading, Settings, SimulationOptions};

use crate::logger::Logger;
use crate::model::{Model, Pump, Setup};
use crate::spec::Spec;
use crate::variables::{lookup, Var};

/// Where the instance is in the FMI 3.0 co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Instantiated,
    Initialization,
    Step,
    Terminated,
    /// An error or a caught panic left the instance unusable until fmi3Reset.
    Failed,
}

/// The parameters (fixed: set before initialization ends) and their values.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    pub speed_min: f64,
    pub speed_max: f64,
    pub standby_speed: f64,
    pub switch_margin: f64,
    pub control_period: f64,
    pub rtol: f64,
    pub atol_scale: f64,
    pub margin: f64,
    pub relief_pressure: f64,
    pub vdp_speed: f64,
    pub vdp_tau: f64,
    pub variable_pump: bool,
    pub load_sensing: bool,
}

impl Params {
    fn defaults(spec: &Spec) -> Params {
        let d = &spec.defaults;
        let (speed_min, speed_max, standby_speed) =
            spec.digital.as_ref().map_or((0.0, 0.0, 0.0), |p| {
                (p.speed_min, p.speed_max, p.standby_speed)
            });
        let (vdp_speed, vdp_tau) = spec
            .variable
            .as_ref()
            .map_or((0.0, 0.0), |v| (v.speed, v.tau));
        Params {
            speed_min,
            speed_max,
            standby_speed,
            switch_margin: d.switch_margin,
            control_period: d.control_period,
            rtol: d.rtol,
            atol_scale: d.atol_scale,
            margin: d.margin,
            relief_pressure: d.relief_pressure,
            vdp_speed,
            vdp_tau,
            variable_pump: spec.digital.is_none(),
            load_sensing: d.load_sensing,
        }
    }
}

/// An FMU instance.
pub struct Instance {
    pub name: String,
    pub logger: Logger,
    pub mode: Mode,
    spec: Spec,
    params: Params,
    demand: f64,
    load_pressure: f64,
    start_time: f64,
    /// The master's relative tolerance, when it gave one (it replaces `rtol`).
    tolerance: Option<f64>,
    model: Option<Model>,
    /// Parameters or inputs changed since the model was built in initialization mode.
    dirty: bool,
}

/// What a method reports when it fails.
pub type Outcome<T> = Result<T, String>;

impl Instance {
    pub fn new(name: String, logger: Logger, spec: Spec) -> Instance {
        let params = Params::defaults(&spec);
        let load_pressure = spec.defaults.load_pressure;
        Instance {
            name,
            logger,
            mode: Mode::Instantiated,
            spec,
            params,
            demand: 0.0,
            load_pressure,
            start_time: 0.0,
            tolerance: None,
            model: None,
            dirty: true,
        }
    }

    fn require(&self, allowed: &[Mode], what: &str) -> Outcome<()> {
        if allowed.contains(&self.mode) {
            Ok(())
        } else {
            Err(format!("{what} is not allowed in {:?} mode", self.mode))
        }
    }

    pub fn enter_initialization(&mut self, tolerance: Option<f64>, start: f64) -> Outcome<()> {
        self.require(&[Mode::Instantiated], "fmi3EnterInitializationMode")?;
        if !start.is_finite() {
            return Err(format!("startTime: must be finite, got {start}"));
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(format!("tolerance: must be positive, got {tol}"));
            }
        }
        self.start_time = start;
        self.tolerance = tolerance;
        self.mode = Mode::Initialization;
        self.dirty = true;
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Outcome<()> {
        self.require(&[Mode::Initialization], "fmi3ExitInitializationMode")?;
        self.ensure_model()?;
        self.mode = Mode::Step;
        let r = self.reading()?;
        self.logger.debug(&format!(
            "initialised at t = {} s: combination {}, speed {:.4} rad/s, pressure {:.6e} Pa",
            r.t, r.active, r.speed, r.pressure
        ));
        Ok(())
    }

    pub fn terminate(&mut self) -> Outcome<()> {
        self.require(&[Mode::Step, Mode::Failed], "fmi3Terminate")?;
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// Back to the state after instantiation: parameters and inputs at their defaults.
    pub fn reset(&mut self) {
        self.params = Params::defaults(&self.spec);
        self.demand = 0.0;
        self.load_pressure = self.spec.defaults.load_pressure;
        self.model = None;
        self.tolerance = None;
        self.dirty = true;
        self.mode = Mode::Instantiated;
    }

    /// The inputs as the plant reads them.
    fn held(&self) -> Outcome<Held> {
        if !(self.demand.is_finite() && self.demand >= 0.0) {
            return Err(format!(
                "demand: must be finite and >= 0 m3/s, got {}",
                self.demand
            ));
        }
        let p = self.load_pressure;
        if !(p.is_finite() && p > 0.0) {
            return Err(format!("load_pressure: must be finite and > 0 Pa, got {p}"));
        }
        Ok(if self.params.load_sensing {
            Held {
                demand: self.demand,
                pressure: Some(p + self.params.margin),
                relief_pressure: None,
            }
        } else {
            Held {
                demand: self.demand,
                pressure: None,
                relief_pressure: Some(p),
            }
        })
    }

    /// The setup the parameters describe, each checked by the core's constructors.
    fn setup(&self) -> Outcome<Setup> {
        let p = &self.params;
        for (name, v) in [
            ("speed_min", p.speed_min),
            ("speed_max", p.speed_max),
            ("standby_speed", p.standby_speed),
            ("vdp_speed", p.vdp_speed),
            ("vdp_tau", p.vdp_tau),
            ("margin", p.margin),
            ("relief_pressure", p.relief_pressure),
        ] {
            if !v.is_finite() {
                return Err(format!("{name}: must be finite, got {v}"));
            }
        }
        let pump = if p.variable_pump {
            let spec = self.spec.variable.as_ref().ok_or(
                "variable_pump: this FMU carries no variable-displacement pump".to_string(),
            )?;
            Pump::Variable(spec.build(p.vdp_speed, p.vdp_tau)?)
        } else {
            let spec = self
                .spec
                .digital
                .as_ref()
                .ok_or("variable_pump: this FMU carries only a variable pump".to_string())?;
            if p.speed_min >= p.speed_max {
                return Err(format!(
                    "speed_min: {} rad/s must be below speed_max ({} rad/s)",
                    p.speed_min, p.speed_max
                ));
            }
            Pump::Digital(spec.build(p.speed_min, p.speed_max, p.standby_speed)?)
        };
        let core = |e: dhp_core::CoreError| e.to_string();
        let commutation = match &self.spec.defaults.commutation {
            None => Commutation::Stepped,
            Some(name) => Commutation::from_name(name)
                .ok_or_else(|| format!("commutation: no mode named {name:?}"))?,
        };
        let load = if p.load_sensing {
            let circuit = CircuitParams::paper(p.relief_pressure);
            Load::load_sensing_of(&circuit, p.margin, p.relief_pressure).map_err(core)?
        } else {
            Load::relief(self.load_pressure).map_err(core)?
        };
        let opts = SimulationOptions {
            control: ControlSettings {
                control_period: p.control_period,
                switch_margin: p.switch_margin,
                commutation,
                ..ControlSettings::paper()
            },
            output_period: p.control_period,
            integrator: Settings {
                rtol: self.tolerance.unwrap_or(p.rtol),
                atol_scale: p.atol_scale,
                ..Settings::default()
            },
            ..SimulationOptions::default()
        };
        opts.validate().map_err(core)?;
        Ok(Setup { pump, load, opts })
    }

    /// Builds (or rebuilds, after a change in initialization mode) the model.
    fn ensure_model(&mut self) -> Outcome<()> {
        if self.model.is_some() && !self.dirty {
            return Ok(());
        }
        let held = self.held()?;
        let setup = self.setup()?;
        let model = Model::start(setup, self.start_time, &held).map_err(|e| e.to_string())?;
        if self.params.load_sensing {
            model
                .check_pressure("load_pressure", held.pressure.unwrap_or(0.0))
                .map_err(|e| e.to_string())?;
        }
        self.model = Some(model);
        self.dirty = false;
        Ok(())
    }

    fn reading(&mut self) -> Outcome<Reading> {
        if self.mode == Mode::Initialization {
            self.ensure_model()?;
        }
        match &self.model {
            Some(m)
                if matches!(
                    self.mode,
                    Mode::Initialization | Mode::Step | Mode::Terminated
                ) =>
            {
                Ok(m.reading())
            }
            _ => Err(format!("outputs are not available in {:?} mode", self.mode)),
        }
    }

    /// `fmi3DoStep` from `current` by `h`: communication points within a nanosecond
    /// of a control instant are taken on it.
    pub fn do_step(&mut self, current: f64, h: f64) -> Outcome<f64> {
        self.require(&[Mode::Step], "fmi3DoStep")?;
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communicationStepSize: must be positive, got {h}"));
        }
        let held = self.held()?;
        let period = self.params.control_period;
        let t0 = self.start_time;
        let model = self.model.as_mut().ok_or("no model: initialise first")?;
        let now = model.reading().t;
        if (current - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(format!(
                "currentCommunicationPoint {current} s is not the FMU's time {now} s"
            ));
        }
        if self.params.load_sensing {
            model
                .check_pressure("load_pressure", held.pressure.unwrap_or(0.0))
                .map_err(|e| e.to_string())?;
        }
        let mut until = current + h;
        let k = ((until - t0) / period).round();
        let instant = t0 + k * period;
        if (instant - until).abs() <= 1e-9 {
            until = instant;
        }
        model.advance_to(until, &held).map_err(|e| e.to_string())?;
        Ok(model.reading().t)
    }

    fn variable(vr: u32) -> Outcome<Var> {
        lookup(vr).ok_or_else(|| format!("value reference {vr}: no such variable"))
    }

    fn known(&self, var: Var) -> bool {
        match var {
            Var::SpeedMin | Var::SpeedMax | Var::StandbySpeed => self.spec.digital.is_some(),
            Var::VdpSpeed | Var::VdpTau => self.spec.variable.is_some(),
            _ => true,
        }
    }

    pub fn get_float64(&mut self, vr: u32) -> Outcome<f64> {
        let var = Self::variable(vr)?;
        if !self.known(var) {
            return Err(format!("value reference {vr}: not in this FMU"));
        }
        let p = &self.params;
        Ok(match var {
            Var::Time => match &self.model {
                Some(m) => m.reading().t,
                None => self.start_time,
            },
            Var::Demand => self.demand,
            Var::LoadPressure => self.load_pressure,
            Var::SpeedMin => p.speed_min,
            Var::SpeedMax => p.speed_max,
            Var::StandbySpeed => p.standby_speed,
            Var::SwitchMargin => p.switch_margin,
            Var::ControlPeriod => p.control_period,
            Var::Rtol => p.rtol,
            Var::AtolScale => p.atol_scale,
            Var::Margin => p.margin,
            Var::ReliefPressure => p.relief_pressure,
            Var::VdpSpeed => p.vdp_speed,
            Var::VdpTau => p.vdp_tau,
            Var::Combination | Var::VariablePump | Var::LoadSensing => {
                return Err(format!("value reference {vr}: not a Float64"))
            }
            output => {
                let r = self.reading()?;
                match output {
                    Var::Flow => r.flow,
                    Var::Pressure => r.pressure,
                    Var::Speed => r.speed,
                    Var::Torque => r.torque,
                    Var::PowerShaft => r.power_in,
                    Var::PowerElectrical => r.power_electrical,
                    Var::PowerHydraulic => r.power_out,
                    Var::EtaV => r.eta_v,
                    Var::EtaM => r.eta_m,
                    Var::EtaG => r.eta_g,
                    Var::EtaSystem => r.eta_system,
                    Var::DisplacementFraction => r.displacement_fraction,
                    _ => r.relief_flow,
                }
            }
        })
    }

    pub fn set_float64(&mut self, vr: u32, value: f64) -> Outcome<()> {
        let var = Self::variable(vr)?;
        if !self.known(var) {
            return Err(format!("value reference {vr}: not in this FMU"));
        }
        if var.is_output() || var == Var::Time {
            return Err(format!("value reference {vr}: an output cannot be set"));
        }
        if var.is_parameter() {
            self.require(
                &[Mode::Instantiated, Mode::Initialization],
                "setting a fixed parameter",
            )?;
        } else {
            self.require(
                &[Mode::Instantiated, Mode::Initialization, Mode::Step],
                "setting an input",
            )?;
        }
        let p = &mut self.params;
        let slot = match var {
            Var::Demand => &mut self.demand,
            Var::LoadPressure => &mut self.load_pressure,
            Var::SpeedMin => &mut p.speed_min,
            Var::SpeedMax => &mut p.speed_max,
            Var::StandbySpeed => &mut p.standby_speed,
            Var::SwitchMargin => &mut p.switch_margin,
            Var::ControlPeriod => &mut p.control_period,
            Var::Rtol => &mut p.rtol,
            Var::AtolScale => &mut p.atol_scale,
            Var::Margin => &mut p.margin,
            Var::ReliefPressure => &mut p.relief_pressure,
            Var::VdpSpeed => &mut p.vdp_speed,
            Var::VdpTau => &mut p.vdp_tau,
            _ => return Err(format!("value reference {vr}: not a Float64")),
        };
        if *slot != value {
            *slot = value;
            self.dirty = true;
        }
        Ok(())
    }

    pub fn get_int32(&mut self, vr: u32) -> Outcome<i32> {
        match Self::variable(vr)? {
            Var::Combination => Ok(self.reading()?.active as i32),
            _ => Err(format!("value reference {vr}: not an Int32")),
        }
    }

    pub fn get_boolean(&mut self, vr: u32) -> Outcome<bool> {
        match Self::variable(vr)? {
            Var::VariablePump => Ok(self.params.variable_pump),
            Var::LoadSensing => Ok(self.params.load_sensing),
            _ => Err(format!("value reference {vr}: not a Boolean")),
        }
    }

    pub fn set_boolean(&mut self, vr: u32, value: bool) -> Outcome<()> {
        let var = Self::variable(vr)?;
        self.require(
            &[Mode::Instantiated, Mode::Initialization],
            "setting a fixed parameter",
        )?;
        let slot = match var {
            Var::VariablePump => &mut self.params.variable_pump,
            Var::LoadSensing => &mut self.params.load_sensing,
            _ => return Err(format!("value reference {vr}: not a Boolean")),
        };
        if *slot != value {
            *slot = value;
            self.dirty = true;
        }
        Ok(())
    }
}
