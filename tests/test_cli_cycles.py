"""The command line on real cycles (issue 15): ``dhp study --cycle`` with a pressure
column, sweep configs with several weighted cycles and designs sized to them."""

from __future__ import annotations

from pathlib import Path

import polars as pl
import pytest

from dhp import cycles
from dhp.cli import main


@pytest.fixture(scope="module")
def machine_csv(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("machine")
    path = folder / "dig.csv"
    frame = cycles.random(10.0, seed=4).frame()
    # As a logger writes it: pressure in bar.
    frame.with_columns(pressure_bar=pl.col("pressure_mpa") * 10).drop("pressure_mpa").write_csv(
        path
    )
    return path


def test_study_runs_a_cycle_with_pressures_on_them(machine_csv, tmp_path, capsys):
    assert (
        main(["study", "--cycle", str(machine_csv), "--quasi-static", "-q", "--out", str(tmp_path)])
        == 0
    )
    out = capsys.readouterr().out
    assert "load sensing" in out
    table = pl.read_csv(tmp_path / "results.csv")
    assert set(table["load"]) == {"load sensing"} and table.height == 4
    assert (table["energy_in_j"] > 0).all() and (table["energy_metering_j"] > 0).all()


def test_study_refuses_pressures_for_such_a_cycle(machine_csv, tmp_path, capsys):
    args = ["study", "--cycle", str(machine_csv), "--pressures", "10", "--quasi-static"]
    assert main([*args, "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dhp study: load_pressures:") and "own pressures" in err
    assert not (tmp_path / "s" / "results.csv").exists()


def _config(folder: Path, body: str) -> Path:
    path = folder / "mix.toml"
    path.write_text(
        '[designs]\nfamily = "list"\ndesigns_cc = [[4, 5.5, 8], [2, 4, 8]]\n' + body,
        encoding="utf-8",
    )
    return path


def test_sweep_weighs_several_cycles_into_a_mix(machine_csv, capsys):
    folder = machine_csv.parent
    config = _config(
        folder,
        '[[cycles]]\nsource = "paper"\nweight = 2\n\n'
        f'[[cycles]]\nsource = "{machine_csv.name}"\nweight = 30\n\n'
        "[sizing]\nflow_percentile = 100\n\n[loads]\npressures_mpa = [10]\n",
    )
    out = folder / "out"
    assert main(["sweep", str(config), "--out", str(out), "-q"]) == 0
    printed = capsys.readouterr().out
    assert "2 cycles (paper, dig)" in printed and "ranked on their mix" in printed
    mix = pl.read_csv(out / "mix.csv")
    assert mix.height == 2 and set(mix["cycle"]) == {"mix"}
    # 2 paper cycles of 60 s and 30 machine cycles of 10 s.
    assert mix["duration_s"].to_list() == pytest.approx([420.0, 420.0])


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('[cycle]\nsource = "paper"\n[[cycles]]\nsource = "paper"\n', "not both"),
        ('[[cycles]]\nsource = "paper"\nweight = 0\n', "'weight' must be positive"),
        ('[[cycles]]\nsource = "paper"\nweight = "2"\n', "'weight' must be a finite number"),
        ('[[cycles]]\nsource = "paper"\n[[cycles]]\nsource = "paper"\n', "more than once"),
        ('[[cycles]]\nsource = "paper"\nwieght = 2\n', "did you mean 'weight'"),
        ("[sizing]\nflow_percentile = 0\n", "'flow_percentile' must be in (0, 100]"),
        ("[sizing]\npercentile = 95\n", "did you mean 'flow_percentile'"),
    ],
)
def test_bad_mix_and_sizing_configs_are_named(tmp_path, capsys, body, message):
    config = _config(tmp_path, body)
    assert main(["sweep", str(config), "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dhp sweep: ") and message in err, err


def test_study_scales_a_machines_cycle_to_the_pumps(machine_csv, tmp_path, capsys):
    args = ["study", "--cycle", str(machine_csv), "--quasi-static", "-q"]
    assert main([*args, "--cycle-scale", "0.5", "--out", str(tmp_path / "half")]) == 0
    assert main([*args, "--out", str(tmp_path / "full")]) == 0
    half = pl.read_csv(tmp_path / "half" / "results.csv")
    full = pl.read_csv(tmp_path / "full" / "results.csv")
    # Half the flow at the same pressures: about half the work on the load for the
    # pumps that follow the demand (the fixed-speed and single-unit pumps oversupply at
    # low flow, more so on the halved cycle).
    ratio = (half["energy_load_j"] / full["energy_load_j"]).to_list()
    by_pump = dict(zip(full["pump"].to_list(), ratio, strict=True))
    for pump in ("DHP (variable speed)", "VDP"):
        assert 0.45 < by_pump[pump] < 0.55, by_pump
    capsys.readouterr()
    assert main([*args, "--cycle-scale", "0", "--out", str(tmp_path / "bad")]) == 2
    assert capsys.readouterr().err.startswith("dhp study: --cycle-scale: a factor > 0")


def test_sweep_configs_choose_the_policy_and_the_optimum(tmp_path, capsys):
    config = _config(
        tmp_path,
        '[control]\npolicy = "min_dwell"\ndwell_s = 0.5\noptimum_penalty_j = 50\n'
        "[loads]\npressures_mpa = [10]\n",
    )
    assert main(["sweep", str(config), "--out", str(tmp_path / "out"), "-q"]) == 0
    assert "switching_gap_kj" in capsys.readouterr().out
    chunk = next((tmp_path / "out").glob("chunk-*.parquet"))
    assert (pl.read_parquet(chunk)["switching_gap_j"] >= -1e-6).all()  # SI on disk


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('[control]\npolicy = "cost_aware"\nhorizon_s = 1\n', "needs 'switch_energy_j'"),
        ('[control]\npolicy = "greedy"\ndwell_s = 1\n', "does not read 'dwell_s'"),
        ('[control]\npolicy = "min_dwel"\n', "did you mean 'min_dwell'"),
        ('[control]\npolicy = "min_dwell"\ndwell_s = -1\n', "[control] dwell: must be >= 0"),
        ("[control]\noptimum_penalty_j = -5\n", "'optimum_penalty_j' must be >= 0"),
    ],
)
def test_bad_control_sections_are_named(tmp_path, capsys, body, message):
    config = _config(tmp_path, body)
    assert main(["sweep", str(config), "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dhp sweep: ") and message in err and err.count("[control]") == 1, err
