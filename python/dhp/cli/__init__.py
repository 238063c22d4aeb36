"""The ``dhp`` command line.

    dhp --version
    dhp study [--out DIR] [--pressures MPA ...] [--cycle FILE] [--units NAME_OR_FILE ...]
              [--vdp NAME_OR_FILE] [--speed-range LO HI] [--quasi-static] [--quiet]
              [--cycle-separator SEP] [--cycle-decimal {.,,}] [--cycle-skip-rows N]
              [--cycle-encoding NAME] [--cycle-column HEADER=NAME ...]
    dhp sweep CONFIG.toml [--out DIR] [--dask ADDRESS|local] [--chunk-size N] [--verify K]
              [--quiet]
    dhp maps [FILE ...] [--out DIR] [--displacement CC_REV] [--separator SEP]
             [--decimal {.,,}] [--skip-rows N] [--encoding NAME] [--column HEADER=NAME ...]
    dhp point Q P [--units NAME_OR_FILE ...] [--vdp NAME_OR_FILE] [--speed-range LO HI]
    dhp export table [--units NAME_OR_FILE ...] [--speed-range LO HI] [--out DIR]
              [--format {csv,parquet,c,st} ...] [--prefix NAME] [--flow-points N]
              [--pressure-points N] [--flow-resolution Q] [--max-flow Q]
              [--pressures LO HI] [--switch-margin M]
    dhp export fmu [--units NAME_OR_FILE ...] [--speed-range LO HI] [--vdp NAME_OR_FILE]
              [--out FILE] [--load-pressure P] [--switch-margin M]

Quantities on the command line take an optional unit suffix: flows ``6`` or ``6lpm``
(L/min, the default), ``1e-4m3s``; pressures ``10`` or ``10mpa`` (MPa, the default),
``100bar``, ``1e7pa``. The file options (separator, decimal mark, lines above the
header, encoding, a column mapping) make one :class:`dhp.FileFormat`
(:func:`dhp.cli.common.file_format`), passed to :func:`dhp.maps.read` and
:func:`dhp.cycles.read`; a sweep's cycle file takes the same keys in its ``[cycle]``
table (:mod:`dhp.sweep.config`).

A bad argument, configuration, data file or output folder prints one line,
``dhp <command>: <what is wrong>``, on stderr and exits with status 2 (for a sweep
configuration ``dhp sweep: <file>: <message>``); the functions underneath raise
:class:`dhp.InputError` (or another :class:`dhp.DhpError`), never ``SystemExit``.
Ctrl-C ends any command with ``dhp <command>: interrupted`` and status 130; an
interrupted sweep says the command that resumes it. A sweep first prints how many
designs and loads it will score and how long that should take (timed on a sample), then
its progress; ``--quiet`` keeps both to itself. When the reader of the output goes away
(``dhp point 6 10 | head -1``) a command stops without a message, status 141 (128 +
SIGPIPE, as a shell reports any program a broken pipe ended).

The package holds one module per command (:mod:`dhp.cli.study`, :mod:`dhp.cli.sweep`,
:mod:`dhp.cli.maps`, :mod:`dhp.cli.point`, :mod:`dhp.cli.export`) and what they share
(:mod:`dhp.cli.common`); :func:`main` and the parser are here.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Mapping, Sequence
from typing import Any, TextIO, cast

from dhp import units as u
from dhp._dhp import ControlSettings, DhpError
from dhp.cli.common import (
    FLOW,
    PRESSURE,
    add_dialect_options,
    add_pump_options,
    check_output_folder,
    quantity,
    read_drive,
    read_fixed_unit,
)
from dhp.cli.export import cmd_export_fmu, cmd_export_table
from dhp.cli.maps import cmd_maps
from dhp.cli.point import cmd_point
from dhp.cli.study import cmd_study
from dhp.cli.sweep import CHUNK_SIZE, Interrupted, cmd_sweep
from dhp.sweep import config as sweep_config

__all__ = [
    "EXIT_PIPE_CLOSED",
    "build_parser",
    "check_output_folder",
    "cmd_export_fmu",
    "cmd_export_table",
    "cmd_maps",
    "cmd_point",
    "cmd_study",
    "cmd_sweep",
    "main",
    "read_drive",
    "read_fixed_unit",
]


def _designs_from(config: Mapping[str, Any], source: str) -> list[tuple[float, ...]]:
    """The designs a sweep configuration's ``[designs]`` table names (see
    :func:`dhp.sweep.config.designs`)."""
    return sweep_config.designs(config, source)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``dhp`` and its subcommands."""
    from dhp._dhp import __version__

    parser = argparse.ArgumentParser(
        prog="dhp", description="Digital hydraulic pump design toolkit"
    )
    parser.add_argument("--version", action="version", version=f"dhp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    study = sub.add_parser("study", help="the paper's study end to end: tables, figures, report")
    study.add_argument("--out", default="dhp-study", help="output folder (default ./dhp-study)")
    study.add_argument(
        "--pressures",
        dest="load_pressures",
        nargs="+",
        type=float,
        default=None,
        metavar="MPA",
        help="relief-valve load pressures, MPa (default 10 20; not for a cycle with pressures)",
    )
    study.add_argument(
        "--cycle",
        default=None,
        help="duty cycle file (t_s, flow_lpm; with a pressure column, e.g. pressure_bar, "
        "the pumps run on the cycle's own pressures against a load-sensing load)",
    )
    study.add_argument(
        "--cycle-scale",
        type=float,
        default=None,
        metavar="FACTOR",
        help="multiply the cycle's flow by FACTOR (a machine's cycle on the catalog's pumps: "
        "0.25 for one four times their size)",
    )
    study.add_argument("--vdp", default="a10vo-28", help="the variable unit of the baseline")
    study.add_argument(
        "--drives",
        nargs="+",
        default=None,
        metavar="NAME_OR_FILE",
        help="the DHP's variable-speed drives for the wire-to-oil rows (catalog names or "
        "drive map files; default im-ie3-7.5-vfd pm-servo-7-inverter)",
    )
    study.add_argument(
        "--vdp-motor",
        default=None,
        metavar="NAME_OR_FILE",
        help="the VDP's fixed-speed motor (default im-ie3-7.5-6p-grid: it turns the VDP at "
        "its own rated speed)",
    )
    study.add_argument(
        "--no-drives", action="store_true", help="skip the wire-to-oil rows (ideal sources only)"
    )
    add_pump_options(study)
    study.add_argument(
        "--quasi-static",
        action="store_true",
        help="skip the plant: the static engine along the cycle (fast look)",
    )
    study.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    add_dialect_options(study, "cycle-", "the --cycle file", "Time [s]=t_s")
    study.set_defaults(run=cmd_study)

    sw = sub.add_parser("sweep", help="score many designs over a cycle (TOML config)")
    sw.add_argument("config", help="sweep configuration, e.g. examples/sweep.toml")
    sw.add_argument("--out", default="sweep-results", help="folder of Parquet chunks (resumable)")
    sw.add_argument(
        "--dask",
        default=None,
        metavar="ADDRESS",
        help="run on a Dask cluster: a scheduler address, or 'local' for a "
        "LocalCluster on this machine",
    )
    sw.add_argument(
        "--chunk-size",
        type=int,
        default=CHUNK_SIZE,
        help=f"designs per task and per Parquet chunk (default {CHUNK_SIZE})",
    )
    sw.add_argument(
        "--verify",
        type=int,
        default=0,
        metavar="K",
        help="re-run the K best designs through the full plant",
    )
    sw.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="no design count, time estimate or progress on stderr",
    )
    sw.set_defaults(run=cmd_sweep)

    maps = sub.add_parser("maps", help="efficiency maps of pump data files (default: the catalog)")
    maps.add_argument("files", nargs="*", help="CSV/Parquet data files or catalog names")
    maps.add_argument("--out", default="dhp-maps", help="folder for maps.csv and figures")
    maps.add_argument(
        "--displacement",
        type=float,
        default=None,
        help="displacement in cm³/rev, for files without a displacement column",
    )
    add_dialect_options(maps, "", "each data file", "Speed [rpm]=speed_rpm")
    maps.set_defaults(run=cmd_maps)

    point = sub.add_parser("point", help="candidates for one demand (flow, pressure)")
    point.add_argument(
        "flow",
        type=lambda t: quantity(t, FLOW, "flow"),
        help="demanded flow, e.g. 6 or 6lpm or 1e-4m3s",
    )
    point.add_argument(
        "pressure",
        type=lambda t: quantity(t, PRESSURE, "pressure"),
        help="load pressure, e.g. 10 or 10mpa or 100bar",
    )
    add_pump_options(point)
    point.add_argument(
        "--vdp", default=None, help="evaluate this variable unit at 1050 rpm instead"
    )
    point.set_defaults(run=cmd_point)

    export = sub.add_parser(
        "export", help="results out of Python: the pump as an FMU, the controller as a table"
    )
    what = export.add_subparsers(dest="export_what", required=True)
    tbl = what.add_parser(
        "table",
        help="the digital pump's controller as a lookup table (CSV, Parquet, C, ST)",
        description="The best combination and speed over a (flow, pressure) grid, finer "
        "where the choice changes, with the switching margin's bands (dhp.export).",
    )
    add_pump_options(tbl)
    tbl.add_argument("--out", default="dhp-table", help="output folder (default ./dhp-table)")
    tbl.add_argument(
        "--format",
        nargs="+",
        choices=["csv", "parquet", "c", "st"],
        default=["csv"],
        help="csv, parquet (each with a .json sidecar), c (a header), st (IEC 61131-3 "
        "Structured Text); several at once allowed (default csv)",
    )
    tbl.add_argument(
        "--prefix", default="dhp_table", help="file names and C/ST identifiers (default dhp_table)"
    )
    tbl.add_argument(
        "--flow-points", type=int, default=61, help="uniform flow nodes before refinement"
    )
    tbl.add_argument("--pressure-points", type=int, default=26, help="pressure nodes")
    tbl.add_argument(
        "--flow-resolution",
        type=lambda t: quantity(t, FLOW, "flow"),
        default=u.lpm(0.02),
        help="node spacing around a change of combination (default 0.02 L/min)",
    )
    tbl.add_argument(
        "--max-flow",
        type=lambda t: quantity(t, FLOW, "flow"),
        default=None,
        help="top of the flow axis (default 5 %% above the pump's most)",
    )
    tbl.add_argument(
        "--pressures",
        nargs=2,
        type=lambda t: quantity(t, PRESSURE, "pressure"),
        default=None,
        metavar=("LO", "HI"),
        help="pressure axis (default 0 to the highest the maps cover), MPa unless suffixed",
    )
    tbl.add_argument(
        "--switch-margin",
        type=float,
        default=None,
        help="the controller's switching margin, share of shaft power (default "
        f"{ControlSettings().switch_margin:g})",
    )
    tbl.set_defaults(run=cmd_export_table)
    fmu = what.add_parser(
        "fmu",
        help="the pump as an FMI 3.0 co-simulation FMU (compiled plant, no Python needed)",
        description="The digital pump (and with --vdp the variable pump as the alternative "
        "its variable_pump parameter selects) in its test circuit, for any FMI 3.0 tool "
        "(dhp.export.fmu).",
    )
    add_pump_options(fmu)
    fmu.add_argument(
        "--vdp", default=None, help="carry this variable unit at 1050 rpm as the alternative"
    )
    fmu.add_argument(
        "--out", default="dhp-pump.fmu", help="the FMU to write (default ./dhp-pump.fmu)"
    )
    fmu.add_argument(
        "--load-pressure",
        type=lambda t: quantity(t, PRESSURE, "pressure"),
        default=10e6,
        help="the load_pressure input's start: the relief setting (default 10 MPa)",
    )
    fmu.add_argument(
        "--switch-margin",
        type=float,
        default=None,
        help="the switch_margin parameter's default, share of shaft power (default "
        f"{ControlSettings().switch_margin:g})",
    )
    fmu.set_defaults(run=cmd_export_fmu)
    return parser


def _os_message(exc: OSError) -> str:
    """An OSError as one line: the file and what the system said."""
    what = exc.strerror or str(exc)
    return f"{exc.filename}: {what}" if exc.filename else what


#: The exit status when the reader of the output went away (128 + SIGPIPE, as a shell
#: reports a command a broken pipe ended).
EXIT_PIPE_CLOSED = 141


class _OutputClosed(Exception):
    """Whoever read the command's output went away (``dhp point 6 10 | head -1``)."""


class _Watched:
    """`stream` (stdout or stderr) with a broken pipe on writing it raised as
    :class:`_OutputClosed`, so that one elsewhere (a worker's connection) stays an
    error; everything else is the stream's."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            raise _OutputClosed from None

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise _OutputClosed from None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _discard(streams: Sequence[TextIO]) -> None:
    """Point the file descriptors of `streams` at the null device, so what is still
    buffered for a closed pipe goes nowhere at exit instead of raising there."""
    for stream in streams:
        try:
            fd = stream.fileno()
        except (AttributeError, OSError, ValueError):
            continue  # not a file (captured in tests): nothing is flushed at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, fd)
        finally:
            os.close(devnull)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line. Returns 0 on success; 2 when an argument, a configuration,
    a data file or the output folder is wrong, with one line ``dhp <command>: <message>``
    on stderr; 130 on Ctrl-C, with ``dhp <command>: interrupted`` (and, for a sweep, the
    command that resumes it); 141, silently, when the reader of the output went away
    (``dhp point 6 10 | head -1``)."""
    streams = (sys.stdout, sys.stderr)
    sys.stdout, sys.stderr = (cast(TextIO, _Watched(s)) for s in streams)
    try:
        code = _run(argv)
        sys.stdout.flush()  # here, not at exit, so a closed pipe is seen as one
        return code
    except _OutputClosed:
        _discard(streams)
        return EXIT_PIPE_CLOSED
    finally:
        sys.stdout, sys.stderr = streams


def _run(argv: Sequence[str] | None) -> int:
    """:func:`main` with its output streams watched."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit:
        sys.stdout.flush()  # --help, --version: a closed pipe is seen here too
        raise
    command = f"dhp {args.command}"
    try:
        return int(args.run(args))
    except KeyboardInterrupt as exc:
        detail = f"; {exc}" if isinstance(exc, Interrupted) and str(exc) else ""
        print(f"{command}: interrupted{detail}", file=sys.stderr, flush=True)
        return 130
    except DhpError as exc:
        print(f"{command}: {' '.join(str(exc).splitlines())}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{command}: {_os_message(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
