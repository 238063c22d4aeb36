"""The duty cycle: demanded flow (and optionally pump pressure) over time, and
:func:`paper`, the reconstructed flow-demand cycle of COB-2021-1613 (its figure 9; see
:mod:`dhp.cycles` for how it was reconstructed)."""

from __future__ import annotations

from typing import Literal

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._dhp import InputError
from dhp._lib.arrays import flat_inputs, real_array
from dhp._lib.checks import real
from dhp.units import M3S_PER_LPM

__all__ = ["LS_MARGIN", "Cycle", "paper"]


#: Load-sensing margin (Pa) of :func:`from_actuators` and of the load-sensing load of
#: :func:`dhp.simulate` and :func:`dhp.score`, one default for one machine: 1.5 MPa,
#: the low end of mobile LS margins (1.4-2.5 MPa), enough for a compact machine's
#: metering valves and lines.
LS_MARGIN: float = _dhp.LS_MARGIN


class Cycle:
    """Demanded flow ``flows`` (m³/s) at ``times`` (s) and, optionally, the pump
    pressure ``pressures`` (Pa) each flow is wanted at; ``step`` holds each value until
    the next time, ``linear`` draws straight lines between points.

    A cycle with pressures is a machine's cycle as its pump sees it: the highest
    actuator pressure plus the load-sensing margin, moving with the flow. ``score`` and
    ``simulate`` then run the pump against those pressures (no ``load_pressure``). A
    flow-only cycle runs against a constant load pressure as in the paper.

    The compiled core holds and checks the cycle (times finite, >= 0 and increasing;
    flows and pressures finite and >= 0): one cycle type for the plant, the scorer and
    sweeps.
    """

    __slots__ = ("_core", "flows", "interpolation", "name", "pressures", "times")

    _core: _dhp.Cycle
    times: NDArray[np.float64]
    flows: NDArray[np.float64]
    pressures: NDArray[np.float64] | None
    interpolation: Literal["step", "linear"]
    name: str

    def __init__(
        self,
        times: ArrayLike,
        flows: ArrayLike,
        interpolation: Literal["step", "linear"] = "step",
        name: str = "cycle",
        *,
        pressures: ArrayLike | None = None,
    ) -> None:
        t = np.ascontiguousarray(real_array(times, "times").ravel())
        q = np.ascontiguousarray(real_array(flows, "flows").ravel())
        p = (
            None
            if pressures is None
            else np.ascontiguousarray(real_array(pressures, "pressures").ravel())
        )
        try:
            core = _dhp.Cycle(t, q, interpolation, p)
        except InputError as exc:
            raise InputError(f"cycle '{name}': {exc}") from exc
        self._adopt(core, name)

    def _adopt(self, core: _dhp.Cycle, name: str) -> None:
        t, q, p = core.times, core.flows, core.pressures
        for array in (t, q, p):
            if array is not None:
                array.flags.writeable = False
        for attr, value in (
            ("_core", core),
            ("times", t),
            ("flows", q),
            ("pressures", p),
            ("interpolation", core.interpolation),
            ("name", name),
        ):
            object.__setattr__(self, attr, value)

    @classmethod
    def _from_core(cls, core: _dhp.Cycle, name: str) -> Cycle:
        """Wraps a cycle the core built (checked there already)."""
        cycle = cls.__new__(cls)
        cycle._adopt(core, name)
        return cycle

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"Cycle is immutable: cannot set '{name}'")

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild, (self.times, self.flows, self.interpolation, self.name, self.pressures))

    def __repr__(self) -> str:
        with_p = ", with pressures" if self.pressures is not None else ""
        return (
            f"Cycle({self.name!r}, {self.times.size} points, {self.duration:g} s, "
            f"{self.interpolation}{with_p})"
        )

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    @property
    def has_pressures(self) -> bool:
        """Whether the cycle gives the pump pressure over time."""
        return self.pressures is not None

    def demand(self, t: ArrayLike) -> NDArray[np.float64]:
        """Demanded flow at times `t` (s), m³/s (held constant outside the cycle)."""
        (flat,), shape, _ = flat_inputs(t, names=("t",))
        return self._core.demand(flat).reshape(shape)

    def pressure(self, t: ArrayLike) -> NDArray[np.float64]:
        """Demanded pump pressure at times `t` (s), Pa (held constant outside the cycle).

        Raises :class:`dhp.InputError` for a flow-only cycle.
        """
        (flat,), shape, _ = flat_inputs(t, names=("t",))
        out = self._core.pressure(flat)
        if out is None:
            raise InputError(f"cycle '{self.name}' gives no pressures (a flow-only cycle)")
        return out.reshape(shape)

    def scaled(self, factor: float) -> Cycle:
        """The same cycle with every flow times `factor` (> 0), pressures unchanged: a
        machine's cycle put on a pump family of another size."""
        factor = real(factor, "factor")
        try:
            core = self._core.scaled(factor)
        except InputError as exc:
            raise InputError(f"cycle '{self.name}': {exc}") from exc
        return Cycle._from_core(core, f"{self.name}×{factor:g}")

    def instants(self, period: float) -> NDArray[np.float64]:
        """The control instants ``start + k·period`` before the end, s."""
        return self._core.instants(float(period))

    def frame(self) -> pl.DataFrame:
        """The cycle as a table: ``t_s``, ``flow_lpm`` and, with pressures,
        ``pressure_mpa`` (the form :func:`read` takes)."""
        columns: dict[str, NDArray[np.float64]] = {
            "t_s": self.times,
            "flow_lpm": self.flows / M3S_PER_LPM,
        }
        if self.pressures is not None:
            columns["pressure_mpa"] = self.pressures / 1e6
        return pl.DataFrame(columns)


def _rebuild(
    times: NDArray[np.float64],
    flows: NDArray[np.float64],
    interpolation: Literal["step", "linear"],
    name: str,
    pressures: NDArray[np.float64] | None,
) -> Cycle:
    return Cycle(times, flows, interpolation, name, pressures=pressures)


_PAPER_STEPS = (  # (start s, flow L/min)
    (0.0, 2.0),
    (6.0, 5.0),
    (10.0, 2.0),
    (16.0, 10.0),
    (20.0, 15.0),
    (24.0, 25.0),
    (28.0, 2.0),
    (34.0, 8.0),
    (38.0, 20.0),
    (42.0, 3.0),
    (48.0, 12.0),
    (52.0, 2.0),
)


def paper() -> Cycle:
    """The reconstructed 60 s flow-demand cycle of the paper (see the module docs)."""
    times = [t for t, _ in _PAPER_STEPS] + [60.0]
    flows = [q for _, q in _PAPER_STEPS] + [_PAPER_STEPS[-1][1]]
    return Cycle(np.array(times), np.array(flows) * M3S_PER_LPM, "step", name="paper")
