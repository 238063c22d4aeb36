"""dhp: design and evaluate variable-speed digital hydraulic pumps.

SI units throughout (m³/rad, rad/s, Pa, m³/s, N·m, W); see :mod:`dhp.units`.
"""

from dhp._dhp import (
    Circuit,
    DhpError,
    InfeasibleError,
    InputError,
    MapError,
    SimulationError,
    SimulationOptions,
    __version__,
)
from dhp._unit import FixedUnit, VariableUnit
from dhp.pump import DigitalPump, OperatingPoint, VariableDisplacementPump
from dhp.scoring import score
from dhp.simulation import SimulationResult, simulate
from dhp.summary import Summary

__all__ = [
    "Circuit",
    "DhpError",
    "DigitalPump",
    "FixedUnit",
    "InfeasibleError",
    "InputError",
    "MapError",
    "OperatingPoint",
    "SimulationError",
    "SimulationOptions",
    "SimulationResult",
    "Summary",
    "VariableDisplacementPump",
    "VariableUnit",
    "__version__",
    "score",
    "simulate",
]
