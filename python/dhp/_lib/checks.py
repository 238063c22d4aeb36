"""Arguments checked at the door: the compiled objects behind the public ones, named
when the wrong kind of thing is passed."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from dhp import _dhp
from dhp._dhp import InputError

__all__ = [
    "circuit_or_default",
    "cycle_core",
    "load_pressure_or_none",
    "optional_real",
    "policy_or_none",
    "pump_core",
    "real",
]


def real(value: object, name: str) -> float:
    """`value` as a float, refusing strings, booleans, complex numbers and None with the
    argument's name (Python would take ``True`` as 1 and a numeric string nowhere)."""
    if type(value) is float:  # the common case, first
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
            return float(value)
        raise InputError(
            f"{name}: expected a real number, got {type(value).__name__} {value!r:.40}"
        )
    return float(value)


def optional_real(value: object, name: str) -> float | None:
    """:func:`real`, or None."""
    return None if value is None else real(value, name)


def load_pressure_or_none(value: object) -> float | None:
    """A constant load pressure, or None for a cycle that gives its own pressures; an
    array names the way to give a pressure over time."""
    if value is not None and np.ndim(value) > 0:  # type: ignore[arg-type]
        raise InputError(
            "load_pressure: one pressure (Pa) sets the relief valve; for a pressure that "
            "changes over time give it to the cycle (dhp.cycles.Cycle(times, flows, "
            "pressures=...) or a pressure column in the cycle file) and leave "
            "load_pressure out"
        )
    return optional_real(value, "load_pressure")


def policy_or_none(policy: object) -> Any:
    """A :class:`dhp.Policy`, or None for the greedy default."""
    from dhp._dhp import Policy

    if policy is not None and not isinstance(policy, Policy):
        raise InputError(
            f"policy: expected a dhp.Policy (Policy.greedy(), Policy.min_dwell(s), "
            f"Policy.cost_aware(horizon, switch_energy), Schedule.policy()), got "
            f"{type(policy).__name__}"
        )
    return policy


def pump_core(pump: object, name: str = "pump") -> Any:
    """The compiled pump behind a DigitalPump or VariableDisplacementPump (known by its
    compiled core, so this module imports no pump module: no import circle)."""
    core = getattr(pump, "_core", None)
    if not isinstance(core, (_dhp.DigitalPump, _dhp.VariableDisplacementPump)):
        raise InputError(
            f"{name}: expected a dhp.DigitalPump or a dhp.VariableDisplacementPump, "
            f"got {type(pump).__name__}"
        )
    return core


def cycle_core(cycle: object, name: str = "cycle") -> Any:
    """The compiled cycle behind a :class:`dhp.cycles.Cycle` (known by its compiled core,
    so this module imports no cycle module: no import circle)."""
    core = getattr(cycle, "_core", None)
    if not isinstance(core, _dhp.Cycle):
        raise InputError(f"{name}: expected a dhp.cycles.Cycle, got {type(cycle).__name__}")
    return core


def drive_core(drive: object) -> Any:
    """The compiled drive of `drive` (a :class:`dhp.drives.Drive`, known by its compiled
    core, so no pump module imports dhp.drives), or None for no drive."""
    if drive is None:
        return None
    core = getattr(drive, "_core", None)
    if not isinstance(core, _dhp.Drive):
        raise InputError(f"drive: a dhp.drives.Drive, got {type(drive).__name__}")
    return core


def circuit_or_default(circuit: object, name: str = "circuit") -> Any:
    """A :class:`dhp.Circuit`, or None for the paper's."""
    from dhp._dhp import Circuit

    if circuit is not None and not isinstance(circuit, Circuit):
        raise InputError(f"{name}: expected a dhp.Circuit, got {type(circuit).__name__}")
    return circuit
