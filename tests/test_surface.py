"""The Python surface: lazy submodules, immutable units, one error family, batch
evaluations, readable combinations, typed results."""

from __future__ import annotations

import dataclasses
import os
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import catalog, cycles
from dhp import units as u
from tests.conftest import constant


def _fresh(code: str) -> subprocess.CompletedProcess[str]:
    """Run `code` in a fresh interpreter that imports the dhp these tests import (a
    checkout's python/ folder or the installed package)."""
    env_path = str(Path(dhp.__file__).resolve().parents[1])
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": env_path},
    )


def test_import_dhp_imports_no_matplotlib_and_no_submodule_it_does_not_need():
    run = _fresh(
        """
        import sys
        import dhp
        heavy = sorted(m for m in sys.modules if m.split(".")[0] in ("matplotlib", "scipy"))
        lazy = sorted(m for m in ("dhp.catalog", "dhp.plot", "dhp.study", "dhp.sweep",
                                  "dhp.maps", "dhp.synth", "dhp.plant.simulation", "dhp.cli")
                      if m in sys.modules)
        print(heavy, lazy)
        """
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[] []"


def test_submodules_load_on_first_access():
    run = _fresh(
        """
        import sys
        import dhp
        unit = dhp.catalog.load("azpw-4")
        assert "dhp.catalog" in sys.modules and "matplotlib" not in sys.modules
        assert dhp.sweep.grid([2e-5, 3e-5], 1) and dhp.units.rpm(60.0) > 6.28
        assert {"catalog", "plot", "study", "sweep", "synth", "units"} <= set(dir(dhp))
        dhp.plot
        assert "matplotlib" in sys.modules
        print(unit.name)
        """
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "azpw-4"


def test_simulating_and_the_study_module_import_no_matplotlib():
    run = _fresh(
        """
        import sys
        import dhp
        dhp.simulate, dhp.SimulationResult
        import dhp.study
        print([m for m in sys.modules if m.startswith("matplotlib")])
        """
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"


def test_every_public_name_resolves_and_unknown_ones_do_not():
    for name in dhp.__all__:
        assert getattr(dhp, name) is not None, name
    for name in dhp.SUBMODULES:
        assert getattr(dhp, name).__name__ == f"dhp.{name}"
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = dhp.nope  # type: ignore[attr-defined]


# Immutable units ----------------------------------------------------------------------


def test_units_cannot_be_changed_and_renamed_gives_a_copy(gear_units):
    shared = catalog.load("azpw-4")
    assert shared is catalog.load("azpw-4") is gear_units[0]
    for attr, value in (("name", "mine"), ("report", None), ("_core", None), ("new", 1)):
        with pytest.raises(AttributeError, match="immutable"):
            setattr(shared, attr, value)
    with pytest.raises(AttributeError, match="immutable"):
        del shared.name
    assert shared.name == "azpw-4" and shared.report is not None
    mine = shared.renamed("P1")
    assert (mine.name, shared.name) == ("P1", "azpw-4")
    assert mine.report is shared.report and mine.displacement == shared.displacement
    assert mine.flow(100.0, 1e7) == shared.flow(100.0, 1e7)
    variable = catalog.load("a10vo-28").renamed("vdp")
    assert isinstance(variable, dhp.VariableUnit) and variable.name == "vdp"
    with pytest.raises(dhp.InputError, match="name"):
        shared.renamed("")
    back = pickle.loads(pickle.dumps(mine))
    assert back.name == "P1" and back.flow(100.0, 1e7) == mine.flow(100.0, 1e7)
    with pytest.raises(AttributeError):
        back.name = "x"


def test_from_core_wraps_only_compiled_units():
    core = dhp._dhp.FixedUnit.ideal(1e-6)
    unit = dhp.FixedUnit._from_core(core, "made")
    assert unit.name == "made" and unit.report is None and unit.displacement == 1e-6
    with pytest.raises(dhp.InputError, match="core"):
        dhp.FixedUnit._from_core(dhp._dhp.VariableUnit.ideal(1e-6), "x")  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match="core"):
        dhp.VariableUnit._from_core(core, "x")  # type: ignore[arg-type]


# One error family ---------------------------------------------------------------------


def test_an_unknown_catalog_name_is_an_input_error_and_a_key_error():
    with pytest.raises(catalog.UnknownUnitError) as caught:
        catalog.load("azpw-9")
    error = caught.value
    assert isinstance(error, dhp.InputError) and isinstance(error, ValueError)
    assert isinstance(error, KeyError) and isinstance(error, dhp.DhpError)
    assert str(error) == "no catalog unit 'azpw-9'; known: a10vo-28, azpw-4, azpw-5.5, azpw-8"
    for bad in ("../azpw-4", "AZPW-4"):
        with pytest.raises(catalog.UnknownUnitError):
            catalog.path(bad)
    with pytest.raises(dhp.InputError, match="name"):
        catalog.load(4)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("call", "pattern"),
    [
        (lambda: dhp.DigitalPump(["azpw-4"]), r"units\[0\]"),  # type: ignore[list-item]
        (lambda: dhp.catalog.load("azpw-8").peak_efficiency(n=1), "n:"),
        (lambda: dhp.catalog.load("azpw-8").peak_efficiency((2.0, 1.0)), "speed_range"),
        (lambda: dhp.catalog.load("azpw-8").peak_efficiency(speed_range="fast"), "speed_range"),
        (lambda: dhp.maps.scaled(dhp.catalog.load("azpw-8"), -1.0), "displacement"),
        (lambda: dhp.sweep.run([(1e-6,)], load_pressures=[0.0]), "load_pressures"),
        (lambda: dhp.sweep.pareto(pl.DataFrame({"a": [1.0]}), {"b": "max"}), "no column"),
        (lambda: dhp.sweep.family_unit([], 1e-6), "family"),
    ],
)
def test_bad_arguments_raise_input_errors(call, pattern):
    with pytest.raises(dhp.InputError, match=pattern):
        call()


def test_cli_configuration_errors_are_input_errors_underneath_and_exit_2(tmp_path, capsys):
    from dhp import cli
    from dhp.cli import common

    with pytest.raises(dhp.InputError, match="family 'nope' is not one of"):
        cli._designs_from({"designs": {"family": "nope"}}, "x.toml")
    with pytest.raises(dhp.InputError, match="needs 'total_cc'"):
        cli._designs_from({"designs": {"family": "equal"}}, "x.toml")
    with pytest.raises(dhp.InputError, match="'designs' must be a table"):
        cli._designs_from({"designs": 3}, "x.toml")
    with pytest.raises(dhp.InputError, match="neither a catalog unit"):
        common.load_unit("no-such-unit")
    config = tmp_path / "bad.toml"
    designs = '[designs]\nfamily = "list"\ndesigns_cc = [[4, 8]]\n'
    cases = {
        '[designs]\nfamily = "binary"\n': "needs 'smallest_cc'",
        designs + "[loads]\npressures_mpa = ['high']\n": "'pressures_mpa' must be a number",
        designs + '[pump]\nfamily = ["a10vo-28"]\n': "a fixed unit is needed",
        designs + "[pump]\nspeed_range_rpm = [500]\n": "speed_range_rpm",
        designs + "[loads]\npressures_mpa = [-10]\n": "load_pressures",
        "designs = [": "bad.toml",
    }
    for text, message in cases.items():
        config.write_text(text)
        assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o")]) == 2, text
        err = capsys.readouterr().err
        assert err.startswith(f"dhp sweep: {config}: ") and message in err, (text, err)
        assert err.count("dhp sweep:") == 1 and err.count("\n") == 1, err
    assert cli.main(["sweep", str(tmp_path / "missing.toml")]) == 2
    assert "no such sweep configuration" in capsys.readouterr().err
    assert cli.main(["point", "6", "10", "--units", "a10vo-28"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dhp point: ") and "a fixed unit is needed" in err


# Batch evaluations and peaks ------------------------------------------------------------


def test_evaluate_many_is_evaluate_at_each_point(paper_dhp, paper_vdp):
    omega = np.linspace(30.0, 200.0, 37)
    for combo in [(0,), (1, 2), (0, 1, 2)]:
        frame = paper_dhp.evaluate_many(combo, omega, u.mpa(12))
        assert frame.columns == paper_dhp.best_many([1e-4], [1e7]).columns
        for row, w in zip(frame.iter_rows(named=True), omega, strict=True):
            point = paper_dhp.evaluate(combo, w, u.mpa(12))
            assert row["flow"] == point.flow and row["eta_g"] == point.eta_g
            assert row["combination"] == point.combination_mask
    grid = paper_dhp.evaluate_many((0, 2), omega[:, None], u.mpa(np.array([5.0, 20.0])))
    assert grid.height == omega.size * 2  # broadcast, flattened in C order
    assert grid["flow"][1] == paper_dhp.evaluate((0, 2), omega[0], u.mpa(20)).flow
    eps = np.linspace(0.0, 1.0, 11)
    frame = paper_vdp.evaluate_many(eps, u.mpa(10))
    assert frame["displacement_fraction"].to_list() == eps.tolist()
    assert frame["flow"].to_list() == [paper_vdp.evaluate(e, u.mpa(10)).flow for e in eps]
    with pytest.raises(dhp.InputError, match=r"omega\[2\]"):
        paper_dhp.evaluate_many((0,), [100.0, 100.0, -1.0], 1e7)
    with pytest.raises(dhp.InputError, match=r"p\[1\]"):
        paper_vdp.evaluate_many([0.5, 0.5], [1e7, np.nan])
    with pytest.raises(dhp.InputError, match="unit index 5"):
        paper_dhp.evaluate_many((5,), [100.0], 1e7)


def test_peak_efficiency_beats_a_numpy_grid_over_the_same_range():
    unit = catalog.load("azpw-5.5")
    peak = unit.peak_efficiency()
    lo, hi = unit.report.speed_data
    s, p = np.meshgrid(np.linspace(lo, hi, 300), np.linspace(*unit.report.pressure_data, 300))
    _, _, eta = unit.efficiency(s, p)
    assert eta.max() - 1e-9 <= peak.eta_g < 1.0
    assert unit.efficiency(peak.speed, peak.pressure)[2] == peak.eta_g
    assert lo <= peak.speed <= hi and peak.displacement_fraction == 1.0
    vdp = catalog.load("a10vo-28")
    vpeak = vdp.peak_efficiency(n=21)
    assert vdp.efficiency(vpeak.speed, vpeak.pressure, vpeak.displacement_fraction)[2] == (
        vpeak.eta_g
    )
    assert vpeak.eta_g >= vdp.peak_efficiency(n=11).eta_g - 1e-3
    with pytest.raises(dataclasses.FrozenInstanceError):
        peak.eta_g = 1.0  # type: ignore[misc]


# Readable combinations ----------------------------------------------------------------


def test_combination_labels_name_the_masks_of_a_frame(paper_dhp):
    q = u.lpm(np.array([0.0, 2.0, 6.0, 14.0, 25.0, 1000.0]))
    frame = paper_dhp.best_many(q, u.mpa(10), labels=True)
    assert frame.columns[:4] == ["status", "combination", "units", "n_active"]
    for row, flow in zip(frame.iter_rows(named=True), q, strict=True):
        point = paper_dhp.best(flow, u.mpa(10))
        expected = "+".join(f"P{i + 1}" for i in point.combination) or "none"
        assert row["units"] == expected
    named = paper_dhp.combination_labels(frame["combination"], names=True)
    assert named[4] == " + ".join(
        paper_dhp.units[i].name for i in paper_dhp.best(q[4], 1e7).combination
    )
    assert isinstance(named.dtype, pl.Enum) and named.name == "units"
    # Enum categories in mask order: sorting the labels sorts the masks.
    labels = paper_dhp.combination_labels(np.array([7, 1, 4, 0]))
    assert labels.sort().to_list() == ["none", "P1", "P3", "P1+P2+P3"]
    for bad in ([8], [-1], [1.5]):
        with pytest.raises(dhp.InputError, match="masks"):
            paper_dhp.combination_labels(bad)
    twins = dhp.DigitalPump([dhp.FixedUnit.ideal(1e-6, "same"), dhp.FixedUnit.ideal(2e-6, "same")])
    with pytest.raises(dhp.InputError, match="names"):
        twins.combination_labels([1], names=True)


# --- one error family: a panic in the core -----------------------------------------


def test_a_rust_panic_arrives_as_a_dhp_error():
    with pytest.raises(dhp.DhpError, match="internal error in dhp"):
        dhp._dhp._internal_error_for_tests()


# --- arguments checked at the door: bad numbers, and what is no number -------------


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, -1.0])
def test_every_entry_point_names_a_bad_number(paper_dhp, paper_vdp, gear_units, bad):
    with pytest.raises(dhp.InputError, match="q"):
        paper_dhp.best(bad, 1e7)
    with pytest.raises(dhp.InputError, match=r"p\[1\]"):
        paper_dhp.best_many([1e-4, 1e-4], [1e7, bad])
    with pytest.raises(dhp.InputError):
        paper_vdp.best(1e-4, bad)
    with pytest.raises(dhp.InputError, match=r"omega\[0\]"):
        gear_units[0].flow([bad], [1e7])
    with pytest.raises(dhp.InputError):
        cycles.Cycle(np.array([0.0, 1.0]), np.array([1e-4, bad]))


BAD_NUMBERS = ["10", True, np.True_, 1 + 2j, None, [1.0]]


@pytest.mark.parametrize("bad", BAD_NUMBERS, ids=repr)
def test_non_numbers_are_refused_with_the_argument_name(paper_dhp, paper_vdp, bad):
    q, p = u.lpm(6.0), 10e6
    cycle = constant(q)
    calls = {
        "q": lambda: paper_dhp.best(bad, p),
        "p": lambda: paper_vdp.best(q, bad),
        "omega": lambda: paper_dhp.evaluate((0,), bad, p),
        "load_pressure": lambda: dhp.simulate(paper_dhp, cycle, bad),
        "rtol": lambda: dhp.simulate(
            paper_dhp, cycle, p, integrator=dhp.IntegratorSettings(rtol=bad)
        ),
        "switch_margin": lambda: dhp.score(
            paper_dhp, cycle, p, control=dhp.ControlSettings(switch_margin=bad)
        ),
        "standby_speed": lambda: dhp.DigitalPump(paper_dhp.units, standby_speed=bad),
        "tau": lambda: dhp.VariableDisplacementPump(paper_vdp.unit, tau=bad),
    }
    for name, call in calls.items():
        if bad is None and name in ("rtol", "switch_margin"):
            # A setting of a dhp.IntegratorSettings or dhp.ControlSettings given as None
            # is the core's default, not a bad number: the run is good. (None was refused
            # only through the old flat keywords rtol= and switch_margin=.)
            continue
        # No load pressure means the cycle's own (load sensing), and a list is a pressure
        # over time: both are refused for a flow-only cycle with what to do instead.
        sensing = name == "load_pressure" and (bad is None or isinstance(bad, list))
        what = "" if sensing else "expected a real number"
        with pytest.raises(dhp.InputError, match=rf"^{name}(\[\d+\])?: {what}"):
            call()


@pytest.mark.parametrize(
    "bad", [np.array(["1", "2"]), np.array([True, False]), np.array([1j, 2j])], ids=str
)
def test_arrays_of_non_numbers_are_refused_with_the_argument_name(paper_dhp, bad):
    good = np.array([1e-4, 1e-4])
    with pytest.raises(dhp.InputError, match=r"^q: expected real numbers"):
        paper_dhp.best_many(bad, good)
    with pytest.raises(dhp.InputError, match=r"^p: expected real numbers"):
        paper_dhp.best_many(good, bad)
    with pytest.raises(dhp.InputError, match=r"^flows: expected real numbers"):
        cycles.Cycle(np.array([0.0, 1.0]), bad)
    with pytest.raises(dhp.InputError, match=r"^omega: expected real numbers"):
        paper_dhp.units[0].flow(bad, 1e7)


#: Modules that moved in 0.3.0 (issue 27): old path -> new path; the old one forwards
#: its names for one release, with a DeprecationWarning naming the new one.
MOVED = {
    "dhp.simulation": ("dhp.plant.simulation", ("simulate", "SimulationResult", "TRACE_COLUMNS")),
    "dhp.scoring": ("dhp.plant.score", ("score",)),
    "dhp.summary": ("dhp.plant.summary", ("Summary", "SUMMARY_FIGURES")),
    "dhp.scheduling": ("dhp.control.schedule", ("schedule", "Schedule")),
    "dhp.switching": ("dhp.control.switching", ("switching_cost", "switching_costs")),
}


@pytest.mark.parametrize("old", sorted(MOVED))
def test_moved_modules_forward_their_names_with_a_warning(old):
    import importlib

    new, names = MOVED[old]
    module = importlib.import_module(old)
    for name in names:
        with pytest.warns(DeprecationWarning, match=f"use {new}.{name}"):
            value = getattr(module, name)
        assert value is getattr(importlib.import_module(new), name)
    with pytest.raises(AttributeError):
        module.no_such_name  # noqa: B018


def test_import_dhp_and_its_top_level_names_give_no_deprecation_warning():
    run = _fresh(
        """
        import warnings
        warnings.simplefilter("error")
        import dhp
        dhp.simulate, dhp.score, dhp.Summary, dhp.SimulationResult, dhp.schedule
        dir(dhp)
        print("ok")
        """
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"


def test_a_package_s_functions_are_not_hidden_by_its_modules():
    # A package's module named like the function it holds hides the function once the
    # module loads, unless the package binds the function after importing it.
    run = _fresh(
        """
        import importlib, dhp
        dhp.simulate, dhp.schedule
        for module in ("dhp.plant.simulation", "dhp.plant.score", "dhp.control.schedule",
                       "dhp.cycles.read", "dhp.cycles.random", "dhp.sweep.run",
                       "dhp.sweep.sized", "dhp.sweep.optimize", "dhp.sweep.pareto",
                       "dhp.sweep.mix"):
            importlib.import_module(module)
        assert dhp.plant.simulate is dhp.simulate and dhp.plant.score is dhp.score
        assert dhp.control.schedule is dhp.schedule
        for name in ("read", "random"):
            assert callable(getattr(dhp.cycles, name)), name
        for name in ("run", "sized", "optimize", "pareto", "mix"):
            assert callable(getattr(dhp.sweep, name)), name
        print("ok")
        """
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"
