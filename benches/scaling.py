"""Cost against the number of units: the search and the plant for N = 1 … 12.

Designs as issue 19 gives them: geometric sizes 2 cm³/rev × 1.4^k (k = 0 … N−1), scaled
from the catalog's 8 cm³/rev gear map (``dhp.maps.scaled``). For each N:

- ``best_many`` on random demands over each pump's own range (0 … its largest flow,
  0 … 25 MPa): decisions per second of the first call on a fresh pump (whatever it
  builds included) and of a repeated call (median of ``--repeat``), and the cost per
  decision in nanoseconds;
- ``dhp.simulate`` on the paper's cycle scaled to the pump (its flows × the pump's
  largest flow / the paper pump's), against a relief valve at 10 MPa: real-time factor,
  integrator steps and the cost per step in microseconds. With ``--unscaled`` the
  paper's cycle as it is (as issue 19's table was measured: the small designs then run
  above their maximum, the large ones on their smallest combinations).

    python benches/scaling.py [--units 1 3 4 6 8 10 12] [--points 200000] [--repeat 3]
                              [--no-plant | --no-search] [--unscaled]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import dhp
from dhp import catalog, cycles
from dhp import units as u

try:
    from _common import machine, median_time
except ImportError:  # run as a module
    from benches._common import machine, median_time


#: The paper's controller (the speed stepped), as every run of this bench before 0.3.
PAPER = dhp.ControlSettings.paper()


def pump_of(n: int) -> dhp.DigitalPump:
    base = catalog.load("azpw-8")
    sizes = [2.0 * 1.4**k for k in range(n)]
    units = [dhp.maps.scaled(base, u.cc_per_rev(cc), name=f"{cc:.3g} cc") for cc in sizes]
    return dhp.DigitalPump(units)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--units", type=int, nargs="+", default=[1, 3, 4, 6, 8, 10, 12])
    parser.add_argument("--points", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-plant", action="store_true")
    parser.add_argument("--no-search", action="store_true")
    parser.add_argument("--unscaled", action="store_true")
    args = parser.parse_args()
    print(machine())
    paper = dhp.DigitalPump([catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")])
    paper_max = paper.flow_range(u.mpa(10))[1]
    base_cycle = cycles.paper()
    rng = np.random.default_rng(19)
    print(
        "| N | combinations | best_many, first call | repeated | ns/decision | "
        "plant, real-time factor | steps | µs/step |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for n in args.units:
        q_max = pump_of(n).flow_range(0.0)[1]
        q = rng.uniform(0.0, q_max, args.points)
        p = u.mpa(rng.uniform(0.0, 25.0, args.points))
        row = f"| {n} | {2**n - 1} |"
        if args.no_search:
            row += " | | |"
        else:
            fresh = pump_of(n)
            start = time.perf_counter()
            fresh.best_many(q, p)
            first = time.perf_counter() - start
            repeated, _ = median_time(
                lambda fresh=fresh, q=q, p=p: fresh.best_many(q, p), args.repeat
            )
            row += (
                f" {args.points / first / 1e6:.2f} M/s | "
                f"{args.points / repeated / 1e6:.2f} M/s | {1e9 * repeated / args.points:.0f} |"
            )
        if args.no_plant:
            print(row + " | | |")
            continue
        pump = pump_of(n)
        scale = 0.95 * pump.flow_range(u.mpa(10))[1] / paper_max
        cycle = base_cycle if args.unscaled else base_cycle.scaled(scale)
        median, run = median_time(
            lambda pump=pump, cycle=cycle: dhp.simulate(pump, cycle, u.mpa(10), control=PAPER),
            args.repeat,
        )
        steps = run.summary.steps or 1
        print(
            row + f" {cycle.duration / median:.0f}× | {steps} | {1e6 * median / steps:.1f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
