"""The plant with an electric drive: the shaft's dynamics (inertia, the drive's speed loop
and torque limit) and the energy from the wire.

Conservation is checked on both sides of the shaft: hydraulically, shaft = pump losses +
valve losses + relief + Δ stored (as without a drive); electrically, drawn − burnt in the
brake resistor = shaft + drive loss + Δ kinetic. With the ideal source the drive's loss is
the only difference from the run without a drive.
"""

from __future__ import annotations

import numpy as np
import pytest

import dhp
from dhp import catalog, cycles, drives
from dhp import units as u


@pytest.fixture(scope="module")
def pump() -> dhp.DigitalPump:
    units = [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    return dhp.DigitalPump(units, drive=drives.load("im-ie3-7.5-vfd"))


@pytest.fixture(scope="module")
def runs(pump):
    cycle = cycles.paper()
    return {
        "dynamic": dhp.simulate(pump, cycle, u.mpa(10)),
        "ideal": dhp.simulate(pump, cycle, u.mpa(10), drive_dynamics=False),
        "bare": dhp.simulate(dhp.DigitalPump(pump.units), cycle, u.mpa(10)),
    }


@pytest.mark.parametrize("kind", ["dynamic", "ideal"])
def test_both_balances_close(runs, kind):
    s = runs[kind].summary
    assert abs(s.energy_balance_error) < 1e-4
    assert abs(s.drive_balance_error) < 1e-5
    assert s.energy_drive_loss > 0.05 * s.energy_in  # a 7.5 kW drive at part load
    assert s.wire_to_oil_efficiency == pytest.approx(s.energy_out / s.energy_electrical)
    frame = runs[kind].frame
    assert (frame["power_electrical"] >= frame["power_in"] - 1e-6).all() or kind == "dynamic"


def test_the_ideal_source_adds_only_the_drives_loss(runs):
    ideal, bare = runs["ideal"].summary, runs["bare"].summary
    assert ideal.energy_kinetic_change == 0 and ideal.energy_brake == 0
    # The drive moves some choices (its losses favour other speeds), not the shaft
    # energy by much.
    assert ideal.energy_in == pytest.approx(bare.energy_in, rel=0.01)
    assert ideal.energy_electrical == pytest.approx(ideal.energy_in + ideal.energy_drive_loss)
    assert (
        bare.energy_electrical == bare.energy_in
        and bare.wire_to_oil_efficiency == pytest.approx(bare.cycle_efficiency)
    )


def test_the_shaft_speed_moves_at_the_drives_pace(runs, pump):
    # An ideal source jumps between commanded speeds; the drive's shaft changes speed at
    # most at (T_max + T_pump)/J (braking at the limit against the pump's torque).
    drive = pump.drive
    assert drive is not None
    frame = runs["dynamic"].frame
    pump_torque = (frame["power_in"] / frame["speed"]).max()
    peak_acceleration = (max(drive.limit_torques) + pump_torque) / (drive.inertia + 0.002)
    dynamic = np.diff(frame["speed"].to_numpy()) / 0.01
    assert np.abs(dynamic).max() <= peak_acceleration * 1.001
    jumps = np.abs(np.diff(runs["ideal"].frame["speed"].to_numpy())) / 0.01
    assert jumps.max() > peak_acceleration
    # The cycle's energy barely moves with the dynamics (a few kinetic joules a step).
    d, i = runs["dynamic"].summary, runs["ideal"].summary
    assert d.energy_electrical == pytest.approx(i.energy_electrical, rel=0.02)


def test_a_weak_drive_holds_the_speed_back_and_the_flow_falls_short(pump):
    drive = pump.drive
    assert drive is not None
    weak = drives.Drive(
        drive.speed_nodes,
        drive.torque_nodes,
        drive.loss_table,
        torque_limit=12.0,
        inertia=drive.inertia,
        name="weak",
    )
    # 8 → 20 L/min at 10 MPa needs ~10 N·m more torque than the load: the limit leaves
    # little to accelerate with, so the speed (and flow) lag the command.
    cycle = cycles.Cycle(
        np.array([0.0, 0.5, 1.5]), u.lpm(np.array([8.0, 20.0, 20.0])), interpolation="step"
    )
    strong = dhp.simulate(pump, cycle, u.mpa(10)).summary
    slow = dhp.simulate(dhp.DigitalPump(pump.units, drive=weak), cycle, u.mpa(10)).summary
    assert slow.shortfall > strong.shortfall
    assert abs(slow.drive_balance_error) < 1e-5


def test_the_variable_pump_on_its_motor_counts_the_motors_loss():
    drive = drives.load("im-ie3-7.5-vfd")
    vdp = dhp.VariableDisplacementPump(catalog.load("a10vo-28"), drive=drive)
    s = dhp.simulate(vdp, cycles.paper(), u.mpa(10)).summary
    assert s.energy_electrical > s.energy_in
    assert abs(s.drive_balance_error) < 1e-9
    quasi = dhp.score(vdp, cycles.paper(), u.mpa(10))
    assert quasi.energy_electrical == pytest.approx(s.energy_electrical, rel=0.03)


def test_the_options_are_checked():
    drive = drives.load("im-ie3-7.5-vfd")
    # The shaft's dynamics are the machine's: the pump's inertia, the drive's speed loop.
    with pytest.raises(dhp.InputError, match=r"^inertia: "):
        dhp.DigitalPump([catalog.load("azpw-4")], drive=drive, inertia=-1.0)
    with pytest.raises(dhp.InputError, match=r"^speed_bandwidth: "):
        drive.with_speed_bandwidth(0.0)
    pump = dhp.DigitalPump([catalog.load("azpw-4")], drive=drive)
    with pytest.raises(dhp.InputError, match="motor_tau"):
        dhp.simulate(pump, cycles.paper(), u.mpa(10), motor_tau=0.05)
