"""dhp's plant against an independent scipy Radau reference of the same equations.

The reference (``benches/plant_reference.py``) ports the Rust circuits, controller, dead
times and end stops line by line and integrates them with solve_ivp(Radau) at rtol 1e-9.
The windows hold a commutation: the paper cycle's 2 → 5 L/min step at 6 s switches
units, so both valves' dead times (0.03 s on, 0.067 s off) expire inside.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import dhp
from dhp import cycles

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benches"))

import plant_reference as reference

TIGHT = {"rtol": 1e-9, "atol_scale": 1e-3}
WINDOW = (5.5, 7.5)
TOLERANCE = 5e-3  # RMS of the pressure difference / mean reference pressure


def _window() -> cycles.Cycle:
    return reference.window(cycles.paper(), *WINDOW)


def _compare(result: dhp.SimulationResult, ref: reference.ReferenceResult) -> float:
    t = result.frame["t"].to_numpy()
    assert t.shape == ref.t.shape
    np.testing.assert_allclose(t, ref.t, rtol=0, atol=1e-9)
    diff = result.frame["pressure"].to_numpy() - ref.pressure
    return float(np.sqrt(np.mean(diff**2)) / np.mean(ref.pressure))


def test_window_cycle_is_the_paper_cycle_restricted():
    cycle, full = _window(), cycles.paper()
    t = np.linspace(*WINDOW, 401)
    np.testing.assert_array_equal(cycle.demand(t), full.demand(t))
    assert cycle.times[0] == WINDOW[0] and cycle.times[-1] == WINDOW[1]


def test_dhp_matches_the_reference_through_a_commutation(paper_dhp):
    cycle, load = _window(), 20e6
    result = dhp.simulate(paper_dhp, cycle, load)
    ref = reference.simulate(paper_dhp, cycle, load, time_limit=120, **TIGHT)
    # The window really switches units, and both controllers made the same decisions.
    assert result.summary.commutations >= 1
    assert ref.commutations == result.summary.commutations
    np.testing.assert_array_equal(result.frame["active"].to_numpy(), ref.active)
    assert len(set(ref.active.tolist())) >= 2
    assert _compare(result, ref) < TOLERANCE
    assert result.summary.energy_in == pytest.approx(ref.energies["shaft"], rel=1e-3)


@pytest.mark.parametrize("load", [10e6, 20e6])
def test_vdp_matches_the_reference_through_a_step(paper_vdp, load):
    cycle = _window()
    result = dhp.simulate(paper_vdp, cycle, load)
    ref = reference.simulate(paper_vdp, cycle, load, time_limit=60, **TIGHT)
    # The swash plate moves with the step.
    eps = ref.displacement_fraction
    assert eps.max() - eps.min() > 0.05
    assert _compare(result, ref) < TOLERANCE
    assert result.summary.energy_in == pytest.approx(ref.energies["shaft"], rel=1e-3)
