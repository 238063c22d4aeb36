"""The controller: which combination and speed at every control instant, and what
changing them costs.

:class:`Policy` (how the controller chooses) and :class:`ControlSettings` (its period,
margins and limits) are the core's; :func:`schedule` (:mod:`dhp.control.schedule`) is the
optimal plan over a known cycle, the bound every policy is measured against;
:func:`switching_cost` and :func:`switching_costs` (:mod:`dhp.control.switching`) measure
what a change of combination costs in the plant.
"""

from __future__ import annotations

from dhp._dhp import ControlSettings, Policy
from dhp.control.schedule import Schedule, schedule
from dhp.control.switching import (
    SwitchingCost,
    SwitchingCostTable,
    switching_cost,
    switching_costs,
)

__all__ = [
    "ControlSettings",
    "Policy",
    "Schedule",
    "SwitchingCost",
    "SwitchingCostTable",
    "schedule",
    "switching_cost",
    "switching_costs",
]
