"""The controller's decisions against the number of units.

Designs as in ``benches/scaling.py`` (geometric sizes 2 cm³/rev × 1.4^k). For each N:

- ``pump.schedule`` on the paper cycle's 6 000 control instants (10 ms apart) at
  10 MPa with 0.2 % noise on the pressure, as the plant's controller sees it: the
  running combination is mostly held within its switching margin;
- ``best_many`` and ``schedule`` on 20 000 demands below each pump's least flow
  (1–24 MPa): every one takes the controller's below-minimum fallback;
- with ``--drive NAME`` (a drive of `dhp.drives`, e.g. ``im-ie3-7.5-vfd``) the pumps carry it,
  and a last column runs ``schedule`` on ``cycles.random(30, seed=3)`` with its flow
  scaled to 90 % of each pump's largest: at many units a third to a half of those
  instants are past the drive's torque limit (the torque-limited command).

Decisions per second, best of ``--repeat`` warm calls.

    python benches/decisions.py [--units 3 8 10 12] [--repeat 5] [--drive NAME]
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections.abc import Callable

import numpy as np

import dhp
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
    parser.add_argument("--drive", default=None, help="a catalog drive for every pump")
    args = parser.parse_args()
    # Torque-limited and extrapolated points warn; the rates are the question here.
    warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
    print(machine())
    rng = np.random.default_rng(24)
    t = np.arange(0.0, 60.0, 0.01)
    q_cycle = np.asarray(cycles.paper().demand(t))
    p_cycle = u.mpa(10) * (1.0 + 0.002 * rng.standard_normal(t.size))
    random = cycles.random(30.0, seed=3)
    t_random = np.arange(0.0, 30.0, 0.01)
    q_random = np.asarray(random.demand(t_random))
    p_random = np.asarray(random.pressure(t_random))
    columns = ["schedule, paper cycle", "best_many, below minimum", "schedule, below minimum"]
    if args.drive:
        columns.append(f"schedule, random cycle ({args.drive})")
    print("| N | " + " | ".join(columns) + " |")
    print("|---" * (len(columns) + 1) + "|")
    for n in args.units:
        pump = pump_of(n)
        if args.drive:
            pump = dhp.DigitalPump(list(pump.units), drive=dhp.drives.load(args.drive))
        least = pump.flow_range(u.mpa(10))[0]
        q_low = rng.uniform(0.05, 0.95, 20_000) * least
        p_low = u.mpa(rng.uniform(1.0, 24.0, 20_000))
        rates = [
            best_rate(pump.schedule, q_cycle, p_cycle, args.repeat),
            best_rate(pump.best_many, q_low, p_low, args.repeat),
            best_rate(pump.schedule, q_low, p_low, args.repeat),
        ]
        if args.drive:
            q = q_random * 0.9 * pump.flow_range(u.mpa(10))[1] / q_random.max()
            rates.append(best_rate(pump.schedule, q, p_random, args.repeat))
        print(f"| {n} | " + " | ".join(f"{r / 1e6:.2f} M/s" for r in rates) + " |", flush=True)


if __name__ == "__main__":
    main()
