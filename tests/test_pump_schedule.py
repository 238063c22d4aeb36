"""``DigitalPump.schedule``: the controller with its memory along a sequence of demands,
best_many's sequence-aware sibling."""

from __future__ import annotations

import numpy as np
import pytest

import dhp
from dhp import units as u


def _hover(n: int = 300) -> tuple[np.ndarray, float]:
    rng = np.random.default_rng(8)
    return u.lpm(rng.uniform(3.3, 4.3, n)), 8e6


def test_without_memory_it_is_best_many(paper_dhp):
    q, p = _hover()
    seq = paper_dhp.schedule(q, p, control=dhp.ControlSettings(switch_margin=0.0))
    alone = paper_dhp.best_many(q, p, fallback=True)
    assert seq.equals(alone)


def test_the_margin_and_the_policies_hold_a_combination(paper_dhp):
    q, p = _hover()

    def switches(frame) -> int:
        c = frame["combination"].to_numpy()
        return int((c[1:] != c[:-1]).sum())

    free = switches(paper_dhp.schedule(q, p, control=dhp.ControlSettings(switch_margin=0.0)))
    margin = switches(paper_dhp.schedule(q, p))
    dwell = switches(
        paper_dhp.schedule(q, p, control=dhp.ControlSettings(policy=dhp.Policy.min_dwell(0.5)))
    )
    assert free > 30 and margin <= free and dwell < free / 5
    # A plan is followed where its combination serves the demand.
    plan = dhp.schedule(paper_dhp, dhp.cycles.Cycle(np.arange(301) * 0.01, np.r_[q, q[-1]]), p)
    followed = paper_dhp.schedule(q, p, control=dhp.ControlSettings(policy=plan.policy()))
    assert switches(followed) <= plan.commutations


def test_bad_arguments_are_named(paper_dhp):
    q, p = _hover(10)
    with pytest.raises(dhp.InputError, match=r"^control_period"):
        paper_dhp.schedule(q, p, control=dhp.ControlSettings(control_period=0.0))
    with pytest.raises(dhp.InputError, match=r"^q\[3\]"):
        paper_dhp.schedule(np.r_[q[:3], -1.0, q[4:]], p)
