"""Nothing hangs (issue 14): demands far above a pump's capacity run as fast as
modest ones, and what used to hang (a cycle in L/min given as m³/s, loose tolerances)
is refused before the run. The cases that used to hang run in a subprocess under a
timeout, so a regression fails the test instead of stalling the suite.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import dhp
from dhp import cycles
from dhp import units as u
from tests.conftest import constant


def _run(code: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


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
                paper_dhp, constant(u.lpm(5)), 10e6, integrator=dhp.IntegratorSettings(rtol=rtol)
            )
