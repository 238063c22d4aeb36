"""Shared fixtures: the shipped units and the paper's pumps; a steady cycle."""

from __future__ import annotations

import numpy as np
import pytest

import dhp
from dhp import catalog, cycles

PAPER_DISPLACEMENTS = (6.36e-7, 8.75e-7, 1.27e-6)  # m³/rad, DESIGN.md


@pytest.fixture(scope="session")
def gear_units() -> list[dhp.FixedUnit]:
    return [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]


@pytest.fixture(scope="session")
def paper_dhp(gear_units: list[dhp.FixedUnit]) -> dhp.DigitalPump:
    return dhp.DigitalPump(gear_units)


@pytest.fixture(scope="session")
def ideal_dhp() -> dhp.DigitalPump:
    return dhp.DigitalPump([dhp.FixedUnit.ideal(d) for d in PAPER_DISPLACEMENTS])


@pytest.fixture(scope="session")
def paper_vdp() -> dhp.VariableDisplacementPump:
    unit = catalog.load("a10vo-28")
    assert isinstance(unit, dhp.VariableUnit)
    return dhp.VariableDisplacementPump(unit)


def constant(q: float, seconds: float = 2.0) -> cycles.Cycle:
    """A steady demand `q` (m³/s) for `seconds`."""
    return cycles.Cycle(np.array([0.0, seconds]), np.array([q, q]), name="constant")
