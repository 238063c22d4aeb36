"""A study's load: a relief valve cracking at a pressure (Pa), or None for the
load-sensing load on the cycle's own pressures; and its label, the ``load`` column of
every frame of the study."""

from __future__ import annotations

from dhp.units import to_mpa

__all__ = ["Load", "load_label"]

#: A study load: a relief valve cracking at this pressure (Pa), or None for the
#: load-sensing load on the cycle's own pressures.
Load = float | None


def load_label(load_pressure: Load) -> str:
    """A load in words: ``"10 MPa"``, or ``"load sensing"`` on the cycle's pressures."""
    return "load sensing" if load_pressure is None else f"{to_mpa(load_pressure):g} MPa"
