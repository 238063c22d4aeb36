"""The best design within bounds: :func:`optimize` (:class:`OptimizeResult`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import polars as pl

from dhp import _dhp
from dhp.cycles import Cycle
from dhp.pump.digital import DEFAULT_SPEED_RANGE
from dhp.pump.unit import FixedUnit
from dhp.sweep.designs import Design, family_units, from_cc
from dhp.sweep.run import cycle_list, load_list, run

__all__ = ["OptimizeResult", "optimize"]


@dataclass(frozen=True)
class OptimizeResult:
    """What :func:`optimize` found.

    Attributes:
        design_cc: the best design's displacements, cm³/rev, ascending.
        useful_efficiency: its useful efficiency averaged over the loads.
        rows: its score rows, one per cycle and load (the columns of :func:`run`).
        result: scipy's ``OptimizeResult`` of the differential evolution.
    """

    design_cc: tuple[float, ...]
    useful_efficiency: float
    rows: pl.DataFrame
    result: Any

    @property
    def design(self) -> Design:
        """The best design's displacements, m³/rad (as :func:`run` takes designs)."""
        return from_cc(self.design_cc)


def optimize(
    n_units: int,
    cycles: Sequence[Cycle] | Cycle | None = None,
    load_pressures: Sequence[float] = (10e6, 20e6),
    *,
    bounds_cc: tuple[float, float] = (1.0, 16.0),
    max_total_cc: float | None = None,
    family: Sequence[FixedUnit] | FixedUnit | None = None,
    speed_range: tuple[float, float] = DEFAULT_SPEED_RANGE,
    seed: int = 0,
    maxiter: int = 60,
    popsize: int = 15,
) -> OptimizeResult:
    """Search continuous displacements for the best mean useful efficiency over the loads,
    with scipy's differential evolution (each generation scored in one core sweep).

    Constraints: every size within `bounds_cc`, the total within `max_total_cc` (if given)
    and the design must cover the cycle (no time it cannot serve); designs that break
    them are penalised, not scored. Returns an :class:`OptimizeResult`: the best design,
    its score rows and the optimiser's result.
    """
    from scipy.optimize import differential_evolution

    if isinstance(n_units, bool) or not isinstance(n_units, int) or not 1 <= n_units <= 8:
        raise _dhp.InputError(f"n_units: 1 to 8, got {n_units!r}")
    try:
        lo, hi = (float(b) for b in bounds_cc)
    except (TypeError, ValueError):
        lo = hi = float("nan")
    if not 0 < lo < hi:
        raise _dhp.InputError(f"bounds_cc: need 0 < low < high, got {bounds_cc!r}")
    cycles = cycle_list(cycles)
    load_pressures = load_list(load_pressures)
    members = family_units(family)

    def objective(population: np.ndarray) -> np.ndarray:
        pop = np.atleast_2d(population.T)  # (members, n_units)
        designs = [from_cc(np.sort(member)) for member in pop]
        frame = run(designs, cycles, load_pressures, family=members, speed_range=speed_range)
        scores = frame.group_by("design_id", maintain_order=True).agg(
            pl.col("useful_efficiency").mean(), pl.col("covers_cycle").all()
        )
        value = -scores["useful_efficiency"].to_numpy()
        value = np.where(scores["covers_cycle"].to_numpy(), value, 1.0)
        if max_total_cc is not None:
            value = np.where(pop.sum(axis=1) <= max_total_cc, value, 1.0)
        return value

    result = differential_evolution(
        objective,
        [(lo, hi)] * n_units,
        seed=seed,
        maxiter=maxiter,
        popsize=popsize,
        vectorized=True,
        polish=False,
        tol=1e-6,
        updating="deferred",
    )
    best = tuple(float(x) for x in np.sort(result.x))
    rows = run([from_cc(best)], cycles, load_pressures, family=members, speed_range=speed_range)
    return OptimizeResult(
        design_cc=best, useful_efficiency=float(-result.fun), rows=rows, result=result
    )
