"""The operating-point engine: DigitalPump and VariableDisplacementPump."""

from __future__ import annotations

import pickle

import numpy as np
import polars as pl
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dhp
from dhp import units as u

from .conftest import PAPER_DISPLACEMENTS


def test_worked_check_five_combinations_at_6_lpm(ideal_dhp):
    q = 1e-4
    cands = ideal_dhp.candidates(q, u.mpa(10))
    assert sorted(c.combination for c in cands) == [(0,), (0, 1), (0, 2), (1,), (2,)]
    for c in cands:
        d = sum(PAPER_DISPLACEMENTS[i] for i in c.combination)
        assert c.speed == pytest.approx(q / d, rel=1e-12)
        assert c.eta_g == pytest.approx(1.0, rel=1e-12)
    # {P2,P3} and {P1,P2,P3} would need less than 500 rpm.
    for combo in [(1, 2), (0, 1, 2)]:
        assert q / ideal_dhp.displacement_of(combo) < u.rpm(500)


def _delivered(pump: dhp.DigitalPump, point: dhp.OperatingPoint, p: float) -> float:
    return sum(pump.units[i].flow(point.speed, p) for i in point.combination)


def test_feasible_points_deliver_the_demand_within_limits(paper_dhp):
    rng = np.random.default_rng(3)
    lo, hi = paper_dhp.speed_range
    for q, p in zip(
        u.lpm(rng.uniform(1.5, 30, 300)), u.mpa(rng.uniform(0.5, 25, 300)), strict=True
    ):
        best = paper_dhp.best(q, p)
        if best.status != "feasible":
            continue
        assert _delivered(paper_dhp, best, p) == pytest.approx(q, rel=1e-9)
        assert lo <= best.speed <= hi
        assert 0 < best.eta_g <= best.eta_v <= 1 and best.eta_m <= 1
        assert best.power_out == pytest.approx(p * q, rel=1e-12)
        assert best.eta_g == pytest.approx(best.power_out / best.power_in, rel=1e-12)


def test_vented_units_drag_counts_in_the_torque(paper_dhp):
    p = u.mpa(10)
    best = paper_dhp.best(u.lpm(3), p)
    assert len(best.combination) == 1  # two units vented
    expected = sum(
        unit.torque(best.speed, p if i in best.combination else 0.0)
        for i, unit in enumerate(paper_dhp.units)
    )
    assert best.torque == pytest.approx(expected, rel=1e-12)
    (active,) = best.combination
    assert best.torque > paper_dhp.units[active].torque(best.speed, p)


def test_brute_force_over_a_fine_speed_grid_never_beats_best(paper_dhp):
    """Independent search: every combination on a 0.05-rpm grid, flow matched by
    interpolation between grid speeds. It may not beat `best` by more than its grid
    error (power varies by < 0.01 % between neighbouring grid speeds)."""
    speeds = u.rpm(np.arange(500.0, 1700.0 + 1e-9, 0.05))
    rng = np.random.default_rng(11)
    for q, p in zip(u.lpm(rng.uniform(2, 28, 25)), u.mpa(rng.uniform(5, 22, 25)), strict=True):
        best = paper_dhp.best(q, p)
        brute = np.inf
        for combo in paper_dhp.combinations():
            flow = sum(paper_dhp.units[i].flow(speeds, p) for i in combo)
            torque = sum(
                unit.torque(speeds, p if i in combo else 0.0)
                for i, unit in enumerate(paper_dhp.units)
            )
            ok = np.flatnonzero(flow >= q)
            if ok.size:
                k = ok[0]  # first grid speed that delivers q: power at most one step high
                brute = min(brute, float(torque[k] * speeds[k]))
        if best.status == "feasible":
            assert best.power_in <= brute * (1 + 1e-4)
        else:
            assert brute == np.inf or best.status != "feasible"


def test_reordering_units_changes_only_the_indices(gear_units):
    a = dhp.DigitalPump(gear_units)
    order = [2, 0, 1]
    b = dhp.DigitalPump([gear_units[i] for i in order])
    rng = np.random.default_rng(5)
    for q, p in zip(u.lpm(rng.uniform(2, 28, 100)), u.mpa(rng.uniform(2, 24, 100)), strict=True):
        x, y = a.best(q, p), b.best(q, p)
        assert x.status == y.status
        assert x.combination == tuple(sorted(order[i] for i in y.combination))
        assert x.power_in == pytest.approx(y.power_in, rel=1e-12)


def test_statuses_and_standby(paper_dhp):
    standby = paper_dhp.best(0.0, u.mpa(10))
    assert standby.status == "standby" and standby.combination == ()
    assert standby.speed == pytest.approx(u.rpm(1000))
    assert standby.power_in > 0 and standby.eta_g == 0
    assert paper_dhp.best(u.lpm(0.5), u.mpa(10)).status == "below_minimum"
    assert paper_dhp.best(u.lpm(60), u.mpa(10)).status == "above_maximum"
    least, most = paper_dhp.flow_range(u.mpa(10))
    assert least < u.lpm(2) < u.lpm(25) < most


@pytest.mark.parametrize(
    "bad", [(float("nan"), 1e7), (1e-4, float("inf")), (-1e-4, 1e7), (1e-4, -1.0)]
)
def test_bad_demands_are_errors_not_nan(paper_dhp, bad):
    with pytest.raises(dhp.InputError):
        paper_dhp.best(*bad)
    with pytest.raises(dhp.InputError):
        paper_dhp.best_many(np.array([1e-4, bad[0]]), np.array([1e7, bad[1]]))


def test_best_many_matches_best_point_by_point(paper_dhp):
    rng = np.random.default_rng(9)
    q = u.lpm(rng.uniform(0, 32, 2000))
    q[:10] = 0.0
    p = u.mpa(rng.uniform(0, 25, 2000))
    frame = paper_dhp.best_many(q, p)
    assert frame.height == 2000
    assert frame.columns[:4] == ["status", "combination", "n_active", "speed"]
    for k in range(0, 2000, 37):
        point = paper_dhp.best(q[k], p[k])
        row = frame.row(k, named=True)
        assert row["status"] == point.status
        assert row["combination"] == sum(1 << i for i in point.combination)
        if point.served:
            assert row["speed"] == point.speed
            assert row["eta_g"] == point.eta_g
        else:
            assert row["speed"] is None
    # non-contiguous and integer-valued inputs are accepted
    again = paper_dhp.best_many(q[::2].copy(), p[::2])
    assert again["power_in"].equals(frame["power_in"].gather_every(2))
    ints = paper_dhp.best_many(np.array([0, 0]), np.array([10_000_000, 20_000_000]))
    assert ints["status"].to_list() == ["standby", "standby"]


def test_fixed_speed_mode_is_the_papers_figure_3a(gear_units):
    pump = dhp.DigitalPump(gear_units, speeds=[u.rpm(1500)])
    assert pump.speeds == [pytest.approx(u.rpm(1500))]
    p = u.mpa(10)
    flows = sorted(pump.evaluate(c, u.rpm(1500), p).flow for c in pump.combinations())
    for q in u.lpm(np.array([3.0, 7.0, 12.0, 20.0])):
        best = pump.best(q, p)
        assert best.status == "feasible"
        assert best.speed == pytest.approx(u.rpm(1500))
        assert best.flow >= q
        # the least flow at or above the demand among the seven fixed-speed flows
        assert best.flow == pytest.approx(min(f for f in flows if f >= q), rel=1e-12)


def test_discrete_speed_mode_picks_the_lowest_sufficient_step(gear_units):
    steps = u.rpm(np.array([600.0, 900.0, 1200.0, 1500.0]))
    pump = dhp.DigitalPump(gear_units, speeds=steps)
    p = u.mpa(15)
    for q in u.lpm(np.array([4.0, 9.0, 17.0])):
        best = pump.best(q, p)
        assert best.flow >= q
        assert any(best.speed == pytest.approx(s) for s in steps)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"speed_range": (u.rpm(1700), u.rpm(500))}, "speed_range"),
        ({"speeds": [u.rpm(100)]}, "speeds"),
        ({"standby_speed": 0.0}, "standby_speed"),
        ({"speed_range": (float("nan"), 100.0)}, "speed_min"),
    ],
)
def test_bad_pump_settings(gear_units, kwargs, pattern):
    with pytest.raises(dhp.InputError, match=pattern):
        dhp.DigitalPump(gear_units, **kwargs)


def test_unit_count_limits():
    with pytest.raises(dhp.InputError, match="1 to 12 units"):
        dhp.DigitalPump([])
    with pytest.raises(dhp.InputError, match="1 to 12 units"):
        dhp.DigitalPump([dhp.FixedUnit.ideal(1e-6)] * 13)
    big = dhp.DigitalPump([dhp.FixedUnit.ideal(1e-7 * (i + 1)) for i in range(12)])
    assert len(big.combinations()) == 4095
    assert big.best(u.lpm(20), u.mpa(10)).status == "feasible"


def test_pumps_pickle(paper_dhp, paper_vdp):
    a = pickle.loads(pickle.dumps(paper_dhp))
    assert a.best(1e-4, 1e7) == paper_dhp.best(1e-4, 1e7)
    b = pickle.loads(pickle.dumps(paper_vdp))
    assert b.best(1e-4, 1e7) == paper_vdp.best(1e-4, 1e7)


# --- the variable-displacement pump -------------------------------------------------


def test_vdp_solves_the_displacement(paper_vdp):
    unit = paper_vdp.unit
    for q_lpm in (2.0, 8.0, 15.0, 25.0):
        for p in (u.mpa(10), u.mpa(20)):
            q = u.lpm(q_lpm)
            point = paper_vdp.best(q, p)
            assert point.status == "feasible"
            assert point.speed == pytest.approx(u.rpm(1050))
            assert unit.flow(point.speed, p, point.displacement_fraction) == pytest.approx(
                q, rel=1e-9
            )
            assert point.torque == pytest.approx(
                unit.torque(point.speed, p, point.displacement_fraction), rel=1e-12
            )
    assert paper_vdp.best(u.lpm(40), u.mpa(10)).status == "above_maximum"


def test_vdp_ideal_is_exact():
    pump = dhp.VariableDisplacementPump(dhp.VariableUnit.ideal(u.cc_per_rev(28)))
    point = pump.best(u.lpm(14.7), u.mpa(10))
    assert point.displacement_fraction == pytest.approx(14.7 / (28e-3 * 1050), rel=1e-12)
    assert point.eta_g == pytest.approx(1.0, rel=1e-12)


def test_vdp_best_many(paper_vdp):
    q = u.lpm(np.linspace(0, 30, 31))
    frame = paper_vdp.best_many(q, np.full(31, u.mpa(20)))
    assert "displacement_fraction" in frame.columns and "combination" not in frame.columns
    assert frame["status"][0] == "standby"
    assert frame.filter(pl.col("status") == "feasible")["displacement_fraction"].is_sorted()


# --- random demands and odd arrays -------------------------------------------------


finite = st.floats(min_value=0.0, max_value=1e-2, allow_nan=False, allow_infinity=False)
pressure = st.floats(min_value=0.0, max_value=5e7, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(q=finite, p=pressure)
def test_best_never_gives_nan_or_out_of_range(paper_dhp, q, p):
    point = paper_dhp.best(q, p)
    values = [point.speed, point.eta_v, point.eta_m, point.eta_g, point.torque, point.power_in]
    assert all(np.isfinite(values))
    assert 0.0 <= point.eta_g <= point.eta_v <= 1.0 and point.eta_m <= 1.0
    if point.status == "feasible":
        lo, hi = paper_dhp.speed_range
        assert lo <= point.speed <= hi


def test_empty_mismatched_and_odd_arrays(paper_dhp):
    assert paper_dhp.best_many(np.array([]), np.array([])).height == 0
    with pytest.raises(dhp.InputError, match="broadcast"):
        paper_dhp.best_many(np.zeros(3), np.zeros(4))
    ints = paper_dhp.best_many(np.array([0, 0], dtype=np.int64), 10_000_000)
    assert ints.height == 2
    f32 = paper_dhp.best_many(np.full(3, 1e-4, dtype=np.float32), np.full(3, 1e7))
    assert (f32["status"] == "feasible").all()
    strided = np.full(10, 1e-4)[::3]
    assert paper_dhp.best_many(strided, 1e7).height == 4
