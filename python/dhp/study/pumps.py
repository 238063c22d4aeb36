"""The four pumps of the study, built from the DHP's units and the VDP's variable unit."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from dhp import maps, synth
from dhp.cycles import Cycle
from dhp.pump import DigitalPump, VariableDisplacementPump
from dhp.pump.unit import FixedUnit, VariableUnit

__all__ = ["DHP", "DHP_FIXED", "SINGLE", "VDP", "study_pumps"]

DHP, VDP, DHP_FIXED, SINGLE = (
    "DHP (variable speed)",
    "VDP",
    "DHP (fixed speed)",
    "Single unit (variable speed)",
)


def single_unit(units: Sequence[FixedUnit]) -> FixedUnit:
    """One unit of the DHP's total displacement: by the loss model's own size law when
    the largest unit is a catalog gear unit, else that unit's map scaled linearly
    (losses ∝ D, which also scales the size-independent loss terms)."""
    total = sum(unit.displacement for unit in units)
    largest = max(units, key=lambda unit: unit.displacement)
    label = f"single {total * 2e6 * np.pi:.3g} cc/rev"
    if synth.family_of(largest) == "azpw":
        made = synth.unit("azpw", total, name=label)
        assert isinstance(made, FixedUnit)
        return made
    return maps.scaled(largest, total, name=label)


def study_pumps(
    units: Sequence[FixedUnit],
    vdp_unit: VariableUnit,
    speed_range: tuple[float, float],
    cycle: Cycle,
    vdp_reference: str = "nominal",
) -> dict[str, DigitalPump | VariableDisplacementPump]:
    """The four pumps (see :mod:`dhp.study`), by name."""
    total = sum(unit.displacement for unit in units)
    lo, hi = speed_range
    fixed_speed = float(np.clip(1.05 * cycle.flows.max() / total, lo, hi))
    return {
        DHP: DigitalPump(units, speed_range),
        VDP: VariableDisplacementPump(vdp_unit, reference=vdp_reference),
        DHP_FIXED: DigitalPump(units, speed_range, speeds=[fixed_speed]),
        SINGLE: DigitalPump([single_unit(units)], speed_range),
    }
