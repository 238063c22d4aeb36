"""What the readers of pump maps (:mod:`dhp.maps.read`) and drive maps
(:mod:`dhp.drives.read`) share about a file's scattered points: the allowance for a data
sheet's rounding of an efficiency, and rows at the same point merged, or refused where
they disagree.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dhp._lib.table import Table

__all__ = ["DUPLICATE_TOLERANCE", "EFFICIENCY_ALLOWANCE", "dedupe"]

EFFICIENCY_ALLOWANCE = 1e-3  # rounding in data sheets: η up to 1.001 is accepted
DUPLICATE_TOLERANCE = 5e-3  # duplicates differing by more than 0.5 % disagree


def dedupe(
    table: Table,
    coords: Sequence[NDArray[np.float64]],
    present: NDArray[np.bool_],
    values: NDArray[np.float64],
    column: str,
) -> tuple[tuple[list[NDArray[np.float64]], NDArray[np.float64]], int]:
    """Merge rows at the same point; refuse the ones that disagree."""
    rows = np.flatnonzero(present)
    pts = [c[rows] for c in coords]
    vals = values[rows]
    if rows.size == 0:
        return (pts, vals), 0
    keys = np.round(np.stack(pts, axis=1), 9)
    _, first, inverse, counts = np.unique(
        keys, axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    inverse = inverse.reshape(-1)
    merged = int((counts - 1).sum())
    if merged == 0:
        return (pts, vals), 0
    out = np.zeros(len(first))
    np.add.at(out, inverse, vals)
    out /= counts
    scale = np.abs(out[inverse]).max(initial=0.0)
    for k in np.flatnonzero(counts > 1):
        members = np.flatnonzero(inverse == k)
        spread = vals[members].max() - vals[members].min()
        if spread > DUPLICATE_TOLERANCE * max(abs(out[k]), 1e-3 * scale) + 1e-300:
            a, b = rows[members[0]] + 1, rows[members[1]] + 1
            raise table.fail(
                f"rows {a} and {b} give the same point different values",
                row=int(b),
                column=column,
            )
    return ([p[first] for p in pts], out), merged
