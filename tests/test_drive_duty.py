"""The drive's duty (issue 28): RMS torque over the run and over the thermal time
constant, peak against the limit, time above the rated torque (IEC 60034-1's terms),
in the summary of the scorer and the plant, and in sweeps; the rating carried by the
drive."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

import dhp
from dhp import catalog, cycles, drives

LPM = 1.0 / 60_000.0
UNITS = ("azpw-4", "azpw-5.5", "azpw-8")


@pytest.fixture(scope="module")
def vfd() -> drives.Drive:
    return drives.load("im-ie3-7.5-vfd")


@pytest.fixture(scope="module")
def pump(vfd) -> dhp.DigitalPump:
    return dhp.DigitalPump([catalog.load(n) for n in UNITS], drive=vfd)


def test_a_catalog_drive_carries_its_rating_and_a_copy_replaces_parts_of_it(vfd) -> None:
    assert vfd.rated_torque == pytest.approx(7500 / (1475 * np.pi / 30))
    assert vfd.rated_speed == pytest.approx(1475 * np.pi / 30)
    assert vfd.thermal_time_constant == 1800.0  # assumed (see dhp.drives.catalog.Rating)
    hotter = vfd.with_rating(thermal_time_constant=300.0)
    assert hotter.thermal_time_constant == 300.0
    assert hotter.rated_torque == vfd.rated_torque and hotter.name == vfd.name
    assert pickle.loads(pickle.dumps(hotter)).thermal_time_constant == 300.0
    with pytest.raises(dhp.InputError, match="thermal_time_constant"):
        vfd.with_rating(thermal_time_constant=0.0)
    # Scaled, the rated torque scales with the power; the time constant is kept.
    double = drives.scaled(vfd, 2 * vfd.rated_power)
    assert double.rated_torque == pytest.approx(2 * vfd.rated_torque)
    assert double.thermal_time_constant == vfd.thermal_time_constant


def test_the_scorer_s_duty_is_the_torque_of_each_hold(pump, vfd) -> None:
    # 1 s holds the pump serves exactly (flow at the wanted pressure, load sensing, no
    # hysteresis): each hold's torque is the best point's, so the duty follows by hand.
    rng = np.random.default_rng(7)
    n = 40
    q = rng.uniform(5.0, 25.0, n) * LPM
    p = rng.uniform(5e6, 20e6, n)
    t = np.arange(n + 1, dtype=float)
    cycle = cycles.Cycle(t, np.append(q, q[-1]), pressures=np.append(p, p[-1]))
    control = dhp.ControlSettings(switch_margin=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        s = dhp.score(pump, cycle, control=control)
        points = pump.best_many(q, p)
    assert (points["status"] == "feasible").all()
    torque = points["torque"].to_numpy()
    rms = np.sqrt(np.mean(torque**2))
    assert s.drive_torque_rms == pytest.approx(rms, rel=1e-9)
    assert s.drive_torque_peak == pytest.approx(torque.max(), rel=1e-12)
    limit = vfd.torque_max(points["speed"].to_numpy())
    assert s.drive_peak_to_limit == pytest.approx((torque / limit).max(), rel=1e-12)
    assert s.drive_time_above_rated == pytest.approx(np.sum(torque > vfd.rated_torque), abs=1e-9)
    # 40 s against a 30 min window: the cycle repeated, its RMS.
    assert s.drive_torque_thermal == pytest.approx(rms, rel=1e-6)
    # A window of 5 s sees the heaviest 5 consecutive holds (wrapping round).
    short = dhp.DigitalPump(pump.units, drive=vfd.with_rating(thermal_time_constant=5.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        s5 = dhp.score(short, cycle, control=control)
    square = np.concatenate([torque, torque]) ** 2
    worst = max(np.sqrt(square[k : k + 5].mean()) for k in range(n))
    assert s5.drive_torque_thermal == pytest.approx(worst, rel=1e-9)


def test_the_paper_s_cycle_at_20_mpa_overloads_the_vfd_for_8_seconds(pump) -> None:
    # The finding: the "7.5 kW" drive spends 8 s of the 60 above its rated
    # torque (peak ~1.5x rated) although its RMS torque is within the rating.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        quasi = dhp.score(pump, cycles.paper(), 20e6)
        plant = dhp.simulate(pump, cycles.paper(), 20e6).summary
    rated = pump.drive.rated_torque
    assert quasi.drive_time_above_rated == pytest.approx(8.0, abs=0.05)
    assert quasi.drive_torque_peak / rated == pytest.approx(1.48, abs=0.02)
    assert quasi.drive_torque_rms < rated
    for s in (quasi, plant):
        assert 0.0 < s.drive_peak_to_limit <= 1.0 + 1e-9
        assert s.drive_torque_rms <= s.drive_torque_thermal * (1 + 1e-12)
    # In the plant the speed steps add acceleration torque up to the limit.
    assert plant.drive_torque_peak >= quasi.drive_torque_peak
    assert plant.drive_time_above_rated == pytest.approx(quasi.drive_time_above_rated, rel=0.1)


def test_without_a_drive_the_duty_is_the_pump_s_torque_with_nothing_to_compare(
    paper_dhp,
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        s = dhp.score(paper_dhp, cycles.paper(), 20e6)
    assert s.drive_torque_rms > 0.0
    assert s.drive_torque_thermal == s.drive_torque_rms
    assert s.drive_peak_to_limit == 0.0 and s.drive_time_above_rated == 0.0


def test_a_sweep_on_drives_reports_their_duty(vfd) -> None:
    units = [catalog.load(n) for n in UNITS]
    frame = dhp.sweep.run(
        [tuple(u.displacement for u in units)],
        cycles.paper(),
        [20e6],
        family=units,
        drives=[vfd],
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        s = dhp.score(dhp.DigitalPump(units, drive=vfd), cycles.paper(), 20e6)
    row = frame.row(0, named=True)
    assert row["drive_torque_rms_nm"] == pytest.approx(s.drive_torque_rms, rel=1e-12)
    assert row["drive_time_above_rated_s"] == pytest.approx(s.drive_time_above_rated)
    assert row["drive_peak_to_limit"] == pytest.approx(s.drive_peak_to_limit)


def test_sizing_picks_the_smallest_drive_that_meets_the_duty(paper_dhp) -> None:
    # The paper's pump at 20 MPa: below 7.5 kW the scaled VFD cannot give the torque
    # the big demands need (torque-limited time), although 4 kW would carry the heat.
    base = drives.load("im-ie3-7.5-vfd")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        result = drives.size(
            paper_dhp, cycles.paper(), 20e6, base=base, rated_powers=[11000, 4000, 7500, 5500]
        )
    assert result.drive is not None and result.drive.rated_power == pytest.approx(7500)
    table = result.table.sort("rated_power_w")
    assert table["rated_power_w"].to_list() == [4000.0, 5500.0, 7500.0, 11000.0]
    assert table["meets"].to_list() == [False, False, True, True]
    assert (table["torque_limited_s"][:2] > 0).all()
    assert table["thermal_share"][1] < 1.0  # 5.5 kW: cool enough, but limited
    # Each row is the scorer's summary on that drive.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        s = dhp.score(paper_dhp.with_drive(result.drive), cycles.paper(), 20e6)
    assert table["torque_thermal_nm"][2] == pytest.approx(s.drive_torque_thermal, rel=1e-12)
    # A margin can rule out what the rating alone allows.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        tight = drives.size(
            paper_dhp, cycles.paper(), 20e6, candidates=[result.drive], thermal_margin=0.5
        )
    assert tight.drive is None


def test_sizing_names_what_is_wrong(paper_dhp) -> None:
    base = drives.load("im-ie3-7.5-vfd")
    with pytest.raises(dhp.InputError, match="candidates: give a list of drives, or base="):
        drives.size(paper_dhp, cycles.paper(), 20e6)
    with pytest.raises(dhp.InputError, match="not both"):
        drives.size(paper_dhp, cycles.paper(), 20e6, candidates=[base], base=base)
    unrated = drives.Drive([0.0, 200.0], [0.0, 50.0], [[10.0, 20.0], [30.0, 60.0]])
    with pytest.raises(dhp.InputError, match=r"candidates\[0\]: 'drive' has no rated torque"):
        drives.size(paper_dhp, cycles.paper(), 20e6, candidates=[unrated])
    with pytest.raises(dhp.InputError, match="thermal_margin"):
        drives.size(paper_dhp, cycles.paper(), 20e6, candidates=[base], thermal_margin=0.0)
    with pytest.raises(dhp.InputError, match="cycles:"):
        drives.size(paper_dhp, [], 20e6, candidates=[base])
