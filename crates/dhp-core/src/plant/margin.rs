//! The load-sensing pump's margin loop: the flow it is commanded is the demand fed
//! forward, plus what charging the system volume to the load's moving pressure takes,
//! plus feedback on the measured margin, so the pump pressure follows the load through
//! the system volume instead of lagging it (as a real load-sensing pump's compensator
//! does, and a digital pump's "load-sensing pressure" mode).
//!
//! At control instant k, with the pump pressure the load wants p*_k (its sensed
//! pressure plus the margin: the cycle's pressure), the measured pump pressure p_k,
//! period T, system volume V and bulk modulus β:
//!
//!   q_cmd = q_d + (V/β)·(p*_k − p*_k−1)/T + K·(p*_k − p_k),   K = ω_c·V/β
//!
//! The feedback alone charges the volume with the time constant 1/ω_c (the metering
//! orifice's own regulation makes it faster); the charging term uses the load
//! pressure's last change only (causal: a machine senses its load, it does not know the
//! next one). ω_c is the setting's `margin_bandwidth`; well below π/T, the sampled
//! loop's limit. The command is never negative. Without a metering orifice (the
//! paper's relief-valve load) there is no margin to hold: the command is the demand.

use super::circuit::CircuitParams;
use crate::cycle::load::Metering;

/// The margin loop's memory: the wanted pressure at the previous instant.
#[derive(Debug, Clone, Copy)]
pub struct MarginLoop {
    bandwidth: f64,
    previous: Option<(f64, f64)>,
}

impl MarginLoop {
    /// The loop at `bandwidth` rad/s (None: no loop).
    pub fn new(bandwidth: Option<f64>) -> Option<Self> {
        bandwidth.map(|bandwidth| MarginLoop {
            bandwidth,
            previous: None,
        })
    }

    /// The flow to command at `t` for `demand` (m³/s) wanted at pump pressure `wanted`
    /// (Pa), with the metering orifice in force and the measured pump pressure `p`, in
    /// `params`' circuit.
    pub fn command(
        &mut self,
        t: f64,
        (demand, wanted): (f64, Option<f64>),
        metering: &Metering,
        p: f64,
        params: &CircuitParams,
    ) -> f64 {
        let wanted = match wanted {
            Some(w) if metering.coefficient > 0.0 && w.is_finite() && p.is_finite() => w,
            _ => {
                self.previous = None;
                return demand;
            }
        };
        let compliance = params.system_volume / params.fluid.bulk_modulus;
        let charging = match self.previous {
            Some((t0, p0)) if t > t0 => compliance * (wanted - p0) / (t - t0),
            _ => 0.0,
        };
        self.previous = Some((t, wanted));
        let feedback = self.bandwidth * compliance * (wanted - p);
        (demand + charging + feedback).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_its_margin_with_a_steady_load_the_command_is_the_demand() {
        let params = CircuitParams::paper(20e6);
        let metering = Metering {
            coefficient: 1e-7,
            load_pressure: 10e6,
        };
        let mut lp = MarginLoop::new(Some(20.0)).unwrap();
        let q = (3e-4, Some(11.5e6));
        assert_eq!(lp.command(0.0, q, &metering, 11.5e6, &params), 3e-4);
        assert_eq!(lp.command(0.01, q, &metering, 11.5e6, &params), 3e-4);
    }

    #[test]
    fn a_low_margin_and_a_rising_load_ask_for_the_volume_they_need() {
        // 1 MPa short at 20 rad/s: 20·V/β·1e6; the wanted pressure rising 1 MPa in
        // 10 ms: V/β·1e8.
        let params = CircuitParams::paper(20e6);
        let c = params.system_volume / params.fluid.bulk_modulus;
        let mut lp = MarginLoop::new(Some(20.0)).unwrap();
        let metering = Metering {
            coefficient: 1e-7,
            load_pressure: 10e6,
        };
        lp.command(0.0, (3e-4, Some(11.5e6)), &metering, 11.5e6, &params);
        let q = lp.command(0.01, (3e-4, Some(12.5e6)), &metering, 11.5e6, &params);
        let expected = 3e-4 + c * 1e6 / 0.01 + 20.0 * c * 1e6;
        assert!((q - expected).abs() <= 1e-15, "{q} against {expected}");
    }

    #[test]
    fn without_a_metering_orifice_or_when_off_there_is_no_loop() {
        let params = CircuitParams::paper(20e6);
        let mut lp = MarginLoop::new(Some(20.0)).unwrap();
        let closed = Metering::default();
        assert_eq!(
            lp.command(0.0, (3e-4, Some(9e6)), &closed, 5e6, &params),
            3e-4
        );
        assert_eq!(
            lp.command(
                0.0,
                (3e-4, None),
                &Metering {
                    coefficient: 1e-7,
                    load_pressure: 1e6
                },
                5e6,
                &params
            ),
            3e-4
        );
        assert!(MarginLoop::new(None).is_none());
    }
}
