"""The optimal schedule over a known cycle (issue 16): :func:`dhp.schedule`."""

from __future__ import annotations

import itertools

import numpy as np
import polars as pl
import pytest

import dhp


@pytest.fixture(scope="module")
def cycle() -> dhp.cycles.Cycle:
    return dhp.cycles.random(20.0, 3)


def test_with_no_penalty_the_plan_is_best_many(paper_dhp, cycle):
    out = dhp.schedule(paper_dhp, cycle)
    plan = out.plan
    assert plan.columns[:4] == ["t", "dt", "status", "combination"]
    assert plan.height == 2000
    assert plan["t"][100] == pytest.approx(1.0)
    assert plan["dt"].sum() == pytest.approx(20.0)
    t = cycle.instants(0.01)
    np.testing.assert_array_equal(plan["t"], t)
    q, p = cycle.demand(t), cycle.pressure(t)
    best = paper_dhp.best_many(q, p, fallback=True)
    assert (plan["status"] == best["status"]).all()
    # Where a combination serves the demand exactly the pressure is the cycle's: the
    # plan is best_many's there. Elsewhere the fallback's oversupply (or the saturated
    # pump's shortfall) moves the load's pressure, and the plan is priced where the
    # scorer settles (test_the_plan_costs_what_the_scorer_measures_following_it).
    served = best["status"].is_in(["feasible", "standby"]).to_numpy()
    assert served.mean() > 0.9
    assert (plan["combination"].to_numpy()[served] == best["combination"].to_numpy()[served]).all()
    for column in ("power_in", "speed"):
        np.testing.assert_allclose(
            plan[column].to_numpy()[served], best[column].to_numpy()[served], rtol=1e-12
        )
    energy = float((plan["power_in"] * plan["dt"]).sum())
    assert out.energy_in == pytest.approx(energy, rel=1e-12)
    assert out.cost == out.energy_in and out.commutation_penalty == 0.0
    changes = int((plan["combination"].diff().drop_nulls() != 0).sum())
    assert out.commutations == changes


def test_a_penalty_sweep_traces_a_monotone_front(paper_dhp, cycle):
    free = dhp.schedule(paper_dhp, cycle)
    fronts = [
        dhp.schedule(paper_dhp, cycle, commutation_penalty=lam)
        for lam in (0.0, 0.5, 2.0, 10.0, 50.0, 1e3)
    ]
    commutations = [f.commutations for f in fronts]
    energies = [f.energy_in for f in fronts]
    assert commutations == sorted(commutations, reverse=True), commutations
    assert all(b >= a * (1 - 1e-12) for a, b in itertools.pairwise(energies))
    assert commutations[-1] < commutations[0] / 2
    # No plan draws less than the pointwise best.
    assert all(f.energy_in >= free.energy_in * (1 - 1e-12) for f in fronts)
    # The objective counts the penalty: never above staying with the free plan.
    for f in fronts:
        free_cost = free.energy_in + f.commutation_penalty * free.commutations
        assert f.cost <= free_cost * (1 + 1e-12)
        assert f.cost == pytest.approx(f.energy_in + f.commutation_penalty * f.commutations)


def test_a_flow_only_cycle_runs_against_the_scorers_load(paper_dhp):
    cycle = dhp.cycles.Cycle([0.0, 0.05, 0.1], [1e-4, 0.0, 0.0])
    out = dhp.schedule(paper_dhp, cycle, 1e7, control=dhp.ControlSettings(control_period=0.01))
    assert isinstance(out, dhp.Schedule)
    assert out.plan["status"].to_list() == ["feasible"] * 5 + ["standby"] * 5
    # The relief valve settles a little above its cracking pressure for the flow; with
    # no penalty the plan is the greedy scorer's without hysteresis, energy for energy.
    greedy = dhp.score(paper_dhp, cycle, 1e7, control=dhp.ControlSettings(switch_margin=0.0))
    assert out.energy_in == pytest.approx(greedy.energy_in, rel=1e-12)
    assert out.commutations == greedy.commutations == 1
    assert out.plan.schema["status"] == pl.Enum(dhp.pump.STATUS.categories)


def test_bad_inputs_are_named(paper_dhp, paper_vdp, cycle):
    flows = dhp.cycles.Cycle([0.0, 1.0], [1e-4, 1e-4])
    with pytest.raises(dhp.InputError, match="commutation_penalty: must be >= 0"):
        dhp.schedule(paper_dhp, cycle, commutation_penalty=-1.0)
    with pytest.raises(dhp.InputError, match="commutation_penalty: must be finite"):
        dhp.schedule(paper_dhp, cycle, commutation_penalty=float("nan"))
    with pytest.raises(dhp.InputError, match="commutation_penalty: expected a real"):
        dhp.schedule(paper_dhp, cycle, commutation_penalty="5")  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match="control_period"):
        dhp.schedule(paper_dhp, cycle, control=dhp.ControlSettings(control_period=0.0))
    with pytest.raises(dhp.InputError, match="load_pressure: a flow-only cycle"):
        dhp.schedule(paper_dhp, flows)
    with pytest.raises(dhp.InputError, match="load_pressure: the cycle gives"):
        dhp.schedule(paper_dhp, cycle, 1e7)
    with pytest.raises(dhp.InputError, match="load_pressure: one pressure"):
        dhp.schedule(paper_dhp, flows, [1e7, 2e7])  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match=r"pump: expected a dhp\.DigitalPump"):
        dhp.schedule(paper_vdp, flows, 1e7)  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match="cycle: expected"):
        dhp.schedule(paper_dhp, [0.0, 1.0], 1e7)  # type: ignore[arg-type]


@pytest.mark.parametrize("drive", [None, "pm-servo-7-inverter"])
@pytest.mark.parametrize("seed", [1, 5])
def test_the_plan_costs_what_the_scorer_measures_following_it(drive, seed):
    # cycles.random has below-minimum and above-maximum instants: there the delivered
    # flow differs from the demand and the load-sensing pressure with it. The plan once
    # priced them at the demanded flow's pressure, 0.5-0.6 % below the scorer here.
    import warnings

    from dhp import catalog, drives

    units = [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    pump = dhp.DigitalPump(units, drive=None if drive is None else drives.load(drive))
    cycle = dhp.cycles.random(30, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        plan = dhp.schedule(pump, cycle)
        s = dhp.score(pump, cycle, control=dhp.ControlSettings(policy=plan.policy()))
    assert s.time_by_status["below_minimum"] > 0
    assert plan.energy_in == pytest.approx(s.energy_in, rel=1e-9)
    assert plan.energy_electrical == pytest.approx(s.energy_electrical, rel=1e-9)
    assert plan.commutations == s.commutations
    if drive is not None:
        # Two energies, each named: the drive's losses between them.
        assert plan.energy_electrical > 1.05 * plan.energy_in
