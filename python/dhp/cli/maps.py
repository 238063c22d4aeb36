"""``dhp maps``: read data files into units and report what ingestion did."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

import polars as pl

from dhp import units as u
from dhp._dhp import InputError
from dhp.cli.common import (
    check_output_folder,
    file_format,
    load_unit,
)

if TYPE_CHECKING:
    from dhp.pump.unit import FixedUnit, VariableUnit

__all__ = ["cmd_maps"]


def _summary(unit: FixedUnit | VariableUnit) -> dict[str, object]:
    """One table row per map: ranges, best efficiency point within the data (the core's
    peak search), extrapolation."""
    from dhp.pump.unit import FixedUnit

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
    from dhp import catalog, plot
    from dhp.pump.unit import FixedUnit

    out = check_output_folder(args.out)
    specs = args.files or catalog.names()
    format = file_format(args)
    units = [load_unit(s, args.displacement, format) for s in specs]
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
