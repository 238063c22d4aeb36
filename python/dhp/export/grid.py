"""Laying out a controller table's grid for a pump: axes, refinement, bands, errors.

Every number comes from the compiled engine: the commands from
:meth:`dhp.DigitalPump.best_many` with ``fallback=True`` (what the controller of
:func:`dhp.simulate` runs, also where the demand is not served), a combination's
curve over speed from :meth:`dhp.DigitalPump.evaluate_many`. This module only chooses
where to ask.

The grid:

- **pressure axis**: uniform, ``pressure_points`` nodes over ``pressure_range``
  (default: 0 to the highest pressure every unit's map covers);
- **flow axis**: ``flow_points`` uniform nodes from 0 to ``flow_range``'s top (default:
  5 % above the most the pump delivers at the lowest pressure, so the saturated region
  is in the table), plus, on every pressure line, the two ends of each change of the
  command's combination or status, bisected until they are at most
  ``flow_resolution`` apart, plus the edges of each switching margin's band (a node
  pair ``flow_resolution`` apart at each edge). The union over the pressure lines is
  the one flow axis (rectilinear: a binary search per axis in the lookup).

A change between two uniform nodes is found when their commands differ or when a
bisection midpoint shows one; a region narrower than the uniform step that starts and
ends between the same two nodes is not (make ``flow_points`` larger for such a pump).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dhp._dhp import ControlSettings, InputError
from dhp._lib.checks import real
from dhp.export.lookup import FEASIBLE, ControllerTable
from dhp.pump import DigitalPump
from dhp.units import lpm

__all__ = ["DEFAULT_FLOW_RESOLUTION", "MAX_NODES", "build"]

#: Default flow step to which combination changes are bisected, m³/s (0.02 L/min).
DEFAULT_FLOW_RESOLUTION = lpm(0.02)

#: Default cap on the table's nodes (flow × pressure): a larger grid is refused.
MAX_NODES = 400_000

# Speeds sampled along a combination's curve for the bands.
_CURVE_SPEEDS = 513

_F = NDArray[np.float64]


def _commands(pump: DigitalPump, q: _F, p: _F) -> dict[str, np.ndarray]:
    """The controller's command at each (q, p), as numpy columns."""
    frame = pump.best_many(q, p, fallback=True)
    return {
        "combination": frame["combination"].to_numpy().astype(np.uint32),
        "status": frame["status"].to_physical().to_numpy().astype(np.uint8),
        "speed": frame["speed"].to_numpy(),
        "flow": frame["flow"].to_numpy(),
        "power_in": frame["power_in"].to_numpy(),
        # What the controller's margin weighs: the electrical power with a drive.
        "power": frame["power_electrical"].to_numpy(),
    }


def _key(c: dict[str, np.ndarray]) -> NDArray[np.int64]:
    """What must not change inside a refined interval: combination and status."""
    return c["combination"].astype(np.int64) * 8 + c["status"].astype(np.int64)


def _positive(q: _F, smallest: float) -> _F:
    """Flows as the engine is asked them: node 0 (q = 0) as the smallest positive
    demand, whose command is the lookup's for any demand just above zero."""
    return np.where(q > 0.0, q, smallest)


def _brackets(
    pump: DigitalPump, pressure: _F, flow: _F, resolution: float, smallest: float
) -> tuple[NDArray[np.intp], _F, _F]:
    """The changes of command along every pressure line, each bisected to `resolution`:
    (pressure index, flow below, flow above) of each final bracket."""
    nq = flow.size
    jj = np.repeat(np.arange(pressure.size), nq)
    qq = np.tile(flow, pressure.size)
    keys = _key(_commands(pump, _positive(qq, smallest), pressure[jj])).reshape(-1, nq)
    j_idx, i_idx = np.nonzero(keys[:, 1:] != keys[:, :-1])
    j = j_idx.astype(np.intp)
    lo, hi = flow[i_idx].copy(), flow[i_idx + 1].copy()
    klo, khi = keys[j_idx, i_idx], keys[j_idx, i_idx + 1]
    while True:
        wide = hi - lo > resolution
        if not wide.any():
            return j, lo, hi
        mid = 0.5 * (lo[wide] + hi[wide])
        kmid = _key(_commands(pump, _positive(mid, smallest), pressure[j[wide]]))
        w_lo, w_hi, w_klo, w_khi, w_j = lo[wide], hi[wide], klo[wide], khi[wide], j[wide]
        upper = kmid == w_klo  # the change is above the midpoint
        lower = kmid == w_khi  # below it
        both = ~upper & ~lower  # a third command: a change on each side
        keep = ~wide
        parts = [
            (j[keep], lo[keep], hi[keep], klo[keep], khi[keep]),
            (w_j[upper], mid[upper], w_hi[upper], kmid[upper], w_khi[upper]),
            (w_j[lower], w_lo[lower], mid[lower], w_klo[lower], kmid[lower]),
            (w_j[both], w_lo[both], mid[both], w_klo[both], kmid[both]),
            (w_j[both], mid[both], w_hi[both], kmid[both], w_khi[both]),
        ]
        j = np.concatenate([part[0] for part in parts]).astype(np.intp)
        lo, hi = (np.concatenate([part[k] for part in parts]).astype(np.float64) for k in (1, 2))
        klo, khi = (np.concatenate([part[k] for part in parts]).astype(np.int64) for k in (3, 4))


class _Curves:
    """A combination's (flow, speed, power) over the speed range at one pressure, from
    the engine, cached per (combination, pressure)."""

    def __init__(self, pump: DigitalPump) -> None:
        self.pump = pump
        lo, hi = pump.speed_range
        self.speeds = np.linspace(lo, hi, _CURVE_SPEEDS)
        self.cache: dict[tuple[int, float], tuple[_F, _F]] = {}

    def curve(self, combination: int, p: float) -> tuple[_F, _F]:
        """(flows, powers) at the sampled speeds (flows ascending)."""
        key = (combination, p)
        if key not in self.cache:
            bits = tuple(i for i in range(32) if combination >> i & 1)
            frame = self.pump.evaluate_many(bits, self.speeds, p)
            power = frame["power_electrical"].to_numpy()  # the shaft power without a drive
            self.cache[key] = (frame["flow"].to_numpy(), power)
        return self.cache[key]

    def at(self, combination: int, p: float, q: _F) -> tuple[_F, _F]:
        """(speed, power) of `combination` serving flows `q` at `p`; NaN where it cannot
        (outside its flows over the speed range)."""
        flows, powers = self.curve(combination, p)
        if not np.all(np.diff(flows) > 0):
            return np.full(q.shape, np.nan), np.full(q.shape, np.nan)
        inside = (q >= flows[0]) & (q <= flows[-1])
        speed = np.where(inside, np.interp(q, flows, self.speeds), np.nan)
        power = np.where(inside, np.interp(q, flows, powers), np.nan)
        return speed, power


def _band_edges(
    curves: _Curves, p: float, below: int, above: int, q_lo: float, q_hi: float, margin: float
) -> list[float]:
    """The flows at which a controller on `below` (coming up) or on `above` (coming
    down) leaves it, around the change between `q_lo` and `q_hi`: where the other
    combination saves more than `margin` of its input power (shaft, or electrical with
    a drive), or where it can no longer serve the demand."""
    fb, _ = curves.curve(below, p)
    fa, _ = curves.curve(above, p)
    edges = []
    star = 0.5 * (q_lo + q_hi)
    # `below` kept above the change.
    up = np.linspace(star, min(fb[-1], star + 0.5 * star + 1e-12), 400)
    _, pb = curves.at(below, p, up)
    _, pa = curves.at(above, p, up)
    keep = np.isfinite(pb) & np.isfinite(pa) & (pa >= (1 - margin) * pb)
    if keep.any():
        edges.append(float(up[np.argmin(keep)] if not keep.all() else up[-1]))
    # `above` kept below the change.
    down = np.linspace(star, max(fa[0], 0.5 * star), 400)
    _, pb = curves.at(below, p, down)
    _, pa = curves.at(above, p, down)
    keep = np.isfinite(pb) & np.isfinite(pa) & (pb >= (1 - margin) * pa)
    if keep.any():
        edges.append(float(down[np.argmin(keep)] if not keep.all() else down[-1]))
    return edges


def _alternatives(
    curves: _Curves,
    flow: _F,
    pressure: _F,
    best: dict[str, np.ndarray],
    margin: float,
) -> tuple[NDArray[np.uint32], _F]:
    """Each node's band alternative: among the combinations of the neighbouring regions
    along its pressure line, the least-power one within `margin` of the best's shaft
    power (0 and NaN where none)."""
    shape = (pressure.size, flow.size)
    comb = best["combination"].reshape(shape)
    status = best["status"].reshape(shape)
    power = best["power"].reshape(shape)
    alt = np.zeros(shape, dtype=np.uint32)
    alt_speed = np.full(shape, np.nan)
    alt_power = np.full(shape, np.inf)
    if margin == 0.0:
        return alt, alt_speed
    for j, p in enumerate(pressure):
        row = comb[j]
        served = status[j] == FEASIBLE
        changes = np.nonzero((row[1:] != row[:-1]) & served[1:] & served[:-1])[0]
        for i in changes:
            for other, side in (
                (int(row[i]), slice(i + 1, None)),
                (int(row[i + 1]), slice(0, i + 1)),
            ):
                nodes = np.arange(flow.size)[side]
                nodes = nodes[served[nodes] & (row[nodes] != other)]
                if nodes.size == 0:
                    continue
                speed, pw = curves.at(other, float(p), flow[nodes])
                ok = np.isfinite(pw) & (power[j, nodes] >= (1 - margin) * pw)
                ok &= pw < alt_power[j, nodes]
                hit = nodes[ok]
                alt[j, hit] = other
                alt_speed[j, hit] = speed[ok]
                alt_power[j, hit] = pw[ok]
    return alt, alt_speed


def build(
    pump: DigitalPump,
    *,
    flow_range: tuple[float, float] | None = None,
    pressure_range: tuple[float, float] | None = None,
    flow_points: int = 61,
    pressure_points: int = 26,
    flow_resolution: float = DEFAULT_FLOW_RESOLUTION,
    control: ControlSettings | None = None,
    max_nodes: int = MAX_NODES,
) -> ControllerTable:
    """The controller table of `pump` (see the module docs for the grid).

    Args:
        pump: a :class:`dhp.DigitalPump`.
        flow_range: (0, highest) flow of the axis, m³/s; the axis always starts at 0.
        pressure_range: (lowest, highest) pressure of the axis, Pa.
        flow_points: uniform flow nodes before refinement (at least 3).
        pressure_points: pressure nodes (at least 2).
        flow_resolution: how close the nodes around a change of command are, m³/s.
        control: the controller's settings (:class:`dhp.ControlSettings`, as
            :func:`dhp.simulate` takes them; default the core's) whose switching margin's
            bands the table carries. The table holds greedy decisions: another policy is
            refused.
        max_nodes: refuse a grid of more nodes than this.

    Raises :class:`dhp.InputError` naming the setting: not a digital pump, a grid too
    coarse (too few points, a resolution no finer than the uniform step) or too fine
    (a resolution below what float64 resolves, more than `max_nodes` nodes).
    """
    if not isinstance(pump, DigitalPump):
        raise InputError(
            f"pump: a table of combinations needs a DigitalPump, got {type(pump).__name__}"
        )
    if pump.speeds is not None:
        raise InputError("pump: a stepped-speed pump is not supported by the table export yet")
    if control is None:
        control = ControlSettings()
    elif not isinstance(control, ControlSettings):
        raise InputError(f"control: expected a dhp.ControlSettings, got {type(control).__name__}")
    if control.policy.kind != "greedy":
        raise InputError(
            f"control: a table holds the greedy controller's decisions (with its switching "
            f"margin's bands); policy {control.policy!r} is not exported"
        )
    margin = control.switch_margin
    for name, n, least in (
        ("flow_points", flow_points, 3),
        ("pressure_points", pressure_points, 2),
    ):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise InputError(f"{name}: an integer, got {n!r:.40}")
        if n < least:
            raise InputError(f"{name}: grid too coarse, at least {least} nodes, got {n}")
    if pressure_range is None:
        top = min(float(unit.pressure_nodes[-1]) for unit in pump.units)
        pressure_range = (0.0, top)
    p_lo, p_hi = (real(v, f"pressure_range[{k}]") for k, v in enumerate(pressure_range))
    if not 0.0 <= p_lo < p_hi:
        raise InputError(
            f"pressure_range: (lowest, highest) in Pa with 0 <= lowest < highest, "
            f"got ({p_lo}, {p_hi})"
        )
    pressure = np.linspace(p_lo, p_hi, int(pressure_points))
    if flow_range is None:
        flow_range = (0.0, 1.05 * max(pump.flow_range(float(p))[1] for p in pressure))
    q_lo, q_hi = (real(v, f"flow_range[{k}]") for k, v in enumerate(flow_range))
    if q_lo != 0.0 or not q_hi > 0.0:
        raise InputError(
            f"flow_range: (0, highest) in m³/s: the axis starts at zero demand, "
            f"got ({q_lo}, {q_hi})"
        )
    uniform = np.linspace(0.0, q_hi, int(flow_points))
    step = uniform[1]
    res = real(flow_resolution, "flow_resolution")
    if not res > 0.0 or res >= step:
        raise InputError(
            f"flow_resolution: grid too coarse, must be in (0, {step:.4g}) m³/s "
            f"(the uniform step), got {res:.4g}"
        )
    if res < 1e-9 * q_hi:
        raise InputError(
            f"flow_resolution: grid too fine, {res:.3g} m³/s is below 1e-9 of the axis "
            f"({q_hi:.3g} m³/s)"
        )
    if uniform.size * pressure.size > max_nodes:
        raise InputError(
            f"flow_points × pressure_points: grid too fine, {uniform.size * pressure.size} "
            f"nodes > max_nodes = {max_nodes}"
        )
    smallest = min(res, step) * 1e-3
    j, lo, hi = _brackets(pump, pressure, uniform, res, smallest)
    nodes = [uniform, lo, hi]
    curves = _Curves(pump)
    if margin > 0.0:
        # Band edges: where a controller on either side of a change leaves it.
        before = _commands(pump, _positive(lo, smallest), pressure[j])
        after = _commands(pump, _positive(hi, smallest), pressure[j])
        served = (before["status"] == FEASIBLE) & (after["status"] == FEASIBLE)
        served &= before["combination"] != after["combination"]
        edges: list[float] = []
        for k in np.nonzero(served)[0]:
            edges += _band_edges(
                curves,
                float(pressure[j[k]]),
                int(before["combination"][k]),
                int(after["combination"][k]),
                float(lo[k]),
                float(hi[k]),
                margin,
            )
        e = np.asarray(edges, dtype=np.float64)
        nodes += [e - 0.5 * res, e + 0.5 * res]
    flow = np.unique(np.clip(np.concatenate(nodes), 0.0, q_hi))
    flow = flow[np.concatenate(([True], np.diff(flow) > 1e-6 * res))]
    total = flow.size * pressure.size
    if total > max_nodes:
        raise InputError(
            f"flow_resolution: grid too fine, {flow.size} flow nodes × {pressure.size} "
            f"pressures = {total} nodes > max_nodes = {max_nodes} (a coarser "
            f"flow_resolution, fewer pressure_points or a larger max_nodes)"
        )
    qq = np.tile(flow, pressure.size)
    pp = np.repeat(pressure, flow.size)
    best = _commands(pump, _positive(qq, smallest), pp)
    alt, alt_speed = _alternatives(curves, flow, pressure, best, margin)
    shape = (pressure.size, flow.size)
    table = ControllerTable(
        flow=flow,
        pressure=pressure,
        combination=best["combination"].reshape(shape),
        speed=best["speed"].reshape(shape),
        status=best["status"].reshape(shape),
        delivered=best["flow"].reshape(shape),
        power_in=best["power_in"].reshape(shape),
        alt_combination=alt,
        alt_speed=alt_speed,
        standby_speed=pump.standby_speed,
        speed_range=pump.speed_range,
        switch_margin=margin,
        flow_resolution=res,
        unit_names=tuple(unit.name for unit in pump.units),
    ).check()
    return _with_errors(pump, table)


def measure(pump: DigitalPump, table: ControllerTable, q: _F, p: _F) -> dict[str, np.ndarray]:
    """The table's lookup against the engine at demands (q, p) (no hysteresis): the
    engine's and the table's combination and speed, the flow each command delivers
    (the table's evaluated by the engine), and whether the demand's cell straddles a
    change of combination."""
    engine = _commands(pump, q, p)
    command = table.lookup(q, p)
    delivered = np.full(q.shape, np.nan)
    for c in np.unique(command.combination):
        at = command.combination == c
        if c == 0:
            delivered[at] = 0.0
            continue
        bits = tuple(i for i in range(32) if int(c) >> i & 1)
        delivered[at] = pump.evaluate_many(bits, command.speed[at], p[at])["flow"].to_numpy()
    fq, fp = table.flow, table.pressure
    i = np.clip(np.searchsorted(fq, np.clip(q, fq[0], fq[-1]), side="right") - 1, 0, fq.size - 2)
    j = np.clip(np.searchsorted(fp, np.clip(p, fp[0], fp[-1]), side="right") - 1, 0, fp.size - 2)
    return {
        "engine_combination": engine["combination"],
        "engine_speed": engine["speed"],
        "engine_flow": engine["flow"],
        "table_combination": command.combination,
        "table_speed": command.speed,
        "table_flow": delivered,
        "straddling": table.straddling_cells()[j, i],
    }


def _with_errors(pump: DigitalPump, table: ControllerTable) -> ControllerTable:
    """`table` with its stated errors, measured at the centre of every cell."""
    fq, fp = table.flow, table.pressure
    cq = 0.5 * (fq[1:] + fq[:-1])
    cp = 0.5 * (fp[1:] + fp[:-1])
    q = np.tile(cq, cp.size)
    p = np.repeat(cp, cq.size)
    m = measure(pump, table, q, p)
    agree = ~m["straddling"] & (m["engine_combination"] == m["table_combination"])
    speed_error = np.abs(m["table_speed"] - m["engine_speed"])[agree]
    flow_error = np.abs(m["table_flow"] - m["engine_flow"])[agree]
    return ControllerTable(
        **{
            **{k: getattr(table, k) for k in table.__dataclass_fields__},
            "speed_error": float(speed_error.max()) if speed_error.size else 0.0,
            "flow_error": float(flow_error.max()) if flow_error.size else 0.0,
            "straddling": int(table.straddling_cells().sum()),
        }
    )


def axis_summary(values: Sequence[float] | _F, scale: float, unit: str) -> str:
    """``n nodes, a–b unit`` for a header comment."""
    v = np.asarray(values) / scale
    return f"{v.size} nodes, {v[0]:.6g}–{v[-1]:.6g} {unit}"
