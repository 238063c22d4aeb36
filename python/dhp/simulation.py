"""Dynamic simulation of a pump in its test circuit over a duty cycle.

:func:`simulate` runs the compiled plant (``dhp-core``'s ``plant`` module): the digital
pump's units with their outlet volumes, check valves and normally-open on/off valves
(with the paper's dead times), or the variable-displacement pump with its swash-plate
lag, feeding a system volume that discharges through the relief valve that sets the
load. A controller in the loop asks the operating-point engine every control period.
Parameters are the paper's; where it gives none, the choices are documented in
``crates/dhp-core/src/plant/components.rs`` and ``circuit.rs`` (β = 1 GPa, relief spool
0.01 kg, unit outlet volumes 10 cm³, check valve fully open 0.5 MPa above cracking).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from dhp import _dhp
from dhp.cycles import Cycle
from dhp.pump import DigitalPump, VariableDisplacementPump

__all__ = ["SimulationResult", "Summary", "simulate"]


@dataclass(frozen=True)
class Summary:
    """Cycle figures of one simulation.

    ``mean_eta_g`` is the paper's metric: the time mean of the instantaneous global
    efficiency ``p·q / (T·ω)`` over the samples with a demand. ``cycle_efficiency`` is
    energy-based: ∫P_out dt / ∫P_in dt (what the pump delivered); ``useful_efficiency``
    counts only the demanded flow, so a pump that must oversupply pays for it.
    ``flow_error_*`` compare delivered and demanded flow (m³/s). Energies in J.
    """

    mean_eta_g: float
    cycle_efficiency: float
    # ∫ p·q_demand dt / ∫P_in dt: oversupply counts as loss
    useful_efficiency: float
    flow_error_rms: float
    flow_error_peak: float
    commutations: int
    energy_in: float
    energy_out: float
    energy_pump_loss: float
    energy_valve_loss: float
    energy_relief: float
    energy_stored_change: float
    energy_balance_error: float  # (in − losses − relief − stored) / in
    steps: int
    rejected_steps: int

    def as_dict(self) -> dict[str, float | int]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class SimulationResult:
    """What :func:`simulate` returns: the sampled signals and their summary."""

    frame: pl.DataFrame
    summary: Summary
    pump: DigitalPump | VariableDisplacementPump
    cycle: Cycle
    load_pressure: float
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def kind(self) -> str:
        return "digital" if isinstance(self.pump, DigitalPump) else "variable"

    def plot(self) -> Figure:
        """Flow and demand, pressure, speed or displacement, η_g against time."""
        from dhp.plot import simulation

        return simulation(self)


def simulate(
    pump: DigitalPump | VariableDisplacementPump,
    cycle: Cycle,
    load_pressure: float,
    *,
    control_period: float = 0.01,
    output_rate: float = 100.0,
    motor_tau: float | None = None,
    switch_margin: float = 0.01,
    rtol: float = 1e-4,
    fixed_step: float | None = None,
    max_step: float = 0.05,
    atol_scale: float = 1.0,
) -> SimulationResult:
    """Simulate `pump` over `cycle` with the relief valve cracking at `load_pressure` (Pa).

    Args:
        control_period: controller period, s (100 Hz by default).
        output_rate: samples per second in ``result.frame``.
        motor_tau: first-order motor lag of the digital pump's drive, s (None: ideal).
        switch_margin: the digital controller changes combination only to save more than
            this share of shaft power (hysteresis against hunting).
        rtol: relative tolerance of the adaptive integrator.
        fixed_step: integrate with this fixed step (s) instead: BDF2, restarted by
            backward Euler at every input change. The step must resolve the check
            valves' opening at a commutation (2e-5 s does for the paper's circuit);
            one that does not stops with a :class:`dhp.SimulationError` naming it.
        max_step: largest integrator step, s.
        atol_scale: multiplies the integrator's absolute tolerances (10 Pa for pressures,
            1 nm for the relief spool's opening, 1e-6 for valve positions, ...). Below
            ``rtol`` ≈ 1e-6 these bound the error, so a tighter run lowers both, e.g.
            ``rtol=1e-8, atol_scale=1e-3``.
    """
    if not isinstance(cycle, Cycle):
        raise _dhp.InputError(f"cycle: expected a dhp.cycles.Cycle, got {type(cycle).__name__}")
    if not (np.isfinite(output_rate) and output_rate > 0):
        raise _dhp.InputError(f"output_rate: must be > 0 samples/s, got {output_rate}")
    raw = _dhp.simulate(
        pump._core,
        *cycle.core_args(),
        float(load_pressure),
        float(control_period),
        1.0 / float(output_rate),
        None if motor_tau is None else float(motor_tau),
        float(switch_margin),
        float(rtol),
        None if fixed_step is None else float(fixed_step),
        float(max_step),
        float(atol_scale),
    )
    trace = raw["trace"]
    digital = isinstance(pump, DigitalPump)
    columns: dict[str, Any] = {
        "t": trace["t"],
        "demand": trace["demand"],
        "flow": trace["flow"],
        "relief_flow": trace["relief_flow"],
        "pressure": trace["pressure"],
        "speed": trace["speed"],
    }
    if digital:
        columns["active"] = pl.Series("active", trace["active"], dtype=pl.UInt32)
    else:
        columns["displacement_fraction"] = trace["displacement_fraction"]
    for name in ("eta_v", "eta_m", "eta_g", "power_in", "power_out"):
        columns[name] = trace[name]
    if digital:
        for i, flows in enumerate(trace["unit_flows"]):
            columns[f"flow_unit_{i}"] = flows
    frame = pl.DataFrame(columns)

    e = raw["energies"]
    demanded = frame["demand"].to_numpy() > 0
    eta = frame["eta_g"].to_numpy()
    error = frame["flow"].to_numpy() - frame["demand"].to_numpy()
    losses = e["pump_loss"] + e["valve_loss"] + e["relief"] + e["stored_change"]
    summary = Summary(
        mean_eta_g=float(eta[demanded].mean()) if demanded.any() else 0.0,
        cycle_efficiency=e["output"] / e["shaft"] if e["shaft"] > 0 else 0.0,
        useful_efficiency=e["demanded"] / e["shaft"] if e["shaft"] > 0 else 0.0,
        flow_error_rms=float(np.sqrt(np.mean(error**2))),
        flow_error_peak=float(np.max(np.abs(error))),
        commutations=int(raw["commutations"]),
        energy_in=e["shaft"],
        energy_out=e["output"],
        energy_pump_loss=e["pump_loss"],
        energy_valve_loss=e["valve_loss"],
        energy_relief=e["relief"],
        energy_stored_change=e["stored_change"],
        energy_balance_error=(e["shaft"] - losses) / e["shaft"] if e["shaft"] > 0 else 0.0,
        steps=int(raw["steps"]),
        rejected_steps=int(raw["rejected_steps"]),
    )
    if abs(summary.energy_balance_error) > 1e-3:
        warnings.warn(
            f"dhp.simulate: the energy balance closes only to {summary.energy_balance_error:.1e} "
            "of the shaft energy; the integration is too coarse here (a fixed_step larger "
            "than the fast valve and outlet-volume time constants?). Use the adaptive "
            "default or a smaller step.",
            RuntimeWarning,
            stacklevel=2,
        )
    options = {
        "control_period": control_period,
        "output_rate": output_rate,
        "motor_tau": motor_tau,
        "switch_margin": switch_margin,
        "rtol": rtol,
        "fixed_step": fixed_step,
        "atol_scale": atol_scale,
    }
    return SimulationResult(frame, summary, pump, cycle, float(load_pressure), options)
