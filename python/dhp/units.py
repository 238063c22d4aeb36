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
    result: Number = value * RAD_S_PER_RPM  # numpy types ndarray arithmetic as Any
    return result


def to_rpm(value: Number) -> Number:
    """Shaft speed in rad/s → rev/min."""
    result: Number = value / RAD_S_PER_RPM  # numpy types ndarray arithmetic as Any
    return result


def lpm(value: Number) -> Number:
    """Flow in L/min → m³/s."""
    result: Number = value * M3S_PER_LPM  # numpy types ndarray arithmetic as Any
    return result


def to_lpm(value: Number) -> Number:
    """Flow in m³/s → L/min."""
    result: Number = value / M3S_PER_LPM  # numpy types ndarray arithmetic as Any
    return result


def bar(value: Number) -> Number:
    """Pressure in bar → Pa."""
    result: Number = value * PA_PER_BAR  # numpy types ndarray arithmetic as Any
    return result


def to_bar(value: Number) -> Number:
    """Pressure in Pa → bar."""
    result: Number = value / PA_PER_BAR  # numpy types ndarray arithmetic as Any
    return result


def mpa(value: Number) -> Number:
    """Pressure in MPa → Pa."""
    result: Number = value * PA_PER_MPA  # numpy types ndarray arithmetic as Any
    return result


def to_mpa(value: Number) -> Number:
    """Pressure in Pa → MPa."""
    result: Number = value / PA_PER_MPA  # numpy types ndarray arithmetic as Any
    return result


def cc_per_rev(value: Number) -> Number:
    """Displacement in cm³/rev → m³/rad."""
    result: Number = value * M3RAD_PER_CC_REV  # numpy types ndarray arithmetic as Any
    return result


def to_cc_per_rev(value: Number) -> Number:
    """Displacement in m³/rad → cm³/rev."""
    result: Number = value / M3RAD_PER_CC_REV  # numpy types ndarray arithmetic as Any
    return result
