"""What the commands share: quantities with unit suffixes, units and drives by name or
file, the file-dialect and pump options, output folders checked at the door.
"""

from __future__ import annotations

import argparse
import os
import re
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dhp import units as u
from dhp._dhp import InputError
from dhp._lib.fileformat import FileFormat
from dhp.pump.digital import DEFAULT_SPEED_RANGE

if TYPE_CHECKING:
    from dhp.drives import Drive
    from dhp.pump.unit import FixedUnit, VariableUnit

__all__ = [
    "FILE_FLAGS",
    "FLOW",
    "PRESSURE",
    "add_dialect_options",
    "add_pump_options",
    "check_output_folder",
    "column",
    "file_flags",
    "file_format",
    "load_unit",
    "quantity",
    "read_drive",
    "read_fixed_unit",
    "read_variable_unit",
    "separator",
]


FLOW = {"lpm": u.M3S_PER_LPM, "m3s": 1.0, "": u.M3S_PER_LPM}
PRESSURE = {"mpa": 1e6, "bar": 1e5, "pa": 1.0, "kpa": 1e3, "": 1e6}


def quantity(text: str, table: dict[str, float], what: str) -> float:
    """`text` (a number with an optional unit suffix from `table`) in SI units."""
    match = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([a-zA-Z0-9]*)\s*", text)
    if not match or match.group(2).lower() not in table:
        raise argparse.ArgumentTypeError(
            f"{what} '{text}': a number with an optional unit ({', '.join(k for k in table if k)})"
        )
    try:
        value = float(match.group(1))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what} '{text}' is not a number") from None
    return value * table[match.group(2).lower()]


def load_unit(
    spec: str, displacement_cc: float | None = None, format: FileFormat | None = None
) -> FixedUnit | VariableUnit:
    """A catalog unit by name, or a unit read from a data file (written as `format` says,
    :func:`file_format`)."""
    from dhp import catalog, maps

    if spec in catalog.names():
        return catalog.load(spec)
    path = Path(spec)
    if not path.exists():
        raise InputError(
            f"'{spec}' is neither a catalog unit ({', '.join(catalog.names())}) nor a file"
        )
    d = None if displacement_cc is None else u.cc_per_rev(displacement_cc)
    return maps.read(path, displacement=d, format=format)


# --- output folders, file dialects, progress ---------------------------------------------


def check_output_folder(out: str | Path) -> Path:
    """`out` as a folder a command can write into, checked before any work: an existing
    folder we may write in, or a path whose nearest existing parent is such a folder
    (nothing is created here but a probe file, removed at once).

    Raises :class:`dhp.InputError` (``--out <path>: ...``): a file where the folder
    should be, a file among its parents, or a folder that cannot be written.
    """
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InputError(f"--out {out}: is a file, not a folder")
    existing = path
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"--out {out}: {existing} is a file, so no folder can be made inside it")
    try:
        handle, probe = tempfile.mkstemp(prefix=".dhp-probe-", dir=existing)
        os.close(handle)
        os.unlink(probe)
    except OSError as exc:
        where = "the folder" if existing == path else f"its parent {existing}"
        raise InputError(
            f"--out {out}: {where} cannot be written ({exc.strerror or exc})"
        ) from None
    return path


def separator(text: str) -> str:
    """A field separator from the command line (``tab`` or ``\\t`` for a tab)."""
    return "\t" if text in ("tab", "\\t", "TAB") else text


def column(text: str) -> tuple[str, str | None]:
    """``HEADER=NAME`` (``HEADER=`` ignores the column)."""
    header, sep, name = text.rpartition("=")
    if not sep or not header:
        raise argparse.ArgumentTypeError(
            f"'{text}': HEADER=NAME, e.g. 'Speed [rpm]=speed_rpm' (HEADER= ignores a column)"
        )
    return header, (name.strip() or None)


def add_dialect_options(sub: argparse.ArgumentParser, prefix: str, what: str, example: str) -> None:
    """The fields of the :class:`dhp.FileFormat` that :func:`dhp.maps.read` and
    :func:`dhp.cycles.read` take, as ``--<prefix>separator`` etc. (`example`: a
    ``HEADER=NAME`` for the help); :func:`file_format` builds it from them."""
    group = sub.add_argument_group(f"{what} as it comes (passed to the reader)")
    group.add_argument(
        f"--{prefix}separator",
        type=separator,
        default=None,
        metavar="SEP",
        help="CSV field separator (default: ',', or ';'/tab when the header uses it); "
        "'tab' for a tab",
    )
    group.add_argument(
        f"--{prefix}decimal",
        choices=[".", ","],
        default=None,
        help="decimal mark (default: ',' where a ';'/tab file writes numbers with commas)",
    )
    group.add_argument(
        f"--{prefix}skip-rows",
        type=int,
        default=None,
        metavar="N",
        help="lines above the header (default: found, the first line naming a dhp column)",
    )
    group.add_argument(
        f"--{prefix}encoding",
        default=None,
        metavar="NAME",
        help="text encoding (default utf-8; cp1252 for an old Excel export)",
    )
    group.add_argument(
        f"--{prefix}column",
        type=column,
        action="append",
        default=None,
        metavar="HEADER=NAME",
        help=f"map a header of the file to a dhp name, e.g. '{example}' "
        "(repeat for more; 'HEADER=' ignores the column)",
    )


#: The field of :class:`dhp.FileFormat` each file option sets -> the option's flag.
FILE_FLAGS = {
    "separator": "separator",
    "decimal": "decimal",
    "skip_rows": "skip-rows",
    "encoding": "encoding",
    "columns": "column",
}


def _file_options(args: argparse.Namespace, prefix: str) -> dict[str, Any]:
    """The file options given on the command line, by their FileFormat field."""
    key = prefix.replace("-", "_")
    options: dict[str, Any] = {
        name: getattr(args, key + name)
        for name in ("separator", "decimal", "skip_rows", "encoding")
        if getattr(args, key + name) is not None
    }
    pairs = getattr(args, key + "column")
    if pairs:
        options["columns"] = dict(pairs)
    return options


def file_flags(args: argparse.Namespace, prefix: str = "") -> list[str]:
    """The file options given on the command line, as their flags
    (``--cycle-skip-rows``)."""
    return [f"--{prefix}{FILE_FLAGS[name]}" for name in _file_options(args, prefix)]


def file_format(args: argparse.Namespace, prefix: str = "") -> FileFormat:
    """The file options given on the command line as the one :class:`dhp.FileFormat`
    the readers take (the fields not given are found from the file); a bad value is a
    :class:`dhp.InputError` naming its flag."""
    format = FileFormat()
    for name, value in _file_options(args, prefix).items():
        try:
            format = format.replace(**{name: value})
        except InputError as exc:
            raise InputError(f"--{prefix}{FILE_FLAGS[name]}: {exc}") from None
    return format


def read_fixed_unit(spec: str) -> FixedUnit:
    """A fixed-displacement unit from the catalog by name, or read from a map file (as
    every command reads ``--units``); a variable unit is refused, naming it."""
    from dhp.pump.unit import FixedUnit

    unit = load_unit(spec)
    if not isinstance(unit, FixedUnit):
        raise InputError(f"'{spec}' is a variable-displacement unit; a fixed unit is needed here")
    return unit


def read_drive(spec: str) -> Drive:
    """A drive from the catalog by name, or read from a drive map file."""
    from dhp import drives

    if spec in drives.names():
        return drives.load(spec)
    if Path(spec).exists():
        return drives.read(spec)
    raise InputError(
        f"'{spec}' is neither a catalog drive ({', '.join(drives.names())}) nor a file"
    )


def read_variable_unit(spec: str) -> VariableUnit:
    """A variable unit by catalog name or data file."""
    from dhp.pump.unit import VariableUnit

    unit = load_unit(spec)
    if not isinstance(unit, VariableUnit):
        raise InputError(f"'{spec}' is a fixed unit; a variable-displacement unit is needed here")
    return unit


def add_pump_options(sub: argparse.ArgumentParser) -> None:
    """The digital pump's units and speed range, as `study` and `point` take them."""
    sub.add_argument(
        "--units",
        nargs="+",
        default=["azpw-4", "azpw-5.5", "azpw-8"],
        help="the digital pump's units: catalog names or files",
    )
    sub.add_argument(
        "--speed-range",
        nargs=2,
        type=float,
        default=tuple(u.to_rpm(v) for v in DEFAULT_SPEED_RANGE),
        metavar=("LO", "HI"),
        help="shaft speed range, rpm (default "
        + "–".join(f"{u.to_rpm(v):g}" for v in DEFAULT_SPEED_RANGE)
        + ")",
    )
