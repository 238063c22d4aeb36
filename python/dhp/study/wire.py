"""Wire to oil in the study: the digital pump on each variable-speed drive and the
variable-displacement pump on its fixed-speed motor, over the study's cycle at each
load, and whether the DHP's advantage at the shaft survives from the wire.

Rows (one per pump, drive, model and load):

- **DHP** on each variable-speed drive (default: the catalog's IE3 induction motor on a
  VFD and the permanent-magnet servo on its inverter), with the shaft's dynamics
  (inertia, the drive's speed loop and torque limit: :func:`dhp.simulate`'s default) and
  with an ideal speed source counting only the drive's losses: the motor dynamics'
  influence is the difference.
- **VDP** on its fixed-speed motor: the 6-pole IE3 induction motor on the grid, which
  turns the pump at its own slip speed (~970 rpm, near the paper's 1050), and on the
  VFD held at the study's VDP speed (the same pump speed as the shaft-only rows, so the
  drive's effect shows alone).

Quasi-statically (:func:`dhp.score`) the dynamics are not modelled and each pump has
one row per drive.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import polars as pl

from dhp._dhp import ControlSettings, LoadSensing
from dhp.cycles import Cycle
from dhp.drives import Drive, load
from dhp.plant.score import score
from dhp.plant.simulation import simulate
from dhp.plant.summary import Summary
from dhp.pump import DigitalPump, VariableDisplacementPump
from dhp.study.loads import load_label
from dhp.units import to_rpm

__all__ = ["DHP_DRIVES", "VDP_MOTOR", "VDP_VFD", "verdict", "wire_to_oil"]

#: The digital pump's variable-speed drives (catalog names).
DHP_DRIVES = ("im-ie3-7.5-vfd", "pm-servo-7-inverter")
#: The variable-displacement pump's motor on the grid, and the VFD that holds it at the
#: study's speed.
VDP_MOTOR = "im-ie3-7.5-6p-grid"
VDP_VFD = "im-ie3-7.5-vfd"

DYNAMIC, IDEAL, QUASI = "shaft dynamics", "ideal speed source", "quasi-static"


@dataclass(frozen=True)
class _Case:
    pump: str
    drive: Drive
    model: str
    machine: DigitalPump | VariableDisplacementPump


def wire_to_oil(
    dhp_pump: DigitalPump,
    vdp_pump: VariableDisplacementPump,
    cycle: Cycle,
    load_pressures: Sequence[float | None],
    *,
    drives: Sequence[Drive] | None = None,
    vdp_motor: Drive | None = None,
    quasi_static: bool = False,
    control: ControlSettings | None = None,
    load_sensing: LoadSensing | None = None,
) -> pl.DataFrame:
    """One row per pump, drive, model and load: electrical and shaft energy (J), the
    drive's loss and braking, the fixed-speed pump's speed (rad/s), wire-to-oil, drive
    and cycle efficiency, shortfall, commutations and the mean drive torque as a share of
    the drive's rated torque. Every run under `control` (a :class:`dhp.ControlSettings`;
    default the core's); a load of None is the load-sensing load of `load_sensing`."""
    drives = [load(name) for name in DHP_DRIVES] if drives is None else list(drives)
    motor = load(VDP_MOTOR) if vdp_motor is None else vdp_motor
    cases: list[_Case] = []
    for drive in drives:
        wired = DigitalPump(
            dhp_pump.units,
            dhp_pump.speed_range,
            dhp_pump.standby_speed,
            dhp_pump.speeds,
            dhp_pump.vent_pressure,
            drive=drive,
        )
        models = (QUASI,) if quasi_static else (DYNAMIC, IDEAL)
        cases += [_Case("DHP", drive, model, wired) for model in models]
    model = QUASI if quasi_static else DYNAMIC
    grid_speed = motor.rated_speed if motor.rated_speed is not None else vdp_pump.speed
    for drive, speed in ((motor, grid_speed), (load(VDP_VFD), vdp_pump.speed)):
        on_motor = VariableDisplacementPump(
            vdp_pump.unit, speed, vdp_pump.tau, vdp_pump.reference, drive=drive
        )
        cases.append(_Case("VDP", drive, model, on_motor))
    rows = []
    for pressure in load_pressures:
        label = load_label(pressure)
        sensing = load_sensing if pressure is None else None
        for case in cases:
            if case.model == QUASI:
                s, torque = (
                    score(case.machine, cycle, pressure, control=control, load_sensing=sensing),
                    None,
                )
            else:
                dynamic = case.model == DYNAMIC
                run = simulate(
                    case.machine,
                    cycle,
                    pressure,
                    control=control,
                    load_sensing=sensing,
                    drive_dynamics=dynamic,
                )
                s, torque = run.summary, _mean_torque(run.frame)
            rows.append(_row(case, label, s, torque))
    return pl.DataFrame(rows, infer_schema_length=None)


def _mean_torque(frame: pl.DataFrame) -> float:
    """Time mean of the pump's shaft torque while it runs, N·m."""
    speed, power = frame["speed"].to_numpy(), frame["power_in"].to_numpy()
    running = speed > 0
    return float(np.mean(power[running] / speed[running])) if running.any() else 0.0


def _row(case: _Case, load_label: str, s: Summary, torque: float | None) -> dict[str, object]:
    rated = case.drive.rated_torque
    return {
        "pump": case.pump,
        "drive": case.drive.name,
        "model": case.model,
        "load": load_label,
        "speed_rad_s": (
            case.machine.speed if isinstance(case.machine, VariableDisplacementPump) else None
        ),
        "energy_electrical_j": s.energy_electrical,
        "energy_in_j": s.energy_in,
        "energy_drive_loss_j": s.energy_drive_loss,
        "energy_brake_j": s.energy_brake,
        "energy_useful_j": s.energy_useful,
        "wire_to_oil_efficiency": s.wire_to_oil_efficiency,
        "useful_wire_efficiency": (
            s.energy_useful / s.energy_electrical if s.energy_electrical > 0 else 0.0
        ),
        "drive_efficiency": s.drive_efficiency,
        "cycle_efficiency": s.cycle_efficiency,
        "shortfall": s.shortfall,
        "commutations": s.commutations,
        "mean_torque_share": None if torque is None or not rated else torque / rated,
        "drive_balance_error": s.drive_balance_error,
    }


def verdict(wire: pl.DataFrame, table: pl.DataFrame) -> list[str]:
    """Plain sentences, per load: does the DHP's advantage at the shaft hold from the
    wire, and why. `wire` is :func:`wire_to_oil`'s frame and `table` the study's main
    table (the pumps on ideal sources), both SI; the sentences say rpm and kJ.

    The pumps deliver slightly different volumes (the VDP's uncompensated reference
    falls short), so they are compared per unit of useful hydraulic energy: electrical
    (or shaft) energy over ∫p·min(q, q_demand) dt."""
    if wire.height == 0:
        return []
    lines = []
    for label in wire["load"].unique(maintain_order=True):
        at = wire.filter(pl.col("load") == label)
        dhp_rows = at.filter((pl.col("pump") == "DHP") & (pl.col("model") != IDEAL))
        vdp_rows = at.filter(pl.col("pump") == "VDP")
        if not (dhp_rows.height and vdp_rows.height):
            continue
        best = dhp_rows.sort("useful_wire_efficiency", descending=True).row(0, named=True)
        grid = vdp_rows.row(0, named=True)
        gap_wire = grid["useful_wire_efficiency"] / best["useful_wire_efficiency"] - 1
        each = ", ".join(
            f"the {r['pump']} on the {r['drive']}"
            + ("" if r["speed_rad_s"] is None else f" at {to_rpm(r['speed_rad_s']):.0f} rpm")
            + f" {r['useful_wire_efficiency']:.3f}"
            for r in pl.concat([dhp_rows, vdp_rows]).iter_rows(named=True)
        )
        sentence = (
            f"At {label}, useful hydraulic energy per electrical energy: {each}. The DHP on "
            f"the {best['drive']} draws {_signed(gap_wire)} per useful joule than the VDP on "
            f"its grid motor."
        )
        shaft = table.filter(pl.col("load") == label)
        shaft_dhp = shaft.filter(pl.col("pump").str.starts_with("DHP (variable"))
        shaft_vdp = shaft.filter(pl.col("pump") == "VDP")
        if shaft_dhp.height and shaft_vdp.height:
            eta_dhp = float(shaft_dhp["useful_efficiency"][0])
            eta_vdp = float(shaft_vdp["useful_efficiency"][0])
            gap_shaft = eta_vdp / eta_dhp - 1
            if gap_shaft < 0 and gap_wire < 0:
                held = "holds" + (" and widens" if gap_wire <= gap_shaft else ", narrower")
            elif gap_shaft < 0:
                held = "does not survive: it reverses"
            elif gap_wire < 0:
                held = "appears only from the wire"
            else:
                held = "is absent, at the shaft and from the wire"
            sentence += (
                f" At the shaft (ideal sources, the VDP at the study's speed) it used "
                f"{_signed(gap_shaft)} per useful joule: its advantage {held}."
            )
        lost, lost_grid = 1 - best["drive_efficiency"], 1 - grid["drive_efficiency"]
        why = (
            f" The DHP's drive loses {100 * lost:.1f} % of what it draws, the VDP's grid motor "
            f"{100 * lost_grid:.1f} %"
        )
        if lost > lost_grid:
            why += (
                ": the variable-speed drive costs more, running at varying, often low "
                "speed and part torque where the fixed losses (magnetising, iron, the "
                "inverter's standby) weigh most"
            )
        else:
            why += ": the fixed-speed motor costs more, turning at its rated speed"
            if grid["mean_torque_share"] is not None:
                why += f" at {100 * grid['mean_torque_share']:.0f} % of its rated torque"
            why += " on average, where its no-load losses weigh"
        why += "."
        at_speed = vdp_rows.filter(pl.col("drive") != grid["drive"])
        if at_speed.height and grid["speed_rad_s"] is not None:
            vfd = at_speed.row(0, named=True)
            grid_rpm, vfd_rpm = to_rpm(grid["speed_rad_s"]), to_rpm(vfd["speed_rad_s"])
            why += (
                f" The grid motor also sets the VDP's speed ({grid_rpm:.0f} rpm "
                f"against {vfd_rpm:.0f}), which moves its hydraulic efficiency: "
                f"at {vfd_rpm:.0f} rpm on the {vfd['drive']} it would reach "
                f"{vfd['useful_wire_efficiency']:.3f}."
            )
        lines.append(sentence + why)
        ideal = at.filter((pl.col("pump") == "DHP") & (pl.col("model") == IDEAL))
        dynamic = at.filter((pl.col("pump") == "DHP") & (pl.col("model") == DYNAMIC))
        for row in dynamic.iter_rows(named=True):
            same = ideal.filter(pl.col("drive") == row["drive"])
            if same.height:
                moved = row["energy_electrical_j"] / same["energy_electrical_j"][0] - 1
                lines.append(
                    f"At {label}, the {row['drive']}'s dynamics (inertia, speed loop, torque "
                    f"limit) change the DHP's electrical energy by {_signed(moved)} than an "
                    f"ideal speed source (braking burnt {row['energy_brake_j'] / 1e3:.2f} kJ; "
                    f"shortfall {100 * row['shortfall']:.2f} % against "
                    f"{100 * same['shortfall'][0]:.2f} %)."
                )
    return lines


def _signed(share: float) -> str:
    """``"4.1 % less"`` / ``"2.0 % more"``."""
    return f"{100 * abs(share):.1f} % {'less' if share < 0 else 'more'}"
