"""Pumps that choose their own operating point.

:class:`DigitalPump` — N fixed units on one shaft. For a demanded flow ``q`` (m³/s) at
load pressure ``p`` (Pa) it tries every combination of active units, solves the shaft
speed at which their real delivered flow (from the loss maps) equals ``q``, drops
speeds outside the range, and keeps the combination with the least shaft power — the
best global efficiency, since ``p·q`` is fixed (paper §2.4, §3.1). Vented units sit on
the same shaft: their drag at the vent pressure counts. Ties go to fewer units, then
the lower speed. Zero demand is standby: all units vented at the standby speed. With
an electric ``drive`` (:mod:`dhp.drives`) it minimises the drive's electrical input
instead (shaft power plus the motor's and inverter's losses at that speed and torque)
and drops combinations needing more torque than the drive gives at their speed.

:class:`VariableDisplacementPump` — one variable unit at fixed speed; the displacement
fraction ε is solved for the demand (ε > 1 is infeasible).

Each answer carries a ``status``: ``feasible``, ``standby``, ``below_minimum``,
``above_maximum``, ``unreachable`` (a gap between combinations) or ``torque_limited``
(combinations deliver the flow, none within the drive's torque limit). Bad input (NaN,
negative flow or pressure) raises :class:`dhp.InputError`.

The package holds :mod:`dhp.pump.digital` (:class:`DigitalPump`),
:mod:`dhp.pump.variable` (:class:`VariableDisplacementPump`), :mod:`dhp.pump.unit` (the
units with their loss maps: :class:`dhp.FixedUnit`, :class:`dhp.VariableUnit`) and
:mod:`dhp.pump.points` (operating points as frames, :data:`STATUS`).
"""

from __future__ import annotations

from dhp._dhp import OperatingPoint
from dhp.pump.digital import DEFAULT_SPEED_RANGE, DEFAULT_STANDBY_SPEED, DigitalPump
from dhp.pump.points import STATUS
from dhp.pump.variable import VariableDisplacementPump

__all__ = [
    "DEFAULT_SPEED_RANGE",
    "DEFAULT_STANDBY_SPEED",
    "STATUS",
    "DigitalPump",
    "OperatingPoint",
    "VariableDisplacementPump",
]
