"""What a run over a duty cycle comes to: :class:`Summary`, one type for the dynamic
plant (:func:`dhp.simulate`) and the quasi-static scorer (:func:`dhp.score`), so their
answers compare field by field. The figures are computed in the compiled core.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from dhp import _dhp

__all__ = ["SUMMARY_FIGURES", "Summary"]

#: The summary's figures as the core defines them (dhp-core ``summary::FIGURES``):
#: (name, SI unit, meaning, ``"real"`` or ``"count"``), in order. :class:`Summary`'s
#: fields are written from it (``tools/schema.py``); ``time_by_status`` and the
#: integrator counts follow them.
SUMMARY_FIGURES: tuple[tuple[str, str, str, str], ...] = tuple(_dhp.summary_schema())


@dataclass(frozen=True)
class Summary:
    """Cycle figures of one pump at one load. Energies in J, times in s, flows in m³/s.

    ``mean_eta_g`` is the paper's metric: the time mean of the instantaneous global
    efficiency at the pump outlets (each unit's real flow at its own outlet pressure,
    before the check and on/off valves: the paper's §3.1) over the time with a demand;
    ``mean_eta_system`` is the same mean after the valves (p_s·q_s / P_in).
    ``cycle_efficiency`` is energy-based at the system, ∫P_out dt / ∫P_in dt (what the
    pump delivered into the system); ``pump_efficiency`` the same at the pump outlets
    (∫Σp_i·q_i dt / ∫P_in dt); ``useful_efficiency`` counts the
    demand only as far as it was met, ∫p·min(q_delivered, q_demand) dt / ∫P_in dt, so a
    pump that must oversupply or falls short pays for it. ``flow_error_*`` compare
    delivered and demanded flow. ``time_by_status`` is how long the controller spent on
    demands of each status (``feasible``, ``standby``, ``below_minimum``,
    ``above_maximum``, ``unreachable``); ``unserved_time`` is the sum of the last three.
    ``volume_demanded`` is ∫q_demand dt (m³) and ``shortfall`` the share of it the pump
    did not deliver. ``extrapolated_time`` is how long the controller's operating point
    relied on a loss map beyond its data (see :class:`dhp.ExtrapolationWarning`).
    Under a load-sensing load, ``energy_load`` is the work the actuators receive (at the
    cycle's pressure less the margin) and ``energy_metering`` the loss across the
    metering orifice; both are part of the balance (zero against a relief valve, whose
    flow is ``energy_relief``).
    With an electric drive (:mod:`dhp.drives`), ``energy_electrical`` is what it draws,
    ``energy_drive_loss`` what the motor and inverter lose, ``energy_brake`` what a
    non-regenerative drive burns in its brake resistor while the shaft slows down and
    ``energy_kinetic_change`` the shaft's kinetic energy's change (the plant with the
    drive's dynamics); drawn − burnt = shaft + drive loss + kinetic change, and
    ``drive_balance_error`` is how far that closes. ``wire_to_oil_efficiency`` is
    ∫P_out dt / ∫P_electrical dt and ``drive_efficiency`` ∫P_in dt / ∫P_electrical dt;
    without a drive the electrical energy is the shaft energy (an ideal source).
    Quasi-static summaries have no valve losses, no stored energy and no integrator
    counts (``steps`` and ``rejected_steps`` are None).
    """

    # --- figures: written by tools/schema.py from dhp-core summary::FIGURES ---
    mean_eta_g: float
    """the paper's metric: time mean of the global efficiency at the pump outlets while there
    is a demand [1]"""
    mean_eta_system: float
    """the same mean after the check and on/off valves (p_s·q_s / P_in) [1]"""
    cycle_efficiency: float
    """∫P_out dt / ∫P_in dt: delivered into the system per shaft energy [1]"""
    pump_efficiency: float
    """∫Σp_i·q_i dt / ∫P_in dt: the same at the pump outlets [1]"""
    useful_efficiency: float
    """∫p·min(q, q_demand) dt / ∫P_in dt: oversupply and shortfall count as loss [1]"""
    flow_error_rms: float
    """RMS of delivered minus demanded flow [m³/s]"""
    flow_error_peak: float
    """peak of |delivered − demanded| flow [m³/s]"""
    commutations: int
    """decisions that changed the active combination [1]"""
    duration: float
    """length of the run [s]"""
    energy_in: float
    """shaft energy [J]"""
    energy_electrical: float
    """drawn by the drive (the shaft energy from an ideal source) [J]"""
    energy_drive_loss: float
    """lost in the motor and inverter [J]"""
    energy_brake: float
    """burnt in a non-regenerative drive's brake resistor [J]"""
    energy_kinetic_change: float
    """change of the shaft's kinetic energy [J]"""
    wire_to_oil_efficiency: float
    """∫P_out dt / ∫P_electrical dt [1]"""
    drive_efficiency: float
    """∫P_in dt / ∫P_electrical dt [1]"""
    drive_balance_error: float
    """(drawn − burnt − shaft − drive loss − Δ kinetic) / drawn [1]"""
    energy_out: float
    """hydraulic energy delivered into the system (after the valves) [J]"""
    energy_pump_out: float
    """hydraulic energy at the pump outlets (before the valves) [J]"""
    energy_useful: float
    """the demand as far as it was met, ∫p·min(q, q_demand) dt [J]"""
    energy_load: float
    """work the load-sensing load's actuators take, ∫p_L·q_m dt [J]"""
    energy_metering: float
    """lost across the load-sensing metering orifice [J]"""
    energy_pump_loss: float
    """lost inside the pumps (leakage and loss torque) [J]"""
    energy_valve_loss: float
    """lost in the check and on/off valves (none quasi-statically) [J]"""
    energy_relief: float
    """dissipated by the relief (or safety) valve [J]"""
    energy_stored_change: float
    """change of the energy stored in the circuit's volumes [J]"""
    energy_balance_error: float
    """(in − losses − relief − metering − load − stored) / in [1]"""
    unserved_time: float
    """time on demands no combination serves exactly [s]"""
    extrapolated_time: float
    """time the operating point relied on a map beyond its data [s]"""
    volume_demanded: float
    """∫q_demand dt [m³]"""
    shortfall: float
    """share of the demanded volume not delivered [1]"""
    drive_torque_rms: float
    """RMS of the motor's torque over the run (the pump's with an ideal source) [N·m]"""
    drive_torque_thermal: float
    """largest RMS torque over a window of the drive's thermal time constant, the cycle
    repeated (the RMS without a rating) [N·m]"""
    drive_torque_peak: float
    """peak |torque| of the motor [N·m]"""
    drive_peak_to_limit: float
    """peak of |torque| over the drive's limit at the speed (0 without a drive) [1]"""
    speed_outside_time: float
    """time the shaft's speed spent outside the pump's speed range (0 quasi-statically) [s]
    """
    drive_time_above_rated: float
    """time with |torque| above the drive's rated torque (0 without a rating) [s]"""
    # --- end of the figures ---
    time_by_status: dict[str, float] = field(default_factory=dict)
    steps: int | None = None
    rejected_steps: int | None = None

    @classmethod
    def _from_core(
        cls,
        raw: dict[str, Any],
        *,
        steps: int | None = None,
        rejected_steps: int | None = None,
    ) -> Summary:
        fields = {name: raw[name] for name in cls.__dataclass_fields__ if name in raw}
        fields["commutations"] = int(fields["commutations"])
        fields["time_by_status"] = dict(raw["time_by_status"])
        return cls(**fields, steps=steps, rejected_steps=rejected_steps)

    def as_dict(self) -> dict[str, Any]:
        """The fields as a dict (``time_by_status`` a nested dict)."""
        return asdict(self)
