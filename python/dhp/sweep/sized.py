"""Designs scaled to a cycle's flow: :func:`sized` and :func:`flow_percentile`."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dhp import _dhp
from dhp.cycles import Cycle
from dhp.pump import DigitalPump
from dhp.pump.digital import DEFAULT_SPEED_RANGE
from dhp.pump.unit import FixedUnit
from dhp.sweep.designs import Design, checked_design, family_unit, family_units
from dhp.sweep.run import cycle_list, load_list

__all__ = ["flow_percentile", "sized"]


def flow_percentile(cycles: Sequence[Cycle] | Cycle, percentile: float) -> float:
    """The flow (m³/s) a cycle's demand stays at or below for `percentile` % of its time
    (time-weighted: a step held longer counts longer), the largest over `cycles`."""
    p = float(percentile)
    if not (0.0 < p <= 100.0):
        raise _dhp.InputError(f"percentile: in (0, 100], got {percentile!r}")
    result = 0.0
    for cycle in cycle_list(cycles):
        t, q = cycle.times, cycle.flows
        dt = np.diff(t)
        if cycle.interpolation == "step":
            values, held = q[:-1], dt
        else:  # linear: each point holds half of each interval beside it
            values, held = q, np.r_[dt, 0.0] / 2 + np.r_[0.0, dt] / 2
        order = np.argsort(values, kind="stable")
        share = np.cumsum(held[order]) / held.sum()
        k = int(np.searchsorted(share, p / 100.0 - 1e-12))
        result = max(result, float(values[order][min(k, order.size - 1)]))
    return result


def sized(
    designs: Sequence[Design],
    cycles: Sequence[Cycle] | Cycle,
    percentile: float = 100.0,
    *,
    load_pressures: Sequence[float] = (10e6, 20e6),
    family: Sequence[FixedUnit] | FixedUnit | None = None,
    speed_range: tuple[float, float] = DEFAULT_SPEED_RANGE,
) -> list[Design]:
    """`designs` scaled (each unit alike, its ratios kept) so that each design's largest
    flow covers `percentile` % of the cycles' flow (:func:`flow_percentile`) at the
    highest pressure it meets: the highest load pressure for flow-only cycles, the
    highest pressure of a cycle that gives them. The flow is the design's real one
    (leakage at its top speed, the family's maps at the scaled sizes), found in a few
    fixed-point steps to 0.1 %. Put a real machine's cycle on a family of any size."""
    listed = cycle_list(cycles)
    members = family_units(family)
    target = flow_percentile(listed, percentile)
    if target <= 0.0:
        raise _dhp.InputError(
            f"percentile: {percentile} % of the cycles' time has no flow; nothing to size for"
        )
    pressures = [float(c.pressures.max()) for c in listed if c.pressures is not None]
    if any(not c.has_pressures for c in listed):
        pressures += load_list(load_pressures)
    pressure = max(pressures)
    out: list[Design] = []
    for k, design in enumerate(designs):
        d = np.asarray(checked_design(k, design))
        scale = target / (d.sum() * speed_range[1])  # ideal first guess
        for _ in range(8):
            units = [family_unit(members, float(x)) for x in scale * d]
            top = DigitalPump(units, speed_range).flow_range(pressure)[1]
            if top <= 0.0:
                raise _dhp.InputError(
                    f"designs[{k}]: delivers no flow at {pressure / 1e6:g} MPa once scaled"
                )
            if abs(top / target - 1.0) < 1e-3:
                break
            scale *= target / top
        out.append(tuple(float(x) for x in scale * d))
    return out
