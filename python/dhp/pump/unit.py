"""Pump units: a displacement and its loss maps (the compiled core does the numerics).

Real flow ``q = ω·D − q_loss(ω, Δp)``; real torque ``T = Δp·D + T_loss(ω, Δp)``;
``η_v = q/(ω·D)``, ``η_m = Δp·D/T``, ``η_g = η_v·η_m`` (paper, Eq. 1–3). At ω = 0 or
Δp = 0 the undefined efficiency is reported as 0, never NaN. Outside its grid a map is
clamped to its edge; :meth:`FixedUnit.extrapolated` says where that (or a cell with no
data behind it) happened.

Units are immutable: their attributes cannot be reassigned (so :func:`dhp.catalog.load`
can hand out one shared object per name); :meth:`FixedUnit.renamed` gives a copy under
another name.

>>> import dhp
>>> unit = dhp.FixedUnit.ideal(1e-6, name="P1")
>>> unit.name = "P2"
Traceback (most recent call last):
    ...
AttributeError: FixedUnit is immutable: cannot set 'name' (use .renamed(name) ...)
>>> unit.renamed("P2").name
'P2'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._lib.arrays import apply
from dhp._lib.frozen import Frozen

if TYPE_CHECKING:
    from dhp.maps.report import MapReport

__all__ = ["FixedUnit", "PeakEfficiency", "VariableUnit"]


@dataclass(frozen=True)
class PeakEfficiency:
    """The best global efficiency found in a region of a unit's range, and where
    (:meth:`FixedUnit.peak_efficiency`, :meth:`VariableUnit.peak_efficiency`)."""

    eta_g: float
    speed: float  # rad/s
    pressure: float  # Pa
    displacement_fraction: float  # ε; 1 for a fixed unit


def _range(
    name: str, given: tuple[float, float] | None, fallback: tuple[float, float]
) -> tuple[float, float]:
    values = fallback if given is None else given
    try:
        lo, hi = (float(v) for v in values)
    except (TypeError, ValueError):
        raise _dhp.InputError(f"{name}: a (low, high) pair of numbers, got {given!r}") from None
    return lo, hi


def _count(n: int) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise _dhp.InputError(f"n: an integer >= 2, got {n!r}")
    return int(n)


def _span(nodes: NDArray[np.float64]) -> tuple[float, float]:
    return float(nodes[0]), float(nodes[-1])


class FixedUnit(Frozen):
    """A fixed-displacement pump unit (e.g. an external gear pump).

    Build one from a data file with :func:`dhp.maps.read`, from the shipped catalog with
    :func:`dhp.catalog.load`, as a lossless unit with :meth:`ideal`, or directly from
    loss tables on a speed × pressure grid.

    Args:
        displacement: m³/rad.
        speed_nodes: rad/s, strictly increasing.
        pressure_nodes: Pa, strictly increasing.
        leakage: leakage flow q_loss (m³/s), shape (len(speed_nodes), len(pressure_nodes)).
        torque_loss: loss torque T_loss (N·m), same shape.
        leakage_covered: optional boolean mask of the leakage nodes the data support.
        torque_covered: optional boolean mask of the torque-loss nodes the data support.
        name: a label for tables and plots.
    """

    __slots__ = ("_core", "name", "report")
    _core: _dhp.FixedUnit

    def __init__(
        self,
        displacement: float,
        speed_nodes: ArrayLike,
        pressure_nodes: ArrayLike,
        leakage: ArrayLike,
        torque_loss: ArrayLike,
        *,
        leakage_covered: ArrayLike | None = None,
        torque_covered: ArrayLike | None = None,
        name: str | None = None,
        report: MapReport | None = None,
    ) -> None:
        core = _dhp.FixedUnit(
            float(displacement),
            [float(v) for v in np.asarray(speed_nodes, dtype=np.float64).ravel()],
            [float(v) for v in np.asarray(pressure_nodes, dtype=np.float64).ravel()],
            np.asarray(leakage, dtype=np.float64),
            np.asarray(torque_loss, dtype=np.float64),
            None if leakage_covered is None else np.asarray(leakage_covered, dtype=bool),
            None if torque_covered is None else np.asarray(torque_covered, dtype=bool),
        )
        self._set(
            _core=core,
            name=name or f"fixed {displacement * 2e6 * np.pi:.3g} cc/rev",
            report=report,
        )

    @classmethod
    def _from_core(
        cls, core: _dhp.FixedUnit, name: str, report: MapReport | None = None
    ) -> FixedUnit:
        """A unit around a compiled one the core made (scaled, blended from a family)."""
        if not isinstance(core, _dhp.FixedUnit):
            raise _dhp.InputError(f"core: a dhp._dhp.FixedUnit, got {type(core).__name__}")
        unit = object.__new__(cls)
        unit._set(_core=core, name=name, report=report)
        return unit

    @classmethod
    def ideal(cls, displacement: float, name: str | None = None) -> FixedUnit:
        """A lossless unit of `displacement` m³/rad: η_v = η_m = 1 everywhere."""
        return cls._from_core(
            _dhp.FixedUnit.ideal(float(displacement)),
            name or f"ideal {displacement * 2e6 * np.pi:.3g} cc/rev",
        )

    @property
    def displacement(self) -> float:
        """Displacement, m³/rad."""
        return float(self._core.displacement)

    @property
    def speed_nodes(self) -> NDArray[np.float64]:
        return self._core.speed_nodes

    @property
    def pressure_nodes(self) -> NDArray[np.float64]:
        return self._core.pressure_nodes

    @property
    def leakage_table(self) -> NDArray[np.float64]:
        """Leakage flow at the grid nodes, m³/s (speed × pressure)."""
        return self._core.leakage

    @property
    def torque_loss_table(self) -> NDArray[np.float64]:
        """Loss torque at the grid nodes, N·m (speed × pressure)."""
        return self._core.torque_loss

    @property
    def is_ideal(self) -> bool:
        return self._core.leakage.size == 1 and not self._core.leakage.any()

    def flow(self, omega: ArrayLike, dp: ArrayLike) -> Any:
        """Real delivered flow (m³/s) at speed `omega` (rad/s) and pressure rise `dp` (Pa)."""
        return apply(self._core.flow, omega, dp, names=("omega", "dp"))

    def torque(self, omega: ArrayLike, dp: ArrayLike) -> Any:
        """Real shaft torque (N·m)."""
        return apply(self._core.torque, omega, dp, names=("omega", "dp"))

    def leakage(self, omega: ArrayLike, dp: ArrayLike) -> Any:
        """Leakage flow q_loss (m³/s)."""
        return apply(self._core.leakage_flow, omega, dp, names=("omega", "dp"))

    def loss_torque(self, omega: ArrayLike, dp: ArrayLike) -> Any:
        """Loss torque T_loss (N·m)."""
        return apply(self._core.loss_torque, omega, dp, names=("omega", "dp"))

    def efficiency(self, omega: ArrayLike, dp: ArrayLike) -> tuple[Any, Any, Any]:
        """``(eta_v, eta_m, eta_g)`` at (ω, Δp), broadcast over arrays."""
        eta_v, eta_m, eta_g = apply(self._core.efficiency, omega, dp, names=("omega", "dp"))
        return eta_v, eta_m, eta_g

    def extrapolated(self, omega: ArrayLike, dp: ArrayLike) -> Any:
        """True where a loss map was clamped or the cell has no data behind it."""
        return apply(self._core.extrapolated, omega, dp, names=("omega", "dp"))

    def peak_efficiency(
        self,
        speed_range: tuple[float, float] | None = None,
        pressure_range: tuple[float, float] | None = None,
        *,
        n: int = 97,
    ) -> PeakEfficiency:
        """The best global efficiency over `speed_range` (rad/s) × `pressure_range` (Pa),
        by default the data's ranges (the map's grid without a report). The core
        searches an `n` × `n` grid and refines from its best node.

        >>> import dhp
        >>> peak = dhp.catalog.load("azpw-8").peak_efficiency()
        >>> 0.7 < peak.eta_g < 0.95
        True
        """
        r = self.report
        speeds = _range("speed_range", speed_range, r.speed_data if r else _span(self.speed_nodes))
        pressures = _range(
            "pressure_range", pressure_range, r.pressure_data if r else _span(self.pressure_nodes)
        )
        return PeakEfficiency(*self._core.peak_efficiency(speeds, pressures, _count(n)))

    def _state(self) -> dict[str, Any]:
        c = self._core
        return {
            "displacement": c.displacement,
            "speed_nodes": c.speed_nodes,
            "pressure_nodes": c.pressure_nodes,
            "leakage": c.leakage,
            "torque_loss": c.torque_loss,
            "leakage_covered": c.leakage_covered,
            "torque_covered": c.torque_covered,
            "name": self.name,
            "report": self.report,
        }

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (type(self), self._state()))

    def __repr__(self) -> str:
        return f"FixedUnit({self.name!r}, displacement={self.displacement:.4g} m³/rad)"


class VariableUnit(Frozen):
    """A variable-displacement pump unit (e.g. an axial piston pump with swash plate).

    Loss maps are over speed (rad/s) × pressure (Pa) × displacement fraction ε ∈ [0, 1];
    the displacement in use is ``ε·max_displacement``.
    """

    __slots__ = ("_core", "name", "report")
    _core: _dhp.VariableUnit

    def __init__(
        self,
        max_displacement: float,
        speed_nodes: ArrayLike,
        pressure_nodes: ArrayLike,
        fraction_nodes: ArrayLike,
        leakage: ArrayLike,
        torque_loss: ArrayLike,
        *,
        leakage_covered: ArrayLike | None = None,
        torque_covered: ArrayLike | None = None,
        name: str | None = None,
        report: MapReport | None = None,
    ) -> None:
        def nodes(v: ArrayLike) -> list[float]:
            return [float(x) for x in np.asarray(v, dtype=np.float64).ravel()]

        core = _dhp.VariableUnit(
            float(max_displacement),
            nodes(speed_nodes),
            nodes(pressure_nodes),
            nodes(fraction_nodes),
            np.asarray(leakage, dtype=np.float64),
            np.asarray(torque_loss, dtype=np.float64),
            None if leakage_covered is None else np.asarray(leakage_covered, dtype=bool),
            None if torque_covered is None else np.asarray(torque_covered, dtype=bool),
        )
        self._set(
            _core=core,
            name=name or f"variable {max_displacement * 2e6 * np.pi:.3g} cc/rev",
            report=report,
        )

    @classmethod
    def _from_core(
        cls, core: _dhp.VariableUnit, name: str, report: MapReport | None = None
    ) -> VariableUnit:
        """A unit around a compiled one the core made."""
        if not isinstance(core, _dhp.VariableUnit):
            raise _dhp.InputError(f"core: a dhp._dhp.VariableUnit, got {type(core).__name__}")
        unit = object.__new__(cls)
        unit._set(_core=core, name=name, report=report)
        return unit

    @classmethod
    def ideal(cls, max_displacement: float, name: str | None = None) -> VariableUnit:
        """A lossless variable unit."""
        return cls._from_core(
            _dhp.VariableUnit.ideal(float(max_displacement)),
            name or f"ideal variable {max_displacement * 2e6 * np.pi:.3g} cc/rev",
        )

    @property
    def max_displacement(self) -> float:
        """Displacement at ε = 1, m³/rad."""
        return float(self._core.max_displacement)

    @property
    def speed_nodes(self) -> NDArray[np.float64]:
        return self._core.speed_nodes

    @property
    def pressure_nodes(self) -> NDArray[np.float64]:
        return self._core.pressure_nodes

    @property
    def fraction_nodes(self) -> NDArray[np.float64]:
        return self._core.fraction_nodes

    @property
    def leakage_table(self) -> NDArray[np.float64]:
        return self._core.leakage

    @property
    def torque_loss_table(self) -> NDArray[np.float64]:
        return self._core.torque_loss

    def flow(self, omega: ArrayLike, dp: ArrayLike, eps: ArrayLike) -> Any:
        """Real delivered flow (m³/s) at speed, pressure rise and displacement fraction."""
        return apply(self._core.flow, omega, dp, eps, names=("omega", "dp", "eps"))

    def torque(self, omega: ArrayLike, dp: ArrayLike, eps: ArrayLike) -> Any:
        """Real shaft torque (N·m)."""
        return apply(self._core.torque, omega, dp, eps, names=("omega", "dp", "eps"))

    def leakage(self, omega: ArrayLike, dp: ArrayLike, eps: ArrayLike) -> Any:
        """Leakage flow q_loss (m³/s)."""
        return apply(self._core.leakage_flow, omega, dp, eps, names=("omega", "dp", "eps"))

    def loss_torque(self, omega: ArrayLike, dp: ArrayLike, eps: ArrayLike) -> Any:
        """Loss torque T_loss (N·m)."""
        return apply(self._core.loss_torque, omega, dp, eps, names=("omega", "dp", "eps"))

    def efficiency(self, omega: ArrayLike, dp: ArrayLike, eps: ArrayLike) -> tuple[Any, Any, Any]:
        """``(eta_v, eta_m, eta_g)`` at (ω, Δp, ε)."""
        eta_v, eta_m, eta_g = apply(
            self._core.efficiency, omega, dp, eps, names=("omega", "dp", "eps")
        )
        return eta_v, eta_m, eta_g

    def extrapolated(self, omega: ArrayLike, dp: ArrayLike, eps: ArrayLike) -> Any:
        """True where a loss map was clamped or the cell has no data behind it."""
        return apply(self._core.extrapolated, omega, dp, eps, names=("omega", "dp", "eps"))

    def peak_efficiency(
        self,
        speed_range: tuple[float, float] | None = None,
        pressure_range: tuple[float, float] | None = None,
        fraction_range: tuple[float, float] | None = None,
        *,
        n: int = 61,
    ) -> PeakEfficiency:
        """The best global efficiency over speed × pressure × displacement fraction ε, by
        default over the data's ranges; the core searches an `n`-per-axis grid and
        refines from its best node."""
        r = self.report
        speeds = _range("speed_range", speed_range, r.speed_data if r else _span(self.speed_nodes))
        pressures = _range(
            "pressure_range", pressure_range, r.pressure_data if r else _span(self.pressure_nodes)
        )
        fallback = r.fraction_data if r and r.fraction_data else _span(self.fraction_nodes)
        fractions = _range("fraction_range", fraction_range, fallback)
        return PeakEfficiency(*self._core.peak_efficiency(speeds, pressures, fractions, _count(n)))

    def _state(self) -> dict[str, Any]:
        c = self._core
        return {
            "max_displacement": c.max_displacement,
            "speed_nodes": c.speed_nodes,
            "pressure_nodes": c.pressure_nodes,
            "fraction_nodes": c.fraction_nodes,
            "leakage": c.leakage,
            "torque_loss": c.torque_loss,
            "leakage_covered": c.leakage_covered,
            "torque_covered": c.torque_covered,
            "name": self.name,
            "report": self.report,
        }

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (type(self), self._state()))

    def __repr__(self) -> str:
        return f"VariableUnit({self.name!r}, max_displacement={self.max_displacement:.4g} m³/rad)"


def _rebuild(cls: type, state: dict[str, Any]) -> Any:
    state = dict(state)
    first = state.pop("displacement" if cls is FixedUnit else "max_displacement")
    name, report = state.pop("name"), state.pop("report")
    tables = [state.pop(k) for k in list(state) if k.endswith("_nodes")]
    leakage, torque_loss = state.pop("leakage"), state.pop("torque_loss")
    return cls(first, *tables, leakage, torque_loss, name=name, report=report, **state)
