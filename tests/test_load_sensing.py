"""The load-sensing load (issue 15): a cycle with pressures runs through a metering
orifice into the load, ``margin`` below the cycle's pump pressure, in the scorer and the
plant alike, and the accounting closes."""

from __future__ import annotations

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import cycles
from dhp import units as u

MARGIN = cycles.LS_MARGIN  # the default load-sensing margin, Pa


def _steady(q: float, p: float, duration: float = 4.0) -> cycles.Cycle:
    t = np.array([0.0, duration])
    return cycles.Cycle(t, np.array([q, q]), pressures=np.array([p, p]), name="steady")


def _slow() -> cycles.Cycle:
    """Flow and pressure moving slowly against the plant's time constants (tens of
    seconds against milliseconds), so the dynamics add little to the quasi-static
    answer."""
    t = np.linspace(0.0, 60.0, 61)
    q = u.lpm(14.0 + 8.0 * np.sin(2 * np.pi * t / 60.0))
    p = 12e6 + 5e6 * np.cos(2 * np.pi * t / 40.0)
    return cycles.Cycle(t, q, pressures=p, interpolation="linear", name="slow")


def test_score_on_a_steady_point_is_the_hand_computed_split(paper_dhp):
    # The digital pump delivers the demand exactly where it is feasible, so the system
    # settles at the cycle's pressure: the actuators take (p − margin)·q, the orifice
    # margin·q, nothing goes through the safety valve.
    q, p, duration = u.lpm(18.0), 15e6, 4.0
    s = dhp.score(paper_dhp, _steady(q, p, duration))
    assert s.time_by_status["feasible"] == pytest.approx(duration)
    assert s.energy_load == pytest.approx((p - MARGIN) * q * duration, rel=1e-6)
    assert s.energy_metering == pytest.approx(MARGIN * q * duration, rel=1e-6)
    assert s.energy_relief == pytest.approx(0.0, abs=1e-6 * s.energy_in)
    assert s.energy_out == pytest.approx(p * q * duration, rel=1e-6)
    assert abs(s.energy_balance_error) < 1e-9


def test_the_margin_is_a_setting_and_caps_at_the_pressure(paper_dhp):
    q, duration = u.lpm(18.0), 2.0
    s = dhp.score(paper_dhp, _steady(q, 15e6, duration), load_sensing=dhp.LoadSensing(margin=1e6))
    assert s.energy_metering == pytest.approx(1e6 * q * duration, rel=1e-6)
    # Below the margin the whole pressure is the orifice's drop: the load gets nothing.
    low = dhp.score(paper_dhp, _steady(q, 1.2e6, duration))
    assert low.energy_load == pytest.approx(0.0, abs=1e-9 * low.energy_in)
    assert low.energy_metering == pytest.approx(1.2e6 * q * duration, rel=1e-6)


def test_the_plant_sits_at_the_cycles_pressure_in_steady_windows(paper_dhp):
    q, p = u.lpm(18.0), 15e6
    r = dhp.simulate(paper_dhp, _steady(q, p))
    assert r.load_pressure is None and r.load_label == "load sensing"
    end = r.frame.filter(pl.col("t") >= 3.0)
    # The check and on/off valves sit between the pumps and the system, so the system
    # pressure is the cycle's within a small share of the margin (the orifice's
    # characteristic: 1 % of flow is 2 % of the margin's pressure).
    assert end["pressure"].mean() == pytest.approx(p, abs=0.02 * MARGIN)
    assert end["flow"].mean() == pytest.approx(q, rel=0.01)
    assert end["metering_flow"].mean() == pytest.approx(q, rel=0.01)
    assert end["relief_flow"].max() < 1e-3 * q  # the safety valve stays shut
    assert abs(r.summary.energy_balance_error) < 1e-4


def test_score_and_simulate_agree_on_a_slowly_varying_cycle(paper_dhp, paper_vdp):
    cycle = _slow()
    for pump in (paper_dhp, paper_vdp):
        quasi = dhp.score(pump, cycle)
        plant = dhp.simulate(pump, cycle).summary
        # Closed to the quadrature of the step (2e-6 for the VDP, whose steps span a
        # control period); an orifice change booked on the wrong side of its instant
        # showed as 1.5e-4.
        assert abs(plant.energy_balance_error) < 2e-5, pump
        # The plant adds the digital pump's valve drops (1.4 % of its shaft energy here,
        # 2.0 % more shaft energy in all) and short transients after each change of the
        # orifice (0.4 % on the load's work, 1 % on the metering); the rest must be the
        # same decision on the same maps.
        assert plant.energy_in == pytest.approx(quasi.energy_in, rel=0.03), pump
        assert plant.energy_load == pytest.approx(quasi.energy_load, rel=0.01), pump
        assert plant.energy_metering == pytest.approx(quasi.energy_metering, rel=0.02), pump
        assert plant.mean_eta_g == pytest.approx(quasi.mean_eta_g, abs=0.005), pump
        assert plant.commutations == quasi.commutations, pump
        assert plant.volume_demanded == pytest.approx(quasi.volume_demanded, rel=1e-6)


def test_a_cycle_with_pressures_takes_no_load_pressure(paper_dhp):
    cycle = _steady(u.lpm(10.0), 12e6, 1.0)
    for run in (dhp.score, dhp.simulate):
        with pytest.raises(dhp.InputError, match="load_pressure"):
            run(paper_dhp, cycle, 10e6)


def test_a_flow_only_cycle_needs_a_load_pressure_and_takes_no_margin(paper_dhp):
    cycle = cycles.Cycle(np.array([0.0, 1.0]), np.array([1e-4, 1e-4]))
    for run in (dhp.score, dhp.simulate):
        with pytest.raises(dhp.InputError, match="load_pressure"):
            run(paper_dhp, cycle)
        for sensing in (dhp.LoadSensing(margin=1e6), dhp.LoadSensing(relief_pressure=20e6)):
            with pytest.raises(dhp.InputError, match=r"^load_sensing: only a cycle with pressures"):
                run(paper_dhp, cycle, 10e6, load_sensing=sensing)


@pytest.mark.parametrize("bad", [np.array([10e6, 12e6]), [10e6, 12e6]])
def test_an_array_load_pressure_says_where_pressures_go(paper_dhp, bad):
    cycle = cycles.Cycle(np.array([0.0, 1.0]), np.array([1e-4, 1e-4]))
    with pytest.raises(dhp.InputError, match=r"load_pressure:.*pressures="):
        dhp.score(paper_dhp, cycle, bad)


@pytest.mark.parametrize(
    ("settings", "name"),
    [
        ({"relief_pressure": 10e6}, "relief_pressure"),  # below the cycle's 12 MPa
        ({"margin": -1.0}, "margin"),
        ({"margin": float("nan")}, "margin"),
        ({"margin": "2e6"}, "margin"),
    ],
)
def test_bad_load_sensing_settings_are_named(paper_dhp, settings, name):
    cycle = _steady(u.lpm(10.0), 12e6, 1.0)
    with pytest.raises(dhp.InputError, match=rf"^{name}: "):
        dhp.score(paper_dhp, cycle, load_sensing=dhp.LoadSensing(**settings))
