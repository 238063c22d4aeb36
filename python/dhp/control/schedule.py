"""The optimal schedule over a known cycle: :func:`schedule`, the sequence of
combinations and speeds that draws the least energy plus a penalty per commutation —
the quasi-static bound every switching policy is measured against (issue 16).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import polars as pl

from dhp import _dhp
from dhp._dhp import Circuit, ControlSettings, LoadSensing, Policy
from dhp._lib.checks import circuit_or_default, cycle_core, load_pressure_or_none, real
from dhp._lib.settings import control_settings, load_sensing_settings, reject_unknown
from dhp.control.switching import SwitchingCostTable
from dhp.cycles import Cycle
from dhp.pump import DigitalPump
from dhp.pump.points import points_frame

__all__ = ["Schedule", "schedule"]


@dataclass(frozen=True)
class Schedule:
    """An optimal plan and what it costs. Energies in J.

    ``plan`` has one row per control instant: ``t`` (its start, s) and ``dt`` (how long
    it holds), then the columns of :meth:`dhp.DigitalPump.best_many` with
    ``fallback=True`` (``status``, ``combination``, ``n_active``, ``speed``, ``flow``,
    ``eta_v``, ``eta_m``, ``eta_g``, ``torque``, ``power_in``, ``power_out``,
    ``extrapolated``): every row is what the pump runs. ``energy_in`` is the shaft
    energy ∫P_in dt and ``energy_electrical`` what the drive draws, ∫P_electrical dt
    (the shaft energy without a drive), each as :func:`dhp.score` measures it following
    the plan; ``commutations`` the changes of combination between consecutive instants
    (into and out of standby included, as :func:`dhp.score` counts them); ``cost`` the
    objective minimised, ``energy_electrical`` + the switching costs +
    ``commutation_penalty · commutations``.
    """

    plan: pl.DataFrame
    energy_in: float
    energy_electrical: float
    commutations: int
    commutation_penalty: float
    cost: float

    def policy(self) -> Policy:
        """The plan as a controller policy (:meth:`dhp.Policy.follow`): run it in
        :func:`dhp.simulate` to see what the optimum does under full dynamics, or in
        :func:`dhp.score` (which then repeats the plan's decisions)."""
        return Policy.follow(
            self.plan["t"].to_list(), [int(m) for m in self.plan["combination"].to_list()]
        )


def schedule(
    pump: DigitalPump,
    cycle: Cycle,
    load_pressure: float | None = None,
    *,
    load_sensing: LoadSensing | None = None,
    control: ControlSettings | None = None,
    circuit: Circuit | None = None,
    commutation_penalty: float = 0.0,
    switching_costs: SwitchingCostTable | None = None,
    **deprecated: Any,
) -> Schedule:
    """The optimal schedule of `pump` over `cycle`, quasi-statically.

    At every control instant ``start + k·period`` (those of :func:`dhp.score`, the
    period of `control`, a :class:`dhp.ControlSettings`: the plan replaces its policy
    and margin; the keyword ``control_period`` still works for this release, with a
    :class:`DeprecationWarning`) each
    combination that serves the demand is a candidate at its best point (the speed at
    which it delivers the demand, and that point's shaft power); a demand no combination
    serves has the controller's fallback as its one candidate, zero demand the standby
    point. A dynamic programme over instants × combinations picks the sequence with the
    least ``∫P_in dt + Σ (switching energy + commutation_penalty)`` (J) over the
    commutations. The switching energy is zero unless `switching_costs` gives it: a
    :class:`dhp.control.SwitchingCostTable` (:func:`dhp.control.switching_costs`,
    measured in the plant per ordered pair, so a downsizing switch and an upsizing one
    cost what each costs), bilinear over its pressure × flow grid and held at its
    edges, a node not measured costing the pair's mean and a pair not measured the mean
    of all (see dhp-core ``MeasuredCosts``). With neither: with no penalty the
    pointwise best (:meth:`dhp.DigitalPump.best_many`), with a larger penalty never more
    commutations — sweep it for the energy–commutations front. The load is
    :func:`dhp.score`'s (the load-sensing load of `load_sensing` on the cycle's
    pressures, or the relief valve of `circuit` cracking at `load_pressure`, Pa, for a
    flow-only cycle), every candidate at
    the pressure it settles to for the demand, so the plan's energies compare with the
    scorer's. The work runs in the
    compiled core with the GIL released: one hour at 100 Hz in well under a second for
    three units.

    >>> import dhp
    >>> pump = dhp.DigitalPump([dhp.FixedUnit.ideal(d) for d in (1e-6, 2e-6)])
    >>> cycle = dhp.cycles.Cycle([0.0, 0.05, 0.1], [1e-4, 2e-4, 2e-4])
    >>> plan = dhp.schedule(pump, cycle, 1e7)
    >>> plan.plan["combination"].to_list(), plan.commutations
    ([1, 1, 1, 1, 1, 2, 2, 2, 2, 2], 1)
    """
    control = control_settings(control, deprecated, "dhp.schedule")
    sensing = load_sensing_settings(load_sensing, deprecated, "dhp.schedule", names=())
    reject_unknown(deprecated, "schedule")
    if not isinstance(pump, DigitalPump):
        raise _dhp.InputError(f"pump: expected a dhp.DigitalPump, got {type(pump).__name__}")
    costs = None
    if switching_costs is not None:
        if not isinstance(switching_costs, SwitchingCostTable):
            raise _dhp.InputError(
                "switching_costs: a dhp.switching.SwitchingCostTable, got "
                f"{type(switching_costs).__name__}"
            )
        costs = switching_costs.grid()
    raw = _dhp.schedule(
        pump._core,
        cycle_core(cycle),
        load_pressure_or_none(load_pressure),
        control,
        real(commutation_penalty, "commutation_penalty"),
        costs,
        circuit_or_default(circuit),
        sensing,
    )
    totals = {
        k: raw.pop(k)
        for k in ("energy_in", "energy_electrical", "switching_energy", "commutations", "cost")
    }
    t, dt = pl.Series("t", raw.pop("time")), pl.Series("dt", raw.pop("dt"))
    plan = (
        points_frame(raw, variable=False, commanded=True).insert_column(0, t).insert_column(1, dt)
    )
    return Schedule(
        plan=plan,
        energy_in=float(totals["energy_in"]),
        energy_electrical=float(totals["energy_electrical"]),
        commutations=int(totals["commutations"]),
        commutation_penalty=float(commutation_penalty),
        cost=float(totals["cost"]),
    )
