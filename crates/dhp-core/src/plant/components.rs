//! Valve and volume laws of the test circuits (paper Eq. 5–9), with every parameter.
//!
//! Orifice laws `q ∝ √|Δp|` have an infinite slope at Δp = 0, which stalls any
//! implicit solver; they are regularised as `q = K·Δp / (Δp² + Δp_ε²)^¼`, equal to the
//! turbulent law to 0.1 % once |Δp| > 16·Δp_ε (Δp_ε = 1 kPa here).

/// Smooth signed square root: `x / (x² + ε²)^¼`.
#[inline]
pub fn signed_sqrt(x: f64, eps: f64) -> f64 {
    x / (x * x + eps * eps).sqrt().sqrt()
}

/// Regularisation pressure of the orifice laws, Pa.
pub const DP_EPS: f64 = 1e3;

pub use crate::fluid::Fluid;

/// The pressure relief valve that sets the load (Eq. 5–6).
#[derive(Debug, Clone, PartialEq)]
pub struct ReliefValve {
    /// Spool diameter d, m (paper: 0.0025).
    pub diameter: f64,
    /// Fraction of the circumference that opens, f (paper: 1).
    pub opening_fraction: f64,
    /// Discharge coefficient c_d. Not given for the relief valve; 0.67 as for the on/off valves.
    pub discharge: f64,
    /// Viscous friction B, N·s/m (paper: 1200).
    pub damping: f64,
    /// Spring rate k_s, N/m (paper: 10 000).
    pub spring: f64,
    /// Maximum opening x_max, m (paper: 0.0015).
    pub max_opening: f64,
    /// Spool mass M, kg. Not given; 0.01 kg (a 2.5 mm spool with its spring seat). With
    /// B = 1200 N·s/m the spool is heavily overdamped: it follows the pressure with the
    /// time constant B/k_s = 0.12 s, the mass only adds a fast pole at −B/M.
    pub mass: f64,
    /// Spring preload x₀, m: the valve cracks at p = k_s·x₀/A_c.
    pub preload: f64,
    /// Jet angle φ of the flow leaving the metering edge, rad. The paper's Eq. 5–6 have
    /// no flow force, which is φ = π/2 (the default). Otherwise the jet's momentum pushes
    /// the spool shut with F = k_f·x, k_f = 2·c_d·Δp·π·d·f·sin φ·cos φ, and the flow
    /// area is π·d·f·x·sin φ (Hopsan's `HydraulicPressureReliefValveG` defaults to
    /// φ = 1.17 rad, where k_f is 3.8–7.6 times the spring's rate at 10–20 MPa).
    pub jet_angle: f64,
}

impl ReliefValve {
    /// The paper's relief valve set to crack at `cracking_pressure` (Pa).
    pub fn paper(cracking_pressure: f64) -> Self {
        let mut v = ReliefValve {
            diameter: 0.0025,
            opening_fraction: 1.0,
            discharge: 0.67,
            damping: 1200.0,
            spring: 10_000.0,
            max_opening: 0.0015,
            mass: 0.01,
            preload: 0.0,
            jet_angle: std::f64::consts::FRAC_PI_2,
        };
        v.preload = cracking_pressure * v.area() / v.spring;
        v
    }

    /// Pressure actuation area A_c = π d²/4, m².
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.diameter * self.diameter / 4.0
    }

    pub fn cracking_pressure(&self) -> f64 {
        self.spring * self.preload / self.area()
    }

    /// (sin φ, cos φ) of the jet angle: exactly (1, 0) at the paper's φ = π/2, where
    /// the right-hand side would otherwise spend three of its transcendental calls per
    /// evaluation on a flow force of 1e-17 of the spring's.
    #[inline]
    fn jet(&self) -> (f64, f64) {
        if self.jet_angle == std::f64::consts::FRAC_PI_2 {
            (1.0, 0.0)
        } else {
            self.jet_angle.sin_cos()
        }
    }

    /// The metering edge's flow gain c_d·π·d·f·sin φ, m.
    #[inline]
    fn edge(&self) -> f64 {
        self.discharge * std::f64::consts::PI * self.diameter * self.opening_fraction * self.jet().0
    }

    /// Flow-force rate k_f at pressure difference `dp`, N/m (0 at φ = π/2).
    #[inline]
    pub fn flow_force_rate(&self, dp: f64) -> f64 {
        2.0 * self.edge() * self.jet().1 * dp.max(0.0)
    }

    /// Flow (m³/s) at opening `x` (m) and pressure difference `dp` (Pa), Eq. 5.
    #[inline]
    pub fn flow(&self, x: f64, dp: f64, density: f64) -> f64 {
        self.edge()
            * x.clamp(0.0, self.max_opening)
            * (2.0 / density).sqrt()
            * signed_sqrt(dp, DP_EPS)
    }

    /// Spool acceleration (Eq. 6, with the flow force) at pressure `p`, opening `x`,
    /// velocity `v`.
    #[inline]
    pub fn acceleration(&self, p: f64, x: f64, v: f64) -> f64 {
        let force = p * self.area()
            - self.damping * v
            - self.spring * (self.preload + x)
            - self.flow_force_rate(p) * x.max(0.0);
        force / self.mass
    }

    /// Static opening at pressure `p`: where spring, flow force and pressure balance,
    /// within the stops.
    pub fn static_opening(&self, p: f64) -> f64 {
        let stiffness = self.spring + self.flow_force_rate(p);
        ((p * self.area() - self.spring * self.preload) / stiffness).clamp(0.0, self.max_opening)
    }

    /// The pressure at which the valve passes `q` in steady state: Newton's method on the
    /// static characteristic (which rises monotonically with pressure), kept inside a
    /// bracket that bisection shrinks whenever a Newton step would leave it.
    pub fn static_pressure(&self, q: f64, density: f64) -> f64 {
        let crack = self.cracking_pressure();
        if q <= 0.0 {
            return crack;
        }
        let excess = |p: f64| self.flow(self.static_opening(p), p, density) - q;
        let (mut lo, mut hi) = (crack, crack + 1e6);
        while excess(hi) < 0.0 && hi < 1e11 {
            hi = crack + 2.0 * (hi - crack);
        }
        let mut p = 0.5 * (lo + hi);
        for _ in 0..100 {
            let f = excess(p);
            if f < 0.0 {
                lo = p;
            } else {
                hi = p;
            }
            if hi - lo <= 1e-12 * hi {
                break;
            }
            let dp = 1e-7 * p.max(1.0);
            let slope = (excess(p + dp) - f) / dp;
            let newton = p - f / slope;
            p = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (newton - p).abs() <= 1e-12 * p && f.abs() <= 1e-12 * q {
                break;
            }
        }
        p
    }
}

/// A unit's check valve into the system (Eq. 7): `q = k_v·x·√Δp` for Δp > 0, with the
/// opening x ∈ [0, 1] following a second-order lag (ω_n, ξ) to its static opening.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckValve {
    /// Flow coefficient k_v, m³/(s·√Pa) (paper: 7.5e-7).
    pub flow_coefficient: f64,
    /// Cracking pressure, Pa (paper: 0.2 MPa).
    pub cracking_pressure: f64,
    /// Pressure above cracking at which the valve is fully open, Pa. Not given; 0.05 MPa.
    /// The paper's Eq. 7 is the limit of a zero range (fully open once cracked), which no
    /// dynamic valve can follow at low flow: fully open, 2 L/min through k_v drops only
    /// 2 kPa, far below cracking, so the valve would slam between shut and open. With
    /// 0.05 MPa and the default 2 cm³ outlet volume the drop is max(p_c + x·range,
    /// (q/k_v)²), within 0.05 MPa of Eq. 7 at every flow. (dhp 0.1 used 0.5 MPa with 10
    /// cm³: drops of 0.22–0.45 MPa, valve losses 2.4 kJ instead of 1.6 kJ on the paper's
    /// cycle at 10 MPa, about 0.5 points of system efficiency; `dhp.Circuit` still takes
    /// it.)
    pub opening_range: f64,
    /// Natural frequency ω_n, rad/s (paper: 200) and damping ratio ξ (paper: 0.7).
    pub natural_frequency: f64,
    pub damping_ratio: f64,
}

impl Default for CheckValve {
    fn default() -> Self {
        CheckValve {
            flow_coefficient: 7.5e-7,
            cracking_pressure: 0.2e6,
            opening_range: 0.05e6,
            natural_frequency: 200.0,
            damping_ratio: 0.7,
        }
    }
}

impl CheckValve {
    /// Static opening fraction at pressure difference `dp` (inlet − outlet).
    #[inline]
    pub fn static_opening(&self, dp: f64) -> f64 {
        ((dp - self.cracking_pressure) / self.opening_range).clamp(0.0, 1.0)
    }

    /// Forward flow at opening `x`; the valve blocks reverse flow.
    #[inline]
    pub fn flow(&self, x: f64, dp: f64) -> f64 {
        self.flow_coefficient * x.clamp(0.0, 1.0) * signed_sqrt(dp.max(0.0), DP_EPS)
    }
}

/// A unit's normally-open on/off valve to tank (Eq. 8–9). Energising closes it.
#[derive(Debug, Clone, PartialEq)]
pub struct OnOffValve {
    /// Spool diameter d, m (paper: 0.046), opening fraction f (1), max opening x_max, m (0.001).
    pub diameter: f64,
    pub opening_fraction: f64,
    pub max_opening: f64,
    /// Discharge coefficient c_d (paper: 0.67).
    pub discharge: f64,
    /// Natural frequency when energised (closing: the unit becomes active), rad/s (paper: 206.9).
    pub natural_frequency_on: f64,
    /// Natural frequency when de-energised (opening), rad/s (paper: 600).
    pub natural_frequency_off: f64,
    /// Damping ratio of Eq. 9. Not given; 0.7 as for the check valves.
    pub damping_ratio: f64,
    /// Dead time between command and motion when energising, s (paper: 0.03).
    pub delay_on: f64,
    /// Dead time when de-energising, s (paper: 0.067).
    pub delay_off: f64,
}

impl Default for OnOffValve {
    fn default() -> Self {
        OnOffValve {
            diameter: 0.046,
            opening_fraction: 1.0,
            max_opening: 0.001,
            discharge: 0.67,
            natural_frequency_on: 206.9,
            natural_frequency_off: 600.0,
            damping_ratio: 0.7,
            delay_on: 0.03,
            delay_off: 0.067,
        }
    }
}

impl OnOffValve {
    /// Flow to tank (m³/s) at spool position `y` (0 open … 1 closed) and pressure difference `dp`.
    #[inline]
    pub fn flow(&self, y: f64, dp: f64, density: f64) -> f64 {
        let x = self.max_opening * (1.0 - y.clamp(0.0, 1.0));
        self.discharge
            * std::f64::consts::PI
            * self.diameter
            * self.opening_fraction
            * x
            * (2.0 / density).sqrt()
            * signed_sqrt(dp, DP_EPS)
    }

    /// ∂[`Self::flow`]/∂dp at spool position `y` (positive).
    #[inline]
    pub fn flow_slope(&self, y: f64, dp: f64, density: f64) -> f64 {
        let gain = self.flow(y, 1.0, density) / signed_sqrt(1.0, DP_EPS);
        gain * signed_sqrt_slope(dp, DP_EPS)
    }
}

/// d[`signed_sqrt`]/dx = (x²/2 + ε²)/(x² + ε²)^(5/4).
#[inline]
pub fn signed_sqrt_slope(x: f64, eps: f64) -> f64 {
    let r = x * x + eps * eps;
    (0.5 * x * x + eps * eps) / (r * r.sqrt().sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slopes_are_the_laws_derivatives() {
        let valve = OnOffValve::default();
        for x in [-3e5_f64, -2e3, -10.0, 0.0, 300.0, 1e3, 4e4, 2e7] {
            let h = 1e-6 * f64::max(x.abs(), 1e3);
            let numeric = (signed_sqrt(x + h, DP_EPS) - signed_sqrt(x - h, DP_EPS)) / (2.0 * h);
            let exact = signed_sqrt_slope(x, DP_EPS);
            assert!(
                (exact - numeric).abs() <= 1e-7 * exact.abs(),
                "{x}: {exact} vs {numeric}"
            );
            for y in [0.0, 0.4] {
                let numeric =
                    (valve.flow(y, x + h, 870.0) - valve.flow(y, x - h, 870.0)) / (2.0 * h);
                let exact = valve.flow_slope(y, x, 870.0);
                assert!((exact - numeric).abs() <= 1e-7 * exact.abs(), "{x}, {y}");
            }
        }
    }

    #[test]
    fn signed_sqrt_is_the_square_root_away_from_zero() {
        for &x in &[2e4, 1e5, 1e7] {
            assert!((signed_sqrt(x, DP_EPS) - x.sqrt()).abs() < 1e-3 * x.sqrt());
            assert!((signed_sqrt(-x, DP_EPS) + x.sqrt()).abs() < 1e-3 * x.sqrt());
        }
        assert_eq!(signed_sqrt(0.0, DP_EPS), 0.0);
    }

    /// Against Hopsan's `HydraulicPressureReliefValveG` with the paper's parameters, as
    /// reported in issue 13: without flow force (φ = π/2) the "10 MPa" load sits at
    /// 10.09 / 11.01 MPa at 2 / 25 L/min; at Hopsan's default jet angle 1.17 rad at
    /// 10.45 / 16.5 MPa, and the "20 MPa" load at 20.6–28 MPa.
    #[test]
    fn relief_flow_force_matches_hopsans_static_pressures() {
        let lpm = 1.0 / 60_000.0;
        let at = |load: f64, phi: f64, q: f64| {
            let mut v = ReliefValve::paper(load);
            v.jet_angle = phi;
            v.static_pressure(q * lpm, 870.0) / 1e6
        };
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (load, phi, q, hopsan) in [
            (10e6, half_pi, 2.0, 10.09),
            (10e6, half_pi, 25.0, 11.01),
            (10e6, 1.17, 2.0, 10.45),
            (10e6, 1.17, 25.0, 16.5),
            (20e6, 1.17, 2.0, 20.6),
            (20e6, 1.17, 25.0, 28.0),
        ] {
            let p = at(load, phi, q);
            assert!(
                (p - hopsan).abs() < 5e-3 * hopsan,
                "{load} Pa, φ {phi}, {q} L/min: {p} MPa"
            );
        }
        // The flow force is a rate on the opening: zero at φ = π/2, 3.8–7.6 k_s at 10–20 MPa.
        let mut v = ReliefValve::paper(10e6);
        assert!(v.flow_force_rate(10e6).abs() < 1e-9);
        v.jet_angle = 1.17;
        let ratio = |p: f64| v.flow_force_rate(p) / v.spring;
        assert!((ratio(10e6) - 3.8).abs() < 0.05 && (ratio(20e6) - 7.6).abs() < 0.1);
    }

    #[test]
    fn relief_static_characteristic() {
        let v = ReliefValve::paper(10e6);
        assert!((v.cracking_pressure() - 10e6).abs() < 1e-6);
        let q = 25.0 / 60_000.0;
        let p = v.static_pressure(q, 870.0);
        // Hand check: opening x = q / (c_d π d √(2p/ρ)), and p = k_s (x0 + x)/A_c.
        let x = q / (0.67 * std::f64::consts::PI * 0.0025 * (2.0 * p / 870.0).sqrt());
        let p_check = v.spring * (v.preload + x) / v.area();
        assert!((p - p_check).abs() < 1e-3 * p, "{p} vs {p_check}");
        assert!(p > 10e6 && p < 12e6);
    }
}
