"""Deprecated: moved to :mod:`dhp.plant.simulation` in 0.3.0 (issue 27).

For one release this module forwards every name there, with a :class:`DeprecationWarning`."""

from __future__ import annotations

from dhp._lib.moved import forward

__all__: list[str] = []

__getattr__ = forward("dhp.simulation", "dhp.plant.simulation")
