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

from pathlib import Path
from typing import Literal

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._arrays import flat_inputs
from dhp._dhp import InputError
from dhp.maps import _drop_blank_tail, _duplicated_header, _not_utf8_text
from dhp.units import M3S_PER_LPM

__all__ = ["Cycle", "paper", "read"]


class Cycle:
    """Demanded flow ``flows`` (m³/s) at ``times`` (s); ``step`` holds each value until
    the next time, ``linear`` draws straight lines between points.

    The compiled core holds and checks the cycle (times finite, >= 0 and increasing;
    flows finite and >= 0): one cycle type for the plant, the scorer and sweeps.
    """

    __slots__ = ("_core", "flows", "interpolation", "name", "times")

    times: NDArray[np.float64]
    flows: NDArray[np.float64]
    interpolation: Literal["step", "linear"]
    name: str

    def __init__(
        self,
        times: ArrayLike,
        flows: ArrayLike,
        interpolation: Literal["step", "linear"] = "step",
        name: str = "cycle",
    ) -> None:
        t = np.ascontiguousarray(np.asarray(times, dtype=np.float64).ravel())
        q = np.ascontiguousarray(np.asarray(flows, dtype=np.float64).ravel())
        try:
            core = _dhp.Cycle(t, q, interpolation)
        except InputError as exc:
            raise InputError(f"cycle '{name}': {exc}") from exc
        t, q = core.times, core.flows
        t.flags.writeable = False
        q.flags.writeable = False
        for attr, value in (
            ("_core", core),
            ("times", t),
            ("flows", q),
            ("interpolation", interpolation),
            ("name", name),
        ):
            object.__setattr__(self, attr, value)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"Cycle is immutable: cannot set '{name}'")

    def __reduce__(self) -> tuple[object, ...]:
        return (Cycle, (self.times, self.flows, self.interpolation, self.name))

    def __repr__(self) -> str:
        return (
            f"Cycle({self.name!r}, {self.times.size} points, {self.duration:g} s, "
            f"{self.interpolation})"
        )

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def demand(self, t: ArrayLike) -> NDArray[np.float64]:
        """Demanded flow at times `t` (s), m³/s (held constant outside the cycle)."""
        (flat,), shape, _ = flat_inputs(t)
        return self._core.demand(flat).reshape(shape)

    def instants(self, period: float) -> NDArray[np.float64]:
        """The control instants ``start + k·period`` before the end, s."""
        return self._core.instants(float(period))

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


def read(path: str | Path, interpolation: Literal["step", "linear"] = "step") -> Cycle:
    """A cycle from CSV/Parquet with ``t_s`` and ``flow_lpm`` (or ``flow_m3s``) columns."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    parquet = path.suffix.lower() in (".parquet", ".pq")
    kind = "Parquet" if parquet else "CSV (UTF-8)"
    try:
        if parquet:
            frame = pl.read_parquet(path)
        else:
            why = _not_utf8_text(path)
            if why is not None:
                raise InputError(f"{path}: cannot be read as a cycle table ({kind}): {why}")
            frame = _drop_blank_tail(pl.read_csv(path, comment_prefix="#"))
    except (
        pl.exceptions.PolarsError,
        pl.exceptions.PanicException,  # a damaged Parquet file can make the reader panic
        OSError,
        UnicodeDecodeError,
    ) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{path}: cannot be read as a cycle table ({kind}): {first}") from exc
    repeated = _duplicated_header(frame.columns)
    if repeated is not None:
        raise InputError(f"{path}, column '{repeated}': appears more than once in the header")
    columns = {c.strip().lower(): c for c in frame.columns}
    if "t_s" not in columns:
        raise InputError(f"{path}: no 't_s' column (time in seconds); columns are {frame.columns}")
    flow_col = next((columns[c] for c in ("flow_lpm", "flow_m3s") if c in columns), None)
    if flow_col is None:
        raise InputError(f"{path}: no 'flow_lpm' or 'flow_m3s' column")
    unknown = [c for c in frame.columns if c not in (columns["t_s"], flow_col)]
    if unknown:
        raise InputError(
            f"{path}: unknown column(s) {unknown}; a cycle has t_s and one flow column"
        )
    t = _numbers(frame, columns["t_s"], path)
    q = _numbers(frame, flow_col, path)
    for col, arr in ((columns["t_s"], t), (flow_col, q)):
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            what = (
                "value is missing or not a number"
                if np.isnan(arr[i])
                else f"value must be finite, got {arr[i]}"
            )
            raise InputError(f"{path}, row {i + 1}, column '{col}': {what}")
    if flow_col.strip().lower() == "flow_lpm":
        q = q * M3S_PER_LPM
    try:
        return Cycle(t, q, interpolation, name=path.stem)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from exc
