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
from dhp._lib.extrapolation import ExtrapolationWarning
from dhp.plant.score import score
from dhp.plant.summary import Summary
from dhp.pump import DigitalPump, OperatingPoint, VariableDisplacementPump
from dhp.pump.unit import FixedUnit, PeakEfficiency, VariableUnit

if TYPE_CHECKING:
    from dhp import catalog as catalog
    from dhp import cli as cli
    from dhp import control as control
    from dhp import cycles as cycles
    from dhp import drives as drives
    from dhp import export as export
    from dhp import maps as maps
    from dhp import plant as plant
    from dhp import plot as plot
    from dhp import pump as pump
    from dhp import study as study
    from dhp import sweep as sweep
    from dhp import synth as synth
    from dhp import units as units
    from dhp._lib.fileformat import FileFormat as FileFormat
    from dhp.control.schedule import Schedule as Schedule
    from dhp.control.schedule import schedule as schedule
    from dhp.plant.simulation import SimulationResult as SimulationResult
    from dhp.plant.simulation import simulate as simulate
    from dhp.plant.simulation import simulate_many as simulate_many

#: The public submodules, imported by :func:`__getattr__` on first access.
SUBMODULES = (
    "catalog",
    "cli",
    "control",
    "cycles",
    "drives",
    "export",
    "maps",
    "plot",
    "plant",
    "pump",
    "study",
    "sweep",
    "synth",
    "units",
)

#: Modules that moved in 0.3.0, still importable for one release (their names warn).
MOVED = ("scheduling", "scoring", "simulation", "summary", "switching")

# Public names whose module is imported on first access: name -> module.
_LAZY = {
    "FileFormat": "dhp._lib.fileformat",
    "Schedule": "dhp.control.schedule",
    "SimulationResult": "dhp.plant.simulation",
    "schedule": "dhp.control.schedule",
    "simulate": "dhp.plant.simulation",
    "simulate_many": "dhp.plant.simulation",
}

__all__ = [
    "Circuit",
    "ControlSettings",
    "DhpError",
    "DigitalPump",
    "ExtrapolationWarning",
    "FileFormat",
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
    "simulate_many",
]


def __getattr__(name: str) -> Any:
    if name in SUBMODULES or name in MOVED:
        return importlib.import_module(f"dhp.{name}")
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'dhp' has no attribute '{name}'")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__, *SUBMODULES})
