"""dhp: design and evaluate variable-speed digital hydraulic pumps.

SI units throughout (m³/rad, rad/s, Pa, m³/s, N·m, W); see :mod:`dhp.units`.

The pump types, :func:`score` and the error classes are here at once; the submodules
(:mod:`dhp.catalog`, :mod:`dhp.cycles`, :mod:`dhp.drives`, :mod:`dhp.export`, :mod:`dhp.maps`,
:mod:`dhp.plot`, :mod:`dhp.study`, :mod:`dhp.sweep`, :mod:`dhp.synth`, :mod:`dhp.units`,
…), :func:`schedule` and :func:`simulate` load on first use (SPEC 1, as scipy does), so
``import dhp`` stays quick and imports no matplotlib until a figure is drawn:

>>> import dhp
>>> dhp.catalog.load("azpw-4").name
'azpw-4'
>>> "plot" in dir(dhp) and "sweep" in dir(dhp)  # listed before they are imported
True
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from dhp._dhp import (
    Circuit,
    ControlSettings,
    DhpError,
    InfeasibleError,
    InputError,
    IntegratorSettings,
    LoadSensing,
    MapError,
    Policy,
    SimulationError,
    SimulationOptions,
    __version__,
)
from dhp._extrapolation import ExtrapolationWarning
from dhp._unit import FixedUnit, PeakEfficiency, VariableUnit
from dhp.pump import DigitalPump, OperatingPoint, VariableDisplacementPump
from dhp.scoring import score
from dhp.summary import Summary

if TYPE_CHECKING:
    from dhp import catalog as catalog
    from dhp import cli as cli
    from dhp import cycles as cycles
    from dhp import drives as drives
    from dhp import export as export
    from dhp import maps as maps
    from dhp import plot as plot
    from dhp import pump as pump
    from dhp import scheduling as scheduling
    from dhp import scoring as scoring
    from dhp import simulation as simulation
    from dhp import study as study
    from dhp import summary as summary
    from dhp import sweep as sweep
    from dhp import synth as synth
    from dhp import units as units
    from dhp.scheduling import Schedule as Schedule
    from dhp.scheduling import schedule as schedule
    from dhp.simulation import SimulationResult as SimulationResult
    from dhp.simulation import simulate as simulate

#: The public submodules, imported by :func:`__getattr__` on first access.
SUBMODULES = (
    "catalog",
    "cli",
    "cycles",
    "drives",
    "export",
    "maps",
    "plot",
    "pump",
    "scheduling",
    "scoring",
    "simulation",
    "study",
    "summary",
    "sweep",
    "switching",
    "synth",
    "units",
)

# Public names whose module is imported on first access: name -> module.
_LAZY = {
    "Schedule": "dhp.scheduling",
    "SimulationResult": "dhp.simulation",
    "schedule": "dhp.scheduling",
    "simulate": "dhp.simulation",
}

__all__ = [
    "Circuit",
    "ControlSettings",
    "DhpError",
    "DigitalPump",
    "ExtrapolationWarning",
    "FixedUnit",
    "InfeasibleError",
    "InputError",
    "IntegratorSettings",
    "LoadSensing",
    "MapError",
    "OperatingPoint",
    "PeakEfficiency",
    "Policy",
    "Schedule",
    "SimulationError",
    "SimulationOptions",
    "SimulationResult",
    "Summary",
    "VariableDisplacementPump",
    "VariableUnit",
    "__version__",
    "schedule",
    "score",
    "simulate",
]


def __getattr__(name: str) -> Any:
    if name in SUBMODULES:
        return importlib.import_module(f"dhp.{name}")
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'dhp' has no attribute '{name}'")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__, *SUBMODULES})
