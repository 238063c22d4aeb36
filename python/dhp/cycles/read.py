"""Reading a user's duty cycle from CSV or Parquet (through :mod:`dhp._lib.tables`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np

from dhp._dhp import InputError
from dhp._lib import tables
from dhp._lib.fileformat import FileFormat, file_format
from dhp._lib.settings import reject_unknown
from dhp.cycles.cycle import Cycle

__all__ = ["read"]


def _unit_columns(quantity: str) -> dict[str, float]:
    """The unit-named columns map files accept for `quantity`, with factors to SI."""
    from dhp.maps.columns import UNITS

    return {name: factor for name, (q, factor) in UNITS.items() if q == quantity}


def read(
    path: str | Path,
    interpolation: Literal["step", "linear"] = "step",
    *,
    format: FileFormat | None = None,
    **deprecated: Any,
) -> Cycle:
    """A cycle from CSV/Parquet: a ``t_s`` column, one flow column and optionally one
    pressure column, each named with its unit as map files are: ``flow_lpm``,
    ``flow_m3s`` or ``flow_gpm``; ``pressure_mpa``, ``pressure_bar``, ``pressure_kpa``,
    ``pressure_pa`` or ``pressure_psi`` (the pump pressure each flow is wanted at).

    Files as they come are read as :func:`dhp.maps.read` reads them (see
    :mod:`dhp._lib.tables`), with `format` (a :class:`dhp.FileFormat`) saying what is
    not found from the file: its ``columns`` map the file's own headers to these names
    (``dhp.FileFormat(columns={"Time [s]": "t_s", "Q [l/min]": "flow_lpm"})``), lines
    above the header are skipped (found, or ``skip_rows``), ``;``-separated files with
    decimal commas are recognised (or ``separator``, ``decimal``), ``encoding`` reads
    other encodings. Raises :class:`dhp.InputError` naming the file (line, row and
    column) for anything it cannot read (text, empty cells, non-finite or negative
    values, times that do not increase), FileNotFoundError for a missing file.

    The keywords ``columns``, ``skip_rows``, ``separator``, ``decimal`` and ``encoding``
    (now in `format`) still work for this release, with a :class:`DeprecationWarning`.
    """
    path = Path(path)
    fmt = file_format(format, deprecated, "dhp.cycles.read", source=str(path), error=InputError)
    reject_unknown(deprecated, "read")
    flow_units = _unit_columns("flow")
    pressure_units = _unit_columns("pressure")
    schema = tables.Schema(
        names=frozenset({"t_s", *flow_units, *pressure_units}),
        error=InputError,
        example="t_s, flow_lpm, pressure_mpa",
    )
    table = tables.load(path, schema, fmt)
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

        def hint_for(column: str) -> str | None:
            # A quantity without its unit: say which units there are, as map files do.
            stem = column.split("_")[0]
            if stem in ("flow", "pressure") and column not in schema.names:
                from dhp.maps.columns import QUANTITY_HINT

                return f"cannot tell the unit: name it {QUANTITY_HINT[stem]}"
            guess = tables.suggest(table.headers[column], schema.names)
            return f"did you mean {guess}?" if guess and guess not in names else None

        hint = "".join(
            f" ({table.header(c)}: {h})" for c in unknown if (h := hint_for(c)) is not None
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


# Actuator traces ----------------------------------------------------------------------
