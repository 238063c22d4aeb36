"""How much the choices the paper leaves open move the study's four means (DHP and VDP
at each load): the cycle's share of time at its lowest flow, standby periods, the relief
valve's flow force, the check valve's opening law, the switching margin, and the VDP's
displacement reference. One row per variant, pump and load."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import polars as pl

from dhp._dhp import Circuit, ControlSettings
from dhp.cycles import Cycle
from dhp.plant.score import score
from dhp.plant.simulation import simulate
from dhp.pump import DigitalPump, VariableDisplacementPump
from dhp.study.loads import load_label
from dhp.study.pumps import DHP, VDP

__all__ = ["low_flow_share", "retimed", "sensitivity", "with_standby"]

Pump = DigitalPump | VariableDisplacementPump

#: Hopsan's default jet angle of its HydraulicPressureReliefValveG, rad.
HOPSAN_JET_ANGLE = 1.17
#: Standby before and after the work in the standby variant, s.
STANDBY = 2.0


def low_flow_share(cycle: Cycle) -> float:
    """The share of a step cycle's time at its lowest positive flow."""
    positive = cycle.flows[cycle.flows > 0]
    held = np.diff(cycle.times)
    return float(held[np.isclose(cycle.flows[:-1], positive.min())].sum() / cycle.duration)


def retimed(cycle: Cycle, share: float) -> Cycle:
    """The step cycle with its lowest-flow steps stretched or shrunk so they take `share`
    of the same duration, the other steps scaled alike to fill the rest."""
    held = np.diff(cycle.times)
    positive = cycle.flows[cycle.flows > 0]
    low = np.isclose(cycle.flows[:-1], positive.min())
    total, at_low = cycle.duration, held[low].sum()
    scale = np.where(low, share * total / at_low, (1.0 - share) * total / (total - at_low))
    times = cycle.times[0] + np.concatenate([[0.0], np.cumsum(held * scale)])
    times[-1] = cycle.times[-1]
    return Cycle(
        times,
        cycle.flows,
        cycle.interpolation,
        name=f"{cycle.name}-low{share:.0%}",
        pressures=cycle.pressures,
    )


def with_standby(cycle: Cycle, seconds: float = STANDBY) -> Cycle:
    """The cycle with `seconds` of zero demand before and after it (standby, §4); a
    cycle's pressures hold their first and last values there (a load-sensing pump at
    standby holds its lowest pressure: the cycle's own standby value)."""
    times = np.concatenate([[0.0], cycle.times - cycle.times[0] + seconds])
    times = np.concatenate([times, [times[-1] + seconds]])
    flows = np.concatenate([[0.0], cycle.flows[:-1], [0.0, 0.0]])
    pressures = None
    if cycle.pressures is not None:
        p = cycle.pressures
        standby = float(p.min())
        pressures = np.concatenate([[standby], p[:-1], [standby, standby]])
    return Cycle(
        times, flows, cycle.interpolation, name=f"{cycle.name}-standby", pressures=pressures
    )


def sensitivity(
    pumps: Mapping[str, Pump],
    cycle: Cycle,
    load_pressures: Sequence[float | None],
    *,
    quasi_static: bool = False,
    control: ControlSettings | None = None,
) -> pl.DataFrame:
    """The variants (see the module docs) for the DHP and the VDP at each load: the
    four means, the shaft energy (``energy_in_j``) and the extrapolated time, SI; each
    run with the study's controller `control` (default the paper's), but where a
    variant changes it."""
    control = ControlSettings.paper() if control is None else control
    dhp, vdp = pumps[DHP], pumps[VDP]
    assert isinstance(vdp, VariableDisplacementPump)
    other = VariableDisplacementPump(
        vdp.unit,
        vdp.speed,
        vdp.tau,
        reference="compensated" if vdp.reference == "nominal" else "nominal",
    )
    share = low_flow_share(cycle) if cycle.interpolation == "step" else None
    variants: list[tuple[str, dict[str, Any], set[str]]] = [
        ("as run", {}, {DHP, VDP}),
        (
            f"relief valve with flow force (jet angle {HOPSAN_JET_ANGLE} rad, Hopsan's default)",
            {"circuit": Circuit(relief_jet_angle=HOPSAN_JET_ANGLE)},
            {DHP, VDP},
        ),
        (
            "check valve fully open 0.5 MPa above cracking, 10 cm³ outlets (dhp 0.1)",
            {"circuit": Circuit(check_opening_range=0.5e6, unit_volume=1e-5)},
            {DHP},
        ),
        (
            "no switching margin (greedy at every instant)",
            {"control": control.replace(switch_margin=0.0)},
            {DHP},
        ),
        (f"VDP displacement reference '{other.reference}'", {"pump": other}, {VDP}),
        (f"{STANDBY:g} s of standby before and after", {"cycle": with_standby(cycle)}, {DHP, VDP}),
    ]
    if share is not None:
        for target in (0.30, 0.55):
            variants.append(
                (
                    f"{100 * target:.0f} % of the time at the lowest flow "
                    f"(as run: {100 * share:.0f} %)",
                    {"cycle": retimed(cycle, target)},
                    {DHP, VDP},
                )
            )
    rows = []
    for name, change, affected in variants:
        for pump_name in (DHP, VDP):
            if pump_name not in affected:
                continue
            for load in load_pressures:
                pump = dhp if pump_name == DHP else change.get("pump", vdp)
                run_cycle = change.get("cycle", cycle)
                settings: dict[str, Any] = {"control": control}
                settings.update((k, v) for k, v in change.items() if k not in ("pump", "cycle"))
                if quasi_static:
                    s = score(pump, run_cycle, load, **settings)
                else:
                    s = simulate(pump, run_cycle, load, **settings).summary
                rows.append(
                    {
                        "variant": name,
                        "pump": pump_name,
                        "load": load_label(load),
                        "load_pressure_pa": load,
                        "mean_eta_g": s.mean_eta_g,
                        "mean_eta_system": s.mean_eta_system,
                        "useful_efficiency": s.useful_efficiency,
                        "energy_in_j": s.energy_in,
                        "extrapolated_s": s.extrapolated_time,
                    }
                )
    return pl.DataFrame(rows)
