//! What both test circuits (ISO 4409 style) share: their parameters, the measures
//! taken off a state for outputs and energy accounting, and the end stops of the valve
//! spools. The circuits themselves: [`super::digital_circuit`], [`super::variable_circuit`].
//!
//! Tank pressure is 0 (all pressures are gauge). Pressures are not allowed to go below
//! zero in the loss maps (no cavitation model).

use super::components::{CheckValve, Fluid, OnOffValve, ReliefValve};
use crate::error::{require_non_negative, require_positive, CoreError, Result};

/// Settings shared by both circuits.
#[derive(Debug, Clone, PartialEq)]
pub struct CircuitParams {
    pub fluid: Fluid,
    pub relief: ReliefValve,
    /// System volume V_s, m³. The paper's VDP model uses 5e-3 m³; the same is used for
    /// the digital pump so both see the same load.
    pub system_volume: f64,
    /// Outlet volume of each digital unit (pump to check valve), m³. Not given; 2e-6 m³
    /// (2 cm³: the pump's outlet port and the check valve's cavity in a valve block
    /// mounted on it). The volume matters for the check valve: its opening, the outlet
    /// pressure and the opening's second-order lag form a loop whose gain grows as the
    /// valve's opening range narrows and as it nears cracking; the loop stays stable
    /// only while the outlet pressure responds much faster than the valve
    /// (β/V_o·∂q/∂p ≫ ω_n). The default pair, 2 cm³ with the valve fully open 0.05 MPa
    /// above cracking ([`CheckValve::opening_range`]), follows the paper's Eq. 7 to
    /// within 0.05 MPa of drop and settles without ripple at every steady flow (0.5–25
    /// L/min, 10 and 20 MPa); with 10 cm³ the same law rings after every commutation
    /// (ten times the integration steps), with 0.1 L the valve chatters at 2 L/min.
    pub unit_volume: f64,
    pub check: CheckValve,
    pub on_off: OnOffValve,
}

impl CircuitParams {
    pub fn paper(cracking_pressure: f64) -> Self {
        CircuitParams {
            fluid: Fluid::default(),
            relief: ReliefValve::paper(cracking_pressure),
            system_volume: 5e-3,
            unit_volume: 2e-6,
            check: CheckValve::default(),
            on_off: OnOffValve::default(),
        }
    }

    /// The same circuit with the relief valve set to crack at `cracking_pressure` (Pa).
    pub fn with_load(mut self, cracking_pressure: f64) -> Self {
        self.relief.preload = cracking_pressure * self.relief.area() / self.relief.spring;
        self
    }

    /// Checks every parameter, naming the offending one.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("density", self.fluid.density),
            ("bulk_modulus", self.fluid.bulk_modulus),
            ("system_volume", self.system_volume),
            ("unit_volume", self.unit_volume),
            ("relief_diameter", self.relief.diameter),
            ("relief_opening_fraction", self.relief.opening_fraction),
            ("relief_discharge", self.relief.discharge),
            ("relief_damping", self.relief.damping),
            ("relief_spring", self.relief.spring),
            ("relief_max_opening", self.relief.max_opening),
            ("relief_mass", self.relief.mass),
            ("check_flow_coefficient", self.check.flow_coefficient),
            ("check_opening_range", self.check.opening_range),
            ("check_natural_frequency", self.check.natural_frequency),
            ("check_damping_ratio", self.check.damping_ratio),
            ("on_off_diameter", self.on_off.diameter),
            ("on_off_opening_fraction", self.on_off.opening_fraction),
            ("on_off_max_opening", self.on_off.max_opening),
            ("on_off_discharge", self.on_off.discharge),
            (
                "on_off_natural_frequency_on",
                self.on_off.natural_frequency_on,
            ),
            (
                "on_off_natural_frequency_off",
                self.on_off.natural_frequency_off,
            ),
            ("on_off_damping_ratio", self.on_off.damping_ratio),
        ];
        for (name, v) in positive {
            require_positive(name, v)?;
        }
        for (name, v) in [
            ("check_cracking_pressure", self.check.cracking_pressure),
            ("on_off_delay_on", self.on_off.delay_on),
            ("on_off_delay_off", self.on_off.delay_off),
        ] {
            require_non_negative(name, v)?;
        }
        let phi = self.relief.jet_angle;
        require_positive("relief_jet_angle", phi)?;
        if phi > std::f64::consts::FRAC_PI_2 {
            return Err(CoreError::invalid(
                "relief_jet_angle",
                format!("{phi} rad: a jet angle lies in (0, π/2]"),
            ));
        }
        if self.relief.opening_fraction > 1.0 || self.on_off.opening_fraction > 1.0 {
            return Err(CoreError::invalid(
                "opening_fraction",
                "a share of the circumference: at most 1",
            ));
        }
        Ok(())
    }
}

/// The circuit a run uses against `load`: `params` (the paper's when None) with the
/// relief valve set to the load's pressure, and the load as that circuit builds it.
pub(super) fn circuit_for(
    load: &crate::cycle::load::Load,
    params: Option<CircuitParams>,
) -> crate::error::Result<(CircuitParams, crate::cycle::load::Load)> {
    let pressure = load.nominal_pressure();
    let params = match params {
        Some(p) => p.with_load(pressure),
        None => CircuitParams::paper(pressure),
    };
    params.validate()?;
    let load = load.in_circuit(&params)?;
    Ok((params, load))
}

/// The load's flows and powers at system pressure `ps`: fills the relief and metering
/// fields of `m` (both circuits discharge the system volume the same way).
#[inline]
pub(super) fn load_measures(
    params: &CircuitParams,
    metering: &crate::cycle::load::Metering,
    ps: f64,
    xr: f64,
    m: &mut Measures,
) {
    m.relief_flow = params.relief.flow(xr, ps, params.fluid.density);
    m.relief_power = ps * m.relief_flow;
    m.metering_flow = metering.flow(ps);
    m.load_power = metering.load_pressure * m.metering_flow;
    m.metering_power = (ps - metering.load_pressure) * m.metering_flow;
}

/// Share of a spool's travel within which it counts as resting on its stop.
pub(super) const STOP_BAND: f64 = 1e-9;

/// Keeps a (position, velocity) pair from pushing through an end stop.
#[inline]
pub(super) fn end_stop(x: f64, v: f64, a: f64, lo: f64, hi: f64) -> (f64, f64) {
    // A spool within a hair of its stop and pushed onto it rests there: without the
    // band, Newton's iterates a few ulps off the stop see the full spring force and
    // the step size collapses (a safety valve held shut 13 MPa below its setting).
    let band = STOP_BAND * (hi - lo);
    if (x <= lo + band && v <= 0.0 && a <= 0.0) || (x >= hi - band && v >= 0.0 && a >= 0.0) {
        (0.0, 0.0)
    } else {
        (v, a)
    }
}

#[inline]
pub(super) fn project_pair(y: &mut [f64], i: usize, lo: f64, hi: f64) {
    if y[i] < lo {
        y[i] = lo;
        y[i + 1] = y[i + 1].max(0.0);
    } else if y[i] > hi {
        y[i] = hi;
        y[i + 1] = y[i + 1].min(0.0);
    }
}
/// Flows and powers of a circuit at one state (for outputs and energy accounting).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Measures {
    /// Flow into the system volume, m³/s.
    pub flow: f64,
    pub relief_flow: f64,
    /// Shaft power, W.
    pub power_in: f64,
    /// Hydraulic power into the system line, W (p_s × flow).
    pub power_out: f64,
    /// Power lost inside the pumps (leakage and loss torque), W.
    pub pump_loss: f64,
    /// Power lost in the valves between pumps and system (check, on/off), W.
    pub valve_loss: f64,
    /// Power dissipated by the relief valve (the load, or the safety valve), W.
    pub relief_power: f64,
    /// A load-sensing load's metering orifice: flow into the load (m³/s), the power the
    /// actuators take (p_L·q_m) and the metering loss ((p_s − p_L)·q_m), W.
    pub metering_flow: f64,
    pub load_power: f64,
    pub metering_power: f64,
    /// Stored energy of all volumes, J (p²·V / 2β).
    pub stored: f64,
    /// Hydraulic power at the pump outlets, W: Σ p_i·q_i of each unit's real flow at its
    /// own outlet pressure (the paper's §3.1 reads each combination there). Vented units'
    /// outlets sit a few kPa above tank, so their terms are negligible; a unit being
    /// connected or released counts in proportion to its outlet pressure.
    pub pump_power_out: f64,
    /// Σ p_i⁺·ω·D_i: the same with each unit's theoretical flow (for η_v, η_m at the outlets).
    pub pump_power_theoretical: f64,
    /// Per unit flow through its check valve, m³/s.
    pub unit_flows: Vec<f64>,
    /// The pump's shaft torque and the motor's (they differ while the shaft speeds up or
    /// slows down), N·m.
    pub pump_torque: f64,
    pub motor_torque: f64,
    /// The drive's torque limit at the shaft's speed, N·m (0 without a drive).
    pub torque_limit: f64,
    /// Electrical power drawn (the shaft power from an ideal source), the drive's loss,
    /// and braking power a non-regenerative drive burns, W.
    pub power_electrical: f64,
    pub drive_loss: f64,
    pub brake_power: f64,
    /// Kinetic energy of the shaft, J (0 for a speed source).
    pub kinetic: f64,
}

impl Measures {
    /// The efficiencies at this state, each in [0, 1] (0 where a power is not
    /// positive): η_v and η_m at the pump outlets, η_g = η_v·η_m, and the system's
    /// p_s·q_s / P_in after the valves.
    pub fn efficiencies(&self) -> [f64; 4] {
        let share = |a: f64, b: f64| {
            if a > 0.0 && b > 0.0 {
                (a / b).min(1.0)
            } else {
                0.0
            }
        };
        [
            share(self.pump_power_out, self.pump_power_theoretical),
            share(self.pump_power_theoretical, self.power_in),
            share(self.pump_power_out, self.power_in),
            share(self.power_out, self.power_in),
        ]
    }
}

/// A relief load's setting as a run's inputs move it ([`super::Inputs::relief_pressure`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct ReliefSetting {
    applied: Option<f64>,
}

impl ReliefSetting {
    /// Sets `params`' relief valve (and the relief `load`) to the inputs' pressure when
    /// they give a new one; whether it moved. A load-sensing load's safety valve keeps
    /// its setting. The pressure must be positive and within what `limits` answer for.
    pub fn apply(
        &mut self,
        inputs: &(impl super::Inputs + ?Sized),
        limits: &crate::demand::Limits,
        params: &mut CircuitParams,
        load: &mut crate::cycle::load::Load,
    ) -> Result<bool> {
        let Some(p) = inputs.relief_pressure() else {
            return Ok(false);
        };
        if self.applied == Some(p) || !matches!(load, crate::cycle::load::Load::Relief { .. }) {
            return Ok(false);
        }
        // The load already cracks there (to rounding: a setting read back from its
        // spring preload): the circuit stands as the load built it.
        if (load.nominal_pressure() - p).abs() <= 1e-12 * p.abs() {
            self.applied = Some(p);
            return Ok(false);
        }
        let moved = crate::cycle::load::Load::relief(p)?;
        limits.check_pressure("load_pressure", p)?;
        *params = params.clone().with_load(p);
        *load = moved.in_circuit(params)?;
        self.applied = Some(p);
        Ok(true)
    }
}
