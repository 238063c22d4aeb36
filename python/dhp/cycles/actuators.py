"""Duty cycles from a machine's actuators: :class:`Cylinder` and :class:`Motor` traces
combined by :func:`from_actuators` into the pump's demand (:class:`ActuatorCycle`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._dhp import InputError, LoadSensing
from dhp._lib.arrays import real_array
from dhp._lib.checks import real
from dhp._lib.settings import load_sensing_settings, reject_unknown
from dhp.cycles.cycle import Cycle
from dhp.units import M3S_PER_LPM

__all__ = ["ActuatorCycle", "Cylinder", "Motor", "from_actuators"]


def _trace(value: ArrayLike, what: str) -> NDArray[np.float64]:
    """A 1-D read-only float trace, or an error naming it."""
    array = real_array(value, what)
    if array.ndim != 1:
        raise InputError(f"{what}: expected a 1-D trace over time, got shape {array.shape}")
    array = np.array(array, dtype=np.float64, order="C")
    array.flags.writeable = False
    return array


def _optional_trace(value: ArrayLike | None, what: str) -> NDArray[np.float64] | None:
    return None if value is None else _trace(value, what)


def _one_of(who: str, first: tuple[str, object], second: tuple[str, object]) -> None:
    given = [label for label, value in (first, second) if value is not None]
    if len(given) != 1:
        detail = "not both" if given else "one is needed"
        raise InputError(f"{who}: give {first[0]} or {second[0]} ({detail})")


def _name(value: object, kind: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputError(f"{kind}: name must be a non-empty str, got {value!r:.40}")
    return value


@dataclass(frozen=True, eq=False, init=False, repr=False)
class Cylinder:
    """A hydraulic cylinder's traces for :func:`from_actuators`, SI units.

    ``piston_area`` is the piston side's area (m²), ``rod_area`` the rod side's annular
    area ``piston_area − π·d_rod²/4`` (m², smaller than the piston area). ``force`` (N)
    is the force the cylinder must exert on its load, positive pushing outwards (in the
    extending direction): a boom held up against gravity by a cylinder pushing it makes
    it positive. Give either ``position`` (m, positive extending; the velocity is then
    its central-difference derivative, as ``numpy.gradient(position, times)``) or
    ``velocity`` (m/s, positive extending). Every trace is sampled at the ``times``
    given to :func:`from_actuators`.

    Traces are stored as read-only float64 arrays; numbers and kinds are checked here,
    lengths and finiteness by :func:`from_actuators` (which knows the time base).
    """

    name: str
    piston_area: float
    rod_area: float
    force: NDArray[np.float64]
    position: NDArray[np.float64] | None
    velocity: NDArray[np.float64] | None

    def __init__(
        self,
        name: str,
        piston_area: float,
        rod_area: float,
        force: ArrayLike,
        position: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
    ) -> None:
        name = _name(name, "Cylinder")
        who = f"Cylinder {name!r}"
        _one_of(who, ("position", position), ("velocity", velocity))
        for attr, value in (
            ("name", name),
            ("piston_area", real(piston_area, f"{who}: piston_area")),
            ("rod_area", real(rod_area, f"{who}: rod_area")),
            ("force", _trace(force, f"{who}: force")),
            ("position", _optional_trace(position, f"{who}: position")),
            ("velocity", _optional_trace(velocity, f"{who}: velocity")),
        ):
            object.__setattr__(self, attr, value)

    def __repr__(self) -> str:
        motion = "position" if self.position is not None else "velocity"
        return (
            f"Cylinder({self.name!r}, piston_area={self.piston_area:g}, "
            f"rod_area={self.rod_area:g}, {self.force.size} samples of force and {motion})"
        )


@dataclass(frozen=True, eq=False, init=False, repr=False)
class Motor:
    """A hydraulic motor's traces for :func:`from_actuators`, SI units.

    ``displacement`` in m³/rad, ``speed`` in rad/s (positive forward: flow into port A).
    Give either ``torque`` (N·m, the torque the motor must deliver on its shaft in the
    forward direction) or ``pressure_difference`` (Pa, ``p_A − p_B`` the load asks for,
    the same as ``torque / displacement``). Either way a load that drives the motor
    (a swing braking) needs no supply pressure.
    """

    name: str
    displacement: float
    speed: NDArray[np.float64]
    torque: NDArray[np.float64] | None
    pressure_difference: NDArray[np.float64] | None

    def __init__(
        self,
        name: str,
        displacement: float,
        speed: ArrayLike,
        torque: ArrayLike | None = None,
        pressure_difference: ArrayLike | None = None,
    ) -> None:
        name = _name(name, "Motor")
        who = f"Motor {name!r}"
        _one_of(who, ("torque", torque), ("pressure_difference", pressure_difference))
        for attr, value in (
            ("name", name),
            ("displacement", real(displacement, f"{who}: displacement")),
            ("speed", _trace(speed, f"{who}: speed")),
            ("torque", _optional_trace(torque, f"{who}: torque")),
            (
                "pressure_difference",
                _optional_trace(pressure_difference, f"{who}: pressure_difference"),
            ),
        ):
            object.__setattr__(self, attr, value)

    def __repr__(self) -> str:
        load = "torque" if self.torque is not None else "pressure_difference"
        return (
            f"Motor({self.name!r}, displacement={self.displacement:g}, "
            f"{self.speed.size} samples of speed and {load})"
        )


@dataclass(frozen=True, eq=False)
class ActuatorCycle:
    """What :func:`from_actuators` returns.

    ``cycle``: the pump's demand (flow and pressure over the actuators' times, linear
    between them). ``report``: one row per actuator, in the order given: ``actuator``,
    ``kind`` (``cylinder``/``motor``), ``energy_used_j`` (∫ p·q dt on its supplied side),
    ``metering_loss_j`` (∫ (p_pump − p)·q dt, what its valve throttles in a single-pump
    LS system), ``peak_flow_lpm``, ``peak_pressure_mpa`` (its highest supplied-side
    pressure while moving). ``traces``: every actuator's supplied flow and pressure,
    long form (``actuator``, ``t_s``, ``flow_lpm``, ``pressure_mpa``; both 0 while it is
    at rest). ``pump_energy_j``: ∫ p_pump·q_pump dt, which equals the sum of
    ``energy_used_j`` and ``metering_loss_j`` over the actuators (same trapezoidal rule
    at the same samples).
    """

    cycle: Cycle
    report: pl.DataFrame
    traces: pl.DataFrame
    pump_energy_j: float


def from_actuators(
    times: ArrayLike,
    actuators: Sequence[Cylinder | Motor],
    *,
    load_sensing: LoadSensing | None = None,
    name: str = "actuators",
    **deprecated: Any,
) -> ActuatorCycle:
    """The pump demand of a machine's actuators, as a single-pump load-sensing system
    sees it (docs/cycles.md states every assumption).

    At each of ``times`` (s, >= 0, strictly increasing, at least two; every trace is
    sampled there) each moving actuator takes flow on its supplied side (a
    :class:`Cylinder` extending: piston side, ``piston_area·v``; retracting: rod side,
    ``rod_area·|v|``; a :class:`Motor`: ``displacement·|speed|``) at the pressure its
    load needs there (``force/piston_area``, ``−force/rod_area``, ``torque/displacement``
    or the pressure difference), floored at 0: a load that assists the motion
    (overrunning: a boom lowered by its weight) needs no supply pressure, only flow. The
    pump delivers the sum of the flows (ideal: no leakage) at the highest of those
    pressures plus the margin of `load_sensing` (a :class:`dhp.LoadSensing`, the same
    object :func:`dhp.simulate` takes for the machine: Pa, default 1.5 MPa), never below
    its standby pressure (Pa, default: the margin), which it also holds when nothing
    moves. An actuator whose flow is at most its moving flow (m³/s, default 1e-7 = 0.006
    L/min: one threshold for cylinders and motors) is at rest: it takes no flow and sets
    no pressure. The keywords ``margin``, ``standby_pressure`` and ``moving_flow`` still
    work for this release, with a :class:`DeprecationWarning`.

    Returns an :class:`ActuatorCycle`: the pump's :class:`Cycle` (named ``name``, with
    pressures, linear) and the per-actuator report of energy used and metering loss.
    Raises :class:`dhp.InputError` naming the actuator (its index and name) and the
    argument for a bad input (lengths that differ from the times, values that are not
    finite, areas or displacement <= 0, a rod area not below the piston area, both or
    neither of position/velocity or torque/pressure_difference, two actuators of one
    name).

    >>> import numpy as np
    >>> from dhp import cycles
    >>> t = np.array([0.0, 1.0, 2.0])
    >>> boom = cycles.Cylinder("boom", 2e-3, 1e-3, force=np.full(3, 2e4),
    ...                        velocity=np.full(3, 0.1))
    >>> out = cycles.from_actuators(t, [boom])
    >>> out.cycle.pressures / 1e6  # 2e4 N / 2e-3 m² + 1.5 MPa
    array([11.5, 11.5, 11.5])
    >>> out.report["energy_used_j"][0], out.report["metering_loss_j"][0]
    (4000.0, 600.0)
    """
    if isinstance(actuators, (str, Cylinder, Motor)) or not isinstance(actuators, Sequence):
        raise InputError(
            f"actuators: expected a list of Cylinder and Motor, got {type(actuators).__name__}"
        )
    t = _trace(times, "times")
    cylinders = []
    motors = []
    for i, actuator in enumerate(actuators):
        if isinstance(actuator, Cylinder):
            cylinders.append(
                (
                    i,
                    actuator.name,
                    actuator.piston_area,
                    actuator.rod_area,
                    actuator.force,
                    actuator.position,
                    actuator.velocity,
                )
            )
        elif isinstance(actuator, Motor):
            motors.append(
                (
                    i,
                    actuator.name,
                    actuator.displacement,
                    actuator.speed,
                    actuator.torque,
                    actuator.pressure_difference,
                )
            )
        else:
            raise InputError(
                f"actuators[{i}]: expected a dhp.cycles.Cylinder or Motor, "
                f"got {type(actuator).__name__}"
            )
    sensing = load_sensing_settings(
        load_sensing,
        deprecated,
        "dhp.cycles.from_actuators",
        names=("margin", "standby_pressure", "moving_flow"),
    )
    reject_unknown(deprecated, "from_actuators")
    core, raw = _dhp.from_actuators(t, cylinders, motors, sensing)
    cycle = Cycle._from_core(core, name)
    names: list[str] = raw["actuator"]
    report = pl.DataFrame(
        {
            "actuator": names,
            "kind": raw["kind"],
            "energy_used_j": raw["energy_used"],
            "metering_loss_j": raw["metering_loss"],
            "peak_flow_lpm": raw["peak_flow"] / M3S_PER_LPM,
            "peak_pressure_mpa": raw["peak_pressure"] / 1e6,
        }
    )
    traces = pl.concat(
        [
            pl.DataFrame(
                {
                    "actuator": [actuator] * t.size,
                    "t_s": cycle.times,
                    "flow_lpm": q / M3S_PER_LPM,
                    "pressure_mpa": p / 1e6,
                }
            )
            for actuator, q, p in zip(names, raw["flows"], raw["pressures"], strict=True)
        ]
    )
    return ActuatorCycle(cycle, report, traces, float(raw["pump_energy"]))


# A reproducible fast-varying cycle ------------------------------------------------------
