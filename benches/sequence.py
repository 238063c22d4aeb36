"""The controller along a sequence (``pump.schedule``): dhp against a numpy reference.

One hour of ``dhp.cycles.random`` (flow and pressure at 100 Hz: 360 000 control
instants) through the paper's three-unit DHP under the default greedy policy (the best
point each instant, the combination kept while the best saves no more than 1 % of its
shaft power). The reference is what a numpy user would write: every combination's
shaft power at every instant vectorised (``search.numpy_reference``'s fixed-point
solve), the controller's fallbacks for unserved instants vectorised too (above the
maximum every unit at the top speed; below the minimum the least-power combination
delivering at least the demand at the lowest speed), then one Python loop over the
instants for the memory. Both run in this process; the script checks they agree and
prints instants per second and the ratio.

    python benches/sequence.py [--duration 3600] [--repeat 5]
"""

from __future__ import annotations

import argparse
import itertools
import warnings

import numpy as np

import dhp
from dhp import catalog, cycles

try:
    from _common import machine, median_time
except ImportError:  # run as a module
    from benches._common import machine, median_time

MARGIN = 0.01
ITERATIONS = 12  # fixed-point passes: the flow error is below 1e-9 (benches/search.py)


def tables(units):
    """Per combination (units-count order): mask, displacement, summed leakage and loss
    torque tables (vented units' drag at 0 Pa included), on the shared grid."""
    s, pn = units[0].speed_nodes, units[0].pressure_nodes
    ns, np_ = len(s), len(pn)
    drag = [u.torque_loss_table[:, :1] for u in units]
    out = []
    for r in range(1, len(units) + 1):
        for combo in itertools.combinations(range(len(units)), r):
            leak = sum(units[i].leakage_table for i in combo)
            off = [i for i in range(len(units)) if i not in combo]
            vented = [np.broadcast_to(drag[i], (ns, np_)) for i in off]
            torque = sum(units[i].torque_loss_table for i in combo) + sum(vented)
            out.append(
                (
                    sum(1 << i for i in combo),
                    sum(units[i].displacement for i in combo),
                    leak,
                    torque,
                )
            )
    return s, pn, out


def numpy_reference(units, q, p, speed_range):
    s, pn, combos = tables(units)
    ns, np_ = len(s), len(pn)
    fp = np.clip((p - pn[0]) / (pn[1] - pn[0]), 0.0, np_ - 1.0)
    j = np.minimum(fp.astype(np.intp), np_ - 2)
    wp = fp - j

    def bilinear(table, omega):
        fi = np.clip((omega - s[0]) / (s[1] - s[0]), 0.0, ns - 1.0)
        i = np.minimum(fi.astype(np.intp), ns - 2)
        wi = fi - i
        flat, k = table.ravel(), i * np_ + j
        low = flat[k] * (1 - wp) + flat[k + 1] * wp
        high = flat[k + np_] * (1 - wp) + flat[k + np_ + 1] * wp
        return low * (1 - wi) + high * wi

    lo, hi = speed_range
    masks = np.array([c[0] for c in combos], dtype=np.int64)
    power = np.empty((len(combos), len(q)))
    slow_flow = np.empty_like(power)
    slow_power = np.empty_like(power)
    for k, (_, d, leak, torque) in enumerate(combos):
        omega = q / d
        for _ in range(ITERATIONS):
            omega = (q + bilinear(leak, omega)) / d
        ok = (omega >= lo) & (omega <= hi) & (q > 0)
        power[k] = np.where(ok, (p * d + bilinear(torque, omega)) * omega, np.inf)
        at_slow = np.full_like(q, lo)
        slow_flow[k] = lo * d - bilinear(leak, at_slow)
        slow_power[k] = (p * d + bilinear(torque, at_slow)) * lo
    best = np.argmin(power, axis=0)  # ties to the fewer units: combos in units-count order
    served = np.isfinite(power[best, np.arange(len(q))])
    top_flow = np.max(hi * np.array([c[1] for c in combos]))
    # Unserved instants: everything above the maximum, else the least excess.
    excess = np.where(slow_flow >= q, slow_power, np.inf)
    least = np.argmin(excess, axis=0)
    fallback = np.where(
        (q > top_flow * 0.9) & ~np.isfinite(excess[least, np.arange(len(q))]),
        masks[-1],
        masks[least],
    )
    fallback = np.where(q == 0, 0, fallback)
    slot_of = {int(m): k for k, m in enumerate(masks)}
    chosen = np.empty(len(q), dtype=np.int64)
    current = -1
    best_mask = masks[best]
    for i in range(len(q)):
        if not served[i]:
            current = int(fallback[i])
        else:
            b = int(best_mask[i])
            if current > 0 and current != b:
                stay = power[slot_of[current], i]
                if not (np.isfinite(stay) and power[best[i], i] >= stay * (1 - MARGIN)):
                    current = b
            else:
                current = b
        chosen[i] = current
    return chosen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3600.0)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
    units = [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    pump = dhp.DigitalPump(units)
    cycle = cycles.random(args.duration, seed=1)
    t = cycle.instants(0.01)
    q, p = cycle.demand(t), cycle.pressure(t)
    n = len(t)
    pump.best_many(q, p)  # the shortlist, built once per pump, out of the timing

    t_dhp, frame = median_time(lambda: pump.schedule(q, p), repeat=args.repeat)
    t_core, _ = median_time(
        lambda: pump._core.commanded_sequence(q, p, 0.01, MARGIN, None), repeat=args.repeat
    )
    t_np, chosen = median_time(
        lambda: numpy_reference(units, q, p, pump.speed_range), repeat=max(1, args.repeat // 2)
    )
    agree = np.mean(frame["combination"].to_numpy() == chosen)
    print(machine())
    print(f"paper DHP, {cycle.name}: {n:,} control instants, greedy {100 * MARGIN:g} % margin")
    print(f"  numpy reference : {n / t_np / 1e6:8.2f} M instants/s  (median {t_np * 1e3:.0f} ms)")
    print(
        f"  dhp schedule    : {n / t_dhp / 1e6:8.2f} M instants/s  "
        f"(median {t_dhp * 1e3:.1f} ms, DataFrame included)"
    )
    print(
        f"  dhp core only   : {n / t_core / 1e6:8.2f} M instants/s  "
        f"(median {t_core * 1e3:.1f} ms, numpy columns)"
    )
    print(f"  ratio           : {t_np / t_dhp:8.1f}×")
    print(f"  agreement       : combination {100 * agree:.3f} % of instants")
    assert agree > 0.99, "dhp and the numpy reference disagree"


if __name__ == "__main__":
    main()
