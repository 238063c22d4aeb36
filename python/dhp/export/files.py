"""A controller table as data files: one row per node (CSV or Parquet) and a JSON
sidecar with what the rows do not say (speed range, margin, stated errors, the lookup
rule), read back by :func:`read`.

Columns: ``pressure_index``, ``flow_index``, ``flow_m3s``, ``flow_lpm``,
``pressure_pa``, ``pressure_mpa``, ``combination`` (bit mask), ``units`` (``P1+P3``),
``status``, ``speed_rad_s``, ``speed_rpm``, ``delivered_m3s``, ``power_in_w``,
``alt_combination`` (the switching margin's band, 0: none), ``alt_speed_rad_s`` (null:
none). Rows are ordered by pressure, then flow (node ``j * n_flow + i``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from dhp._dhp import InputError
from dhp.export.lookup import STATUS_NAMES, ControllerTable
from dhp.units import M3S_PER_LPM, PA_PER_MPA, RAD_S_PER_RPM

__all__ = ["SIDECAR", "frame", "metadata", "read"]

#: The sidecar's file name suffix: ``table.csv`` -> ``table.json``.
SIDECAR = ".json"


def _label(mask: int) -> str:
    bits = [f"P{i + 1}" for i in range(32) if mask >> i & 1]
    return "+".join(bits) if bits else "none"


def frame(table: ControllerTable) -> pl.DataFrame:
    """The table as one row per node (see the module docs for the columns)."""
    npr, nq = table.shape
    q = np.tile(table.flow, npr)
    p = np.repeat(table.pressure, nq)
    comb = table.combination.ravel()
    labels = {int(m): _label(int(m)) for m in np.unique(comb)}
    status = pl.Enum(list(STATUS_NAMES))
    return pl.DataFrame(
        {
            "pressure_index": np.repeat(np.arange(npr, dtype=np.int32), nq),
            "flow_index": np.tile(np.arange(nq, dtype=np.int32), npr),
            "flow_m3s": q,
            "flow_lpm": q / M3S_PER_LPM,
            "pressure_pa": p,
            "pressure_mpa": p / PA_PER_MPA,
            "combination": comb,
            "units": [labels[int(m)] for m in comb],
            "status": pl.Series([STATUS_NAMES[s] for s in table.status.ravel()], dtype=status),
            "speed_rad_s": table.speed.ravel(),
            "speed_rpm": table.speed.ravel() / RAD_S_PER_RPM,
            "delivered_m3s": table.delivered.ravel(),
            "power_in_w": table.power_in.ravel(),
            "alt_combination": table.alt_combination.ravel(),
            "alt_speed_rad_s": pl.Series(table.alt_speed.ravel()).fill_nan(None),
        }
    )


def metadata(table: ControllerTable) -> dict[str, Any]:
    """What the rows do not say, as the JSON sidecar holds it."""
    return {
        "format": "dhp controller table 1",
        "units": list(table.unit_names),
        "n_flow": int(table.flow.size),
        "n_pressure": int(table.pressure.size),
        "standby_speed_rad_s": table.standby_speed,
        "speed_range_rad_s": list(table.speed_range),
        "switch_margin": table.switch_margin,
        "flow_resolution_m3s": table.flow_resolution,
        "speed_error_rad_s": table.speed_error,
        "flow_error_m3s": table.flow_error,
        "straddling_cells": table.straddling,
        "status_codes": list(STATUS_NAMES),
        "lookup": "dhp.export.lookup: nearest node's combination (band alternative kept "
        "if current), speed bilinear where the four corners agree, clamped with flags "
        "outside the grid",
    }


def read(path: str | Path) -> ControllerTable:
    """A table written by :func:`dhp.export.table` as CSV or Parquet (its sidecar
    beside it). Raises :class:`dhp.InputError` naming the file for a missing sidecar
    or a table that is not complete."""
    path = Path(path)
    side = path.with_suffix(SIDECAR)
    if not side.is_file():
        raise InputError(f"{path}: its sidecar {side.name} is missing")
    meta = json.loads(side.read_text(encoding="utf-8"))
    if path.suffix == ".parquet":
        rows = pl.read_parquet(path)
    else:
        rows = pl.read_csv(path, schema_overrides={"alt_speed_rad_s": pl.Float64})
    nq, npr = int(meta["n_flow"]), int(meta["n_pressure"])
    if rows.height != nq * npr:
        raise InputError(f"{path}: {rows.height} rows, expected {nq} × {npr} nodes")
    rows = rows.sort("pressure_index", "flow_index")
    shape = (npr, nq)
    codes = {s: k for k, s in enumerate(meta["status_codes"])}

    def grid(name: str, dtype: type) -> np.ndarray:
        return rows[name].to_numpy().astype(dtype).reshape(shape)

    return ControllerTable(
        flow=rows["flow_m3s"].to_numpy()[:nq].copy(),
        pressure=rows["pressure_pa"].to_numpy()[::nq].copy(),
        combination=grid("combination", np.uint32),
        speed=grid("speed_rad_s", np.float64),
        status=np.array([codes[s] for s in rows["status"].cast(pl.String)], np.uint8).reshape(
            shape
        ),
        delivered=grid("delivered_m3s", np.float64),
        power_in=grid("power_in_w", np.float64),
        alt_combination=grid("alt_combination", np.uint32),
        alt_speed=rows["alt_speed_rad_s"].fill_null(np.nan).to_numpy().reshape(shape),
        standby_speed=float(meta["standby_speed_rad_s"]),
        speed_range=(float(meta["speed_range_rad_s"][0]), float(meta["speed_range_rad_s"][1])),
        switch_margin=float(meta["switch_margin"]),
        flow_resolution=float(meta["flow_resolution_m3s"]),
        unit_names=tuple(meta["units"]),
        speed_error=float(meta["speed_error_rad_s"]),
        flow_error=float(meta["flow_error_m3s"]),
        straddling=int(meta["straddling_cells"]),
    ).check()
