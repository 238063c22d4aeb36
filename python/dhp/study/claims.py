"""What the paper claims, each as a checked row: the paper's value, dhp's, a tolerance
tighter than the effect the claim is about, the verdict, and the cause of any
difference, named with the numbers that show it.

The paper's figures (its §4 and conclusions) are the check, never a calibration target:
the pump maps are calibrated to pump-level statements only (``data/PROVENANCE.md``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import polars as pl

from dhp.cycles import Cycle
from dhp.plant.score import score
from dhp.pump import DigitalPump, VariableDisplacementPump
from dhp.study.pumps import DHP, VDP
from dhp.units import to_mpa

__all__ = ["PAPER", "claims"]

# What the paper reports (conclusions and §4), per pump and load in MPa. `None`: not reported.
PAPER: dict[tuple[str, float], dict[str, float | None]] = {
    (DHP, 10.0): {"mean_eta_g": 0.67, "eta_g_low_flow": 0.60, "eta_g_high_flow": 0.75},
    (DHP, 20.0): {"mean_eta_g": 0.65, "eta_g_low_flow": 0.60, "eta_g_high_flow": 0.75},
    (VDP, 10.0): {"mean_eta_g": 0.55, "eta_g_low_flow": 0.40, "eta_g_high_flow": 0.80},
    (VDP, 20.0): {"mean_eta_g": 0.57, "eta_g_low_flow": 0.40, "eta_g_high_flow": 0.80},
}

# Tolerances, in points of efficiency: tighter than the effect each claim is about.
MEAN_TOLERANCE = 0.02  # the DHP-VDP gap the means support is 8-12 points
TREND_TOLERANCE = 0.01  # the trends between loads are 2 points
LEVEL_TOLERANCE = 0.02  # "around 75 %", "close to 80 %"
DISPLACEMENT_LIMIT = 0.86  # "did not operate at more than 86 % of its maximum displacement"

Pump = DigitalPump | VariableDisplacementPump


def _at_load(frame: pl.DataFrame, load: float) -> pl.Series:
    """The rows of a study frame at the relief load of `load` MPa (its
    ``load_pressure_pa`` in MPa, as :func:`dhp.units.to_mpa` gives it, equal to `load`)."""
    return pl.Series(to_mpa(frame["load_pressure_pa"].cast(pl.Float64).to_numpy()) == load)


def _value(table: pl.DataFrame, pump: str, load: float, column: str) -> float | None:
    hit = table.filter((pl.col("pump") == pump) & _at_load(table, load))
    if hit.height == 0 or hit[column][0] is None:
        return None
    return float(hit[column][0])


def pump_level_mean(pump: Pump, cycle: Cycle, load: float) -> float:
    """The controller's η_g at each of the cycle's demand levels, averaged unweighted:
    the pump's own trend, free of the cycle's time shares."""
    levels = np.unique(cycle.flows[cycle.flows > 0])
    values = [
        score(pump, Cycle(np.array([0.0, 1.0]), np.array([q, q]), name="level"), load).mean_eta_g
        for q in levels
    ]
    return float(np.mean(values))


def _row(
    claim: str,
    paper: float | None,
    dhp: float | None,
    tolerance: str,
    passed: bool | None,
    cause: str,
) -> dict[str, Any]:
    verdict = "not run" if passed is None else ("pass" if passed else "fail")
    return {
        "claim": claim,
        "paper": paper,
        "dhp": dhp,
        "tolerance": tolerance,
        "verdict": verdict,
        "cause": cause,
    }


def claims(
    table: pl.DataFrame,
    pumps: Mapping[str, Pump],
    cycle: Cycle,
    load_pressures: Sequence[float],
    sensitivity: pl.DataFrame | None = None,
) -> pl.DataFrame:
    """Each claim of the paper as a row (see the module docs); claims about a load that
    was not run are ``not run``. With the `sensitivity` table the causes carry its
    numbers (how a mean moves with the time at the lowest flow, and with the VDP's
    displacement reference)."""
    mpa = {round(p / 1e6, 6) for p in load_pressures}
    have_both = {10.0, 20.0} <= mpa
    dhp, vdp = pumps[DHP], pumps[VDP]
    positive = cycle.flows[cycle.flows > 0]
    low_share = float(
        np.sum(np.diff(cycle.times)[np.isclose(cycle.flows[:-1], positive.min())]) / cycle.duration
    )
    cycle_cause = (
        f"the cycle is a reconstruction (the paper prints no numbers for it): "
        f"{100 * low_share:.0f} % of its time at the lowest flow, and every mean moves with "
        "that share (sensitivity table); the maps are representative, calibrated to the "
        "paper's pump-level figures, not the manufacturers' charts"
    )
    rows: list[dict[str, Any]] = []

    def mean(pump: str, load: float) -> float | None:
        return _value(table, pump, load, "mean_eta_g")

    def varied(pump: str, load: float, prefix: str) -> float | None:
        if sensitivity is None or sensitivity.height == 0:
            return None
        hit = sensitivity.filter(
            (pl.col("pump") == pump)
            & _at_load(sensitivity, load)
            & pl.col("variant").str.starts_with(prefix)
        )
        return float(hit["mean_eta_g"][0]) if hit.height else None

    def mean_cause(pump: str, load: float) -> str:
        parts = []
        low = _value(table, pump, load, "eta_g_low_flow")
        few, many = varied(pump, load, "30 %"), varied(pump, load, "55 %")
        if low is not None:
            parts.append(
                f"η_g at the lowest flow is {low:.3f} and the cycle holds "
                f"{100 * low_share:.0f} % of its time there"
            )
        if few is not None and many is not None:
            parts.append(
                f"the mean moves {100 * (few - many) / 2.5:.1f} points per 10 points of that "
                "share (the reconstruction's, not the paper's)"
            )
        if pump == VDP:
            other = varied(pump, load, "VDP displacement reference")
            got = mean(pump, load)
            if other is not None and got is not None:
                parts.append(
                    f"the paper's uncompensated displacement reference costs "
                    f"{100 * (other - got):+.1f} points against one that makes up the leakage"
                )
        parts.append("the maps are representative (calibrated to pump-level figures only)")
        return "; ".join(parts)

    for pump in (DHP, VDP):
        for load in (10.0, 20.0):
            ref = PAPER[(pump, load)]["mean_eta_g"]
            got = mean(pump, load) if load in mpa else None
            ok = None if got is None or ref is None else abs(got - ref) <= MEAN_TOLERANCE
            rows.append(
                _row(
                    f"{pump} mean η_g at {load:g} MPa",
                    ref,
                    got,
                    f"±{MEAN_TOLERANCE:.2f}",
                    ok,
                    "" if ok or got is None else mean_cause(pump, load),
                )
            )

    gap, gap_cause = None, ""
    if 10.0 in mpa:
        a, b = mean(DHP, 10.0), mean(VDP, 10.0)
        gap = None if a is None or b is None else a - b
        if a is not None and b is not None:
            gap_cause = (
                f"DHP {a:.3f} against the paper's 0.67 ({100 * (a - 0.67):+.1f} points), "
                f"VDP {b:.3f} against 0.55 ({100 * (b - 0.55):+.1f} points): each mean is "
                "explained on its own row"
            )
    rows.append(
        _row(
            "DHP above the VDP at 10 MPa (abstract: '12 % higher')",
            0.12,
            gap,
            f"±{MEAN_TOLERANCE:.2f}",
            None if gap is None else abs(gap - 0.12) <= MEAN_TOLERANCE,
            gap_cause if gap is not None and abs(gap - 0.12) > MEAN_TOLERANCE else "",
        )
    )

    for pump, paper_trend, word in ((DHP, -0.02, "falls"), (VDP, +0.02, "rises")):
        trend = None
        if have_both:
            a, b = mean(pump, 10.0), mean(pump, 20.0)
            trend = None if a is None or b is None else b - a
        ok = (
            None
            if trend is None
            else (np.sign(trend) == np.sign(paper_trend))
            and abs(trend - paper_trend) <= TREND_TOLERANCE
        )
        cause = ""
        if trend is not None and not ok:
            level = pump_level_mean(pumps[pump], cycle, 20e6) - pump_level_mean(
                pumps[pump], cycle, 10e6
            )
            cause = (
                f"a property of the maps: at the cycle's flow levels the pump's own η_g "
                f"(unweighted) changes by {100 * level:+.1f} points from 10 to 20 MPa; the "
                f"cycle's time shares weigh that into {100 * trend:+.1f} points"
            )
            if pump == DHP:
                cause += (
                    " (the gear model's pressure trend is not a calibration target: the "
                    "DHP's trend is an outcome, reported, never tuned)"
                )
            else:
                cause += (
                    " (the A10VO map is calibrated to the paper's direction of this trend "
                    "at pump level; its size at cycle level is an outcome)"
                )
        rows.append(
            _row(
                f"{pump}: mean η_g {word} from 10 to 20 MPa",
                paper_trend,
                trend,
                f"same sign, ±{TREND_TOLERANCE:.2f}",
                ok,
                cause,
            )
        )

    for pump, column, bound, text in (
        (DHP, "eta_g_low_flow", 0.60, "above 60 % at the lowest flow"),
        (VDP, "eta_g_low_flow", 0.40, "below 40 % at the lowest flow"),
    ):
        found = [_value(table, pump, p, column) for p in sorted(mpa & {10.0, 20.0})]
        values = [v for v in found if v is not None]
        if pump == DHP:
            got = min(values) if values else None
            ok = None if got is None else got > bound
        else:
            got = max(values) if values else None
            ok = None if got is None else got < bound
        rows.append(
            _row(
                f"{pump} {text} (both loads)",
                bound,
                got,
                "a bound",
                ok,
                "" if ok else cycle_cause,
            )
        )

    for pump, level, text in ((DHP, 0.75, "around 75 %"), (VDP, 0.80, "close to 80 %")):
        for load in (10.0, 20.0):
            got = _value(table, pump, load, "eta_g_high_flow") if load in mpa else None
            ok = None if got is None else abs(got - level) <= LEVEL_TOLERANCE
            rows.append(
                _row(
                    f"{pump} {text} at the highest flow, {load:g} MPa",
                    level,
                    got,
                    f"±{LEVEL_TOLERANCE:.2f}",
                    ok,
                    "" if ok else "the representative maps' high-flow efficiency",
                )
            )

    found_eps = [_value(table, VDP, p, "max_displacement_fraction") for p in sorted(mpa)]
    eps = [e for e in found_eps if e is not None]
    largest = max(eps) if eps else None
    reference = vdp.reference if isinstance(vdp, VariableDisplacementPump) else "?"
    rows.append(
        _row(
            "VDP at most 86 % of its maximum displacement",
            DISPLACEMENT_LIMIT,
            largest,
            "≤ 0.86 (+0.005 rounding)",
            None if largest is None else largest <= DISPLACEMENT_LIMIT + 0.005,
            f"displacement reference '{reference}'"
            + (
                ": ε = q/(ω·D) as the paper's pump; leakage is not made up, so the VDP "
                "delivers less than the demand (its shortfall is in the table)"
                if reference == "nominal"
                else ": ε made up for the leakage, so ε exceeds q/(ω·D)"
            ),
        )
    )

    if have_both and isinstance(dhp, DigitalPump):
        speeds = {
            load: float(np.mean([dhp.best(q, load * 1e6).speed for q in np.unique(positive)]))
            for load in (10.0, 20.0)
        }
        rows.append(
            _row(
                "DHP runs faster at 20 than at 10 MPa (Fig. 10)",
                None,
                speeds[20.0] - speeds[10.0],
                "> 0 rad/s (mean over the cycle's levels)",
                speeds[20.0] > speeds[10.0],
                "",
            )
        )
    return pl.DataFrame(rows, infer_schema_length=None)
