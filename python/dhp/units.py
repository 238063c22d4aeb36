"""Unit converters at the edges of dhp. Everything inside dhp is SI.

Each converter takes a float or a numpy array and returns the same kind:

>>> from dhp.units import rpm, lpm, bar, to_rpm
>>> round(rpm(1000), 4)        # rad/s
104.7198
>>> round(to_rpm(rpm(1500)), 9)  # and back (to rounding)
1500.0
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np

__all__ = [
    "bar",
    "cc_per_rev",
    "lpm",
    "mpa",
    "rpm",
    "to_bar",
    "to_cc_per_rev",
    "to_lpm",
    "to_mpa",
    "to_rpm",
]

Number = TypeVar("Number", float, np.ndarray)

RAD_S_PER_RPM = 2.0 * math.pi / 60.0
M3S_PER_LPM = 1e-3 / 60.0
PA_PER_BAR = 1e5
PA_PER_MPA = 1e6
M3RAD_PER_CC_REV = 1e-6 / (2.0 * math.pi)


def rpm(value: Number) -> Number:
    """Shaft speed in rev/min → rad/s."""
    return value * RAD_S_PER_RPM


def to_rpm(value: Number) -> Number:
    """Shaft speed in rad/s → rev/min."""
    return value / RAD_S_PER_RPM


def lpm(value: Number) -> Number:
    """Flow in L/min → m³/s."""
    return value * M3S_PER_LPM


def to_lpm(value: Number) -> Number:
    """Flow in m³/s → L/min."""
    return value / M3S_PER_LPM


def bar(value: Number) -> Number:
    """Pressure in bar → Pa."""
    return value * PA_PER_BAR


def to_bar(value: Number) -> Number:
    """Pressure in Pa → bar."""
    return value / PA_PER_BAR


def mpa(value: Number) -> Number:
    """Pressure in MPa → Pa."""
    return value * PA_PER_MPA


def to_mpa(value: Number) -> Number:
    """Pressure in Pa → MPa."""
    return value / PA_PER_MPA


def cc_per_rev(value: Number) -> Number:
    """Displacement in cm³/rev → m³/rad."""
    return value * M3RAD_PER_CC_REV


def to_cc_per_rev(value: Number) -> Number:
    """Displacement in m³/rad → cm³/rev."""
    return value / M3RAD_PER_CC_REV
