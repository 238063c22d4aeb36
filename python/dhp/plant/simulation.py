"""Dynamic simulation of a pump in its test circuit over a duty cycle.

:func:`simulate` runs the compiled plant (``dhp-core``'s ``plant`` module): the digital
pump's units with their outlet volumes, check valves and normally-open on/off valves
(with the paper's dead times), or the variable-displacement pump with its swash-plate
lag, feeding a system volume that discharges into the load: the relief valve cracking
at one ``load_pressure`` (the paper's), or, for a cycle that gives pressures, a
load-sensing load (the system drains through a metering orifice into the cycle's load
pressure, the margin of :class:`dhp.LoadSensing` below the cycle's pump pressure, with
a safety valve). The controller (``dhp-core``'s ``controller``, the same one :func:`dhp.score`
uses) decides at every control instant ``start + k·period``. Parameters are the
paper's; where it gives none, the choices are documented in
``crates/dhp-core/src/plant/components.rs`` and ``circuit.rs`` (β = 1 GPa, relief spool
0.01 kg, unit outlet volumes 2 cm³, check valve fully open 0.05 MPa above cracking).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import polars as pl

from dhp import _dhp
from dhp._dhp import Circuit, ControlSettings, IntegratorSettings, LoadSensing, SimulationOptions
from dhp._lib.checks import (
    circuit_or_default,
    cycle_core,
    load_pressure_or_none,
    optional_real,
    pump_core,
    real,
)
from dhp._lib.extrapolation import warn_if_extrapolated
from dhp._lib.settings import (
    control_settings,
    integrator_settings,
    load_sensing_settings,
    reject_unknown,
    warn_deprecated,
)
from dhp.cycles import Cycle
from dhp.plant.summary import Summary
from dhp.pump import DigitalPump, VariableDisplacementPump

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: The trace's columns, as the core defines them (dhp-core ``plant::TRACE_COLUMNS``):
#: (name, SI unit, meaning, which pump: ``"both"``, ``"digital"`` or ``"variable"``),
#: in the order :attr:`SimulationResult.frame` shows them; the digital pump's
#: ``flow_unit_{i}`` (m³/s, unit i into the system) follow.
TRACE_COLUMNS: tuple[tuple[str, str, str, str], ...] = tuple(_dhp.trace_schema())

__all__ = [
    "TRACE_COLUMNS",
    "Circuit",
    "ControlSettings",
    "IntegratorSettings",
    "LoadSensing",
    "PlantRunsError",
    "SimulationOptions",
    "SimulationResult",
    "Summary",
    "simulate",
    "simulate_many",
]


@dataclass(frozen=True)
class SimulationResult:
    """What :func:`simulate` returns: the sampled signals and their summary."""

    frame: pl.DataFrame
    summary: Summary
    pump: DigitalPump | VariableDisplacementPump
    cycle: Cycle
    load_pressure: float | None  # None: the load-sensing load on the cycle's pressures
    options: SimulationOptions
    circuit: Circuit | None = None
    load_sensing: LoadSensing | None = None  # None under load sensing: the core's

    @property
    def kind(self) -> str:
        """``"digital"`` or ``"variable"``."""
        return "digital" if isinstance(self.pump, DigitalPump) else "variable"

    @property
    def load_label(self) -> str:
        """The load in a few words, for titles and legends: ``"10 MPa"`` or
        ``"load sensing"``."""
        if self.load_pressure is None:
            return "load sensing"
        return f"{self.load_pressure / 1e6:g} MPa"

    def plot(self) -> Figure:
        """Flow and demand, pressure, speed or displacement, η_g against time."""
        from dhp.plot import simulation

        return simulation(self)


def simulate(
    pump: DigitalPump | VariableDisplacementPump,
    cycle: Cycle,
    load_pressure: float | None = None,
    *,
    load_sensing: LoadSensing | None = None,
    control: ControlSettings | None = None,
    integrator: IntegratorSettings | None = None,
    circuit: Circuit | None = None,
    output_period: float | None = None,
    motor_tau: float | None = None,
    drive_dynamics: bool = True,
    **deprecated: Any,
) -> SimulationResult:
    """Simulate `pump` over `cycle` against its load.

    A flow-only cycle runs against the relief valve cracking at `load_pressure` (Pa), the
    paper's test. A cycle with pressures (:attr:`dhp.cycles.Cycle.has_pressures`) runs
    against a load-sensing load and takes no `load_pressure`: the cycle's pressure is
    the pump pressure the load asks for, the actuators sit the margin of `load_sensing`
    below it, and the system drains into them through a metering orifice sized each
    control instant to pass the demanded flow at that margin; the relief valve stays as
    the safety valve.

    Args:
        load_pressure: the relief valve's cracking pressure, Pa (flow-only cycles).
        control: the controller's settings (:class:`dhp.ControlSettings`: its period,
            the digital controller's switching margin and policy, and how a commutation
            moves the speed; default the core's, the paper's controller at 100 Hz).
        integrator: the integrator's settings (:class:`dhp.IntegratorSettings`: its
            relative tolerance, absolute tolerance scale, largest step, or a fixed step;
            default the core's).
        load_sensing: the load-sensing system (:class:`dhp.LoadSensing`: its margin, the
            metering orifice's pressure drop, and its safety valve's cracking pressure;
            default the core's, 1.5 MPa and 10 % above the cycle's highest pressure),
            for a cycle with pressures only.
        circuit: the test circuit's parameters (:class:`dhp.Circuit`; default: the
            paper's), its relief valve set to crack at `load_pressure` (or at the
            safety valve's pressure under load sensing).
        output_period: sampling period of ``result.frame``, s (default the core's, that
            of a 100 Hz controller).
        motor_tau: first-order motor lag of the digital pump's drive, s (None: ideal).
        drive_dynamics: with a drive on the digital pump (``DigitalPump(..., drive=)``),
            simulate the shaft: J·dω/dt = T_motor − T_pump with the drive's and the
            pump's inertia (:attr:`dhp.drives.Drive.inertia`,
            :attr:`dhp.DigitalPump.inertia`), the drive's PI speed loop at its
            :attr:`~dhp.drives.Drive.speed_bandwidth` limited to its torque limit (with
            anti-windup), the energy of speeding up and slowing down in the balance
            (default True). False keeps the ideal speed source and counts only the
            drive's losses. Without a drive it changes nothing.

    The keywords ``control_period``, ``switch_margin``, ``policy``,
    ``speed_follows_valves`` (now in `control`), ``rtol``, ``atol_scale``,
    ``fixed_step``, ``max_step`` (now in `integrator`), ``margin``, ``relief_pressure``
    (now in `load_sensing`), ``pump_inertia`` (now the pump's ``inertia``) and
    ``speed_bandwidth`` (now the drive's) still work for this release, with a
    :class:`DeprecationWarning`.

    The frame's ``eta_v``, ``eta_m``, ``eta_g`` are the pump-outlet efficiencies (the
    paper's Eq. 1–3, each unit at its own outlet pressure), ``eta_system`` the
    efficiency after the valves; all stay in [0, 1]. ``metering_flow`` is the flow
    through the load-sensing orifice (zero against a relief valve). ``power_electrical``
    is what the drive draws (the shaft power ``power_in`` without a drive).

    With drive dynamics the controller still commands a combination and a speed at each
    control instant; the speed loop then takes tens of milliseconds to reach it (longer
    where the torque limit holds it back), while the on/off valves move after their dead
    times (30 ms on, 67 ms off). The controller does not anticipate the speed loop: it
    reads the measured pressure and the demand each period and re-commands, so a lagging
    speed shows as a transient flow error and is corrected at the next instants.

    Every setting is checked by the core (:class:`dhp.SimulationOptions`); a bad one is
    a :class:`dhp.InputError` naming it.
    """
    pump_core(pump)
    pump = _with_shaft(pump, deprecated)
    core_pump, core_cycle = pump_core(pump), cycle_core(cycle)
    control = control_settings(control, deprecated, "dhp.simulate")
    integrator = integrator_settings(integrator, deprecated, "dhp.simulate")
    sensing = load_sensing_settings(load_sensing, deprecated, "dhp.simulate")
    reject_unknown(deprecated, "simulate")
    options = SimulationOptions(
        control=control,
        integrator=integrator,
        output_period=optional_real(output_period, "output_period"),
        motor_tau=optional_real(motor_tau, "motor_tau"),
        drive_dynamics=bool(drive_dynamics),
    )
    load = load_pressure_or_none(load_pressure)
    raw = _dhp.simulate(core_pump, core_cycle, load, options, circuit_or_default(circuit), sensing)
    return _result(raw, pump, cycle, load, options, circuit, sensing, "dhp.simulate")


def _result(
    raw: dict[str, Any],
    pump: DigitalPump | VariableDisplacementPump,
    cycle: Cycle,
    load: float | None,
    options: SimulationOptions,
    circuit: Circuit | None,
    sensing: LoadSensing | None,
    where: str,
) -> SimulationResult:
    """The compiled plant's output `raw` as a :class:`SimulationResult`, warning where
    the maps extrapolated or the energy balance does not close."""
    trace = raw["trace"]
    kind = "digital" if isinstance(pump, DigitalPump) else "variable"
    columns: dict[str, Any] = {}
    for name, unit, _, pumps in TRACE_COLUMNS:
        if pumps in ("both", kind):
            mask = unit == "mask"
            columns[name] = pl.Series(name, trace[name], dtype=pl.UInt32) if mask else trace[name]
    if kind == "digital":
        for i, flows in enumerate(trace["unit_flows"]):
            columns[f"flow_unit_{i}"] = flows
    frame = pl.DataFrame(columns)
    summary = Summary._from_core(
        raw["summary"], steps=int(raw["steps"]), rejected_steps=int(raw["rejected_steps"])
    )
    warn_if_extrapolated(summary.extrapolated_time, summary.duration, where)
    if abs(summary.energy_balance_error) > 1e-3:
        warnings.warn(
            f"{where}: the energy balance closes only to {summary.energy_balance_error:.1e} "
            "of the shaft energy; the integration is too coarse here (a fixed_step larger "
            "than the fast valve and outlet-volume time constants?). Use the adaptive "
            "default or a smaller step.",
            RuntimeWarning,
            stacklevel=3,
        )
    return SimulationResult(frame, summary, pump, cycle, load, options, circuit, sensing)


class PlantRunsError(_dhp.DhpError):
    """Some runs of :func:`simulate_many` failed: ``errors`` maps each failed run's
    index to its error, ``results`` holds every run's result (None where it failed)."""

    def __init__(
        self, errors: dict[int, Exception], results: list[SimulationResult | None]
    ) -> None:
        first = min(errors)
        super().__init__(
            f"{len(errors)} of {len(results)} runs failed; runs[{first}]: {errors[first]}"
        )
        self.errors = errors
        self.results = results


def simulate_many(
    runs: Sequence[tuple[Any, ...]],
    load_pressure: float | None = None,
    *,
    load_sensing: LoadSensing | None = None,
    control: ControlSettings | None = None,
    integrator: IntegratorSettings | None = None,
    circuit: Circuit | None = None,
    output_period: float | None = None,
    drive_dynamics: bool = True,
) -> list[SimulationResult]:
    """Many plant runs on all cores: each of `runs` is ``(pump, cycle)`` or ``(pump,
    cycle, load_pressure)`` (the run's own relief pressure over `load_pressure`), all
    with the same settings (as :func:`simulate` takes them). The runs are independent,
    so each result is, bit for bit, what :func:`simulate` gives for it alone; they come
    back in the order given. The GIL is released while they run.

    Designs × cycles × drives: build the pumps (``DigitalPump(units, drive=d)`` or
    ``pump.with_drive(d)``) and pass every (pump, cycle) pair.

    Raises :class:`PlantRunsError` if any run fails, after every run has finished: its
    ``results`` keep the runs that succeeded, ``errors`` each failure by run index.
    """
    control = control_settings(control, {}, "dhp.simulate_many")
    integrator = integrator_settings(integrator, {}, "dhp.simulate_many")
    sensing = load_sensing_settings(load_sensing, {}, "dhp.simulate_many")
    options = SimulationOptions(
        control=control,
        integrator=integrator,
        output_period=optional_real(output_period, "output_period"),
        drive_dynamics=bool(drive_dynamics),
    )
    default_load = load_pressure_or_none(load_pressure)
    prepared = []
    for k, run in enumerate(runs):
        if not isinstance(run, tuple) or len(run) not in (2, 3):
            raise _dhp.InputError(
                f"runs[{k}]: expected (pump, cycle) or (pump, cycle, load_pressure), "
                f"got {run!r:.60}"
            )
        pump, cycle = run[0], run[1]
        load = load_pressure_or_none(run[2]) if len(run) == 3 else default_load
        prepared.append((pump, cycle, load, (pump_core(pump), cycle_core(cycle), load)))
    raws = _dhp.simulate_many(
        [core for *_, core in prepared], options, circuit_or_default(circuit), sensing
    )
    results: list[SimulationResult | None] = []
    errors: dict[int, Exception] = {}
    for k, ((pump, cycle, load, _), raw) in enumerate(zip(prepared, raws, strict=True)):
        if isinstance(raw, Exception):
            errors[k] = raw
            results.append(None)
        else:
            results.append(
                _result(raw, pump, cycle, load, options, circuit, sensing, "dhp.simulate_many")
            )
    if errors:
        raise PlantRunsError(errors, results)
    return [r for r in results if r is not None]


def _with_shaft(
    pump: DigitalPump | VariableDisplacementPump, deprecated: dict[str, Any]
) -> DigitalPump | VariableDisplacementPump:
    """`pump` with the deprecated ``pump_inertia`` and ``speed_bandwidth`` keywords
    applied where they now live: the pump's inertia and its drive's speed loop."""
    inertia = deprecated.pop("pump_inertia", None)
    bandwidth = deprecated.pop("speed_bandwidth", None)
    if inertia is not None:
        warn_deprecated("dhp.simulate", "pump_inertia", "DigitalPump(..., inertia=...)", 3)
    if bandwidth is not None:
        new = "a drive's speed_bandwidth (Drive.with_speed_bandwidth)"
        warn_deprecated("dhp.simulate", "speed_bandwidth", new, 3)
    # Checked under their old names, as before, pump or no drive.
    if inertia is not None and not real(inertia, "pump_inertia") >= 0:
        raise _dhp.InputError(f"pump_inertia: must be >= 0 kg·m², got {inertia}")
    if bandwidth is not None and not real(bandwidth, "speed_bandwidth") > 0:
        raise _dhp.InputError(f"speed_bandwidth: must be > 0 rad/s, got {bandwidth}")
    if not isinstance(pump, DigitalPump) or (inertia is None and bandwidth is None):
        return pump
    drive = pump.drive
    if bandwidth is not None and drive is not None:
        drive = drive.with_speed_bandwidth(bandwidth)
    return DigitalPump(
        pump.units,
        pump.speed_range,
        pump.standby_speed,
        pump.speeds,
        pump.vent_pressure,
        drive=drive,
        inertia=pump.inertia if inertia is None else real(inertia, "pump_inertia"),
    )
