"""The controllers under full dynamics (issue 28): each commutation mode and policy in the
plant, on fast cycles with pressure x {ideal source, VFD, servo}, against the
quasi-static optimum of the same pump, drive and cycle.

Cycles: ``cycles.random(duration, seed)`` for each ``--seeds`` (band-limited flow and
pressure at 100 Hz: a stress test, its pressure moving ~30 MPa/s, faster than a 5 L
system can follow), and an excavator-like cycle built by ``cycles.from_actuators``
from made-up boom, arm and bucket traces (dig, lift, dump, return every 6 s, 100 Hz).
Pump: the paper's DHP (azpw-4 + azpw-5.5 + azpw-8) with each drive; load sensing.

Per run: wire energy per useful joule against the quasi-static optimum (``dhp.score``
with no switching margin: the best point at every instant, nothing paid for a
commutation), shortfall (share of the demanded volume not delivered), commutations,
brake energy (share of the wire energy), time with the shaft outside the speed range,
and the plant's speed (x real time). A controller is judged on all rows, not one.

    python benches/controllers.py [--duration 60] [--seeds 1 2 3 4] [--markdown]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import dhp
from dhp import catalog, cycles, drives

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benches._common import machine

UNITS = ("azpw-4", "azpw-5.5", "azpw-8")
DRIVES = (None, "im-ie3-7.5-vfd", "pm-servo-7-inverter")
PAPER = dhp.ControlSettings.paper()
CONTROLLERS = {
    "paper (stepped)": PAPER,
    "follows_valves": PAPER.replace(commutation="follows_valves"),
    "coordinated (the default)": dhp.ControlSettings(),
    "coordinated, min_dwell 0.1 s": PAPER.replace(
        commutation="coordinated", policy=dhp.Policy.min_dwell(0.1)
    ),
    "coordinated, margin loop 10 rad/s": PAPER.replace(
        commutation="coordinated", margin_bandwidth=10.0
    ),
}


def excavator(duration: float) -> dhp.cycles.Cycle:
    """Made-up boom, arm and bucket traces: a 6 s dig-lift-dump-return, 100 Hz."""
    t = np.arange(0.0, duration + 1e-9, 0.01)
    phase = (t % 6.0) / 6.0
    smooth = lambda a, b: np.clip((phase - a) / (b - a), 0.0, 1.0)  # noqa: E731
    bump = lambda a, b: np.sin(np.pi * smooth(a, b)) ** 2  # noqa: E731
    # Velocities (m/s): the arm digs in (0-0.3), the boom lifts (0.3-0.6), the bucket
    # dumps (0.55-0.7), everything returns (0.7-1.0).
    arm_v = 0.12 * bump(0.0, 0.3) - 0.10 * bump(0.7, 1.0)
    boom_v = 0.10 * bump(0.3, 0.6) - 0.08 * bump(0.7, 0.95)
    bucket_v = 0.15 * bump(0.05, 0.25) - 0.2 * bump(0.55, 0.7)
    # Forces (N): digging resistance on the arm and bucket, the boom lifting the load.
    arm_f = 3.0e4 * bump(0.0, 0.3) + 5e3
    boom_f = 2.2e4 + 1.2e4 * bump(0.3, 0.6)
    bucket_f = 2.0e4 * bump(0.05, 0.25) + 3e3
    traces = [
        cycles.Cylinder("boom", 2.0e-3, 1.2e-3, force=boom_f, velocity=boom_v),
        cycles.Cylinder("arm", 1.6e-3, 0.9e-3, force=arm_f, velocity=arm_v),
        cycles.Cylinder("bucket", 1.1e-3, 0.6e-3, force=bucket_f, velocity=bucket_v),
    ]
    return cycles.from_actuators(t, traces).cycle


def outside_range(result: dhp.SimulationResult, pump: dhp.DigitalPump) -> float:
    """Share of the trace's samples with the shaft outside the pump's speed range."""
    w = result.frame["speed"].to_numpy()
    lo, hi = pump.speed_range
    return float(np.mean((w < lo * (1 - 1e-9)) | (w > hi * (1 + 1e-9))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="s per cycle")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--markdown", action="store_true", help="also print a table")
    args = parser.parse_args()
    warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
    named = {f"random {s}": cycles.random(args.duration, seed=s) for s in args.seeds}
    named["excavator"] = excavator(args.duration)
    units = [catalog.load(n) for n in UNITS]
    print(f"{machine()}; {args.duration:g} s cycles; the paper's DHP; load sensing")
    rows: dict[tuple[str | None, str], list[tuple[float, float, int, float, float, float]]] = {}
    for cycle_name, cycle in named.items():
        for drive_name in DRIVES:
            drive = drives.load(drive_name) if drive_name else None
            pump = dhp.DigitalPump(units, drive=drive)
            optimum = dhp.score(pump, cycle, control=PAPER.replace(switch_margin=0.0))
            base = optimum.energy_electrical / optimum.energy_useful
            print(f"\n{cycle_name}, {drive_name or 'ideal source'}: optimum {base:.4f} J/J")
            for name, control in CONTROLLERS.items():
                start = time.perf_counter()
                result = dhp.simulate(pump, cycle, control=control)
                wall = time.perf_counter() - start
                s = result.summary
                gap = s.energy_electrical / s.energy_useful / base - 1.0
                brake = s.energy_brake / s.energy_electrical
                outside = outside_range(result, pump)
                speed = cycle.duration / wall
                rows.setdefault((drive_name, name), []).append(
                    (gap, s.shortfall, s.commutations, brake, outside, speed)
                )
                print(
                    f"  {name:34} {gap:+7.1%}  shortfall {s.shortfall:6.2%}  "
                    f"comm. {s.commutations:5d}  brake {brake:6.2%}  outside {outside:6.2%}  "
                    f"{speed:5.0f}x"
                )
    if args.markdown:
        print(
            "\n| drive | controller | wire J per useful J vs optimum (median, range) "
            "| shortfall | commutations | brake | outside range | x real time |"
        )
        print("|---|---|---|---|---|---|---|---|")
        for (drive_name, name), r in rows.items():
            gaps = [x[0] for x in r]
            print(
                f"| {drive_name or 'ideal'} | {name} | {statistics.median(gaps):+.1%} "
                f"({min(gaps):+.1%} … {max(gaps):+.1%}) "
                f"| {statistics.median(x[1] for x in r):.2%} "
                f"| {statistics.median(x[2] for x in r):.0f} "
                f"| {statistics.median(x[3] for x in r):.2%} "
                f"| {statistics.median(x[4] for x in r):.2%} "
                f"| {statistics.median(x[5] for x in r):.0f} |"
            )


if __name__ == "__main__":
    main()
