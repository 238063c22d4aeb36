"""Gridding scattered loss points through the compiled core.

:func:`axes` chooses the grid (speed × pressure, and displacement fraction for a
variable unit); :func:`fit` fits one loss quantity on it by regularised least squares
(:func:`dhp._dhp.fit_grid`), says which nodes the data support
(:func:`dhp._dhp.coverage`) and measures the fit at the data points with the same
clamped multilinear interpolation the units use (:func:`dhp._dhp.eval_grid`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._dhp import DEFAULT_SMOOTHING, MapError
from dhp._lib.tables import Table

__all__ = ["DEFAULT_SMOOTHING", "Fitted", "axes", "fit"]


@dataclass(frozen=True)
class Fitted:
    """One fitted loss map: node values (C order), the nodes the data support, the
    largest and RMS residual at the data points, and how many nodes were clipped."""

    nodes: NDArray[np.float64]
    covered: NDArray[np.bool_]
    residual_max: float
    residual_rms: float
    clipped: int


def axes(
    table: Table,
    coords: Sequence[NDArray[np.float64]],
    speed_nodes: ArrayLike | None,
    pressure_nodes: ArrayLike | None,
    fraction_nodes: ArrayLike | None,
    variable: bool,
) -> list[NDArray[np.float64]]:
    """The grid axes: given nodes, or evenly spaced over the data (pressure from 0,
    fraction from 0 to 1)."""
    speed, pressure = coords[0], coords[1]
    distinct_speeds = np.unique(np.round(speed, 9)).size
    distinct_pressures = np.unique(np.round(pressure, 3)).size
    if distinct_speeds < 2:
        raise table.fail(
            "too few points to span a grid: all rows have one speed; a map needs at least two",
        )
    if distinct_pressures < 2:
        raise table.fail(
            "too few points to span a grid: all rows have one pressure; a map needs at least two",
        )

    def given(nodes: ArrayLike | None, label: str) -> NDArray[np.float64] | None:
        if nodes is None:
            return None
        arr = np.asarray(nodes, dtype=np.float64).ravel()
        if arr.size < 2 or not np.all(np.isfinite(arr)) or np.any(np.diff(arr) <= 0):
            raise table.fail(f"{label} must be at least two finite, strictly increasing values")
        return arr

    s = given(speed_nodes, "speed_nodes")
    if s is None:
        n = int(np.clip(distinct_speeds, 5, 33))
        s = np.linspace(speed.min(), speed.max(), n)
    p = given(pressure_nodes, "pressure_nodes")
    if p is None:
        p = np.linspace(0.0, pressure.max(), 26)
    out = [s, p]
    if variable:
        f = given(fraction_nodes, "fraction_nodes")
        if f is None:
            distinct = np.unique(np.round(coords[2], 9)).size
            if distinct < 2:
                raise table.fail(
                    "too few points to span a grid: all rows have one displacement fraction"
                )
            f = np.linspace(0.0, 1.0, 21)
        out.append(f)
    return out


def fit(
    table: Table,
    what: str,
    grid: list[NDArray[np.float64]],
    points: tuple[list[NDArray[np.float64]], NDArray[np.float64]],
    smoothing: float,
    zero_at_no_pressure: bool,
) -> Fitted:
    """Fit the loss `what` ("flow" or "torque") at `points` (coordinates, values) on
    `grid`; with `zero_at_no_pressure`, also hold it to zero at Δp = 0 (laminar
    leakage vanishes with the pressure difference)."""
    coords, values = points
    size = int(np.prod([len(a) for a in grid]))
    if values.size == 0:
        # No data for this quantity: an honest zero-loss map, flagged as extrapolated.
        return Fitted(np.zeros(size), np.zeros(size, bool), 0.0, 0.0, 0)
    fit_coords = [np.ascontiguousarray(c) for c in coords]
    fit_values = np.ascontiguousarray(values)
    if zero_at_no_pressure:
        # q_loss(ω, Δp = 0) = 0 at every speed (and fraction) node.
        mesh = np.meshgrid(*[grid[0], np.zeros(1), *grid[2:]], indexing="ij")
        fit_coords = [np.concatenate([c, m.ravel()]) for c, m in zip(fit_coords, mesh, strict=True)]
        fit_values = np.concatenate([fit_values, np.zeros(mesh[0].size)])
    node_lists = [[float(v) for v in a] for a in grid]
    data_coords = [np.ascontiguousarray(c) for c in coords]
    try:
        nodes = _dhp.fit_grid(node_lists, fit_coords, fit_values, smoothing)
    except MapError as exc:
        raise table.fail(f"{what} data: {exc}") from exc
    covered = _dhp.coverage(node_lists, data_coords)
    scale = float(np.abs(values).max(initial=0.0))
    # Round-off around the zero-leakage constraint is not worth a note.
    nodes = np.where(np.abs(nodes) <= 1e-6 * scale, np.abs(nodes), nodes)
    negative = nodes < 0
    clipped = int(negative.sum())
    deepest = float(-nodes[negative].min(initial=0.0))  # before clipping, or it is 0
    nodes = np.where(negative, 0.0, nodes)
    if clipped and deepest > 0.05 * scale:
        raise table.fail(
            f"the fitted {what} loss goes well below zero; the data cannot be a physical pump"
        )
    # Residuals of the fitted map at the data points, through the units' interpolation.
    fitted = _dhp.eval_grid(node_lists, np.ascontiguousarray(nodes), data_coords)
    residual = np.abs(fitted - values)
    largest = float(residual.max())
    # RMS scaled by the largest residual: no overflow in the squares of huge values.
    rms = largest * float(np.sqrt(np.mean((residual / largest) ** 2))) if largest > 0 else 0.0
    return Fitted(
        nodes=nodes,
        covered=covered,
        residual_max=largest,
        residual_rms=rms if np.isfinite(largest) else largest,
        clipped=clipped,
    )
