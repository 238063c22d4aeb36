"""Design sweeps: families, scoring, Pareto fronts, resuming."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import cycles, study, sweep
from dhp import units as u
from dhp.sweep.designs import from_cc


def cc(*sizes: float) -> list[float]:
    """Sizes given in cm³/rev, in m³/rad."""
    return [u.cc_per_rev(s) for s in sizes]


def test_families():
    # SI in (m³/rad), designs in m³/rad out.
    assert sweep.binary(3, u.cc_per_rev(2.0)) == pytest.approx(tuple(cc(2.0, 4.0, 8.0)))
    assert sum(sweep.equal(4, u.cc_per_rev(20.0))) == pytest.approx(u.cc_per_rev(20.0))
    g = sweep.geometric(3, 1.5, u.cc_per_rev(19.0))
    assert g[1] / g[0] == pytest.approx(1.5) and sum(g) == pytest.approx(u.cc_per_rev(19.0))
    assert len(sweep.grid(cc(4, 5.5, 8), 2)) == 6  # multisets of two from three sizes
    assert len(sweep.grid(cc(4, 5.5, 8), [1, 2, 3])) == 3 + 6 + 10
    bounded = sweep.grid(cc(4, 5.5, 8), 2, min_total=u.cc_per_rev(10), max_total=u.cc_per_rev(13))
    assert sorted(round(sum(d) / u.cc_per_rev(1.0), 6) for d in bounded) == [11.0, 12.0]
    # A total on a bound is in it, though the sizes' conversion rounds (4 + 8 + 8 in
    # m³/rad is above 20 cm³/rev in m³/rad), and so is one written in decimals.
    assert sum(cc(4, 8, 8)) > u.cc_per_rev(20)
    assert tuple(cc(4, 8, 8)) in sweep.grid(cc(4, 5.5, 8), 3, max_total=u.cc_per_rev(20))
    assert sweep.grid(cc(3.3, 7.1), 2, min_total=cc(10.4)[0], max_total=cc(10.4)[0]) == [
        tuple(cc(3.3, 7.1))
    ]


@pytest.mark.parametrize(
    ("old", "new"),
    [
        (lambda: sweep.binary(3, smallest_cc=2.0), lambda: sweep.binary(3, u.cc_per_rev(2.0))),
        (lambda: sweep.binary(3, 2.0), lambda: sweep.binary(3, u.cc_per_rev(2.0))),
        (lambda: sweep.equal(3, total_cc=20.0), lambda: sweep.equal(3, u.cc_per_rev(20.0))),
        (lambda: sweep.equal(3, 20.0), lambda: sweep.equal(3, u.cc_per_rev(20.0))),
        (
            lambda: sweep.geometric(3, 1.5, total_cc=19.0),
            lambda: sweep.geometric(3, 1.5, u.cc_per_rev(19.0)),
        ),
        (
            lambda: sweep.grid(sizes_cc=[4, 5.5, 8], n=3, max_total_cc=20),
            lambda: sweep.grid(cc(4, 5.5, 8), 3, max_total=u.cc_per_rev(20)),
        ),
        (
            lambda: sweep.grid([4, 5.5, 8], [2, 3], min_total_cc=12),
            lambda: sweep.grid(cc(4, 5.5, 8), [2, 3], min_total=u.cc_per_rev(12)),
        ),
    ],
)
def test_families_in_cc_per_rev_still_work_with_a_warning(old, new):
    """The keywords in cm³/rev, and a displacement given in cm³/rev as before 0.3 (any
    above 1e-3 m³/rad), give the designs they gave, with a DeprecationWarning at the
    caller's line that names m³/rad."""
    with pytest.warns(DeprecationWarning, match=r"m³/rad") as caught:
        designs = old()
    assert {w.filename for w in caught} == {__file__}
    expected = new()
    if isinstance(designs, list):
        assert len(designs) == len(expected)
        for d, e in zip(designs, expected, strict=True):
            assert d == pytest.approx(e, rel=1e-15)
    else:
        assert designs == pytest.approx(expected, rel=1e-15)


def test_families_in_cc_per_rev_give_the_designs_they_gave():
    # Computed in cm³/rev, then converted: the designs of dhp 0.2, bit for bit.
    with pytest.warns(DeprecationWarning):
        assert sweep.equal(3, total_cc=20.0) == from_cc([20.0 / 3] * 3)
        assert sweep.grid([4, 5.5, 8], 2) == [
            from_cc(c) for c in [(4, 4), (4, 5.5), (4, 8), (5.5, 5.5), (5.5, 8), (8, 8)]
        ]
    with pytest.warns(DeprecationWarning, match=r"binary: the keyword smallest_cc= is deprecated"):
        assert sweep.binary(2, smallest_cc=3.0) == from_cc([3.0, 6.0])


def test_families_refuse_both_units_and_missing_sizes():
    with pytest.warns(DeprecationWarning), pytest.raises(dhp.InputError, match="total, total_cc"):
        sweep.equal(2, u.cc_per_rev(10), total_cc=10)
    with pytest.raises(TypeError, match=r"grid\(\) missing 1 required argument: 'n'"):
        sweep.grid(cc(4, 8))
    with pytest.raises(TypeError, match="'smallest'"):
        sweep.binary(3)
    with pytest.raises(TypeError, match="unexpected keyword argument 'size_cc'"):
        sweep.binary(3, size_cc=2.0)


def test_a_small_grid_whose_best_design_is_known():
    """Ideal units, a cycle at 6 and 12 L/min: every design that covers the cycle
    without oversupply scores exactly 1; one that cannot go down to 6 L/min at 500 rpm
    oversupplies and scores the demanded over the delivered flow."""
    c = cycles.Cycle(np.array([0.0, 10.0, 20.0]), u.lpm(np.array([6.0, 12.0, 12.0])))
    base = dhp.FixedUnit.ideal(u.cc_per_rev(1.0))
    designs = [from_cc([4.0, 8.0]), from_cc([16.0]), from_cc([2.0])]
    f = sweep.run(designs, c, load_pressures=[u.mpa(10)], family=base)
    by = {
        tuple(round(u.to_cc_per_rev(x), 9) for x in r["displacements_m3_rad"]): r
        for r in f.iter_rows(named=True)
    }
    assert by[(4.0, 8.0)]["useful_efficiency"] == pytest.approx(1.0, rel=1e-12)
    assert by[(4.0, 8.0)]["covers_cycle"]
    # 16 cm³/rev at 500 rpm gives 8 L/min: 10 s at 6 L/min oversupplied, 10 s exact,
    # each at the relief valve's static pressure for the flow delivered (8 and 12 L/min).
    p8, p12 = (dhp._dhp.relief_static_pressure(u.mpa(10), u.lpm(q)) for q in (8.0, 12.0))
    expected = (6 * p8 + 12 * p12) / (8 * p8 + 12 * p12)
    assert by[(16.0,)]["useful_efficiency"] == pytest.approx(expected, rel=1e-9)
    # 2 cm³/rev reaches 3.4 L/min at 1700 rpm: it never covers the cycle.
    assert not by[(2.0,)]["covers_cycle"]
    assert by[(4.0, 8.0)]["flow_resolution_m3s"] == pytest.approx(u.lpm(2.0), rel=1e-9)
    # SI: the design's own displacements, and its total, as given.
    assert by[(4.0, 8.0)]["displacements_m3_rad"] == list(designs[0])
    assert by[(4.0, 8.0)]["total_displacement_m3_rad"] == sum(designs[0])


def test_pareto_on_a_known_set():
    frame = pl.DataFrame({"a": [1.0, 2.0, 3.0, 2.0, 0.5], "b": [5.0, 3.0, 4.0, 1.0, 6.0]})
    front = sweep.pareto(frame, {"a": "max", "b": "min"})
    assert sorted(zip(front["a"], front["b"], strict=True)) == [(2.0, 1.0), (3.0, 4.0)]
    with pytest.raises(dhp.InputError, match="'max' or 'min'"):
        sweep.pareto(frame, {"a": "up"})


def test_the_papers_design_scores_as_the_quasi_static_study():
    design = from_cc([4.0, 5.5, 8.0])
    f = sweep.run([design], cycles.paper(), [u.mpa(10), u.mpa(20)])
    qs = study.run(quasi_static=True).table.filter(pl.col("pump") == study.DHP)
    for load in (10.0, 20.0):
        a = f.filter(pl.col("load_pressure_pa") == u.mpa(load)).row(0, named=True)
        b = qs.filter(pl.col("load_pressure_pa") == u.mpa(load)).row(0, named=True)
        assert a["cycle_efficiency"] == pytest.approx(b["cycle_efficiency"], rel=1e-9)
        assert a["mean_eta_g"] == pytest.approx(b["mean_eta_g"], rel=1e-9)


def test_bad_designs_name_themselves():
    with pytest.raises(dhp.InputError, match=r"designs\[1\]"):
        sweep.run([from_cc([4.0]), (1e-6, -1.0)])
    with pytest.raises(dhp.InputError, match=r"designs\[0\]"):
        sweep.run([()])


def _designs():
    return sweep.grid(cc(2, 3, 4, 5, 5.5, 6, 8, 10, 12), [1, 2, 3])


def test_resume_skips_finished_chunks(tmp_path):
    out = tmp_path / "sweep"
    full = sweep.run(_designs(), out=out, chunk_size=40)
    files = sorted(out.glob("chunk-*.parquet"))
    assert len(files) == -(-len(_designs()) // 40)
    # Lose one chunk and corrupt another: the rerun recomputes both, nothing else.
    files[0].unlink()
    files[1].write_bytes(b"not parquet")
    stamps = {p: p.stat().st_mtime_ns for p in files[2:]}
    again = sweep.run(_designs(), out=out, chunk_size=40)
    assert again.equals(full)
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())
    with pytest.raises(dhp.InputError, match="different sweep"):
        sweep.run(_designs()[:10], out=out, chunk_size=40)


def _sweep_forever(out: str) -> None:
    # Small chunks so a kill lands mid-sweep.
    sweep.run(_designs() * 8, out=out, chunk_size=8)


@pytest.mark.slow
def test_a_killed_sweep_resumes_to_the_full_result(tmp_path):
    out = tmp_path / "killed"
    reference = sweep.run(_designs() * 8, chunk_size=8)
    ctx = mp.get_context("spawn")
    for _ in range(2):
        proc = ctx.Process(target=_sweep_forever, args=(str(out),))
        proc.start()
        deadline = time.time() + 60
        while time.time() < deadline and len(list(out.glob("chunk-*.parquet"))) < 3:
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.join()
    resumed = sweep.run(_designs() * 8, out=out, chunk_size=8)
    assert resumed.height == reference.height
    assert resumed.drop("design_id").equals(reference.drop("design_id"))
    assert resumed["design_id"].n_unique() == len(_designs()) * 8


def test_cli_sweep_with_the_example_config(tmp_path, capsys):
    from pathlib import Path

    from dhp.cli import main

    config = Path(__file__).resolve().parents[1] / "examples" / "sweep.toml"
    out = tmp_path / "results"
    assert main(["sweep", str(config), "--out", str(out), "--verify", "1"]) == 0
    frame = pl.read_parquet(out / "*.parquet")
    expected = sweep.grid(
        cc(2, 3, 4, 5.5, 6, 8, 10, 12, 14),
        [2, 3, 4],
        min_total=u.cc_per_rev(12),
        max_total=u.cc_per_rev(30),
    )
    assert frame.height == 2 * len(expected)
    verified = pl.read_csv(out / "verify.csv")
    assert verified["dynamic_useful"][0] == pytest.approx(
        verified["quasi_static_useful"][0], abs=0.05
    )
    assert "designs" in capsys.readouterr().out


@pytest.mark.parametrize("processes", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_dask_local_cluster_gives_the_identical_frame(processes):
    distributed = pytest.importorskip("distributed")
    designs = sweep.grid(cc(2, 4, 5.5, 8, 12), [2, 3])
    local = sweep.run(designs, chunk_size=7)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=processes, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = sweep.run(designs, chunk_size=7, executor=client)
    assert remote.equals(local)


def test_pumps_and_designs_pickle_for_workers(paper_dhp):
    import pickle

    assert pickle.loads(pickle.dumps(paper_dhp)).best(1e-4, 1e7) == paper_dhp.best(1e-4, 1e7)
    c = pickle.loads(pickle.dumps(cycles.paper()))
    assert np.array_equal(c.flows, cycles.paper().flows)


def test_optimize_beats_or_matches_the_grid():
    grid_best = sweep.run(sweep.grid(cc(1, 2, 4, 6, 8, 12, 16), 2))
    grid_best = (
        grid_best.filter(pl.col("covers_cycle"))
        .group_by("design_id")
        .agg(pl.col("useful_efficiency").mean())["useful_efficiency"]
        .max()
    )
    found = sweep.optimize(2, bounds=(u.cc_per_rev(1.0), u.cc_per_rev(16.0)), maxiter=25, seed=1)
    assert isinstance(found, sweep.OptimizeResult)
    assert found.useful_efficiency >= grid_best - 1e-3
    assert found.rows["covers_cycle"].all()
    # The result is the design it names: its rows are that design's, and they average to
    # the efficiency reported.
    assert found.rows["displacements_m3_rad"][0].to_list() == list(found.design)
    assert found.rows["useful_efficiency"].mean() == pytest.approx(found.useful_efficiency)
    assert all(u.cc_per_rev(1.0) <= d <= u.cc_per_rev(16.0) for d in found.design)
    with pytest.raises(AttributeError):
        found.useful_efficiency = 0.0  # frozen
    # The old keyword (cm³/rev) searches the same space: the same design, with a warning.
    with pytest.warns(DeprecationWarning, match=r"bounds_cc= is deprecated.*bounds="):
        old = sweep.optimize(2, bounds_cc=(1.0, 16.0), maxiter=25, seed=1)
    assert old.design == found.design
    with pytest.warns(DeprecationWarning, match="design_cc is deprecated"):
        assert old.design_cc == pytest.approx(tuple(u.to_cc_per_rev(d) for d in found.design))


def test_sweep_plots():
    from dhp import plot
    from tests.figures import assert_drawn

    frame = sweep.run(sweep.grid(cc(2, 3, 4, 5.5, 8, 10), [2, 3])).filter(
        pl.col("load_pressure_pa") == 10e6
    )
    front = sweep.pareto(
        frame.filter(pl.col("covers_cycle")),
        {"useful_efficiency": "max", "flow_resolution_m3s": "min"},
    )
    fig = plot.pareto_front(frame, front=front)
    assert_drawn(fig)
    # Every design is a point of the scatter, and the red line is the front.
    scatter, line = fig.axes[0].collections[0], fig.axes[0].lines[0]
    assert len(scatter.get_offsets()) == frame.height
    # Drawn in L/min (the frame is SI).
    np.testing.assert_array_equal(
        line.get_xdata(),
        u.to_lpm(front.sort("flow_resolution_m3s")["flow_resolution_m3s"].to_numpy()),
    )
    assert fig.axes[0].get_xlabel() == "flow_resolution [L/min]"
    assert_drawn(plot.design_map(frame))


def test_bad_sweep_arguments_are_input_errors():
    design = from_cc([4.0, 8.0])
    for kwargs, pattern in [
        ({"load_pressures": [-1.0]}, "load_pressures"),
        ({"load_pressures": "10"}, "load_pressures"),
        ({"family": ["azpw-4"]}, "family"),
        ({"cycles": ["paper"]}, r"cycles\[0\]"),
        ({"chunk_size": 0}, "chunk_size"),
    ]:
        with pytest.raises(dhp.InputError, match=pattern):
            sweep.run([design], **kwargs)
    with pytest.raises(dhp.InputError, match=r"designs\[0\]"):
        sweep.run([("a", "b")])
    with pytest.raises(dhp.InputError, match="n_units"):
        sweep.optimize(0)
    with pytest.raises(dhp.InputError, match="bounds: need 0 < low < high"):
        sweep.optimize(2, bounds=(u.cc_per_rev(4.0), u.cc_per_rev(2.0)))
    with pytest.raises(dhp.InputError, match="bounds_cc: need"), pytest.warns(DeprecationWarning):
        sweep.optimize(2, bounds_cc=(4.0, 2.0))
    with pytest.raises(dhp.InputError, match="give one"), pytest.warns(DeprecationWarning):
        sweep.optimize(2, bounds=(1e-6, 2e-6), bounds_cc=(1.0, 2.0))
    with pytest.raises(TypeError, match="unexpected keyword argument 'bound'"):
        sweep.optimize(2, bound=(1e-6, 2e-6))


@pytest.mark.filterwarnings("ignore::dhp.ExtrapolationWarning")
def test_frames_are_si_and_in_display_units_gives_the_units_people_read():
    c = cycles.random(10.0, seed=3)  # with pressures: its rows have no load pressure
    f = sweep.run([from_cc([4.0, 8.0]), from_cc([5.5])], [cycles.paper(), c], [u.mpa(10)])
    shown = sweep.in_display_units(f)
    renamed = {
        "displacements_m3_rad": "displacements_cc",
        "total_displacement_m3_rad": "total_displacement_cc",
        "load_pressure_pa": "load_pressure_mpa",
        "energy_in_j": "energy_in_kj",
        "flow_resolution_m3s": "flow_resolution_lpm",
    }
    assert [renamed.get(c, c) for c in f.columns if c in renamed] == [
        c for c in shown.columns if c in renamed.values()
    ]
    # Each value divided once, as numpy divides; nulls stay null; the rest untouched.
    np.testing.assert_array_equal(shown["energy_in_kj"], f["energy_in_j"].to_numpy() / 1e3)
    np.testing.assert_array_equal(
        shown["flow_resolution_lpm"], f["flow_resolution_m3s"].to_numpy() / u.M3S_PER_LPM
    )
    assert shown["load_pressure_mpa"].to_list() == [10.0, None, 10.0, None]
    assert shown["displacements_cc"].to_list() == [[4.0, 8.0], [4.0, 8.0], [5.5], [5.5]]
    assert shown["commutations"].equals(f["commutations"])
    assert shown["cycle_efficiency"].equals(f["cycle_efficiency"])
    # The frame's energies are the core's figures in J.
    pump = dhp.DigitalPump(
        [sweep.family_unit(sweep.designs.family_units(None), d) for d in from_cc([4.0, 8.0])]
    )
    s = dhp.score(pump, cycles.paper(), u.mpa(10))
    row = f.row(0, named=True)
    assert (row["energy_in_j"], row["energy_out_j"]) == pytest.approx((s.energy_in, s.energy_out))
