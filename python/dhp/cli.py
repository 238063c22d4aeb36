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
header, encoding, a column mapping) go straight to :func:`dhp.maps.read` and
:func:`dhp.cycles.read`; a sweep's cycle file takes the same keys in its ``[cycle]``
table (:mod:`dhp._config`).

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
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO, cast

import polars as pl

from dhp import _config
from dhp import units as u
from dhp._cli_sweep import CHUNK_SIZE, Interrupted, cmd_sweep
from dhp._dhp import ControlSettings, DhpError, InputError

if TYPE_CHECKING:
    from dhp import FixedUnit, OperatingPoint, VariableUnit
    from dhp.drives import Drive

_FLOW = {"lpm": u.M3S_PER_LPM, "m3s": 1.0, "": u.M3S_PER_LPM}
_PRESSURE = {"mpa": 1e6, "bar": 1e5, "pa": 1.0, "kpa": 1e3, "": 1e6}


def _quantity(text: str, table: dict[str, float], what: str) -> float:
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


def _load_unit(
    spec: str, displacement_cc: float | None = None, **options: Any
) -> FixedUnit | VariableUnit:
    """A catalog unit by name, or a unit read from a data file (`options`: the file's
    dialect, as :func:`dhp.maps.read` takes it)."""
    from dhp import catalog, maps

    if spec in catalog.names():
        return catalog.load(spec)
    path = Path(spec)
    if not path.exists():
        raise InputError(
            f"'{spec}' is neither a catalog unit ({', '.join(catalog.names())}) nor a file"
        )
    d = None if displacement_cc is None else u.cc_per_rev(displacement_cc)
    return maps.read(path, displacement=d, **options)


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


def _separator(text: str) -> str:
    """A field separator from the command line (``tab`` or ``\\t`` for a tab)."""
    return "\t" if text in ("tab", "\\t", "TAB") else text


def _column(text: str) -> tuple[str, str | None]:
    """``HEADER=NAME`` (``HEADER=`` ignores the column)."""
    header, sep, name = text.rpartition("=")
    if not sep or not header:
        raise argparse.ArgumentTypeError(
            f"'{text}': HEADER=NAME, e.g. 'Speed [rpm]=speed_rpm' (HEADER= ignores a column)"
        )
    return header, (name.strip() or None)


def _add_dialect_options(
    sub: argparse.ArgumentParser, prefix: str, what: str, example: str
) -> None:
    """The file options :func:`dhp.maps.read` and :func:`dhp.cycles.read` take, as
    ``--<prefix>separator`` etc. (`example`: a ``HEADER=NAME`` for the help)."""
    group = sub.add_argument_group(f"{what} as it comes (passed to the reader)")
    group.add_argument(
        f"--{prefix}separator",
        type=_separator,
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
        type=_column,
        action="append",
        default=None,
        metavar="HEADER=NAME",
        help=f"map a header of the file to a dhp name, e.g. '{example}' "
        "(repeat for more; 'HEADER=' ignores the column)",
    )


def _dialect(args: argparse.Namespace, prefix: str = "") -> dict[str, Any]:
    """The file options given on the command line, as the readers' keywords (only those
    given: the readers' own defaults stand for the rest)."""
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


def read_fixed_unit(spec: str) -> FixedUnit:
    """A fixed-displacement unit from the catalog by name, or read from a map file (as
    every command reads ``--units``); a variable unit is refused, naming it."""
    from dhp import FixedUnit

    unit = _load_unit(spec)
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


def _variable_unit(spec: str) -> VariableUnit:
    from dhp import VariableUnit

    unit = _load_unit(spec)
    if not isinstance(unit, VariableUnit):
        raise InputError(f"'{spec}' is a fixed unit; a variable-displacement unit is needed here")
    return unit


def _summary(unit: FixedUnit | VariableUnit) -> dict[str, object]:
    """One table row per map: ranges, best efficiency point within the data (the core's
    peak search), extrapolation."""
    from dhp import FixedUnit

    r = unit.report
    if r is None:
        raise InputError(f"{unit.name}: a unit read from a data file is needed (it has no report)")
    speeds = r.speed_data
    pressures = (max(r.pressure_data[0], 1.0), r.pressure_data[1])
    if isinstance(unit, FixedUnit):
        peak = unit.peak_efficiency(speeds, pressures)
        fraction = None
        displacement = u.to_cc_per_rev(unit.displacement)
    else:
        peak = unit.peak_efficiency(speeds, pressures, r.fraction_data)
        fraction = peak.displacement_fraction
        displacement = u.to_cc_per_rev(unit.max_displacement)
    best = {
        "best_eta_g": peak.eta_g,
        "at_rpm": float(u.to_rpm(peak.speed)),
        "at_bar": float(u.to_bar(peak.pressure)),
        "at_fraction": fraction,
    }
    return {
        "unit": unit.name,
        "kind": r.kind,
        "cc_rev": round(displacement, 3),
        "points": r.points,
        "rpm_min": round(u.to_rpm(r.speed_data[0])),
        "rpm_max": round(u.to_rpm(r.speed_data[1])),
        "bar_min": round(u.to_bar(r.pressure_data[0]), 1),
        "bar_max": round(u.to_bar(r.pressure_data[1]), 1),
        **{k: (round(v, 4) if isinstance(v, float) else v) for k, v in best.items()},
        "fit_flow_err_lpm": float(f"{u.to_lpm(r.flow_residual_max):.3g}"),
        "fit_torque_err_nm": float(f"{r.torque_residual_max:.3g}"),
        "extrapolated_nodes_pct": round(
            100 * max(r.leakage_extrapolated, r.torque_extrapolated), 1
        ),
    }


def cmd_maps(args: argparse.Namespace) -> int:
    """``dhp maps``: a summary row and an efficiency-map figure per data file."""
    import matplotlib

    matplotlib.use("Agg")
    from dhp import FixedUnit, catalog, plot

    out = check_output_folder(args.out)
    specs = args.files or catalog.names()
    options = _dialect(args)
    units = [_load_unit(s, args.displacement, **options) for s in specs]
    out.mkdir(parents=True, exist_ok=True)
    table = pl.DataFrame([_summary(unit) for unit in units])
    with pl.Config(tbl_rows=-1, tbl_cols=-1, tbl_width_chars=200, tbl_hide_dataframe_shape=True):
        print(table)
    table.write_csv(out / "maps.csv")
    for unit in units:
        fig = plot.unit_map(unit)
        fig.savefig(out / f"{unit.name}-map.png", dpi=110)
        if unit.report is not None:
            print(unit.report.describe())
    fixed = [unit for unit in units if isinstance(unit, FixedUnit)]
    if 1 < len(fixed) <= 6:
        plot.combination_efficiency(fixed).savefig(out / "combinations.png", dpi=110)
    print(f"wrote {out}/maps.csv and {len(units)} map figures")
    return 0


def cmd_point(args: argparse.Namespace) -> int:
    """``dhp point``: the candidates (or the VDP's setting) for one demand."""
    from dhp import DigitalPump, VariableDisplacementPump

    q, p = args.flow, args.pressure
    rows: list[dict[str, object]] = []
    if args.vdp:
        vdp = VariableDisplacementPump(_variable_unit(args.vdp))
        pt = vdp.best(q, p)
        rows.append(
            {
                "pump": f"VDP {vdp.unit.name}",
                "status": pt.status,
                "combination": "-",
                "fraction": pt.displacement_fraction,
                **_fields(pt),
            }
        )
    else:
        units = [read_fixed_unit(s) for s in args.units]
        lo, hi = (u.rpm(v) for v in args.speed_range)
        pump = DigitalPump(units, (lo, hi))
        points = pump.candidates(q, p) or [pump.best(q, p)]
        for rank, pt in enumerate(points, 1):
            combo = " + ".join(units[i].name for i in pt.combination) or "-"
            rows.append({"rank": rank, "status": pt.status, "combination": combo, **_fields(pt)})
    print(f"demand {u.to_lpm(q):.4g} L/min at {u.to_mpa(p):.4g} MPa")
    with pl.Config(
        tbl_rows=-1,
        tbl_cols=-1,
        tbl_width_chars=200,
        tbl_hide_dataframe_shape=True,
        float_precision=4,
    ):
        print(pl.DataFrame(rows))
    return 0


def _fields(pt: OperatingPoint) -> dict[str, float | None]:
    if not pt.served:
        return {
            "rpm": None,
            "eta_v": None,
            "eta_m": None,
            "eta_g": None,
            "torque_nm": None,
            "power_in_kw": None,
        }
    return {
        "rpm": round(u.to_rpm(pt.speed), 1),
        "eta_v": pt.eta_v,
        "eta_m": pt.eta_m,
        "eta_g": pt.eta_g,
        "torque_nm": pt.torque,
        "power_in_kw": pt.power_in / 1e3,
    }


def cmd_study(args: argparse.Namespace) -> int:
    """``dhp study``: the paper's study, its table printed and its files written."""
    import matplotlib

    matplotlib.use("Agg")
    from dhp import cycles, study

    check_output_folder(args.out)
    units = [read_fixed_unit(s) for s in args.units]
    vdp = _variable_unit(args.vdp)
    options = _dialect(args, "cycle-")
    if options and not args.cycle:
        flags = {"skip_rows": "skip-rows", "columns": "column"}
        raise InputError(
            f"{', '.join('--cycle-' + flags.get(k, k) for k in options)}: only with --cycle FILE"
        )
    cycle = cycles.read(args.cycle, **options) if args.cycle else None
    if args.cycle_scale is not None:
        if cycle is None:
            raise InputError("--cycle-scale: only with --cycle FILE")
        if not args.cycle_scale > 0:
            raise InputError(f"--cycle-scale: a factor > 0, got {args.cycle_scale:g}")
        cycle = cycle.scaled(args.cycle_scale)
    result = study.run(
        # The load pressures, Pa (None: the paper's 10 and 20 MPa, or the cycle's own).
        None if args.load_pressures is None else [u.mpa(p) for p in args.load_pressures],
        cycle=cycle,
        units=units,
        vdp=vdp,
        speed_range=(u.rpm(args.speed_range[0]), u.rpm(args.speed_range[1])),
        quasi_static=args.quasi_static,
        with_drives=not args.no_drives,
        drives=None if args.drives is None else [read_drive(spec) for spec in args.drives],
        vdp_motor=None if args.vdp_motor is None else read_drive(args.vdp_motor),
        progress=None if args.quiet else study.main_progress,
    )
    written = study.write(result, args.out)
    shown = result.table.select(
        "pump",
        "load",
        "mean_eta_g",
        "paper_mean_eta_g",
        "cycle_efficiency",
        "useful_efficiency",
        "eta_g_low_flow",
        "eta_g_high_flow",
        "energy_in_kj",
    )
    with pl.Config(
        tbl_rows=-1,
        tbl_cols=-1,
        tbl_width_chars=200,
        tbl_hide_dataframe_shape=True,
        float_precision=3,
        tbl_hide_column_data_types=True,
    ):
        print(shown)
    from dhp.study.wire import verdict

    for line in verdict(result.wire, result.table):
        print(line)
    print(
        f"wrote {len(written)} files to {args.out} (report: {Path(args.out) / 'report.html'}) "
        f"in {result.elapsed:.1f} s"
    )
    return 0


def cmd_export_table(args: argparse.Namespace) -> int:
    """``dhp export table``: the digital pump's controller as a lookup table."""
    from dhp import DigitalPump, export

    out = check_output_folder(args.out)
    export.c_header.check_prefix(args.prefix)
    units = [read_fixed_unit(s) for s in args.units]
    lo, hi = (u.rpm(v) for v in args.speed_range)
    pump = DigitalPump(units, (lo, hi))
    table = export.table(
        pump,
        flow_range=None if args.max_flow is None else (0.0, args.max_flow),
        pressure_range=None if args.pressures is None else tuple(args.pressures),
        flow_points=args.flow_points,
        pressure_points=args.pressure_points,
        flow_resolution=args.flow_resolution,
        control=ControlSettings(switch_margin=args.switch_margin),
    )
    written = export.write(table, out, args.format, prefix=args.prefix)
    n_p, n_q = table.shape
    print(
        f"{n_q} flows × {n_p} pressures ({u.to_lpm(table.flow[-1]):.4g} L/min, "
        f"{u.to_mpa(table.pressure[0]):.4g}–{u.to_mpa(table.pressure[-1]):.4g} MPa); "
        f"speed error {u.to_rpm(table.speed_error):.3g} rpm, delivered-flow error "
        f"{u.to_lpm(table.flow_error):.3g} L/min at the cell centres; "
        f"{table.straddling} of {(n_q - 1) * (n_p - 1)} cells straddle a change of combination"
    )
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


def cmd_export_fmu(args: argparse.Namespace) -> int:
    """``dhp export fmu``: the pump as an FMI 3.0 co-simulation FMU."""
    from dhp import DigitalPump, VariableDisplacementPump, export

    units = [read_fixed_unit(s) for s in args.units]
    lo, hi = (u.rpm(v) for v in args.speed_range)
    pump = DigitalPump(units, (lo, hi))
    vdp = None if args.vdp is None else VariableDisplacementPump(_variable_unit(args.vdp))
    out = Path(args.out)
    if out.is_dir():
        raise InputError(f"--out: {out} is a folder; give the .fmu file to write")
    written = export.fmu(
        pump,
        out,
        vdp=vdp,
        load_pressure=args.load_pressure,
        control=ControlSettings(switch_margin=args.switch_margin),
    )
    carried = "the digital pump" + ("" if vdp is None else " and the VDP (variable_pump)")
    print(f"wrote {written} ({written.stat().st_size / 1e6:.2f} MB): {carried}")
    return 0


def _designs_from(config: Mapping[str, Any], source: str) -> list[tuple[float, ...]]:
    """The designs a sweep configuration's ``[designs]`` table names (see
    :func:`dhp._config.designs`)."""
    return _config.designs(config, source)


def _add_pump_options(sub: argparse.ArgumentParser) -> None:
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
        default=(500.0, 1700.0),
        metavar=("LO", "HI"),
        help="shaft speed range, rpm",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``dhp`` and its subcommands."""
    from dhp import __version__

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
    _add_pump_options(study)
    study.add_argument(
        "--quasi-static",
        action="store_true",
        help="skip the plant: the static engine along the cycle (fast look)",
    )
    study.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    _add_dialect_options(study, "cycle-", "the --cycle file", "Time [s]=t_s")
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
    _add_dialect_options(maps, "", "each data file", "Speed [rpm]=speed_rpm")
    maps.set_defaults(run=cmd_maps)

    point = sub.add_parser("point", help="candidates for one demand (flow, pressure)")
    point.add_argument(
        "flow",
        type=lambda t: _quantity(t, _FLOW, "flow"),
        help="demanded flow, e.g. 6 or 6lpm or 1e-4m3s",
    )
    point.add_argument(
        "pressure",
        type=lambda t: _quantity(t, _PRESSURE, "pressure"),
        help="load pressure, e.g. 10 or 10mpa or 100bar",
    )
    _add_pump_options(point)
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
    _add_pump_options(tbl)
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
        type=lambda t: _quantity(t, _FLOW, "flow"),
        default=u.lpm(0.02),
        help="node spacing around a change of combination (default 0.02 L/min)",
    )
    tbl.add_argument(
        "--max-flow",
        type=lambda t: _quantity(t, _FLOW, "flow"),
        default=None,
        help="top of the flow axis (default 5 %% above the pump's most)",
    )
    tbl.add_argument(
        "--pressures",
        nargs=2,
        type=lambda t: _quantity(t, _PRESSURE, "pressure"),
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
    _add_pump_options(fmu)
    fmu.add_argument(
        "--vdp", default=None, help="carry this variable unit at 1050 rpm as the alternative"
    )
    fmu.add_argument(
        "--out", default="dhp-pump.fmu", help="the FMU to write (default ./dhp-pump.fmu)"
    )
    fmu.add_argument(
        "--load-pressure",
        type=lambda t: _quantity(t, _PRESSURE, "pressure"),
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
