"""The plant on a fast-varying cycle (issue 15): ``dhp.cycles.random(100.0, seed=1)``
(band-limited flow 0-32 L/min and pressure 2-27 MPa, linear between 10 ms points)
against its default load-sensing load, for the paper's DHP (azpw-4 + azpw-5.5 +
azpw-8) and the VDP (a10vo-28).

Printed per pump: wall time (median of ``--repeat`` runs after one warm-up), real-time
factor (simulated seconds per wall second), accepted and rejected integrator steps, the
energy balance's relative error, and the results a change to the integrator must not
move: shaft energy, mean global efficiency, valve loss, commutations. The target
(DESIGN.md) is at least 1000x real time for the DHP on one core.

    python benches/plant_random.py [--duration 100] [--seed 1] [--repeat 5]
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import dhp
from dhp import catalog, cycles

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benches._common import machine, median_time

DHP_UNITS = ("azpw-4", "azpw-5.5", "azpw-8")
VDP_UNIT = "a10vo-28"


#: The paper's controller (the speed stepped), as every run of this bench before 0.3.
PAPER = dhp.ControlSettings.paper()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=100.0, help="s")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=5, help="runs (median)")
    args = parser.parse_args()
    cycle = cycles.random(args.duration, seed=args.seed)
    vdp_unit = catalog.load(VDP_UNIT)
    assert isinstance(vdp_unit, dhp.VariableUnit)
    pumps = {
        "DHP": dhp.DigitalPump([catalog.load(n) for n in DHP_UNITS]),
        "VDP": dhp.VariableDisplacementPump(vdp_unit),
    }
    print(f"{machine()}; cycles.random({args.duration:g}, seed={args.seed}), load sensing")
    print(
        f"{'pump':4} {'seconds':>8} {'x real time':>11} {'steps':>8} {'rejected':>8} "
        f"{'balance':>9} {'energy_in kJ':>12} {'mean_eta_g':>10} {'valve kJ':>9} {'comm.':>5}"
    )
    for name, pump in pumps.items():
        with warnings.catch_warnings():
            # The catalog maps extrapolate on part of this cycle; that is not what is timed.
            warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
            seconds, result = median_time(
                lambda p=pump: dhp.simulate(p, cycle, control=PAPER), args.repeat
            )
        s = result.summary
        print(
            f"{name:4} {seconds:8.3f} {cycle.duration / seconds:11.0f} {s.steps:8d} "
            f"{s.rejected_steps:8d} {s.energy_balance_error:9.1e} {s.energy_in / 1e3:12.4f} "
            f"{s.mean_eta_g:10.6f} {s.energy_valve_loss / 1e3:9.5f} {s.commutations:5d}"
        )


if __name__ == "__main__":
    main()
