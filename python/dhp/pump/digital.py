"""The digital pump: N fixed units on one variable-speed shaft, choosing the combination
and speed for each demand (see :mod:`dhp.pump`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import polars as pl
from numpy.typing import ArrayLike

from dhp import _dhp
from dhp._dhp import OperatingPoint
from dhp._lib.arrays import flat_inputs, real_array
from dhp._lib.checks import drive_core, real
from dhp._lib.settings import control_settings, reject_unknown
from dhp.pump.points import points_frame
from dhp.pump.unit import FixedUnit

if TYPE_CHECKING:
    from dhp.drives import Drive

__all__ = ["DEFAULT_SPEED_RANGE", "DEFAULT_STANDBY_SPEED", "DigitalPump"]

_LOW, _HIGH, _STANDBY, _VENT = _dhp.DigitalPump.defaults()
#: The shaft speed range a digital pump runs in unless told otherwise, rad/s (the
#: core's ``DigitalPumpConfig::default``: 500–1 700 rpm, the paper's).
DEFAULT_SPEED_RANGE: tuple[float, float] = (_LOW, _HIGH)
#: Its speed with no demand, rad/s (the core's: 1 000 rpm).
DEFAULT_STANDBY_SPEED: float = _STANDBY


class DigitalPump:
    """Several fixed units on one variable-speed shaft.

    Args:
        units: the units, in order; combinations name them by index.
        speed_range: (lowest, highest) shaft speed, rad/s. Default 500–1700 rpm.
        standby_speed: speed with no demand, rad/s. Default 1000 rpm.
        speeds: restrict the speed to these values (rad/s): a stepped drive, or one speed
            for the fixed-speed digital pump. The lowest listed speed delivering at least
            the demand is used; the excess goes over the relief valve.
        vent_pressure: pressure rise across vented units, Pa (default 0: tank).
        drive: the electric drive turning the shaft (:class:`dhp.drives.Drive`); None
            (default): an ideal speed source, the search minimising shaft power.
        inertia: inertia of the pump's rotating parts and its coupling, kg·m², added to
            the drive's rotor in the plant's shaft dynamics (default the core's).
    """

    __slots__ = ("_core", "_drive", "_units")

    def __init__(
        self,
        units: Sequence[FixedUnit],
        speed_range: tuple[float, float] = DEFAULT_SPEED_RANGE,
        standby_speed: float = DEFAULT_STANDBY_SPEED,
        speeds: Sequence[float] | None = None,
        vent_pressure: float = _VENT,
        drive: Drive | None = None,
        inertia: float | None = None,
    ) -> None:
        units = list(units)
        for i, u in enumerate(units):
            if not isinstance(u, FixedUnit):
                raise _dhp.InputError(
                    f"units[{i}]: a digital pump takes FixedUnit objects, got {type(u).__name__}"
                )
        try:
            lo, hi = speed_range
        except (TypeError, ValueError):
            raise _dhp.InputError(
                f"speed_range: expected (lowest, highest) in rad/s, got {speed_range!r:.60}"
            ) from None
        lo, hi = real(lo, "speed_range[0]"), real(hi, "speed_range[1]")
        self._units = tuple(units)
        self._drive = drive
        self._core = _dhp.DigitalPump(
            [u._core for u in units],
            lo,
            hi,
            real(standby_speed, "standby_speed"),
            real(vent_pressure, "vent_pressure"),
            None if speeds is None else [float(s) for s in real_array(speeds, "speeds").ravel()],
            drive_core(drive),
            inertia,
        )

    @property
    def units(self) -> tuple[FixedUnit, ...]:
        return self._units

    @property
    def inertia(self) -> float:
        """Inertia of the pump's rotating parts and coupling, kg·m²."""
        return float(self._core.inertia)

    @property
    def drive(self) -> Drive | None:
        """The electric drive, or None for an ideal speed source."""
        return self._drive

    @property
    def speed_range(self) -> tuple[float, float]:
        return (self._core.speed_min, self._core.speed_max)

    @property
    def standby_speed(self) -> float:
        return self._core.standby_speed

    @property
    def speeds(self) -> list[float] | None:
        """The usable discrete speeds, or None when the speed is continuous."""
        return self._core.speeds

    @property
    def vent_pressure(self) -> float:
        return self._core.vent_pressure

    def combinations(self) -> list[tuple[int, ...]]:
        """Every non-empty combination (unit indices), by total displacement."""
        return [_indices(m) for m in self._core.combinations()]

    def displacement_of(self, combination: Sequence[int]) -> float:
        """Total displacement of a combination, m³/rad."""
        return self._core.displacement_of(_mask(combination, len(self._units)))

    def best(self, q: float, p: float) -> OperatingPoint:
        """The best operating point for demand `q` (m³/s) at pressure `p` (Pa)."""
        return self._core.best(real(q, "q"), real(p, "p"))

    def candidates(self, q: float, p: float) -> list[OperatingPoint]:
        """Every feasible combination with its speed and efficiencies, best first."""
        return self._core.candidates(real(q, "q"), real(p, "p"))

    def evaluate(self, combination: Sequence[int], omega: float, p: float) -> OperatingPoint:
        """Combination `combination` at speed `omega` and pressure `p`, whatever it delivers."""
        mask = _mask(combination, len(self._units))
        return self._core.evaluate(mask, real(omega, "omega"), real(p, "p"))

    def flow_range(self, p: float) -> tuple[float, float]:
        """(least, greatest) deliverable flow at pressure `p`, m³/s."""
        return self._core.flow_range(real(p, "p"))

    def evaluate_many(
        self, combination: Sequence[int], omega: ArrayLike, p: ArrayLike
    ) -> pl.DataFrame:
        """:meth:`evaluate` of one combination at arrays of speeds and pressures
        (broadcast), as a DataFrame with the columns of :meth:`best_many`: a
        combination's curve over speed, for plots and tables, in one core call.

        >>> import numpy as np, dhp
        >>> pump = dhp.DigitalPump([dhp.FixedUnit.ideal(1e-6), dhp.FixedUnit.ideal(2e-6)])
        >>> curve = pump.evaluate_many((0, 1), np.array([100.0, 150.0]), 1e7)
        >>> curve["flow"].round(12).to_list(), curve["eta_g"].to_list()
        ([0.0003, 0.00045], [1.0, 1.0])
        """
        mask = _mask(combination, len(self._units))
        (wa, pa), _, _ = flat_inputs(omega, p, names=("omega", "p"))
        return points_frame(self._core.evaluate_many(mask, wa, pa), variable=False)

    def best_many(
        self, q: ArrayLike, p: ArrayLike, *, labels: bool = False, fallback: bool = False
    ) -> pl.DataFrame:
        """Best points for arrays of demands (broadcast), as a polars DataFrame.

        Columns: ``status`` (Enum), ``combination`` (bit mask: bit i = unit i active),
        ``n_active``, ``speed``, ``flow``, ``eta_v``, ``eta_m``, ``eta_g``, ``torque``,
        ``power_in`` (shaft), ``power_electrical`` (drawn by the drive; the shaft power
        without one), ``power_out``, ``eta_drive`` (shaft over electrical),
        ``eta_wire_to_oil`` (hydraulic over electrical), ``extrapolated`` (the pump's or
        the drive's map beyond its data); numeric fields are null where the
        demand is not served. With ``fallback=True`` those rows hold what the
        controller of :func:`dhp.simulate` and :func:`dhp.score` runs there instead
        (every unit at full speed above the maximum; below the minimum or in a gap the
        least-power combination delivering at least the demand at the lowest speed), the
        status still saying why, so a sum over a cycle counts every instant. With
        ``labels=True`` a ``units`` column follows ``combination``: the active units as
        :meth:`combination_labels` names them (``"P1+P3"``). Contiguous float64 input is
        not copied; the work runs on all cores with the GIL released.
        """
        (qa, pa), _, _ = flat_inputs(q, p, names=("q", "p"))
        core = self._core.commanded_many if fallback else self._core.best_many
        frame = points_frame(core(qa, pa), variable=False, commanded=fallback)
        if labels:
            where = frame.get_column_index("combination") + 1
            frame = frame.insert_column(where, self.combination_labels(frame["combination"]))
        return frame

    def schedule(
        self,
        q: ArrayLike,
        p: ArrayLike,
        *,
        control: _dhp.ControlSettings | None = None,
        **deprecated: Any,
    ) -> pl.DataFrame:
        """What the controller really runs along a sequence of demands: :meth:`best_many`'s
        sequence-aware sibling. `q` and `p` are one demand per control instant (the
        control period of `control`, a :class:`dhp.ControlSettings`, apart); the
        controller keeps its memory from one to the next (the current combination, held
        within the switching margin of the best's input power, or as the policy says:
        :class:`dhp.Policy` ``min_dwell``, ``cost_aware`` or a plan), as in
        :func:`dhp.simulate` and :func:`dhp.score`. Columns as
        ``best_many(..., fallback=True)``'s (every instant a command, the status saying
        why where the demand is not served exactly). The keywords ``policy``,
        ``switch_margin`` and ``control_period`` still work for this release, with a
        :class:`DeprecationWarning`.

        >>> import numpy as np, dhp
        >>> pump = dhp.DigitalPump([dhp.FixedUnit.ideal(d) for d in (1e-6, 2e-6)])
        >>> q = np.array([1.0e-4, 1.6e-4, 1.0e-4, 1.6e-4])
        >>> dwell = dhp.ControlSettings(policy=dhp.Policy.min_dwell(1.0))
        >>> pump.schedule(q, 1e7, control=dwell)["combination"].to_list()
        [1, 1, 1, 1]
        """
        control = control_settings(control, deprecated, "DigitalPump.schedule")
        reject_unknown(deprecated, "schedule")
        (qa, pa), _, _ = flat_inputs(q, p, names=("q", "p"))
        raw = self._core.commanded_sequence(qa, pa, control)
        return points_frame(raw, variable=False, commanded=True)

    def combination_labels(self, masks: ArrayLike, *, names: bool = False) -> pl.Series:
        """Readable labels of combination bit masks (a frame's ``combination`` column):
        ``"P1+P3"`` (units numbered from 1, as the figures number them), or with
        ``names=True`` the units' names joined by ``" + "``; ``"none"`` for mask 0
        (standby, or a demand not served). A polars Enum Series named ``units`` whose
        categories are every label in mask order, so it sorts like the masks.

        >>> import dhp
        >>> pump = dhp.DigitalPump([dhp.FixedUnit.ideal(d) for d in (1e-6, 2e-6, 3e-6)])
        >>> pump.combination_labels([5, 0, 7]).to_list()
        ['P1+P3', 'none', 'P1+P2+P3']
        """
        n = len(self._units)
        values = np.asarray(masks)
        if values.size and (
            not np.issubdtype(values.dtype, np.integer)
            or values.min() < 0
            or values.max() >= 1 << n
        ):
            raise _dhp.InputError(
                f"masks: combination bit masks of this pump's {n} units (0 to {(1 << n) - 1})"
            )

        def label(mask: int) -> str:
            active = _indices(mask)
            if not active:
                return "none"
            if names:
                return " + ".join(self._units[i].name for i in active)
            return "+".join(f"P{i + 1}" for i in active)

        categories = [label(m) for m in range(1 << n)]
        if len(set(categories)) < len(categories):  # units sharing a name
            raise _dhp.InputError("names: the units' names do not tell the combinations apart")
        enum = pl.Enum(categories)
        return pl.Series("units", categories, dtype=enum)[values.astype(np.int64).ravel()]

    def with_drive(self, drive: Drive | None) -> DigitalPump:
        """The same pump on another drive (None: an ideal speed source)."""
        return DigitalPump(
            list(self._units),
            self.speed_range,
            self.standby_speed,
            self.speeds,
            self.vent_pressure,
            drive,
            self.inertia,
        )

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            DigitalPump,
            (
                list(self._units),
                self.speed_range,
                self.standby_speed,
                self.speeds,
                self.vent_pressure,
                self._drive,
                self.inertia,
            ),
        )

    def __repr__(self) -> str:
        names = ", ".join(u.name for u in self._units)
        lo, hi = (s * 30 / np.pi for s in self.speed_range)
        drive = "" if self._drive is None else f", drive={self._drive.name}"
        return f"DigitalPump([{names}], {lo:.0f}–{hi:.0f} rpm{drive})"


def _indices(mask: int) -> tuple[int, ...]:
    return tuple(i for i in range(32) if mask >> i & 1)


def _mask(combination: Sequence[int], n: int) -> int:
    mask = 0
    for i in combination:
        if not 0 <= int(i) < n:
            raise _dhp.InputError(f"combination: unit index {i} is not in 0..{n - 1}")
        mask |= 1 << int(i)
    return mask
