"""The study end to end: dhp study / dhp.study.run."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import polars as pl
import pytest

import dhp
from dhp import cycles, study
from dhp import units as u
from dhp.study.policies import POLICIES
from tests.figures import assert_drawn, ink_fraction

FIGURES = {
    "fig3a_flow_combinations",
    "fig3b_flow_speed",
    "fig7_combination_efficiency",
    "fig8_vdp_maps",
    "fig9_dhp_flow_efficiency",
    "fig10_dhp_speed",
    "fig11_vdp_flow_efficiency",
    "energy",
    "switching_front",
}


@pytest.fixture(scope="module")
def dynamic(tmp_path_factory):
    result = study.run()
    out = tmp_path_factory.mktemp("study")
    written = study.write(result, out)
    return result, out, written


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path.name} is not a PNG"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.mark.slow
def test_every_file_is_written_and_well_formed(dynamic):
    result, out, written = dynamic
    names = {p.name for p in written}
    assert {"results.csv", "results.md", "report.html"} <= names
    for fig in FIGURES:
        assert f"{fig}.png" in names and f"{fig}.svg" in names
        w, h = _png_size(out / f"{fig}.png")
        expected = result.figures[fig].get_size_inches() * 110
        assert (w, h) == pytest.approx(tuple(expected), abs=2)
        assert_drawn(result.figures[fig])
        assert (out / f"{fig}.svg").read_text().lstrip().startswith("<?xml")
    table = pl.read_csv(out / "results.csv")
    assert table.height == 8  # four pumps × two loads
    assert set(table["pump"]) == {study.DHP, study.VDP, study.DHP_FIXED, study.SINGLE}
    assert "| pump |" in (out / "results.md").read_text()


@pytest.mark.slow
def test_the_report_embeds_every_image_and_links_nothing_else(dynamic):
    _, out, _ = dynamic
    page = (out / "report.html").read_text()
    sources = re.findall(r'src="([^"]+)"', page)
    assert len(sources) == len(FIGURES)
    assert all(s.startswith("data:image/png;base64,") for s in sources)
    assert not re.search(r'href="(?!#)', page)
    assert "The paper's claims, checked" in page and "Sensitivity" in page
    assert "representative" in page and "reconstruction" in page


@pytest.mark.slow
def test_each_claim_is_checked_against_its_tolerance(dynamic):
    result, out, _ = dynamic
    c = result.claims
    assert c.height >= 15 and set(c["verdict"]) <= {"pass", "fail"}
    for row in c.iter_rows(named=True):
        tol = row["tolerance"]
        if tol.startswith("±"):
            within = abs(row["dhp"] - row["paper"]) <= float(tol[1:])
            if "same sign" not in tol:
                assert (row["verdict"] == "pass") == within, row
        if row["verdict"] == "fail":
            # Every difference names its cause, with a number in it.
            assert re.search(r"\d", row["cause"]), row
    claim = {r["claim"]: r for r in c.iter_rows(named=True)}
    # The VDP as the paper ran it: the uncompensated reference keeps ε within 86 %.
    eps = claim["VDP at most 86 % of its maximum displacement"]
    assert eps["verdict"] == "pass" and 0.84 < eps["dhp"] <= 0.86
    # The VDP's trend between loads has the paper's direction (its map is calibrated to
    # Fig. 11b's explanation); the DHP's is an outcome, reported with its cause.
    assert claim["VDP: mean η_g rises from 10 to 20 MPa"]["dhp"] > 0
    dhp_trend = claim["DHP (variable speed): mean η_g falls from 10 to 20 MPa"]
    assert dhp_trend["dhp"] < 0 and "maps" in dhp_trend["cause"]
    assert pl.read_csv(out / "claims.csv").height == c.height


@pytest.mark.slow
def test_sensitivity_moves_the_means_the_way_physics_says(dynamic):
    result, out, _ = dynamic
    s = result.sensitivity
    assert pl.read_csv(out / "sensitivity.csv").height == s.height

    def mean(variant: str, pump: str, load: float) -> float:
        hit = s.filter(
            pl.col("variant").str.starts_with(variant)
            & (pl.col("pump") == pump)
            & (pl.col("load_pressure_pa") == u.mpa(load))
        )
        assert hit.height == 1, (variant, pump, load)
        return hit["mean_eta_g"][0]

    for pump in (study.DHP, study.VDP):
        for load in (10.0, 20.0):
            # Less time at the least efficient flow: a higher mean; more: a lower one.
            assert mean("30 %", pump, load) > mean("as run", pump, load) > mean("55 %", pump, load)
    # Making up the leakage raises the VDP's delivered flow and so its mean.
    for load in (10.0, 20.0):
        assert mean("VDP displacement reference", study.VDP, load) > mean("as run", study.VDP, load)
    # The table's "as run" rows are the study's own numbers.
    row = result.table.filter((pl.col("pump") == study.DHP) & (pl.col("load_pressure_pa") == 10e6))
    assert mean("as run", study.DHP, 10.0) == row["mean_eta_g"][0]


@pytest.mark.slow
def test_an_interrupted_study_never_looks_complete(dynamic, tmp_path, monkeypatch):
    result, _, _ = dynamic
    out = tmp_path / "study"
    study.write(result, out)
    assert (out / "study-complete.json").exists()
    figure = next(iter(result.figures.values()))

    def fail(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(figure, "savefig", fail)
    with pytest.raises(KeyboardInterrupt):
        study.write(result, out)
    assert not (out / "study-complete.json").exists()
    assert not any(p.name.startswith(".dhp-study-") for p in out.iterdir())
    file = tmp_path / "a-file"
    file.write_text("x")
    with pytest.raises(dhp.InputError, match="is a file"):
        study.write(result, file)


@pytest.mark.slow
def test_numbers_equal_those_of_simulate_called_directly(dynamic):
    result, _, _ = dynamic
    pump = result.pumps[study.DHP]
    # The study runs the paper's controller.
    paper = dhp.ControlSettings.paper()
    direct = dhp.simulate(pump, cycles.paper(), u.mpa(20), control=paper).summary
    row = result.table.filter(
        (pl.col("pump") == study.DHP) & (pl.col("load_pressure_pa") == 20e6)
    ).row(0, named=True)
    assert row["mean_eta_g"] == direct.mean_eta_g
    assert row["cycle_efficiency"] == direct.cycle_efficiency
    assert row["energy_in_j"] == direct.energy_in  # SI, the summary's figure as it is
    assert row["paper_mean_eta_g"] == 0.65


@pytest.mark.slow
def test_the_same_inputs_give_the_same_numbers(dynamic):
    result, _, _ = dynamic
    again = study.run(load_pressures=(u.mpa(10),), with_sensitivity=False)
    first = result.table.filter(pl.col("load_pressure_pa") == 10e6)
    assert again.table.select(first.columns).equals(first)


@pytest.mark.slow
def test_quasi_static_agrees_with_the_dynamic_run(dynamic):
    """The plant adds valve losses (check valves, ~3 % of the power at 10 MPa) and the
    commutation transients; the engine alone does not see them. Stated tolerance:
    0.06 on energy-based cycle efficiency."""
    result, _, _ = dynamic
    quick = study.run(quasi_static=True)
    for name in (study.DHP, study.VDP):
        for load in (10.0, 20.0):
            where = (pl.col("pump") == name) & (pl.col("load_pressure_pa") == u.mpa(load))
            slow = result.table.filter(where).row(0, named=True)
            fast = quick.table.filter(where).row(0, named=True)
            assert fast["cycle_efficiency"] == pytest.approx(slow["cycle_efficiency"], abs=0.06)
            assert fast["cycle_efficiency"] >= slow["cycle_efficiency"] - 0.01


def test_options_change_what_they_say(tmp_path):
    cycle_file = tmp_path / "short.csv"
    cycle_file.write_text("t_s,flow_lpm\n0,4\n2,12\n4,12\n")
    result = study.run(
        load_pressures=(u.mpa(15),),
        cycle=cycles.read(cycle_file),
        quasi_static=True,
        speed_range=(u.rpm(600), u.rpm(1500)),
    )
    assert result.table["load_pressure_pa"].to_list() == [u.mpa(15)] * 4
    assert "600–1500 rpm" in result.setup["speed range"]
    with pytest.raises(dhp.InputError, match="load_pressures"):
        study.run(load_pressures=(-1.0,), quasi_static=True)
    # Claims about loads that were not run say so.
    assert set(result.claims["verdict"]) <= {"pass", "fail", "not run"}
    assert (result.claims["verdict"] == "not run").sum() >= 4


@pytest.mark.slow
def test_cli_study_quasi_static(tmp_path, capsys):
    from dhp.cli import main

    assert main(["study", "--quasi-static", "--pressures", "10", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "report.html").exists()
    out = capsys.readouterr().out
    assert "DHP (variable speed)" in out and "energy_in_kj" in out  # printed for people
    assert "energy_in_j" in pl.read_csv(tmp_path / "results.csv").columns  # the frame, SI


def _browser() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.slow
def test_report_renders_in_a_headless_browser(dynamic, tmp_path):
    browser = _browser()
    if browser is None:
        print(
            "no headless browser (chromium) on this machine: render check skipped", file=sys.stderr
        )
        pytest.skip("no chromium installed; .ci/run installs Debian's chromium so CI runs this")
    _, out, _ = dynamic
    shot = tmp_path / "report.png"
    run = subprocess.run(
        [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            f"--screenshot={shot}",
            "--window-size=1200,3000",
            (out / "report.html").as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert shot.exists(), run.stderr
    w, h = _png_size(shot)
    assert (w, h) == (1200, 3000)
    # Not a blank page: the rendered screenshot has figure ink in it.
    assert ink_fraction(shot) > 0.02


@pytest.fixture(scope="module")
def sensing() -> study.StudyResult:
    """The study on a cycle with pressures, with full dynamics (a short one)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        return study.run(cycle=cycles.random(8.0, seed=11), with_sensitivity=False)


def test_a_cycle_with_pressures_runs_once_on_its_own_pressures(sensing):
    table = sensing.table
    assert sensing.load_pressures == (None,)
    assert table.height == 4 and set(table["load"]) == {"load sensing"}
    assert table["load_pressure_pa"].null_count() == 4
    # Energy per cycle, not only efficiency: the balance of each row as the summary's.
    for row in table.iter_rows(named=True):
        run = sensing.runs[(row["pump"], None)]
        assert run is not None
        s = run.summary
        assert row["energy_in_j"] == s.energy_in and row["energy_load_j"] == s.energy_load
        assert row["energy_metering_j"] > 0 and row["energy_load_j"] > 0
        # The step-cycle level figures do not exist on such a cycle.
        assert row["eta_g_low_flow"] is None and row["eta_g_high_flow"] is None
    assert set(sensing.claims["verdict"]) == {"not run"}
    assert "load sensing" in sensing.setup["loads"]


def test_a_cycle_with_pressures_writes_its_report(sensing, tmp_path):
    study.write(sensing, tmp_path)
    report = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "load sensing" in report and "not checked" in report
    # The CSV files are the frames (SI); the report's tables show display units.
    results = pl.read_csv(tmp_path / "results.csv")
    assert {"energy_in_j", "energy_load_j", "energy_metering_j"} <= set(results.columns)
    assert results["energy_in_j"].to_list() == pytest.approx(sensing.table["energy_in_j"])
    assert results["load_pressure_pa"].null_count() == results.height
    header = (tmp_path / "results.md").read_text(encoding="utf-8").splitlines()[2]
    assert "| energy_in_kj |" in header and "| load_pressure_mpa |" in header
    assert "_j |" not in header and "<th>energy_in_kj</th>" in report
    shown = study.in_display_units(sensing.table)
    assert shown["energy_in_kj"].to_list() == [e / 1e3 for e in sensing.table["energy_in_j"]]
    wire = pl.read_csv(tmp_path / "wire_to_oil.csv")
    assert {"energy_electrical_j", "speed_rad_s"} <= set(wire.columns)


def test_a_cycle_with_pressures_takes_no_load_pressures():
    with pytest.raises(dhp.InputError, match=r"load_pressures.*own pressures"):
        study.run([10e6], cycle=cycles.random(2.0, seed=1), quasi_static=True)


def test_the_study_compares_the_switching_policies_with_the_optimum(tmp_path):
    result = study.run(quasi_static=True, with_sensitivity=False)
    table = result.policies
    assert set(table["load"]) == {"10 MPa", "20 MPa"}
    for load in ("10 MPa", "20 MPa"):
        rows = table.filter(pl.col("load") == load)
        online = rows.filter(pl.col("kind") == "online")
        optimal = rows.filter(pl.col("kind") == "optimal").sort("commutations")
        assert online.height == len(POLICIES) == 5 and optimal.height == 5
        # The optimum without a penalty uses no more energy than any policy (the paper
        # cycle's demands are all served, so the scorer and the schedule price alike),
        # and a penalty never buys more commutations.
        free = optimal.filter(pl.col("policy").str.starts_with("optimal, 0 J"))
        assert free["energy_in_j"][0] <= online["energy_in_j"].min() * (1 + 1e-9)
        by_penalty = rows.filter(pl.col("kind") == "optimal")["commutations"].to_list()
        assert by_penalty == sorted(by_penalty, reverse=True)
        assert rows["plant_energy_in_j"].null_count() == rows.height  # quasi-static
    study.write(result, tmp_path)
    assert pl.read_csv(tmp_path / "policies.csv").height == table.height
    assert (tmp_path / "switching_front.png").exists()
