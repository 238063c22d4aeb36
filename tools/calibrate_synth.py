"""Calibration of dhp's representative pump data, through dhp's own engine.

``dhp.synth`` holds the loss model and its coefficients; this script checks them against
the pump-level figures of COB-2021-1613 and writes the result into
``python/dhp/data/PROVENANCE.md``: per map, each calibration figure with its target, the
value achieved and whether it is met, and the outcomes that are reported but never
tuned. Nothing here searches on its own: every operating point is dhp's engine
(:meth:`dhp.DigitalPump.best`, :meth:`dhp.VariableDisplacementPump.best` / ``evaluate``)
on units read back through :func:`dhp.maps.read_frame` from :func:`dhp.synth.table`,
the ingestion path of the shipped files.

Targets (the paper's statements about the pumps, never its cycle means 67 / 65 % DHP
and 55 / 57 % VDP):

- DHP, the three gear units on one shaft at 500-1700 rpm (§5, Fig. 7, Fig. 10):
  best-combination η_g above 60 % at the lowest demanded flow and about 75 % at high
  flow, never 80 %, at 10 and 20 MPa; each gear unit's η_v lower at 20 than at 10 MPa
  and rising with speed (why the speeds are higher at 20 MPa), and those speeds higher.
- VDP, the axial piston unit at 1050 rpm (§4, §5, Fig. 8, Fig. 11): η_g below 40 % at
  the lowest flow (2 L/min) and about 80 % near 86 % displacement; η_m at ε = 0.86
  highest near 17 MPa; η_v lower at small ε and at 20 MPa; and (issue 13, Fig. 11b's
  explanation, a property of the pump) η_g over the cycle's displacements higher at
  20 MPa than at 10 MPa: at each demanded flow 2, 5, 10, 15, 20, 25 L/min, and as the
  mean over a uniform grid of displacement settings ε = 0.07, 0.08, ..., 0.86 (the
  range 2-25 L/min spans on 28 cm³/rev at 1050 rpm).

Outcome, reported and not tuned: the DHP's best-combination η_g at 20 MPa against
10 MPa at the cycle's flow levels.

Usage, from the repository root::

    python tools/calibrate_synth.py python/dhp/data          # CSVs + PROVENANCE.md
    python tools/calibrate_synth.py --print                  # the section, to stdout
    python tools/calibrate_synth.py --check python/dhp/data  # exit 1 if it is stale
"""

from __future__ import annotations

import argparse
import pathlib
import sys
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

import dhp
from dhp import cycles, maps, synth
from dhp.synth.writer import calibration_section
from dhp.units import lpm, mpa, rpm, to_lpm, to_mpa, to_rpm

DHP_UNITS = ("azpw-4", "azpw-5.5", "azpw-8")
VDP_UNIT = "a10vo-28"
PRESSURES_MPA = (10.0, 20.0)
CHECK_FLOWS_LPM = (2.0, 5.0, 10.0, 15.0, 20.0, 25.0)
DHP_GRID_LPM = np.linspace(2.0, 25.0, 47)  # every 0.5 L/min
EPS_GRID = np.round(np.arange(0.07, 0.8601, 0.01), 2)  # 80 settings, 0.07 ... 0.86
EPS_HIGH = 0.86  # "the pump did not operate at more than 86 % of its maximum displacement"
VDP_SPEED = rpm(1050.0)


@dataclass(frozen=True)
class Figure:
    """One calibration figure: what, the target, the value achieved, met or not."""

    map: str
    figure: str
    target: str
    achieved: str
    met: bool


def read_back(units: Mapping[str, synth.SynthUnit]) -> dict[str, dhp.FixedUnit | dhp.VariableUnit]:
    """Each unit's data-sheet table, read back through dhp's ingestion."""
    return {
        name: maps.read_frame(synth.table(spec), source=f"synth.table({name})", name=name)
        for name, spec in units.items()
    }


def _combo(point: dhp.OperatingPoint) -> str:
    return "+".join(f"P{i + 1}" for i in point.combination)


def _pts(x: float) -> str:
    return f"{100.0 * x:+.1f} pts"


def gear_figures(pump: dhp.DigitalPump) -> list[Figure]:
    """The DHP's targets (on the three gear maps together) and each gear map's η_v."""
    where = "azpw-4 + azpw-5.5 + azpw-8 (DHP)"
    out: list[Figure] = []
    lo, hi = CHECK_FLOWS_LPM[0], CHECK_FLOWS_LPM[-1]
    for p in PRESSURES_MPA:
        b = pump.best(lpm(lo), mpa(p))
        out.append(
            Figure(
                where,
                f"best η_g at the lowest flow ({lo:g} L/min), {p:g} MPa",
                "> 0.60",
                f"{b.eta_g:.3f} ({_combo(b)}, {to_rpm(b.speed):.0f} rpm)",
                b.eta_g > 0.60,
            )
        )
    for p in PRESSURES_MPA:
        b = pump.best(lpm(hi), mpa(p))
        out.append(
            Figure(
                where,
                f"best η_g at high flow ({hi:g} L/min), {p:g} MPa",
                "about 0.75 (0.73-0.77)",
                f"{b.eta_g:.3f} ({_combo(b)}, {to_rpm(b.speed):.0f} rpm)",
                0.73 <= b.eta_g <= 0.77,
            )
        )
    for p in PRESSURES_MPA:
        eg = [pump.best(lpm(q), mpa(p)).eta_g for q in DHP_GRID_LPM]
        k = int(np.argmax(eg))
        out.append(
            Figure(
                where,
                f"best η_g over {lo:g}-{hi:g} L/min (every 0.5 L/min), {p:g} MPa",
                "never reaches 0.80",
                f"{min(eg):.3f} to {eg[k]:.3f} (maximum at {DHP_GRID_LPM[k]:g} L/min)",
                max(eg) < 0.80,
            )
        )
    same = higher = 0
    for q in DHP_GRID_LPM:
        a, b = pump.best(lpm(q), mpa(10.0)), pump.best(lpm(q), mpa(20.0))
        if a.combination == b.combination:
            same += 1
            higher += b.speed > a.speed
    out.append(
        Figure(
            where,
            "speed at 20 MPa against 10 MPa where the same combination wins (Fig. 10)",
            "higher",
            f"higher at {higher} of {same} such flows (of {DHP_GRID_LPM.size})",
            same > 0 and higher == same,
        )
    )
    for u in pump.units:
        ev = {
            (n, p): float(u.efficiency(rpm(n), mpa(p))[0])
            for n in (500.0, 1000.0, 1500.0)
            for p in PRESSURES_MPA
        }
        out.append(
            Figure(
                u.name,
                "η_v at 10 / 20 MPa: 500, 1000, 1500 rpm",
                "lower at 20 MPa; rising with speed",
                " / ".join(
                    ", ".join(f"{ev[n, p]:.3f}" for n in (500.0, 1000.0, 1500.0))
                    for p in PRESSURES_MPA
                ),
                all(ev[n, 20.0] < ev[n, 10.0] for n in (500.0, 1000.0, 1500.0))
                and all(ev[500.0, p] < ev[1000.0, p] < ev[1500.0, p] for p in PRESSURES_MPA),
            )
        )
    return out


def _eta_m_peak(vdp: dhp.VariableDisplacementPump, eps: float) -> tuple[float, float]:
    """Pressure [MPa] of the map's highest η_m at ε, at the pump's speed, and that η_m."""
    p = mpa(np.linspace(1.0, 28.0, 2701))
    em = np.asarray(vdp.unit.efficiency(vdp.speed, p, eps)[1])
    k = int(np.argmax(em))
    return float(to_mpa(p[k])), float(em[k])


def piston_figures(vdp: dhp.VariableDisplacementPump) -> list[Figure]:
    """The VDP map's targets."""
    where = vdp.unit.name
    out: list[Figure] = []
    low = CHECK_FLOWS_LPM[0]
    for p in PRESSURES_MPA:
        b = vdp.best(lpm(low), mpa(p))
        out.append(
            Figure(
                where,
                f"η_g at the lowest flow ({low:g} L/min), {p:g} MPa",
                "< 0.40",
                f"{b.eta_g:.3f} (ε = {b.displacement_fraction:.3f})",
                b.eta_g < 0.40,
            )
        )
    for p in PRESSURES_MPA:
        e = vdp.evaluate(EPS_HIGH, mpa(p))
        out.append(
            Figure(
                where,
                f"η_g at ε = {EPS_HIGH:g}, {p:g} MPa",
                "about 0.80 (0.78-0.82)",
                f"{e.eta_g:.3f} (η_v {e.eta_v:.3f}, η_m {e.eta_m:.3f})",
                0.78 <= e.eta_g <= 0.82,
            )
        )
    p_peak, em_peak = _eta_m_peak(vdp, EPS_HIGH)
    out.append(
        Figure(
            where,
            f"pressure of the highest η_m at ε = {EPS_HIGH:g}, 1050 rpm (Fig. 8b)",
            "near 17 MPa (16-18 MPa)",
            f"{p_peak:.1f} MPa (η_m {em_peak:.3f})",
            16.0 <= p_peak <= 18.0,
        )
    )
    ev = {
        p: np.array([vdp.evaluate(float(e), mpa(p)).eta_v for e in EPS_GRID]) for p in PRESSURES_MPA
    }
    out.append(
        Figure(
            where,
            f"η_v over ε = {EPS_GRID[0]:g}-{EPS_GRID[-1]:g}, 10 / 20 MPa (Fig. 11a)",
            "lower at small ε; lower at 20 MPa at every ε",
            " / ".join(
                f"{ev[p][0]:.3f} at ε {EPS_GRID[0]:g} to {ev[p][-1]:.3f} at ε {EPS_GRID[-1]:g}"
                for p in PRESSURES_MPA
            ),
            all(bool(np.all(np.diff(ev[p]) > 0)) for p in PRESSURES_MPA)
            and bool(np.all(ev[20.0] < ev[10.0])),
        )
    )
    for q in CHECK_FLOWS_LPM:
        a, b = vdp.best(lpm(q), mpa(10.0)), vdp.best(lpm(q), mpa(20.0))
        out.append(
            Figure(
                where,
                f"η_g at {q:g} L/min: 20 MPa against 10 MPa (Fig. 11b)",
                "higher at 20 MPa",
                f"{b.eta_g:.3f} against {a.eta_g:.3f} ({_pts(b.eta_g - a.eta_g)})",
                b.eta_g > a.eta_g,
            )
        )
    mean = {
        p: float(np.mean([vdp.evaluate(float(e), mpa(p)).eta_g for e in EPS_GRID]))
        for p in PRESSURES_MPA
    }
    out.append(
        Figure(
            where,
            f"mean η_g over ε = {EPS_GRID[0]:g}, {EPS_GRID[1]:g}, ..., {EPS_GRID[-1]:g} "
            f"({EPS_GRID.size} settings): 20 MPa against 10 MPa (Fig. 11b)",
            "higher at 20 MPa",
            f"{mean[20.0]:.3f} against {mean[10.0]:.3f} ({_pts(mean[20.0] - mean[10.0])})",
            mean[20.0] > mean[10.0],
        )
    )
    return out


def _figure_table(figures: list[Figure]) -> list[str]:
    lines = ["| map | figure | target | achieved | met |", "|---|---|---|---|---|"]
    for f in figures:
        met = "met" if f.met else "**not met**"
        lines.append(f"| {f.map} | {f.figure} | {f.target} | {f.achieved} | {met} |")
    return lines


def calibration(units: Mapping[str, synth.SynthUnit] | None = None) -> str:
    """The calibration section of PROVENANCE.md (Markdown), for ``units`` (default the
    shipped :data:`dhp.synth.UNITS`; pass modified ones to try coefficients)."""
    read = read_back(synth.UNITS if units is None else units)
    gears = [read[n] for n in DHP_UNITS]
    assert all(isinstance(u, dhp.FixedUnit) for u in gears)
    pump = dhp.DigitalPump(gears)  # type: ignore[arg-type]
    vdp_unit = read[VDP_UNIT]
    assert isinstance(vdp_unit, dhp.VariableUnit)
    vdp = dhp.VariableDisplacementPump(vdp_unit, VDP_SPEED)
    gear, piston = gear_figures(pump), piston_figures(vdp)

    lines = [
        "## Calibration",
        "",
        "Computed by `tools/calibrate_synth.py` with dhp's own engine (`DigitalPump.best`,",
        "`VariableDisplacementPump.best` / `evaluate`) on the maps read back through",
        "`dhp.maps.read_frame` from `dhp.synth.table`, i.e. what the study sees. The targets",
        "are the paper's statements about the pumps; its cycle means (DHP 67 / 65 %, VDP",
        "55 / 57 % at 10 / 20 MPa) were NOT used: they are outcomes, compared in `dhp study`.",
        "",
        "DHP: the three gear units on one shaft, 500-1700 rpm, best combination and speed.",
        "VDP: the piston unit at 1050 rpm, ε solving the delivered flow. The VDP's η_g",
        "trend between loads (higher at 20 MPa, Fig. 11b) is a calibration target since",
        "issue 13: the paper explains it by the pump's high mechanical efficiency near",
        "17 MPa, a property of the pump.",
        "",
        *_figure_table(gear + piston),
        "",
        f"Figures met: {sum(f.met for f in gear + piston)} of {len(gear + piston)}.",
        "",
        "### Outcome, not tuned: the DHP's trend between loads",
        "",
        "The gear maps are calibrated to the figures above only; how the best DHP",
        "combination's η_g compares between 10 and 20 MPa is a result of them (the paper's",
        "cycle means, 67 / 65 %, suggest slightly lower at 20 MPa), reported here at the",
        "flow levels of dhp's reconstruction of the paper's cycle and never tuned.",
        "",
        "| q [L/min] | best at 10 MPa | η_g | best at 20 MPa | η_g | 20 − 10 MPa |",
        "|---|---|---|---|---|---|",
    ]
    levels = np.unique(np.round(to_lpm(cycles.paper().flows), 6))
    diffs = []
    for q in levels:
        a, b = pump.best(lpm(float(q)), mpa(10.0)), pump.best(lpm(float(q)), mpa(20.0))
        diffs.append(b.eta_g - a.eta_g)
        lines.append(
            f"| {q:g} | {_combo(a)} at {to_rpm(a.speed):.0f} rpm | {a.eta_g:.3f} "
            f"| {_combo(b)} at {to_rpm(b.speed):.0f} rpm | {b.eta_g:.3f} "
            f"| {_pts(b.eta_g - a.eta_g)} |"
        )
    higher = sum(d > 0 for d in diffs)
    lines += [
        "",
        f"Higher at 20 MPa at {higher} of {len(diffs)} levels, lower at "
        f"{len(diffs) - higher}; mean difference {_pts(float(np.mean(diffs)))}.",
        "",
        "### Operating points",
        "",
        "| q [L/min] | p [MPa] | DHP best | speed [rpm] | η_v | η_m | η_g "
        "| VDP ε | η_v | η_m | η_g |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for p in PRESSURES_MPA:
        for q in CHECK_FLOWS_LPM:
            d, v = pump.best(lpm(q), mpa(p)), vdp.best(lpm(q), mpa(p))
            lines.append(
                f"| {q:g} | {p:g} | {_combo(d)} | {to_rpm(d.speed):.0f} | {d.eta_v:.3f} "
                f"| {d.eta_m:.3f} | {d.eta_g:.3f} | {v.displacement_fraction:.3f} "
                f"| {v.eta_v:.3f} | {v.eta_m:.3f} | {v.eta_g:.3f} |"
            )
    lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", help="write the catalogue here")
    parser.add_argument("--print", action="store_true", help="print the calibration section")
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit 1 if DIRECTORY/PROVENANCE.md's calibration section is not the current one",
    )
    args = parser.parse_args(argv)
    if args.directory is None and not args.print:
        parser.error("give a DIRECTORY, or --print")
    text = calibration()
    if args.print:
        print(text, end="")
    if args.directory is None:
        return 0
    directory = pathlib.Path(args.directory)
    if args.check:
        path = directory / "PROVENANCE.md"
        found = calibration_section(path.read_text(encoding="utf-8")) if path.is_file() else None
        if found != text:
            print(
                f"{path}: the calibration section is stale; rerun without --check", file=sys.stderr
            )
            return 1
        print(f"{path}: calibration section is current")
        return 0
    for written in synth.write_catalog(directory, calibration=text):
        print(written)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
