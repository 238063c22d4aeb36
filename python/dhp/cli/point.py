"""``dhp point``: the operating point of the digital pump (and the VDP) at one demand."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

import polars as pl

from dhp import units as u
from dhp.cli.common import (
    read_fixed_unit,
    read_variable_unit,
)

if TYPE_CHECKING:
    from dhp.pump import OperatingPoint

__all__ = ["cmd_point"]


def cmd_point(args: argparse.Namespace) -> int:
    """``dhp point``: the candidates (or the VDP's setting) for one demand."""
    from dhp.pump import DigitalPump, VariableDisplacementPump

    q, p = args.flow, args.pressure
    rows: list[dict[str, object]] = []
    if args.vdp:
        vdp = VariableDisplacementPump(read_variable_unit(args.vdp))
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
