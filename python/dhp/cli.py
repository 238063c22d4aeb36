"""The ``dhp`` command line.

    dhp study [--out DIR] [--pressures MPA ...] [--cycle FILE] [--units NAME_OR_FILE ...]
              [--vdp NAME_OR_FILE] [--speed-range LO HI] [--quasi-static]
    dhp sweep CONFIG.toml --out DIR [--dask ADDRESS|local] [--verify K]
    dhp maps [FILE ...] [--out DIR] [--displacement CC_REV]
    dhp point Q P [--units NAME_OR_FILE ...] [--vdp NAME_OR_FILE] [--speed-range LO HI]

Quantities on the command line take an optional unit suffix: flows ``6`` or ``6lpm``
(L/min, the default), ``1e-4m3s``; pressures ``10`` or ``10mpa`` (MPa, the default),
``100bar``, ``1e7pa``.

A bad argument or configuration prints ``dhp: <what is wrong>`` on stderr and exits with
status 2; the functions underneath raise :class:`dhp.InputError` (or another
:class:`dhp.DhpError`), never ``SystemExit``.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import polars as pl

from dhp import units as u
from dhp._dhp import DhpError, InputError

if TYPE_CHECKING:
    from dhp import FixedUnit, OperatingPoint, VariableUnit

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


def _load_unit(spec: str, displacement_cc: float | None = None) -> FixedUnit | VariableUnit:
    """A catalog unit by name, or a unit read from a data file."""
    from dhp import catalog, maps

    if spec in catalog.names():
        return catalog.load(spec)
    path = Path(spec)
    if not path.exists():
        raise InputError(
            f"'{spec}' is neither a catalog unit ({', '.join(catalog.names())}) nor a file"
        )
    d = None if displacement_cc is None else u.cc_per_rev(displacement_cc)
    return maps.read(path, displacement=d)


def _fixed_unit(spec: str) -> FixedUnit:
    from dhp import FixedUnit

    unit = _load_unit(spec)
    if not isinstance(unit, FixedUnit):
        raise InputError(f"'{spec}' is a variable-displacement unit; a fixed unit is needed here")
    return unit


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

    specs = args.files or catalog.names()
    units = [_load_unit(s, args.displacement) for s in specs]
    out = Path(args.out)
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
        units = [_fixed_unit(s) for s in args.units]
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

    units = [_fixed_unit(s) for s in args.units]
    vdp = _variable_unit(args.vdp)
    cycle = cycles.read(args.cycle) if args.cycle else None
    result = study.run(
        [u.mpa(p) for p in args.load_pressures],  # the load pressures, Pa
        cycle=cycle,
        units=units,
        vdp=vdp,
        speed_range=(u.rpm(args.speed_range[0]), u.rpm(args.speed_range[1])),
        quasi_static=args.quasi_static,
        progress=study.main_progress,
    )
    written = study.write(result, args.out)
    shown = result.table.select(
        "pump",
        "load_mpa",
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
    print(
        f"wrote {len(written)} files to {args.out} (report: {Path(args.out) / 'report.html'}) "
        f"in {result.elapsed:.1f} s"
    )
    return 0


def _section(config: Mapping[str, Any], key: str, source: str) -> Mapping[str, Any]:
    """The table `[key]` of a sweep configuration (empty when absent)."""
    section = config.get(key, {})
    if not isinstance(section, Mapping):
        raise InputError(f"{source}: '{key}' must be a table ([{key}]), got {section!r}")
    return section


def _numbers(section: Mapping[str, Any], key: str, default: object, where: str) -> list[float]:
    """`section[key]` as a list of floats (a single number is a list of one)."""
    value = section.get(key, default)
    values = value if isinstance(value, list) else [value]
    try:
        return [float(v) for v in values]
    except (TypeError, ValueError):
        raise InputError(f"{where}: '{key}' must be a number or a list of numbers") from None


def _designs_from(config: Mapping[str, Any], source: str) -> list[tuple[float, ...]]:
    """The designs a sweep configuration's ``[designs]`` table names."""
    from dhp import sweep

    d = _section(config, "designs", source)
    family = d.get("family", "grid")
    where = f"{source}: [designs] family '{family}'"
    counts = [int(n) for n in _numbers(d, "n", [3], where)]
    try:
        if family == "grid":
            return sweep.grid(
                _numbers(d, "sizes_cc", d["sizes_cc"], where),
                counts,
                min_total_cc=d.get("min_total_cc"),
                max_total_cc=d.get("max_total_cc"),
            )
        if family == "list":
            return [tuple(u.cc_per_rev(float(x)) for x in design) for design in d["designs_cc"]]
        if family == "binary":
            return [sweep.binary(k, float(d["smallest_cc"])) for k in counts]
        if family == "equal":
            return [sweep.equal(k, float(d["total_cc"])) for k in counts]
        if family == "geometric":
            return [sweep.geometric(k, float(d["ratio"]), float(d["total_cc"])) for k in counts]
    except KeyError as exc:
        raise InputError(f"{where} needs '{exc.args[0]}'") from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"{where}: {exc}") from None
    raise InputError(f"{where} is not one of grid, list, binary, equal, geometric")


def _read_config(path: Path) -> dict[str, Any]:
    """A sweep configuration file (TOML)."""
    if sys.version_info < (3, 11):
        raise DhpError("dhp sweep needs Python >= 3.11 (tomllib)")
    import tomllib

    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no such sweep configuration") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"{path}: {exc}") from None


def cmd_sweep(args: argparse.Namespace) -> int:
    """``dhp sweep``: score the designs of a TOML configuration, optionally verify the best."""
    from dhp import DigitalPump, cycles, simulate, sweep

    path = Path(args.config)
    config = _read_config(path)
    designs = _designs_from(config, str(path))
    source = _section(config, "cycle", str(path)).get("source", "paper")
    cycle = cycles.paper() if source == "paper" else cycles.read(path.parent / str(source))
    loads = _section(config, "loads", str(path))
    load_pressures = [
        u.mpa(p) for p in _numbers(loads, "pressures_mpa", [10, 20], f"{path}: [loads]")
    ]
    pump_cfg = _section(config, "pump", str(path))
    speed_range = _numbers(pump_cfg, "speed_range_rpm", [500, 1700], f"{path}: [pump]")
    if len(speed_range) != 2:
        raise InputError(f"{path}: [pump] 'speed_range_rpm' must be [low, high], in rpm")
    lo, hi = (u.rpm(v) for v in speed_range)
    names = pump_cfg.get("family", ["azpw-4", "azpw-5.5", "azpw-8"])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise InputError(f"{path}: [pump] 'family' must be a list of catalog names or files")
    family = [_fixed_unit(n) for n in names]
    total = len(designs)

    started = time.perf_counter()

    def progress(done: int, of: int) -> None:
        if not sys.stderr.isatty():
            return
        elapsed = time.perf_counter() - started
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (of - done) / rate if rate > 0 else float("inf")
        bar = "#" * int(30 * done / max(of, 1))
        print(
            f"\rdhp sweep [{bar:<30}] {done}/{of} designs, {rate * 60:,.0f}/min, ETA {eta:,.0f} s",
            end="",
            file=sys.stderr,
            flush=True,
        )

    frame = sweep.run(
        designs,
        cycle,
        load_pressures,
        family=family,
        speed_range=(lo, hi),
        out=args.out,
        progress=progress,
        executor=args.dask,
        chunk_size=args.chunk_size,
    )
    if sys.stderr.isatty():
        print(file=sys.stderr)
    first = frame.filter(pl.col("load_mpa") == load_pressures[0] / 1e6)
    ranked = first.filter(pl.col("covers_cycle")).sort("useful_efficiency", descending=True)
    print(f"{total} designs × {len(load_pressures)} loads on '{cycle.name}'; results in {args.out}")
    with pl.Config(
        tbl_rows=12, tbl_width_chars=160, tbl_hide_dataframe_shape=True, float_precision=3
    ):
        print(
            ranked.select(
                "displacements_cc",
                "load_mpa",
                "useful_efficiency",
                "mean_eta_g",
                "flow_resolution_lpm",
                "commutations",
            ).head(10)
        )
    if args.verify:
        rows = []
        for r in ranked.head(args.verify).iter_rows(named=True):
            units = [sweep.family_unit(family, u.cc_per_rev(x)) for x in r["displacements_cc"]]
            result = simulate(DigitalPump(units, (lo, hi)), cycle, load_pressures[0])
            rows.append(
                {
                    "displacements_cc": " + ".join(f"{x:g}" for x in r["displacements_cc"]),
                    "quasi_static_useful": r["useful_efficiency"],
                    "dynamic_useful": result.summary.useful_efficiency,
                    "dynamic_mean_eta_g": result.summary.mean_eta_g,
                }
            )
        verified = pl.DataFrame(rows)
        verified.write_csv(Path(args.out) / "verify.csv")
        print(verified)
    return 0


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
    parser = argparse.ArgumentParser(
        prog="dhp", description="Digital hydraulic pump design toolkit"
    )
    sub = parser.add_subparsers(dest="command", required=True)

    study = sub.add_parser("study", help="the paper's study end to end: tables, figures, report")
    study.add_argument("--out", default="dhp-study", help="output folder (default ./dhp-study)")
    study.add_argument(
        "--pressures",
        dest="load_pressures",
        nargs="+",
        type=float,
        default=[10.0, 20.0],
        metavar="MPA",
        help="load pressures, MPa (default 10 20)",
    )
    study.add_argument("--cycle", default=None, help="duty cycle file (t_s, flow_lpm)")
    study.add_argument("--vdp", default="a10vo-28", help="the variable unit of the baseline")
    _add_pump_options(study)
    study.add_argument(
        "--quasi-static",
        action="store_true",
        help="skip the plant: the static engine along the cycle (fast look)",
    )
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
        "--chunk-size", type=int, default=20_000, help="designs per task and per Parquet chunk"
    )
    sw.add_argument(
        "--verify",
        type=int,
        default=0,
        metavar="K",
        help="re-run the K best designs through the full plant",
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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; 0 on success, 2 (with ``dhp: <message>`` on stderr) when an
    argument, a configuration or a data file is wrong."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args))
    except (DhpError, FileNotFoundError) as exc:
        print(f"dhp: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
