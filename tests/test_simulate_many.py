"""Many plant runs on all cores (issue 29): `dhp.simulate_many` gives each run what
`dhp.simulate` gives it alone, bit for bit, in order, and keeps what succeeded when a
run fails."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dhp
from dhp import cycles, drives

LPM = 1.0 / 60_000.0


@pytest.fixture(scope="module")
def runs(gear_units) -> list[tuple[object, ...]]:
    vfd = drives.load("im-ie3-7.5-vfd")
    pumps = [dhp.DigitalPump(gear_units), dhp.DigitalPump(gear_units, drive=vfd)]
    fast = [cycles.random(3.0, seed=s) for s in (1, 2)]
    return [(p, c) for p in pumps for c in fast]


def test_together_each_run_is_the_run_alone_bit_for_bit(runs) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        alone = [dhp.simulate(p, c) for p, c in runs]
        together = dhp.simulate_many(runs)
    assert len(together) == len(runs)
    for a, b, (pump, cycle) in zip(alone, together, runs, strict=True):
        assert b.pump is pump and b.cycle is cycle
        assert a.summary == b.summary
        assert a.frame.equals(b.frame)


def test_each_run_may_name_its_own_relief_pressure(paper_dhp) -> None:
    cycle = cycles.Cycle(np.array([0.0, 1.0, 2.0]), np.array([5.0, 15.0, 15.0]) * LPM)
    results = dhp.simulate_many([(paper_dhp, cycle), (paper_dhp, cycle, 20e6)], 10e6)
    assert results[0].load_pressure == 10e6 and results[1].load_pressure == 20e6
    assert results[1].summary.energy_in > 1.5 * results[0].summary.energy_in
    alone = dhp.simulate(paper_dhp, cycle, 20e6)
    assert alone.summary == results[1].summary


def test_a_failed_run_keeps_the_others(paper_dhp) -> None:
    good = cycles.Cycle(np.array([0.0, 1.0]), np.array([5.0, 5.0]) * LPM)
    # A flow-only cycle needs a relief pressure: the second run has none.
    with pytest.raises(dhp.plant.PlantRunsError) as caught:
        dhp.simulate_many([(paper_dhp, good, 10e6), (paper_dhp, good)])
    err = caught.value
    assert list(err.errors) == [1] and "runs[1]" in str(err) and "load_pressure" in str(err)
    assert err.results[0] is not None and err.results[1] is None
    assert err.results[0].summary == dhp.simulate(paper_dhp, good, 10e6).summary
    assert isinstance(err, dhp.DhpError)


def test_bad_runs_are_named(paper_dhp) -> None:
    with pytest.raises(dhp.InputError, match=r"runs\[0\]: expected \(pump, cycle\)"):
        dhp.simulate_many([paper_dhp])
    with pytest.raises(dhp.InputError, match="pump"):
        dhp.simulate_many([("not a pump", cycles.paper(), 10e6)])
