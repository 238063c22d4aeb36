//! What a run over a cycle comes to: energies, efficiencies, time by status,
//! commutations. One type for the quasi-static scorer and the plant, so their answers
//! compare field by field.

use crate::duty::Duty;
use crate::point::Status;

/// Cycle figures of one pump at one load. Energies in J, times in s, flows in m³/s.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Length of the run, s.
    pub duration: f64,
    /// Shaft energy.
    pub energy_in: f64,
    /// Electrical energy the drive draws (the shaft energy with an ideal source).
    pub energy_electrical: f64,
    /// Lost in the drive (motor and inverter); burnt in a non-regenerative drive's brake
    /// resistor while the shaft slows down; the change of the shaft's kinetic energy
    /// (drawn − burnt = shaft + drive loss + kinetic change).
    pub energy_drive_loss: f64,
    pub energy_brake: f64,
    pub energy_kinetic_change: f64,
    /// Hydraulic energy delivered into the system (after the valves): ∫ p·q_delivered dt.
    pub energy_out: f64,
    /// Hydraulic energy at the pump outlets (before the valves): ∫ Σ p_i·q_i dt. Equal
    /// to `energy_out` quasi-statically (no valves).
    pub energy_pump_out: f64,
    /// The demand as far as it was met: ∫ p·min(q_delivered, q_demanded) dt.
    pub energy_useful: f64,
    /// Lost inside the pumps (leakage and loss torque).
    pub energy_pump_loss: f64,
    /// Lost in the valves between the pumps and the system (none quasi-statically).
    pub energy_valve_loss: f64,
    /// Dissipated by the relief valve (the paper's load, or a load-sensing machine's
    /// safety valve).
    pub energy_relief: f64,
    /// A load-sensing load: the work its actuators take, ∫ p_L·q_m dt, and the metering
    /// loss on the way, ∫ (p_s − p_L)·q_m dt (both 0 for a relief-valve load).
    pub energy_load: f64,
    pub energy_metering: f64,
    /// Change of the energy stored in the circuit's volumes (none quasi-statically).
    pub energy_stored_change: f64,
    /// The paper's metric: the time mean of the instantaneous global efficiency at the
    /// pump outlets over the time with a demand.
    pub mean_eta_g: f64,
    /// The same mean of the system efficiency p_s·q_s / P_in (after the valves).
    pub mean_eta_system: f64,
    /// Demanded volume ∫q_demand dt, m³, and the part of it not delivered,
    /// ∫max(q_demand − q_delivered, 0) dt.
    pub volume_demanded: f64,
    pub volume_shortfall: f64,
    /// RMS and peak of delivered − demanded flow.
    pub flow_error_rms: f64,
    pub flow_error_peak: f64,
    /// Decisions that changed the active combination.
    pub commutations: usize,
    /// Time the controller spent on demands of each status (index: `Status as usize`).
    pub time_by_status: [f64; Status::ALL.len()],
    /// Time the controller's operating point relied on a map beyond its data.
    pub extrapolated_time: f64,
    /// The drive's duty ([`crate::duty`]): the motor's RMS torque, its largest RMS over
    /// the thermal time constant (the cycle repeated; the RMS without a rating), its
    /// peak, the peak of torque over the limit at the speed, and the time above the
    /// rated torque (0 without a rating). With an ideal source, the pump's torque.
    pub drive_torque_rms: f64,
    pub drive_torque_thermal: f64,
    pub drive_torque_peak: f64,
    pub drive_peak_to_limit: f64,
    pub drive_time_above_rated: f64,
    /// Time the shaft's speed spent outside the pump's speed range (the speed loop's
    /// overshoot or sag in the plant; 0 quasi-statically, where every command is in it).
    pub speed_outside_time: f64,
}

impl Summary {
    /// The summary with the drive's duty figures `duty`.
    pub fn with_duty(mut self, duty: Duty) -> Self {
        self.drive_torque_rms = duty.torque_rms;
        self.drive_torque_thermal = duty.torque_thermal;
        self.drive_torque_peak = duty.torque_peak;
        self.drive_peak_to_limit = duty.peak_to_limit;
        self.drive_time_above_rated = duty.time_above_rated;
        self
    }

    /// ∫P_out / ∫P_in: what the pump delivered into the system per shaft energy.
    pub fn cycle_efficiency(&self) -> f64 {
        ratio(self.energy_out, self.energy_in)
    }
    /// ∫Σp_i·q_i / ∫P_in: the same at the pump outlets (before the valves).
    pub fn pump_efficiency(&self) -> f64 {
        ratio(self.energy_pump_out, self.energy_in)
    }
    /// ∫p·min(q, q_demand) / ∫P_in: oversupply and shortfall count as loss.
    pub fn useful_efficiency(&self) -> f64 {
        ratio(self.energy_useful, self.energy_in)
    }
    /// (in − pump and valve losses − load − stored) / in: zero for a closed balance.
    pub fn energy_balance_error(&self) -> f64 {
        let accounted = self.energy_pump_loss
            + self.energy_valve_loss
            + self.energy_relief
            + self.energy_load
            + self.energy_metering
            + self.energy_stored_change;
        ratio(self.energy_in - accounted, self.energy_in)
    }
    /// ∫P_out / ∫P_electrical: wire-to-oil, what reached the system per electrical
    /// energy (the cycle efficiency with an ideal source).
    pub fn wire_to_oil_efficiency(&self) -> f64 {
        ratio(self.energy_out, self.energy_electrical)
    }
    /// ∫P_in / ∫P_electrical: the drive's efficiency over the cycle.
    pub fn drive_efficiency(&self) -> f64 {
        ratio(self.energy_in, self.energy_electrical)
    }
    /// (drawn − burnt − shaft − drive loss − Δ kinetic) / drawn: zero for a closed balance
    /// of the drive.
    pub fn drive_balance_error(&self) -> f64 {
        let accounted = self.energy_in + self.energy_drive_loss + self.energy_kinetic_change;
        ratio(
            self.energy_electrical - self.energy_brake - accounted,
            self.energy_electrical,
        )
    }
    /// The share of the demanded volume not delivered.
    pub fn shortfall(&self) -> f64 {
        ratio(self.volume_shortfall, self.volume_demanded)
    }
    /// Time spent on demands the pump could not serve exactly.
    pub fn unserved_time(&self) -> f64 {
        self.time_by_status[Status::BelowMinimum as usize]
            + self.time_by_status[Status::AboveMaximum as usize]
            + self.time_by_status[Status::Unreachable as usize]
            + self.time_by_status[Status::TorqueLimited as usize]
    }
}

/// How a summary figure is kept: a real number or a count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Real,
    Count,
}

/// One figure of a [`Summary`] as every layer names it: the binding's dict, the Python
/// type's fields and the docs' table are all derived from [`FIGURES`].
#[derive(Debug, Clone, Copy)]
pub struct Figure {
    pub name: &'static str,
    /// SI unit ("1" for a ratio).
    pub unit: &'static str,
    /// One line of meaning.
    pub meaning: &'static str,
    pub kind: Kind,
    /// Its value in a summary (a count as a whole number).
    pub value: fn(&Summary) -> f64,
}

const fn real(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    value: fn(&Summary) -> f64,
) -> Figure {
    Figure {
        name,
        unit,
        meaning,
        kind: Kind::Real,
        value,
    }
}

/// The figures of a summary, in the order results show them: the one definition of
/// what a summary holds (adding one here adds it to every layer).
pub const FIGURES: &[Figure] = &[
    real("mean_eta_g", "1", "the paper's metric: time mean of the global efficiency at the pump outlets while there is a demand", |s| s.mean_eta_g),
    real("mean_eta_system", "1", "the same mean after the check and on/off valves (p_s·q_s / P_in)", |s| s.mean_eta_system),
    real("cycle_efficiency", "1", "∫P_out dt / ∫P_in dt: delivered into the system per shaft energy", Summary::cycle_efficiency),
    real("pump_efficiency", "1", "∫Σp_i·q_i dt / ∫P_in dt: the same at the pump outlets", Summary::pump_efficiency),
    real("useful_efficiency", "1", "∫p·min(q, q_demand) dt / ∫P_in dt: oversupply and shortfall count as loss", Summary::useful_efficiency),
    real("flow_error_rms", "m³/s", "RMS of delivered minus demanded flow", |s| s.flow_error_rms),
    real("flow_error_peak", "m³/s", "peak of |delivered − demanded| flow", |s| s.flow_error_peak),
    Figure {
        name: "commutations",
        unit: "1",
        meaning: "decisions that changed the active combination",
        kind: Kind::Count,
        value: |s| s.commutations as f64,
    },
    real("duration", "s", "length of the run", |s| s.duration),
    real("energy_in", "J", "shaft energy", |s| s.energy_in),
    real("energy_electrical", "J", "drawn by the drive (the shaft energy from an ideal source)", |s| s.energy_electrical),
    real("energy_drive_loss", "J", "lost in the motor and inverter", |s| s.energy_drive_loss),
    real("energy_brake", "J", "burnt in a non-regenerative drive's brake resistor", |s| s.energy_brake),
    real("energy_kinetic_change", "J", "change of the shaft's kinetic energy", |s| s.energy_kinetic_change),
    real("wire_to_oil_efficiency", "1", "∫P_out dt / ∫P_electrical dt", Summary::wire_to_oil_efficiency),
    real("drive_efficiency", "1", "∫P_in dt / ∫P_electrical dt", Summary::drive_efficiency),
    real("drive_balance_error", "1", "(drawn − burnt − shaft − drive loss − Δ kinetic) / drawn", Summary::drive_balance_error),
    real("energy_out", "J", "hydraulic energy delivered into the system (after the valves)", |s| s.energy_out),
    real("energy_pump_out", "J", "hydraulic energy at the pump outlets (before the valves)", |s| s.energy_pump_out),
    real("energy_useful", "J", "the demand as far as it was met, ∫p·min(q, q_demand) dt", |s| s.energy_useful),
    real("energy_load", "J", "work the load-sensing load's actuators take, ∫p_L·q_m dt", |s| s.energy_load),
    real("energy_metering", "J", "lost across the load-sensing metering orifice", |s| s.energy_metering),
    real("energy_pump_loss", "J", "lost inside the pumps (leakage and loss torque)", |s| s.energy_pump_loss),
    real("energy_valve_loss", "J", "lost in the check and on/off valves (none quasi-statically)", |s| s.energy_valve_loss),
    real("energy_relief", "J", "dissipated by the relief (or safety) valve", |s| s.energy_relief),
    real("energy_stored_change", "J", "change of the energy stored in the circuit's volumes", |s| s.energy_stored_change),
    real("energy_balance_error", "1", "(in − losses − relief − metering − load − stored) / in", Summary::energy_balance_error),
    real("unserved_time", "s", "time on demands no combination serves exactly", Summary::unserved_time),
    real("extrapolated_time", "s", "time the operating point relied on a map beyond its data", |s| s.extrapolated_time),
    real("volume_demanded", "m³", "∫q_demand dt", |s| s.volume_demanded),
    real("shortfall", "1", "share of the demanded volume not delivered", Summary::shortfall),
    real("drive_torque_rms", "N·m", "RMS of the motor's torque over the run (the pump's with an ideal source)", |s| s.drive_torque_rms),
    real("drive_torque_thermal", "N·m", "largest RMS torque over a window of the drive's thermal time constant, the cycle repeated (the RMS without a rating)", |s| s.drive_torque_thermal),
    real("drive_torque_peak", "N·m", "peak |torque| of the motor", |s| s.drive_torque_peak),
    real("drive_peak_to_limit", "1", "peak of |torque| over the drive's limit at the speed (0 without a drive)", |s| s.drive_peak_to_limit),
    real("speed_outside_time", "s", "time the shaft's speed spent outside the pump's speed range (0 quasi-statically)", |s| s.speed_outside_time),
    real("drive_time_above_rated", "s", "time with |torque| above the drive's rated torque (0 without a rating)", |s| s.drive_time_above_rated),
];

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else {
        0.0
    }
}

/// Accumulates a summary from intervals held at one operating point (quasi-static) or
/// from sampled signals (the plant's trace).
#[derive(Debug, Default)]
pub(crate) struct Accumulator {
    pub summary: Summary,
    demanded_time: f64,
    eta_time: f64,
    eta_system_time: f64,
    error_square_time: f64,
    weight: f64,
}

impl Accumulator {
    /// Weighs the efficiencies (pump outlet, system) and the flow error by `dt` at
    /// demand `demand`, delivering `flow`.
    pub fn sample(&mut self, dt: f64, demand: f64, flow: f64, (eta_g, eta_system): (f64, f64)) {
        if demand > 0.0 {
            self.demanded_time += dt;
            self.eta_time += eta_g * dt;
            self.eta_system_time += eta_system * dt;
        }
        let error = flow - demand;
        self.error_square_time += error * error * dt;
        self.weight += dt;
        let s = &mut self.summary;
        s.flow_error_peak = s.flow_error_peak.max(error.abs());
    }

    pub fn finish(mut self) -> Summary {
        let s = &mut self.summary;
        (s.mean_eta_g, s.mean_eta_system) = if self.demanded_time > 0.0 {
            (
                self.eta_time / self.demanded_time,
                self.eta_system_time / self.demanded_time,
            )
        } else {
            (0.0, 0.0)
        };
        s.flow_error_rms = if self.weight > 0.0 {
            (self.error_square_time / self.weight).sqrt()
        } else {
            0.0
        };
        self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_figure_has_one_name_a_unit_a_meaning_and_reads_its_field() {
        let mut names: Vec<_> = FIGURES.iter().map(|f| f.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), FIGURES.len(), "a figure named twice");
        assert!(FIGURES
            .iter()
            .all(|f| !f.unit.is_empty() && !f.meaning.is_empty()));
        let s = Summary {
            energy_in: 2.0,
            energy_out: 1.5,
            commutations: 7,
            volume_demanded: 4.0,
            volume_shortfall: 1.0,
            ..Summary::default()
        };
        let value = |name| (FIGURES.iter().find(|f| f.name == name).unwrap().value)(&s);
        assert_eq!(value("energy_in"), 2.0);
        assert_eq!(value("cycle_efficiency"), 0.75);
        assert_eq!(value("commutations"), 7.0);
        assert_eq!(value("shortfall"), 0.25);
    }
}
