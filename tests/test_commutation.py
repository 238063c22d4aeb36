"""How a commutation is carried out (issue 28): the coordinated mode (speed and valves
moved together, the speed reference ramped within the drive) against the paper's
stepped speed, and the load-sensing margin loop's setting."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

import dhp
from dhp import cycles, drives

LPM = 1.0 / 60_000.0


@pytest.fixture(scope="module")
def staircase() -> cycles.Cycle:
    """Steps up and down through the commutations of the paper's pump."""
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    return cycles.Cycle(t, np.array([3.0, 22.0, 8.0, 15.0, 15.0]) * LPM)


def run(pump: dhp.DigitalPump, cycle: cycles.Cycle, commutation: str) -> dhp.Summary:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        control = dhp.ControlSettings(commutation=commutation)
        return dhp.simulate(pump, cycle, 10e6, control=control).summary


def test_the_modes_are_named_and_the_default_coordinates_them() -> None:
    assert dhp.ControlSettings.commutations() == ["stepped", "follows_valves", "coordinated"]
    assert dhp.ControlSettings().commutation == "coordinated"
    assert dhp.ControlSettings.paper().commutation == "stepped"
    assert dhp.ControlSettings() == dhp.ControlSettings.paper().replace(commutation="coordinated")
    with pytest.raises(dhp.InputError, match="commutation: one of"):
        dhp.ControlSettings(commutation="ramped")


def test_coordinated_speed_burns_nothing_in_the_brake_of_a_vfd(gear_units, staircase) -> None:
    # The non-regenerative VFD burns what the speed loop brakes at each step down of the
    # stepped speed; the coordinated ramp is no faster than the pump's torque brakes.
    pump = dhp.DigitalPump(gear_units, drive=drives.load("im-ie3-7.5-vfd"))
    stepped, coordinated = run(pump, staircase, "stepped"), run(pump, staircase, "coordinated")
    assert stepped.energy_brake > 100.0  # J, ~1 % of the wire energy
    assert coordinated.energy_brake < 1e-3 * coordinated.energy_electrical
    for s in (stepped, coordinated):
        assert abs(s.energy_balance_error) < 1e-3
        assert abs(s.drive_balance_error) < 1e-4
    assert coordinated.shortfall <= stepped.shortfall


def test_coordinated_speed_waits_for_the_valves(paper_dhp, staircase) -> None:
    # With an ideal source the speed steps when each unit starts or stops delivering
    # (dead time plus spool travel), not at the decision: less shortfall than stepped.
    stepped, coordinated = (
        run(paper_dhp, staircase, "stepped"),
        run(paper_dhp, staircase, "coordinated"),
    )
    assert coordinated.shortfall < stepped.shortfall
    assert coordinated.commutations == stepped.commutations
    assert abs(coordinated.energy_balance_error) < 1e-3


def test_the_margin_loop_is_set_checked_and_carried() -> None:
    assert dhp.ControlSettings().margin_bandwidth == 0.0  # open: the paper's
    loop = dhp.ControlSettings(margin_bandwidth=20.0)
    assert loop.margin_bandwidth == 20.0
    assert loop.replace(margin_bandwidth=0.0) == dhp.ControlSettings()
    assert pickle.loads(pickle.dumps(loop)) == loop
    with pytest.raises(dhp.InputError, match="margin_bandwidth"):
        dhp.ControlSettings(margin_bandwidth=-1.0)
    # A sampled loop closes below 1/period.
    with pytest.raises(dhp.InputError, match=r"margin_bandwidth.*1/control_period"):
        dhp.ControlSettings(margin_bandwidth=200.0)


def test_the_margin_loop_raises_the_pressure_to_the_load_faster(paper_dhp) -> None:
    # A step of the wanted pressure 10 → 15 MPa at 2 s: the 5 L system volume charges
    # through the flow the loop adds, so 50 ms after the step the pump pressure is
    # closer to the load's than with the demand alone; both settle on it.
    t = np.array([0.0, 2.0, 4.0])
    cycle = cycles.Cycle(t, np.array([20.0, 10.0, 10.0]) * LPM, pressures=[10e6, 15e6, 15e6])
    frames = {}
    for w in (0.0, 10.0):
        result = dhp.simulate(paper_dhp, cycle, control=dhp.ControlSettings(margin_bandwidth=w))
        frames[w] = result.frame
        assert abs(result.summary.energy_balance_error) < 1e-3

    def pressure(w: float, at: float) -> float:
        f = frames[w]
        return float(f["pressure"][int(np.searchsorted(f["t"].to_numpy(), at))])

    assert pressure(10.0, 2.05) > pressure(0.0, 2.05) + 1e6
    for w in frames:
        assert pressure(w, 3.9) == pytest.approx(15e6, rel=2e-3)


def test_the_fmu_carries_the_commutation_it_was_given(paper_dhp, tmp_path) -> None:
    import json
    import zipfile

    for control in (dhp.ControlSettings(), dhp.ControlSettings.paper()):
        path = dhp.export.fmu(paper_dhp, tmp_path / "c.fmu", control=control)
        with zipfile.ZipFile(path) as z:
            spec = json.loads(z.read("resources/pump.json"))
        assert spec["defaults"]["commutation"] == control.commutation


def test_the_fmu_refuses_what_it_cannot_carry(paper_dhp, tmp_path) -> None:
    with pytest.raises(dhp.InputError, match="control:"):
        dhp.export.fmu(
            paper_dhp, tmp_path / "p.fmu", control=dhp.ControlSettings(margin_bandwidth=10.0)
        )


def test_the_shaft_outside_the_speed_range_is_flagged_and_timed(gear_units) -> None:
    # The speed loop's overshoot and sag take the shaft out of 500-1700 rpm after the
    # stepped speed's steps; the trace flags each sample, the summary times it (the two
    # agree to the sampling), an ideal source never leaves, and the coordinated ramps
    # leave it less.
    cycle = cycles.random(20.0, seed=1)
    timed = {}
    for drive in (None, "im-ie3-7.5-vfd"):
        pump = dhp.DigitalPump(gear_units, drive=drives.load(drive) if drive else None)
        for mode in ("stepped", "coordinated"):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
                control = dhp.ControlSettings(commutation=mode)
                result = dhp.simulate(pump, cycle, control=control)
            frame, s = result.frame, result.summary
            lo, hi = pump.speed_range
            w = frame["speed"].to_numpy()
            flagged = frame["speed_outside"].to_numpy()
            outside = (w < lo * (1 - 1e-9)) | (w > hi * (1 + 1e-9))
            np.testing.assert_array_equal(flagged, outside)
            assert s.speed_outside_time == pytest.approx(flagged.mean() * 20.0, abs=0.1)
            timed[drive, mode] = s.speed_outside_time
    assert timed[None, "stepped"] == 0.0 and timed[None, "coordinated"] == 0.0
    assert timed["im-ie3-7.5-vfd", "stepped"] > 0.2
    assert timed["im-ie3-7.5-vfd", "coordinated"] < 0.5 * timed["im-ie3-7.5-vfd", "stepped"]
