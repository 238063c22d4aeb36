"""Arguments checked at the door: the compiled objects behind the public ones, named
when the wrong kind of thing is passed."""

from __future__ import annotations

from typing import Any

from dhp._dhp import InputError

__all__ = ["cycle_core", "pump_core"]


def pump_core(pump: object, name: str = "pump") -> Any:
    """The compiled pump behind a DigitalPump or VariableDisplacementPump."""
    from dhp.pump import DigitalPump, VariableDisplacementPump

    if not isinstance(pump, (DigitalPump, VariableDisplacementPump)):
        raise InputError(
            f"{name}: expected a dhp.DigitalPump or a dhp.VariableDisplacementPump, "
            f"got {type(pump).__name__}"
        )
    return pump._core


def cycle_core(cycle: object, name: str = "cycle") -> Any:
    """The compiled cycle behind a :class:`dhp.cycles.Cycle`."""
    from dhp.cycles import Cycle

    if not isinstance(cycle, Cycle):
        raise InputError(f"{name}: expected a dhp.cycles.Cycle, got {type(cycle).__name__}")
    return cycle._core  # type: ignore[attr-defined]  # until Cycle declares `_core: _dhp.Cycle`
