"""``dhp export table`` and ``dhp export fmu``: the controller as a table, the plant as an FMU."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from dhp import units as u
from dhp._dhp import ControlSettings, InputError
from dhp.cli.common import (
    check_output_folder,
    read_fixed_unit,
    read_variable_unit,
)

if TYPE_CHECKING:
    pass

__all__ = ["cmd_export_fmu", "cmd_export_table"]


def cmd_export_table(args: argparse.Namespace) -> int:
    """``dhp export table``: the digital pump's controller as a lookup table."""
    from dhp import export
    from dhp.pump import DigitalPump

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
    from dhp import export
    from dhp.pump import DigitalPump, VariableDisplacementPump

    units = [read_fixed_unit(s) for s in args.units]
    lo, hi = (u.rpm(v) for v in args.speed_range)
    pump = DigitalPump(units, (lo, hi))
    vdp = None if args.vdp is None else VariableDisplacementPump(read_variable_unit(args.vdp))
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
