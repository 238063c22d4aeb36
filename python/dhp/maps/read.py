"""Reading pump data files and frames into units.

:func:`read` takes a CSV or Parquet file (through :mod:`dhp._lib.tables`, which handles the
file's dialect), :func:`read_frame` a polars DataFrame. Both convert the columns to SI
(:mod:`dhp.maps.columns`), refuse what no pump can do (negative flow, an efficiency
above 1, duplicates that disagree), turn the points into loss quantities
(``q_loss = ω·D − q``, ``T_loss = T − Δp·D``), grid them (:mod:`dhp.maps.fit`) and
return a :class:`dhp.FixedUnit` or :class:`dhp.VariableUnit` carrying a
:class:`dhp.maps.MapReport`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._dhp import MapError
from dhp._lib import tables
from dhp._lib.fileformat import FileFormat, file_format
from dhp._lib.points import DUPLICATE_TOLERANCE, EFFICIENCY_ALLOWANCE, dedupe
from dhp._lib.settings import reject_unknown
from dhp.maps import fit
from dhp.maps.columns import EFFICIENCIES, FLOW_GROUP, SCHEMA, TORQUE_GROUP, UNITS, quantities
from dhp.maps.fit import DEFAULT_SMOOTHING
from dhp.maps.report import MapReport
from dhp.pump.unit import FixedUnit, VariableUnit

__all__ = ["DUPLICATE_TOLERANCE", "EFFICIENCY_ALLOWANCE", "read", "read_frame"]


def read(
    path: str | Path,
    displacement: float | None = None,
    *,
    format: FileFormat | None = None,
    speed_nodes: ArrayLike | None = None,
    pressure_nodes: ArrayLike | None = None,
    fraction_nodes: ArrayLike | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    name: str | None = None,
    **deprecated: Any,
) -> FixedUnit | VariableUnit:
    """Read a manufacturer-style table into a :class:`FixedUnit` or :class:`VariableUnit`.

    Args:
        path: CSV or Parquet file (columns as in :mod:`dhp.maps`).
        displacement: m³/rad (the maximum for a variable unit); needed unless the file
            has a displacement column.
        format: how the file is written (:class:`dhp.FileFormat`: its separator,
            decimal mark, lines above the header, encoding, and its own headers mapped
            to dhp's names, e.g. ``dhp.FileFormat(columns={"Speed [rpm]": "speed_rpm"})``).
            By default each is found from the file.
        speed_nodes: the grid's speed axis, rad/s; by default evenly spaced over the data.
        pressure_nodes: the grid's pressure axis, Pa; by default evenly spaced from 0 to
            the data's highest.
        fraction_nodes: the grid's displacement-fraction axis (–, variable units); by
            default evenly spaced from 0 to 1.
        smoothing: relative curvature weight of the fit (see :func:`dhp._dhp.fit_grid`).
        name: label; defaults to the file stem.

    The returned unit carries a :class:`MapReport` as ``unit.report``. Raises
    :class:`dhp.MapError` naming the file (and line, row and column) for anything it
    cannot read, FileNotFoundError for a missing file.

    The keywords ``columns``, ``skip_rows``, ``separator``, ``decimal`` and ``encoding``
    (now in `format`) still work for this release, with a :class:`DeprecationWarning`.
    """
    path = Path(path)
    fmt = file_format(format, deprecated, "dhp.maps.read", source=str(path), error=MapError)
    reject_unknown(deprecated, "read")
    table = tables.load(path, SCHEMA, fmt)
    return _unit(
        table,
        displacement,
        (speed_nodes, pressure_nodes, fraction_nodes),
        smoothing,
        name or path.stem,
    )


def read_frame(
    frame: pl.DataFrame,
    displacement: float | None = None,
    *,
    source: str = "<frame>",
    columns: Mapping[str, str | None] | None = None,
    speed_nodes: ArrayLike | None = None,
    pressure_nodes: ArrayLike | None = None,
    fraction_nodes: ArrayLike | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    name: str | None = None,
) -> FixedUnit | VariableUnit:
    """Like :func:`read`, from a polars DataFrame already in memory (`source` names it
    in messages)."""
    table = tables.from_frame(frame, source, SCHEMA, columns=columns)
    return _unit(
        table,
        displacement,
        (speed_nodes, pressure_nodes, fraction_nodes),
        smoothing,
        name or Path(source).stem,
    )


@dataclass(frozen=True)
class _Points:
    """The table's points in SI, with the theoretical flow and torque at each."""

    speed: NDArray[np.float64]
    pressure: NDArray[np.float64]
    fraction: NDArray[np.float64] | None
    displacement: float  # m³/rad (the maximum for a variable unit)
    flow: NDArray[np.float64] | None  # delivered, NaN where the row gives none
    torque: NDArray[np.float64] | None  # shaft torque, NaN where the row gives none
    q_th: NDArray[np.float64]
    t_th: NDArray[np.float64]

    @property
    def coords(self) -> list[NDArray[np.float64]]:
        return [self.speed, self.pressure] + ([] if self.fraction is None else [self.fraction])


def _unit(
    table: tables.Table,
    displacement: float | None,
    nodes: tuple[ArrayLike | None, ArrayLike | None, ArrayLike | None],
    smoothing: float,
    label: str,
) -> FixedUnit | VariableUnit:
    if table.height == 0:
        raise table.fail("the table has no rows")
    cols = quantities(table)
    pts = _points(table, cols, displacement)
    variable = pts.fraction is not None
    flow_col = cols.get(next((q for q in FLOW_GROUP if q in cols), ""), "flow")
    torque_col = cols.get(next((q for q in TORQUE_GROUP if q in cols), ""), "torque")
    has_flow = np.zeros(table.height, bool) if pts.flow is None else ~np.isnan(pts.flow)
    has_torque = np.zeros(table.height, bool) if pts.torque is None else ~np.isnan(pts.torque)
    neither = ~(has_flow | has_torque)
    if neither.any():
        i = int(np.flatnonzero(neither)[0])
        raise table.fail("row has neither flow nor torque", row=i + 1)
    if pts.flow is not None:
        _check_physical(
            table, flow_col, pts.flow, pts.q_th, has_flow, "flow", "volumetric efficiency",
            lambda v, th: v / th,
        )  # fmt: skip
    if pts.torque is not None:
        _check_physical(
            table, torque_col, pts.torque, pts.t_th, has_torque, "torque",
            "mechanical efficiency", lambda v, th: th / v,
        )  # fmt: skip

    coords = pts.coords
    flow = pts.flow if pts.flow is not None else pts.q_th
    torque = pts.torque if pts.torque is not None else pts.t_th
    leak_pts, merged_a = dedupe(table, coords, has_flow, pts.q_th - np.nan_to_num(flow), flow_col)
    torque_pts, merged_b = dedupe(
        table, coords, has_torque, np.nan_to_num(torque) - pts.t_th, torque_col
    )

    grid = fit.axes(table, coords, *nodes, variable)
    shape = tuple(len(a) for a in grid)
    leak = fit.fit(table, "flow", grid, leak_pts, smoothing, zero_at_no_pressure=True)
    tloss = fit.fit(table, "torque", grid, torque_pts, smoothing, zero_at_no_pressure=False)
    clipped = leak.clipped + tloss.clipped
    notes: list[str] = []
    if clipped:
        notes.append(f"{clipped} fitted loss nodes fell slightly below zero and were set to 0")

    fraction = pts.fraction
    report = MapReport(
        source=table.source,
        kind="variable" if variable else "fixed",
        displacement=pts.displacement,
        points=table.height,
        flow_points=int(has_flow.sum()),
        torque_points=int(has_torque.sum()),
        speed_data=(float(pts.speed.min()), float(pts.speed.max())),
        pressure_data=(float(pts.pressure.min()), float(pts.pressure.max())),
        fraction_data=None if fraction is None else (float(fraction.min()), float(fraction.max())),
        speed_grid=(float(grid[0][0]), float(grid[0][-1])),
        pressure_grid=(float(grid[1][0]), float(grid[1][-1])),
        fraction_grid=(float(grid[2][0]), float(grid[2][-1])) if variable else None,
        leakage_extrapolated=float(1 - leak.covered.mean()) if leak.covered.size else 1.0,
        torque_extrapolated=float(1 - tloss.covered.mean()) if tloss.covered.size else 1.0,
        flow_residual_max=leak.residual_max,
        flow_residual_rms=leak.residual_rms,
        torque_residual_max=tloss.residual_max,
        torque_residual_rms=tloss.residual_rms,
        merged_duplicates=merged_a + merged_b,
        clipped_nodes=clipped,
        notes=tuple(notes),
    )
    leakage, torque_loss = leak.nodes.reshape(shape), tloss.nodes.reshape(shape)
    covered = {
        "leakage_covered": leak.covered.reshape(shape),
        "torque_covered": tloss.covered.reshape(shape),
    }
    try:
        if variable:
            return VariableUnit(
                pts.displacement,
                grid[0],
                grid[1],
                grid[2],
                leakage,
                torque_loss,
                **covered,
                name=label,
                report=report,
            )
        return FixedUnit(
            pts.displacement,
            grid[0],
            grid[1],
            leakage,
            torque_loss,
            **covered,
            name=label,
            report=report,
        )
    except (MapError, _dhp.InputError) as exc:
        # The core checks magnitudes (losses, displacement) the file gave: name the file.
        raise table.fail(str(exc)) from exc


def _points(table: tables.Table, cols: dict[str, str], displacement: float | None) -> _Points:
    """The table's quantities in SI, checked for sign and range."""

    def column(quantity: str, required: bool) -> NDArray[np.float64] | None:
        if quantity not in cols:
            return None
        return table.numbers(cols[quantity], required=required) * UNITS[cols[quantity]][1]

    speed = column("speed", True)
    pressure = column("pressure", True)
    assert speed is not None and pressure is not None
    fraction = column("fraction", True)
    d_max = _displacement(table, cols, displacement, fraction is not None)
    for quantity, values in (("speed", speed), ("pressure", pressure)):
        negative = values < 0
        if negative.any():
            i = int(np.flatnonzero(negative)[0])
            raise table.fail(f"{quantity} must not be negative", row=i + 1, column=cols[quantity])
    if fraction is not None:
        outside = (fraction < 0) | (fraction > 1)
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            column_name = cols["fraction"]
            given = fraction[i] / UNITS[column_name][1]
            hint = ""
            if column_name == "displacement_fraction" and 1 < fraction.max() <= 100:
                hint = (
                    f"; values up to {fraction.max():g} look like percent: "
                    "name the column displacement_pct"
                )
            unit = " %" if column_name == "displacement_pct" else ""
            span = "[0, 100] %" if unit else "[0, 1]"
            raise table.fail(
                f"displacement fraction must lie in {span}, got {given:g}{unit}{hint}",
                row=i + 1,
                column=column_name,
            )
    d = d_max * (fraction if fraction is not None else np.ones_like(speed))
    q_th = speed * d
    t_th = pressure * d

    flow = None
    flow_q = next((q for q in FLOW_GROUP if q in cols), None)
    if flow_q is not None:
        raw = column(flow_q, False)
        assert raw is not None
        if flow_q == "eta_v":
            _check_efficiency(table, cols["eta_v"], raw)
            flow = raw * q_th
        else:
            flow = raw
    torque = None
    torque_q = next((q for q in TORQUE_GROUP if q in cols), None)
    if torque_q is not None:
        raw = column(torque_q, False)
        assert raw is not None
        if torque_q == "power":
            with np.errstate(divide="ignore", invalid="ignore"):
                torque = np.where(speed > 0, raw / speed, np.nan)
            zero = (speed == 0) & ~np.isnan(raw)
            if zero.any():
                i = int(np.flatnonzero(zero)[0])
                raise table.fail(
                    "power cannot give torque at zero speed", row=i + 1, column=cols["power"]
                )
        elif torque_q == "eta_m":
            _check_efficiency(table, cols["eta_m"], raw)
            with np.errstate(divide="ignore", invalid="ignore"):
                torque = np.where(raw > 0, t_th / raw, np.nan)
            bad = (raw <= 0) & ~np.isnan(raw)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise table.fail(
                    "mechanical efficiency must be > 0", row=i + 1, column=cols["eta_m"]
                )
        else:
            torque = raw
    return _Points(speed, pressure, fraction, d_max, flow, torque, q_th, t_th)


def _check_efficiency(table: tables.Table, column: str, values: NDArray[np.float64]) -> None:
    """An efficiency column (as a fraction) must lie in [0, 1]; a column of fractions
    holding percentages is told to be named ..._pct."""
    what = EFFICIENCIES[UNITS[column][0]]
    percent = column.endswith("_pct")
    scale = 1 / UNITS[column][1]
    present = ~np.isnan(values)
    negative = present & (values < 0)
    if negative.any():
        i = int(np.flatnonzero(negative)[0])
        raise table.fail(
            f"{what} must not be negative, got {values[i] * scale:g}{' %' if percent else ''}",
            row=i + 1,
            column=column,
        )
    above = present & (values > 1 + EFFICIENCY_ALLOWANCE)
    if not above.any():
        return
    i = int(np.flatnonzero(above)[0])
    given = values[i] * scale
    if percent:
        message = f"{what} {given:g} % is above 100 %: physically impossible"
    elif values[present].max() <= 100 + 100 * EFFICIENCY_ALLOWANCE:
        message = (
            f"{what} {given:g} > 1: efficiencies here are fractions (0-1), and values up "
            f"to {values[present].max():g} look like percent; name the column {column}_pct"
        )
    else:
        message = f"{what} {given:g} > 1: physically impossible"
    raise table.fail(message, row=i + 1, column=column)


def _displacement(
    table: tables.Table, cols: dict[str, str], given: float | None, variable: bool
) -> float:
    from_file = None
    if "displacement" in cols:
        col = cols["displacement"]
        values = table.numbers(col, required=True) * UNITS[col][1]
        # The file's displacement is its most common value, so a wrong one is named.
        distinct, counts = np.unique(values, return_counts=True)
        first = distinct[np.argmax(counts)]
        differs = np.abs(values - first) > 1e-9 * abs(first)
        if differs.any():
            i = int(np.flatnonzero(differs)[0])
            hint = (
                ""
                if variable
                else "; for a variable unit, give its setting as displacement_fraction (0-1) "
                "or displacement_pct and its maximum displacement in this column"
            )
            raise table.fail(
                f"displacement changes within the file ({values[i]:.4g} vs "
                f"{first:.4g} m³/rad): one file describes one unit{hint}",
                row=i + 1,
                column=col,
            )
        from_file = float(first)
    if given is not None:
        try:
            value = float(given)
        except (TypeError, ValueError):
            value = float("nan")
        if not (np.isfinite(value) and value > 0):
            raise table.fail(f"displacement argument must be a positive m³/rad, got {given}")
        if from_file is not None and abs(from_file - value) > 5e-3 * value:
            raise table.fail(
                f"file says {from_file:.4g} m³/rad but the argument says {value:.4g} m³/rad",
                column=cols["displacement"],
            )
        return value
    if from_file is None:
        if variable:
            raise table.fail(
                "displacement unknown: the file describes a variable unit (column "
                f"{table.header(cols['fraction'])} gives its setting) but not its maximum "
                "displacement: pass displacement= (m³/rad, e.g. "
                "dhp.units.cc_per_rev(28.0) for 28 cm³/rev), or add a displacement_cc_rev "
                "column holding the maximum on every row"
            )
        raise table.fail(
            "displacement unknown: pass displacement= (m³/rad, e.g. dhp.units.cc_per_rev(4.0) "
            "for 4 cm³/rev), or add a displacement_cc_rev column holding it on every row"
        )
    if not from_file > 0:
        raise table.fail("displacement must be positive", column=cols["displacement"])
    return from_file


def _check_physical(
    table: tables.Table,
    column: str,
    values: NDArray[np.float64],
    theoretical: NDArray[np.float64],
    present: NDArray[np.bool_],
    what: str,
    efficiency_name: str,
    efficiency: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]],
) -> None:
    negative = present & (values < 0)
    if negative.any():
        i = int(np.flatnonzero(negative)[0])
        raise table.fail(
            f"{what} must not be negative, got {values[i]:.6g}", row=i + 1, column=column
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = efficiency(values, theoretical)
    above = present & (theoretical > 0) & (eta > 1 + EFFICIENCY_ALLOWANCE)
    if above.any():
        i = int(np.flatnonzero(above)[0])
        raise table.fail(
            f"{efficiency_name} would be {eta[i]:.4f} > 1: physically impossible "
            "(check the displacement and the units)",
            row=i + 1,
            column=column,
        )
