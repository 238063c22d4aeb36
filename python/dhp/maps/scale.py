"""Units of another size from the same family: :func:`scaled` (the core scales the maps)."""

from __future__ import annotations

import math

from dhp import _dhp
from dhp._dhp import InputError
from dhp.pump.unit import FixedUnit

__all__ = ["scaled"]


def scaled(unit: FixedUnit, displacement: float, name: str | None = None) -> FixedUnit:
    """A unit of another size from the same family: the loss maps scaled by displacement.

    Scaling law (geometric similarity at equal speed and pressure, lengths ∝ D^⅓): the
    leakage paths and the rubbing areas grow with the unit's width and diameter, which
    for a family of gear pumps that differ mostly in gear width is close to linear in D.
    So ``q_loss' = q_loss·D'/D`` and ``T_loss' = T_loss·D'/D``: volumetric and mechanical
    efficiency maps are unchanged. Use it to explore sizes, not to replace a data sheet.
    The core does the scaling (``dhp_core::sweep::scaled_unit``, as design sweeps do
    outside their family's sizes).

    Args:
        unit: the unit to scale.
        displacement: the new unit's displacement, m³/rad.
        name: a label; defaults to the unit's name and the ratio (``azpw-8×1.5``).
    """
    try:
        d = float(displacement)
    except (TypeError, ValueError):
        d = math.nan
    if not (math.isfinite(d) and d > 0):
        raise InputError(f"scaled: displacement must be a positive m³/rad, got {displacement}")
    core = _dhp.scaled_unit(unit._core, d)
    ratio = d / unit.displacement
    return FixedUnit._from_core(core, name or f"{unit.name}×{ratio:.3g}", unit.report)
