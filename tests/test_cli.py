"""The command line: dhp maps, dhp point, dhp --version."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import polars as pl
import pytest

import dhp
from dhp import cli, synth
from dhp.cli import main


@pytest.mark.slow
def test_maps_on_the_catalog_writes_a_table_and_figures(tmp_path, capsys):
    assert main(["maps", "--out", str(tmp_path)]) == 0
    table = pl.read_csv(tmp_path / "maps.csv")
    assert table["unit"].to_list() == ["a10vo-28", "azpw-4", "azpw-5.5", "azpw-8"]
    assert table["best_eta_g"].is_between(0.6, 0.9).all()
    for name in table["unit"]:
        png = tmp_path / f"{name}-map.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "combinations.png").exists()
    assert "extrapolated" in capsys.readouterr().out


def test_maps_on_a_users_file_in_its_own_units(tmp_path, capsys):
    frame = synth.table(synth.UNITS["azpw-4"]).select(
        speed_rpm="speed_rpm",
        pressure_mpa=pl.col("pressure_bar") / 10,
        flow_m3s=pl.col("flow_lpm") / 60000,
        torque_nm="torque_nm",
    )
    path = tmp_path / "mine.csv"
    frame.write_csv(path)
    assert main(["maps", str(path), "--displacement", "4", "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "mine-map.png").exists()
    assert "mine" in capsys.readouterr().out


def test_maps_reports_a_bad_file_and_exits_2(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("speed_rpm,pressure,flow_lpm\n1000,100,5\n")
    assert main(["maps", str(path), "--displacement", "4", "--out", str(tmp_path)]) == 2
    assert "column 'pressure'" in capsys.readouterr().err


def test_point_prints_the_candidates(capsys):
    assert main(["point", "6", "10"]) == 0
    out = capsys.readouterr().out
    assert "demand 6 L/min at 10 MPa" in out
    assert out.count("feasible") == 5


def test_point_with_units_and_vdp(capsys):
    assert main(["point", "2lpm", "200bar", "--vdp", "a10vo-28"]) == 0
    assert "VDP a10vo-28" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["point", "6furlongs", "10"])


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"dhp {dhp.__version__}\n"
    run = subprocess.run(
        [sys.executable, "-m", "dhp", "--version"],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "PYTHONPATH": str(Path(dhp.__file__).parents[1])},
    )
    assert run.returncode == 0 and run.stdout == f"dhp {dhp.__version__}\n"
