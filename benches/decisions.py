"""The controller's decisions against the number of units.

Designs as in ``benches/scaling.py`` (geometric sizes 2 cm³/rev × 1.4^k). For each N:

- ``pump.schedule`` on the paper cycle's 6 000 control instants (10 ms apart) at
  10 MPa with 0.2 % noise on the pressure, as the plant's controller sees it: the
  running combination is mostly held within its switching margin;
- ``best_many`` and ``schedule`` on 20 000 demands below each pump's least flow
  (1–24 MPa): every one takes the controller's below-minimum fallback.

Decisions per second, best of ``--repeat`` warm calls.

    python benches/decisions.py [--units 3 8 10 12] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from dhp import cycles
from dhp import units as u

try:
    from _common import machine
    from scaling import pump_of
except ImportError:  # run as a module
    from benches._common import machine
    from benches.scaling import pump_of


def best_rate(
    call: Callable[[np.ndarray, np.ndarray], object], q: np.ndarray, p: np.ndarray, repeat: int
) -> float:
    """Decisions per second of the fastest of `repeat` warm calls of `call(q, p)`."""
    call(q, p)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        call(q, p)
        times.append(time.perf_counter() - start)
    return q.size / min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--units", type=int, nargs="+", default=[3, 8, 10, 12])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(machine())
    rng = np.random.default_rng(24)
    t = np.arange(0.0, 60.0, 0.01)
    q_cycle = np.asarray(cycles.paper().demand(t))
    p_cycle = u.mpa(10) * (1.0 + 0.002 * rng.standard_normal(t.size))
    print("| N | schedule, paper cycle | best_many, below minimum | schedule, below minimum |")
    print("|---|---|---|---|")
    for n in args.units:
        pump = pump_of(n)
        least = pump.flow_range(u.mpa(10))[0]
        q_low = rng.uniform(0.05, 0.95, 20_000) * least
        p_low = u.mpa(rng.uniform(1.0, 24.0, 20_000))
        rates = [
            best_rate(pump.schedule, q_cycle, p_cycle, args.repeat),
            best_rate(pump.best_many, q_low, p_low, args.repeat),
            best_rate(pump.schedule, q_low, p_low, args.repeat),
        ]
        print(f"| {n} | " + " | ".join(f"{r / 1e6:.2f} M/s" for r in rates) + " |", flush=True)


if __name__ == "__main__":
    main()
