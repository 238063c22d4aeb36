"""Reading manufacturer pump data into loss maps.

A data file (CSV or Parquet) holds one row per measured or digitised point. Column
names carry their unit; ingestion converts once to SI:

=====================  ==================================================================
quantity               accepted columns
=====================  ==================================================================
speed                  ``speed_rpm``, ``speed_rad_s``
pressure rise          ``pressure_bar``, ``pressure_mpa``, ``pressure_kpa``, ``pressure_pa``,
                       ``pressure_psi``
delivered flow         ``flow_lpm``, ``flow_m3s``, ``flow_gpm`` (US), or ``eta_v`` (fraction)
shaft torque           ``torque_nm``, ``power_kw`` (shaft input power), or ``eta_m`` (fraction)
displacement fraction  ``displacement_fraction`` (variable units only, 0–1)
displacement           ``displacement_cc_rev`` or ``displacement_m3_rad`` (or the
                       ``displacement`` argument, m³/rad)
ignored text           ``comment``, ``note``, ``source``, ``curve``
=====================  ==================================================================

Flow and torque may be empty on some rows (flow and torque curves are often digitised
at different points); each loss map is fitted from the rows that have its quantity.

**Gridding.** Points may be scattered along a few curves. They are turned into loss
quantities (``q_loss = ω·D − q``, ``T_loss = T − Δp·D``) and fitted on a rectilinear
grid by regularised least squares (:func:`dhp._dhp.fit_grid`: the multilinear
interpolant closest to the data with the least curvature, so empty cells are filled
smoothly and the map extends linearly beyond the data). Laminar leakage vanishes with
the pressure difference, so the leakage fit is also held to ``q_loss(ω, 0) = 0``. Nodes
outside the data's convex hull are *extrapolated*; the :class:`MapReport` says how many
and where, and :meth:`dhp.FixedUnit.extrapolated` flags evaluations there.

**Refused data** (raise :class:`dhp.MapError` naming file, row and column): missing,
unknown or ambiguous columns, columns whose unit cannot be told, non-finite or empty
required values, negative speed, pressure, flow or torque, an efficiency above 1 (beyond
a 0.1 % rounding allowance), duplicate points that disagree (by more than 0.5 %), and too
few points to span a grid. A CSV file must be UTF-8 text (a byte-order mark and CRLF line
ends are fine, blank lines at its end are ignored); UTF-16, Latin-1 bytes, repeated
header names and blank lines inside the table are refused.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._dhp import MapError
from dhp._unit import FixedUnit, VariableUnit
from dhp.units import M3RAD_PER_CC_REV, M3S_PER_LPM, PA_PER_BAR, RAD_S_PER_RPM

__all__ = ["DEFAULT_SMOOTHING", "MapError", "MapReport", "read", "read_frame", "scaled"]

DEFAULT_SMOOTHING = 1e-2
EFFICIENCY_ALLOWANCE = 1e-3  # rounding in data sheets: η up to 1.001 is accepted
DUPLICATE_TOLERANCE = 5e-3  # duplicates differing by more than 0.5 % disagree

# column name -> (quantity, factor to SI)
_UNITS: dict[str, tuple[str, float]] = {
    "speed_rpm": ("speed", RAD_S_PER_RPM),
    "speed_rad_s": ("speed", 1.0),
    "pressure_bar": ("pressure", PA_PER_BAR),
    "pressure_mpa": ("pressure", 1e6),
    "pressure_kpa": ("pressure", 1e3),
    "pressure_pa": ("pressure", 1.0),
    "pressure_psi": ("pressure", 6894.757293168),
    "flow_lpm": ("flow", M3S_PER_LPM),
    "flow_m3s": ("flow", 1.0),
    "flow_gpm": ("flow", 3.785411784e-3 / 60.0),
    "eta_v": ("eta_v", 1.0),
    "torque_nm": ("torque", 1.0),
    "power_kw": ("power", 1e3),
    "eta_m": ("eta_m", 1.0),
    "displacement_fraction": ("fraction", 1.0),
    "displacement_cc_rev": ("displacement", M3RAD_PER_CC_REV),
    "displacement_m3_rad": ("displacement", 1.0),
}
_IGNORED = {"comment", "note", "source", "curve"}
_QUANTITY_HINT = {
    "speed": "speed_rpm or speed_rad_s",
    "pressure": "pressure_bar, pressure_mpa, pressure_kpa, pressure_pa or pressure_psi",
    "flow": "flow_lpm, flow_m3s or flow_gpm",
    "torque": "torque_nm",
    "displacement": "displacement_cc_rev or displacement_m3_rad",
}
_FLOW_GROUP = ("flow", "eta_v")
_TORQUE_GROUP = ("torque", "power", "eta_m")


@dataclass(frozen=True)
class MapReport:
    """What ingestion did with a data file: ranges, fit quality, extrapolation."""

    source: str
    kind: str  # "fixed" or "variable"
    displacement: float  # m³/rad (max displacement for a variable unit)
    points: int
    flow_points: int
    torque_points: int
    speed_data: tuple[float, float]  # rad/s
    pressure_data: tuple[float, float]  # Pa
    fraction_data: tuple[float, float] | None
    speed_grid: tuple[float, float]
    pressure_grid: tuple[float, float]
    fraction_grid: tuple[float, float] | None
    leakage_extrapolated: float  # share of grid nodes outside the data
    torque_extrapolated: float
    flow_residual_max: float  # m³/s, largest |fit − data| at the data points
    flow_residual_rms: float
    torque_residual_max: float  # N·m
    torque_residual_rms: float
    merged_duplicates: int = 0
    clipped_nodes: int = 0  # fitted loss nodes slightly below zero, set to zero
    notes: tuple[str, ...] = field(default_factory=tuple)

    def describe(self) -> str:
        """A few lines for a human."""
        lines = [
            f"{self.source}: {self.kind} unit, {self.points} points "
            f"({self.flow_points} flow, {self.torque_points} torque)",
            f"  data  speed {self.speed_data[0] * 60 / (2 * math.pi):.0f}–"
            f"{self.speed_data[1] * 60 / (2 * math.pi):.0f} rpm, pressure "
            f"{self.pressure_data[0] / 1e5:.1f}–{self.pressure_data[1] / 1e5:.1f} bar",
            f"  fit   flow residual max {self.flow_residual_max / M3S_PER_LPM:.3g} L/min, "
            f"torque residual max {self.torque_residual_max:.3g} N·m",
            f"  grid  {100 * self.leakage_extrapolated:.0f} % of leakage nodes and "
            f"{100 * self.torque_extrapolated:.0f} % of torque nodes extrapolated",
        ]
        lines += [f"  note  {n}" for n in self.notes]
        return "\n".join(lines)


def _fail(source: str, message: str, row: int | None = None, column: str | None = None) -> MapError:
    where = source
    if row is not None:
        where += f", row {row}"
    if column is not None:
        where += f", column '{column}'"
    return MapError(f"{where}: {message}")


_DUPLICATED = re.compile(r"^(.*)_duplicated_\d+$")  # polars' name for a repeated header


def _not_utf8_text(path: Path) -> str | None:
    """Why a CSV file is certainly not UTF-8 text (UTF-16, NUL bytes), or None."""
    with path.open("rb") as fh:
        head = fh.read(4096)
    if head.startswith((b"\xff\xfe", b"\xfe\xff")):
        return "it is UTF-16 text; save it as UTF-8"
    if b"\x00" in head:
        return "it holds NUL bytes (UTF-16 or binary data?); save it as UTF-8 text"
    return None


def _drop_blank_tail(frame: pl.DataFrame) -> pl.DataFrame:
    """Blank lines at the end of a CSV (polars reads them as all-empty rows)."""
    if frame.width == 0 or frame.height == 0:
        return frame
    filled = np.flatnonzero(~frame.select(pl.all_horizontal(pl.all().is_null())).to_series())
    return frame.head(int(filled[-1]) + 1 if filled.size else 0)


def _duplicated_header(columns: Sequence[str]) -> str | None:
    """The first column name a CSV header repeats (polars renamed the repeat), or None."""
    for column in columns:
        match = _DUPLICATED.match(column)
        if match and match.group(1) in columns:
            return match.group(1)
    return None


def _load(path: Path) -> pl.DataFrame:
    source = str(path)
    if not path.exists():
        raise FileNotFoundError(f"{source}: no such file")
    if path.stat().st_size == 0:
        raise _fail(source, "the file is empty")
    suffix = path.suffix.lower()
    try:
        if suffix in (".parquet", ".pq"):
            return pl.read_parquet(path)
        if suffix in (".csv", ".txt", ""):
            why = _not_utf8_text(path)
            if why is not None:
                raise _fail(source, f"cannot be read as CSV (UTF-8): {why}")
            frame = pl.read_csv(path, infer_schema_length=None, comment_prefix="#")
            return _drop_blank_tail(frame)
    # A damaged Parquet file can make the reader panic (PanicException is not an
    # Exception): it is a file that cannot be read like any other.
    except (
        pl.exceptions.PolarsError,
        pl.exceptions.PanicException,
        OSError,
        UnicodeDecodeError,
    ) as exc:
        kind = "Parquet" if suffix in (".parquet", ".pq") else "CSV (UTF-8)"
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise _fail(source, f"cannot be read as {kind}: {first}") from exc
    raise _fail(source, f"unknown file type '{suffix}': use .csv or .parquet")


def read(
    path: str | Path,
    displacement: float | None = None,
    *,
    speed_nodes: ArrayLike | None = None,
    pressure_nodes: ArrayLike | None = None,
    fraction_nodes: ArrayLike | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    name: str | None = None,
) -> FixedUnit | VariableUnit:
    """Read a manufacturer-style table into a :class:`FixedUnit` or :class:`VariableUnit`.

    Args:
        path: CSV or Parquet file (columns as in the module docs).
        displacement: m³/rad; needed unless the file has a displacement column.
        speed_nodes, pressure_nodes, fraction_nodes: grid axes in SI (rad/s, Pa, –);
            by default evenly spaced over the data (pressure from 0, fraction from 0 to 1).
        smoothing: relative curvature weight of the fit (see :func:`dhp._dhp.fit_grid`).
        name: label; defaults to the file stem.

    The returned unit carries a :class:`MapReport` as ``unit.report``.
    """
    path = Path(path)
    frame = _load(path)
    return read_frame(
        frame,
        displacement,
        source=str(path),
        speed_nodes=speed_nodes,
        pressure_nodes=pressure_nodes,
        fraction_nodes=fraction_nodes,
        smoothing=smoothing,
        name=name or path.stem,
    )


def _columns(frame: pl.DataFrame, source: str) -> dict[str, str]:
    """Map quantity -> column name, refusing unknown, unit-less and ambiguous columns."""
    found: dict[str, str] = {}
    repeated = _duplicated_header(frame.columns)
    if repeated is not None:
        raise _fail(source, "appears more than once in the header", column=repeated)
    for column in frame.columns:
        key = column.strip().lower()
        if key in _IGNORED:
            continue
        if key not in _UNITS:
            stem = key.split("_")[0]
            if stem in _QUANTITY_HINT:
                raise _fail(
                    source,
                    f"cannot tell the unit of this column: name it {_QUANTITY_HINT[stem]}",
                    column=column,
                )
            raise _fail(
                source,
                "unknown column; known columns are "
                + ", ".join(sorted(_UNITS))
                + " (and "
                + ", ".join(sorted(_IGNORED))
                + " for text)",
                column=column,
            )
        quantity = _UNITS[key][0]
        if quantity in found:
            raise _fail(
                source, f"{quantity} is given twice, also as '{found[quantity]}'", column=column
            )
        found[quantity] = column
    for quantity in ("speed", "pressure"):
        if quantity not in found:
            raise _fail(source, f"no {quantity} column: add one of {_QUANTITY_HINT[quantity]}")
    if not any(q in found for q in _FLOW_GROUP) and not any(q in found for q in _TORQUE_GROUP):
        raise _fail(source, "no flow or torque column: add flow_lpm and/or torque_nm")
    if sum(q in found for q in _FLOW_GROUP) > 1:
        raise _fail(source, "give flow as one of flow_* or eta_v, not both")
    if sum(q in found for q in _TORQUE_GROUP) > 1:
        raise _fail(source, "give torque as one of torque_nm, power_kw or eta_m, not several")
    return found


def _numeric(frame: pl.DataFrame, column: str, source: str, required: bool) -> NDArray[np.float64]:
    series = frame.get_column(column)
    if series.dtype == pl.String:
        cast = series.str.strip_chars().cast(pl.Float64, strict=False)
        bad = cast.is_null() & series.is_not_null() & (series.str.strip_chars() != "")
        if bad.any():
            i = int(bad.arg_true()[0])
            raise _fail(source, f"'{series[i]}' is not a number", row=i + 1, column=column)
        series = cast
    elif not series.dtype.is_numeric():
        raise _fail(source, f"expected numbers, got {series.dtype}", column=column)
    values = series.cast(pl.Float64).to_numpy().astype(np.float64, copy=True)
    missing = np.isnan(values) & series.is_null().to_numpy()
    if required and missing.any():
        i = int(np.flatnonzero(missing)[0])
        raise _fail(source, "value is missing", row=i + 1, column=column)
    nonfinite = ~np.isfinite(values) & ~missing
    if nonfinite.any():
        i = int(np.flatnonzero(nonfinite)[0])
        raise _fail(source, f"value must be finite, got {values[i]}", row=i + 1, column=column)
    return values


def read_frame(
    frame: pl.DataFrame,
    displacement: float | None = None,
    *,
    source: str = "<frame>",
    speed_nodes: ArrayLike | None = None,
    pressure_nodes: ArrayLike | None = None,
    fraction_nodes: ArrayLike | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    name: str | None = None,
) -> FixedUnit | VariableUnit:
    """Like :func:`read`, from a polars DataFrame already in memory."""
    if frame.height == 0:
        raise _fail(source, "the table has no rows")
    cols = _columns(frame, source)

    def column(quantity: str, required: bool) -> NDArray[np.float64] | None:
        if quantity not in cols:
            return None
        raw = _numeric(frame, cols[quantity], source, required)
        return raw * _UNITS[cols[quantity].strip().lower()][1]

    speed = column("speed", True)
    pressure = column("pressure", True)
    assert speed is not None and pressure is not None
    fraction = column("fraction", True)
    variable = fraction is not None

    d_max = _displacement(frame, cols, source, displacement)
    for quantity, values in (("speed", speed), ("pressure", pressure)):
        negative = values < 0
        if negative.any():
            i = int(np.flatnonzero(negative)[0])
            raise _fail(
                source, f"{quantity} must not be negative", row=i + 1, column=cols[quantity]
            )
    if variable:
        assert fraction is not None
        outside = (fraction < 0) | (fraction > 1)
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            raise _fail(
                source,
                f"displacement fraction must lie in [0, 1], got {fraction[i]}",
                row=i + 1,
                column=cols["fraction"],
            )
    d = d_max * (fraction if variable else np.ones_like(speed))
    q_th = speed * d
    t_th = pressure * d

    flow_col = next((q for q in _FLOW_GROUP if q in cols), None)
    torque_col = next((q for q in _TORQUE_GROUP if q in cols), None)
    flow = None
    if flow_col is not None:
        raw = column(flow_col, False)
        assert raw is not None
        flow = raw * q_th if flow_col == "eta_v" else raw
    torque = None
    if torque_col is not None:
        raw = column(torque_col, False)
        assert raw is not None
        if torque_col == "power":
            with np.errstate(divide="ignore", invalid="ignore"):
                torque = np.where(speed > 0, raw / speed, np.nan)
            zero = (speed == 0) & ~np.isnan(raw)
            if zero.any():
                i = int(np.flatnonzero(zero)[0])
                raise _fail(
                    source,
                    "power cannot give torque at zero speed",
                    row=i + 1,
                    column=cols["power"],
                )
        elif torque_col == "eta_m":
            with np.errstate(divide="ignore", invalid="ignore"):
                torque = np.where(raw > 0, t_th / raw, np.nan)
            bad = (raw <= 0) & ~np.isnan(raw)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise _fail(
                    source, "mechanical efficiency must be > 0", row=i + 1, column=cols["eta_m"]
                )
        else:
            torque = raw

    has_flow = np.zeros(frame.height, bool) if flow is None else ~np.isnan(flow)
    has_torque = np.zeros(frame.height, bool) if torque is None else ~np.isnan(torque)
    neither = ~(has_flow | has_torque)
    if neither.any():
        i = int(np.flatnonzero(neither)[0])
        raise _fail(source, "row has neither flow nor torque", row=i + 1)

    if flow is not None:
        _check_physical(
            source,
            cols[flow_col],
            flow,
            q_th,
            has_flow,
            "flow",  # type: ignore[index]
            "volumetric efficiency",
            lambda v, th: v / th,
        )
    if torque is not None:
        _check_physical(
            source,
            cols[torque_col],
            torque,
            t_th,
            has_torque,
            "torque",  # type: ignore[index]
            "mechanical efficiency",
            lambda v, th: th / v,
        )

    coords = [speed, pressure] + ([fraction] if variable else [])
    leak_pts, merged_a = _dedupe(
        source,
        coords,
        has_flow,
        q_th - np.nan_to_num(flow if flow is not None else q_th),
        cols.get(flow_col or "", "flow"),
    )
    torque_pts, merged_b = _dedupe(
        source,
        coords,
        has_torque,
        np.nan_to_num(torque if torque is not None else t_th) - t_th,
        cols.get(torque_col or "", "torque"),
    )

    axes = _axes(source, coords, speed_nodes, pressure_nodes, fraction_nodes, variable)
    shape = tuple(len(a) for a in axes)
    notes: list[str] = []

    leak, leak_cov, leak_res, clipped_a = _fit_quantity(
        source, "flow", axes, leak_pts, smoothing, zero_at_no_pressure=True
    )
    tloss, torque_cov, torque_res, clipped_b = _fit_quantity(
        source, "torque", axes, torque_pts, smoothing, zero_at_no_pressure=False
    )
    clipped = clipped_a + clipped_b
    if clipped:
        notes.append(f"{clipped} fitted loss nodes fell slightly below zero and were set to 0")

    label = name or Path(source).stem
    report = MapReport(
        source=source,
        kind="variable" if variable else "fixed",
        displacement=d_max,
        points=frame.height,
        flow_points=int(has_flow.sum()),
        torque_points=int(has_torque.sum()),
        speed_data=(float(speed.min()), float(speed.max())),
        pressure_data=(float(pressure.min()), float(pressure.max())),
        fraction_data=(float(fraction.min()), float(fraction.max())) if variable else None,  # type: ignore[union-attr]
        speed_grid=(float(axes[0][0]), float(axes[0][-1])),
        pressure_grid=(float(axes[1][0]), float(axes[1][-1])),
        fraction_grid=(float(axes[2][0]), float(axes[2][-1])) if variable else None,
        leakage_extrapolated=float(1 - leak_cov.mean()) if leak_cov.size else 1.0,
        torque_extrapolated=float(1 - torque_cov.mean()) if torque_cov.size else 1.0,
        flow_residual_max=leak_res[0],
        flow_residual_rms=leak_res[1],
        torque_residual_max=torque_res[0],
        torque_residual_rms=torque_res[1],
        merged_duplicates=merged_a + merged_b,
        clipped_nodes=clipped,
        notes=tuple(notes),
    )
    tables = dict(
        leakage=leak.reshape(shape),
        torque_loss=tloss.reshape(shape),
        leakage_covered=leak_cov.reshape(shape),
        torque_covered=torque_cov.reshape(shape),
        name=label,
        report=report,
    )
    try:
        if variable:
            return VariableUnit(d_max, axes[0], axes[1], axes[2], **tables)  # type: ignore[arg-type]
        return FixedUnit(d_max, axes[0], axes[1], **tables)  # type: ignore[arg-type]
    except (MapError, _dhp.InputError) as exc:
        # The core checks magnitudes (losses, displacement) the file gave: name the file.
        raise _fail(source, str(exc)) from exc


def _displacement(
    frame: pl.DataFrame, cols: dict[str, str], source: str, given: float | None
) -> float:
    from_file = None
    if "displacement" in cols:
        col = cols["displacement"]
        values = _numeric(frame, col, source, True) * _UNITS[col.strip().lower()][1]
        # The file's displacement is its most common value, so a wrong one is named.
        distinct, counts = np.unique(values, return_counts=True)
        first = distinct[np.argmax(counts)]
        differs = np.abs(values - first) > 1e-9 * abs(first)
        if differs.any():
            i = int(np.flatnonzero(differs)[0])
            raise _fail(
                source,
                f"displacement changes within the file ({values[i]:.4g} vs "
                f"{first:.4g} m³/rad): one file describes one unit",
                row=i + 1,
                column=col,
            )
        from_file = float(first)
    if given is not None:
        if not (math.isfinite(given) and given > 0):
            raise MapError(
                f"{source}: displacement argument must be a positive m³/rad, got {given}"
            )
        if from_file is not None and abs(from_file - given) > 5e-3 * given:
            raise _fail(
                source,
                f"file says {from_file:.4g} m³/rad but the argument says {given:.4g} m³/rad",
                column=cols["displacement"],
            )
        return float(given)
    if from_file is None:
        raise _fail(
            source,
            "displacement unknown: pass displacement= (m³/rad) or add a displacement_cc_rev column",
        )
    if not from_file > 0:
        raise _fail(source, "displacement must be positive", column=cols["displacement"])
    return from_file


def _check_physical(
    source: str,
    column: str,
    values: NDArray[np.float64],
    theoretical: NDArray[np.float64],
    present: NDArray[np.bool_],
    what: str,
    efficiency_name: str,
    efficiency,
) -> None:  # type: ignore[no-untyped-def]
    negative = present & (values < 0)
    if negative.any():
        i = int(np.flatnonzero(negative)[0])
        raise _fail(
            source, f"{what} must not be negative, got {values[i]:.6g}", row=i + 1, column=column
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = efficiency(values, theoretical)
    above = present & (theoretical > 0) & (eta > 1 + EFFICIENCY_ALLOWANCE)
    if above.any():
        i = int(np.flatnonzero(above)[0])
        raise _fail(
            source,
            f"{efficiency_name} would be {eta[i]:.4f} > 1: physically impossible "
            "(check the displacement and the units)",
            row=i + 1,
            column=column,
        )


def _dedupe(
    source: str,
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
            raise _fail(
                source,
                f"rows {a} and {b} give the same point different values",
                row=int(b),
                column=column,
            )
    return ([p[first] for p in pts], out), merged


def _axes(
    source: str,
    coords: Sequence[NDArray[np.float64]],
    speed_nodes: ArrayLike | None,
    pressure_nodes: ArrayLike | None,
    fraction_nodes: ArrayLike | None,
    variable: bool,
) -> list[NDArray[np.float64]]:
    speed, pressure = coords[0], coords[1]
    distinct_speeds = np.unique(np.round(speed, 9)).size
    distinct_pressures = np.unique(np.round(pressure, 3)).size
    if distinct_speeds < 2:
        raise _fail(
            source,
            "too few points to span a grid: all rows have one speed; a map needs at least two",
        )
    if distinct_pressures < 2:
        raise _fail(
            source,
            "too few points to span a grid: all rows have one pressure; a map needs at least two",
        )

    def given(nodes: ArrayLike | None, label: str) -> NDArray[np.float64] | None:
        if nodes is None:
            return None
        arr = np.asarray(nodes, dtype=np.float64).ravel()
        if arr.size < 2 or not np.all(np.isfinite(arr)) or np.any(np.diff(arr) <= 0):
            raise MapError(
                f"{source}: {label} must be at least two finite, strictly increasing values"
            )
        return arr

    s = given(speed_nodes, "speed_nodes")
    if s is None:
        n = int(np.clip(distinct_speeds, 5, 33))
        s = np.linspace(speed.min(), speed.max(), n)
    p = given(pressure_nodes, "pressure_nodes")
    if p is None:
        p = np.linspace(0.0, pressure.max(), 26)
    axes = [s, p]
    if variable:
        f = given(fraction_nodes, "fraction_nodes")
        if f is None:
            distinct = np.unique(np.round(coords[2], 9)).size
            if distinct < 2:
                raise _fail(
                    source, "too few points to span a grid: all rows have one displacement fraction"
                )
            f = np.linspace(0.0, 1.0, 21)
        axes.append(f)
    return axes


def _fit_quantity(
    source: str,
    what: str,
    axes: list[NDArray[np.float64]],
    points: tuple[list[NDArray[np.float64]], NDArray[np.float64]],
    smoothing: float,
    zero_at_no_pressure: bool,
) -> tuple[NDArray[np.float64], NDArray[np.bool_], tuple[float, float], int]:
    coords, values = points
    shape = tuple(len(a) for a in axes)
    if values.size == 0:
        # No data for this quantity: an honest zero-loss map, flagged as extrapolated.
        return np.zeros(int(np.prod(shape))), np.zeros(int(np.prod(shape)), bool), (0.0, 0.0), 0
    fit_coords = [np.ascontiguousarray(c) for c in coords]
    fit_values = np.ascontiguousarray(values)
    if zero_at_no_pressure:
        # q_loss(ω, Δp = 0) = 0 at every speed (and fraction) node.
        mesh = np.meshgrid(*[axes[0], np.zeros(1), *axes[2:]], indexing="ij")
        fit_coords = [np.concatenate([c, m.ravel()]) for c, m in zip(fit_coords, mesh, strict=True)]
        fit_values = np.concatenate([fit_values, np.zeros(mesh[0].size)])
    node_lists = [[float(v) for v in a] for a in axes]
    try:
        nodes = _dhp.fit_grid(node_lists, fit_coords, fit_values, smoothing)
    except MapError as exc:
        raise MapError(f"{source}: {what} data: {exc}") from exc
    covered = _dhp.coverage(node_lists, [np.ascontiguousarray(c) for c in coords])
    scale = float(np.abs(values).max(initial=0.0))
    # Round-off around the zero-leakage constraint is not worth a note.
    nodes = np.where(np.abs(nodes) <= 1e-6 * scale, np.abs(nodes), nodes)
    negative = nodes < 0
    clipped = int(negative.sum())
    deepest = float(-nodes[negative].min(initial=0.0))  # before clipping, or it is 0
    nodes = np.where(negative, 0.0, nodes)
    if clipped and deepest > 0.05 * scale:
        raise MapError(
            f"{source}: the fitted {what} loss goes well below zero; the data "
            "cannot be a physical pump"
        )
    # Residuals of the fitted map at the data points, through the same interpolation.
    grid = FixedUnit if len(axes) == 2 else VariableUnit
    try:
        probe = grid(1.0, *axes, nodes.reshape(shape), np.zeros(shape))  # type: ignore[arg-type]
    except MapError as exc:  # magnitudes the core refuses (beyond any pump)
        raise _fail(source, f"the fitted {what} loss: {exc}") from exc
    fitted = probe.leakage(*coords)
    residual = np.abs(np.asarray(fitted) - values)
    return nodes, covered, (float(residual.max()), float(np.sqrt(np.mean(residual**2)))), clipped


def scaled(unit: FixedUnit, displacement: float, name: str | None = None) -> FixedUnit:
    """A unit of another size from the same family: the loss maps scaled by displacement.

    Scaling law (geometric similarity at equal speed and pressure, lengths ∝ D^⅓): the
    leakage paths and the rubbing areas grow with the unit's width and diameter, which
    for a family of gear pumps that differ mostly in gear width is close to linear in D.
    So ``q_loss' = q_loss·D'/D`` and ``T_loss' = T_loss·D'/D``: volumetric and mechanical
    efficiency maps are unchanged. Use it to explore sizes, not to replace a data sheet.
    """
    if not (np.isfinite(displacement) and displacement > 0):
        raise MapError(f"scaled: displacement must be a positive m³/rad, got {displacement}")
    ratio = displacement / unit.displacement
    return FixedUnit(
        displacement,
        unit.speed_nodes,
        unit.pressure_nodes,
        unit.leakage_table * ratio,
        unit.torque_loss_table * ratio,
        leakage_covered=unit._core.leakage_covered,
        torque_covered=unit._core.torque_covered,
        name=name or f"{unit.name}×{ratio:.3g}",
        report=unit.report,
    )
