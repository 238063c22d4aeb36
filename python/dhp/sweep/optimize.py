"""The best design within bounds: :func:`optimize` (:class:`OptimizeResult`)."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import polars as pl

from dhp import _dhp
from dhp._lib.settings import reject_unknown, warn_deprecated
from dhp.cycles import Cycle
from dhp.pump.digital import DEFAULT_SPEED_RANGE
from dhp.pump.unit import FixedUnit
from dhp.sweep.designs import Design, family_units, from_cc
from dhp.sweep.run import cycle_list, load_list, run
from dhp.units import M3RAD_PER_CC_REV

__all__ = ["DEFAULT_BOUNDS", "OptimizeResult", "optimize"]


_DEFAULT_BOUNDS_CC = (1.0, 16.0)
#: The sizes :func:`optimize` searches by default: 1 to 16 cm³/rev, in m³/rad.
DEFAULT_BOUNDS = (
    M3RAD_PER_CC_REV * _DEFAULT_BOUNDS_CC[0],
    M3RAD_PER_CC_REV * _DEFAULT_BOUNDS_CC[1],
)


@dataclass(frozen=True)
class OptimizeResult:
    """What :func:`optimize` found.

    Attributes:
        design: the best design's displacements, m³/rad, ascending (as :func:`run`
            takes designs).
        useful_efficiency: its useful efficiency averaged over the loads.
        rows: its score rows, one per cycle and load (the columns of :func:`run`).
        result: scipy's ``OptimizeResult`` of the differential evolution.
    """

    design: Design
    useful_efficiency: float
    rows: pl.DataFrame
    result: Any

    @property
    def design_cc(self) -> tuple[float, ...]:
        """The best design in cm³/rev: deprecated, ``dhp.units.to_cc_per_rev`` of
        :attr:`design` is the same."""
        warnings.warn(
            "OptimizeResult.design_cc is deprecated and will be removed in the next "
            "release; use .design (m³/rad; dhp.units.to_cc_per_rev for cm³/rev)",
            DeprecationWarning,
            stacklevel=2,
        )
        return tuple(x / M3RAD_PER_CC_REV for x in self.design)


def optimize(
    n_units: int,
    cycles: Sequence[Cycle] | Cycle | None = None,
    load_pressures: Sequence[float] = (10e6, 20e6),
    *,
    bounds: tuple[float, float] | None = None,
    max_total: float | None = None,
    family: Sequence[FixedUnit] | FixedUnit | None = None,
    speed_range: tuple[float, float] = DEFAULT_SPEED_RANGE,
    seed: int = 0,
    maxiter: int = 60,
    popsize: int = 15,
    **deprecated: Any,
) -> OptimizeResult:
    """Search continuous displacements for the best mean useful efficiency over the loads,
    with scipy's differential evolution (each generation scored in one core sweep).

    Constraints: every size within `bounds` (m³/rad, low and high; default
    :data:`DEFAULT_BOUNDS`, 1 to 16 cm³/rev), the total within `max_total` (m³/rad, if
    given) and the design must cover the cycle (no time it cannot serve); designs that
    break them are penalised, not scored. Returns an :class:`OptimizeResult`: the best
    design, its score rows and the optimiser's result.

    The keywords ``bounds_cc`` and ``max_total_cc`` (the same in cm³/rev) still work for
    this release, with a :class:`DeprecationWarning`.
    """
    from scipy.optimize import differential_evolution

    if isinstance(n_units, bool) or not isinstance(n_units, int) or not 1 <= n_units <= 8:
        raise _dhp.InputError(f"n_units: 1 to 8, got {n_units!r}")
    # The search runs in cm³/rev (numbers of order one); the old keywords give them as is.
    name, given, scale = "bounds", bounds, M3RAD_PER_CC_REV
    if "bounds_cc" in deprecated:
        warn_deprecated("dhp.sweep.optimize", "bounds_cc", "bounds= (m³/rad)", stacklevel=2)
        if bounds is not None:
            raise _dhp.InputError("bounds, bounds_cc: give one (bounds, in m³/rad)")
        name, given, scale = "bounds_cc", deprecated.pop("bounds_cc"), 1.0
    total_cc = None if max_total is None else float(max_total) / M3RAD_PER_CC_REV
    if "max_total_cc" in deprecated:
        warn_deprecated("dhp.sweep.optimize", "max_total_cc", "max_total= (m³/rad)", stacklevel=2)
        if max_total is not None:
            raise _dhp.InputError("max_total, max_total_cc: give one (max_total, in m³/rad)")
        total_cc = deprecated.pop("max_total_cc")
    reject_unknown(deprecated, "optimize")
    try:
        lo, hi = _DEFAULT_BOUNDS_CC if given is None else (float(b) / scale for b in given)
    except (TypeError, ValueError):
        lo = hi = float("nan")
    if not 0 < lo < hi:
        raise _dhp.InputError(f"{name}: need 0 < low < high, got {given!r}")
    cycles = cycle_list(cycles)
    load_pressures = load_list(load_pressures)
    members = family_units(family)

    def objective(population: np.ndarray) -> np.ndarray:
        pop = np.atleast_2d(population.T)  # (members, n_units), cm³/rev
        designs = [from_cc(np.sort(member)) for member in pop]
        frame = run(designs, cycles, load_pressures, family=members, speed_range=speed_range)
        scores = frame.group_by("design_id", maintain_order=True).agg(
            pl.col("useful_efficiency").mean(), pl.col("covers_cycle").all()
        )
        value = -scores["useful_efficiency"].to_numpy()
        value = np.where(scores["covers_cycle"].to_numpy(), value, 1.0)
        if total_cc is not None:
            value = np.where(pop.sum(axis=1) <= total_cc, value, 1.0)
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
    best = from_cc(np.sort(result.x))
    rows = run([best], cycles, load_pressures, family=members, speed_range=speed_range)
    return OptimizeResult(
        design=best, useful_efficiency=float(-result.fun), rows=rows, result=result
    )
