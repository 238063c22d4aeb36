"""dhp under concurrency: threads give the results of serial calls (the GIL is
released in batches and runs), and batches work in child processes after the parent's
thread pool has run, for fork, forkserver and spawn.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import dhp
from dhp import cycles
from dhp import units as u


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
