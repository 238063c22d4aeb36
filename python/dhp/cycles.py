"""Duty cycles: demanded flow over time.

:func:`paper` is dhp's reconstruction of the flow-demand cycle of COB-2021-1613 (its
figure 9): 12 steps over 60 s between 2 and 25 L/min, 26 s of it (43 %) at 2 L/min and
32 s at 3 L/min or less. The paper prints no numbers for it; each choice comes from its
text. The highest level, 25 L/min, is where the VDP reaches the "86 % of its maximum
displacement" of §4 (25/(28 cm³/rev · 1050 rpm) = 0.85). The lowest, 2 L/min, is the
least the DHP delivers without spilling (its 4 cm³/rev unit at 500 rpm) and the "lowest
flow rate requested" at which the paper quotes both pumps (DHP above 60 %, VDP below 40
%). The levels between (3, 5, 8, 10, 12, 15, 20 L/min) span the combinations of figure
3, and the steps of 4 to 6 s are long enough for the VDP's swash plate (τ = 0.14 s) and
the relief valve (0.12 s) to settle, as the plateaus of figures 9 to 11 do. The long
low-flow periods ("low demand cycles", §5) weigh the means: every mean is close to
linear in the share of time at 2 L/min, and the study's sensitivity table shows by how
much. §4 keeps the DHP at 1000 rpm on standby, which implies zero-demand periods
somewhere in the experiment; the paper's figures describe a cycle between about 2 and 25
L/min, so the reconstruction has none, and the sensitivity table shows what standby
before and after the work changes. Results on this cycle are comparable with the paper's
in kind, not to the decimal.

:func:`read` takes a user's cycle from CSV or Parquet: a ``t_s`` column, a flow column
(``flow_lpm``, ``flow_m3s``, ``flow_gpm``) and optionally a pressure column
(``pressure_mpa``, ``pressure_bar``, ``pressure_kpa``, ``pressure_pa``,
``pressure_psi``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import polars as pl
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._dhp import InputError, LoadSensing
from dhp._lib import tables
from dhp._lib.arrays import flat_inputs, real_array
from dhp._lib.checks import optional_real, real
from dhp._lib.settings import load_sensing_settings, reject_unknown
from dhp.units import M3S_PER_LPM

__all__ = [
    "LS_MARGIN",
    "ActuatorCycle",
    "Cycle",
    "Cylinder",
    "Motor",
    "from_actuators",
    "paper",
    "random",
    "read",
]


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


def _unit_columns(quantity: str) -> dict[str, float]:
    """The unit-named columns map files accept for `quantity`, with factors to SI."""
    from dhp.maps.columns import UNITS

    return {name: factor for name, (q, factor) in UNITS.items() if q == quantity}


def read(
    path: str | Path,
    interpolation: Literal["step", "linear"] = "step",
    *,
    columns: Mapping[str, str | None] | None = None,
    skip_rows: int | None = None,
    separator: str | None = None,
    decimal: str | None = None,
    encoding: str = "utf-8",
) -> Cycle:
    """A cycle from CSV/Parquet: a ``t_s`` column, one flow column and optionally one
    pressure column, each named with its unit as map files are: ``flow_lpm``,
    ``flow_m3s`` or ``flow_gpm``; ``pressure_mpa``, ``pressure_bar``, ``pressure_kpa``,
    ``pressure_pa`` or ``pressure_psi`` (the pump pressure each flow is wanted at).

    Files as they come are read as :func:`dhp.maps.read` reads them (see
    :mod:`dhp._lib.tables`): ``columns=`` maps the file's own headers to these names
    (``{"Time [s]": "t_s", "Q [l/min]": "flow_lpm"}``), lines above the header are
    skipped (found, or ``skip_rows=``), ``;``-separated files with decimal commas are
    recognised (or ``separator=``, ``decimal=``), ``encoding=`` reads other encodings.
    Raises :class:`dhp.InputError` naming the file (line, row and column) for anything
    it cannot read (text, empty cells, non-finite or negative values, times that do not
    increase), FileNotFoundError for a missing file.
    """
    path = Path(path)
    flow_units = _unit_columns("flow")
    pressure_units = _unit_columns("pressure")
    schema = tables.Schema(
        names=frozenset({"t_s", *flow_units, *pressure_units}),
        error=InputError,
        example="t_s, flow_lpm, pressure_mpa",
    )
    table = tables.load(
        path,
        schema,
        columns=columns,
        skip_rows=skip_rows,
        separator=separator,
        decimal=decimal,
        encoding=encoding,
    )
    names = table.frame.columns
    if "t_s" not in names:
        shown = ", ".join(table.header(c) for c in names)
        raise table.fail(f"no 't_s' column (time in seconds); columns are {shown}")
    flow_cols = [c for c in names if c in flow_units]
    pressure_cols = [c for c in names if c in pressure_units]
    if not flow_cols:
        raise table.fail(f"no flow column ({', '.join(flow_units)})")
    for kind, found in (("flow", flow_cols), ("pressure", pressure_cols)):
        if len(found) > 1:
            raise table.fail(
                f"{len(found)} {kind} columns ({', '.join(table.header(c) for c in found)}); "
                f"a cycle has one"
            )
    known = {"t_s", *flow_cols, *pressure_cols}
    unknown = [c for c in names if c not in known]
    if unknown:

        def hint_for(column: str) -> str | None:
            # A quantity without its unit: say which units there are, as map files do.
            stem = column.split("_")[0]
            if stem in ("flow", "pressure") and column not in schema.names:
                from dhp.maps.columns import QUANTITY_HINT

                return f"cannot tell the unit: name it {QUANTITY_HINT[stem]}"
            guess = tables.suggest(table.headers[column], schema.names)
            return f"did you mean {guess}?" if guess and guess not in names else None

        hint = "".join(
            f" ({table.header(c)}: {h})" for c in unknown if (h := hint_for(c)) is not None
        )
        raise table.fail(
            f"unknown column(s) {', '.join(table.header(c) for c in unknown)}; a cycle has "
            f"t_s, one flow column and optionally one pressure column{hint}"
        )
    t = table.numbers("t_s", required=True)
    q = table.numbers(flow_cols[0], required=True) * flow_units[flow_cols[0]]
    p = None
    if pressure_cols:
        col = pressure_cols[0]
        p = table.numbers(col, required=True)
        negative = np.flatnonzero(p < 0)
        if negative.size:
            row = int(negative[0]) + 1
            raise table.fail(f"{p[row - 1]:g} is negative: a pump pressure is >= 0", row, col)
        p = p * pressure_units[col]
    for col, values in (("t_s", t), (flow_cols[0], q)):
        bad = np.flatnonzero(values < 0)
        if bad.size:
            row = int(bad[0]) + 1
            raise table.fail(f"{values[row - 1]:g} is negative", row, col)
    steps = np.flatnonzero(np.diff(t) <= 0)
    if steps.size:
        row = int(steps[0]) + 2
        raise table.fail(
            f"time {t[row - 1]:g} s does not increase (it follows {t[row - 2]:g} s)", row, "t_s"
        )
    try:
        return Cycle(t, q, interpolation, name=path.stem, pressures=p)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from exc


# Actuator traces ----------------------------------------------------------------------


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


#: Load-sensing margin (Pa) of :func:`from_actuators` and of the load-sensing load of
#: :func:`dhp.simulate` and :func:`dhp.score`, one default for one machine: 1.5 MPa,
#: the low end of mobile LS margins (1.4-2.5 MPa), enough for a compact machine's
#: metering valves and lines.
LS_MARGIN: float = _dhp.LS_MARGIN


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


def _seed(value: object) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"seed: expected an int, got {type(value).__name__} {value!r:.40}")
    seed = int(value)
    if not 0 <= seed < 2**64:
        raise InputError(f"seed: must be in [0, 2**64), got {seed}")
    return seed


def random(
    duration: float,
    seed: int,
    *,
    output_period: float | None = None,
    mean_flow: float | None = None,
    flow_std: float | None = None,
    max_flow: float | None = None,
    mean_pressure: float | None = None,
    pressure_std: float | None = None,
    min_pressure: float | None = None,
    max_pressure: float | None = None,
    standby_pressure: float | None = None,
    bandwidth: float | None = None,
    correlation: float | None = None,
    idle_share: float | None = None,
    mean_idle: float | None = None,
) -> Cycle:
    """A synthetic, reproducible, fast-varying duty cycle with pressure: band-limited
    flow and pressure as a machine's load-sensing pump sees them, not a staircase.
    Named ``random(seed=…)`` so results on it read as synthetic. SI units.

    The defaults describe a mini-excavator-like cycle scaled to the catalog pumps: flow
    0-32 L/min around 14 ± 7 L/min, pressure 2-27 MPa around 14 ± 6 MPa, changing
    several times a second (``bandwidth`` 1.5 Hz), idle a fifth of the time in pauses of
    1.5 s on average, a point every ``output_period`` (0.01 s; the step used is the
    nearest one that divides ``duration``, s, evenly). The cycle is linear between its
    points.

    How it is made (docs/cycles.md has the details):

    - two unit-variance Gaussian processes, the output of a second-order Butterworth
      low-pass at ``bandwidth`` Hz driven by white noise, discretised exactly (so the
      spectrum falls 40 dB per decade above the corner, 1.1 % of the power beyond three
      times it, before clipping and idle periods);
    - flow ``mean_flow + flow_std·z₁`` and pressure ``mean_pressure + pressure_std·z₂``,
      correlated by ``correlation`` (in [−1, 1]) as in a real LS machine where more
      work means more flow at a higher load;
    - **clipped**: flow to ``[0, max_flow]`` (m³/s), pressure to ``[min_pressure,
      max_pressure]`` (Pa). ``mean_flow``/``flow_std`` and ``mean_pressure``/
      ``pressure_std`` are therefore the moments of the working values *before*
      clipping; with the defaults about 2.3 % of the working time sits at each lower
      bound, 0.5 % at the highest flow and 1.3–1.5 % at the highest pressure (the
      catalog's three-unit DHP tops out at 29.6 L/min and its maps at 25 MPa, so the
      defaults exercise its above-maximum and extrapolation handling, as a measured
      machine cycle did);
    - idle periods from a two-state Markov chain, idle ``idle_share`` (in [0, 1)) of the
      time on average in periods of ``mean_idle`` s on average: flow exactly 0 and
      pressure ``standby_pressure`` (Pa, in [min, max]; default ``min_pressure``). The
      working values fade in and out over half a period of the bandwidth (a raised
      cosine inside the working time), so idling puts no steps into the cycle.

    The random numbers are dhp's own (SplitMix64 streams, Box–Muller normals; no
    platform or library generator), so ``seed`` (an int in [0, 2**64)) gives the same
    cycle on every platform and version of numpy. Raises :class:`dhp.InputError`
    naming the argument for any value out of its domain (``duration`` and
    ``output_period`` > 0 and at most 10 million points, standard deviations >= 0,
    means within their bounds, ``min_pressure <= max_pressure``, ``bandwidth`` between
    1e-4 and 0.25 cycles per step, ...).

    >>> from dhp import cycles
    >>> c = cycles.random(10.0, seed=0)
    >>> c.name, c.times.size, c.has_pressures, c.interpolation
    ('random(seed=0)', 1001, True, 'linear')
    >>> bool((c.flows <= 32 / 60000 + 1e-12).all() and (c.pressures >= 2e6).all())
    True
    """
    seed = _seed(seed)
    settings = {
        "output_period": output_period,
        "mean_flow": mean_flow,
        "flow_std": flow_std,
        "max_flow": max_flow,
        "mean_pressure": mean_pressure,
        "pressure_std": pressure_std,
        "min_pressure": min_pressure,
        "max_pressure": max_pressure,
        "standby_pressure": standby_pressure,
        "bandwidth": bandwidth,
        "correlation": correlation,
        "idle_share": idle_share,
        "mean_idle": mean_idle,
    }
    core = _dhp.random_cycle(
        real(duration, "duration"),
        seed,
        **{name: optional_real(value, name) for name, value in settings.items()},
    )
    return Cycle._from_core(core, f"random(seed={seed})")
