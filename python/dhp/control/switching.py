"""What a change of combination costs in the plant: :func:`switching_cost`.

A commutation from combination *a* to *b* at a demand (q, p) is run in the plant
(:func:`dhp.simulate`, the load-sensing load at the constant pressure `p`, the
controller following the plan *a* then *b* through :meth:`dhp.Policy.follow`) and held
against two runs that stay on *a* and on *b*: the switch's cost is what it adds to the
losses (shaft energy that does not reach the load, ∫P_in dt − ∫p_L·q_m dt − the change of
stored energy) beyond the time-weighted steady losses of the two, and its shortfall the
volume the load misses against them. Everything a commutation does in the circuit is in
that difference: compressing a unit's outlet volume to system pressure, venting it, the
valves throttling while they travel, the speed step, the flow dip or peak and the
pressure it costs. A shortfall is a cost too, paid later or by the machine: a switch
whose energy is negative under-delivers for a while rather than saving anything.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import polars as pl

from dhp._dhp import Circuit, ControlSettings, InputError, Policy
from dhp._lib.checks import real
from dhp._lib.extrapolation import ExtrapolationWarning
from dhp.cycles import LS_MARGIN, Cycle
from dhp.plant.simulation import simulate
from dhp.plant.summary import Summary
from dhp.pump import DigitalPump

__all__ = ["SwitchingCost", "SwitchingCostTable", "switching_cost", "switching_costs"]

#: Time on the first combination before the switch, s: well past the start's settling.
BEFORE = 0.5


@dataclass(frozen=True)
class SwitchingCost:
    """One commutation's cost in the plant (see the module docs). SI units.

    ``energy`` (J) is the extra loss, ``shortfall`` (m³) the volume the load missed,
    both against steady running on the two combinations; ``balance_error`` the largest
    energy-balance error of the runs behind them (their accuracy).
    """

    from_combination: int
    to_combination: int
    q: float
    p: float
    energy: float
    shortfall: float
    balance_error: float


def _loss(s: Summary) -> float:
    return s.energy_in - s.energy_load - s.energy_stored_change


def switching_cost(
    pump: DigitalPump,
    from_combination: int,
    to_combination: int,
    q: float,
    p: float,
    *,
    settle: float = 1.5,
    circuit: Circuit | None = None,
    control: ControlSettings | None = None,
) -> SwitchingCost:
    """The plant's cost of switching `pump` from `from_combination` to `to_combination`
    (bit masks, as frames and :meth:`dhp.Policy.follow` name them) at demand `q` (m³/s)
    and pump pressure `p` (Pa, above the load-sensing margin), with `settle` s after the
    switch for the circuit to come back to steady state (the 5 L system volume of the
    paper's circuit takes about a second), run by `control`'s controller (its policy
    replaced by the plan; default dhp's, whose commutations are coordinated:
    ``ControlSettings.paper()`` measures the paper's stepped speed).

    Raises :class:`dhp.InputError` when a combination cannot serve the demand there (it
    would not be what runs), or for bad arguments.
    """
    if not isinstance(pump, DigitalPump):
        raise InputError(f"pump: expected a dhp.DigitalPump, got {type(pump).__name__}")
    q, p, settle = real(q, "q"), real(p, "p"), real(settle, "settle")
    if not (np.isfinite(q) and q > 0):
        raise InputError(f"q: a demand > 0 (m³/s), got {q}")
    if not (np.isfinite(p) and p > LS_MARGIN):
        raise InputError(f"p: a pump pressure above the {LS_MARGIN:g} Pa margin, got {p}")
    if not (np.isfinite(settle) and settle > 0):
        raise InputError(f"settle: a time > 0 (s), got {settle}")
    masks = {"from_combination": from_combination, "to_combination": to_combination}
    for name, mask in masks.items():
        if isinstance(mask, bool) or not isinstance(mask, (int, np.integer)):
            raise InputError(f"{name}: a combination bit mask (int), got {mask!r}")
    if pump.best_many([q], [p])["status"][0] != "feasible":
        raise InputError(f"q: the pump cannot serve {q:g} m³/s at {p:g} Pa")
    run = _runner(pump, q, p, settle, circuit, control)
    return _measure(pump, int(from_combination), int(to_combination), q, p, settle, circuit, run)


Run = Callable[[int, int], tuple[Summary, np.ndarray, np.ndarray]]


def _runner(
    pump: DigitalPump,
    q: float,
    p: float,
    settle: float,
    circuit: Circuit | None,
    control: ControlSettings | None = None,
) -> Run:
    """Plant runs at one demand: the plan a-then-b (a = b: steady), each run once."""
    duration = BEFORE + settle
    cycle = Cycle(
        np.array([0.0, duration]),
        np.array([q, q]),
        pressures=np.array([p, p]),
        interpolation="linear",
        name="switch",
    )
    done: dict[tuple[int, int], tuple[Summary, np.ndarray, np.ndarray]] = {}

    def run(a: int, b: int) -> tuple[Summary, np.ndarray, np.ndarray]:
        if (a, b) not in done:
            plan = Policy.follow([0.0, BEFORE], [a, b])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ExtrapolationWarning)
                base = ControlSettings() if control is None else control
                result = simulate(pump, cycle, control=base.replace(policy=plan), circuit=circuit)
            frame = result.frame
            done[(a, b)] = (result.summary, frame["t"].to_numpy(), frame["active"].to_numpy())
        return done[(a, b)]

    return run


def _measure(
    pump: DigitalPump,
    a: int,
    b: int,
    q: float,
    p: float,
    settle: float,
    circuit: Circuit | None,
    run: Run | None = None,
) -> SwitchingCost:
    run = run or _runner(pump, q, p, settle, circuit)
    duration = BEFORE + settle
    switched, t, active = run(a, b)
    steady_a, _, active_a = run(a, a)
    steady_b, _, active_b = run(b, b)
    # Each combination must be what ran: before and after the switch, and when steady.
    for name, mask, ran in (
        ("from_combination", a, active[t < BEFORE]),
        ("to_combination", b, active[t > BEFORE + 0.05]),
        ("from_combination", a, active_a),
        ("to_combination", b, active_b),
    ):
        if not (ran == mask).all():
            raise InputError(
                f"{name}: combination {mask:#b} cannot serve {q:g} m³/s at {p:g} Pa "
                "within the speed range (the controller ran another)"
            )
    w = BEFORE / duration
    energy = _loss(switched) - (w * _loss(steady_a) + (1 - w) * _loss(steady_b))
    p_load = p - LS_MARGIN

    def volume(s: Summary) -> float:
        return s.energy_load / p_load

    shortfall = w * volume(steady_a) + (1 - w) * volume(steady_b) - volume(switched)
    balance = max(abs(s.energy_balance_error) for s in (switched, steady_a, steady_b))
    return SwitchingCost(a, b, q, p, float(energy), float(shortfall), float(balance))


@dataclass(frozen=True)
class SwitchingCostTable:
    """Switching costs measured in the plant on a (pressure, flow) grid, for looking up
    between its nodes (:meth:`cost`). ``frame``: one row per measured switch
    (``from_combination``, ``to_combination``, ``p``, ``q``, ``energy`` J, ``shortfall``
    m³). Valid inside the grid only, and only where both combinations serve the demand
    at all four corners of the cell (the pairs and nodes in ``frame``)."""

    pressures: tuple[float, ...]
    flows: tuple[float, ...]
    frame: pl.DataFrame

    def grid(self) -> tuple[list[float], list[float], list[tuple[int, int]], list[list[float]]]:
        """The table as the compiled schedule takes it: (pressures, flows, pairs,
        energies), each pair's energies over pressure × flow (row-major), NaN where not
        measured."""
        ps, qs = list(self.pressures), list(self.flows)
        where = {(p, q): k for k, (p, q) in enumerate((p, q) for p in ps for q in qs)}
        pairs: list[tuple[int, int]] = []
        energies: list[list[float]] = []
        grouped = self.frame.group_by(["from_combination", "to_combination"], maintain_order=True)
        for (a, b), rows in grouped:
            values = [float("nan")] * len(where)
            for p, q, e in rows.select("p", "q", "energy").iter_rows():
                values[where[(p, q)]] = float(e)
            pairs.append((int(a), int(b)))
            energies.append(values)
        return ps, qs, pairs, energies

    def cost(self, from_combination: int, to_combination: int, q: float, p: float) -> float:
        """The energy (J) of switching at demand `q` (m³/s) and pressure `p` (Pa):
        bilinear between the four measured nodes around it; an error outside the grid
        or where the pair was not measured at all four."""
        q, p = real(q, "q"), real(p, "p")
        ps, qs = np.asarray(self.pressures), np.asarray(self.flows)
        if not (ps[0] <= p <= ps[-1]) or not (qs[0] <= q <= qs[-1]):
            raise InputError(
                f"(q, p) = ({q:g} m³/s, {p:g} Pa) is outside the measured grid "
                f"({qs[0]:g}–{qs[-1]:g} m³/s, {ps[0]:g}–{ps[-1]:g} Pa)"
            )
        i = int(np.clip(np.searchsorted(ps, p, side="right") - 1, 0, ps.size - 2))
        j = int(np.clip(np.searchsorted(qs, q, side="right") - 1, 0, qs.size - 2))
        pair = self.frame.filter(
            (pl.col("from_combination") == from_combination)
            & (pl.col("to_combination") == to_combination)
        )
        corners = {}
        for di, dj in itertools.product((0, 1), (0, 1)):
            hit = pair.filter((pl.col("p") == ps[i + di]) & (pl.col("q") == qs[j + dj]))
            if hit.height == 0:
                raise InputError(
                    f"switch {from_combination:#b} → {to_combination:#b} was not measured at "
                    f"{qs[j + dj]:g} m³/s, {ps[i + di]:g} Pa (a combination cannot serve there)"
                )
            corners[(di, dj)] = float(hit["energy"][0])
        x = (p - ps[i]) / (ps[i + 1] - ps[i])
        y = (q - qs[j]) / (qs[j + 1] - qs[j])
        return float(
            corners[(0, 0)] * (1 - x) * (1 - y)
            + corners[(1, 0)] * x * (1 - y)
            + corners[(0, 1)] * (1 - x) * y
            + corners[(1, 1)] * x * y
        )


def switching_costs(
    pump: DigitalPump,
    pressures: Sequence[float],
    flows: Sequence[float],
    *,
    combinations: Sequence[int] | None = None,
    settle: float = 1.5,
    circuit: Circuit | None = None,
    control: ControlSettings | None = None,
) -> SwitchingCostTable:
    """Measure :func:`switching_cost` for every ordered pair of `combinations` (bit masks;
    default all of the pump's) at every node of `pressures` (Pa) × `flows` (m³/s), both
    increasing with at least two values, where both combinations serve the demand, by
    `control`'s controller (as :func:`switching_cost`). The steady runs are shared
    between the pairs of a node."""
    if not isinstance(pump, DigitalPump):
        raise InputError(f"pump: expected a dhp.DigitalPump, got {type(pump).__name__}")
    axes = {}
    for name, values in (("pressures", pressures), ("flows", flows)):
        v = np.asarray([real(x, name) for x in values], dtype=float)
        if v.size < 2 or not np.all(np.diff(v) > 0):
            raise InputError(f"{name}: at least two values, increasing, got {list(values)}")
        axes[name] = v
    n = len(pump.units)
    masks = list(range(1, 2**n)) if combinations is None else [int(m) for m in combinations]
    rows = []
    for p in axes["pressures"]:
        for q in axes["flows"]:
            run = _runner(pump, float(q), float(p), settle, circuit, control)
            for a, b in itertools.permutations(masks, 2):
                try:
                    c = _measure(pump, a, b, float(q), float(p), settle, circuit, run)
                except InputError:
                    continue  # a combination cannot serve this node
                rows.append(
                    {
                        "from_combination": a,
                        "to_combination": b,
                        "p": float(p),
                        "q": float(q),
                        "energy": c.energy,
                        "shortfall": c.shortfall,
                    }
                )
    schema = {
        "from_combination": pl.Int64,
        "to_combination": pl.Int64,
        "p": pl.Float64,
        "q": pl.Float64,
        "energy": pl.Float64,
        "shortfall": pl.Float64,
    }
    return SwitchingCostTable(
        tuple(axes["pressures"].tolist()),
        tuple(axes["flows"].tolist()),
        pl.DataFrame(rows, schema=schema),
    )
