"""Hardening, second round (issue 14): nothing outside the data is silent, nothing hangs,
numbers are numbers, and batches work in forked children.

Each class is tried with more members than the issue's examples. Cases that used to
hang run in a subprocess under a timeout, so a regression fails the test instead of
stalling the suite.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import dhp
from dhp import catalog, cycles
from dhp import units as u


def _run(code: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _constant(q: float, seconds: float = 2.0) -> cycles.Cycle:
    return cycles.Cycle(np.array([0.0, seconds]), np.array([q, q]), name="constant")


# --- outside the data ----------------------------------------------------------------


def test_points_beyond_the_data_are_flagged_in_frames_and_points(paper_dhp, paper_vdp):
    q = u.lpm(10.0)
    frame = paper_dhp.best_many(np.full(4, q), np.array([5e6, 20e6, 30e6, 45e6]))
    assert frame["extrapolated"].to_list() == [False, False, True, True]
    assert not paper_dhp.best(q, 20e6).extrapolated
    assert paper_dhp.best(q, 30e6).extrapolated
    # The VDP's map stops at 28 MPa; it has no data below 5 % efficiency at small ε.
    assert not paper_vdp.best(q, 20e6).extrapolated
    assert paper_vdp.best(q, 40e6).extrapolated


@pytest.mark.parametrize("how", ["simulate", "score"])
def test_runs_that_rely_on_extrapolation_warn_and_the_filter_makes_it_an_error(paper_dhp, how):
    run = dhp.simulate if how == "simulate" else dhp.score
    cycle = _constant(u.lpm(10.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        inside = run(paper_dhp, cycle, 20e6)
    summary = inside.summary if how == "simulate" else inside
    assert summary.extrapolated_time == 0.0
    with pytest.warns(dhp.ExtrapolationWarning, match="beyond their data"):
        beyond = run(paper_dhp, cycle, 30e6)
    summary = beyond.summary if how == "simulate" else beyond
    assert summary.extrapolated_time == pytest.approx(2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", dhp.ExtrapolationWarning)
        with pytest.raises(dhp.ExtrapolationWarning):
            run(paper_dhp, cycle, 30e6)


@pytest.mark.parametrize("pressure", [60e6, 250e6, 1e9, 1e10])
def test_pressures_far_beyond_the_data_are_errors_naming_the_argument(
    paper_dhp, paper_vdp, pressure
):
    q = u.lpm(10.0)
    for pump in (paper_dhp, paper_vdp):
        with pytest.raises(dhp.InputError, match=r"^p: .*maps' data, which reach"):
            pump.best(q, pressure)
        with pytest.raises(dhp.InputError, match=r"^p\[1\]: "):
            pump.best_many(np.array([q, q]), np.array([10e6, pressure]))
        for run in (dhp.simulate, dhp.score):
            with pytest.raises(dhp.InputError, match=r"^load_pressure: "):
                run(pump, _constant(q), pressure)
    with pytest.raises(dhp.InputError, match=r"^p: "):
        paper_dhp.evaluate((0,), u.rpm(1000), pressure)


def test_speeds_given_in_rpm_and_standby_outside_the_range_are_refused(gear_units):
    with pytest.raises(dhp.InputError, match=r"^speed_min: .*rpm"):
        dhp.DigitalPump(gear_units, speed_range=(500.0, 1700.0), standby_speed=1000.0)
    with pytest.raises(dhp.InputError, match=r"^speed_max: "):
        dhp.DigitalPump(gear_units, speed_range=(u.rpm(500), u.rpm(9000)))
    with pytest.raises(dhp.InputError, match=r"^standby_speed: "):
        dhp.DigitalPump(gear_units, standby_speed=u.rpm(2500))
    with pytest.raises(dhp.InputError, match=r"^speeds\[1\]: "):
        dhp.DigitalPump(gear_units, speeds=[u.rpm(900), 1500.0])
    with pytest.raises(dhp.InputError, match=r"^speed: "):
        dhp.VariableDisplacementPump(catalog.load("a10vo-28"), speed=1050.0)
    # Just past the data (within twice it) is allowed, and flagged.
    fast = dhp.DigitalPump(gear_units, speed_range=(u.rpm(500), u.rpm(2400)))
    top = fast.best(0.99 * fast.flow_range(10e6)[1], 10e6)
    assert top.extrapolated and top.speed > u.rpm(2000)


# --- numbers are numbers ---------------------------------------------------------------


BAD_NUMBERS = ["10", True, np.True_, 1 + 2j, None, [1.0]]


@pytest.mark.parametrize("bad", BAD_NUMBERS, ids=repr)
def test_non_numbers_are_refused_with_the_argument_name(paper_dhp, paper_vdp, bad):
    q, p = u.lpm(6.0), 10e6
    cycle = _constant(q)
    calls = {
        "q": lambda: paper_dhp.best(bad, p),
        "p": lambda: paper_vdp.best(q, bad),
        "omega": lambda: paper_dhp.evaluate((0,), bad, p),
        "load_pressure": lambda: dhp.simulate(paper_dhp, cycle, bad),
        "rtol": lambda: dhp.simulate(
            paper_dhp, cycle, p, integrator=dhp.IntegratorSettings(rtol=bad)
        ),
        "switch_margin": lambda: dhp.score(
            paper_dhp, cycle, p, control=dhp.ControlSettings(switch_margin=bad)
        ),
        "standby_speed": lambda: dhp.DigitalPump(paper_dhp.units, standby_speed=bad),
        "tau": lambda: dhp.VariableDisplacementPump(paper_vdp.unit, tau=bad),
    }
    for name, call in calls.items():
        if bad is None and name in ("rtol", "switch_margin"):
            # A setting of a dhp.IntegratorSettings or dhp.ControlSettings given as None
            # is the core's default, not a bad number: the run is good. (None was refused
            # only through the old flat keywords rtol= and switch_margin=.)
            continue
        # No load pressure means the cycle's own (load sensing), and a list is a pressure
        # over time: both are refused for a flow-only cycle with what to do instead.
        sensing = name == "load_pressure" and (bad is None or isinstance(bad, list))
        what = "" if sensing else "expected a real number"
        with pytest.raises(dhp.InputError, match=rf"^{name}(\[\d+\])?: {what}"):
            call()


@pytest.mark.parametrize(
    "bad", [np.array(["1", "2"]), np.array([True, False]), np.array([1j, 2j])], ids=str
)
def test_arrays_of_non_numbers_are_refused_with_the_argument_name(paper_dhp, bad):
    good = np.array([1e-4, 1e-4])
    with pytest.raises(dhp.InputError, match=r"^q: expected real numbers"):
        paper_dhp.best_many(bad, good)
    with pytest.raises(dhp.InputError, match=r"^p: expected real numbers"):
        paper_dhp.best_many(good, bad)
    with pytest.raises(dhp.InputError, match=r"^flows: expected real numbers"):
        cycles.Cycle(np.array([0.0, 1.0]), bad)
    with pytest.raises(dhp.InputError, match=r"^omega: expected real numbers"):
        paper_dhp.units[0].flow(bad, 1e7)


# --- nothing hangs ---------------------------------------------------------------------


HANG_CASES = {
    "demand six times the maximum": "dhp.simulate(pump, c(6 * qmax), 10e6)",
    "demand twenty times the maximum, VDP": "dhp.simulate(vdp, c(20 * qmax), 10e6)",
    "a step up to six times the maximum": (
        "dhp.simulate(pump, cycles.Cycle(np.array([0, 1, 2.]), "
        "np.array([1e-4, 6 * qmax, 6 * qmax])), 10e6)"
    ),
}


@pytest.mark.parametrize("case", HANG_CASES)
def test_saturated_pumps_run_as_fast_as_modest_ones(case):
    code = f"""
        import time, numpy as np, dhp
        from dhp import catalog, cycles
        pump = dhp.DigitalPump([catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")])
        vdp = dhp.VariableDisplacementPump(catalog.load("a10vo-28"))
        qmax = pump.flow_range(10e6)[1]
        def c(q):
            return cycles.Cycle(np.array([0.0, 2.0]), np.array([q, q]))
        start = time.perf_counter()
        r = {HANG_CASES[case]}
        assert r.summary.time_by_status["above_maximum"] > 0.9
        print(round(time.perf_counter() - start, 3), r.summary.steps)
    """
    done = _run(code, timeout=60)
    assert done.returncode == 0, done.stderr
    seconds, steps = done.stdout.split()
    assert float(seconds) < 5 and int(steps) < 20_000, done.stdout


def test_unit_mistakes_and_loose_tolerances_are_refused_not_run(paper_dhp):
    # A cycle in L/min given as m³/s (10 m³/s), and tolerances that used to hang.
    liters = cycles.Cycle(np.array([0.0, 1.0]), np.array([10.0, 10.0]))
    for run in (dhp.simulate, dhp.score):
        with pytest.raises(dhp.InputError, match=r"^cycle: .*L/min given as m³/s"):
            run(paper_dhp, liters, 10e6)
    for rtol in (0.5, 1.0, 2.0):
        with pytest.raises(dhp.InputError, match=r"^rtol: .*at most 0.1"):
            dhp.simulate(
                paper_dhp, _constant(u.lpm(5)), 10e6, integrator=dhp.IntegratorSettings(rtol=rtol)
            )


# --- processes -------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["fork", "forkserver", "spawn"])
def test_batches_work_in_child_processes_after_the_parent_ran_one(method):
    code = f"""
        import multiprocessing as mp, numpy as np, dhp
        from dhp import catalog

        def work(k):
            pump = dhp.DigitalPump([catalog.load("azpw-4"), catalog.load("azpw-8")])
            q, p = np.full(100_000, 1e-4), np.full(100_000, 1e7)
            return int(pump.best_many(q, p)["combination"].sum()) + k

        if __name__ == "__main__":
            pump = dhp.DigitalPump([catalog.load("azpw-4"), catalog.load("azpw-8")])
            pump.best_many(np.full(100_000, 1e-4), np.full(100_000, 1e7))  # pool now live
            with mp.get_context("{method}").Pool(2) as pool:
                out = pool.map_async(work, range(3)).get(timeout=90)
            expected = int(pump.best_many(np.full(100_000, 1e-4), np.full(100_000, 1e7))
                           ["combination"].sum())
            assert out == [expected, expected + 1, expected + 2], out
            print("ok")
    """
    script = f"/tmp/dhp-fork-{method}.py"
    with open(script, "w") as fh:
        fh.write(textwrap.dedent(code))
    done = subprocess.run([sys.executable, script], capture_output=True, text=True, timeout=150)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr
