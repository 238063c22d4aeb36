"""Outside the data (issue 14): nothing beyond a map's data is silent. Points there
are flagged, runs that rely on them warn (an error under the warnings filter), pressures
far beyond are refused naming the argument (on the command line too), and speeds given
in rpm or outside the range are refused.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dhp
from dhp import catalog, cli
from dhp import units as u
from tests.commands import one_line
from tests.conftest import constant


def test_points_beyond_the_data_are_flagged_in_frames_and_points(paper_dhp, paper_vdp):
    q = u.lpm(10.0)
    frame = paper_dhp.best_many(np.full(4, q), np.array([5e6, 20e6, 30e6, 45e6]))
    assert frame["extrapolated"].to_list() == [False, False, True, True]
    assert not paper_dhp.best(q, 20e6).extrapolated
    assert paper_dhp.best(q, 30e6).extrapolated
    # The VDP's map stops at 28 MPa; it has no data below 5 % efficiency at small ε.
    assert not paper_vdp.best(q, 20e6).extrapolated
    assert paper_vdp.best(q, 40e6).extrapolated


@pytest.mark.parametrize("how", ["simulate", "score"])
def test_runs_that_rely_on_extrapolation_warn_and_the_filter_makes_it_an_error(paper_dhp, how):
    run = dhp.simulate if how == "simulate" else dhp.score
    cycle = constant(u.lpm(10.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        inside = run(paper_dhp, cycle, 20e6)
    summary = inside.summary if how == "simulate" else inside
    assert summary.extrapolated_time == 0.0
    with pytest.warns(dhp.ExtrapolationWarning, match="beyond their data"):
        beyond = run(paper_dhp, cycle, 30e6)
    summary = beyond.summary if how == "simulate" else beyond
    assert summary.extrapolated_time == pytest.approx(2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", dhp.ExtrapolationWarning)
        with pytest.raises(dhp.ExtrapolationWarning):
            run(paper_dhp, cycle, 30e6)


@pytest.mark.parametrize("pressure", [60e6, 250e6, 1e9, 1e10])
def test_pressures_far_beyond_the_data_are_errors_naming_the_argument(
    paper_dhp, paper_vdp, pressure
):
    q = u.lpm(10.0)
    for pump in (paper_dhp, paper_vdp):
        with pytest.raises(dhp.InputError, match=r"^p: .*maps' data, which reach"):
            pump.best(q, pressure)
        with pytest.raises(dhp.InputError, match=r"^p\[1\]: "):
            pump.best_many(np.array([q, q]), np.array([10e6, pressure]))
        for run in (dhp.simulate, dhp.score):
            with pytest.raises(dhp.InputError, match=r"^load_pressure: "):
                run(pump, constant(q), pressure)
    with pytest.raises(dhp.InputError, match=r"^p: "):
        paper_dhp.evaluate((0,), u.rpm(1000), pressure)


def test_speeds_given_in_rpm_and_standby_outside_the_range_are_refused(gear_units):
    with pytest.raises(dhp.InputError, match=r"^speed_min: .*rpm"):
        dhp.DigitalPump(gear_units, speed_range=(500.0, 1700.0), standby_speed=1000.0)
    with pytest.raises(dhp.InputError, match=r"^speed_max: "):
        dhp.DigitalPump(gear_units, speed_range=(u.rpm(500), u.rpm(9000)))
    with pytest.raises(dhp.InputError, match=r"^standby_speed: "):
        dhp.DigitalPump(gear_units, standby_speed=u.rpm(2500))
    with pytest.raises(dhp.InputError, match=r"^speeds\[1\]: "):
        dhp.DigitalPump(gear_units, speeds=[u.rpm(900), 1500.0])
    with pytest.raises(dhp.InputError, match=r"^speed: "):
        dhp.VariableDisplacementPump(catalog.load("a10vo-28"), speed=1050.0)
    # Just past the data (within twice it) is allowed, and flagged.
    fast = dhp.DigitalPump(gear_units, speed_range=(u.rpm(500), u.rpm(2400)))
    top = fast.best(0.99 * fast.flow_range(10e6)[1], 10e6)
    assert top.extrapolated and top.speed > u.rpm(2000)


# --- as the command line sees them -------------------------------------------------


@pytest.mark.parametrize("pressure", ["250", "2500bar", "1e10pa", "60mpa"])
def test_point_far_beyond_the_data_is_one_line_naming_the_pressure(capsys, pressure):
    assert cli.main(["point", "10", pressure]) == 2
    line = one_line(capsys.readouterr().err, "dhp point: p: ")
    assert "maps' data" in line


def test_study_with_bar_given_as_mpa_is_refused_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "study"
    assert cli.main(["study", "--quasi-static", "-q", "--pressures", "250", "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err, "dhp study: load_pressure: ")
    assert "250" in line and "bar" in line
    assert not out.exists()
