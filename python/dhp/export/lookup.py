"""The controller as a table, and the rule that reads it.

A :class:`ControllerTable` holds the digital pump's command (combination of units and
shaft speed) at every node of a rectilinear grid: a flow axis ``flow`` (m³/s, ascending,
``flow[0] = 0``, non-uniform) and a pressure axis ``pressure`` (Pa, ascending). Node
arrays are indexed ``[j, i]``: pressure index ``j``, flow index ``i`` (row-major by
pressure, so the flat index written to C and Structured Text is ``j * n_flow + i``).

**The lookup rule** (:meth:`ControllerTable.lookup`; the C header and the Structured
Text function block implement the same steps, in the same order):

1. A flow or pressure that is not a number, or negative, is taken as 0 and flagged
   :data:`BAD_INPUT` (the controller of :func:`dhp.simulate` reads such a sensor as 0).
2. ``q <= 0`` is standby: combination 0, the standby speed, status ``standby``.
3. Outside the grid the demand is clamped to its edge and flagged: :data:`FLOW_ABOVE`
   above ``flow[-1]``, :data:`PRESSURE_BELOW` / :data:`PRESSURE_ABOVE` outside the
   pressure axis. The flags are bits of the returned code (0: inside the grid).
4. The cell: ``i`` with ``flow[i] <= q < flow[i+1]`` and ``j`` likewise for the
   pressure, by binary search on each axis (the last cell takes its upper edge).
5. The combination is a category, never interpolated: it is the one of the cell's
   **nearest node** (per axis, the upper node from half the cell on). With the
   switching margin: if the caller's ``current`` combination is that node's band
   alternative (``alt_combination``: a combination within ``switch_margin`` of the best
   shaft power there), the pump stays on ``current``, at the node's ``alt_speed``.
6. The speed of that combination ``k``: bilinear in the cell when all four corners
   command ``k`` (as best or as band alternative); else linear in flow along the
   nearest node's pressure row when both of its corners there command ``k``; else the
   nearest node's speed.
7. The status (why the engine commands this: :data:`STATUS_NAMES`) is the nearest
   node's; ``feasible`` for a band alternative.

Node 0 of the flow axis holds the command for the smallest positive demand (the
engine's fallback below the pump's least flow: a combination at the lowest speed),
so step 2 is the only place where zero demand is special.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dhp._dhp import InputError, status_names

__all__ = [
    "BAD_INPUT",
    "FLOW_ABOVE",
    "PRESSURE_ABOVE",
    "PRESSURE_BELOW",
    "STATUS_NAMES",
    "Command",
    "ControllerTable",
]

#: Status codes as the table stores them (``status`` arrays): index = code.
STATUS_NAMES: tuple[str, ...] = tuple(status_names())
STANDBY = STATUS_NAMES.index("standby")
FEASIBLE = STATUS_NAMES.index("feasible")

#: Flag bits returned by a lookup.
FLOW_ABOVE = 1
PRESSURE_BELOW = 2
PRESSURE_ABOVE = 4
BAD_INPUT = 8


@dataclass(frozen=True)
class Command:
    """What a lookup returns, one entry per demand: ``combination`` (bit mask, bit i =
    unit i active), ``speed`` (rad/s), ``status`` (code into :data:`STATUS_NAMES`) and
    ``flags`` (bits :data:`FLOW_ABOVE`, :data:`PRESSURE_BELOW`, :data:`PRESSURE_ABOVE`,
    :data:`BAD_INPUT`; 0 inside the grid)."""

    combination: NDArray[np.uint32]
    speed: NDArray[np.float64]
    status: NDArray[np.uint8]
    flags: NDArray[np.uint8]


@dataclass(frozen=True, eq=False)
class ControllerTable:
    """The digital pump's command over a (flow, pressure) grid (see the module docs).

    Attributes:
        flow: flow axis, m³/s, ascending, ``flow[0] = 0``.
        pressure: pressure axis, Pa, ascending.
        combination: best combination at each node ``[j, i]`` (bit masks).
        speed: its shaft speed, rad/s.
        status: why (codes into :data:`STATUS_NAMES`; the engine's status of the demand).
        delivered: the flow the command delivers at the node (the engine's), m³/s.
        power_in: its shaft power, W.
        alt_combination: the switching margin's band: a combination (0: none) whose
            shaft power is within ``switch_margin`` of the best's at the node, so a
            controller already on it stays there (the combinations of the neighbouring
            regions along the flow axis are the ones considered).
        alt_speed: the speed at which ``alt_combination`` serves the node, rad/s (NaN:
            none).
        standby_speed: shaft speed at zero demand, rad/s.
        speed_range: (lowest, highest) shaft speed, rad/s.
        switch_margin: the margin the bands were computed for (share of shaft power).
        flow_resolution: the flow step to which combination changes were bisected, m³/s.
        unit_names: the pump's units, in bit order.
        speed_error: the largest speed error of the lookup against the engine at the
            centres of the cells whose four corners agree on the combination, rad/s
            (measured when the table was built).
        flow_error: the largest error of the delivered flow there, m³/s.
        straddling: the number of cells whose corners do not all command one
            combination (a switching boundary crosses them).
    """

    flow: NDArray[np.float64]
    pressure: NDArray[np.float64]
    combination: NDArray[np.uint32]
    speed: NDArray[np.float64]
    status: NDArray[np.uint8]
    delivered: NDArray[np.float64]
    power_in: NDArray[np.float64]
    alt_combination: NDArray[np.uint32]
    alt_speed: NDArray[np.float64]
    standby_speed: float
    speed_range: tuple[float, float]
    switch_margin: float
    flow_resolution: float
    unit_names: tuple[str, ...]
    speed_error: float = float("nan")
    flow_error: float = float("nan")
    straddling: int = field(default=-1)

    @property
    def shape(self) -> tuple[int, int]:
        """(pressure nodes, flow nodes)."""
        return (self.pressure.size, self.flow.size)

    def straddling_cells(self) -> NDArray[np.bool_]:
        """Cells ``[j, i]`` (between nodes j, j+1 and i, i+1) whose four corners do not
        all command the same best combination."""
        c = self.combination
        first = c[:-1, :-1]
        differ = (c[1:, :-1] != first) | (c[:-1, 1:] != first) | (c[1:, 1:] != first)
        return np.asarray(differ, dtype=np.bool_)

    def lookup(self, q: ArrayLike, p: ArrayLike, current: ArrayLike = 0) -> Command:
        """The command for demands `q` (m³/s) at pressures `p` (Pa), broadcast, with the
        controller's `current` combination (0: none, no hysteresis), by the module's
        lookup rule: the reference the C and Structured Text exports are tested
        against."""
        qa, pa, ca = np.broadcast_arrays(
            np.asarray(q, dtype=np.float64),
            np.asarray(p, dtype=np.float64),
            np.asarray(current, dtype=np.int64),
        )
        qa, pa = qa.ravel().copy(), pa.ravel().copy()
        cur = ca.ravel().astype(np.uint32)
        flags = np.zeros(qa.size, dtype=np.uint8)
        for a in (qa, pa):
            bad = ~(a >= 0.0)  # NaN or negative
            flags[bad] |= BAD_INPUT
            a[bad] = 0.0
        fq, fp = self.flow, self.pressure
        flags[qa > fq[-1]] |= FLOW_ABOVE
        flags[pa < fp[0]] |= PRESSURE_BELOW
        flags[pa > fp[-1]] |= PRESSURE_ABOVE
        qc = np.clip(qa, fq[0], fq[-1])
        pc = np.clip(pa, fp[0], fp[-1])
        i = np.clip(np.searchsorted(fq, qc, side="right") - 1, 0, fq.size - 2)
        j = np.clip(np.searchsorted(fp, pc, side="right") - 1, 0, fp.size - 2)
        tx = (qc - fq[i]) / (fq[i + 1] - fq[i])
        ty = (pc - fp[j]) / (fp[j + 1] - fp[j])
        ni = i + (tx >= 0.5)
        nj = j + (ty >= 0.5)
        comb = self.combination[nj, ni].copy()
        speed = self.speed[nj, ni].copy()
        status = self.status[nj, ni].copy()
        alt = self.alt_combination[nj, ni]
        keep = (cur != 0) & (alt == cur) & (alt != 0)
        comb[keep] = cur[keep]
        speed[keep] = self.alt_speed[nj, ni][keep]
        status[keep] = FEASIBLE

        def corner(jj: NDArray[np.intp], ii: NDArray[np.intp]) -> NDArray[np.float64]:
            """Speed of ``comb`` at node (jj, ii), NaN where the node does not command it."""
            s = np.where(self.combination[jj, ii] == comb, self.speed[jj, ii], np.nan)
            return np.where(
                np.isnan(s) & (self.alt_combination[jj, ii] == comb), self.alt_speed[jj, ii], s
            )

        s00, s10 = corner(j, i), corner(j, i + 1)
        s01, s11 = corner(j + 1, i), corner(j + 1, i + 1)
        bilinear = (1 - ty) * ((1 - tx) * s00 + tx * s10) + ty * ((1 - tx) * s01 + tx * s11)
        row_lo, row_hi = np.where(nj == j, s00, s01), np.where(nj == j, s10, s11)
        along = (1 - tx) * row_lo + tx * row_hi
        speed = np.where(
            np.isfinite(bilinear), bilinear, np.where(np.isfinite(along), along, speed)
        )
        standby = qa <= 0.0
        comb[standby] = 0
        speed[standby] = self.standby_speed
        status[standby] = STANDBY
        return Command(comb.astype(np.uint32), speed, status.astype(np.uint8), flags)

    def check(self) -> ControllerTable:
        """`self`, its arrays checked for shape and order (raises :class:`dhp.InputError`
        naming the array)."""
        nq, npr = self.flow.size, self.pressure.size
        if nq < 2 or npr < 2:
            raise InputError(f"table: at least 2 nodes per axis, got {nq} flows × {npr} pressures")
        for name, axis in (("flow", self.flow), ("pressure", self.pressure)):
            if not (np.all(np.isfinite(axis)) and np.all(np.diff(axis) > 0)):
                raise InputError(f"table: the {name} axis is not finite and strictly ascending")
        for name in (
            "combination",
            "speed",
            "status",
            "delivered",
            "power_in",
            "alt_combination",
            "alt_speed",
        ):
            if getattr(self, name).shape != (npr, nq):
                raise InputError(
                    f"table: {name} has shape {getattr(self, name).shape}, "
                    f"expected {(npr, nq)} (pressures × flows)"
                )
        return self
