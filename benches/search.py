"""Operating-point search: dhp's best_many against a vectorised numpy reference.

The reference is what a skilled numpy user would write for the same search on the same
maps: per-combination summed loss tables, uniform-grid bilinear interpolation by index
arithmetic, the pressure weights computed once per point, the speed solved by
fixed-point iteration ``ω ← (q + q_loss(ω, p)) / D_c`` (run until the delivered-flow error
is below 1e-9 relative), and the least shaft power kept. Both run in this process on the
same 1 million random demands; the script checks that they agree and prints decisions
per second and the ratio.

    python benches/search.py [--points 1000000] [--repeat 5] [--case {all,3,8}] [--core]
    python benches/search.py --rss [--points 1000000]

``--core`` also times the compiled call alone (``pump._core.best_many``: the columns as
numpy arrays, no DataFrame). ``--rss`` measures instead the memory a process keeps
around repeated batches (the extension's allocator): resident set size after dropped
results of 1, 2 and 3 × ``--points`` demands.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

import dhp
from dhp import catalog
from dhp import units as u

try:
    from _common import machine, median_time
except ImportError:  # run as a module
    from benches._common import machine, median_time

RNG_SEED = 20261213


def numpy_reference(units, q, p, speed_range, iterations):
    s = units[0].speed_nodes
    pn = units[0].pressure_nodes
    for unit in units:
        assert np.array_equal(unit.speed_nodes, s) and np.array_equal(unit.pressure_nodes, pn)
    ns, np_ = len(s), len(pn)
    s0, ds = s[0], s[1] - s[0]
    p0, dp = pn[0], pn[1] - pn[0]
    leak = [unit.leakage_table for unit in units]
    tloss = [unit.torque_loss_table for unit in units]
    drag = [t[:, :1] for t in tloss]  # vented units at 0 Pa: the first pressure column

    fp = np.clip((p - p0) / dp, 0.0, np_ - 1.0)
    j = np.minimum(fp.astype(np.intp), np_ - 2)
    wp = fp - j

    def bilinear(table, omega):
        fi = np.clip((omega - s0) / ds, 0.0, ns - 1.0)
        i = np.minimum(fi.astype(np.intp), ns - 2)
        wi = fi - i
        flat = table.ravel()
        k = i * np_ + j
        low = flat[k] * (1 - wp) + flat[k + 1] * wp
        high = flat[k + np_] * (1 - wp) + flat[k + np_ + 1] * wp
        return low * (1 - wi) + high * wi

    lo, hi = speed_range
    best_power = np.full(q.shape, np.inf)
    best_mask = np.zeros(q.shape, np.uint32)
    best_speed = np.zeros(q.shape)
    n = len(units)
    for r in range(1, n + 1):
        for combo in itertools.combinations(range(n), r):
            mask = sum(1 << i for i in combo)
            d = sum(units[i].displacement for i in combo)
            lc = sum(leak[i] for i in combo)
            tc = sum(tloss[i] for i in combo) + sum(
                np.broadcast_to(drag[i], (ns, np_)) for i in range(n) if i not in combo
            )
            omega = q / d
            for _ in range(iterations):
                omega = (q + bilinear(lc, omega)) / d
            ok = (omega >= lo) & (omega <= hi)
            power = (p * d + bilinear(tc, omega)) * omega
            # ties (equal power to rounding) go to the combination found first: fewer units
            better = ok & (power < best_power * (1 - 1e-12))
            best_power = np.where(better, power, best_power)
            best_mask = np.where(better, mask, best_mask)
            best_speed = np.where(better, omega, best_speed)
    return best_mask, best_speed, best_power


def iterations_needed(units, q, p, speed_range):
    """Fixed-point iterations until the delivered flow matches the demand to 1e-9."""
    pump = dhp.DigitalPump(units, speed_range)
    for it in range(1, 30):
        mask, speed_, _ = numpy_reference(units, q[:20000], p[:20000], speed_range, it)
        served = mask > 0
        delivered = np.zeros(served.sum())
        for i, unit in enumerate(units):
            on = (mask[served] >> i) & 1 == 1
            delivered += np.where(on, unit.flow(speed_[served], p[:20000][served]), 0.0)
        err = np.max(np.abs(delivered / q[:20000][served] - 1))
        if err < 1e-9:
            del pump
            return it, err
    raise RuntimeError("fixed point did not converge")


def demands(pump, points, seed=RNG_SEED):
    """`points` random demands: flow 0–1.05× the most the pump delivers, 1–25 MPa."""
    rng = np.random.default_rng(seed)
    q_max = pump.flow_range(u.mpa(25))[1]
    q = rng.uniform(0.0, 1.05 * q_max, points)
    p = u.mpa(rng.uniform(1.0, 25.0, points))
    return q, p, q_max


def run(units, label, points, repeat, core=False):
    pump = dhp.DigitalPump(units)
    q, p, q_max = demands(pump, points)
    speed_range = pump.speed_range
    iters, err = iterations_needed(units, q, p, speed_range)

    t_dhp, frame = median_time(lambda: pump.best_many(q, p), repeat=repeat)
    if core:
        t_core, _ = median_time(lambda: pump._core.best_many(q, p), repeat=repeat)
    t_np, (mask, _speed, power) = median_time(
        lambda: numpy_reference(units, q, p, speed_range, iters), repeat=max(1, repeat // 2)
    )

    dhp_mask = frame["combination"].to_numpy()
    feasible = (frame["status"] == "feasible").to_numpy()
    agree = np.mean(np.where(feasible, dhp_mask == mask, mask == 0))
    both = feasible & (dhp_mask == mask)
    rel = np.abs(frame["power_in"].to_numpy()[both] / power[both] - 1)
    print(f"{label}: {points:,} random demands (0–{u.to_lpm(1.05 * q_max):.1f} L/min, 1–25 MPa)")
    print(
        f"  numpy reference: {points / t_np / 1e6:8.2f} M decisions/s  "
        f"(median {t_np * 1e3:.0f} ms, {iters} fixed-point iterations, flow error {err:.1e})"
    )
    print(
        f"  dhp best_many  : {points / t_dhp / 1e6:8.2f} M decisions/s  "
        f"(median {t_dhp * 1e3:.1f} ms, DataFrame included)"
    )
    if core:
        print(
            f"  dhp core only  : {points / t_core / 1e6:8.2f} M decisions/s  "
            f"(median {t_core * 1e3:.1f} ms, numpy columns, no DataFrame)"
        )
    print(f"  ratio          : {t_np / t_dhp:8.1f}×")
    print(
        f"  agreement      : combination {100 * agree:.3f} %, "
        f"shaft power max rel. diff {rel.max():.1e}"
    )
    assert agree > 0.999, "dhp and the numpy reference disagree"
    assert rel.max() < 1e-6
    return points / t_dhp, t_np / t_dhp


def rss_mb() -> float:
    """Resident set size of this process (``VmRSS``), MB."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1e3
    raise RuntimeError("no VmRSS in /proc/self/status")


def memory(units, points):
    """RSS around repeated N = 3 batches whose results are dropped."""
    pump = dhp.DigitalPump(units)
    q, p, _ = demands(pump, points)
    print(f"RSS, N = 3, batches of {points:,} demands, each result dropped (VmRSS, MB):")
    print(f"  start (pump and inputs built)    : {rss_mb():7.0f}")
    pump.best_many(q, p)
    print(f"  after one batch                  : {rss_mb():7.0f}")
    for _ in range(20):
        pump.best_many(q, p)
    print(f"  after 20 more                    : {rss_mb():7.0f}")
    for k in (2, 3):
        qk, pk, _ = demands(pump, k * points, seed=RNG_SEED + k)
        pump.best_many(qk, pk)
        del qk, pk
        print(f"  after a batch of {k} × that        : {rss_mb():7.0f}")
    time.sleep(2.0)
    pump.best_many(q[:1000], p[:1000])
    print(f"  2 s idle, then a batch of 1 000  : {rss_mb():7.0f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument(
        "--case", choices=("all", "3", "8"), default="all", help="which pump (default: both)"
    )
    parser.add_argument(
        "--core", action="store_true", help="also time the compiled call alone (no DataFrame)"
    )
    parser.add_argument(
        "--rss", action="store_true", help="measure the memory kept around batches instead"
    )
    args = parser.parse_args()
    print(f"machine: {machine()}")
    paper = [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    if args.rss:
        memory(paper, args.points)
        return
    if args.case in ("all", "3"):
        run(paper, "N = 3 (paper units)", args.points, args.repeat, args.core)
    if args.case == "3":
        return
    # Eight units from the 4 cm³/rev catalog map on the same grid, scaled the way a pump
    # family scales (small units leak and drag relatively more), so no two combinations
    # tie exactly.
    sizes = (1.0, 1.5, 2.0, 3.0, 4.0, 5.5, 8.0, 11.0)
    base = catalog.load("azpw-4")
    eight = [
        dhp.FixedUnit(
            u.cc_per_rev(cc),
            base.speed_nodes,
            base.pressure_nodes,
            base.leakage_table * (cc / 4.0) ** 0.8,
            base.torque_loss_table * (0.3 + 0.7 * cc / 4.0),
            name=f"{cc:g} cc",
        )
        for cc in sizes
    ]
    run(eight, "N = 8", args.points, args.repeat, args.core)
    if args.case == "8":
        return

    # One call from Python.
    pump = dhp.DigitalPump(paper)
    n = 200_000
    t, _ = median_time(lambda: [pump.best(1e-4, 1e7) for _ in range(n)], repeat=3)
    print(f"single best() from Python: {t / n * 1e6:.2f} µs per call")


if __name__ == "__main__":
    main()
