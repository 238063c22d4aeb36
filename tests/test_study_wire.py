"""The study from the wire: the DHP on variable-speed drives, the VDP on its grid motor,
and the plain-language verdict on whether the DHP's advantage holds."""

from __future__ import annotations

import warnings

import polars as pl
import pytest

import dhp
from dhp import cycles, drives, study
from dhp import units as u
from dhp.study.wire import DYNAMIC, IDEAL, QUASI, verdict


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
    s = dhp.simulate(pump, dynamic.cycle, u.mpa(10), drive_dynamics=False).summary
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
    assert "its advantage" in capsys.readouterr().out
    bad = ["study", "--quasi-static", "-q", "--out", str(tmp_path / "b"), "--drives", "nope"]
    assert main(bad) == 2
    assert "neither a catalog drive" in capsys.readouterr().err
