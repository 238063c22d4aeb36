"""The plant: a pump in its test circuit over a duty cycle, and what a run comes to.

:func:`simulate` (:mod:`dhp.plant.simulation`) runs the compiled dynamic plant and returns
a :class:`SimulationResult` (its trace's columns are :data:`TRACE_COLUMNS`);
:func:`score` (:mod:`dhp.plant.score`) is the quasi-static answer; both come to a
:class:`Summary` (:mod:`dhp.plant.summary`, its figures :data:`SUMMARY_FIGURES`). The
circuit, the load and the integrator's settings are the core's :class:`dhp.Circuit`,
:class:`dhp.LoadSensing` and :class:`dhp.IntegratorSettings`.

The simulation module loads on first use (as :func:`dhp.simulate` does), so
``import dhp`` stays quick.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from dhp.plant.score import score
from dhp.plant.summary import SUMMARY_FIGURES, Summary

if TYPE_CHECKING:
    from dhp.plant.simulation import TRACE_COLUMNS as TRACE_COLUMNS
    from dhp.plant.simulation import PlantRunsError as PlantRunsError
    from dhp.plant.simulation import SimulationResult as SimulationResult
    from dhp.plant.simulation import simulate as simulate
    from dhp.plant.simulation import simulate_many as simulate_many

# Public names whose module is imported on first access: name -> module.
_LAZY = {
    "SimulationResult": "dhp.plant.simulation",
    "TRACE_COLUMNS": "dhp.plant.simulation",
    "simulate": "dhp.plant.simulation",
    "simulate_many": "dhp.plant.simulation",
    "PlantRunsError": "dhp.plant.simulation",
}

__all__ = [
    "SUMMARY_FIGURES",
    "TRACE_COLUMNS",
    "PlantRunsError",
    "SimulationResult",
    "Summary",
    "score",
    "simulate",
    "simulate_many",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'dhp.plant' has no attribute '{name}'")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
