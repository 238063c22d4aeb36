"""The data-sheet writer: a unit's loss model written out as a manufacturer-style table.

:func:`table` tabulates a :class:`~dhp.synth.model.SynthUnit` on the grid a digitised
catalogue would have (curves at a few pressures, and displacement fractions for a
variable unit), rounded like a data sheet, in the column names :mod:`dhp.maps` reads.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import polars as pl

from dhp.synth.model import SynthUnit
from dhp.units import M3RAD_PER_CC_REV, M3S_PER_LPM, PA_PER_BAR, RAD_S_PER_RPM

__all__ = ["table"]

_FIXED_SPEEDS_RPM = tuple(range(400, 2001, 100))
_FIXED_PRESSURES_BAR = (10.0, 50.0, 100.0, 150.0, 200.0, 250.0)
_VARIABLE_SPEEDS_RPM = (750, 1050, 1500, 1800)
_VARIABLE_PRESSURES_BAR = (20.0, 50.0, 100.0, 150.0, 200.0, 250.0, 280.0)
_VARIABLE_FRACTIONS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
_MIN_ETA_V = 0.05  # rows below this volumetric efficiency are not listed

_FIXED_COLUMNS = (
    "speed_rpm",
    "pressure_bar",
    "flow_lpm",
    "torque_nm",
    "displacement_cc_rev",
)
_VARIABLE_COLUMNS = (
    "speed_rpm",
    "pressure_bar",
    "displacement_fraction",
    "flow_lpm",
    "torque_nm",
    "displacement_cc_rev",
)


def _levels(
    values: object,
    default: tuple[float, ...],
    what: str,
    low: float,
    high: float,
    low_open: bool,
) -> np.ndarray:
    """Validate a 1-D list of grid levels (finite, within bounds), defaulting when None."""
    arr = np.asarray(default if values is None else values, dtype=float).ravel()
    if arr.size == 0:
        raise ValueError(f"{what}: no values given")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what}: values must be finite")
    too_low = arr <= low if low_open else arr < low
    if np.any(too_low) or np.any(arr > high):
        bracket = "(" if low_open else "["
        raise ValueError(f"{what}: values must lie in {bracket}{low}, {high}], got {arr.tolist()}")
    return np.unique(arr)


def table(
    unit: SynthUnit,
    speeds_rpm: npt.ArrayLike | None = None,
    pressures_bar: npt.ArrayLike | None = None,
    fractions: npt.ArrayLike | None = None,
    decimals: bool = True,
) -> pl.DataFrame:
    """Manufacturer-style table of a unit: curves at a few pressures (and fractions).

    Columns, fixed unit: ``speed_rpm, pressure_bar, flow_lpm, torque_nm,
    displacement_cc_rev``; variable unit: ``speed_rpm, pressure_bar,
    displacement_fraction, flow_lpm, torque_nm, displacement_cc_rev``
    (``displacement_cc_rev`` is the unit's nominal, i.e. maximum, displacement).
    ``flow_lpm`` is the delivered flow, ``torque_nm`` the shaft torque. Rows whose
    delivered flow would be <= 0 or whose volumetric efficiency is below 5 % are
    dropped, as on a data sheet.

    Args:
        unit: the unit to tabulate, e.g. ``UNITS['azpw-4']``.
        speeds_rpm: shaft speeds [rpm]; default 400-2000 every 100 (fixed) or
            750, 1050, 1500, 1800 (variable).
        pressures_bar: pressure levels [bar]; default 10, 50, 100, 150, 200, 250
            (fixed) or 20, 50, 100, 150, 200, 250, 280 (variable).
        fractions: displacement fractions in (0, 1], variable units only;
            default 0.05, then 0.1-1.0 every 0.1.
        decimals: round like a data sheet: speed to 1 rpm, pressure to 0.1 bar,
            fraction to 0.01, flow to 0.01 L/min, torque to 0.01 N·m. The grid is
            rounded first and the outputs are computed at the rounded grid; rounded
            flows never exceed, and rounded torques never fall below, the
            theoretical values (so η_v, η_m <= 1 still hold).

    Returns:
        A polars DataFrame sorted by speed, pressure (and fraction).

    Raises:
        ValueError: on out-of-range or non-finite grid values, or ``fractions``
            given for a fixed unit.
    """
    variable = unit.kind == "variable"
    if not variable and fractions is not None:
        raise ValueError(f"{unit.name} is a fixed unit: 'fractions' does not apply")
    n = _levels(
        speeds_rpm,
        _VARIABLE_SPEEDS_RPM if variable else _FIXED_SPEEDS_RPM,
        "speeds_rpm",
        0.0,
        1.0e5,
        True,
    )
    p_bar = _levels(
        pressures_bar,
        _VARIABLE_PRESSURES_BAR if variable else _FIXED_PRESSURES_BAR,
        "pressures_bar",
        0.0,
        1.0e4,
        False,
    )
    f = (
        _levels(fractions, _VARIABLE_FRACTIONS, "fractions", 0.0, 1.0, True)
        if variable
        else np.ones(1)
    )
    cc = unit.displacement / M3RAD_PER_CC_REV
    if decimals:
        n, p_bar, f = (
            np.unique(np.round(n)),
            np.unique(np.round(p_bar, 1)),
            np.unique(np.round(f, 2)),
        )
        cc = round(cc, 2)
        if n[0] <= 0.0 or f[0] <= 0.0:
            raise ValueError("speeds_rpm and fractions must stay > 0 after rounding")

    nn, pp, ff = (a.ravel() for a in np.meshgrid(n, p_bar, f, indexing="ij"))
    omega, dp = nn * RAD_S_PER_RPM, pp * PA_PER_BAR
    displacement = unit.displacement
    q_th = omega * ff * displacement
    q_real = q_th - unit.model.flow_loss(omega, dp, displacement, ff)
    t_th = dp * ff * displacement
    t_real = t_th + unit.model.torque_loss(omega, dp, displacement, ff)

    keep = (q_real > 0.0) & (q_real >= _MIN_ETA_V * q_th)
    flow, torque = q_real / M3S_PER_LPM, t_real
    if decimals:
        # Never let rounding push η_v or η_m above 1.
        flow_cap = np.floor(q_th / M3S_PER_LPM * 100.0 + 1e-9) / 100.0
        torque_floor = np.ceil(t_th * 100.0 - 1e-9) / 100.0
        flow = np.minimum(np.round(flow, 2), flow_cap)
        torque = np.maximum(np.round(torque, 2), torque_floor)
        keep &= flow > 0.0

    data: dict[str, object] = {
        "speed_rpm": nn[keep].astype(np.int64) if decimals else nn[keep],
        "pressure_bar": pp[keep],
    }
    if variable:
        data["displacement_fraction"] = ff[keep]
    data["flow_lpm"] = flow[keep]
    data["torque_nm"] = torque[keep]
    data["displacement_cc_rev"] = np.full(int(keep.sum()), cc)
    return pl.DataFrame(data).select(_VARIABLE_COLUMNS if variable else _FIXED_COLUMNS)
