"""Switching policies on a fast-varying cycle (issue 16): shaft energy and commutations
of each policy, quasi-statically (``dhp.score``) and in the plant (``dhp.simulate``), for
the paper's DHP on ``dhp.cycles.random(100, seed=1)`` against its load-sensing load.

    python benches/policies.py [--duration 100] [--seed 1]
"""

from __future__ import annotations

import argparse
import time
import warnings

import dhp
from dhp import Policy, catalog, cycles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=100.0)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
    pump = dhp.DigitalPump([catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")])
    cycle = cycles.random(args.duration, seed=args.seed)
    started = time.perf_counter()
    plans = {lam: dhp.schedule(pump, cycle, commutation_penalty=lam) for lam in (5.0, 50.0)}
    planned = time.perf_counter() - started
    default = dhp.ControlSettings()
    cases: list[tuple[str, dhp.ControlSettings]] = [
        (f"greedy, {100 * default.switch_margin:g} % margin (default)", default),
        ("greedy, no margin", default.replace(switch_margin=0.0)),
        ("min_dwell 0.2 s", default.replace(policy=Policy.min_dwell(0.2))),
        ("min_dwell 0.5 s", default.replace(policy=Policy.min_dwell(0.5))),
        ("cost_aware 1 s, 5 J", default.replace(policy=Policy.cost_aware(1.0, 5.0))),
        ("cost_aware 0.5 s, 50 J", default.replace(policy=Policy.cost_aware(0.5, 50.0))),
        ("optimal plan, λ = 5 J", default.replace(policy=plans[5.0].policy())),
        ("optimal plan, λ = 50 J", default.replace(policy=plans[50.0].policy())),
    ]
    print(f"{cycle.name}, {cycle.duration:g} s; two schedules in {planned:.3f} s")
    print(f"{'policy':30} {'score kJ':>9} {'comm':>5} {'plant kJ':>9} {'comm':>5} {'valve kJ':>8}")
    for name, control in cases:
        quasi = dhp.score(pump, cycle, control=control)
        plant = dhp.simulate(pump, cycle, control=control).summary
        print(
            f"{name:30} {quasi.energy_in / 1e3:9.1f} {quasi.commutations:5d} "
            f"{plant.energy_in / 1e3:9.1f} {plant.commutations:5d} "
            f"{plant.energy_valve_loss / 1e3:8.2f}"
        )


if __name__ == "__main__":
    main()
