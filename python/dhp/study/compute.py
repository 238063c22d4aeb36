"""The study's runs and its table: every pump at every load over the cycle, with full
plant dynamics (:func:`dhp.simulate`) or quasi-statically (:func:`dhp.score`)."""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import polars as pl

from dhp import _dhp, catalog
from dhp._dhp import ControlSettings, LoadSensing
from dhp._lib.extrapolation import ExtrapolationWarning
from dhp._lib.settings import control_settings, load_sensing_settings
from dhp.cycles import Cycle, paper
from dhp.drives import Drive
from dhp.plant.score import score
from dhp.plant.simulation import SimulationResult, simulate
from dhp.pump import DigitalPump, VariableDisplacementPump
from dhp.pump.digital import DEFAULT_SPEED_RANGE
from dhp.pump.unit import FixedUnit, VariableUnit
from dhp.study.claims import PAPER, claims
from dhp.study.loads import Load, load_label
from dhp.study.policies import policies
from dhp.study.pumps import DHP, DHP_FIXED, VDP, study_pumps
from dhp.study.sensitivity import sensitivity
from dhp.study.wire import wire_to_oil
from dhp.units import lpm, to_lpm, to_mpa, to_rpm

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["StudyResult", "main_progress", "run"]

Pump = DigitalPump | VariableDisplacementPump


@dataclass
class StudyResult:
    """The study's numbers, figures and the runs behind them.

    The frames are SI, each column named with its unit (``energy_in_j``,
    ``load_pressure_pa``, null on the cycle's own pressures; ``flow_error_rms_m3s``,
    ``speed_rad_s``); :func:`dhp.study.in_display_units` gives kJ, MPa, L/min and rpm.
    ``table``: one row per pump and load. ``claims``: each of the paper's claims as a
    row (paper's value, dhp's, tolerance, verdict, cause). ``sensitivity``: the four
    means (DHP and VDP at each load) under the choices the paper leaves open.
    ``policies``: the DHP's switching policies and optimum. ``wire``: the DHP on each
    variable-speed drive and the VDP on its fixed-speed motor, from the wire
    (:mod:`dhp.study.wire`).
    """

    table: pl.DataFrame
    claims: pl.DataFrame
    sensitivity: pl.DataFrame
    figures: dict[str, Figure]
    runs: dict[tuple[str, Load], SimulationResult | None]
    pumps: dict[str, Pump]
    cycle: Cycle
    load_pressures: tuple[Load, ...]  # (None,): the cycle's own pressures
    quasi_static: bool
    elapsed: float = 0.0
    setup: dict[str, str] = field(default_factory=dict)
    policies: pl.DataFrame = field(default_factory=pl.DataFrame)
    wire: pl.DataFrame = field(default_factory=pl.DataFrame)


def _say(progress: Callable[[str], None] | None, message: str) -> None:
    if progress is not None:
        progress(message)


def _at_level(frame: pl.DataFrame, level: float) -> float:
    """Mean η_g over the samples whose demand is `level`, after 0.5 s settling."""
    demand = frame["demand"].to_numpy()
    t = frame["t"].to_numpy()
    at = np.isclose(demand, level)
    # Skip the first 0.5 s of each stretch at this level.
    start = np.where(at & ~np.r_[False, at[:-1]], t, np.nan)
    last_start = np.fmax.accumulate(np.nan_to_num(start, nan=-np.inf))
    settled = at & (t - last_start >= 0.5)
    return float(frame["eta_g"].to_numpy()[settled].mean()) if settled.any() else float("nan")


def _level_score(pump: Pump, level: float, load: float, control: ControlSettings) -> float:
    """The controller's η_g holding one demand level (quasi-statically)."""
    steady = Cycle(np.array([0.0, 1.0]), np.array([level, level]), name="level")
    return score(pump, steady, load, control=control).mean_eta_g


def _row(
    name: str,
    pump: Pump,
    cycle: Cycle,
    load: Load,
    quasi_static: bool,
    control: ControlSettings,
    load_sensing: LoadSensing | None,
) -> tuple[dict[str, object], SimulationResult | None]:
    positive = cycle.flows[cycle.flows > 0]
    low, high = float(positive.min()), float(positive.max())
    row: dict[str, object] = {
        "pump": name,
        "load": load_label(load),
        "load_pressure_pa": load,
    }
    result = None
    sensing = load_sensing if load is None else None
    # The levels' η_g are the paper's step-cycle figures (Fig. 9 and 11 read at the
    # lowest and highest flow); a cycle with pressures has no such levels.
    levels = load is not None
    low_eta = high_eta = largest_eps = None
    if quasi_static:
        s = score(pump, cycle, load, control=control, load_sensing=sensing)
        if levels:
            assert load is not None
            low_eta = _level_score(pump, low, load, control)
            high_eta = _level_score(pump, high, load, control)
            if isinstance(pump, VariableDisplacementPump):
                p = _dhp.relief_static_pressure(load, high)
                largest_eps = pump.best(high, p).displacement_fraction
    else:
        result = simulate(pump, cycle, load, control=control, load_sensing=sensing)
        s = result.summary
        if levels:
            low_eta, high_eta = _at_level(result.frame, low), _at_level(result.frame, high)
        largest_eps = (
            float(result.frame["displacement_fraction"].max())  # type: ignore[arg-type]
            if isinstance(pump, VariableDisplacementPump)
            else None
        )
    row.update(
        mean_eta_g=s.mean_eta_g,
        mean_eta_system=s.mean_eta_system,
        cycle_efficiency=s.cycle_efficiency,
        pump_efficiency=s.pump_efficiency,
        useful_efficiency=s.useful_efficiency,
        eta_g_low_flow=low_eta,
        eta_g_high_flow=high_eta,
        flow_error_rms_m3s=None if quasi_static else s.flow_error_rms,
        shortfall=s.shortfall,
        max_displacement_fraction=largest_eps,
        commutations=s.commutations,
        energy_in_j=s.energy_in,
        energy_out_j=s.energy_out,
        energy_useful_j=s.energy_useful,
        energy_load_j=s.energy_load,
        energy_metering_j=s.energy_metering,
        energy_relief_j=s.energy_relief,
        unserved_s=s.unserved_time,
        extrapolated_s=s.extrapolated_time,
    )
    reported = {} if load is None else PAPER.get((name, round(to_mpa(load), 6)), {})
    for key in ("mean_eta_g", "eta_g_low_flow", "eta_g_high_flow"):
        ref = reported.get(key)
        row[f"paper_{key}"] = ref
        value = row[key]
        row[f"diff_{key}"] = None if ref is None or value is None else float(value) - ref  # type: ignore[arg-type]
    return row, result


def run(
    load_pressures: Sequence[float] | None = None,
    cycle: Cycle | None = None,
    units: Sequence[FixedUnit] | None = None,
    vdp: VariableUnit | None = None,
    speed_range: tuple[float, float] = DEFAULT_SPEED_RANGE,
    *,
    quasi_static: bool = False,
    with_sensitivity: bool = True,
    with_policies: bool = True,
    with_drives: bool = True,
    drives: Sequence[Drive] | None = None,
    vdp_motor: Drive | None = None,
    control: ControlSettings | None = None,
    load_sensing: LoadSensing | None = None,
    progress: Callable[[str], None] | None = None,
) -> StudyResult:
    """Run the study; see :mod:`dhp.study`. Pressures in Pa, speeds in rad/s.

    A flow-only cycle runs against the relief valve at each of `load_pressures`
    (default 10 and 20 MPa, the paper's); a cycle with pressures runs once, against the
    load-sensing load on its own pressures (see :func:`dhp.simulate`), and takes no
    `load_pressures`.

    Returns a :class:`StudyResult`: the table (one row per pump and load), the paper's
    claims checked, the sensitivity table (skipped with ``with_sensitivity=False``), the
    DHP's switching policies and optimum (:mod:`dhp.study.policies`; skipped with
    ``with_policies=False``), the wire-to-oil comparison (:mod:`dhp.study.wire`: the DHP
    on each of `drives`, default the catalog's IE3 induction motor on a VFD and the PM
    servo, with and without the shaft's dynamics, and the VDP on `vdp_motor`, default
    the 6-pole IE3 motor on the grid; skipped with ``with_drives=False``) and the
    paper's figure set. The same inputs give the same numbers.

    `control` is the controller the table's, the sensitivity's and the wire-to-oil runs
    use (a :class:`dhp.ControlSettings`; default the paper's, ``ControlSettings.paper()``,
    not dhp's default, so the paper's study stays the paper's); the setup names it. The
    policies table compares its own set of controllers. A cycle with
    pressures runs against the load-sensing load of `load_sensing` (a
    :class:`dhp.LoadSensing`; default the core's) in the table, the policies and the
    wire-to-oil runs.
    """
    from dhp import plot

    started = time.perf_counter()
    # The paper's study runs the paper's controller unless told otherwise.
    control = control_settings(
        ControlSettings.paper() if control is None else control, {}, "dhp.study.run"
    )
    load_sensing = load_sensing_settings(load_sensing, {}, "dhp.study.run", names=())
    cycle = cycle or paper()
    units = (
        list(units)
        if units is not None
        else [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    )
    vdp_unit = vdp if vdp is not None else catalog.load("a10vo-28")
    if not units or not all(isinstance(unit, FixedUnit) for unit in units):
        raise _dhp.InputError("units: the digital pump needs one or more fixed units")
    if not isinstance(vdp_unit, VariableUnit):
        raise _dhp.InputError("vdp: the baseline needs a variable-displacement unit")
    loads: tuple[Load, ...]
    if cycle.has_pressures:
        if load_pressures is not None:
            raise _dhp.InputError(
                f"load_pressures: the cycle {cycle.name!r} gives its own pressures; leave "
                "the load pressures out (or give a flow-only cycle)"
            )
        loads = (None,)
    else:
        given = (10e6, 20e6) if load_pressures is None else load_pressures
        reliefs = tuple(float(p) for p in given)
        if not reliefs:
            raise _dhp.InputError("load_pressures: give at least one load pressure")
        loads = reliefs
        for p in reliefs:
            if not (np.isfinite(p) and p > 0):
                raise _dhp.InputError(f"load_pressures: each must be a positive pressure, got {p}")
    relief_loads = tuple(p for p in loads if p is not None)
    fixed_units = [unit for unit in units if isinstance(unit, FixedUnit)]
    pumps = study_pumps(fixed_units, vdp_unit, speed_range, cycle)

    rows: list[dict[str, object]] = []
    runs: dict[tuple[str, Load], SimulationResult | None] = {}
    jobs = [(name, p) for p in loads for name in pumps]
    # Runs relying on maps beyond their data are reported once, by the table's
    # extrapolated_s column and one warning, not by every run.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        for k, (name, load) in enumerate(jobs, 1):
            mode = " (quasi-static)" if quasi_static else ""
            _say(progress, f"[{k}/{len(jobs)}] {name} at {load_label(load)}{mode}")
            row, result = _row(name, pumps[name], cycle, load, quasi_static, control, load_sensing)
            rows.append(row)
            runs[(name, load)] = result
        switching = pl.DataFrame()
        if with_policies:
            _say(progress, "switching policies and the optimum (DHP)")
            dhp_pump = pumps[DHP]
            assert isinstance(dhp_pump, DigitalPump)
            switching = policies(
                dhp_pump, cycle, loads, quasi_static=quasi_static, load_sensing=load_sensing
            )
        wire = pl.DataFrame()
        if with_drives:
            _say(progress, "from the wire: the drives")
            dhp_pump, vdp_pump = pumps[DHP], pumps[VDP]
            assert isinstance(dhp_pump, DigitalPump)
            assert isinstance(vdp_pump, VariableDisplacementPump)
            wire = wire_to_oil(
                dhp_pump,
                vdp_pump,
                cycle,
                loads,
                drives=drives,
                vdp_motor=vdp_motor,
                quasi_static=quasi_static,
                control=control,
                load_sensing=load_sensing,
            )
        if with_sensitivity:
            _say(progress, "sensitivity to the choices the paper leaves open")
            varied = sensitivity(pumps, cycle, loads, quasi_static=quasi_static, control=control)
        else:
            varied = pl.DataFrame()
    table = pl.DataFrame(rows, infer_schema_length=None)
    beyond = table.filter(pl.col("extrapolated_s") > 0)
    if beyond.height:
        warnings.warn(
            f"dhp.study: {beyond.height} of {table.height} runs relied on loss maps beyond "
            "their data (column 'extrapolated_s')",
            ExtrapolationWarning,
            stacklevel=2,
        )
    checked = claims(table, pumps, cycle, relief_loads, varied)

    _say(progress, "figures")
    dhp_pump, fixed, vdp_pump = pumps[DHP], pumps[DHP_FIXED], pumps[VDP]
    assert isinstance(dhp_pump, DigitalPump) and isinstance(fixed, DigitalPump)
    assert isinstance(vdp_pump, VariableDisplacementPump)
    # The pump-level figures need pressures: the loads, or the cycle's median working
    # pressure under load sensing.
    figure_pressures = relief_loads or (_working_pressure(cycle),)
    fig3_pressure = 10e6 if relief_loads else figure_pressures[0]  # the paper's Fig. 3: 10
    figures: dict[str, Figure] = {
        "fig3a_flow_combinations": plot.flow_combinations(fixed, load_pressure=fig3_pressure),
        "fig3b_flow_speed": plot.flow_speed(dhp_pump, demand=lpm(6.0), load_pressure=fig3_pressure),
        "fig7_combination_efficiency": plot.combination_efficiency(dhp_pump, figure_pressures),
        "fig8_vdp_maps": plot.unit_map(vdp_unit),
        "energy": plot.energy_bars(table),
    }
    if switching.height:
        figures["switching_front"] = plot.switching_front(switching)
    if not quasi_static:
        dhp_runs = [r for p in loads if (r := runs[(DHP, p)]) is not None]
        vdp_runs = [r for p in loads if (r := runs[(VDP, p)]) is not None]
        figures["fig9_dhp_flow_efficiency"] = plot.cycle_traces(dhp_runs, ("flow", "eta_g"))
        figures["fig10_dhp_speed"] = plot.cycle_traces(dhp_runs, ("speed",))
        figures["fig11_vdp_flow_efficiency"] = plot.cycle_traces(vdp_runs, ("flow", "eta_g"))
    positive = cycle.flows[cycle.flows > 0]
    setup = {
        "cycle": (
            f"{cycle.name}: {cycle.duration:g} s, {to_lpm(positive.min()):.3g}–"
            f"{to_lpm(positive.max()):.3g} L/min"
        ),
        "loads": ", ".join(
            f"{to_mpa(p):g} MPa (relief valve)"
            if p is not None
            else _sensing_setup(cycle, load_sensing or LoadSensing())
            for p in loads
        ),
        "DHP units": ", ".join(
            f"{u.name} ({u.displacement * 2e6 * np.pi:.3g} cm³/rev)" for u in units
        ),
        "speed range": f"{to_rpm(speed_range[0]):.0f}–{to_rpm(speed_range[1]):.0f} rpm",
        "fixed-speed DHP": f"{to_rpm(fixed.speeds[0]):.0f} rpm" if fixed.speeds else "-",
        "single unit": pumps["Single unit (variable speed)"].units[0].name,  # type: ignore[union-attr]
        "VDP": (
            f"{vdp_unit.name}, {vdp_unit.max_displacement * 2e6 * np.pi:.3g} cm³/rev at "
            f"{to_rpm(vdp_pump.speed):.0f} rpm, τ = {vdp_pump.tau:g} s, "
            f"displacement reference {vdp_pump.reference}"
        ),
        "model": "quasi-static (controller only)" if quasi_static else "full plant dynamics",
        "controller": _controller_setup(control),
    }
    return StudyResult(
        table,
        checked,
        varied,
        figures,
        runs,
        pumps,
        cycle,
        loads,
        quasi_static,
        time.perf_counter() - started,
        setup,
        switching,
        wire,
    )


def _controller_setup(control: ControlSettings) -> str:
    """The controller the study ran, in words."""
    if control == ControlSettings.paper():
        name = "the paper's (ControlSettings.paper())"
    elif control == ControlSettings():
        name = "dhp's default (ControlSettings())"
    else:
        name = "as given"
    return (
        f"{name}: {control.policy!r} with a {100 * control.switch_margin:g} % switching "
        f"margin, every {1e3 * control.control_period:g} ms, commutations "
        f"{control.commutation.replace('_', ' ')}"
    )


def _working_pressure(cycle: Cycle) -> float:
    """The median pressure of a cycle with pressures over its samples with flow."""
    assert cycle.pressures is not None
    working = cycle.pressures[cycle.flows > 0]
    return float(np.median(working if working.size else cycle.pressures))


def _sensing_setup(cycle: Cycle, sensing: LoadSensing) -> str:
    assert cycle.pressures is not None
    lo, hi = float(cycle.pressures.min()), float(cycle.pressures.max())
    safety = f"{to_mpa(sensing.relief_for(hi)):.3g} MPa"
    return (
        f"load sensing on the cycle's pressures ({to_mpa(lo):.3g}–{to_mpa(hi):.3g} MPa, "
        f"median {to_mpa(_working_pressure(cycle)):.3g} MPa while working; margin "
        f"{to_mpa(sensing.margin):g} MPa; safety valve at {safety})"
    )


def main_progress(message: str) -> None:
    """Progress of ``dhp study`` on standard error."""
    print(f"dhp study: {message}", file=sys.stderr, flush=True)
