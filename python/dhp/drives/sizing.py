"""Sizing a drive for a pump and its cycles: the smallest candidate whose duty meets
its rating on every cycle (issue 28).

A candidate meets a cycle when, run there by the controller (quasi-statically by
:func:`dhp.score`, or under full dynamics by :func:`dhp.simulate` with ``plant=True``):

- **thermally**: its thermal torque (``Summary.drive_torque_thermal``, the largest RMS
  torque over a window of the motor's thermal time constant, the cycle repeated; the
  cycle's RMS torque where the time constant is not known) is at most its rated torque
  times ``thermal_margin`` (IEC 60034-1's equivalent-torque criterion for a duty cycle);
- **by its limit**: no demand is torque-limited (the controller serves every demand the
  pump could serve within the drive's torque limit: ``time_by_status["torque_limited"]``
  is 0), and under full dynamics the peak torque stays within the limit.

Candidates are a list of drives (catalog drives, drives read from data), or one drive
``scaled`` to each of a list of rated powers (:func:`dhp.drives.scaled`). Each candidate
needs a rated torque. The answer is a :class:`Sizing`: the smallest candidate (by rated
power) that meets every cycle, or None, and a table of every candidate on every cycle
with the figures that decided.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import polars as pl

from dhp._dhp import ControlSettings, InputError, LoadSensing
from dhp._lib.checks import real
from dhp.cycles.cycle import Cycle
from dhp.drives.drive import Drive
from dhp.drives.family import scaled
from dhp.plant.score import score
from dhp.plant.simulation import simulate

if TYPE_CHECKING:
    from dhp.pump.digital import DigitalPump
    from dhp.pump.variable import VariableDisplacementPump

__all__ = ["Sizing", "size"]


@dataclass(frozen=True)
class Sizing:
    """The smallest drive meeting the duty (None if no candidate does) and the table of
    every candidate on every cycle: ``drive``, ``rated_power_w``, ``rated_torque_nm``,
    ``cycle``, ``torque_thermal_nm``, ``thermal_share`` (thermal over rated torque),
    ``torque_peak_nm``, ``peak_to_limit``, ``time_above_rated_s``,
    ``torque_limited_s``, ``energy_electrical_j``, ``meets``."""

    drive: Drive | None
    table: pl.DataFrame


def size(
    pump: DigitalPump | VariableDisplacementPump,
    cycles: Cycle | Sequence[Cycle],
    load_pressure: float | None = None,
    *,
    candidates: Sequence[Drive] | None = None,
    base: Drive | None = None,
    rated_powers: Sequence[float] | None = None,
    thermal_margin: float = 1.0,
    plant: bool = False,
    control: ControlSettings | None = None,
    load_sensing: LoadSensing | None = None,
) -> Sizing:
    """The smallest drive for `pump` that meets its rating on every one of `cycles`.

    Args:
        pump: the pump (its own drive, if any, is replaced by each candidate).
        cycles: one cycle or several; each must run on `pump` (a flow-only cycle needs
            `load_pressure`, as :func:`dhp.score` does).
        load_pressure: the relief valve's pressure for flow-only cycles, Pa.
        candidates: the drives to choose from (or `base` and `rated_powers`).
        base: one design to scale to each of `rated_powers` instead of `candidates`.
        rated_powers: the rated powers (W) `base` is scaled to.
        thermal_margin: the share of the rated torque the thermal torque may reach
            (1: the rating itself; 0.9 keeps 10 % in hand).
        plant: judge under full dynamics (:func:`dhp.simulate`: acceleration torques
            and the speed loop) instead of quasi-statically (:func:`dhp.score`).
        control: the controller's settings, as for :func:`dhp.score` / :func:`dhp.simulate`.
        load_sensing: the load-sensing settings, as for :func:`dhp.score`.

    Raises :class:`dhp.InputError` naming what is missing or wrong: no candidates, both
    kinds given, a candidate without a rated torque, a bad margin.
    """
    drives = _candidates(candidates, base, rated_powers)
    runs = [cycles] if isinstance(cycles, Cycle) else list(cycles)
    if not runs or not all(isinstance(c, Cycle) for c in runs):
        raise InputError("cycles: a dhp.cycles.Cycle or a non-empty list of them")
    margin = real(thermal_margin, "thermal_margin")
    if not 0.0 < margin <= 10.0:
        raise InputError(f"thermal_margin: a share of the rated torque in (0, 10], got {margin}")
    rows: list[dict[str, Any]] = []
    chosen: Drive | None = None

    # Smallest first: by rated power, by rated torque where no speed is rated (checked).
    def size_of(d: Drive) -> tuple[float, float]:
        return (math.inf if d.rated_power is None else d.rated_power, d.rated_torque or 0.0)

    for drive in sorted(drives, key=size_of):
        on_it = pump.with_drive(drive)
        meets_all = True
        for cycle in runs:
            if plant:
                s = simulate(
                    on_it, cycle, load_pressure, control=control, load_sensing=load_sensing
                ).summary
            else:
                s = score(on_it, cycle, load_pressure, control=control, load_sensing=load_sensing)
            rated = drive.rated_torque
            assert rated is not None  # checked in _candidates
            limited = float(s.time_by_status.get("torque_limited", 0.0))
            meets = (
                s.drive_torque_thermal <= margin * rated
                and limited == 0.0
                and s.drive_peak_to_limit <= 1.0 + 1e-9
            )
            meets_all &= meets
            rows.append(
                {
                    "drive": drive.name,
                    "rated_power_w": drive.rated_power,
                    "rated_torque_nm": rated,
                    "cycle": cycle.name,
                    "torque_thermal_nm": s.drive_torque_thermal,
                    "thermal_share": s.drive_torque_thermal / rated,
                    "torque_peak_nm": s.drive_torque_peak,
                    "peak_to_limit": s.drive_peak_to_limit,
                    "time_above_rated_s": s.drive_time_above_rated,
                    "torque_limited_s": limited,
                    "energy_electrical_j": s.energy_electrical,
                    "meets": meets,
                }
            )
        if meets_all and chosen is None:
            chosen = drive
    return Sizing(drive=chosen, table=pl.DataFrame(rows))


def _candidates(
    candidates: Sequence[Drive] | None,
    base: Drive | None,
    rated_powers: Sequence[float] | None,
) -> list[Drive]:
    if candidates is not None and (base is not None or rated_powers is not None):
        raise InputError("candidates: give a list of drives, or base= and rated_powers=, not both")
    if candidates is None:
        if base is None or rated_powers is None:
            raise InputError(
                "candidates: give a list of drives, or base= (a drive) and rated_powers= "
                "(W) to scale it to"
            )
        if not isinstance(base, Drive):
            raise InputError(f"base: a dhp.drives.Drive, got {type(base).__name__}")
        candidates = [
            scaled(base, real(p, f"rated_powers[{i}]")) for i, p in enumerate(rated_powers)
        ]
    drives = list(candidates)
    if not drives:
        raise InputError("candidates: no drive to choose from")
    for i, d in enumerate(drives):
        if not isinstance(d, Drive):
            raise InputError(f"candidates[{i}]: a dhp.drives.Drive, got {type(d).__name__}")
        if d.rated_torque is None:
            raise InputError(
                f"candidates[{i}]: '{d.name}' has no rated torque to judge its duty by; give "
                "it one (Drive.with_rating(rated_torque=...))"
            )
    return drives
