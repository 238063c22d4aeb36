"""Sweeps on real cycles (issue 15): cycles with pressures on their own load, a mix of
weighted cycles, designs sized to a cycle's flow."""

from __future__ import annotations

import warnings

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import catalog, cycles, sweep
from dhp import units as u
from dhp.sweep.designs import from_cc

PAPER_CC = from_cc([4.0, 5.5, 8.0])


@pytest.fixture(scope="module")
def machine() -> cycles.Cycle:
    return cycles.random(20.0, seed=21)


@pytest.fixture(scope="module")
def frame(machine) -> pl.DataFrame:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        designs = [PAPER_CC, from_cc([5.5, 8.0, 8.0])]
        return sweep.run(designs, [machine, cycles.paper()], load_pressures=[10e6, 20e6])


def test_a_cycle_with_pressures_is_scored_once_on_its_own_pressures(frame, machine):
    own = frame.filter(pl.col("cycle") == machine.name)
    assert own.height == 2 and own["load_pressure_pa"].null_count() == 2
    paper_rows = frame.filter(pl.col("cycle") == "paper")
    assert sorted(paper_rows["load_pressure_pa"].to_list()) == [10e6, 10e6, 20e6, 20e6]
    # One scorer: the sweep's row is dhp.score's answer for the same pump and cycle.
    pump = dhp.DigitalPump([catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        s = dhp.score(pump, machine)
    row = own.filter(pl.col("design_id") == 0).row(0, named=True)
    # In J, as dhp.Summary has them.
    assert row["energy_in_j"] == pytest.approx(s.energy_in, rel=1e-9)
    assert row["energy_useful_j"] == pytest.approx(s.energy_useful, rel=1e-9)
    assert row["energy_out_j"] == pytest.approx(s.energy_out, rel=1e-9)
    assert row["energy_metering_j"] == pytest.approx(s.energy_metering, rel=1e-9)
    assert row["useful_efficiency"] == pytest.approx(s.useful_efficiency, rel=1e-9)
    assert row["duration_s"] == pytest.approx(machine.duration)


def test_the_mix_sums_the_weighted_cycles(frame, machine):
    weights = {machine.name: 30.0, "paper": 2.0}
    mixed = sweep.mix(frame, weights)
    assert mixed.height == 4 and set(mixed["cycle"]) == {sweep.MIX}  # 2 designs × 2 loads
    for row in mixed.iter_rows(named=True):
        parts = frame.filter(
            (pl.col("design_id") == row["design_id"])
            & (
                (pl.col("load_pressure_pa") == row["load_pressure_pa"])
                | pl.col("load_pressure_pa").is_null()
            )
        )
        w = np.array([weights[c] for c in parts["cycle"]])
        e_in = float((w * parts["energy_in_j"].to_numpy()).sum())
        e_use = float((w * parts["energy_useful_j"].to_numpy()).sum())
        e_out = float((w * parts["energy_out_j"].to_numpy()).sum())
        t = w * parts["duration_s"].to_numpy()
        assert row["energy_in_j"] == pytest.approx(e_in, rel=1e-12)
        assert row["useful_efficiency"] == pytest.approx(e_use / e_in, rel=1e-12)
        # The delivered energy is the core's figure, summed (not rebuilt from ratios).
        assert row["energy_out_j"] == pytest.approx(e_out, rel=1e-12)
        assert row["cycle_efficiency"] == pytest.approx(e_out / e_in, rel=1e-12)
        assert row["duration_s"] == pytest.approx(30 * 20.0 + 2 * 60.0)
        eta = float((t * parts["mean_eta_g"].to_numpy()).sum() / t.sum())
        assert row["mean_eta_g"] == pytest.approx(eta, rel=1e-12)
        assert row["covers_cycle"] == bool(parts["covers_cycle"].all())
        assert row["flow_max_m3s"] == pytest.approx(parts["flow_max_m3s"].min())


@pytest.mark.parametrize(
    ("weights", "match"),
    [
        ({"paper": 1.0}, "no weight for: random"),
        ({"paper": 1.0, "random(seed=21)": 1.0, "grading": 1.0}, "no such cycle: grading"),
        ({"paper": 0.0, "random(seed=21)": 1.0}, r"weights\['paper'\]"),
        ({"paper": True, "random(seed=21)": 1.0}, r"weights\['paper'\]"),
        ({"paper": float("nan"), "random(seed=21)": 1.0}, r"weights\['paper'\]"),
    ],
)
def test_bad_weights_are_named(frame, weights, match):
    with pytest.raises(dhp.InputError, match=match):
        sweep.mix(frame, weights)


def test_the_flow_percentile_weighs_time():
    # A step cycle: 1 s at 2 L/min, 3 s at 10 L/min; linear: the points' half intervals.
    step = cycles.Cycle(np.array([0.0, 1.0, 4.0]), u.lpm(np.array([2.0, 10.0, 10.0])))
    assert u.to_lpm(sweep.flow_percentile(step, 25.0)) == pytest.approx(2.0)
    assert u.to_lpm(sweep.flow_percentile(step, 26.0)) == pytest.approx(10.0)
    assert u.to_lpm(sweep.flow_percentile(step, 100.0)) == pytest.approx(10.0)
    ramp = cycles.Cycle(
        np.linspace(0.0, 1.0, 101), u.lpm(np.linspace(0.0, 10.0, 101)), interpolation="linear"
    )
    assert u.to_lpm(sweep.flow_percentile(ramp, 50.0)) == pytest.approx(5.0, abs=0.1)
    both = sweep.flow_percentile([step, ramp], 100.0)
    assert u.to_lpm(both) == pytest.approx(10.0)
    for bad in (0.0, 101.0, float("nan")):
        with pytest.raises(dhp.InputError, match="percentile"):
            sweep.flow_percentile(step, bad)


def test_designs_sized_to_a_machine_cover_its_flow(machine):
    big = machine.scaled(4.0)  # 4× the catalog pumps' flow: a real machine's size
    designs = [sweep.binary(3, u.cc_per_rev(2.0)), sweep.equal(2, u.cc_per_rev(10.0))]
    scaled = sweep.sized(designs, big, 95.0)
    for before, after in zip(designs, scaled, strict=True):
        ratios = np.asarray(after) / np.asarray(before)
        assert np.allclose(ratios, ratios[0], rtol=1e-12)  # one factor for every unit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        f = sweep.run(scaled, big)
    target = sweep.flow_percentile(big, 95.0)
    # The sweep's flow_max is the real flow at the cycle's highest pressure: the one
    # sized() solved for, to its 0.1 %.
    np.testing.assert_allclose(f["flow_max_m3s"].to_numpy(), target, rtol=2e-3)
    # Above the 95th percentile the design runs out of flow for at most 5 % of the time
    # (less: the cycle's pressure is not at its highest everywhere); sized to 100 % it
    # never does.
    family = [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    for percentile, most in ((95.0, 0.05), (100.0, 0.0)):
        design = sweep.sized([designs[0]], big, percentile)[0]
        pump = dhp.DigitalPump([sweep.family_unit(family, d) for d in design])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
            above = dhp.score(pump, big).time_by_status["above_maximum"]
        assert above <= most * big.duration + 0.01, percentile


def test_a_sweep_folder_knows_a_cycles_pressures(tmp_path, machine):
    designs = [PAPER_CC]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        sweep.run(designs, machine, out=tmp_path)
        changed = cycles.Cycle(
            machine.times,
            machine.flows,
            machine.interpolation,
            pressures=machine.pressures * 1.01,
            name=machine.name,
        )
        with pytest.raises(dhp.InputError, match="different sweep"):
            sweep.run(designs, changed, out=tmp_path)
        again = sweep.run(designs, machine, out=tmp_path)  # resumes: same rows
    assert again.height == 1 and again["load_pressure_pa"].null_count() == 1


def test_a_sweep_scores_under_a_chosen_policy(machine, tmp_path):
    import pickle

    dwell = dhp.Policy.min_dwell(0.5)
    assert pickle.loads(pickle.dumps(dwell)).kind == "min_dwell"  # for Dask workers
    designs = [PAPER_CC]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dhp.ExtrapolationWarning)
        greedy = sweep.run(designs, machine)
        held = sweep.run(designs, machine, control=dhp.ControlSettings(policy=dwell), out=tmp_path)
        pump = dhp.DigitalPump([catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")])
        s = dhp.score(pump, machine, control=dhp.ControlSettings(policy=dwell))
        assert held["energy_in_j"][0] == pytest.approx(s.energy_in, rel=1e-9)
        assert held["commutations"][0] == s.commutations < greedy["commutations"][0]
        with pytest.raises(dhp.InputError, match="different sweep"):
            sweep.run(designs, machine, out=tmp_path)  # the folder holds the dwell run
        with pytest.raises(dhp.InputError, match=r"^policy: a plan is one design.s"):
            sweep.run(
                designs, machine, control=dhp.ControlSettings(policy=dhp.Policy.follow([0.0], [1]))
            )


def test_each_design_shows_its_gap_to_its_own_optimum():
    designs = sweep.grid(u.cc_per_rev(np.array([4, 5.5, 8])), 3, max_total=u.cc_per_rev(24))
    paper = cycles.paper()
    f = sweep.run(designs, paper, load_pressures=[10e6], optimum_penalty=50.0)
    assert {"optimal_energy_j", "optimal_commutations", "switching_gap_j"} <= set(f.columns)
    # The paper cycle's demands are all served: the optimum is the least cost there is,
    # so no policy lies below it.
    covered = f.filter(pl.col("covers_cycle"))
    assert covered.height > 0 and (covered["switching_gap_j"] >= -1e-6).all()
    one = f.row(0, named=True)
    own = one["energy_in_j"] + 50.0 * one["commutations"]
    optimal = one["optimal_energy_j"] + 50.0 * one["optimal_commutations"]
    assert one["switching_gap_j"] == pytest.approx(own - optimal, abs=1e-6)
    with pytest.raises(dhp.InputError, match=r"^optimum_penalty"):
        sweep.run(designs[:1], paper, optimum_penalty=-1.0)


def test_with_a_drive_the_gap_is_in_the_energy_the_optimum_minimises():
    # The optimum minimises what the drive draws; the gap once compared it with the
    # design's shaft energy and came out negative (-9 kJ here), below the bound.
    from dhp import drives

    servo = drives.load("pm-servo-7-inverter")
    f = sweep.run(
        [(6.36e-7, 8.75e-7, 1.27e-6)],
        cycles.random(20, seed=1),
        drives=[servo],
        optimum_penalty=5.0,
    )
    one = f.row(0, named=True)
    assert one["energy_electrical_j"] > 1.05 * one["energy_in_j"]
    assert one["switching_gap_j"] >= -1e-6
    own = one["energy_electrical_j"] + 5.0 * one["commutations"]
    assert one["switching_gap_j"] <= own
