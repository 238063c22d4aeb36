"""Plant simulation: dhp.simulate against a scipy Radau reference of the same equations.

The reference (``tests/reference/plant.py``) ports the Rust plant line by line and
integrates it with ``scipy.integrate.solve_ivp(method="Radau")`` piecewise between the
controller's instants and the valves' dead-time expiries, with dhp's own engine making
the decisions. Both run in this process on the same pump, cycle and load. Printed per
case: wall time (dhp: median of ``--repeat`` runs; scipy: one run), real-time factor
(simulated seconds per wall second), the ratio, and the agreement: RMS of the pressure
difference at dhp's output instants relative to the mean reference pressure, the
largest pressure difference, and the shaft energy over the run.

Default: the paper's 60 s cycle, DHP of azpw-4 + azpw-5.5 + azpw-8 and the VDP
(a10vo-28) at 10 and 20 MPa, scipy at dhp's default accuracy (rtol 1e-4 with the
absolute tolerances of circuit.rs ``atol``). ``--window START END`` runs only that part
of the cycle with scipy at rtol 1e-9 (absolute tolerances 1e-3 × circuit.rs) as an
accuracy reference. A scipy run longer than ``--time-limit`` (default 600 s) is skipped
with a warning.

    python benches/plant.py [--window 6 12] [--loads 10 20] [--pumps dhp vdp] [--repeat 5]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import dhp
from dhp import catalog, cycles
from dhp import units as u

# The reference lives with the tests (tests/reference/plant.py), a package of the
# repository root: a bench script run from anywhere imports it from there.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benches._common import machine, median_time
from tests.reference import plant as reference

DHP_UNITS = ("azpw-4", "azpw-5.5", "azpw-8")
VDP_UNIT = "a10vo-28"
# The tight reference: rtol 1e-9 with circuit.rs's absolute tolerances × 1e-3 (p 0.01 Pa,
# relief opening 1e-12 m, ...). Smaller absolute tolerances stall Radau on the VDP (its
# steps fall to ~1e-5 s on the relief spool's velocity), and buy nothing: rtol 1e-8 and
# 1e-9 at this scale agree to ~1e-11 in pressure.
TIGHT = {"rtol": 1e-9, "atol_scale": 1e-3}


#: The paper's controller (the speed stepped), as every run of this bench before 0.3.
PAPER = dhp.ControlSettings.paper()


def pumps(which: list[str]) -> dict[str, dhp.DigitalPump | dhp.VariableDisplacementPump]:
    out: dict[str, dhp.DigitalPump | dhp.VariableDisplacementPump] = {}
    if "dhp" in which:
        out["DHP " + " + ".join(DHP_UNITS)] = dhp.DigitalPump([catalog.load(n) for n in DHP_UNITS])
    if "vdp" in which:
        unit = catalog.load(VDP_UNIT)
        assert isinstance(unit, dhp.VariableUnit)
        out[f"VDP {VDP_UNIT}"] = dhp.VariableDisplacementPump(unit)
    return out


def agreement(result: dhp.SimulationResult, ref: reference.ReferenceResult) -> dict[str, float]:
    """Pressure-trace and energy agreement of a dhp run with its reference."""
    frame = result.frame
    t = frame["t"].to_numpy()
    if t.shape != ref.t.shape or np.max(np.abs(t - ref.t)) > 1e-9:
        raise AssertionError("dhp and the reference sampled different instants")
    p = frame["pressure"].to_numpy()
    diff = p - ref.pressure
    e_dhp, e_ref = result.summary.energy_in, ref.energies["shaft"]
    return {
        "p_rms_rel": float(np.sqrt(np.mean(diff**2)) / np.mean(ref.pressure)),
        "p_max_abs": float(np.max(np.abs(diff))),
        "energy_dhp": e_dhp,
        "energy_ref": e_ref,
        "energy_rel": (e_dhp - e_ref) / e_ref,
        "energy_out_rel": (result.summary.energy_out - ref.energies["output"])
        / ref.energies["output"],
    }


def run_case(
    label: str,
    pump: dhp.DigitalPump | dhp.VariableDisplacementPump,
    cycle: cycles.Cycle,
    load: float,
    repeat: int,
    ref_options: dict[str, float | str],
    time_limit: float,
) -> dict[str, object] | None:
    duration = cycle.duration
    t_dhp, result = median_time(
        lambda: dhp.simulate(pump, cycle, load, control=PAPER), repeat=repeat
    )
    print(f"{label} at {u.to_mpa(load):g} MPa, {cycle.name} ({duration:g} s):")
    print(
        f"  dhp.simulate   : {t_dhp * 1e3:10.1f} ms  {duration / t_dhp:9.1f}× real time  "
        f"({result.summary.steps} steps, {result.summary.rejected_steps} rejected, "
        f"{result.summary.commutations} commutations)"
    )
    try:
        ref = reference.simulate(pump, cycle, load, time_limit=time_limit, **ref_options)
    except reference.ReferenceTimeout as exc:
        print(f"  WARNING: {exc}; scipy run skipped", file=sys.stderr)
        print(f"  scipy Radau    : skipped (over the {time_limit:.0f} s limit)")
        return None
    print(
        f"  scipy Radau    : {ref.wall * 1e3:10.1f} ms  {duration / ref.wall:9.2f}× real time  "
        f"(rtol {ref.options['rtol']:g}, atol × {ref.options['atol_scale']:g}, "
        f"stops={ref.options['stops']}; {ref.segments} segments, {ref.nfev} f-evals, "
        f"{ref.njev} Jacobians, {ref.nlu} LU, {ref.stop_events} stop events)"
    )
    ratio = ref.wall / t_dhp
    print(f"  ratio          : {ratio:10.0f}×  (scipy wall / dhp wall)")
    a = agreement(result, ref)
    same_commutations = ref.commutations == result.summary.commutations
    print(
        f"  agreement      : pressure RMS diff {a['p_rms_rel']:.2e} of mean "
        f"(max {a['p_max_abs']:.0f} Pa); shaft energy {a['energy_dhp'] / 1e3:.4f} kJ vs "
        f"{a['energy_ref'] / 1e3:.4f} kJ ({a['energy_rel']:+.1e}); output energy "
        f"{a['energy_out_rel']:+.1e}; commutations {result.summary.commutations} vs "
        f"{ref.commutations}{'' if same_commutations else ' (DIFFER)'}"
    )
    return {"label": label, "load": load, "t_dhp": t_dhp, "t_ref": ref.wall, "ratio": ratio, **a}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n".join(__doc__.splitlines()[2:]),
    )
    parser.add_argument(
        "--window",
        nargs=2,
        type=float,
        metavar=("START", "END"),
        help="run only this part of the paper cycle (s), scipy at rtol 1e-9",
    )
    parser.add_argument(
        "--loads", nargs="+", type=float, default=[10.0, 20.0], metavar="MPA", help="MPa"
    )
    parser.add_argument("--pumps", nargs="+", choices=["dhp", "vdp"], default=["dhp", "vdp"])
    parser.add_argument("--repeat", type=int, default=5, help="dhp runs (median)")
    parser.add_argument("--rtol", type=float, default=None, help="scipy rtol (overrides)")
    parser.add_argument(
        "--atol-scale",
        type=float,
        default=None,
        help="scipy absolute tolerances as a multiple of circuit.rs atol (overrides)",
    )
    parser.add_argument(
        "--stops",
        choices=["restart", "events"],
        default="restart",
        help="scipy end stops: project at segment restarts only, or also at terminal "
        "events on every crossing (default restart)",
    )
    parser.add_argument("--time-limit", type=float, default=600.0, help="per scipy run, s")
    args = parser.parse_args()

    cycle = cycles.paper()
    options: dict[str, float | str] = {"rtol": 1e-4, "atol_scale": 1.0}
    if args.window is not None:
        cycle = reference.window(cycle, *args.window)
        options = dict(TIGHT)
    if args.rtol is not None:
        options["rtol"] = args.rtol
    if args.atol_scale is not None:
        options["atol_scale"] = args.atol_scale
    options["stops"] = args.stops

    print(f"machine: {machine()}")
    rows = []
    for label, pump in pumps(args.pumps).items():
        for load in args.loads:
            row = run_case(label, pump, cycle, u.mpa(load), args.repeat, options, args.time_limit)
            if row is not None:
                rows.append(row)
    if rows:
        print("summary:")
        for r in rows:
            print(
                f"  {r['label']:<32} {u.to_mpa(r['load']):4g} MPa  dhp {r['t_dhp'] * 1e3:8.1f} ms"
                f"  scipy {r['t_ref']:8.2f} s  ratio {r['ratio']:8.0f}×  "
                f"p RMS {r['p_rms_rel']:.1e}  energy {r['energy_rel']:+.1e}"
            )


if __name__ == "__main__":
    main()
