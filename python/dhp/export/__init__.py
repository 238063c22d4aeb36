"""Results out of Python: the pump as an FMU, the controller as a lookup table.

:func:`fmu` writes the pump as an FMI 3.0 co-simulation FMU whose binary is the
compiled plant (:mod:`dhp.export.fmi`): any FMI tool runs it, with no Python there.

:func:`table` builds a :class:`ControllerTable` for a digital pump from the compiled
engine and writes it as CSV or Parquet (:mod:`dhp.export.files`), a C header
(:mod:`dhp.export.c_header`) or IEC 61131-3 Structured Text
(:mod:`dhp.export.structured_text`); :func:`read_table` reads a CSV/Parquet export back.
The grid is :mod:`dhp.export.grid`'s; the lookup rule, what happens outside the grid
and the units are :mod:`dhp.export.lookup`'s.

>>> import dhp
>>> pump = dhp.DigitalPump([dhp.catalog.load(n) for n in ("azpw-4", "azpw-8")])
>>> t = dhp.export.table(pump, pressure_points=3)
>>> command = t.lookup(dhp.units.lpm(10), dhp.units.mpa(10))
>>> int(command.combination[0]), int(command.flags[0])  # both units, inside the grid
(3, 0)
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from dhp._dhp import ControlSettings, InputError
from dhp._lib.settings import control_settings, reject_unknown
from dhp.export import c_header, files, structured_text
from dhp.export.fmi import fmu
from dhp.export.grid import DEFAULT_FLOW_RESOLUTION, MAX_NODES, build
from dhp.export.lookup import Command, ControllerTable
from dhp.pump import DigitalPump

__all__ = [
    "FORMATS",
    "Command",
    "ControllerTable",
    "fmu",
    "read_table",
    "table",
    "write",
]

#: The formats :func:`write` knows, with the file each writes.
FORMATS = {"csv": "{}.csv", "parquet": "{}.parquet", "c": "{}.h", "st": "{}.st"}


def _formats(formats: str | Sequence[str]) -> list[str]:
    chosen = [formats] if isinstance(formats, str) else list(formats)
    for f in chosen:
        if f not in FORMATS:
            raise InputError(f"format: '{f}' is not one of {', '.join(FORMATS)}")
    if not chosen:
        raise InputError(f"format: at least one of {', '.join(FORMATS)}")
    return chosen


def write(
    table: ControllerTable,
    out: str | Path,
    formats: str | Sequence[str] = "csv",
    *,
    prefix: str = "dhp_table",
) -> list[Path]:
    """Write `table` into the folder `out` (made if missing) in each of `formats`
    (:data:`FORMATS`), files named after `prefix` (also the C identifiers' prefix and,
    with ``FB_``, the function block's name). Returns the files written.

    Raises :class:`dhp.InputError` for an unknown format, a bad prefix or an `out` that
    is a file.
    """
    chosen = _formats(formats)
    c_header.check_prefix(prefix)
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"out: {folder} is a file, not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for f in chosen:
        path = folder / FORMATS[f].format(prefix)
        if f == "csv":
            files.frame(table).write_csv(path)
        elif f == "parquet":
            files.frame(table).write_parquet(path)
        elif f == "c":
            path.write_text(c_header.render(table, prefix), encoding="utf-8")
        else:
            path.write_text(structured_text.render(table, prefix), encoding="utf-8")
        written.append(path)
        if f in ("csv", "parquet"):
            side = path.with_suffix(files.SIDECAR)
            side.write_text(json.dumps(files.metadata(table), indent=2), encoding="utf-8")
            if side not in written:
                written.append(side)
    return written


def table(
    pump: DigitalPump,
    out: str | Path | None = None,
    *,
    formats: str | Sequence[str] = "csv",
    prefix: str = "dhp_table",
    flow_range: tuple[float, float] | None = None,
    pressure_range: tuple[float, float] | None = None,
    flow_points: int = 61,
    pressure_points: int = 26,
    flow_resolution: float = DEFAULT_FLOW_RESOLUTION,
    control: ControlSettings | None = None,
    max_nodes: int = MAX_NODES,
    **deprecated: Any,
) -> ControllerTable:
    """The controller table of `pump` (:func:`dhp.export.grid.build` takes the grid
    settings: flows in m³/s, pressures in Pa, and the controller's settings whose
    switching margin the table's bands carry), written into the folder `out` in
    `formats` when `out` is given (:func:`write`). The formats are checked before the
    table is built. The keyword ``switch_margin`` still works for this release, with a
    :class:`DeprecationWarning`."""
    control = control_settings(control, deprecated, "dhp.export.table")
    reject_unknown(deprecated, "table")
    if out is not None:
        _formats(formats)
        c_header.check_prefix(prefix)
        if Path(out).exists() and not Path(out).is_dir():
            raise InputError(f"out: {out} is a file, not a folder")
    result = build(
        pump,
        flow_range=flow_range,
        pressure_range=pressure_range,
        flow_points=flow_points,
        pressure_points=pressure_points,
        flow_resolution=flow_resolution,
        control=control,
        max_nodes=max_nodes,
    )
    if out is not None:
        write(result, out, formats, prefix=prefix)
    return result


def read_table(path: str | Path) -> ControllerTable:
    """A CSV or Parquet table :func:`write` wrote (see :func:`dhp.export.files.read`)."""
    return files.read(path)
