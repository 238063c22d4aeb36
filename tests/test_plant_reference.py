"""dhp's plant against an independent scipy Radau reference of the same equations.

The reference (``tests/reference/plant.py``) ports the Rust circuits, controller, dead
times and end stops line by line and integrates them with solve_ivp(Radau) at rtol 1e-9.
The windows hold a commutation: the paper cycle's 2 → 5 L/min step at 6 s switches
units, so both valves' dead times (0.03 s on, 0.067 s off) expire inside.
"""

from __future__ import annotations

import numpy as np
import pytest

import dhp
from dhp import cycles
from tests.reference import plant as reference

#: The reference port runs the paper's controller (the speed stepped at the decision).
PAPER = dhp.ControlSettings.paper()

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


@pytest.fixture(scope="module")
def dhp_reference(paper_dhp) -> reference.ReferenceResult:
    return reference.simulate(paper_dhp, _window(), 20e6, time_limit=120, **TIGHT)


@pytest.mark.slow
def test_dhp_matches_the_reference_through_a_commutation(paper_dhp, dhp_reference):
    cycle, load, ref = _window(), 20e6, dhp_reference
    result = dhp.simulate(paper_dhp, cycle, load, control=PAPER)
    # The window really switches units, and both controllers made the same decisions.
    assert result.summary.commutations >= 1
    assert ref.commutations == result.summary.commutations
    np.testing.assert_array_equal(result.frame["active"].to_numpy(), ref.active)
    assert len(set(ref.active.tolist())) >= 2
    assert _compare(result, ref) < TOLERANCE
    assert result.summary.energy_in == pytest.approx(ref.energies["shaft"], rel=1e-3)


@pytest.mark.slow
def test_dhp_converges_to_the_reference_at_its_tolerances(paper_dhp, dhp_reference):
    # Same equations, two integrators: at the reference's own tolerances dhp's trace
    # must close on it, far below the default run's 2e-5 (measured: 8.7e-8 RMS, 4 Pa
    # at most, shaft energy 1.6e-8 apart). A wrong term anywhere would stall this at
    # its own size.
    ref = dhp_reference
    result = dhp.simulate(
        paper_dhp,
        _window(),
        20e6,
        control=PAPER,
        integrator=dhp.IntegratorSettings(rtol=1e-9, atol_scale=1e-3),
    )
    assert _compare(result, ref) < 1e-6
    diff = result.frame["pressure"].to_numpy() - ref.pressure
    assert np.abs(diff).max() < 50.0  # Pa, at about 20 MPa
    assert result.summary.energy_in == pytest.approx(ref.energies["shaft"], rel=1e-6)


def test_atol_scale_must_be_positive(paper_dhp):
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(dhp.InputError, match="atol_scale"):
            dhp.simulate(
                paper_dhp, _window(), 20e6, integrator=dhp.IntegratorSettings(atol_scale=bad)
            )


@pytest.mark.slow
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
