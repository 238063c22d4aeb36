"""Duty cycles: demanded flow over time.

:func:`paper` is dhp's reconstruction of the flow-demand cycle of COB-2021-1613 (its
figure 9): 12 steps over 60 s between 2 and 25 L/min, 26 s of it (43 %) at 2 L/min and
32 s at 3 L/min or less. The paper prints no numbers for it; each choice comes from its
text. The highest level, 25 L/min, is where the VDP reaches the "86 % of its maximum
displacement" of §4 (25/(28 cm³/rev · 1050 rpm) = 0.85). The lowest, 2 L/min, is the
least the DHP delivers without spilling (its 4 cm³/rev unit at 500 rpm) and the "lowest
flow rate requested" at which the paper quotes both pumps (DHP above 60 %, VDP below 40
%). The levels between (3, 5, 8, 10, 12, 15, 20 L/min) span the combinations of figure
3, and the steps of 4 to 6 s are long enough for the VDP's swash plate (τ = 0.14 s) and
the relief valve (0.12 s) to settle, as the plateaus of figures 9 to 11 do. The long
low-flow periods ("low demand cycles", §5) weigh the means: every mean is close to
linear in the share of time at 2 L/min, and the study's sensitivity table shows by how
much. §4 keeps the DHP at 1000 rpm on standby, which implies zero-demand periods
somewhere in the experiment; the paper's figures describe a cycle between about 2 and 25
L/min, so the reconstruction has none, and the sensitivity table shows what standby
before and after the work changes. Results on this cycle are comparable with the paper's
in kind, not to the decimal.

:func:`read` takes a user's cycle from CSV or Parquet: a ``t_s`` column, a flow column
(``flow_lpm``, ``flow_m3s``, ``flow_gpm``) and optionally a pressure column
(``pressure_mpa``, ``pressure_bar``, ``pressure_kpa``, ``pressure_pa``,
``pressure_psi``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Literal

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp, _tables
from dhp._arrays import flat_inputs, real_array
from dhp._checks import real
from dhp._dhp import InputError
from dhp.units import M3S_PER_LPM

__all__ = ["Cycle", "paper", "read"]


class Cycle:
    """Demanded flow ``flows`` (m³/s) at ``times`` (s) and, optionally, the pump
    pressure ``pressures`` (Pa) each flow is wanted at; ``step`` holds each value until
    the next time, ``linear`` draws straight lines between points.

    A cycle with pressures is a machine's cycle as its pump sees it: the highest
    actuator pressure plus the load-sensing margin, moving with the flow. ``score`` and
    ``simulate`` then run the pump against those pressures (no ``load_pressure``). A
    flow-only cycle runs against a constant load pressure as in the paper.

    The compiled core holds and checks the cycle (times finite, >= 0 and increasing;
    flows and pressures finite and >= 0): one cycle type for the plant, the scorer and
    sweeps.
    """

    __slots__ = ("_core", "flows", "interpolation", "name", "pressures", "times")

    _core: _dhp.Cycle
    times: NDArray[np.float64]
    flows: NDArray[np.float64]
    pressures: NDArray[np.float64] | None
    interpolation: Literal["step", "linear"]
    name: str

    def __init__(
        self,
        times: ArrayLike,
        flows: ArrayLike,
        interpolation: Literal["step", "linear"] = "step",
        name: str = "cycle",
        *,
        pressures: ArrayLike | None = None,
    ) -> None:
        t = np.ascontiguousarray(real_array(times, "times").ravel())
        q = np.ascontiguousarray(real_array(flows, "flows").ravel())
        p = (
            None
            if pressures is None
            else np.ascontiguousarray(real_array(pressures, "pressures").ravel())
        )
        try:
            core = _dhp.Cycle(t, q, interpolation, p)
        except InputError as exc:
            raise InputError(f"cycle '{name}': {exc}") from exc
        self._adopt(core, name)

    def _adopt(self, core: _dhp.Cycle, name: str) -> None:
        t, q, p = core.times, core.flows, core.pressures
        for array in (t, q, p):
            if array is not None:
                array.flags.writeable = False
        for attr, value in (
            ("_core", core),
            ("times", t),
            ("flows", q),
            ("pressures", p),
            ("interpolation", core.interpolation),
            ("name", name),
        ):
            object.__setattr__(self, attr, value)

    @classmethod
    def _from_core(cls, core: _dhp.Cycle, name: str) -> Cycle:
        """Wraps a cycle the core built (checked there already)."""
        cycle = cls.__new__(cls)
        cycle._adopt(core, name)
        return cycle

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"Cycle is immutable: cannot set '{name}'")

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild, (self.times, self.flows, self.interpolation, self.name, self.pressures))

    def __repr__(self) -> str:
        with_p = ", with pressures" if self.pressures is not None else ""
        return (
            f"Cycle({self.name!r}, {self.times.size} points, {self.duration:g} s, "
            f"{self.interpolation}{with_p})"
        )

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    @property
    def has_pressures(self) -> bool:
        """Whether the cycle gives the pump pressure over time."""
        return self.pressures is not None

    def demand(self, t: ArrayLike) -> NDArray[np.float64]:
        """Demanded flow at times `t` (s), m³/s (held constant outside the cycle)."""
        (flat,), shape, _ = flat_inputs(t, names=("t",))
        return self._core.demand(flat).reshape(shape)

    def pressure(self, t: ArrayLike) -> NDArray[np.float64]:
        """Demanded pump pressure at times `t` (s), Pa (held constant outside the cycle).

        Raises :class:`dhp.InputError` for a flow-only cycle.
        """
        (flat,), shape, _ = flat_inputs(t, names=("t",))
        out = self._core.pressure(flat)
        if out is None:
            raise InputError(f"cycle '{self.name}' gives no pressures (a flow-only cycle)")
        return out.reshape(shape)

    def scaled(self, factor: float) -> Cycle:
        """The same cycle with every flow times `factor` (> 0), pressures unchanged: a
        machine's cycle put on a pump family of another size."""
        factor = real(factor, "factor")
        try:
            core = self._core.scaled(factor)
        except InputError as exc:
            raise InputError(f"cycle '{self.name}': {exc}") from exc
        return Cycle._from_core(core, f"{self.name}×{factor:g}")

    def instants(self, period: float) -> NDArray[np.float64]:
        """The control instants ``start + k·period`` before the end, s."""
        return self._core.instants(float(period))

    def frame(self) -> pl.DataFrame:
        """The cycle as a table: ``t_s``, ``flow_lpm`` and, with pressures,
        ``pressure_mpa`` (the form :func:`read` takes)."""
        columns: dict[str, NDArray[np.float64]] = {
            "t_s": self.times,
            "flow_lpm": self.flows / M3S_PER_LPM,
        }
        if self.pressures is not None:
            columns["pressure_mpa"] = self.pressures / 1e6
        return pl.DataFrame(columns)


def _rebuild(
    times: NDArray[np.float64],
    flows: NDArray[np.float64],
    interpolation: Literal["step", "linear"],
    name: str,
    pressures: NDArray[np.float64] | None,
) -> Cycle:
    return Cycle(times, flows, interpolation, name, pressures=pressures)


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


def _unit_columns(quantity: str) -> dict[str, float]:
    """The unit-named columns map files accept for `quantity`, with factors to SI."""
    from dhp.maps.columns import UNITS

    return {name: factor for name, (q, factor) in UNITS.items() if q == quantity}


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
    """A cycle from CSV/Parquet: a ``t_s`` column, one flow column and optionally one
    pressure column, each named with its unit as map files are: ``flow_lpm``,
    ``flow_m3s`` or ``flow_gpm``; ``pressure_mpa``, ``pressure_bar``, ``pressure_kpa``,
    ``pressure_pa`` or ``pressure_psi`` (the pump pressure each flow is wanted at).

    Files as they come are read as :func:`dhp.maps.read` reads them (see
    :mod:`dhp._tables`): ``columns=`` maps the file's own headers to these names
    (``{"Time [s]": "t_s", "Q [l/min]": "flow_lpm"}``), lines above the header are
    skipped (found, or ``skip_rows=``), ``;``-separated files with decimal commas are
    recognised (or ``separator=``, ``decimal=``), ``encoding=`` reads other encodings.
    Raises :class:`dhp.InputError` naming the file (line, row and column) for anything
    it cannot read (text, empty cells, non-finite or negative values, times that do not
    increase), FileNotFoundError for a missing file.
    """
    path = Path(path)
    flow_units = _unit_columns("flow")
    pressure_units = _unit_columns("pressure")
    schema = _tables.Schema(
        names=frozenset({"t_s", *flow_units, *pressure_units}),
        error=InputError,
        example="t_s, flow_lpm, pressure_mpa",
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
    flow_cols = [c for c in names if c in flow_units]
    pressure_cols = [c for c in names if c in pressure_units]
    if not flow_cols:
        raise table.fail(f"no flow column ({', '.join(flow_units)})")
    for kind, found in (("flow", flow_cols), ("pressure", pressure_cols)):
        if len(found) > 1:
            raise table.fail(
                f"{len(found)} {kind} columns ({', '.join(table.header(c) for c in found)}); "
                f"a cycle has one"
            )
    known = {"t_s", *flow_cols, *pressure_cols}
    unknown = [c for c in names if c not in known]
    if unknown:
        guesses = [_tables.suggest(table.headers[c], schema.names) for c in unknown]
        hint = "".join(
            f" ({table.header(c)}: did you mean {g}?)"
            for c, g in zip(unknown, guesses, strict=True)
            if g and g not in names
        )
        raise table.fail(
            f"unknown column(s) {', '.join(table.header(c) for c in unknown)}; a cycle has "
            f"t_s, one flow column and optionally one pressure column{hint}"
        )
    t = table.numbers("t_s", required=True)
    q = table.numbers(flow_cols[0], required=True) * flow_units[flow_cols[0]]
    p = None
    if pressure_cols:
        col = pressure_cols[0]
        p = table.numbers(col, required=True)
        negative = np.flatnonzero(p < 0)
        if negative.size:
            row = int(negative[0]) + 1
            raise table.fail(f"{p[row - 1]:g} is negative: a pump pressure is >= 0", row, col)
        p = p * pressure_units[col]
    for col, values in (("t_s", t), (flow_cols[0], q)):
        bad = np.flatnonzero(values < 0)
        if bad.size:
            row = int(bad[0]) + 1
            raise table.fail(f"{values[row - 1]:g} is negative", row, col)
    steps = np.flatnonzero(np.diff(t) <= 0)
    if steps.size:
        row = int(steps[0]) + 2
        raise table.fail(
            f"time {t[row - 1]:g} s does not increase (it follows {t[row - 2]:g} s)", row, "t_s"
        )
    try:
        return Cycle(t, q, interpolation, name=path.stem, pressures=p)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from exc
