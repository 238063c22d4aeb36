"""The non-dominated designs of a sweep's results: :func:`pareto`."""

from __future__ import annotations

import numpy as np
import polars as pl

from dhp import _dhp

__all__ = ["pareto"]


def pareto(frame: pl.DataFrame, objectives: dict[str, str]) -> pl.DataFrame:
    """The non-dominated rows: `objectives` maps column → ``"max"`` or ``"min"``.

    >>> import polars as pl
    >>> frame = pl.DataFrame({"eff": [0.7, 0.8, 0.6], "gap": [1.0, 2.0, 3.0]})
    >>> pareto(frame, {"eff": "max", "gap": "min"})["eff"].to_list()
    [0.7, 0.8]
    """
    if not objectives:
        raise _dhp.InputError("pareto: name at least one objective")
    for column, sense in objectives.items():
        if column not in frame.columns:
            raise _dhp.InputError(f"pareto: no column '{column}'")
        if sense not in ("max", "min"):
            raise _dhp.InputError(f"pareto: objective '{column}' must be 'max' or 'min'")
    values = np.column_stack(
        [frame[c].to_numpy() * (-1.0 if s == "max" else 1.0) for c, s in objectives.items()]
    )  # all minimised
    order = np.lexsort(values.T[::-1])
    keep: list[int] = []
    front = np.empty((0, values.shape[1]))
    for i in order:
        v = values[i]
        dominated = np.any(np.all(front <= v, axis=1) & np.any(front < v, axis=1))
        if not dominated:
            keep.append(int(i))
            front = np.vstack([front, v])
    return frame[sorted(keep)]
