//! What both test circuits (ISO 4409 style) share: their parameters, the measures
//! taken off a state for outputs and energy accounting, and the end stops of the valve
//! spools. The circuits themselves: [`super::digital_circuit`], [`super::variable_circuit`].
//!
//! Tank pressure is 0 (all pressures are gauge). Pressures are not allowed to go below
//! zero in the loss maps (no cavitation model).

use super::components::{CheckValve, Fluid, OnOffValve, ReliefValve};

/// Settings shared by both circuits.
#[derive(Debug, Clone, PartialEq)]
pub struct CircuitParams {
    pub fluid: Fluid,
    pub relief: ReliefValve,
    /// System volume V_s, m³. The paper's VDP model uses 5e-3 m³; the same is used for
    /// the digital pump so both see the same load.
    pub system_volume: f64,
    /// Outlet volume of each digital unit (pump to check valve), m³. Not given; 1e-5 m³
    /// (10 cm³: the pump's outlet port and the valve block mounted on it). The volume
    /// matters for the check valve: its opening, the outlet pressure and the opening's
    /// second-order lag form a loop whose gain grows without bound as the valve nears
    /// its cracking point; the loop stays stable only while the outlet pressure responds
    /// much faster than the valve (β/V_o·∂q/∂p ≫ ω_n). With 0.1 L the valve chatters
    /// at 2 L/min; with 10 cm³ it settles.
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
            unit_volume: 1e-5,
            check: CheckValve::default(),
            on_off: OnOffValve::default(),
        }
    }
}

/// Keeps a (position, velocity) pair from pushing through an end stop.
#[inline]
pub(super) fn end_stop(x: f64, v: f64, a: f64, lo: f64, hi: f64) -> (f64, f64) {
    if (x <= lo && v <= 0.0 && a <= 0.0) || (x >= hi && v >= 0.0 && a >= 0.0) {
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
    /// Power dissipated by the relief valve (the load), W.
    pub relief_power: f64,
    /// Stored energy of all volumes, J (p²·V / 2β).
    pub stored: f64,
    /// Theoretical flow of the units commanded active, m³/s.
    pub theoretical_flow: f64,
    /// Per unit flow through its check valve, m³/s.
    pub unit_flows: Vec<f64>,
}
