"""Figures. Each function takes computed objects (units, pumps, results) and, as the
keyword ``ax=``, an Axes to draw on (a sequence of Axes for the figures of several
panels); it returns the matplotlib Figure it drew on. Nothing here computes physics:
it asks the core for values (one batch call per curve) and draws them.

Figures are built with :class:`matplotlib.figure.Figure` (no pyplot state), so they
work headless and show in notebooks.

>>> import dhp
>>> from dhp import plot
>>> pump = dhp.DigitalPump([dhp.catalog.load(n) for n in ("azpw-4", "azpw-8")])
>>> fig = plot.flow_speed(pump, dhp.units.lpm(6.0))
>>> [len(a.lines) >= len(pump.combinations()) for a in fig.axes]
[True]
>>> fig, axes = plot.Figure(figsize=(8, 3)), None
>>> axes = fig.subplots(1, 2)
>>> plot.combination_efficiency(pump, (10e6, 20e6), ax=axes) is fig
True
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import polars as pl
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from dhp._dhp import InputError
from dhp._lib.display import display_unit, in_display_units
from dhp._lib.settings import warn_deprecated_unit
from dhp.pump import DigitalPump
from dhp.pump.unit import FixedUnit, VariableUnit
from dhp.pump.variable import DEFAULT_SPEED as VDP_SPEED
from dhp.units import (
    M3RAD_PER_CC_REV,
    bar,
    cc_per_rev,
    lpm,
    rpm,
    to_bar,
    to_cc_per_rev,
    to_lpm,
    to_mpa,
    to_rpm,
)

if TYPE_CHECKING:
    from dhp.plant.simulation import SimulationResult

__all__ = [
    "combination_efficiency",
    "cycle_traces",
    "design_map",
    "energy_bars",
    "flow_combinations",
    "flow_speed",
    "pareto_front",
    "simulation",
    "switching_front",
    "unit_map",
]

_LEVELS = np.array([0.3, 0.4, 0.5, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.93, 0.95, 0.97])


def _axes_row(
    n: int, ax: Sequence[Axes] | Axes | None, width: float = 4.6, height: float = 3.8
) -> tuple[Figure, list[Axes]]:
    if ax is None:
        fig = Figure(figsize=(width * n, height), layout="constrained")
        return fig, list(np.atleast_1d(fig.subplots(1, n)))
    listed = [ax] if isinstance(ax, Axes) else list(ax)
    if len(listed) != n or not all(isinstance(a, Axes) for a in listed):
        raise InputError(f"ax: this figure draws on {n} matplotlib Axes, got {ax!r}")
    owner = listed[0].get_figure()
    if not isinstance(owner, Figure):
        raise InputError("ax: the Axes must belong to a matplotlib Figure")
    return owner, listed


def _column(ax: Sequence[Axes] | Axes | None, n: int, height: float) -> tuple[Figure, list[Axes]]:
    """`n` panels stacked over a shared time axis, or the `n` Axes given."""
    if ax is not None:
        return _axes_row(n, ax)
    fig = Figure(figsize=(9.0, height), layout="constrained")
    return fig, list(np.atleast_1d(fig.subplots(n, 1, sharex=True)))


def _combination_label(combination: Sequence[int]) -> str:
    return "+".join(f"P{i + 1}" for i in combination)


def unit_map(
    unit: FixedUnit | VariableUnit,
    *,
    speed: float | None = None,
    resolution: int = 121,
    ax: Sequence[Axes] | None = None,
) -> Figure:
    """Contours of η_v, η_m and η_g, on three panels (or the three Axes of `ax`).

    A fixed unit is drawn over speed × pressure (its data range); a variable unit over
    pressure × displacement fraction at `speed` (rad/s; default the middle of its data,
    e.g. 1050 rpm for the shipped A10VO). Hatching marks where the map extrapolates.
    """
    fig, axes = _axes_row(3, ax)
    report = unit.report
    if isinstance(unit, FixedUnit):
        s_lo, s_hi = report.speed_data if report else (rpm(500), rpm(3000))
        p_hi = report.pressure_data[1] if report else bar(250)
        s = np.linspace(s_lo, s_hi, resolution)
        p = np.linspace(p_hi / resolution, p_hi, resolution)
        S, P = np.meshgrid(s, p)
        effs = unit.efficiency(S, P)
        extrap = unit.extrapolated(S, P)
        x, y, xlabel, ylabel = to_rpm(S), to_bar(P), "speed [rpm]", "pressure [bar]"
        title = unit.name
    else:
        if speed is None:
            paper = VDP_SPEED  # the paper's VDP speed, the core's default
            lo, hi = report.speed_data if report else (paper, paper)
            speed = paper if lo <= paper <= hi else 0.5 * (lo + hi)
        p_hi = report.pressure_data[1] if report else bar(280)
        p = np.linspace(p_hi / resolution, p_hi, resolution)
        e = np.linspace(0.02, 1.0, resolution)
        P, E = np.meshgrid(p, e)
        effs = unit.efficiency(speed, P, E)
        extrap = unit.extrapolated(speed, P, E)
        x, y, xlabel, ylabel = to_bar(P), E, "pressure [bar]", "displacement fraction ε [-]"
        title = f"{unit.name} at {to_rpm(speed):.0f} rpm"
    for a, values, name in zip(
        axes, effs, ("η_v volumetric", "η_m mechanical", "η_g global"), strict=True
    ):
        filled = a.contourf(x, y, values, levels=np.r_[0.0, _LEVELS, 1.0], cmap="viridis")
        lines = a.contour(x, y, values, levels=_LEVELS, colors="k", linewidths=0.5)
        a.clabel(lines, fmt="%.2f", fontsize=7)
        if extrap.any():
            a.contourf(
                x, y, extrap.astype(float), levels=[0.5, 1.5], colors="none", hatches=["////"]
            )
        a.set(xlabel=xlabel, ylabel=ylabel, title=f"{title}: {name}")
    fig.colorbar(filled, ax=axes, shrink=0.85, label="efficiency [-]")
    return fig


def combination_efficiency(
    units: Sequence[FixedUnit] | DigitalPump,
    load_pressures: Sequence[float] = (10e6, 20e6),
    *,
    speed_range: tuple[float, float] | None = None,
    points: int = 160,
    ax: Sequence[Axes] | Axes | None = None,
) -> Figure:
    """η_g against delivered flow for each unit and each combination, one panel per
    load pressure (Pa; the paper's figure 7). Each curve runs over the speed range;
    vented units' drag is included, as the controller sees it."""
    pump = (
        units
        if isinstance(units, DigitalPump)
        else (DigitalPump(units) if speed_range is None else DigitalPump(units, speed_range))
    )
    lo, hi = speed_range or pump.speed_range
    speeds = np.linspace(lo, hi, points)
    fig, axes = _axes_row(len(load_pressures), ax, width=5.2)
    names = [u.name for u in pump.units]
    for a, p in zip(axes, load_pressures, strict=True):
        for combo in pump.combinations():
            curve = pump.evaluate_many(combo, speeds, p)
            a.plot(
                to_lpm(curve["flow"].to_numpy()),
                curve["eta_g"].to_numpy(),
                lw=1.4,
                label=" + ".join(names[i] for i in combo),
            )
        a.set(
            xlabel="delivered flow [L/min]",
            ylabel="global efficiency η_g [-]",
            title=f"{to_mpa(p):g} MPa, {to_rpm(lo):.0f}–{to_rpm(hi):.0f} rpm",
            ylim=(0, 1),
        )
        a.grid(alpha=0.3)
    axes[-1].legend(fontsize=7, loc="lower right")
    return fig


def flow_combinations(
    pump: DigitalPump,
    *,
    speed: float | None = None,
    load_pressure: float = 10e6,
    ax: Axes | None = None,
) -> Figure:
    """Flow of each combination at one speed (the paper's figure 3a): the discrete flows
    a fixed-speed digital pump can deliver at `load_pressure` (Pa). `speed` defaults to
    the pump's single speed or 1500 rpm."""
    if speed is None:
        speed = pump.speeds[0] if pump.speeds and len(pump.speeds) == 1 else rpm(1500.0)
    fig, (a,) = _axes_row(1, ax, width=6.0)
    flow_of = {c: pump.evaluate(c, speed, load_pressure).flow for c in pump.combinations()}
    combos = sorted(flow_of, key=flow_of.__getitem__)
    flows = [to_lpm(flow_of[c]) for c in combos]
    ideal = [to_lpm(speed * pump.displacement_of(c)) for c in combos]
    labels = [_combination_label(c) for c in combos]
    xs = np.arange(len(combos))
    a.bar(xs, ideal, color="0.85", label="theoretical (ω·D)")
    a.bar(xs, flows, width=0.5, label=f"real at {to_mpa(load_pressure):g} MPa")
    a.set_xticks(xs, labels, rotation=45 if len(xs) > 8 else 0, fontsize=8)
    a.set(ylabel="flow [L/min]", title=f"Flow per combination at {to_rpm(speed):.0f} rpm")
    a.legend(fontsize=8)
    a.grid(axis="y", alpha=0.3)
    return fig


def flow_speed(
    pump: DigitalPump,
    demand: float = lpm(6.0),
    *,
    load_pressure: float = 10e6,
    ax: Axes | None = None,
) -> Figure:
    """Delivered flow against speed for every combination at `load_pressure` (Pa), the
    `demand` line (m³/s), and the feasible points where the lines cross it (the paper's
    figure 3b); the best is starred."""
    fig, (a,) = _axes_row(1, ax, width=6.4, height=4.4)
    lo, hi = pump.speed_range
    speeds = np.linspace(0.5 * lo, 1.05 * hi, 200)
    for combo in pump.combinations():
        curve = pump.evaluate_many(combo, speeds, load_pressure)
        a.plot(speeds, to_lpm(curve["flow"].to_numpy()), lw=1.2, label=_combination_label(combo))
    a.axhline(to_lpm(demand), color="k", ls="--", lw=1, label=f"demand {to_lpm(demand):.3g} L/min")
    a.axvspan(0.5 * lo, lo, color="0.9")
    a.axvspan(hi, 1.05 * hi, color="0.9")
    cands = pump.candidates(demand, load_pressure)
    if cands:
        a.plot(
            [c.speed for c in cands],
            [to_lpm(c.flow) for c in cands],
            "o",
            color="k",
            ms=5,
            label="feasible",
        )
        a.plot(
            [cands[0].speed],
            [to_lpm(cands[0].flow)],
            "*",
            color="red",
            ms=14,
            label=f"best: η_g {cands[0].eta_g:.3f}",
        )
    a.set(
        xlabel="shaft speed [rad/s]",
        ylabel="flow [L/min]",
        title=f"Combinations against speed at {to_mpa(load_pressure):g} MPa",
        xlim=(0.5 * lo, 1.05 * hi),
    )
    a.legend(fontsize=7, ncol=2)
    a.grid(alpha=0.3)
    return fig


def simulation(result: SimulationResult, *, ax: Sequence[Axes] | None = None) -> Figure:
    """A simulation over its cycle (the paper's figures 9–11), on four panels (or the
    four Axes of `ax`): delivered flow against the demand, system pressure, shaft speed
    (digital pump) or displacement setting (variable pump), and the instantaneous
    global efficiency."""
    frame = result.frame
    digital = result.kind == "digital"
    fig, axes = _column(ax, 4, 8.0)
    t = frame["t"].to_numpy()
    axes[0].plot(t, to_lpm(frame["demand"].to_numpy()), "k--", lw=1, label="demand")
    axes[0].plot(t, to_lpm(frame["flow"].to_numpy()), lw=1.2, label="delivered")
    axes[0].set(ylabel="flow [L/min]")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[1].plot(t, to_mpa(frame["pressure"].to_numpy()), lw=1.2)
    axes[1].set(ylabel="pressure [MPa]")
    if digital:
        axes[2].plot(t, frame["speed"].to_numpy(), lw=1.2)
        axes[2].set(ylabel="speed [rad/s]")
    else:
        axes[2].plot(t, frame["displacement_fraction"].to_numpy(), lw=1.2)
        axes[2].set(ylabel="displacement ε [-]")
    eta = frame["eta_g"].to_numpy()
    axes[3].plot(t, np.clip(eta, 0, 1), lw=1.2)
    axes[3].set(ylabel="η_g [-]", xlabel="time [s]", ylim=(0, 1))
    s = result.summary
    axes[0].set_title(
        f"{'Digital' if digital else 'Variable-displacement'} pump at "
        f"{result.load_label}: mean η_g {s.mean_eta_g:.3f}, "
        f"cycle efficiency {s.cycle_efficiency:.3f}"
    )
    for a in axes:
        a.grid(alpha=0.3)
    return fig


def cycle_traces(
    results: Sequence[SimulationResult],
    quantities: Sequence[str] = ("flow", "eta_g"),
    *,
    ax: Sequence[Axes] | Axes | None = None,
) -> Figure:
    """Signals of several simulations over the same cycle (one line per load), one panel
    per quantity (or the Axes of `ax`, one per quantity): ``flow`` (with the demand),
    ``eta_g``, ``speed``, ``pressure`` or ``displacement_fraction``."""
    labels = {
        "flow": "flow [L/min]",
        "eta_g": "η_g [-]",
        "speed": "speed [rad/s]",
        "pressure": "pressure [MPa]",
        "displacement_fraction": "ε [-]",
    }
    columns = results[0].frame.columns if results else list(labels)
    unknown = [q for q in quantities if q not in columns]
    if unknown or not quantities:
        raise InputError(
            f"quantities: columns of the results' frames ({', '.join(labels)}, …), "
            f"got {list(quantities)}"
        )
    fig, axes = _column(ax, len(quantities), 2.6 * len(quantities) + 0.6)
    for a, name in zip(axes, quantities, strict=True):
        if name == "flow" and results:
            f = results[0].frame
            a.plot(f["t"].to_numpy(), to_lpm(f["demand"].to_numpy()), "k--", lw=1, label="demand")
        for r in results:
            f = r.frame
            y = f[name].to_numpy()
            y = to_lpm(y) if name == "flow" else to_mpa(y) if name == "pressure" else y
            if name == "eta_g":
                y = np.clip(y, 0, 1)
            a.plot(f["t"].to_numpy(), y, lw=1.1, label=r.load_label)
        a.set(ylabel=labels.get(name, name))
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="upper right")
    axes[-1].set(xlabel="time [s]")
    return fig


def energy_bars(table: pl.DataFrame, *, ax: Axes | None = None) -> Figure:
    """Energy drawn over the cycle by each pump at each load, in kJ (from a study table,
    SI: its ``energy_in_j`` by its ``load`` column, or ``load_pressure_pa`` where it has
    none)."""
    fig, (a,) = _axes_row(1, ax, width=8.0, height=4.0)
    table = in_display_units(table)
    if "load" not in table.columns:
        table = table.with_columns(load=pl.format("{} MPa", pl.col("load_pressure_mpa")))
    pumps = list(dict.fromkeys(table["pump"].to_list()))
    loads = list(dict.fromkeys(table["load"].to_list()))
    width = 0.8 / max(len(loads), 1)
    for k, load in enumerate(loads):
        sub = {
            r["pump"]: r["energy_in_kj"] for r in table.iter_rows(named=True) if r["load"] == load
        }
        xs = np.arange(len(pumps)) + (k - (len(loads) - 1) / 2) * width
        a.bar(xs, [sub.get(p, 0.0) for p in pumps], width, label=load)
    a.set_xticks(np.arange(len(pumps)), pumps, fontsize=8)
    a.set(ylabel="shaft energy over the cycle [kJ]", title="Energy drawn per pump")
    a.legend(fontsize=8)
    a.grid(axis="y", alpha=0.3)
    return fig


def _shown(frame: pl.DataFrame, column: str) -> tuple[np.ndarray, str]:
    """A sweep column's values and axis label in display units (``flow_resolution_m3s``
    in L/min, labelled ``flow_resolution [L/min]``); other columns as they are."""
    unit = display_unit(column)
    if unit is None:
        return frame[column].to_numpy(), column
    shown, factor, symbol, _ = unit
    return frame[column].to_numpy() / factor, f"{shown.rsplit('_', 1)[0]} [{symbol}]"


def pareto_front(
    frame: pl.DataFrame,
    x: str = "flow_resolution_m3s",
    y: str = "useful_efficiency",
    *,
    front: pl.DataFrame | None = None,
    ax: Axes | None = None,
) -> Figure:
    """A sweep's designs in the (`x`, `y`) plane coloured by number of units, with the
    non-dominated front (`front`, e.g. from :func:`dhp.sweep.pareto`) drawn over them.
    SI columns are drawn in display units (:mod:`dhp.sweep.columns`: L/min, kJ, ...)."""
    fig, (a,) = _axes_row(1, ax, width=7.0, height=4.6)
    n = frame["n_units"].to_numpy()
    (xs, xlabel), (ys, ylabel) = _shown(frame, x), _shown(frame, y)
    points = a.scatter(xs, ys, c=n, s=8, cmap="viridis", alpha=0.6)
    fig.colorbar(points, ax=a, label="units")
    if front is not None and front.height:
        ordered = front.sort(x)
        a.plot(
            _shown(ordered, x)[0], _shown(ordered, y)[0], "r.-", lw=1.5, ms=8, label="Pareto front"
        )
        a.legend(fontsize=8)
    a.set(xlabel=xlabel, ylabel=ylabel, title="Design sweep")
    a.grid(alpha=0.3)
    return fig


#: The paper's design (4, 5.5 and 8 cm³/rev), m³/rad: what :func:`design_map` marks.
PAPER_DESIGN = (cc_per_rev(4.0), cc_per_rev(5.5), cc_per_rev(8.0))


def design_map(
    frame: pl.DataFrame,
    value: str = "useful_efficiency",
    *,
    mark: Sequence[float] | None = PAPER_DESIGN,
    ax: Axes | None = None,
) -> Figure:
    """Heat map of `value` over the design space of two- or three-unit designs: the two
    smallest sizes on the axes in cm³/rev (for three units, the best over the largest
    size), with the design `mark` (m³/rad, default the paper's) drawn on it.

    A `mark` in cm³/rev (as before 0.3: any size above 1e-3 m³/rad, i.e. 6 283 cm³/rev)
    still works for this release, with a :class:`DeprecationWarning`."""
    fig, (a,) = _axes_row(1, ax, width=6.4, height=5.0)
    sizes = pl.col("displacements_m3_rad").list.eval((pl.element() / M3RAD_PER_CC_REV).round(6))
    best = (
        frame.filter(pl.col("displacements_m3_rad").list.len().is_in([2, 3]))
        .group_by(d1=sizes.list.get(0), d2=sizes.list.get(1))
        .agg(pl.col(value).max())
    )
    if not best.height:
        raise InputError("frame: design_map needs two- or three-unit designs")
    xs = np.unique(best["d1"].to_numpy())
    ys = np.unique(best["d2"].to_numpy())
    grid_values = np.full((len(ys), len(xs)), np.nan)
    grid_values[np.searchsorted(ys, best["d2"].to_numpy()), np.searchsorted(xs, best["d1"])] = best[
        value
    ].to_numpy()
    mesh = a.pcolormesh(xs, ys, grid_values, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=a, label=value)
    if mark is not None:
        if any(m > 1e-3 for m in mark):
            warn_deprecated_unit(
                "plot.design_map",
                "a mark",
                "cm³/rev",
                "the design in m³/rad (dhp.units.cc_per_rev)",
                stacklevel=2,
            )
            mark = [cc_per_rev(m) for m in mark]
        cc = [round(to_cc_per_rev(m), 6) for m in mark]
        name = "paper design" if tuple(mark) == PAPER_DESIGN else "design"
        a.plot([cc[0]], [cc[1]], "r*", ms=16, label=f"{name} " + "/".join(f"{m:g}" for m in cc))
        a.legend(fontsize=8)
    a.set(
        xlabel="smallest unit [cm³/rev]",
        ylabel="second unit [cm³/rev]",
        title=f"{value} over the design space",
    )
    return fig


def switching_front(table: pl.DataFrame, *, ax: Sequence[Axes] | Axes | None = None) -> Figure:
    """Shaft energy against commutations of the digital pump's switching policies (a
    study's ``policies`` table, SI: ``energy_in_j``, drawn in kJ), one panel per load (or
    the Axes of `ax`, one per load): the optimum's front over its penalties as a line,
    each policy a point, quasi-static filled and in the plant open."""
    table = in_display_units(table)
    loads = list(dict.fromkeys(table["load"].to_list()))
    fig, axes = _axes_row(max(len(loads), 1), ax, width=5.2, height=4.0)
    markers = {"online": "o", "optimal": "s"}
    for a, load in zip(axes, loads, strict=False):
        rows = table.filter(pl.col("load") == load)
        front = rows.filter(pl.col("kind") == "optimal").sort("commutations")
        a.plot(
            front["commutations"].to_numpy(),
            front["energy_in_kj"].to_numpy(),
            "-",
            color="0.5",
            lw=1,
            label="optimum (quasi-static)",
        )
        for k, r in enumerate(rows.filter(pl.col("kind") == "online").iter_rows(named=True)):
            colour = f"C{k}"
            a.plot(r["commutations"], r["energy_in_kj"], "o", color=colour, label=r["policy"])
            if r["plant_energy_in_kj"] is not None:
                a.plot(
                    r["plant_commutations"], r["plant_energy_in_kj"], "o", mfc="none", color=colour
                )
        plans = rows.filter(
            (pl.col("kind") == "optimal") & pl.col("plant_energy_in_kj").is_not_null()
        )
        a.plot(
            plans["plant_commutations"].to_numpy(),
            plans["plant_energy_in_kj"].to_numpy(),
            markers["optimal"],
            mfc="none",
            color="0.3",
            label="optimal plans in the plant",
        )
        a.set(
            xlabel="commutations over the cycle",
            ylabel="shaft energy [kJ]",
            title=f"{load}: filled quasi-static, open plant",
        )
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    return fig
