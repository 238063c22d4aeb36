"""Switching policies (issue 16): one controller, several ways to weigh a commutation,
the same in the scorer and the plant; the optimum's plan followed under full dynamics."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dhp
from dhp import Policy, cycles


@pytest.fixture(scope="module")
def machine() -> cycles.Cycle:
    return cycles.random(100.0, seed=1)


@pytest.fixture(scope="module")
def ranking(paper_dhp, machine) -> dict[str, tuple[dhp.Summary, dhp.Summary]]:
    """Each policy's (quasi-static, plant) summary on a 100 s fast cycle, load sensing."""
    plan = dhp.schedule(paper_dhp, machine, commutation_penalty=50.0)
    policies = {
        "greedy": None,
        "min_dwell": Policy.min_dwell(0.5),
        "cost_aware": Policy.cost_aware(0.5, 50.0),
        "optimal": plan.policy(),
    }
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        for name, policy in policies.items():
            quasi = dhp.score(paper_dhp, machine, control=dhp.ControlSettings(policy=policy))
            plant = dhp.simulate(
                paper_dhp, machine, control=dhp.ControlSettings(policy=policy)
            ).summary
            out[name] = (quasi, plant)
    return out


def test_the_policies_rank_in_the_plant(ranking):
    greedy, dwell, aware, optimal = (ranking[k][1] for k in ranking)
    for s in (greedy, dwell, aware, optimal):
        assert abs(s.energy_balance_error) < 1e-4
    # Weighing a commutation at what it costs in the plant (about 50 J here: greedy
    # without its margin commutes 26 % more and draws 1.9 % more) saves shaft energy
    # against the greedy margin, and commutes less.
    assert aware.energy_in < greedy.energy_in
    assert aware.commutations < greedy.commutations
    assert dwell.energy_in < greedy.energy_in and dwell.commutations < greedy.commutations
    # The optimum commutes least of all; it is optimal for the quasi-static model, not
    # for the plant's (its energy there is within 0.5 % of greedy's).
    assert optimal.commutations < min(s.commutations for s in (greedy, dwell, aware))
    assert optimal.energy_in == pytest.approx(greedy.energy_in, rel=5e-3)


def test_a_followed_plan_repeats_its_decisions(ranking, paper_dhp, machine):
    quasi = ranking["optimal"][0]
    plan = dhp.schedule(paper_dhp, machine, commutation_penalty=50.0)
    # The scorer following the plan runs its combinations: the same commutations and
    # energy, but for the unserved instants, where the scorer lets the fallback's
    # oversupply raise the load's pressure.
    assert quasi.commutations == plan.commutations
    assert quasi.energy_in == pytest.approx(plan.energy_in, rel=5e-3)


def test_policies_are_named_objects(paper_dhp):
    assert Policy.greedy().kind == "greedy"
    assert Policy.min_dwell(0.2).kind == "min_dwell"
    assert Policy.cost_aware(1.0, 5.0).kind == "cost_aware"
    assert "follow" in repr(Policy.follow([0.0, 1.0], [1, 3]))
    options = dhp.SimulationOptions(control=dhp.ControlSettings(policy=Policy.min_dwell(0.2)))
    assert options.control.policy.kind == "min_dwell"
    flow = cycles.Cycle(np.array([0.0, 1.0]), np.array([1e-4, 1e-4]))
    with pytest.raises(dhp.InputError, match=r"policy: expected a dhp\.Policy"):
        greedy = dhp.ControlSettings(policy="greedy")  # type: ignore[arg-type]
        dhp.score(paper_dhp, flow, 10e6, control=greedy)
    with pytest.raises(dhp.InputError, match=r"^dwell:"):
        Policy.min_dwell(-1.0)
    with pytest.raises(dhp.InputError, match=r"^horizon:"):
        Policy.cost_aware(0.0, 1.0)
    with pytest.raises(dhp.InputError, match=r"^switch_energy:"):
        Policy.cost_aware(1.0, float("nan"))
    with pytest.raises(dhp.InputError, match=r"^plan.masks\[0\]"):
        dhp.score(
            paper_dhp,
            flow,
            10e6,
            control=dhp.ControlSettings(policy=Policy.follow([0.0], [0b1000])),
        )
    with pytest.raises(dhp.InputError, match=r"^plan.times\[1\]"):
        dhp.simulate(
            paper_dhp,
            flow,
            10e6,
            control=dhp.ControlSettings(policy=Policy.follow([0.0, 0.0], [1, 2])),
        )


def test_a_speed_that_follows_the_valves_cuts_what_switching_costs(paper_dhp, machine):
    # The paper's controller steps the speed at the decision while the on/off valves
    # take 30 ms to connect a unit and 67 ms to vent one: a flow dip or peak at every
    # commutation. Holding the speed the connected units need until each valve has moved
    # serves the demand better (less shortfall, smaller flow error) with less energy.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        paper = dhp.ControlSettings.paper()
        stepped = dhp.simulate(paper_dhp, machine, control=paper).summary
        followed = dhp.simulate(
            paper_dhp, machine, control=paper.replace(commutation="follows_valves")
        ).summary
    assert abs(followed.energy_balance_error) < 1e-4
    assert followed.energy_in < 0.99 * stepped.energy_in  # 2.5 % here
    assert followed.shortfall < stepped.shortfall
    assert followed.flow_error_rms < stepped.flow_error_rms
    follows = dhp.ControlSettings(commutation="follows_valves")
    assert dhp.SimulationOptions(control=follows).control.commutation == "follows_valves"
