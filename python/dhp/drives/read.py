"""Reading drive data files and frames into :class:`dhp.drives.Drive`.

:func:`read` takes a CSV or Parquet file (through :mod:`dhp._lib.tables`, which handles the
file's dialect), :func:`read_frame` a polars DataFrame. Both convert the columns to SI
(:mod:`dhp.drives.columns`), refuse what no drive can do (an efficiency above 1,
electrical input below the shaft power, negative losses, duplicates or columns that
disagree), turn every row into a loss power ``P_loss = P_el − ω·T``, grid the points
(:func:`dhp._dhp.fit_grid`, the same regularised least squares as the pump maps) and
return a :class:`Drive` carrying a :class:`DriveReport`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._dhp import DEFAULT_SMOOTHING, MapError
from dhp._lib import tables
from dhp._lib.checks import optional_real
from dhp._lib.fileformat import FileFormat, file_format
from dhp._lib.points import DUPLICATE_TOLERANCE, EFFICIENCY_ALLOWANCE, dedupe
from dhp._lib.settings import reject_unknown
from dhp.drives.columns import LOSS_GROUP, SCHEMA, UNITS, quantities
from dhp.drives.drive import Drive, TorqueLimit, limit_curve
from dhp.drives.report import DriveReport

__all__ = [
    "AGREEMENT_TOLERANCE",
    "DUPLICATE_TOLERANCE",
    "EFFICIENCY_ALLOWANCE",
    "POWER_ALLOWANCE",
    "read",
    "read_frame",
]

#: Electrical input may fall this far (relative) below the shaft power: data-sheet rounding.
POWER_ALLOWANCE = 1e-3
#: Two loss columns of one row agree within 2 % of the loss plus 0.1 % of the input
#: power (an efficiency quoted to 0.1 % pins the loss no closer than that).
AGREEMENT_TOLERANCE = (2e-2, 1e-3)

_NAMES = {
    "eta": "efficiency",
    "loss": "loss power",
    "power_in": "electrical input power",
}


def read(
    path: str | Path,
    *,
    format: FileFormat | None = None,
    torque_limit: TorqueLimit | None = None,
    inertia: float | None = None,
    regenerative: bool = False,
    rated_speed: float | None = None,
    rated_torque: float | None = None,
    speed_nodes: ArrayLike | None = None,
    torque_nodes: ArrayLike | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    name: str | None = None,
    **deprecated: Any,
) -> Drive:
    """Read a drive's data table (motor, inverter, or both) into a :class:`Drive`.

    Args:
        path: CSV or Parquet file (columns as in :mod:`dhp.drives`): one row per point
            with the shaft speed, the shaft torque and the efficiency, the loss power or
            the electrical input power.
        format: how the file is written (:class:`dhp.FileFormat`: the CSV dialect and
            the file's own headers mapped to dhp's names, e.g.
            ``dhp.FileFormat(columns={"Speed [rpm]": "speed_rpm", "Remarks": None})``),
            as for :func:`dhp.maps.read`. By default each is found from the file.
        torque_limit: T_max(ω): one torque (N·m) or ``(speeds, torques)`` (rad/s, N·m).
            Default: the file's ``torque_max_nm`` column, else the largest torque of
            the data (noted in the report).
        inertia: rotor inertia, kg·m². Default: the file's ``inertia_kgm2`` column,
            else 0 (noted in the report).
        regenerative: whether braking power returns to the grid (:class:`Drive`).
        rated_speed: the rated speed (rad/s), metadata.
        rated_torque: the rated torque (N·m), metadata.
        speed_nodes: the grid's speeds (rad/s). By default they run over the data's;
            where the data have at most 33 distinct speeds (a table on a lattice) those
            are the nodes, else 33 nodes are evenly spaced.
        torque_nodes: the grid's torques (N·m). By default from 0 to the data's
            largest, on the data's own values or evenly spaced as the speeds.
        smoothing: relative curvature weight of the fit (see :func:`dhp._dhp.fit_grid`).
        name: label; defaults to the file stem.

    Raises :class:`dhp.MapError` naming the file (and line, row and column) for anything
    it cannot read, FileNotFoundError for a missing file.

    The keywords ``columns``, ``skip_rows``, ``separator``, ``decimal`` and ``encoding``
    (now in `format`) still work for this release, with a :class:`DeprecationWarning`.
    """
    path = Path(path)
    fmt = file_format(format, deprecated, "dhp.drives.read", source=str(path), error=MapError)
    reject_unknown(deprecated, "read")
    table = tables.load(path, SCHEMA, fmt)
    options = _Options(
        torque_limit,
        inertia,
        regenerative,
        rated_speed,
        rated_torque,
        speed_nodes,
        torque_nodes,
        smoothing,
    )
    return _drive(table, options, name or path.stem)


def read_frame(
    frame: pl.DataFrame,
    *,
    source: str = "<frame>",
    columns: Mapping[str, str | None] | None = None,
    torque_limit: TorqueLimit | None = None,
    inertia: float | None = None,
    regenerative: bool = False,
    rated_speed: float | None = None,
    rated_torque: float | None = None,
    speed_nodes: ArrayLike | None = None,
    torque_nodes: ArrayLike | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    name: str | None = None,
) -> Drive:
    """Like :func:`read`, from a polars DataFrame already in memory (`source` names it
    in messages)."""
    if not isinstance(frame, pl.DataFrame):
        raise _dhp.InputError(f"frame: a polars DataFrame, got {type(frame).__name__}")
    table = tables.from_frame(frame, source, SCHEMA, columns=columns)
    options = _Options(
        torque_limit,
        inertia,
        regenerative,
        rated_speed,
        rated_torque,
        speed_nodes,
        torque_nodes,
        smoothing,
    )
    return _drive(table, options, name or Path(source).stem)


@dataclass(frozen=True)
class _Options:
    torque_limit: TorqueLimit | None
    inertia: float | None
    regenerative: bool
    rated_speed: float | None
    rated_torque: float | None
    speed_nodes: ArrayLike | None
    torque_nodes: ArrayLike | None
    smoothing: float


def _drive(table: tables.Table, options: _Options, label: str) -> Drive:
    if table.height == 0:
        raise table.fail("the table has no rows")
    cols = quantities(table)

    def column(quantity: str, required: bool) -> NDArray[np.float64] | None:
        if quantity not in cols:
            return None
        return table.numbers(cols[quantity], required=required) * UNITS[cols[quantity]][1]

    speed, torque = column("speed", True), column("torque", True)
    assert speed is not None and torque is not None
    for quantity, values in (("speed", speed), ("torque", torque)):
        _not_negative(table, cols[quantity], values, quantity)
    shaft = speed * torque

    losses: dict[str, NDArray[np.float64]] = {}
    inputs: dict[str, NDArray[np.float64]] = {}
    for quantity in LOSS_GROUP:
        raw = column(quantity, False)
        if raw is None:
            continue
        losses[quantity], inputs[quantity] = _loss_from(table, cols, quantity, raw, shaft)
    loss, source_column = _merge(table, cols, losses, inputs)
    present = ~np.isnan(loss)
    missing = ~present
    if missing.any():
        i = int(np.flatnonzero(missing)[0])
        raise table.fail(
            "row has no efficiency, loss or input power",
            row=i + 1,
            column=source_column,
        )
    if not (loss > 0).any():
        # Every motor and inverter loses something (magnetising, switching, friction):
        # a map of zero losses is a column of another quantity, or a file of zeros.
        raise table.fail(
            "every row's loss is 0 (efficiency 1 throughout): no motor or inverter runs "
            "without losses; check the column (another quantity?) and its unit",
            column=source_column,
        )
    coords = [speed, torque]
    points, merged = dedupe(table, coords, present, loss, source_column)

    grid = _axes(table, speed, torque, options.speed_nodes, options.torque_nodes)
    fitted = _fit(table, grid, points, options.smoothing)
    notes: list[str] = []
    if fitted.clipped:
        notes.append(
            f"{fitted.clipped} fitted loss nodes fell slightly below zero and were set to 0"
        )

    limit, limit_source = _torque_limit(table, cols, speed, torque, options.torque_limit)
    if limit_source == "the data's largest torque":
        notes.append(
            "no torque limit given: T_max is the data's largest torque "
            f"({float(torque.max()):.4g} N·m); pass torque_limit= or add torque_max_nm"
        )
    inertia, inertia_source = _inertia(table, cols, options.inertia)
    if inertia_source == "default 0":
        notes.append("no inertia given: 0 kg·m²; pass inertia= or add inertia_kgm2")

    shape = (len(grid[0]), len(grid[1]))
    report = DriveReport(
        source=table.source,
        points=table.height,
        given=tuple(table.headers.get(cols[q], cols[q]) for q in LOSS_GROUP if q in cols),
        speed_data=(float(speed.min()), float(speed.max())),
        torque_data=(float(torque.min()), float(torque.max())),
        speed_grid=(float(grid[0][0]), float(grid[0][-1])),
        torque_grid=(float(grid[1][0]), float(grid[1][-1])),
        loss_extrapolated=float(1 - fitted.covered.mean()),
        loss_residual_max=fitted.residual_max,
        loss_residual_rms=fitted.residual_rms,
        torque_limit=limit_source,
        inertia=inertia_source,
        merged_duplicates=merged,
        clipped_nodes=fitted.clipped,
        notes=tuple(notes),
    )
    try:
        return Drive(
            grid[0],
            grid[1],
            fitted.nodes.reshape(shape),
            covered=fitted.covered.reshape(shape),
            torque_limit=limit,
            inertia=inertia,
            regenerative=options.regenerative,
            rated_speed=options.rated_speed,
            rated_torque=options.rated_torque,
            name=label,
            report=report,
        )
    except (MapError, _dhp.InputError) as exc:
        # The core checks what the file (or an argument) gave: name the file too.
        raise table.fail(str(exc)) from exc


def _not_negative(table: tables.Table, column: str, values: NDArray[np.float64], what: str) -> None:
    negative = values < 0  # NaN (an empty optional cell) compares False
    if negative.any():
        i = int(np.flatnonzero(negative)[0])
        scale = UNITS[column][1]
        raise table.fail(
            f"{what} must not be negative, got {values[i] / scale:g}", row=i + 1, column=column
        )


def _loss_from(
    table: tables.Table,
    cols: dict[str, str],
    quantity: str,
    raw: NDArray[np.float64],
    shaft: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The loss power and electrical input each row of `quantity` implies (NaN where the
    row gives none), refusing the impossible."""
    column = cols[quantity]
    scale = UNITS[column][1]
    present = ~np.isnan(raw)
    _not_negative(table, column, raw, _NAMES[quantity])
    if quantity == "loss":
        return raw, shaft + raw
    if quantity == "power_in":
        below = present & (raw < shaft * (1 - POWER_ALLOWANCE))
        if below.any():
            i = int(np.flatnonzero(below)[0])
            raise table.fail(
                f"electrical input {raw[i] / scale:g} is below the shaft power "
                f"ω·T = {shaft[i] / scale:.6g}: physically impossible (check the units)",
                row=i + 1,
                column=column,
            )
        return np.where(present, np.maximum(raw - shaft, 0.0), np.nan), raw
    # efficiency
    percent = column.endswith("_pct")
    unit = " %" if percent else ""
    above = present & (raw > 1 + EFFICIENCY_ALLOWANCE)
    if above.any():
        i = int(np.flatnonzero(above)[0])
        given = raw[i] / scale
        if percent:
            message = f"efficiency {given:g} % is above 100 %: physically impossible"
        elif 2 < raw[present].max() <= 100 * (1 + EFFICIENCY_ALLOWANCE):
            message = (
                f"efficiency {given:g} > 1: efficiencies here are fractions (0-1), and "
                f"values up to {raw[present].max():g} look like percent; name the column "
                "eta_pct"
            )
        else:
            message = f"efficiency {given:g} > 1: physically impossible"
        raise table.fail(message, row=i + 1, column=column)
    zero = present & (raw <= 0) & (shaft > 0)
    if zero.any():
        i = int(np.flatnonzero(zero)[0])
        raise table.fail(
            f"efficiency {raw[i] / scale:g}{unit} with shaft power "
            f"{shaft[i]:.6g} W: a drive delivering power has an efficiency > 0",
            row=i + 1,
            column=column,
        )
    eta = np.minimum(raw, 1.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        power_in = np.where(present & (shaft > 0), shaft / eta, np.nan)
    overflow = np.isinf(power_in)
    if overflow.any():
        i = int(np.flatnonzero(overflow)[0])
        raise table.fail(
            f"efficiency {raw[i] / scale:g}{unit} is too small to give a finite input power",
            row=i + 1,
            column=column,
        )
    return power_in - shaft, power_in


def _merge(
    table: tables.Table,
    cols: dict[str, str],
    losses: dict[str, NDArray[np.float64]],
    inputs: dict[str, NDArray[np.float64]],
) -> tuple[NDArray[np.float64], str]:
    """One loss per row, from the most direct column that gives it; columns that give
    a row's loss twice must agree."""
    given = [q for q in LOSS_GROUP if q in losses]
    first = given[0]
    loss = losses[first].copy()
    rel, absolute = AGREEMENT_TOLERANCE
    for other in given[1:]:
        a, b = loss, losses[other]
        both = ~np.isnan(a) & ~np.isnan(b)
        scale = np.fmax(np.abs(a), np.abs(b))
        p_in = np.fmax(inputs[first], inputs[other])
        with np.errstate(invalid="ignore"):
            disagree = both & (np.abs(a - b) > rel * scale + absolute * p_in + 1e-9)
        if disagree.any():
            i = int(np.flatnonzero(disagree)[0])
            raise table.fail(
                f"{table.header(cols[first])} and {table.header(cols[other])} disagree: "
                f"they give a loss of {a[i]:.6g} W and {b[i]:.6g} W; give one, or correct "
                "the other",
                row=i + 1,
                column=cols[other],
            )
        loss = np.where(np.isnan(loss), b, loss)
        first_missing = np.isnan(losses[first])
        inputs[first] = np.where(first_missing, inputs[other], inputs[first])
    # Rows with an efficiency only at zero shaft power give no loss: say so.
    if "eta" in losses:
        eta_col = cols["eta"]
        raw_present = ~np.isnan(table.numbers(eta_col, required=False))
        unresolved = raw_present & np.isnan(loss)
        if unresolved.any():
            i = int(np.flatnonzero(unresolved)[0])
            raise table.fail(
                "an efficiency cannot give the loss where the shaft power is zero (speed "
                "or torque 0): give loss_w or power_in_w for this row, or leave it out",
                row=i + 1,
                column=eta_col,
            )
    return loss, cols[first]


def _axes(
    table: tables.Table,
    speed: NDArray[np.float64],
    torque: NDArray[np.float64],
    speed_nodes: ArrayLike | None,
    torque_nodes: ArrayLike | None,
) -> list[NDArray[np.float64]]:
    distinct_speeds = np.unique(np.round(speed, 9)).size
    distinct_torques = np.unique(np.round(torque, 9)).size
    if distinct_speeds < 2:
        raise table.fail(
            "too few points to span a grid: all rows have one speed; a map needs at least two"
        )
    if distinct_torques < 2:
        raise table.fail(
            "too few points to span a grid: all rows have one torque; a map needs at least two"
        )

    def given(nodes: ArrayLike | None, label: str) -> NDArray[np.float64] | None:
        if nodes is None:
            return None
        try:
            arr = np.asarray(nodes, dtype=np.float64).ravel()
        except (TypeError, ValueError):
            raise table.fail(f"{label} must be numbers") from None
        if arr.size < 2 or not np.all(np.isfinite(arr)) or np.any(np.diff(arr) <= 0) or arr[0] < 0:
            raise table.fail(
                f"{label} must be at least two finite, non-negative, strictly increasing values"
            )
        return arr

    s = given(speed_nodes, "speed_nodes")
    if s is None:
        s = _default_nodes(speed, speed.min())
    t = given(torque_nodes, "torque_nodes")
    if t is None:
        t = _default_nodes(torque, 0.0)
    return [s, t]


#: Up to this many distinct values on an axis, the data's own values are its nodes.
LATTICE_NODES = 33


def _default_nodes(values: NDArray[np.float64], start: float) -> NDArray[np.float64]:
    """Nodes of one axis from `start` (<= the data's smallest value) to the data's
    largest value: the data's distinct values where there are few (a data sheet's table
    lies on a lattice, whose rows may be unevenly spaced, e.g. a breakpoint at the base
    speed; nodes between its rows would leave cells without data and the fit free to
    sag there), else evenly spaced."""
    top = float(values.max())
    _, first = np.unique(np.round(values, 9), return_index=True)
    distinct = np.sort(values[first])  # the data's own values, one per distinct value
    if distinct.size <= LATTICE_NODES:
        gap = 1e-9 * max(1.0, abs(top))
        nodes = distinct[(distinct > start + gap) & (distinct < top - gap)]
        return np.concatenate([[start], nodes, [top]]).astype(np.float64)
    return np.linspace(start, top, LATTICE_NODES)


@dataclass(frozen=True)
class _Fitted:
    nodes: NDArray[np.float64]
    covered: NDArray[np.bool_]
    residual_max: float
    residual_rms: float
    clipped: int


def _fit(
    table: tables.Table,
    grid: list[NDArray[np.float64]],
    points: tuple[list[NDArray[np.float64]], NDArray[np.float64]],
    smoothing: float,
) -> _Fitted:
    """The loss on `grid` by the core's regularised least squares, the nodes the data
    support, and the residuals at the data through the same bilinear interpolation."""
    coords, values = points
    axes = [[float(v) for v in a] for a in grid]
    data = [np.ascontiguousarray(c, dtype=np.float64) for c in coords]
    try:
        smooth = float(smoothing)
    except (TypeError, ValueError):
        raise table.fail(f"smoothing must be a number, got {smoothing!r}") from None
    try:
        nodes = _dhp.fit_grid(axes, data, np.ascontiguousarray(values), smooth)
    except (MapError, _dhp.InputError) as exc:
        raise table.fail(f"loss data: {exc}") from exc
    covered = _dhp.coverage(axes, data)
    scale = float(np.abs(values).max(initial=0.0))
    nodes = np.where(np.abs(nodes) <= 1e-6 * scale, np.abs(nodes), nodes)
    negative = nodes < 0
    clipped = int(negative.sum())
    deepest = float(-nodes[negative].min(initial=0.0))
    if clipped and deepest > 0.05 * max(scale, 1e-300):
        raise table.fail(
            "the fitted loss goes well below zero; the data cannot be a physical drive"
        )
    nodes = np.where(negative, 0.0, nodes)
    fitted = _dhp.eval_grid(axes, np.ascontiguousarray(nodes), data)
    residual = np.abs(fitted - values)
    largest = float(residual.max(initial=0.0))
    rms = largest * float(np.sqrt(np.mean((residual / largest) ** 2))) if largest > 0 else 0.0
    return _Fitted(nodes, covered, largest, rms if np.isfinite(largest) else largest, clipped)


def _torque_limit(
    table: tables.Table,
    cols: dict[str, str],
    speed: NDArray[np.float64],
    torque: NDArray[np.float64],
    given: TorqueLimit | None,
) -> tuple[TorqueLimit, str]:
    if "torque_max" not in cols:
        if given is not None:
            limit_curve(given, 1.0)  # checked here, named as the argument
            return given, "the torque_limit argument"
        return float(torque.max()) if torque.max() > 0 else 1.0, "the data's largest torque"
    column = cols["torque_max"]
    if given is not None:
        raise table.fail(
            "the torque limit is given twice: by the column and by torque_limit=; give one",
            column=column,
        )
    values = table.numbers(column, required=False)
    present = ~np.isnan(values)
    if not present.any():
        raise table.fail("the torque-limit column holds no values", column=column)
    bad = present & (values <= 0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise table.fail(f"torque limit must be > 0, got {values[i]:g}", row=i + 1, column=column)
    rows = np.flatnonzero(present)
    keys = np.round(speed[rows], 9)
    order = np.argsort(keys, kind="stable")
    speeds: list[float] = []
    torques: list[float] = []
    for k in order:
        s, v, row = float(keys[k]), float(values[rows[k]]), int(rows[k])
        if speeds and s == speeds[-1]:
            if abs(v - torques[-1]) > DUPLICATE_TOLERANCE * max(v, torques[-1]):
                raise table.fail(
                    f"two rows at speed {s:.6g} rad/s give different torque limits "
                    f"({torques[-1]:g} and {v:g} N·m)",
                    row=row + 1,
                    column=column,
                )
            continue
        speeds.append(s)
        torques.append(v)
    above = torque > np.interp(speed, speeds, torques) * (1 + 1e-4) + 1e-9
    if above.any():
        i = int(np.flatnonzero(above)[0])
        raise table.fail(
            f"torque {torque[i]:g} N·m is above the torque limit "
            f"{float(np.interp(speed[i], speeds, torques)):g} N·m at this speed",
            row=i + 1,
            column=cols["torque"],
        )
    return (np.asarray(speeds), np.asarray(torques)), f"column {table.header(column)}"


def _inertia(table: tables.Table, cols: dict[str, str], given: float | None) -> tuple[float, str]:
    value = optional_real(given, "inertia")
    if value is not None and not (np.isfinite(value) and value >= 0):
        raise table.fail(f"inertia argument must be >= 0 kg·m², got {given!r}")
    if "inertia" not in cols:
        if value is None:
            return 0.0, "default 0"
        return value, "the inertia argument"
    column = cols["inertia"]
    values = table.numbers(column, required=True)
    _not_negative(table, column, values, "inertia")
    distinct, counts = np.unique(values, return_counts=True)
    common = float(distinct[np.argmax(counts)])
    differs = np.abs(values - common) > 1e-9 * max(abs(common), 1e-300)
    if differs.any():
        i = int(np.flatnonzero(differs)[0])
        raise table.fail(
            f"inertia changes within the file ({values[i]:g} vs {common:g} kg·m²): one "
            "file describes one drive",
            row=i + 1,
            column=column,
        )
    if value is not None and abs(value - common) > 5e-3 * max(value, common):
        raise table.fail(
            f"file says {common:g} kg·m² but the inertia argument says {value:g} kg·m²",
            column=column,
        )
    return common, f"column {table.header(column)}"
