"""``dhp study``: the paper's study end to end."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import polars as pl

from dhp import units as u
from dhp._dhp import InputError
from dhp.cli.common import (
    check_output_folder,
    file_flags,
    file_format,
    read_drive,
    read_fixed_unit,
    read_variable_unit,
)

if TYPE_CHECKING:
    pass

__all__ = ["cmd_study"]


def cmd_study(args: argparse.Namespace) -> int:
    """``dhp study``: the paper's study, its table printed and its files written."""
    import matplotlib

    matplotlib.use("Agg")
    from dhp import cycles, study

    check_output_folder(args.out)
    units = [read_fixed_unit(s) for s in args.units]
    vdp = read_variable_unit(args.vdp)
    flags = file_flags(args, "cycle-")
    if flags and not args.cycle:
        raise InputError(f"{', '.join(flags)}: only with --cycle FILE")
    cycle = cycles.read(args.cycle, format=file_format(args, "cycle-")) if args.cycle else None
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
    shown = study.in_display_units(result.table).select(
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
    from dhp.study.wire import duty, verdict

    for line in [*verdict(result.wire, result.table), *duty(result.wire)]:
        print(line)
    print(
        f"wrote {len(written)} files to {args.out} (report: {Path(args.out) / 'report.html'}) "
        f"in {result.elapsed:.1f} s"
    )
    return 0
