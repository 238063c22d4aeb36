"""The plant: DHP and VDP in their test circuits over a duty cycle."""

from __future__ import annotations

import math

import numpy as np
import polars as pl
import pytest
from scipy.optimize import brentq

import dhp
from dhp import catalog, cycles
from dhp import units as u


def _constant(q: float, duration: float) -> cycles.Cycle:
    return cycles.Cycle(np.array([0.0, duration]), np.array([q, q]), name="constant")


def _relief_static_pressure(q: float, cracking: float) -> float:
    """The paper's relief valve (Eq. 5–6) in steady state, solved independently."""
    d, cd, k, rho = 0.0025, 0.67, 10_000.0, 870.0
    area = math.pi * d * d / 4
    x0 = cracking * area / k

    def excess(p: float) -> float:
        x = min(max(p * area / k - x0, 0.0), 0.0015)
        return cd * math.pi * d * x * math.sqrt(2 * p / rho) - q

    return brentq(excess, cracking, cracking + 5e6, xtol=1e-3)


@pytest.mark.parametrize("load", [10e6, 20e6])
def test_steady_state_agrees_with_the_static_engine(paper_dhp, load):
    q = u.lpm(10.0)
    result = dhp.simulate(paper_dhp, _constant(q, 4.0), load)
    end = result.frame.filter(pl.col("t") >= 3.5)
    flow, pressure, speed = (end[c].mean() for c in ("flow", "pressure", "speed"))
    # The relief valve's static characteristic gives the pressure for the flow.
    assert pressure == pytest.approx(_relief_static_pressure(flow, load), rel=1e-3)
    # The controller's choice at that pressure is the static engine's.
    static = paper_dhp.best(q, pressure)
    assert end["active"].to_list() == [static.combination_mask] * end.height
    assert speed == pytest.approx(static.speed, rel=1e-6)
    # Delivered flow: the demand, less the extra leakage at the check valve's pressure
    # drop (the engine plans at system pressure; the units run ~0.3 MPa above it).
    assert flow == pytest.approx(q, rel=5e-3)
    assert flow <= q


def test_vdp_steady_state(paper_vdp):
    q = u.lpm(12.0)
    result = dhp.simulate(paper_vdp, _constant(q, 4.0), u.mpa(10))
    end = result.frame.filter(pl.col("t") >= 3.5)
    pressure = end["pressure"].mean()
    assert pressure == pytest.approx(_relief_static_pressure(q, u.mpa(10)), rel=1e-3)
    assert end["flow"].mean() == pytest.approx(q, rel=1e-3)
    static = paper_vdp.best(q, pressure)
    assert end["displacement_fraction"].mean() == pytest.approx(
        static.displacement_fraction, rel=1e-3
    )


@pytest.mark.parametrize("load", [10e6, 20e6])
def test_energy_balance_over_the_paper_cycle(paper_dhp, paper_vdp, load):
    for pump in (paper_dhp, paper_vdp):
        s = dhp.simulate(pump, cycles.paper(), load).summary
        accounted = (
            s.energy_pump_loss + s.energy_valve_loss + s.energy_relief + s.energy_stored_change
        )
        assert accounted == pytest.approx(s.energy_in, rel=1e-2)
        assert abs(s.energy_balance_error) < 1e-2
        assert 0.3 < s.cycle_efficiency < 0.95


def test_a_commutation_is_delayed_by_the_dead_times_and_settles(paper_dhp):
    window = cycles.Cycle(np.array([5.0, 6.0, 8.0]), u.lpm(np.array([2.0, 5.0, 5.0])), name="step")
    frame = dhp.simulate(paper_dhp, window, u.mpa(10), output_period=1e-3).frame
    before = frame.filter(pl.col("t") < 6.0)["active"].unique().to_list()
    after = frame.filter(pl.col("t") > 6.02)["active"].unique().to_list()
    assert len(before) == 1 and len(after) == 1 and before != after
    (was,), (now,) = before, after
    new = next(i for i in range(3) if now >> i & 1 and not was >> i & 1)
    old = next(i for i in range(3) if was >> i & 1 and not now >> i & 1)
    switch = frame.filter(pl.col("active") == now)["t"].min()  # the control instant

    def flow_at(unit: int, t: float) -> float:
        return frame.filter((pl.col("t") - t).abs() < 5e-4)[f"flow_unit_{unit}"].item()

    final_new = frame.filter(pl.col("t") > 7.5)[f"flow_unit_{new}"].mean()
    final_old = frame.filter(pl.col("t") < 5.9)[f"flow_unit_{old}"].mean()
    # Energising takes 0.03 s before the spool moves: no delivery from the new unit yet.
    assert flow_at(new, switch + 0.025) < 0.05 * final_new
    assert flow_at(new, switch + 0.1) > 0.5 * final_new
    # Releasing takes 0.067 s: the old unit keeps delivering until then.
    assert flow_at(old, switch + 0.06) > 0.5 * final_old
    assert flow_at(old, switch + 0.3) < 0.05 * final_old
    # A flow transient at the commutation (the paper's figure 9 peaks), then it settles.
    transient = frame.filter((pl.col("t") > switch) & (pl.col("t") < switch + 0.5))
    error = (transient["flow"] - transient["demand"]).abs().max()
    assert error > u.lpm(0.5)
    late = frame.filter(pl.col("t") > 7.5)
    assert ((late["flow"] - late["demand"]).abs() < u.lpm(0.05)).all()


@pytest.mark.parametrize("lpm", [0.5, 2.0, 25.0])
def test_steady_demand_neither_chatters_nor_drifts(paper_dhp, lpm):
    # At low flow the active unit's check valve sits near its cracking point and the
    # relief spool near its seat, the places where a switched model chatters: a spool
    # bouncing on its stop or a valve closing and reopening shows up as rejected and
    # tiny steps, and as flow ripple.
    duration = 3.0
    result = dhp.simulate(paper_dhp, _constant(u.lpm(lpm), duration), u.mpa(10), output_period=1e-3)
    control_instants = duration / 0.01
    assert result.summary.steps <= 1.2 * control_instants
    assert result.summary.rejected_steps <= 5
    settled = result.frame.filter(pl.col("t") > 1.0)
    assert settled["active"].n_unique() == 1
    assert settled["flow"].max() - settled["flow"].min() < u.lpm(1e-3)


def test_swash_plate_reaches_63_percent_at_tau(paper_vdp):
    step = cycles.Cycle(np.array([0.0, 1.0, 3.0]), u.lpm(np.array([5.0, 20.0, 20.0])), name="step")
    frame = dhp.simulate(paper_vdp, step, u.mpa(10), output_period=5e-4).frame
    eps = frame["displacement_fraction"].to_numpy()
    t = frame["t"].to_numpy()
    e0 = eps[t < 1.0][-1]
    e1 = eps[t > 2.8].mean()
    start = 1.0  # the control instant at the step
    crossing = t[np.argmax((t > start) & (eps >= e0 + (1 - math.exp(-1)) * (e1 - e0)))]
    # ε_ref is re-solved every 10 ms at the measured pressure, so the target drifts a little.
    assert crossing - start == pytest.approx(paper_vdp.tau, abs=0.012)


def test_zero_demand_is_standby(paper_dhp):
    frame = dhp.simulate(paper_dhp, _constant(0.0, 1.0), u.mpa(10)).frame
    assert (frame["active"] == 0).all()
    assert frame["speed"].to_numpy() == pytest.approx(u.rpm(1000))
    assert frame["flow"].abs().max() < u.lpm(0.01)
    assert (frame["power_in"] > 0).all()


def test_motor_lag_smooths_the_speed(paper_dhp):
    window = cycles.Cycle(np.array([0.0, 0.5, 1.5]), u.lpm(np.array([10.0, 20.0, 20.0])))
    ideal = dhp.simulate(paper_dhp, window, u.mpa(10), output_period=1e-3).frame
    lagged = dhp.simulate(paper_dhp, window, u.mpa(10), output_period=1e-3, motor_tau=0.05).frame
    jump = lambda f: np.abs(np.diff(f["speed"].to_numpy())).max()  # noqa: E731
    assert jump(lagged) < 0.2 * jump(ideal)
    assert lagged["speed"][-1] == pytest.approx(ideal["speed"][-1], rel=1e-3)


def test_fixed_step_mode_agrees_with_adaptive(paper_dhp):
    window = cycles.Cycle(np.array([5.0, 6.0, 7.0]), u.lpm(np.array([2.0, 5.0, 5.0])))
    paper = dhp.ControlSettings.paper()  # its speed steps: the hardest case for BDF2
    adaptive = dhp.simulate(paper_dhp, window, u.mpa(10), control=paper)
    fixed = dhp.simulate(
        paper_dhp,
        window,
        u.mpa(10),
        control=paper,
        integrator=dhp.IntegratorSettings(fixed_step=2e-5),
    )
    a, f = adaptive.frame["pressure"].to_numpy(), fixed.frame["pressure"].to_numpy()
    assert np.sqrt(np.mean((a - f) ** 2)) / f.mean() < 1e-3
    # Energies across the commutation: the fixed-step (BDF2) run conserves energy and
    # agrees with the adaptive one in every channel (before BDF2 and the Newton fix,
    # the valve losses came out 9x too large here, a 16 % balance error).
    sa, sf = adaptive.summary, fixed.summary
    assert abs(sf.energy_balance_error) < 1e-4
    for name in ("energy_in", "energy_pump_loss", "energy_valve_loss", "energy_relief"):
        assert getattr(sf, name) == pytest.approx(getattr(sa, name), rel=2e-3), name


def test_paper_cycle_is_a_reconstruction_in_the_stated_range():
    c = cycles.paper()
    assert c.duration == 60.0
    assert u.to_lpm(c.flows.min()) == pytest.approx(2.0)
    assert u.to_lpm(c.flows.max()) == pytest.approx(25.0)
    t = np.linspace(0, 60, 60001)[:-1]
    assert np.mean(c.demand(t) <= u.lpm(3.0)) > 0.5  # long low-flow periods


def test_cycle_files_and_their_errors(tmp_path):
    good = tmp_path / "cycle.csv"
    good.write_text("t_s,flow_lpm\n0,2\n5,10\n10,2\n")
    c = cycles.read(good)
    assert c.name == "cycle" and c.demand(6.0) == pytest.approx(u.lpm(10))
    assert cycles.read(good, "linear").demand(2.5) == pytest.approx(u.lpm(6))
    back = tmp_path / "back.csv"
    back.write_text("t_s,flow_lpm\n0,2\n5,10\n5,2\n")
    with pytest.raises(
        dhp.InputError, match=r"back\.csv:4: row 3, column .t_s.: time 5 s does not increase"
    ):
        cycles.read(back)
    negative = tmp_path / "neg.csv"
    negative.write_text("t_s,flow_m3s\n0,1e-4\n1,-1e-5\n")
    with pytest.raises(dhp.InputError, match=r"row 2, column .flow_m3s.*negative"):
        cycles.read(negative)
    missing = tmp_path / "nocol.csv"
    missing.write_text("time,flow_lpm\n0,1\n1,2\n")
    with pytest.raises(dhp.InputError, match="t_s"):
        cycles.read(missing)
    with pytest.raises(dhp.InputError, match="output_period"):
        dhp.simulate(dhp.DigitalPump([dhp.FixedUnit.ideal(1e-6)]), c, 1e7, output_period=0)


@pytest.mark.parametrize("step", [1e-5, 2e-5, 1e-4, 1e-3])
def test_fixed_steps_get_through_jumps_by_splitting_them(paper_dhp, step):
    """Fixed steps that Newton cannot take (a commutation at 6 s, the ideal motor's drop
    from 1470 to 500 rpm on one 8 cm³/rev unit) are split into substeps up to the next
    grid point: every step finishes, and the energies converge on the adaptive run's as
    the step shrinks (measured: shaft energy within 2e-6 at 1e-5 s, 6e-4 at 1e-3 s)."""
    window = cycles.Cycle(np.array([5.5, 6.0, 7.5]), u.lpm(np.array([2.0, 5.0, 5.0])))
    drop = cycles.Cycle(np.array([0.0, 1.0, 2.0]), u.lpm(np.array([25.0, 2.0, 2.0])))
    one = dhp.DigitalPump([catalog.load("azpw-8")])
    for pump, cycle in ((paper_dhp, window), (one, drop)):
        adaptive = dhp.simulate(pump, cycle, u.mpa(20)).summary
        fixed = dhp.simulate(
            pump, cycle, u.mpa(20), integrator=dhp.IntegratorSettings(fixed_step=step)
        ).summary
        tolerance = 1e-4 if step <= 1e-4 else 1e-3
        assert fixed.energy_in == pytest.approx(adaptive.energy_in, rel=tolerance)
        assert abs(fixed.energy_balance_error) < tolerance
        assert fixed.steps >= cycle.duration / step


@pytest.mark.parametrize("load", [10e6, 20e6])
def test_useful_efficiency_never_credits_flow_that_was_not_delivered(load):
    """A pump that cannot keep up (one 4 cm³/rev unit, 6.8 L/min at 1700 rpm, asked for
    20 L/min): useful output is ∫p·min(delivered, demanded), so useful efficiency stays
    at the cycle efficiency (all it delivers is useful) in the plant and the scorer."""
    small = dhp.DigitalPump([catalog.load("azpw-4")])
    cycle = _constant(u.lpm(20.0), 3.0)
    for summary in (dhp.simulate(small, cycle, load).summary, dhp.score(small, cycle, load)):
        assert summary.time_by_status["above_maximum"] == pytest.approx(3.0)
        assert summary.useful_efficiency <= summary.cycle_efficiency * (1 + 1e-9)
        assert summary.useful_efficiency == pytest.approx(summary.cycle_efficiency, rel=1e-3)
        # The shortfall is the demand it could not deliver: about two thirds.
        assert summary.shortfall == pytest.approx(1 - 6.8 / 20, abs=0.03)
    # Oversupply (8 cm³/rev at 500 rpm for 1 L/min) is paid for: useful < delivered.
    big = dhp.DigitalPump([catalog.load("azpw-8")])
    s = dhp.score(big, _constant(u.lpm(1.0), 3.0), load)
    assert s.useful_efficiency < 0.4 * s.cycle_efficiency


def test_the_vdp_as_the_paper_ran_it(paper_vdp):
    """Nominal displacement reference ε = q/(ω·D): at most 86 % on the paper's cycle
    (25 L/min), and the leakage is not made up, so the delivered flow falls short."""
    nominal = dhp.VariableDisplacementPump(paper_vdp.unit, reference="nominal")
    assert nominal.reference == "nominal" and paper_vdp.reference == "compensated"
    for load in (10e6, 20e6):
        r = dhp.simulate(nominal, cycles.paper(), load)
        eps = r.frame["displacement_fraction"].max()
        assert eps == pytest.approx(u.lpm(25.0) / (u.rpm(1050.0) * u.cc_per_rev(28.0)), rel=1e-6)
        assert eps <= 0.86
        top = r.frame.filter((pl.col("demand") > u.lpm(24.9)) & (pl.col("t") > 25.0))
        assert top["flow"].mean() < u.lpm(25.0) * 0.99
        assert r.summary.shortfall > 0.01
        compensated = dhp.simulate(paper_vdp, cycles.paper(), load)
        assert compensated.frame["displacement_fraction"].max() > eps
        assert compensated.summary.shortfall < r.summary.shortfall
    with pytest.raises(dhp.InputError, match="reference"):
        dhp.VariableDisplacementPump(paper_vdp.unit, reference="closed-loop")
