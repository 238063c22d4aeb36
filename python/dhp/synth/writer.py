"""The shipped catalogue: the four CSVs and ``PROVENANCE.md``, written deterministically.

``python -m dhp.synth python/dhp/data`` calls :func:`write_catalog`. The calibration
section of ``PROVENANCE.md`` (targets, achieved figures, met / not met) is computed by
``tools/calibrate_synth.py`` through dhp's engine; :func:`write_catalog` writes the text
it is given, or keeps the section already in the file.
"""

from __future__ import annotations

import pathlib
from dataclasses import fields

import polars as pl

from dhp.synth.families import GEAR_MODEL, PISTON_MODEL, UNITS
from dhp.synth.model import DENSITY, VISCOSITY, LossModel
from dhp.synth.sheet import table

__all__ = ["CALIBRATION_BEGIN", "CALIBRATION_END", "calibration_section", "write_catalog"]

#: Markers around the calibration section of ``PROVENANCE.md``.
CALIBRATION_BEGIN = "<!-- calibration: begin (written by tools/calibrate_synth.py) -->"
CALIBRATION_END = "<!-- calibration: end -->"

_NO_CALIBRATION = (
    "## Calibration\n\n"
    "Not computed yet: run `python tools/calibrate_synth.py python/dhp/data` from the\n"
    "repository root.\n"
)

_MEANING = {
    "mu": ("Pa·s", "dynamic viscosity"),
    "c_s": ("-", "leakage ∝ D (gear: tooth tips; piston: valve plate, slippers, bores)"),
    "c_s_eps": ("-", "leakage ∝ ε·D (piston engagement shortens with stroke)"),
    "k_s": ("m³", "size-independent leakage (gear: bushings / side plates)"),
    "c_v": ("-", "viscous drag ∝ D (piston: barrel on valve plate, slippers)"),
    "c_v_eps": ("-", "viscous drag ∝ ε·D (pistons sliding in their bores)"),
    "k_v": ("m³", "size-independent viscous drag (gear faces, shaft)"),
    "c_f": ("-", "Coulomb friction ∝ Δp·D (gear bushings; valve plate, slippers)"),
    "c_f_eps": ("-", "Coulomb friction ∝ Δp·ε·D (piston side forces)"),
    "c_h_eps": ("1/Pa", "friction ∝ Δp²·ε·D (mixed lubrication of pistons)"),
    "t_0": ("N·m", "constant friction (shaft seal, bearings)"),
}


def calibration_section(text: str) -> str | None:
    """The calibration section of a ``PROVENANCE.md`` text (markers excluded), if any."""
    begin, end = text.find(CALIBRATION_BEGIN), text.find(CALIBRATION_END)
    if begin < 0 or end < begin:
        return None
    return text[begin + len(CALIBRATION_BEGIN) : end].strip("\n") + "\n"


def _provenance(tables: dict[str, pl.DataFrame], calibration: str) -> str:
    """Text of PROVENANCE.md: files, model and coefficients, then the calibration."""
    lines = [
        "# Provenance of the shipped pump data",
        "",
        "**These are representative data, NOT the manufacturer's data.** They were generated",
        "by `dhp.synth` (python/dhp/synth/) from a Wilson / McCandlish-Dorey loss model whose",
        "coefficients were calibrated to the pump-level figures reported in COB-2021-1613",
        '("Digital hydraulic pump: an energy efficiency study"), and written out in the form of',
        "a digitised manufacturer table. The Rexroth AZPW charts and the A10VO maps the paper",
        "used are not available; the names `azpw-*` / `a10vo-28` say which pump *type* each",
        "file represents, nothing more.",
        "",
        "Regenerate (deterministic; no timestamps), from the repository root:",
        "",
        "    python -m dhp.synth python/dhp/data           # the CSVs and this file",
        "    python tools/calibrate_synth.py python/dhp/data  # the same, and the calibration",
        "",
        "## Files",
        "",
        "| file | represents | rows | columns |",
        "|---|---|---|---|",
    ]
    for name, df in tables.items():
        lines.append(
            f"| `{name}.csv` | {UNITS[name].description} | {df.height} | {', '.join(df.columns)} |"
        )
    lines += [
        "",
        "Fixed units: speeds 400-2000 rpm every 100 rpm at 10, 50, 100, 150, 200, 250 bar.",
        "Variable unit: speeds 750, 1050, 1500, 1800 rpm; 20, 50, 100, 150, 200, 250, 280 bar;",
        "displacement fractions 0.05, then 0.1-1.0 every 0.1",
        "(`displacement_cc_rev` is the maximum).",
        "`flow_lpm` is the delivered flow, `torque_nm` the shaft torque. Rows with delivered",
        "flow <= 0 or volumetric efficiency < 5 % are omitted, as on a data sheet. Values are",
        "rounded like a data sheet (flow 0.01 L/min, torque 0.01 N·m); rounding never makes",
        "η_v or η_m exceed 1. At the lowest pressures the leakage is of the order of the",
        "rounding step, so a leakage coefficient derived there is coarse, as with real charts.",
        "",
        "## Model",
        "",
        f"Fluid: ISO VG 46 mineral oil at 50 °C, ν ≈ 30 mm²/s, ρ = {DENSITY:g} kg/m³,",
        f"μ = {VISCOSITY:g} Pa·s. For displacement D [m³/rad], fraction ε (1 for fixed units),",
        "speed ω [rad/s] and pressure rise Δp [Pa]:",
        "",
        "    q_loss = Δp/μ · (c_s·D + c_s_eps·ε·D + k_s)                                [m³/s]",
        "    T_loss = μ·ω·(c_v·D + c_v_eps·ε·D + k_v) + |Δp|·(c_f·D + c_f_eps·ε·D)",
        "             + c_h_eps·Δp²·ε·D + t_0                                          [N·m]",
        "    flow   = ω·ε·D − q_loss,   torque = Δp·ε·D + T_loss",
        "",
        "| coefficient | unit | meaning | azpw-4 / -5.5 / -8 | a10vo-28 |",
        "|---|---|---|---|---|",
    ]
    for f in fields(LossModel):
        unit_s, text = _MEANING[f.name]
        lines.append(
            f"| `{f.name}` | {unit_s} | {text} "
            f"| {getattr(GEAR_MODEL, f.name):g} | {getattr(PISTON_MODEL, f.name):g} |"
        )
    lines += [
        "",
        "The three gear units share one frame (same gear profile, width ∝ D), hence one model;",
        "the width-independent terms k_s, k_v, t_0 make the smaller units relatively worse.",
        '`dhp.synth.unit("azpw", D)` (or `"a10vo"`) makes a unit of any size by this size',
        "law; `dhp.maps.scaled` (losses ∝ D) is for maps whose model is not known.",
        "What each coefficient of the piston pump stands for, and why it has its value, is",
        "in `python/dhp/synth/families.py`.",
        "",
        CALIBRATION_BEGIN,
        calibration.strip("\n"),
        CALIBRATION_END,
        "",
    ]
    return "\n".join(lines)


def write_catalog(
    directory: str | pathlib.Path, calibration: str | None = None
) -> list[pathlib.Path]:
    """Write the four catalogue CSVs and PROVENANCE.md into ``directory``.

    Files: ``azpw-4.csv``, ``azpw-5.5.csv``, ``azpw-8.csv``, ``a10vo-28.csv`` (each
    :func:`~dhp.synth.table` with its defaults) and ``PROVENANCE.md`` (model,
    coefficients, and the calibration section). The directory is created if needed;
    existing files are overwritten.

    Args:
        directory: output directory.
        calibration: Markdown of the calibration section (targets, achieved figures,
            met / not met), as ``tools/calibrate_synth.py`` computes it. ``None`` keeps
            the section of the ``PROVENANCE.md`` already in ``directory`` (or, if there
            is none, writes a note saying how to compute it).

    Returns:
        The paths written, CSVs first.
    """
    out = pathlib.Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    provenance = out / "PROVENANCE.md"
    if calibration is None:
        existing = provenance.read_text(encoding="utf-8") if provenance.is_file() else ""
        calibration = calibration_section(existing) or _NO_CALIBRATION
    tables = {name: table(unit) for name, unit in UNITS.items()}
    paths: list[pathlib.Path] = []
    for name, df in tables.items():
        path = out / f"{name}.csv"
        df.write_csv(path)
        paths.append(path)
    provenance.write_text(_provenance(tables, calibration), encoding="utf-8")
    paths.append(provenance)
    return paths
