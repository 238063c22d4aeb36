"""The study of COB-2021-1613, end to end: ``dhp study`` and :func:`run`.

Four pumps over the same duty cycle at each load pressure, with full plant dynamics:

- **DHP (variable speed)** — the paper's digital pump: units 4, 5.5 and 8 cm³/rev on one
  shaft at 500–1700 rpm, best combination and speed for every demand.
- **VDP** — the conventional baseline: 28 cm³/rev axial piston pump at 1050 rpm,
  swash plate τ = 0.14 s.
- **DHP (fixed speed)** — the same units at one speed (the paper's figure 3a), sized to
  the same maximum flow: the speed at which all units deliver the cycle's peak demand
  plus 5 %.
- **Single unit (variable speed)** — one fixed unit of the DHP's total displacement on a
  variable-speed drive (the paper's figure 1b), scaled from the largest unit's map.

The paper's own figures (DHP 67 % / 65 % mean η_g, VDP 55 % / 57 %, at 10 / 20 MPa; DHP
above 60 % at low flow, VDP below 40 % at the lowest flow; about 75 % and 80 % at high
flow) are reported beside dhp's and never used to tune anything.
"""

from __future__ import annotations

import base64
import html
import io
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import polars as pl
from matplotlib.figure import Figure

from dhp import _dhp, catalog, maps
from dhp._unit import FixedUnit, VariableUnit
from dhp.cycles import Cycle, paper
from dhp.pump import DigitalPump, VariableDisplacementPump
from dhp.scoring import score
from dhp.simulation import SimulationResult, simulate
from dhp.units import lpm, rpm, to_lpm, to_mpa, to_rpm

__all__ = ["PAPER", "StudyResult", "run", "write"]

DHP, VDP, DHP_FIXED, SINGLE = (
    "DHP (variable speed)",
    "VDP",
    "DHP (fixed speed)",
    "Single unit (variable speed)",
)

# What the paper reports (conclusions and §4), per pump and load in MPa. `None`: not reported.
PAPER: dict[tuple[str, float], dict[str, float | None]] = {
    (DHP, 10.0): {"mean_eta_g": 0.67, "eta_g_low_flow": 0.60, "eta_g_high_flow": 0.75},
    (DHP, 20.0): {"mean_eta_g": 0.65, "eta_g_low_flow": 0.60, "eta_g_high_flow": 0.75},
    (VDP, 10.0): {"mean_eta_g": 0.55, "eta_g_low_flow": 0.40, "eta_g_high_flow": 0.80},
    (VDP, 20.0): {"mean_eta_g": 0.57, "eta_g_low_flow": 0.40, "eta_g_high_flow": 0.80},
}
PAPER_NOTE = {
    "eta_g_low_flow": "DHP: 'above 60 %'; VDP: 'lower than 40 %' (bounds, not values)",
    "eta_g_high_flow": "DHP 'around 75 %'; VDP 'close to 80 %'",
}


@dataclass
class StudyResult:
    """The study's numbers, figures and the runs behind them."""

    table: pl.DataFrame
    figures: dict[str, Figure]
    runs: dict[tuple[str, float], SimulationResult | None]
    pumps: dict[str, DigitalPump | VariableDisplacementPump]
    cycle: Cycle
    pressures: tuple[float, ...]
    quasi_static: bool
    elapsed: float = 0.0
    setup: dict[str, str] = field(default_factory=dict)


def _say(progress: Callable[[str], None] | None, message: str) -> None:
    if progress is not None:
        progress(message)


def _pumps(
    units: Sequence[FixedUnit],
    vdp_unit: VariableUnit,
    speed_range: tuple[float, float],
    cycle: Cycle,
) -> dict[str, DigitalPump | VariableDisplacementPump]:
    total = sum(unit.displacement for unit in units)
    lo, hi = speed_range
    fixed_speed = float(np.clip(1.05 * cycle.flows.max() / total, lo, hi))
    largest = max(units, key=lambda unit: unit.displacement)
    single = maps.scaled(largest, total, name=f"single {total * 2e6 * np.pi:.3g} cc/rev")
    return {
        DHP: DigitalPump(units, speed_range),
        VDP: VariableDisplacementPump(vdp_unit),
        DHP_FIXED: DigitalPump(units, speed_range, speeds=[fixed_speed]),
        SINGLE: DigitalPump([single], speed_range),
    }


def _quasi_static(
    pump: DigitalPump | VariableDisplacementPump, cycle: Cycle, load: float
) -> dict[str, float]:
    """The controller alone along the cycle (:func:`dhp.score`, as :mod:`dhp.sweep` scores)."""
    s = score(pump, cycle, load)
    return {
        "mean_eta_g": s.mean_eta_g,
        "cycle_efficiency": s.cycle_efficiency,
        "useful_efficiency": s.useful_efficiency,
        "energy_in": s.energy_in,
    }


def _at_level(frame: pl.DataFrame, level: float) -> float:
    """Mean η_g over the samples whose demand is `level`, after 0.5 s settling."""
    demand = frame["demand"].to_numpy()
    t = frame["t"].to_numpy()
    at = np.isclose(demand, level)
    # Skip the first 0.5 s of each stretch at this level.
    start = np.where(at & ~np.r_[False, at[:-1]], t, np.nan)
    last_start = np.fmax.accumulate(np.nan_to_num(start, nan=-np.inf))
    settled = at & (t - last_start >= 0.5)
    return float(frame["eta_g"].to_numpy()[settled].mean()) if settled.any() else float("nan")


def run(
    pressures: Sequence[float] = (10e6, 20e6),
    cycle: Cycle | None = None,
    units: Sequence[FixedUnit] | None = None,
    vdp: VariableUnit | None = None,
    speed_range: tuple[float, float] = (rpm(500.0), rpm(1700.0)),
    *,
    quasi_static: bool = False,
    progress: Callable[[str], None] | None = None,
) -> StudyResult:
    """Run the study; see the module docs. Pressures in Pa, speeds in rad/s.

    Returns a :class:`StudyResult` with ``table`` (one row per pump and load) and the
    paper's figure set in ``figures``. The same inputs give the same numbers.
    """
    from dhp import plot

    started = time.perf_counter()
    cycle = cycle or paper()
    units = (
        list(units)
        if units is not None
        else [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    )
    vdp_unit = vdp if vdp is not None else catalog.load("a10vo-28")
    if not all(isinstance(unit, FixedUnit) for unit in units) or not units:
        raise _dhp.InputError("units: the digital pump needs one or more fixed units")
    if not isinstance(vdp_unit, VariableUnit):
        raise _dhp.InputError("vdp: the baseline needs a variable-displacement unit")
    pressures = tuple(float(p) for p in pressures)
    for p in pressures:
        if not (np.isfinite(p) and p > 0):
            raise _dhp.InputError(f"pressures: each load must be a positive pressure, got {p}")
    pumps = _pumps(units, vdp_unit, speed_range, cycle)

    rows, runs = [], {}
    positive = cycle.flows[cycle.flows > 0]
    low, high = float(positive.min()), float(positive.max())
    jobs = [(name, p) for p in pressures for name in pumps]
    for k, (name, load) in enumerate(jobs, 1):
        _say(
            progress,
            f"[{k}/{len(jobs)}] {name} at {to_mpa(load):g} MPa"
            + (" (quasi-static)" if quasi_static else ""),
        )
        pump = pumps[name]
        row: dict[str, object] = {"pump": name, "load_mpa": to_mpa(load)}
        if quasi_static:
            qs = _quasi_static(pump, cycle, load)
            row.update(
                mean_eta_g=qs["mean_eta_g"],
                cycle_efficiency=qs["cycle_efficiency"],
                useful_efficiency=qs["useful_efficiency"],
                eta_g_low_flow=None,
                eta_g_high_flow=None,
                flow_error_rms_lpm=None,
                commutations=None,
                energy_in_kj=qs["energy_in"] / 1e3,
            )
            runs[(name, load)] = None
        else:
            result = simulate(pump, cycle, load)
            s = result.summary
            row.update(
                mean_eta_g=s.mean_eta_g,
                cycle_efficiency=s.cycle_efficiency,
                useful_efficiency=s.useful_efficiency,
                eta_g_low_flow=_at_level(result.frame, low),
                eta_g_high_flow=_at_level(result.frame, high),
                flow_error_rms_lpm=to_lpm(s.flow_error_rms),
                commutations=s.commutations,
                energy_in_kj=s.energy_in / 1e3,
            )
            runs[(name, load)] = result
        reported = PAPER.get((name, round(to_mpa(load), 6)), {})
        for key in ("mean_eta_g", "eta_g_low_flow", "eta_g_high_flow"):
            ref = reported.get(key)
            row[f"paper_{key}"] = ref
            value = row[key]
            row[f"diff_{key}"] = None if ref is None or value is None else float(value) - ref  # type: ignore[arg-type]
        rows.append(row)
    table = pl.DataFrame(rows, infer_schema_length=None)

    _say(progress, "figures")
    dhp_pump = pumps[DHP]
    assert isinstance(dhp_pump, DigitalPump)
    fixed, vdp_pump = pumps[DHP_FIXED], pumps[VDP]
    assert isinstance(fixed, DigitalPump) and isinstance(vdp_pump, VariableDisplacementPump)
    figures: dict[str, Figure] = {
        "fig3a_flow_combinations": plot.flow_combinations(fixed),
        "fig3b_flow_speed": plot.flow_speed(dhp_pump, demand=lpm(6.0)),
        "fig7_combination_efficiency": plot.combination_efficiency(dhp_pump, pressures),
        "fig8_vdp_maps": plot.unit_map(vdp_unit),
        "energy": plot.energy_bars(table),
    }
    if not quasi_static:
        dhp_runs = [runs[(DHP, p)] for p in pressures]
        vdp_runs = [runs[(VDP, p)] for p in pressures]
        figures["fig9_dhp_flow_efficiency"] = plot.cycle_traces(dhp_runs, ("flow", "eta_g"))
        figures["fig10_dhp_speed"] = plot.cycle_traces(dhp_runs, ("speed",))
        figures["fig11_vdp_flow_efficiency"] = plot.cycle_traces(vdp_runs, ("flow", "eta_g"))
    setup = {
        "cycle": f"{cycle.name}: {cycle.duration:g} s, {to_lpm(low):.3g}–{to_lpm(high):.3g} L/min",
        "loads": ", ".join(f"{to_mpa(p):g} MPa" for p in pressures),
        "DHP units": ", ".join(
            f"{u.name} ({u.displacement * 2e6 * np.pi:.3g} cm³/rev)" for u in units
        ),
        "speed range": f"{to_rpm(speed_range[0]):.0f}–{to_rpm(speed_range[1]):.0f} rpm",
        "fixed-speed DHP": f"{to_rpm(fixed.speeds[0]):.0f} rpm" if fixed.speeds else "-",
        "VDP": (
            f"{vdp_unit.name}, {vdp_unit.max_displacement * 2e6 * np.pi:.3g} cm³/rev at "
            f"{to_rpm(vdp_pump.speed):.0f} rpm, τ = {vdp_pump.tau:g} s"
        ),
        "model": "quasi-static (engine only)" if quasi_static else "full plant dynamics",
    }
    return StudyResult(
        table,
        figures,
        runs,
        pumps,
        cycle,
        pressures,
        quasi_static,
        time.perf_counter() - started,
        setup,
    )


def _agreement(table: pl.DataFrame) -> list[str]:
    """Plain sentences on where dhp's numbers agree with the paper's and where not."""
    lines = []
    for row in table.iter_rows(named=True):
        ref = row.get("paper_mean_eta_g")
        if ref is None:
            continue
        diff = row["mean_eta_g"] - ref
        verdict = "agrees" if abs(diff) <= 0.03 else "differs"
        lines.append(
            f"{row['pump']} at {row['load_mpa']:g} MPa: mean η_g {row['mean_eta_g']:.3f} against "
            f"the paper's {ref:.2f} — {verdict} ({100 * diff:+.1f} points)."
        )
    dhp_rows = table.filter(pl.col("pump") == DHP)
    vdp_rows = table.filter(pl.col("pump") == VDP)
    if dhp_rows.height and vdp_rows.height:
        gap = dhp_rows["mean_eta_g"].mean() - vdp_rows["mean_eta_g"].mean()  # type: ignore[operator]
        lines.append(
            f"The digital pump's mean η_g is {100 * gap:.1f} points above the VDP's "
            f"(the paper: 12 % higher, 10 points on average)."
        )
    lines.append(
        "The fixed-speed DHP and the single unit score well on the pump's own η_g but must "
        "deliver more than the demand at low flow (the excess goes over the relief valve): "
        "their useful efficiency, which counts only the demanded flow, is the fair comparison."
    )
    lines.append(
        "Where they differ, the causes are known: the pump maps are representative "
        "(generated by dhp.synth, calibrated to the paper's pump-level figures, not the "
        "manufacturers' charts), the duty cycle is a reconstruction (the paper prints no "
        "numbers for it), and the plant parameters the paper leaves out (bulk modulus, "
        "spool mass, outlet volumes, check-valve opening range) are dhp's documented choices."
    )
    return lines


def _markdown(table: pl.DataFrame) -> str:
    columns = table.columns

    def cell(v: object) -> str:
        if v is None:
            return "–"
        if isinstance(v, float):
            return f"{v:.3f}"
        return str(v)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.iter_rows()]
    return "\n".join(lines)


def write(result: StudyResult, out: str | Path) -> list[Path]:
    """Write results.csv, results.md, the figures (PNG and SVG) and report.html into `out`."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    csv = out / "results.csv"
    result.table.write_csv(csv)
    written.append(csv)
    md = out / "results.md"
    md.write_text(
        "# dhp study results\n\n"
        + _markdown(result.table)
        + "\n\n"
        + "\n".join(f"- {line}" for line in _agreement(result.table))
        + "\n"
    )
    written.append(md)
    images: dict[str, str] = {}
    for name, fig in result.figures.items():
        png, svg = out / f"{name}.png", out / f"{name}.svg"
        fig.savefig(png, dpi=110)
        fig.savefig(svg)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=90)
        images[name] = base64.b64encode(buffer.getvalue()).decode("ascii")
        written += [png, svg]
    report = out / "report.html"
    report.write_text(_html(result, images))
    written.append(report)
    return written


def _html(result: StudyResult, images: dict[str, str]) -> str:
    esc = html.escape
    rows = "".join(
        "<tr>"
        + "".join(
            f"<td>{esc('–' if v is None else f'{v:.3f}' if isinstance(v, float) else str(v))}</td>"
            for v in row
        )
        + "</tr>"
        for row in result.table.iter_rows()
    )
    head = "".join(f"<th>{esc(c)}</th>" for c in result.table.columns)
    setup = "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in result.setup.items())
    captions = {
        "fig3a_flow_combinations": "Figure 3a: flow of each combination at one speed",
        "fig3b_flow_speed": "Figure 3b: flow against speed, the demand and its feasible points",
        "fig7_combination_efficiency": "Figure 7: η_g of every unit and combination",
        "fig8_vdp_maps": "Figure 8: the VDP's efficiency maps",
        "fig9_dhp_flow_efficiency": "Figure 9: DHP flow and η_g over the cycle",
        "fig10_dhp_speed": "Figure 10: DHP shaft speed",
        "fig11_vdp_flow_efficiency": "Figure 11: VDP flow and η_g over the cycle",
        "energy": "Energy drawn by each pump over the cycle",
    }
    figures = "".join(
        f'<figure><img alt="{esc(captions.get(n, n))}" src="data:image/png;base64,{data}">'
        f"<figcaption>{esc(captions.get(n, n))}</figcaption></figure>"
        for n, data in images.items()
    )
    agreement = "".join(f"<li>{esc(line)}</li>" for line in _agreement(result.table))
    notes = "".join(f"<li><b>{esc(k)}</b>: {esc(v)}</li>" for k, v in PAPER_NOTE.items())
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>dhp study</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse;font-size:13px}}td,th{{border:1px solid #bbb;padding:3px 6px}}
img{{max-width:100%}}.wide{{overflow-x:auto}}figure{{margin:1.5em 0}}</style></head><body>
<h1>Digital hydraulic pump: energy-efficiency study</h1>
<p>dhp's reproduction of COB-2021-1613 ({esc(result.setup.get("model", ""))}),
computed in {result.elapsed:.1f} s.</p>
<h2>Setup</h2><table>{setup}</table>
<h2>Results</h2><div class="wide"><table><tr>{head}</tr>{rows}</table></div>
<p>Paper values: {notes}</p>
<h2>Where this agrees with the paper, and where not</h2><ul>{agreement}</ul>
<h2>Figures</h2>{figures}
</body></html>
"""


def main_progress(message: str) -> None:
    print(f"dhp study: {message}", file=sys.stderr, flush=True)
