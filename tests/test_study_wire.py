"""The study from the wire: the DHP on variable-speed drives, the VDP on its grid motor,
and the plain-language verdict on whether the DHP's advantage holds."""

from __future__ import annotations

import warnings

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import cycles, drives, study
from dhp import units as u
from dhp.study.wire import DYNAMIC, IDEAL, QUASI, duty, verdict

#: The study runs the paper's controller.
PAPER = dhp.ControlSettings.paper()


@pytest.fixture(scope="module")
def dynamic() -> study.StudyResult:
    return study.run(load_pressures=(u.mpa(10),), with_sensitivity=False, with_policies=False)


def test_the_rows_cover_each_drive_model_and_load(dynamic):
    wire = dynamic.wire
    dhp_rows = wire.filter(pl.col("pump") == "DHP")
    assert set(dhp_rows["drive"]) == {"im-ie3-7.5-vfd", "pm-servo-7-inverter"}
    assert set(dhp_rows["model"]) == {DYNAMIC, IDEAL}
    vdp_rows = wire.filter(pl.col("pump") == "VDP")
    assert vdp_rows["drive"].to_list() == ["im-ie3-7.5-6p-grid", "im-ie3-7.5-vfd"]
    # The grid motor turns the VDP at its own speed; the VFD holds the study's.
    grid_speed = drives.load("im-ie3-7.5-6p-grid").rated_speed
    assert vdp_rows["speed_rad_s"][0] == grid_speed
    assert vdp_rows["speed_rad_s"][1] == pytest.approx(u.rpm(1050.0))
    for row in wire.iter_rows(named=True):
        assert abs(row["drive_balance_error"]) < 1e-5
        assert row["energy_electrical_j"] > row["energy_in_j"]
        assert row["useful_wire_efficiency"] <= row["wire_to_oil_efficiency"] + 1e-12


def test_the_ideal_source_row_is_the_shaft_run_plus_the_drives_loss(dynamic):
    row = dynamic.wire.filter(
        (pl.col("model") == IDEAL) & (pl.col("drive") == "im-ie3-7.5-vfd")
    ).row(0, named=True)
    units = dynamic.pumps[study.DHP].units  # type: ignore[union-attr]
    pump = dhp.DigitalPump(units, drive=drives.load("im-ie3-7.5-vfd"))
    s = dhp.simulate(pump, dynamic.cycle, u.mpa(10), control=PAPER, drive_dynamics=False).summary
    assert row["energy_electrical_j"] == pytest.approx(s.energy_electrical)
    assert row["energy_drive_loss_j"] == pytest.approx(s.energy_electrical - s.energy_in, rel=1e-9)


def test_the_verdict_says_whether_the_advantage_holds_and_why(dynamic):
    lines = verdict(dynamic.wire, dynamic.table)
    first = lines[0]
    assert first.startswith("At 10 MPa, useful hydraulic energy per electrical energy")
    assert "its advantage" in first and "per useful joule" in first
    assert "loses" in first  # the cause: each drive's share of losses
    # One line per drive on the dynamics' influence.
    assert sum("dynamics" in line for line in lines) == 2


def test_the_report_has_the_wire_section(dynamic, tmp_path):
    written = {p.name for p in study.write(dynamic, tmp_path)}
    assert "wire_to_oil.csv" in written
    report = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "From the wire" in report and "its advantage" in report
    assert pl.read_csv(tmp_path / "wire_to_oil.csv").height == dynamic.wire.height


def test_quasi_static_and_a_cycle_with_pressures():
    quick = study.run(quasi_static=True, with_sensitivity=False, with_policies=False)
    assert set(quick.wire["model"]) == {QUASI}
    assert set(quick.wire["load"]) == {"10 MPa", "20 MPa"}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        sensing = study.run(
            cycle=cycles.random(6.0, seed=3),
            quasi_static=True,
            with_sensitivity=False,
            with_policies=False,
        )
    assert set(sensing.wire["load"]) == {"load sensing"}
    assert verdict(sensing.wire, sensing.table)


def test_drives_are_chosen_or_left_out():
    servo = drives.load("pm-servo-7-inverter")
    only = study.run(quasi_static=True, with_sensitivity=False, with_policies=False, drives=[servo])
    assert set(only.wire.filter(pl.col("pump") == "DHP")["drive"]) == {servo.name}
    none = study.run(
        quasi_static=True, with_sensitivity=False, with_policies=False, with_drives=False
    )
    assert none.wire.height == 0


def test_the_cli_takes_drives_by_name_or_file(tmp_path, capsys):
    from dhp.cli import main

    code = main(
        [
            "study",
            "--quasi-static",
            "-q",
            "--out",
            str(tmp_path / "a"),
            "--drives",
            "pm-servo-7-inverter",
            "--vdp-motor",
            str(drives.path("im-ie3-7.5-6p-grid")),
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "its advantage" in out
    assert "the DHP on the pm-servo-7-inverter (quasi-static): RMS torque" in out
    bad = ["study", "--quasi-static", "-q", "--out", str(tmp_path / "b"), "--drives", "nope"]
    assert main(bad) == 2
    assert "neither a catalog drive" in capsys.readouterr().err


# --- the drive's duty (issue 28) -----------------------------------------------------

DUTY = (
    "drive_rated_torque_nm",
    "thermal_time_constant_s",
    "drive_torque_thermal_nm",
    "thermal_share",
    "drive_peak_to_limit",
    "drive_time_above_rated_s",
    "speed_outside_s",
    "duration_s",
)


def test_the_duty_columns_are_the_summaries_figures(dynamic):
    vfd = drives.load("im-ie3-7.5-vfd")
    units = dynamic.pumps[study.DHP].units  # type: ignore[union-attr]
    pump = dhp.DigitalPump(units, drive=vfd)
    for model, drive_dynamics in ((DYNAMIC, True), (IDEAL, False)):
        row = dynamic.wire.filter((pl.col("model") == model) & (pl.col("drive") == vfd.name))
        row_ = row.row(0, named=True)
        s = dhp.simulate(
            pump, dynamic.cycle, u.mpa(10), control=PAPER, drive_dynamics=drive_dynamics
        ).summary
        assert row_["drive_torque_thermal_nm"] == pytest.approx(s.drive_torque_thermal, rel=1e-9)
        assert row_["drive_peak_to_limit"] == pytest.approx(s.drive_peak_to_limit, rel=1e-9)
        assert row_["drive_time_above_rated_s"] == pytest.approx(
            s.drive_time_above_rated, rel=1e-9, abs=1e-12
        )
        assert row_["speed_outside_s"] == pytest.approx(s.speed_outside_time, abs=1e-12)
        assert row_["duration_s"] == s.duration
    # The dynamics' peak is held at the limit; the ideal source's is not.
    vfd_rows = dynamic.wire.filter(pl.col("drive") == vfd.name)
    assert vfd_rows.filter(pl.col("model") == DYNAMIC)["drive_peak_to_limit"].max() == (
        pytest.approx(1.0, abs=1e-3)
    )


def test_the_shares_are_thermal_over_rated_and_the_speed_range_is_the_dhp_s(dynamic):
    wire = dynamic.wire
    assert wire.columns[-len(DUTY) :] == list(DUTY)
    for row in wire.iter_rows(named=True):
        drive = drives.load(row["drive"])
        assert row["drive_rated_torque_nm"] == drive.rated_torque
        assert row["thermal_time_constant_s"] == drive.thermal_time_constant
        assert row["thermal_share"] == row["drive_torque_thermal_nm"] / drive.rated_torque
        assert 0 < row["thermal_share"] < 1.5
        assert 0 <= row["drive_time_above_rated_s"] <= row["duration_s"]
        # Only the digital pump has a speed range.
        assert (row["speed_outside_s"] is None) == (row["pump"] == "VDP")
    # The display frame keeps them (N·m, s and shares are shown as they are).
    shown = study.in_display_units(wire)
    assert shown.select(DUTY).equals(wire.select(DUTY))


def test_one_duty_sentence_per_row_says_heat_and_limit(dynamic, tmp_path):
    lines = duty(dynamic.wire)
    assert len(lines) == dynamic.wire.height
    for line, row in zip(lines, dynamic.wire.iter_rows(named=True), strict=True):
        tau = row["thermal_time_constant_s"] / 60
        assert line.startswith(f"At 10 MPa, the {row['pump']} on the {row['drive']}")
        assert (
            f"RMS torque {row['thermal_share']:.2f} of rated over its {tau:g} min thermal "
            "time constant: it carries the cycle thermally" in line
        )
        assert f"above rated torque {row['drive_time_above_rated_s']:.1f} s of 60;" in line
        assert f"peak {row['drive_peak_to_limit']:.2f} of its torque limit" in line
        peak = row["drive_peak_to_limit"]
        assert ("it runs into it" in line) == (0.999 <= peak <= 1.001)
        assert ("it stays below it" in line) == (peak < 0.999)
        assert ("outside the speed range" in line) == (row["pump"] == "DHP")
    study.write(dynamic, tmp_path)
    for name in ("results.md", "report.html"):
        text = (tmp_path / name).read_text(encoding="utf-8")
        assert "The drives' duty" in text
        assert all(line in text for line in lines)
    csv = pl.read_csv(tmp_path / "wire_to_oil.csv")
    assert csv.select(DUTY[:-2]).equals(dynamic.wire.select(DUTY[:-2]), null_equal=True)


def test_the_duty_without_a_rating_and_quasi_statically():
    flat = drives.Drive(
        [0.0, 200.0], [0.0, 100.0], np.full((2, 2), 100.0), torque_limit=100.0, name="flat"
    )
    rated = flat.with_rating(rated_torque=20.0).renamed("rated")
    quick = study.run(
        quasi_static=True, with_sensitivity=False, with_policies=False, drives=[flat, rated]
    )
    wire = quick.wire.filter(pl.col("pump") == "DHP")
    assert wire["speed_outside_s"].null_count() == wire.height  # not modelled
    bare = wire.filter(pl.col("drive") == "flat").row(0, named=True)
    assert bare["thermal_share"] is None and bare["drive_time_above_rated_s"] is None
    lines = duty(wire)
    assert "no rated torque given, so its heating is not checked" in lines[0]
    hot = wire.filter((pl.col("drive") == "rated") & (pl.col("load") == "20 MPa"))
    hot_ = hot.row(0, named=True)
    assert hot_["thermal_share"] == hot_["drive_torque_thermal_nm"] / 20.0 > 1
    (line,) = duty(hot)
    assert "over the run (no thermal time constant given): beyond its rating" in line
    assert "outside the speed range" not in line
