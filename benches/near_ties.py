"""How close the combinations come to the winner: the floor under an exact search's cost.

For issue 19's geometric designs (``benches/scaling.py``'s pumps) and random demands over
each pump's range (0 … its largest flow, 0 … 25 MPa, the scaling benchmark's demands),
every serving combination from ``DigitalPump.candidates`` (the engine's own solve), and
per served demand: how many serve, and how many need within a relative 1e-4, 1e-3 and
1e-2 of the winner's input power. A search that must return the brute-force winner bit
for bit has to tell the winner from each of those, so it bounds or solves each one to
that precision: this counts the work no bound looser than that can skip.

    python benches/near_ties.py [--units 3 8 10 12] [--points 2000] [--drive NAME]
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

import dhp
from dhp import units as u

try:
    from _common import machine
    from scaling import pump_of
except ImportError:  # run as a module
    from benches._common import machine
    from benches.scaling import pump_of


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--units", type=int, nargs="+", default=[3, 8, 10, 12])
    parser.add_argument("--points", type=int, default=2000)
    parser.add_argument("--drive", default=None, help="a catalog drive for every pump")
    args = parser.parse_args()
    warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
    print(machine())
    print("| N | serving (mean) | within 1e-4 | within 1e-3 | within 1e-2 |")
    print("|---|---|---|---|---|")
    for n in args.units:
        pump = pump_of(n)
        if args.drive:
            pump = dhp.DigitalPump(list(pump.units), drive=dhp.drives.load(args.drive))
        rng = np.random.default_rng(19)
        q_max = pump.flow_range(0.0)[1]
        q = rng.uniform(0.0, q_max, args.points)
        p = u.mpa(rng.uniform(0.0, 25.0, args.points))
        counts = []
        for qk, pk in zip(q, p, strict=True):
            powers = np.array([c.power_electrical for c in pump.candidates(qk, pk)])
            if powers.size == 0:
                continue
            best = powers.min()
            counts.append(
                [powers.size]
                + [np.count_nonzero(powers <= best * (1 + e)) for e in (1e-4, 1e-3, 1e-2)]
            )
        mean = np.mean(counts, axis=0)
        print(
            f"| {n} | {mean[0]:.0f} | {mean[1]:.1f} | {mean[2]:.1f} | {mean[3]:.1f} |", flush=True
        )


if __name__ == "__main__":
    main()
