"""Design-sweep throughput: candidate designs (N <= 4) × 2 loads × the paper cycle per
minute, quasi-statically, on this machine (all cores).

    python benches/sweep.py [--designs 100000]
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from dhp import cycles, sweep
from dhp import units as u

try:
    from _common import machine
except ImportError:
    from benches._common import machine


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=100_000)
    args = parser.parse_args()
    rng = np.random.default_rng(7)
    sizes = np.round(np.linspace(1.0, 16.0, 61), 2)
    designs = []
    for n in itertools.cycle([1, 2, 3, 4]):
        if len(designs) == args.designs:
            break
        designs.append(tuple(u.cc_per_rev(np.sort(rng.choice(sizes, n)))))
    start = time.perf_counter()
    frame = sweep.run(designs, cycles.paper(), [u.mpa(10), u.mpa(20)])
    elapsed = time.perf_counter() - start
    print(f"machine: {machine()}")
    print(
        f"{len(designs):,} designs (N = 1..4) × 2 loads × paper cycle: {elapsed:.2f} s "
        f"→ {len(designs) / elapsed * 60:,.0f} designs per minute ({frame.height:,} rows)"
    )


if __name__ == "__main__":
    main()
