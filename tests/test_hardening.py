"""Hardening: bad input, panics, concurrency, determinism (issue 7, first part)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dhp
from dhp import cycles
from dhp import units as u


def test_a_rust_panic_arrives_as_a_dhp_error():
    with pytest.raises(dhp.DhpError, match="internal error in dhp"):
        dhp._dhp._internal_error_for_tests()


finite = st.floats(min_value=0.0, max_value=1e-2, allow_nan=False, allow_infinity=False)
pressure = st.floats(min_value=0.0, max_value=5e7, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(q=finite, p=pressure)
def test_best_never_gives_nan_or_out_of_range(paper_dhp, q, p):
    point = paper_dhp.best(q, p)
    values = [point.speed, point.eta_v, point.eta_m, point.eta_g, point.torque, point.power_in]
    assert all(np.isfinite(values))
    assert 0.0 <= point.eta_g <= point.eta_v <= 1.0 and point.eta_m <= 1.0
    if point.status == "feasible":
        lo, hi = paper_dhp.speed_range
        assert lo <= point.speed <= hi


@settings(max_examples=200, deadline=None)
@given(omega=st.floats(0.0, 1e4), dp=st.floats(0.0, 1e9))
def test_unit_efficiencies_stay_in_bounds(gear_units, omega, dp):
    ev, em, eg = gear_units[2].efficiency(omega, dp)
    assert 0.0 <= ev <= 1.0 and 0.0 <= em <= 1.0 and eg == pytest.approx(ev * em)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, -1.0])
def test_every_entry_point_names_a_bad_number(paper_dhp, paper_vdp, gear_units, bad):
    with pytest.raises(dhp.InputError, match="q"):
        paper_dhp.best(bad, 1e7)
    with pytest.raises(dhp.InputError, match=r"p\[1\]"):
        paper_dhp.best_many([1e-4, 1e-4], [1e7, bad])
    with pytest.raises(dhp.InputError):
        paper_vdp.best(1e-4, bad)
    with pytest.raises(dhp.InputError, match=r"omega\[0\]"):
        gear_units[0].flow([bad], [1e7])
    with pytest.raises(dhp.InputError):
        cycles.Cycle(np.array([0.0, 1.0]), np.array([1e-4, bad]))


def test_empty_mismatched_and_odd_arrays(paper_dhp):
    assert paper_dhp.best_many(np.array([]), np.array([])).height == 0
    with pytest.raises(dhp.InputError, match="broadcast"):
        paper_dhp.best_many(np.zeros(3), np.zeros(4))
    ints = paper_dhp.best_many(np.array([0, 0], dtype=np.int64), 10_000_000)
    assert ints.height == 2
    f32 = paper_dhp.best_many(np.full(3, 1e-4, dtype=np.float32), np.full(3, 1e7))
    assert (f32["status"] == "feasible").all()
    strided = np.full(10, 1e-4)[::3]
    assert paper_dhp.best_many(strided, 1e7).height == 4


def test_threads_give_the_results_of_serial_calls(paper_dhp, paper_vdp):
    rng = np.random.default_rng(2)
    q = u.lpm(rng.uniform(0, 30, 200_000))
    p = u.mpa(rng.uniform(1, 25, 200_000))
    serial = paper_dhp.best_many(q, p)
    with ThreadPoolExecutor(max_workers=4) as pool:
        frames = list(pool.map(lambda _: paper_dhp.best_many(q, p), range(4)))
    assert all(f.equals(serial) for f in frames)
    window = cycles.Cycle(np.array([0.0, 0.5, 1.0]), u.lpm(np.array([4.0, 12.0, 12.0])))
    one = dhp.simulate(paper_dhp, window, u.mpa(10)).frame
    one_vdp = dhp.simulate(paper_vdp, window, u.mpa(10)).frame
    with ThreadPoolExecutor(max_workers=4) as pool:
        runs = list(
            pool.map(
                lambda pump: dhp.simulate(pump, window, u.mpa(10)).frame,
                [paper_dhp, paper_vdp, paper_dhp, paper_vdp],
            )
        )
    # Each threaded run is its serial run, value for value (the VDP's too: its swash
    # plate moves in this window, so a run sharing state with another would show).
    assert runs[0].equals(one) and runs[2].equals(one)
    assert runs[1].equals(one_vdp) and runs[3].equals(one_vdp)
    eps = one_vdp["displacement_fraction"].to_numpy()
    assert eps.max() - eps.min() > 0.05
