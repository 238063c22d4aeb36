"""Operating points from the core as polars frames: one conversion for every batch
call (``best_many``, ``evaluate_many``, schedules)."""

from __future__ import annotations

import numpy as np
import polars as pl

from dhp import _dhp

__all__ = ["STATUS", "points_frame"]

STATUS = pl.Enum(_dhp.status_names())


_STATUS_VALUES = pl.Series("status", STATUS.categories, dtype=STATUS)
# Codes of the served statuses (feasible, standby) are the first two.
_SERVED = (_dhp.status_names().index("feasible"), _dhp.status_names().index("standby"))
assert _SERVED == (0, 1)


def points_frame(
    columns: dict[str, np.ndarray], variable: bool, commanded: bool = False
) -> pl.DataFrame:
    """The core's point columns as a frame; rows the engine does not serve are null,
    unless they are a controller's commands (`commanded`: every row is a point)."""
    codes = columns.pop("status")
    # Enum from its codes: a gather from the categories (no string work per row).
    # Indexing by the numpy codes gathers directly (Series.gather goes through an
    # expression: 2.5 ms against 1 ms per million rows).
    status = _STATUS_VALUES[codes]
    served = codes <= 1
    data: dict[str, pl.Series] = {"status": status}
    mask = columns.pop("combination")
    if variable:
        columns.pop("speed")
    else:
        columns.pop("displacement_fraction")
        data["combination"] = pl.Series("combination", mask, dtype=pl.UInt32)
        data["n_active"] = pl.Series("n_active", columns.pop("n_active"), dtype=pl.UInt8)
    extrapolated = columns.pop("extrapolated")
    unserved = None if commanded or served.all() else pl.Series(~served)
    for name, values in columns.items():
        column = pl.Series(name, values)
        data[name] = column if unserved is None else column.set(unserved, None)
    # Beyond the maps' data (for unserved rows only where they are commands).
    data["extrapolated"] = pl.Series("extrapolated", extrapolated, dtype=pl.Boolean)
    return pl.DataFrame(data)
