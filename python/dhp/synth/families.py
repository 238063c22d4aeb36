r"""The calibrated pump families, the shipped units, and units of any size.

Two families, each one :class:`~dhp.synth.model.LossModel` whose size law is the
model's own (terms ∝ D grow with the unit, ``k_s``, ``k_v``, ``t_0`` do not):

External gear pumps, AZPW type (family ``"azpw"``; shipped ``azpw-4``, ``azpw-5.5``,
``azpw-8``). The sizes share one frame (same gear profile, different gear width b, so
D ∝ b) and therefore one model; the ε terms are zero, so ε has no effect:

* c_s  = 6.8e-9   [-]    tooth-tip leakage, across the gear width (∝ D)
* k_s  = 4.3e-15  [m³]   lateral (bushing / side-plate) leakage, width-independent;
  it makes the smaller units relatively leakier
* c_v  = 6.0e4    [-]    viscous drag in the tip and bushing gaps (∝ D)
* k_v  = 0.025    [m³]   viscous drag of the gear faces and shaft, width-independent
* c_f  = 0.21     [-]    bushing friction under the hydraulic load (∝ Δp·b ∝ Δp·D)
* t_0  = 0.35     [N·m]  shaft seal and no-load bearing friction

Axial piston pump, A10VO type (family ``"a10vo"``; shipped ``a10vo-28``,
D = D_max = 28 cm³/rev). Recalibrated for issue 13: besides the figures it met before,
its η_g over the cycle's displacements is now higher at 20 MPa than at 10 MPa, as in
the paper's Fig. 11b, which the paper explains by the pump's high mechanical efficiency
near 17 MPa. That needs η_m to rise more from 10 to 20 MPa, and η_v to lose less
between them, than before. Coefficients (previous value in brackets where changed):

* c_s = 3.0e-9 [7.5e-9] [-]: leakage of the valve plate, slippers and piston bores,
  gaps pressurised every revolution whatever the swash angle, so (almost) independent
  of ε: η_v still collapses at small ε. Smaller: the pump is tighter (η_v at full
  stroke, 20 MPa, 1050 rpm 0.972, was 0.941), so doubling Δp costs less volumetric
  efficiency at large ε than it gains in mechanical efficiency.
* c_s_eps = 1.0e-9 [-]: the leakage that grows with stroke (shorter piston engagement).
* c_v = 2.4e5 [1.5e5] [-]: viscous drag of the barrel on the valve plate and of the
  slippers on the swash plate (their sliding speed does not depend on ε). Larger, and
* c_v_eps = 5.0e4 [1.6e5] [-]: viscous drag of the pistons in their bores (∝ stroke
  ∝ ε). Smaller: about the same viscous drag at full stroke (3.7 N·m instead of
  3.9 N·m at 1050 rpm), carried by the barrel and slipper films that dominate it in an
  axial piston pump rather than by the pistons, so more of it stays at small ε.
* t_0 = 3.1 [2.0] [N·m]: shaft seal and bearings, independent of speed and pressure.
  With the two above, the pressure-independent loss torque
  A = μ·ω·D·(c_v + c_v_eps·ε) + t_0 is 6.7 N·m instead of 5.7 N·m at ε = 0.86,
  1050 rpm. A dominates the losses at 10 MPa, so η_m rises with pressure (A/Δp falls)
  until friction growing faster than Δp takes over; the larger ε-independent part also
  keeps small displacements below 40 % η_g at 20 MPa, with the smaller leakage.
* c_f = 0.004 [-]: valve-plate and slipper friction (hydrostatically balanced, ∝ Δp).
* c_f_eps = 0.011 [-]: piston side-force friction (side force ∝ Δp·tan α ∝ Δp·ε).
* c_h_eps = 6.0e-9 [5.1e-9] [1/Pa]: mixed lubrication of the pistons under high side
  load, friction growing faster than Δp, so η_m has a maximum at
  Δp* = √(A/(c_h_eps·ε·D)). Larger in proportion to A, so the maximum stays at
  17 MPa at ε = 0.86, 1050 rpm (the paper: "high mechanical efficiency in operating
  regions close to 170 bar", for a pump rated 250 bar); η_m there is 0.80 at 10 MPa,
  0.82 at 17 and 20 MPa.
* all other coefficients zero.

The figures each map meets (and those it does not) are computed by
``tools/calibrate_synth.py`` through dhp's own engine and written into
``data/PROVENANCE.md``. Calibration targets are the paper's pump-level statements, never
its cycle means (DHP 67 / 65 %, VDP 55 / 57 %).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, overload

import tomllib

from dhp import maps
from dhp._dhp import InputError
from dhp.pump.unit import FixedUnit, VariableUnit
from dhp.synth.model import LossModel, SynthUnit
from dhp.synth.sheet import table
from dhp.units import M3RAD_PER_CC_REV

__all__ = ["FAMILIES", "UNITS", "Family", "family_of", "unit"]

#: The coefficients of both families, in their one source (``loss_models.toml`` beside
#: this module, which the core's test fixtures embed too).
COEFFICIENTS: dict[str, dict[str, float]] = tomllib.loads(
    (Path(__file__).parent / "loss_models.toml").read_text(encoding="utf-8")
)

#: Shared model of the AZPW-type gear pumps (one frame, sizes differ by gear width).
GEAR_MODEL = LossModel(**COEFFICIENTS["azpw"])

#: Model of the A10VO-type axial piston pump (see the module docs for each coefficient).
PISTON_MODEL = LossModel(**COEFFICIENTS["a10vo"])


@dataclass(frozen=True)
class Family:
    """A family of units sharing one loss model; members differ in displacement only.

    Attributes:
        name: family name, the stem of its members' names (``'azpw'``).
        kind: ``'fixed'`` or ``'variable'``.
        model: the family's :class:`LossModel`.
        label: description of a member; ``{cc}`` is replaced by its size in cm³/rev.
    """

    name: str
    kind: str
    model: LossModel
    label: str

    def member(self, displacement: float, name: str | None = None) -> SynthUnit:
        """The family's unit of ``displacement`` [m³/rad] (the maximum, if variable)."""
        cc = displacement / M3RAD_PER_CC_REV
        return SynthUnit(
            name or f"{self.name}-{cc:g}",
            self.kind,
            displacement,
            self.model,
            self.label.format(cc=f"{cc:g}"),
        )


#: The two calibrated families, by name.
FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "azpw",
            "fixed",
            GEAR_MODEL,
            "External gear pump, {cc} cm³/rev (AZPW-type), representative",
        ),
        Family(
            "a10vo",
            "variable",
            PISTON_MODEL,
            "Axial piston variable pump, {cc} cm³/rev max (A10VO-type), representative",
        ),
    )
}

#: The four shipped catalogue units, by name (the CSV file stems).
UNITS: dict[str, SynthUnit] = {
    u.name: u
    for u in (
        FAMILIES["azpw"].member(4.0 * M3RAD_PER_CC_REV, "azpw-4"),
        FAMILIES["azpw"].member(5.5 * M3RAD_PER_CC_REV, "azpw-5.5"),
        FAMILIES["azpw"].member(8.0 * M3RAD_PER_CC_REV, "azpw-8"),
        FAMILIES["a10vo"].member(28.0 * M3RAD_PER_CC_REV, "a10vo-28"),
    )
}


_SOURCE = "dhp.synth.unit"  # how unit() labels the units it makes (their report.source)


@overload
def unit(family: Literal["azpw"], displacement: float, *, name: str | None = None) -> FixedUnit: ...
@overload
def unit(
    family: Literal["a10vo"], displacement: float, *, name: str | None = None
) -> VariableUnit: ...
@overload
def unit(
    family: str, displacement: float, *, name: str | None = None
) -> FixedUnit | VariableUnit: ...
def unit(family: str, displacement: float, *, name: str | None = None) -> FixedUnit | VariableUnit:
    """A unit of any displacement from a calibrated family, by the model's own size law.

    The family's loss model is evaluated at ``displacement`` on the catalogue grid
    (:func:`dhp.synth.table` with its default speeds, pressures and fractions, not
    rounded: the model itself, without a data sheet's 0.01 L/min / 0.01 N·m steps) and
    read back through :func:`dhp.maps.read_frame`, the ingestion path of the shipped
    files and of a user's data. At the shipped sizes it reproduces the shipped units up
    to the data-sheet rounding.

    Unlike :func:`dhp.maps.scaled` (losses ∝ D, for a user's map whose model is not
    known), the size-independent terms (``k_s``, ``k_v``, ``t_0``) stay the same size,
    so a large gear unit is relatively better than its smaller sibling scaled up.

    Args:
        family: ``'azpw'`` (external gear, fixed) or ``'a10vo'`` (axial piston, variable).
        displacement: m³/rad (the maximum, for a variable unit).
        name: the unit's label; default ``'<family>-<cc/rev>'``, e.g. ``'azpw-17.5'``.

    Returns:
        A :class:`dhp.FixedUnit` (``'azpw'``) or :class:`dhp.VariableUnit` (``'a10vo'``).

    Raises:
        KeyError: for an unknown family.
        dhp.InputError: for a displacement that is not a positive finite number.
    """
    if family not in FAMILIES:
        raise KeyError(f"no synth family '{family}'; known: {', '.join(sorted(FAMILIES))}")
    try:
        d = float(displacement)
    except (TypeError, ValueError):
        d = math.nan
    if not (math.isfinite(d) and d > 0.0):
        raise InputError(f"displacement must be a positive m³/rad, got {displacement!r}")
    spec = FAMILIES[family].member(d, name)
    frame = table(spec, decimals=False).drop("displacement_cc_rev")
    cc = spec.displacement / M3RAD_PER_CC_REV
    return maps.read_frame(
        frame,
        spec.displacement,
        source=f"{_SOURCE}({family!r}, {cc:g} cm³/rev)",
        name=spec.name,
    )


def family_of(unit: FixedUnit | VariableUnit) -> str | None:
    """The calibrated family a unit comes from, if its loss model is known here.

    Known: a shipped unit as :func:`dhp.catalog.load` reads it (its map was read from
    dhp's own data file of that name) and a unit made by :func:`unit`. Anything else is
    a user's map, whose loss model is not known: ``None``. Use it to pick the size law,
    :func:`unit` for a known family and :func:`dhp.maps.scaled` otherwise.

    Args:
        unit: a :class:`dhp.FixedUnit` or :class:`dhp.VariableUnit`.

    Returns:
        ``'azpw'``, ``'a10vo'`` or ``None``.
    """
    from dhp import catalog

    report = getattr(unit, "report", None)
    source = getattr(report, "source", None)
    if not isinstance(source, str):
        return None
    for family in FAMILIES:
        if source.startswith(f"{_SOURCE}({family!r},"):
            return family
    spec = UNITS.get(unit.name)
    if spec is None or source != str(catalog.path(unit.name)):
        return None
    size = unit.displacement if isinstance(unit, FixedUnit) else unit.max_displacement
    if not math.isclose(size, spec.displacement, rel_tol=1e-9):  # e.g. maps.scaled(...)
        return None
    return next(f.name for f in FAMILIES.values() if f.model is spec.model)
