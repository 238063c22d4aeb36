"""A family of drive sizes: one design at another rated power (:func:`scaled`).

A sweep that chooses the motor with the pump units needs the same motor in several
sizes. :func:`scaled` makes them from one drive by the scaling laws of a motor family
at equal rated speed, the compiled core doing the arithmetic
(:meth:`dhp._dhp.Drive.scaled`; dhp-core ``Drive::scaled``). With the power ratio
``r = P'/P``:

- torques ∝ r: the loss map's torque nodes and the torque limit, at the same speeds
  (so the relative torque T/T_r of every node is kept);
- losses ∝ r^k (:data:`LOSS_EXPONENT`): the loss at each relative point of the map;
- rotor inertia ∝ r^m (:data:`INERTIA_EXPONENT`);
- the rated speed is kept, the rated torque scales by r.

The default exponents are fitted to published figures, not chosen:

**k = 0.7** is the log-log slope of the losses P·(1/η − 1) of the IE3 minimum
efficiencies of IEC 60034-30-1 (4 poles, 50 Hz) against rated power over 3–15 kW
(:data:`IE3_4POLE_50HZ`): the least-squares slope is 0.694. The 7.5 kW motor's losses
scaled with k = 0.7 meet the class minima of 3, 4, 5.5, 11 and 15 kW within
0.05 points of efficiency.

**m = 1.5** is the log-log slope of published rotor inertias of 4-pole 400 V 50 Hz
cage motors over the same sizes (:data:`ROTOR_INERTIAS`): 1.48 for the parameter set
of 5, 10 and 20 hp motors (3.7, 7.5, 14.9 kW), 1.55 with the two frame-size records
(112M 4 kW, 132M 7.5 kW) pooled in (a slope shared, an offset per source). Geometric
similarity brackets it: J ∝ mass·diameter² ∝ L⁵ while P ∝ L³ (fixed air-gap shear
stress) to L⁴ (current density rising with size) gives m between 5/4 and 5/3.

Scaling is for exploring sizes, not a substitute for a data sheet: a real family's
sizes differ in frame, slip and magnetising current, and an inverter's losses do not
follow the motor's exactly (its standby losses hardly scale at all).
"""

from __future__ import annotations

import math

from dhp import _dhp
from dhp._lib.checks import real
from dhp.drives.drive import Drive

__all__ = ["IE3_4POLE_50HZ", "INERTIA_EXPONENT", "LOSS_EXPONENT", "ROTOR_INERTIAS", "scaled"]

#: The IE3 (premium) minimum efficiencies of IEC 60034-30-1 for 4-pole 50 Hz motors,
#: rated power (W) -> efficiency (fraction). 3-7.5 kW as tabulated in Siemens'
#: summary of the class tables; 11 and 15 kW from the standard's interpolation
#: formula η = A·x³ + B·x² + C·x + D, x = log10(P/kW), with its IE3 4-pole 50 Hz
#: coefficients (A 0.0773, B −1.8951, C 9.2984, D 83.7025; as reproduced in EU
#: regulation 2019/1781 and UK SI 2021/745), rounded to 0.1 % as the table is.
IE3_4POLE_50HZ: dict[float, float] = {
    3000.0: 0.877,
    4000.0: 0.886,
    5500.0: 0.896,
    7500.0: 0.904,
    11000.0: 0.914,
    15000.0: 0.921,
}

#: Published rotor inertias of 4-pole 400 V 50 Hz cage induction motors:
#: (rated power W, inertia kg·m², source). The 5/10/20 hp set is MATLAB's
#: preset-machine parameter set as recorded in the Modelica Buildings library
#: (``IM_5HP_400V_50Hz`` …); the frame-size records are those of the Modelica
#: ElectricalMachines library (``Imc112M04``, ``Imc132M04``).
ROTOR_INERTIAS: tuple[tuple[float, float, str], ...] = (
    (5 * 745.7, 0.0131, "5 hp preset"),
    (10 * 745.7, 0.0343, "10 hp preset"),
    (20 * 745.7, 0.102, "20 hp preset"),
    (4000.0, 0.008, "frame 112M record"),
    (7500.0, 0.026, "frame 132M record"),
)

#: Losses ∝ (rated power)^LOSS_EXPONENT across a family (module docs: the IE3 fit).
LOSS_EXPONENT = 0.7
#: Rotor inertia ∝ (rated power)^INERTIA_EXPONENT (module docs: the catalogue fit).
INERTIA_EXPONENT = 1.5


def _exponent(value: object, name: str) -> float:
    x = real(value, name)
    if not (math.isfinite(x) and x >= 0):
        raise _dhp.InputError(f"{name}: a finite exponent >= 0, got {value!r}")
    return x


def scaled(
    drive: Drive,
    rated_power: float,
    *,
    loss_exponent: float = LOSS_EXPONENT,
    inertia_exponent: float = INERTIA_EXPONENT,
    name: str | None = None,
) -> Drive:
    """The same drive design at another rated power (module docs: the scaling laws).

    Args:
        drive: the drive to scale; it must have a rated power (``rated_speed`` and
            ``rated_torque``, as every catalog drive has).
        rated_power: the new drive's rated shaft power, W (> 0).
        loss_exponent: k in losses ∝ r^k, r = rated_power / drive.rated_power; default
            :data:`LOSS_EXPONENT` (0.7, fitted to the IE3 4-pole minima over 3–15 kW).
        inertia_exponent: m in inertia ∝ r^m; default :data:`INERTIA_EXPONENT` (1.5,
            fitted to published rotor inertias over the same sizes).
        name: a label; default ``"<drive's name> × <r>"`` (e.g. ``"im-ie3-7.5-vfd × 1.47"``).

    Returns:
        A :class:`Drive` with the loss map's torque nodes and the torque limit × r at
        the same speeds, the losses × r^k, the inertia × r^m, the same rated speed and
        the rated torque × r. It carries no :class:`DriveReport` (the original's
        describes the original's data).

    Raises :class:`dhp.InputError` naming the argument: a drive without a rated power,
    a rated power that is not a finite number > 0, an exponent that is not a finite
    number >= 0.

    >>> import dhp
    >>> big = dhp.drives.scaled(dhp.drives.load("im-ie3-7.5-grid"), 11e3)
    >>> big.name, round(big.rated_power)
    ('im-ie3-7.5-grid × 1.47', 11000)
    """
    if not isinstance(drive, Drive):
        raise _dhp.InputError(f"drive: a dhp.drives.Drive, got {type(drive).__name__}")
    base = drive.rated_power
    if base is None or drive.rated_speed is None or drive.rated_torque is None:
        raise _dhp.InputError(
            f"drive: '{drive.name}' has no rated power to scale from; give it "
            "rated_speed= and rated_torque= (dhp.drives.read or Drive)"
        )
    power = real(rated_power, "rated_power")
    if not (math.isfinite(power) and power > 0):
        raise _dhp.InputError(f"rated_power: a power > 0 (W), got {rated_power!r}")
    k = _exponent(loss_exponent, "loss_exponent")
    m = _exponent(inertia_exponent, "inertia_exponent")
    if name is not None and (not isinstance(name, str) or not name):
        raise _dhp.InputError(f"name: a non-empty string, got {name!r}")
    ratio = power / base
    core = drive._core.scaled(ratio, k, m)
    return Drive._from_core(
        core,
        name or f"{drive.name} × {ratio:.3g}",
        rated_speed=drive.rated_speed,
        rated_torque=drive.rated_torque * ratio,
    )
