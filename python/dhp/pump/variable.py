"""The variable-displacement pump: one variable unit at fixed speed, the conventional
baseline (see :mod:`dhp.pump`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import polars as pl
from numpy.typing import ArrayLike

from dhp import _dhp
from dhp._dhp import OperatingPoint
from dhp._lib.arrays import flat_inputs
from dhp._lib.checks import drive_core, real
from dhp.pump.points import points_frame
from dhp.pump.unit import VariableUnit

#: The paper's VDP, from the core: its shaft speed (rad/s, 1050 rpm) and its swash
#: plate's time constant (s).
DEFAULT_SPEED, DEFAULT_TAU = _dhp.VariableDisplacementPump.defaults()

if TYPE_CHECKING:
    from dhp.drives import Drive

__all__ = ["DEFAULT_SPEED", "DEFAULT_TAU", "VariableDisplacementPump"]


class VariableDisplacementPump:
    """One variable-displacement unit at fixed speed (the conventional baseline).

    Args:
        unit: the variable unit.
        speed: shaft speed, rad/s (default :data:`DEFAULT_SPEED`, the paper's 1050 rpm).
        tau: swash-plate time constant τ_p of Eq. 10, s (used by the plant; default
            :data:`DEFAULT_TAU`, the paper's 0.14 s).
        reference: how the controller sets the displacement for a demand q:
            ``"compensated"`` (ε solved against the leakage map, so the pump delivers q)
            or ``"nominal"`` (ε = q/(ω·D_max), the paper's: the leakage is not
            compensated and the delivered flow falls short by it).
        drive: the motor turning it at `speed` (e.g. an induction motor on the grid,
            ``dhp.drives.load("im-ie3-7.5-grid")``, whose map covers its slip speeds only);
            None (default): an ideal speed source.
    """

    __slots__ = ("_core", "_drive", "_unit")

    def __init__(
        self,
        unit: VariableUnit,
        speed: float = DEFAULT_SPEED,
        tau: float = DEFAULT_TAU,
        reference: str = "compensated",
        drive: Drive | None = None,
    ) -> None:
        if not isinstance(unit, VariableUnit):
            raise _dhp.InputError(
                "unit: a variable-displacement pump takes a VariableUnit, "
                f"got {type(unit).__name__}"
            )
        self._unit = unit
        self._drive = drive
        self._core = _dhp.VariableDisplacementPump(
            unit._core, real(speed, "speed"), real(tau, "tau"), reference, drive_core(drive)
        )

    @property
    def unit(self) -> VariableUnit:
        return self._unit

    @property
    def drive(self) -> Drive | None:
        """The motor, or None for an ideal speed source."""
        return self._drive

    @property
    def speed(self) -> float:
        return self._core.speed

    @property
    def tau(self) -> float:
        return self._core.tau

    @property
    def reference(self) -> str:
        """``"compensated"`` or ``"nominal"`` (see the class docs)."""
        return self._core.reference

    def best(self, q: float, p: float) -> OperatingPoint:
        """The displacement setting that delivers `q` at `p`."""
        return self._core.best(real(q, "q"), real(p, "p"))

    def candidates(self, q: float, p: float) -> list[OperatingPoint]:
        """The one way to serve the demand (a list, like :meth:`DigitalPump.candidates`)."""
        point = self._core.best(real(q, "q"), real(p, "p"))
        return [point] if point.status == "feasible" else []

    def evaluate(self, eps: float, p: float) -> OperatingPoint:
        """The pump at displacement fraction `eps` and pressure `p`."""
        return self._core.evaluate(real(eps, "eps"), real(p, "p"))

    def best_many(self, q: ArrayLike, p: ArrayLike, *, fallback: bool = False) -> pl.DataFrame:
        """Like :meth:`DigitalPump.best_many`, with ``displacement_fraction`` for the
        setting; with ``fallback=True`` a demand above the maximum gets the full
        displacement (what the controller runs there)."""
        (qa, pa), _, _ = flat_inputs(q, p, names=("q", "p"))
        core = self._core.commanded_many if fallback else self._core.best_many
        return points_frame(core(qa, pa), variable=True, commanded=fallback)

    def evaluate_many(self, eps: ArrayLike, p: ArrayLike) -> pl.DataFrame:
        """:meth:`evaluate` at arrays of displacement fractions and pressures (broadcast),
        as a DataFrame with the columns of :meth:`best_many`, in one core call."""
        (ea, pa), _, _ = flat_inputs(eps, p, names=("eps", "p"))
        return points_frame(self._core.evaluate_many(ea, pa), variable=True)

    def with_drive(self, drive: Drive | None) -> VariableDisplacementPump:
        """The same pump on another drive (None: an ideal speed source)."""
        return VariableDisplacementPump(self._unit, self.speed, self.tau, self.reference, drive)

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            VariableDisplacementPump,
            (self._unit, self.speed, self.tau, self.reference, self._drive),
        )

    def __repr__(self) -> str:
        return f"VariableDisplacementPump({self._unit.name}, {self.speed * 30 / np.pi:.0f} rpm)"
