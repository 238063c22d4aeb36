"""The study's files: results, claims and sensitivity tables (CSV and Markdown), the
figures (PNG and SVG) and one self-contained ``report.html``.

The CSV files are the frames :func:`dhp.study.run` returns, SI, each column named with
its unit (``energy_in_j``, ``load_pressure_pa``); the tables of ``results.md`` and
``report.html`` are the same in the units people read (``energy_in_kj``,
``load_pressure_mpa``: :func:`dhp.study.in_display_units`).

Files are written into a temporary folder beside `out` and moved in when all are
written; ``study-complete.json`` is written last, so a folder without it holds an
interrupted or failed run.
"""

from __future__ import annotations

import base64
import html
import io
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import polars as pl

from dhp import _dhp
from dhp._lib.display import in_display_units
from dhp.study.pumps import DHP, VDP
from dhp.study.wire import duty, verdict

if TYPE_CHECKING:
    from dhp.study.compute import StudyResult

__all__ = ["COMPLETE", "write"]

#: Written last: its presence says the folder holds a whole study.
COMPLETE = "study-complete.json"

CAPTIONS = {
    "fig3a_flow_combinations": "Figure 3a: flow of each combination at one speed",
    "fig3b_flow_speed": "Figure 3b: flow against speed, the demand and its feasible points",
    "fig7_combination_efficiency": "Figure 7: η_g of every unit and combination",
    "fig8_vdp_maps": "Figure 8: the VDP's efficiency maps",
    "fig9_dhp_flow_efficiency": "Figure 9: DHP flow and η_g over the cycle",
    "fig10_dhp_speed": "Figure 10: DHP shaft speed",
    "fig11_vdp_flow_efficiency": "Figure 11: VDP flow and η_g over the cycle",
    "energy": "Energy drawn by each pump over the cycle",
}

METRICS = (
    "mean_eta_g is the paper's metric: the time mean of the global efficiency at the "
    "pump outlets (each unit's real flow at its own outlet pressure, §3.1), over the time "
    "with a demand; mean_eta_system is the same after the check and on/off valves. "
    "cycle_efficiency and pump_efficiency are energy-based (system, outlets); "
    "useful_efficiency counts the demand only as far as it was met; shortfall is the "
    "share of the demanded volume not delivered."
)


def _cell(v: object) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:.3f}"
    return str(v)


def _markdown(table: pl.DataFrame) -> str:
    table = in_display_units(table)
    lines = ["| " + " | ".join(table.columns) + " |", "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in table.iter_rows()]
    return "\n".join(lines)


def _html_table(table: pl.DataFrame) -> str:
    table = in_display_units(table)
    esc = html.escape
    head = "".join(f"<th>{esc(c)}</th>" for c in table.columns)
    rows = "".join(
        "<tr>" + "".join(f"<td>{esc(_cell(v))}</td>" for v in row) + "</tr>"
        for row in table.iter_rows()
    )
    return f'<div class="wide"><table><tr>{head}</tr>{rows}</table></div>'


def sensitivity_means(sensitivity: pl.DataFrame) -> pl.DataFrame:
    """The sensitivity rows as one row per variant, a column of mean η_g per pump and load."""
    if sensitivity.height == 0:
        return sensitivity
    keyed = sensitivity.with_columns((pl.col("pump") + " " + pl.col("load")).alias("case"))
    return keyed.pivot("case", index="variant", values="mean_eta_g", maintain_order=True)


def explanation(result: StudyResult) -> list[str]:
    """Plain sentences: what agrees, what not, and why."""
    c = result.claims
    if None in result.load_pressures:
        lines = [
            "The paper's claims are about its own cycle against relief-valve loads of 10 and "
            "20 MPa; this cycle runs against its own pressures (load sensing), so they are "
            "not checked: the table's energies are the answer."
        ]
    else:
        lines = [
            f"{(c['verdict'] == 'pass').sum()} of {c.height} claims of the paper pass, "
            f"{(c['verdict'] == 'fail').sum()} fail, {(c['verdict'] == 'not run').sum()} "
            "were not run (a load the paper used was not given)."
        ]
    for row in c.filter(pl.col("verdict") == "fail").iter_rows(named=True):
        dhp, paper = _cell(row["dhp"]), _cell(row["paper"])
        lines.append(f"{row['claim']}: dhp {dhp} against {paper} — {row['cause']}.")
    table = result.table
    for pump in (DHP, VDP):
        rows = table.filter(pl.col("pump") == pump).iter_rows(named=True)
        for row in rows:
            lines.append(
                f"{pump} at {row['load']}: mean η_g {row['mean_eta_g']:.3f} at the "
                f"pump outlets, {row['mean_eta_system']:.3f} after the valves "
                f"(valve losses {100 * (row['mean_eta_g'] - row['mean_eta_system']):.1f} points)."
            )
    vdp = table.filter(pl.col("pump") == VDP)
    if vdp.height and vdp["max_displacement_fraction"].null_count() < vdp.height:
        eps = float(vdp["max_displacement_fraction"].drop_nulls().to_numpy().max())
        short = float(vdp["shortfall"].to_numpy().max())
        lines.append(
            "The VDP runs the paper's displacement reference ε = q/(ω·D): it reaches at most "
            f"ε = {eps:.3f} and delivers {100 * short:.1f} % less volume than demanded at "
            "worst (its leakage, not made up)."
        )
    lines.append(
        "The fixed-speed DHP and the single unit score well on the pump's own η_g but must "
        "deliver more than the demand at low flow (the excess goes over the relief valve, "
        "under load sensing over the safety valve: the model has no bypass compensator): "
        "their useful efficiency, which counts only the demanded flow, is the fair comparison."
    )
    lines.append(
        "The plant parameters the paper leaves out are dhp's documented choices (bulk "
        "modulus 1 GPa, relief spool 0.01 kg, 2 cm³ unit outlets, check valve fully open "
        "0.05 MPa above cracking, relief valve without flow force as the paper's Eq. 5–6); "
        "the sensitivity table shows how much each moves the means."
    )
    return lines


def _html(result: StudyResult, images: dict[str, str]) -> str:
    esc = html.escape
    setup = "".join(f"<tr><th>{esc(k)}</th><td>{esc(v)}</td></tr>" for k, v in result.setup.items())
    figures = "".join(
        f'<figure><img alt="{esc(CAPTIONS.get(n, n))}" src="data:image/png;base64,{data}">'
        f"<figcaption>{esc(CAPTIONS.get(n, n))}</figcaption></figure>"
        for n, data in images.items()
    )
    lines = "".join(f"<li>{esc(line)}</li>" for line in explanation(result))
    cycle_doc = esc(_cycle_note(result))
    switching = (
        "<h2>Switching policies (DHP)</h2><p>Shaft energy and commutations of each "
        "policy, and of the optimal plan at several penalties per commutation "
        "(<code>dhp.schedule</code>), quasi-statically and in the plant.</p>"
        f"{_html_table(result.policies)}"
        if result.policies.height
        else ""
    )
    wire = (
        "<h2>From the wire (electric drives)</h2><p>The DHP on each variable-speed drive "
        "(with the shaft's dynamics and with an ideal speed source) and the VDP on its "
        "fixed-speed motor: electrical energy, wire-to-oil efficiency, and each drive's "
        "duty (its thermal torque against its rated torque, the peak against its torque "
        "limit, the time above rated torque and outside the speed range).</p>"
        f"{_html_table(result.wire)}<ul>"
        + "".join(f"<li>{esc(line)}</li>" for line in verdict(result.wire, result.table))
        + "</ul><h3>The drives' duty</h3><ul>"
        + "".join(f"<li>{esc(line)}</li>" for line in duty(result.wire))
        + "</ul>"
        if result.wire.height
        else ""
    )
    sensitivity = (
        f"<h2>Sensitivity to what the paper leaves open</h2>"
        f"<p>Mean η_g (pump outlets) of the DHP and the VDP under each variant.</p>"
        f"{_html_table(sensitivity_means(result.sensitivity))}"
        if result.sensitivity.height
        else ""
    )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>dhp study</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}}
table{{border-collapse:collapse;font-size:13px}}td,th{{border:1px solid #bbb;padding:3px 6px}}
img{{max-width:100%}}.wide{{overflow-x:auto}}figure{{margin:1.5em 0}}</style></head><body>
<h1>Digital hydraulic pump: energy-efficiency study</h1>
<p>dhp's reproduction of COB-2021-1613 ({esc(result.setup.get("model", ""))}),
computed in {result.elapsed:.1f} s.</p>
<h2>Setup</h2><table>{setup}</table>
<p>{cycle_doc}</p>
<h2>Results</h2>{_html_table(result.table)}
<p>{esc(METRICS)}</p>
<h2>The paper's claims, checked</h2>{_html_table(result.claims)}
<h2>Where this agrees with the paper, and where not</h2><ul>{lines}</ul>
{wire}
{sensitivity}
{switching}
<h2>Figures</h2>{figures}
</body></html>
"""


def _cycle_note(result: StudyResult) -> str:
    from dhp import cycles

    if result.cycle.name == "paper":
        return "The duty cycle: " + " ".join((cycles.__doc__ or "").split("\n\n")[1].split())
    return f"The duty cycle: '{result.cycle.name}', given by the user."


def _prepare(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise _dhp.InputError(f"out: {out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _dhp.InputError(f"out: cannot create the folder {out}: {exc.strerror}") from exc
    if not os.access(out, os.W_OK):
        raise _dhp.InputError(f"out: the folder {out} is not writable")
    (out / COMPLETE).unlink(missing_ok=True)


def write(result: StudyResult, out: str | Path) -> list[Path]:
    """Write the study's files into `out` (see the module docs); returns their paths."""
    out = Path(out)
    _prepare(out)
    staging = Path(tempfile.mkdtemp(prefix=".dhp-study-", dir=out))
    try:
        names = _write_into(result, staging)
        written = []
        for name in names:
            os.replace(staging / name, out / name)
            written.append(out / name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    marker = out / COMPLETE
    marker.write_text(
        json.dumps({"files": [p.name for p in written], "elapsed_s": round(result.elapsed, 3)})
    )
    return [*written, marker]


def _write_into(result: StudyResult, folder: Path) -> list[str]:
    names = []
    result.table.write_csv(folder / "results.csv")
    result.claims.write_csv(folder / "claims.csv")
    names += ["results.csv", "claims.csv"]
    if result.sensitivity.height:
        result.sensitivity.write_csv(folder / "sensitivity.csv")
        names.append("sensitivity.csv")
    if result.policies.height:
        result.policies.write_csv(folder / "policies.csv")
        names.append("policies.csv")
    if result.wire.height:
        result.wire.write_csv(folder / "wire_to_oil.csv")
        names.append("wire_to_oil.csv")
    md = "# dhp study results\n\n" + _markdown(result.table) + "\n\n" + METRICS + "\n\n"
    md += "## The paper's claims, checked\n\n" + _markdown(result.claims) + "\n\n"
    md += "\n".join(f"- {line}" for line in explanation(result)) + "\n"
    if result.sensitivity.height:
        md += "\n## Sensitivity (mean η_g)\n\n" + _markdown(sensitivity_means(result.sensitivity))
        md += "\n"
    if result.wire.height:
        md += "\n## From the wire (electric drives)\n\n" + _markdown(result.wire) + "\n\n"
        md += "\n".join(f"- {line}" for line in verdict(result.wire, result.table)) + "\n"
        md += "\n### The drives' duty\n\n"
        md += "\n".join(f"- {line}" for line in duty(result.wire)) + "\n"
    if result.policies.height:
        md += "\n## Switching policies (DHP)\n\n" + _markdown(result.policies) + "\n"
    (folder / "results.md").write_text(md)
    names.append("results.md")
    images: dict[str, str] = {}
    for name, fig in result.figures.items():
        fig.savefig(folder / f"{name}.png", dpi=110)
        fig.savefig(folder / f"{name}.svg")
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=90)
        images[name] = base64.b64encode(buffer.getvalue()).decode("ascii")
        names += [f"{name}.png", f"{name}.svg"]
    (folder / "report.html").write_text(_html(result, images))
    names.append("report.html")
    return names
