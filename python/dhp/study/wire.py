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

Each row also carries the drive's duty (IEC 60034-1's notions, the summary's figures):
its thermal torque (the largest RMS torque over its thermal time constant, the cycle
repeated) against its rated torque, the peak torque against its limit, the time above
rated torque and, for the digital pump in the plant, the time outside its speed range;
:func:`duty` says it in a sentence per row.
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

__all__ = ["DHP_DRIVES", "VDP_MOTOR", "VDP_VFD", "duty", "verdict", "wire_to_oil"]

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
    the drive's rated torque; then the drive's duty: its rated torque
    (``drive_rated_torque_nm``) and thermal time constant (``thermal_time_constant_s``),
    the summary's ``drive_torque_thermal`` (``drive_torque_thermal_nm``) and its share
    of the rated torque (``thermal_share``), ``drive_peak_to_limit``,
    ``drive_time_above_rated`` (``drive_time_above_rated_s``; null, as the share,
    without a rated torque), ``speed_outside_time`` (``speed_outside_s``; the digital
    pump in the plant only, else null) and the run's ``duration_s``. Every run under
    `control` (a :class:`dhp.ControlSettings`; default the core's); a load of None is
    the load-sensing load of `load_sensing`."""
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
        # The drive's duty (the summary's figures; see :func:`duty`).
        "drive_rated_torque_nm": rated,
        "thermal_time_constant_s": case.drive.thermal_time_constant,
        "drive_torque_thermal_nm": s.drive_torque_thermal,
        "thermal_share": s.drive_torque_thermal / rated if rated else None,
        "drive_peak_to_limit": s.drive_peak_to_limit,
        "drive_time_above_rated_s": s.drive_time_above_rated if rated else None,
        # Only the digital pump has a speed range; quasi-statically the speed is the
        # controller's, never outside it.
        "speed_outside_s": (
            s.speed_outside_time
            if case.model != QUASI and isinstance(case.machine, DigitalPump)
            else None
        ),
        "duration_s": s.duration,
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


#: A peak torque within this share of the limit has reached it (the speed loop and the
#: search hold the torque at the limit: their peaks are 1 to rounding); an ideal speed
#: source is not held to it, so its peak can pass it.
AT_LIMIT = (0.999, 1.001)


def duty(wire: pl.DataFrame) -> list[str]:
    """One plain sentence per row of :func:`wire_to_oil`'s frame (per load, pump, drive
    and model): does the drive carry the cycle thermally (its thermal torque, the
    largest RMS torque over its thermal time constant with the cycle repeated, within
    its rated torque), how long it runs above its rated torque, and does it run into its
    torque limit; for the digital pump in the plant, the time its shaft spends outside
    the speed range. The IEC 60034-1 duty notions, from the summaries' figures."""
    lines = []
    for row in wire.iter_rows(named=True):
        what = f"At {row['load']}, the {row['pump']} on the {row['drive']} ({row['model']})"
        share, tau = row["thermal_share"], row["thermal_time_constant_s"]
        if share is None:
            heat = (
                f"RMS torque {row['drive_torque_thermal_nm']:.1f} N·m; no rated torque "
                "given, so its heating is not checked"
            )
        else:
            over = (
                f"its {_duration(tau)} thermal time constant"
                if tau is not None
                else "the run (no thermal time constant given)"
            )
            carries = (
                "it carries the cycle thermally"
                if share <= 1
                else "beyond its rating, it would overheat on this cycle"
            )
            heat = f"RMS torque {share:.2f} of rated over {over}: {carries}"
            above = row["drive_time_above_rated_s"]
            heat += f"; above rated torque {above:.1f} s of {row['duration_s']:g}"
        peak = row["drive_peak_to_limit"]
        if peak < AT_LIMIT[0]:
            reach = "it stays below it"
        elif peak <= AT_LIMIT[1]:
            reach = "it runs into it"
        else:
            reach = "more than it can give (an ideal source is not held to the limit)"
        sentence = f"{what}: {heat}; peak {peak:.2f} of its torque limit: {reach}"
        if row["speed_outside_s"] is not None:
            sentence += f"; outside the speed range {row['speed_outside_s']:.2f} s"
        lines.append(sentence + ".")
    return lines


def _duration(seconds: float) -> str:
    """``"30 min"``, ``"45 s"``."""
    return f"{seconds / 60:g} min" if seconds >= 60 else f"{seconds:g} s"


def _signed(share: float) -> str:
    """``"4.1 % less"`` / ``"2.0 % more"``."""
    return f"{100 * abs(share):.1f} % {'less' if share < 0 else 'more'}"
