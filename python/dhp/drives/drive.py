"""The electric drive: a motor, an inverter, or both, as losses over shaft speed × torque.

A :class:`Drive` holds the loss power ``P_loss(ω, T)`` (electrical input minus shaft
output, W) on a rectilinear grid of shaft speed ω (rad/s) and shaft torque T (N·m),
interpolated bilinearly by the compiled core and clamped to its edges outside the grid
(:meth:`Drive.extrapolated` says where that, or a cell without data behind it,
happened); the torque limit ``T_max(ω)`` (piecewise linear, constant beyond its ends);
and the rotor inertia (kg·m²). ``P_el = ω·T + P_loss`` and ``η = ω·T / P_el`` (0 where
``ω·T = 0``, never NaN).

Drives are immutable like pump units (:mod:`dhp.pump.unit`): :func:`dhp.drives.load` hands
out one shared object per name, :meth:`Drive.renamed` gives a copy under another name,
and :meth:`Drive.combined` puts a motor and its inverter together as one drive.

>>> import numpy as np, dhp
>>> drive = dhp.drives.Drive([0.0, 200.0], [0.0, 50.0], np.full((2, 2), 100.0),
...                          torque_limit=50.0, name="flat")
>>> float(drive.electrical_power(100.0, 20.0))
2100.0
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._lib.arrays import apply, real_array
from dhp._lib.checks import optional_real, real
from dhp._lib.frozen import Frozen

if TYPE_CHECKING:
    from dhp.drives.report import DriveReport

__all__ = ["Drive", "TorqueLimit", "limit_curve"]

#: A torque limit as given by a user: one torque (N·m) for every speed, or a curve
#: ``(speeds, torques)`` in rad/s and N·m (piecewise linear, constant beyond its ends).
TorqueLimit = float | tuple[ArrayLike, ArrayLike]


def limit_curve(
    torque_limit: TorqueLimit | None, fallback: float
) -> tuple[list[float], list[float]]:
    """`torque_limit` as the (speeds, torques) lists the core takes; ``None`` is a
    constant `fallback`. Refuses what is not a positive torque or an increasing curve,
    naming ``torque_limit``."""
    if torque_limit is None:
        return [0.0], [float(fallback)]
    if isinstance(torque_limit, tuple):
        if len(torque_limit) != 2:
            raise _dhp.InputError(
                "torque_limit: one torque (N·m) or a (speeds, torques) pair, got a tuple "
                f"of {len(torque_limit)}"
            )
        speeds = real_array(torque_limit[0], "torque_limit speeds").ravel()
        torques = real_array(torque_limit[1], "torque_limit torques").ravel()
        if speeds.size == 0 or speeds.size != torques.size:
            raise _dhp.InputError(
                f"torque_limit: as many speeds as torques, at least one (got {speeds.size} "
                f"speeds, {torques.size} torques)"
            )
        if not (np.all(np.isfinite(speeds)) and np.all(np.isfinite(torques))):
            raise _dhp.InputError("torque_limit: speeds and torques must be finite")
        if np.any(speeds < 0) or np.any(np.diff(speeds) <= 0):
            raise _dhp.InputError(
                "torque_limit: speeds (rad/s) must be >= 0 and strictly increasing"
            )
        if np.any(torques <= 0):
            i = int(np.flatnonzero(torques <= 0)[0])
            raise _dhp.InputError(f"torque_limit: torques must be > 0, got {torques[i]:g} N·m")
        return [float(v) for v in speeds], [float(v) for v in torques]
    value = real(torque_limit, "torque_limit")
    if not (np.isfinite(value) and value > 0):
        raise _dhp.InputError(f"torque_limit: a torque > 0 (N·m), got {value!r}")
    return [0.0], [value]


def _rated(value: object, name: str) -> float | None:
    out = optional_real(value, name)
    if out is not None and not (np.isfinite(out) and out > 0):
        raise _dhp.InputError(f"{name}: a positive number, got {value!r}")
    return out


class Drive(Frozen):
    """An electric drive (motor, inverter, or both) as losses over shaft speed × torque.

    Build one from a data file with :func:`dhp.drives.read`, from a data sheet's
    standard points with :func:`dhp.drives.from_standard_points`, from the shipped
    catalog with :func:`dhp.drives.load`, or directly from a loss table.

    Args:
        speed_nodes: shaft speeds ω (rad/s), >= 0, strictly increasing.
        torque_nodes: shaft torques T (N·m), >= 0, strictly increasing.
        loss: loss power (W) at the nodes, shape ``(len(speed_nodes), len(torque_nodes))``:
            electrical input minus shaft output.
        covered: optional boolean mask of the nodes the data support (default: all).
        torque_limit: the torque limit T_max(ω): one torque (N·m), or a curve
            ``(speeds, torques)`` (rad/s, N·m; piecewise linear, constant beyond its
            ends). Default: the last torque node.
        inertia: rotor inertia, kg·m² (>= 0).
        regenerative: whether braking power returns to the grid (an active front end);
            else it is burnt in a brake resistor and the drive draws nothing while braking
            (the loss while braking is the loss at |T|).
        speed_bandwidth: the bandwidth of the drive's speed loop, rad/s (> 0; default
            the core's, 2π·20 Hz, a variable-frequency drive's), which the plant's shaft
            dynamics close around the drive's and the pump's inertia.
        rated_speed: the rated speed (rad/s), when known (metadata: the data sheet's
            rating; ``rated_power`` follows from it and ``rated_torque``).
        rated_torque: the rated (continuous, S1) torque (N·m), when known: the duty
            figures compare the motor's torque with it (``Summary.drive_time_above_rated``).
        thermal_time_constant: the motor's heating time constant (s), when known: the
            window of ``Summary.drive_torque_thermal``, the largest RMS torque over it.
        name: a label for tables and plots.
        report: what ingestion did (:class:`dhp.drives.DriveReport`), if it came from data.

    Bad tables raise :class:`dhp.MapError`, bad arguments :class:`dhp.InputError`,
    naming the argument.
    """

    __slots__ = ("_core", "name", "report")
    _core: _dhp.Drive
    report: DriveReport | None

    def __init__(
        self,
        speed_nodes: ArrayLike,
        torque_nodes: ArrayLike,
        loss: ArrayLike,
        *,
        covered: ArrayLike | None = None,
        torque_limit: TorqueLimit | None = None,
        inertia: float = 0.0,
        regenerative: bool = False,
        speed_bandwidth: float | None = None,
        rated_speed: float | None = None,
        rated_torque: float | None = None,
        thermal_time_constant: float | None = None,
        name: str | None = None,
        report: DriveReport | None = None,
    ) -> None:
        if not isinstance(regenerative, (bool, np.bool_)):
            raise _dhp.InputError(f"regenerative: True or False, got {regenerative!r}")
        speeds = [float(v) for v in real_array(speed_nodes, "speed_nodes").ravel()]
        torques = [float(v) for v in real_array(torque_nodes, "torque_nodes").ravel()]
        limit_speeds, limit_torques = limit_curve(
            torque_limit, torques[-1] if torques and torques[-1] > 0 else 1.0
        )
        core = _dhp.Drive(
            speeds,
            torques,
            np.ascontiguousarray(real_array(loss, "loss"), dtype=np.float64),
            None if covered is None else np.ascontiguousarray(covered, dtype=bool),
            limit_speeds,
            limit_torques,
            real(inertia, "inertia"),
            bool(regenerative),
            speed_bandwidth,
        ).with_rating(
            rated_torque=_rated(rated_torque, "rated_torque"),
            rated_speed=_rated(rated_speed, "rated_speed"),
            thermal_time_constant=_rated(thermal_time_constant, "thermal_time_constant"),
        )
        self._set(_core=core, name=name or "drive", report=report)

    @classmethod
    def _from_core(
        cls,
        core: _dhp.Drive,
        name: str,
        report: DriveReport | None = None,
        *,
        rated_speed: float | None = None,
        rated_torque: float | None = None,
    ) -> Drive:
        """A drive around a compiled one the core made (e.g. :meth:`combined`), with
        the parts of its rating given replaced."""
        if not isinstance(core, _dhp.Drive):
            raise _dhp.InputError(f"core: a dhp._dhp.Drive, got {type(core).__name__}")
        drive = object.__new__(cls)
        core = core.with_rating(rated_speed=rated_speed, rated_torque=rated_torque)
        drive._set(_core=core, name=name, report=report)
        return drive

    def with_speed_bandwidth(self, speed_bandwidth: float) -> Drive:
        """A copy of this drive whose speed loop closes at `speed_bandwidth` (rad/s)."""
        return Drive._from_core(
            self._core.with_speed_bandwidth(speed_bandwidth), self.name, self.report
        )

    def with_rating(
        self,
        *,
        rated_speed: float | None = None,
        rated_torque: float | None = None,
        thermal_time_constant: float | None = None,
    ) -> Drive:
        """A copy of this drive with the given parts of its rating replaced (rad/s,
        N·m, s; each > 0), the others kept."""
        core = self._core.with_rating(
            rated_speed=_rated(rated_speed, "rated_speed"),
            rated_torque=_rated(rated_torque, "rated_torque"),
            thermal_time_constant=_rated(thermal_time_constant, "thermal_time_constant"),
        )
        return Drive._from_core(core, self.name, self.report)

    def renamed(self, name: str) -> Drive:
        """A copy of this drive under another `name` (the same maps, rating and report)."""
        if not isinstance(name, str) or not name:
            raise _dhp.InputError(f"name: a non-empty string, got {name!r}")
        return Drive._from_core(self._core, name, self.report)

    # --- the tables -------------------------------------------------------------------

    @property
    def speed_nodes(self) -> NDArray[np.float64]:
        """Grid speeds, rad/s."""
        return np.asarray(self._core.speed_nodes, dtype=np.float64)

    @property
    def torque_nodes(self) -> NDArray[np.float64]:
        """Grid torques, N·m."""
        return np.asarray(self._core.torque_nodes, dtype=np.float64)

    @property
    def loss_table(self) -> NDArray[np.float64]:
        """Loss power at the grid nodes, W (speed × torque)."""
        return np.asarray(self._core.loss_table, dtype=np.float64)

    @property
    def covered(self) -> NDArray[np.bool_]:
        """Which grid nodes the data support (speed × torque)."""
        return np.asarray(self._core.covered, dtype=bool)

    @property
    def limit_speeds(self) -> NDArray[np.float64]:
        """Speeds of the torque-limit curve, rad/s."""
        return np.asarray(self._core.limit_speeds, dtype=np.float64)

    @property
    def limit_torques(self) -> NDArray[np.float64]:
        """Torques of the torque-limit curve, N·m."""
        return np.asarray(self._core.limit_torques, dtype=np.float64)

    @property
    def inertia(self) -> float:
        """Rotor inertia, kg·m²."""
        return float(self._core.inertia)

    @property
    def speed_bandwidth(self) -> float:
        """Bandwidth of the drive's speed loop, rad/s."""
        return float(self._core.speed_bandwidth)

    @property
    def regenerative(self) -> bool:
        """Whether braking power returns to the grid (else a brake resistor burns it)."""
        return bool(self._core.regenerative)

    @property
    def rated_speed(self) -> float | None:
        """Rated speed, rad/s, when known."""
        return self._core.rated_speed

    @property
    def rated_torque(self) -> float | None:
        """Rated (continuous) torque, N·m, when known."""
        return self._core.rated_torque

    @property
    def thermal_time_constant(self) -> float | None:
        """The motor's heating time constant, s, when known."""
        return self._core.thermal_time_constant

    @property
    def rated_power(self) -> float | None:
        """Rated shaft power ``rated_speed·rated_torque`` (W), when both are known."""
        if self.rated_speed is None or self.rated_torque is None:
            return None
        return self.rated_speed * self.rated_torque

    # --- evaluations ----------------------------------------------------------------------

    def loss_power(self, omega: ArrayLike, torque: ArrayLike) -> Any:
        """Loss power (W) at shaft speed `omega` (rad/s) and shaft torque `torque` (N·m),
        broadcast over arrays."""
        return apply(self._core.loss_power, omega, torque, names=("omega", "torque"))

    def electrical_power(self, omega: ArrayLike, torque: ArrayLike) -> Any:
        """Electrical input power ``ω·T + P_loss`` (W)."""
        return apply(self._core.electrical_power, omega, torque, names=("omega", "torque"))

    def efficiency(self, omega: ArrayLike, torque: ArrayLike) -> Any:
        """Drive efficiency ``ω·T / P_el`` (0 where ``ω·T = 0``)."""
        return apply(self._core.efficiency, omega, torque, names=("omega", "torque"))

    def extrapolated(self, omega: ArrayLike, torque: ArrayLike) -> Any:
        """True where the loss map was clamped or the cell has no data behind it."""
        return apply(self._core.extrapolated, omega, torque, names=("omega", "torque"))

    def torque_max(self, omega: ArrayLike) -> Any:
        """The torque limit T_max (N·m) at shaft speed `omega` (rad/s)."""
        return apply(self._core.torque_max, omega, names=("omega",))

    def combined(self, other: Drive, *, name: str | None = None) -> Drive:
        """This drive and `other` on one shaft as one drive (a motor and its inverter):
        losses summed on the union of the grids, the lower torque limit, the inertias
        summed, regenerative only if both are, the slower speed loop. Each part of the
        rating is the lower of the two where both give it (the weaker part rules, the
        faster heating), else the one given."""
        if not isinstance(other, Drive):
            raise _dhp.InputError(f"other: a dhp.drives.Drive, got {type(other).__name__}")
        core = self._core.combined(other._core)
        return Drive._from_core(core, name or f"{self.name} + {other.name}")

    # --- pickling and display ---------------------------------------------------------

    def _state(self) -> dict[str, Any]:
        c = self._core
        return {
            "speed_nodes": self.speed_nodes,
            "torque_nodes": self.torque_nodes,
            "loss": self.loss_table,
            "covered": self.covered,
            "torque_limit": (np.asarray(c.limit_speeds), np.asarray(c.limit_torques)),
            "inertia": self.inertia,
            "regenerative": self.regenerative,
            "speed_bandwidth": self.speed_bandwidth,
            "rated_speed": self.rated_speed,
            "rated_torque": self.rated_torque,
            "thermal_time_constant": self.thermal_time_constant,
            "name": self.name,
            "report": self.report,
        }

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self._state(),))

    def __repr__(self) -> str:
        rating = ""
        power = self.rated_power
        if power is not None:
            rating = f", rated {power / 1e3:.3g} kW"
        top = float(self.speed_nodes[-1]) * 30 / np.pi
        return f"Drive({self.name!r}, 0-{top:.0f} rpm{rating}, inertia={self.inertia:.3g} kg·m²)"


def _rebuild(state: dict[str, Any]) -> Drive:
    state = dict(state)
    speeds, torques, loss = state.pop("speed_nodes"), state.pop("torque_nodes"), state.pop("loss")
    return Drive(speeds, torques, loss, **state)
