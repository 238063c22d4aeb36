"""Duty cycles: demanded flow over time.

:func:`paper` is dhp's reconstruction of the flow-demand cycle of COB-2021-1613 (its
figure 9). The paper prints no numbers for it; what it shows is a cycle of about a
minute spanning roughly 2 to 25 L/min with long low-flow periods, which is what this
reconstruction has (60 s, 12 steps, 32 s of it at 3 L/min or less). Results on it are
comparable with the paper's in kind, not to the decimal.

:func:`read` takes a user's cycle from CSV or Parquet: a ``t_s`` column and a
``flow_lpm`` or ``flow_m3s`` column.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _tables
from dhp._dhp import InputError
from dhp.units import M3S_PER_LPM

__all__ = ["Cycle", "paper", "read"]


@dataclass(frozen=True, eq=False)
class Cycle:
    """Demanded flow ``flows`` (m³/s) at ``times`` (s); ``step`` holds each value until
    the next time, ``linear`` draws straight lines between points."""

    times: NDArray[np.float64]
    flows: NDArray[np.float64]
    interpolation: Literal["step", "linear"] = "step"
    name: str = "cycle"

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=np.float64).ravel()
        q = np.asarray(self.flows, dtype=np.float64).ravel()
        if t.shape != q.shape:
            raise InputError(f"cycle '{self.name}': {q.size} flows for {t.size} times")
        if t.size < 2:
            raise InputError(f"cycle '{self.name}': needs at least two points")
        bad = ~np.isfinite(t) | (t < 0)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(f"cycle '{self.name}': times[{i}] = {t[i]} must be finite and >= 0")
        rising = np.diff(t) > 0
        if not rising.all():
            i = int(np.flatnonzero(~rising)[0]) + 1
            raise InputError(
                f"cycle '{self.name}': time must increase, but times[{i}] = {t[i]} s "
                f"follows {t[i - 1]} s"
            )
        bad = ~np.isfinite(q) | (q < 0)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(f"cycle '{self.name}': flows[{i}] = {q[i]} must be finite and >= 0")
        if self.interpolation not in ("step", "linear"):
            raise InputError(
                f"cycle '{self.name}': interpolation must be 'step' or 'linear', "
                f"got {self.interpolation!r}"
            )
        t.flags.writeable = False
        q.flags.writeable = False
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "flows", q)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def demand(self, t: ArrayLike) -> NDArray[np.float64]:
        """Demanded flow at times `t` (s), m³/s."""
        t = np.asarray(t, dtype=np.float64)
        if self.interpolation == "linear":
            return np.interp(t, self.times, self.flows)
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 1)
        return self.flows[k]

    def core_args(self) -> tuple[list[float], list[float], bool]:
        """(times, flows, linear?) as the compiled core's cycle functions take them."""
        return self.times.tolist(), self.flows.tolist(), self.interpolation == "linear"

    def frame(self) -> pl.DataFrame:
        return pl.DataFrame({"t_s": self.times, "flow_lpm": self.flows / M3S_PER_LPM})


_PAPER_STEPS = (  # (start s, flow L/min)
    (0.0, 2.0),
    (6.0, 5.0),
    (10.0, 2.0),
    (16.0, 10.0),
    (20.0, 15.0),
    (24.0, 25.0),
    (28.0, 2.0),
    (34.0, 8.0),
    (38.0, 20.0),
    (42.0, 3.0),
    (48.0, 12.0),
    (52.0, 2.0),
)


def paper() -> Cycle:
    """The reconstructed 60 s flow-demand cycle of the paper (see the module docs)."""
    times = [t for t, _ in _PAPER_STEPS] + [60.0]
    flows = [q for _, q in _PAPER_STEPS] + [_PAPER_STEPS[-1][1]]
    return Cycle(np.array(times), np.array(flows) * M3S_PER_LPM, "step", name="paper")


def _numbers(frame: pl.DataFrame, column: str, path: Path) -> NDArray[np.float64]:
    """A column as floats (NaN where empty), refusing text and non-numeric types."""
    series = frame.get_column(column)
    if series.dtype == pl.String:
        text = series.str.strip_chars()
        cast = text.cast(pl.Float64, strict=False)
        bad = cast.is_null() & text.is_not_null() & (text != "")
        if bad.any():
            i = int(bad.arg_true()[0])
            raise InputError(
                f"{path}, row {i + 1}, column '{column}': '{series[i]}' is not a number"
            )
        series = cast
    elif series.dtype != pl.Null and not series.dtype.is_numeric():
        raise InputError(f"{path}, column '{column}': expected numbers, got {series.dtype}")
    return series.cast(pl.Float64).to_numpy().astype(np.float64, copy=True)


def read(
    path: str | Path,
    interpolation: Literal["step", "linear"] = "step",
    *,
    columns: Mapping[str, str | None] | None = None,
    skip_rows: int | None = None,
    separator: str | None = None,
    decimal: str | None = None,
    encoding: str = "utf-8",
) -> Cycle:
    """A cycle from CSV/Parquet with ``t_s`` and ``flow_lpm`` (or ``flow_m3s``) columns.

    Files as they come are read as :func:`dhp.maps.read` reads them (see
    :mod:`dhp._tables`): ``columns=`` maps the file's own headers to these names
    (``{"Time [s]": "t_s", "Q [l/min]": "flow_lpm"}``), lines above the header are
    skipped (found, or ``skip_rows=``), ``;``-separated files with decimal commas are
    recognised (or ``separator=``, ``decimal=``), ``encoding=`` reads other encodings.
    Raises :class:`dhp.InputError` naming the file (line, row and column) for anything
    it cannot read, FileNotFoundError for a missing file.
    """
    path = Path(path)
    schema = _tables.Schema(
        names=frozenset({"t_s", "flow_lpm", "flow_m3s"}),
        error=InputError,
        example="t_s, flow_lpm",
    )
    table = _tables.load(
        path,
        schema,
        columns=columns,
        skip_rows=skip_rows,
        separator=separator,
        decimal=decimal,
        encoding=encoding,
    )
    names = table.frame.columns
    if "t_s" not in names:
        shown = ", ".join(table.header(c) for c in names)
        raise table.fail(f"no 't_s' column (time in seconds); columns are {shown}")
    flow_col = next((c for c in ("flow_lpm", "flow_m3s") if c in names), None)
    if flow_col is None:
        raise table.fail("no 'flow_lpm' or 'flow_m3s' column")
    unknown = [c for c in names if c not in ("t_s", flow_col)]
    if unknown:
        guesses = [_tables.suggest(table.headers[c], schema.names) for c in unknown]
        hint = "".join(
            f" ({table.header(c)}: did you mean {g}?)"
            for c, g in zip(unknown, guesses, strict=True)
            if g and g not in names
        )
        raise table.fail(
            f"unknown column(s) {', '.join(table.header(c) for c in unknown)}; a cycle has "
            f"t_s and one flow column ({flow_col} is read){hint}"
        )
    t = table.numbers("t_s", required=True)
    q = table.numbers(flow_col, required=True)
    if flow_col == "flow_lpm":
        q = q * M3S_PER_LPM
    try:
        return Cycle(t, q, interpolation, name=path.stem)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from exc
