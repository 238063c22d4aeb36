"""Actuator traces in (issue 15): cylinders and motors over time become the pump's demand
as a single-pump load-sensing system sees it, with the metering loss per actuator.

Every case is a hand-made trace whose answer is worked out in the test."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dhp
from dhp import cycles
from dhp import units as u

A_P, A_R = 2e-3, 1.2e-3  # m²: a 50 mm bore with a 32 mm rod, about
MARGIN = cycles.LS_MARGIN
T = np.linspace(0.0, 4.0, 41)
N = T.size
DURATION = 4.0


def full(value: float) -> np.ndarray:
    return np.full(N, value)


def cylinder(name: str = "boom", force: float = 2e4, velocity: float = 0.1) -> cycles.Cylinder:
    return cycles.Cylinder(name, A_P, A_R, force=full(force), velocity=full(velocity))


def only(out: cycles.ActuatorCycle, column: str, row: int = 0) -> float:
    return float(out.report[column][row])


def test_a_cylinder_extending_against_a_constant_force():
    out = cycles.from_actuators(T, [cylinder(force=2e4, velocity=0.1)])
    q, p = A_P * 0.1, 2e4 / A_P  # 2e-4 m³/s (12 L/min) at 10 MPa
    np.testing.assert_allclose(out.cycle.flows, q, rtol=1e-12)
    np.testing.assert_allclose(out.cycle.pressures, p + MARGIN, rtol=1e-12)
    assert only(out, "energy_used_j") == pytest.approx(p * q * DURATION, rel=1e-12)  # 8 kJ
    assert only(out, "metering_loss_j") == pytest.approx(MARGIN * q * DURATION, rel=1e-12)
    assert out.pump_energy_j == pytest.approx((p + MARGIN) * q * DURATION, rel=1e-12)
    assert only(out, "peak_flow_lpm") == pytest.approx(12.0)
    assert only(out, "peak_pressure_mpa") == pytest.approx(10.0)
    assert out.cycle.interpolation == "linear" and out.cycle.name == "actuators"


def test_the_velocity_of_a_position_trace_is_its_central_difference():
    t = np.array([0.0, 0.1, 0.25, 0.5, 0.6, 1.0])
    x = 0.05 + 0.3 * t**2  # always extending after t = 0
    boom = cycles.Cylinder("boom", A_P, A_R, force=np.full(t.size, 1e4), position=x)
    out = cycles.from_actuators(t, [boom], load_sensing=dhp.LoadSensing(moving_flow=0.0))
    v = np.gradient(x, t)
    np.testing.assert_allclose(out.cycle.flows, A_P * np.maximum(v, 0.0), rtol=1e-12)
    # Interior points are exact for a parabola: v = 0.6 t.
    np.testing.assert_allclose(v[1:-1], 0.6 * t[1:-1], rtol=1e-12)


def test_a_retracting_cylinder_takes_rod_side_flow_at_force_over_rod_area():
    # Pulling a load in (force negative: the cylinder pulls) while retracting.
    out = cycles.from_actuators(T, [cylinder(force=-6e3, velocity=-0.2)])
    q, p = A_R * 0.2, 6e3 / A_R  # 2.4e-4 m³/s at 5 MPa
    np.testing.assert_allclose(out.cycle.flows, q, rtol=1e-12)
    np.testing.assert_allclose(out.traces["pressure_mpa"], p / 1e6, rtol=1e-12)
    np.testing.assert_allclose(out.cycle.pressures, p + MARGIN, rtol=1e-12)
    assert only(out, "energy_used_j") == pytest.approx(p * q * DURATION, rel=1e-12)


def test_an_overrunning_load_needs_flow_but_no_supply_pressure():
    # A boom coming down under its own weight: the cylinder still pushes (force > 0)
    # but retracts; the rod side only has to be filled.
    lowered = cylinder(force=2e4, velocity=-0.1)
    out = cycles.from_actuators(T, [lowered])
    q = A_R * 0.1
    np.testing.assert_allclose(out.cycle.flows, q, rtol=1e-12)
    assert (out.traces["pressure_mpa"] == 0.0).all()
    np.testing.assert_allclose(out.cycle.pressures, MARGIN)  # the floor of 0, plus margin
    assert only(out, "energy_used_j") == 0.0
    assert only(out, "metering_loss_j") == pytest.approx(MARGIN * q * DURATION, rel=1e-12)
    # A standby pressure above the margin is the floor instead.
    held = cycles.from_actuators(
        T, [lowered], load_sensing=dhp.LoadSensing(standby_pressure=u.mpa(2.5))
    )
    np.testing.assert_allclose(held.cycle.pressures, u.mpa(2.5))


def test_the_lower_load_pays_the_metering_loss_to_the_higher_one():
    boom = cylinder("boom", force=3e4, velocity=0.05)  # 15 MPa, 1e-4 m³/s
    d = u.cc_per_rev(10.0)
    swing = cycles.Motor("swing", d, speed=full(u.rpm(600.0)), torque=full(u.mpa(5.0) * d))
    out = cycles.from_actuators(T, [boom, swing])
    p_high, q_high = 3e4 / A_P, A_P * 0.05
    q_low, p_low = d * u.rpm(600.0), u.mpa(5.0)
    p_pump = p_high + MARGIN
    np.testing.assert_allclose(out.cycle.flows, q_high + q_low, rtol=1e-12)
    np.testing.assert_allclose(out.cycle.pressures, p_pump, rtol=1e-12)
    report = {r["actuator"]: r for r in out.report.iter_rows(named=True)}
    assert list(out.report["actuator"]) == ["boom", "swing"]
    assert list(out.report["kind"]) == ["cylinder", "motor"]
    assert report["swing"]["metering_loss_j"] == pytest.approx(
        (p_pump - p_low) * q_low * DURATION, rel=1e-12
    )
    assert report["boom"]["metering_loss_j"] == pytest.approx(MARGIN * q_high * DURATION)
    assert report["swing"]["energy_used_j"] == pytest.approx(p_low * q_low * DURATION)


def test_a_motor_by_torque_or_by_pressure_difference_and_in_either_direction():
    d = 1.6e-6  # m³/rad (10 cm³/rev)
    w, torque = 60.0, 24.0  # rad/s, N·m -> 15 MPa, 9.6e-5 m³/s
    by_torque = cycles.from_actuators(T, [cycles.Motor("m", d, full(w), torque=full(torque))])
    by_dp = cycles.from_actuators(
        T, [cycles.Motor("m", d, full(w), pressure_difference=full(torque / d))]
    )
    np.testing.assert_allclose(by_torque.cycle.flows, d * w, rtol=1e-12)
    np.testing.assert_allclose(by_torque.cycle.pressures, torque / d + MARGIN, rtol=1e-12)
    np.testing.assert_allclose(by_dp.cycle.pressures, by_torque.cycle.pressures, rtol=1e-12)
    # Backwards against a load that resists that way: the B port carries the pressure.
    back = cycles.from_actuators(T, [cycles.Motor("m", d, full(-w), torque=full(-torque))])
    np.testing.assert_allclose(back.cycle.pressures, by_torque.cycle.pressures, rtol=1e-12)
    # Backwards while the load drives it (braking a swing): overrunning, no pressure.
    braking = cycles.from_actuators(T, [cycles.Motor("m", d, full(-w), torque=full(torque))])
    np.testing.assert_allclose(braking.cycle.flows, d * w, rtol=1e-12)
    np.testing.assert_allclose(braking.cycle.pressures, MARGIN)


def test_at_rest_an_actuator_takes_no_flow_and_the_pump_holds_standby():
    still = cylinder(force=5e4, velocity=0.0)
    creeping = cycles.Cylinder("arm", A_P, A_R, force=full(1e4), velocity=full(2e-5))
    out = cycles.from_actuators(
        T, [still, creeping], load_sensing=dhp.LoadSensing(standby_pressure=u.mpa(2.0))
    )
    # 2e-5 m/s · 2e-3 m² = 4e-8 m³/s: below the default moving_flow of 1e-7 m³/s.
    assert (out.cycle.flows == 0.0).all()
    np.testing.assert_allclose(out.cycle.pressures, u.mpa(2.0))
    assert out.pump_energy_j == 0.0 and (out.report["peak_pressure_mpa"] == 0.0).all()
    moving = cycles.from_actuators(
        T, [still, creeping], load_sensing=dhp.LoadSensing(moving_flow=1e-8)
    )
    np.testing.assert_allclose(moving.cycle.pressures, 1e4 / A_P + MARGIN)


def test_the_pump_energy_is_what_the_actuators_use_plus_what_is_metered():
    rng = np.random.default_rng(15)
    t = np.cumsum(rng.uniform(0.005, 0.015, 2000))
    s = np.sin(2 * np.pi * 0.7 * t)
    actuators = [
        cycles.Cylinder("boom", A_P, A_R, force=2e4 + 1e4 * s, position=0.2 * s),
        cycles.Cylinder(
            "arm", 1.5e-3, 0.9e-3, force=rng.normal(0, 2e4, t.size), velocity=0.1 * np.cos(3 * t)
        ),
        cycles.Motor("swing", 1.6e-6, speed=40 * np.sin(t), torque=rng.normal(10, 20, t.size)),
    ]
    sensing = dhp.LoadSensing(margin=u.mpa(2.0), standby_pressure=u.mpa(2.5))
    out = cycles.from_actuators(t, actuators, load_sensing=sensing)
    parts = float(out.report["energy_used_j"].sum() + out.report["metering_loss_j"].sum())
    assert out.pump_energy_j == pytest.approx(parts, rel=1e-12)
    power = out.cycle.pressures * out.cycle.flows
    trapezoid = float(np.sum(np.diff(t) * (power[1:] + power[:-1]) / 2))
    assert out.pump_energy_j == pytest.approx(trapezoid, rel=1e-12)
    assert (out.report["metering_loss_j"] > 0).all()
    # The pump's flow is the sum of the supplied flows, its pressure above each moving one.
    by = out.traces.partition_by("actuator", as_dict=True)
    flows = sum(by[(a.name,)]["flow_lpm"].to_numpy() for a in actuators)
    np.testing.assert_allclose(out.cycle.flows / u.M3S_PER_LPM, flows, rtol=1e-12)
    for a in actuators:
        trace = by[(a.name,)]
        moving = trace["flow_lpm"].to_numpy() > 0
        assert (out.cycle.pressures[moving] / 1e6 >= trace["pressure_mpa"].to_numpy()[moving]).all()


def test_actuators_are_frozen_and_shown_briefly():
    boom = cylinder()
    with pytest.raises(dataclasses.FrozenInstanceError):
        boom.piston_area = 1.0  # type: ignore[misc]
    assert not boom.force.flags.writeable
    assert "41 samples" in repr(boom)
    assert "speed" in repr(cycles.Motor("m", 1e-6, full(1.0), torque=full(1.0)))


GOOD = dict(piston_area=A_P, rod_area=A_R, force=full(1e4), velocity=full(0.1))


@pytest.mark.parametrize(
    ("actuator", "match"),
    [
        (dict(GOOD, force=np.ones(N - 1)), r'actuators\[1\] \("arm"\)\.force: 40 samples for 41'),
        (dict(GOOD, velocity=np.ones(N + 1)), r'actuators\[1\] \("arm"\)\.velocity: 42 samples'),
        (
            dict(GOOD, force=np.where(T > 1, np.nan, 1.0)),
            r'actuators\[1\] \("arm"\)\.force\[11\]: must be finite',
        ),
        (
            dict(GOOD, velocity=np.where(T > 1, np.inf, 1.0)),
            r'actuators\[1\] \("arm"\)\.velocity\[11\]: must be finite',
        ),
        (dict(GOOD, piston_area=0.0), r'actuators\[1\] \("arm"\)\.piston_area: must be > 0'),
        (dict(GOOD, rod_area=-1e-3), r'actuators\[1\] \("arm"\)\.rod_area: must be > 0'),
        (dict(GOOD, rod_area=A_P), r'actuators\[1\] \("arm"\)\.rod_area: .*smaller than'),
        (dict(GOOD, piston_area=np.nan), r'actuators\[1\] \("arm"\)\.piston_area: must be finite'),
    ],
)
def test_bad_cylinder_traces_name_the_actuator_and_the_argument(actuator, match):
    with pytest.raises(dhp.InputError, match=match):
        cycles.from_actuators(T, [cylinder(), cycles.Cylinder("arm", **actuator)])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(displacement=0.0), r'actuators\[0\] \("swing"\)\.displacement: must be > 0'),
        (dict(speed=np.ones(3)), r'actuators\[0\] \("swing"\)\.speed: 3 samples'),
        (dict(torque=full(np.nan)), r'actuators\[0\] \("swing"\)\.torque\[0\]: must be finite'),
    ],
)
def test_bad_motor_traces_name_the_actuator_and_the_argument(kwargs, match):
    args = dict(displacement=1e-6, speed=full(10.0), torque=full(1.0)) | kwargs
    with pytest.raises(dhp.InputError, match=match):
        cycles.from_actuators(T, [cycles.Motor("swing", **args)])


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (
            lambda: cycles.Cylinder("boom", A_P, A_R, full(1.0), full(0.0), full(0.0)),
            "Cylinder 'boom': give position or velocity \\(not both\\)",
        ),
        (
            lambda: cycles.Cylinder("boom", A_P, A_R, full(1.0)),
            "Cylinder 'boom': give position or velocity \\(one is needed\\)",
        ),
        (
            lambda: cycles.Motor("swing", 1e-6, full(1.0), full(1.0), full(1.0)),
            "Motor 'swing': give torque or pressure_difference \\(not both\\)",
        ),
        (
            lambda: cycles.Motor("swing", 1e-6, full(1.0)),
            "Motor 'swing': give torque or pressure_difference \\(one is needed\\)",
        ),
        (lambda: cycles.Cylinder("", A_P, A_R, full(1.0), full(0.0)), "name must be"),
        (
            lambda: cycles.Cylinder("boom", "2e-3", A_R, full(1.0), full(0.0)),  # type: ignore[arg-type]
            "Cylinder 'boom': piston_area: expected a real number",
        ),
        (
            lambda: cycles.Cylinder("boom", A_P, A_R, ["a"] * N, full(0.0)),
            "Cylinder 'boom': force: expected real numbers",
        ),
        (
            lambda: cycles.Motor("swing", 1e-6, np.ones((2, N)), full(1.0)),
            "Motor 'swing': speed: expected a 1-D trace",
        ),
    ],
)
def test_actuators_refuse_what_they_cannot_be(build, match):
    with pytest.raises(dhp.InputError, match=match):
        build()


@pytest.mark.parametrize(
    ("times", "actuators", "sensing", "match"),
    [
        (T[::-1], None, {}, r"times\[1\]: time must increase"),
        (np.where(T == 1.0, 0.9, T), None, {}, r"times\[10\]: time must increase"),
        (np.array([0.0]), None, {}, "times: a cycle needs at least two points"),
        (T - 1.0, None, {}, r"times\[0\]: must be finite and >= 0"),
        (T, [], {}, "actuators: give at least one actuator"),
        (T, "boom", {}, "actuators: expected a list"),
        (T, cylinder(), {}, "actuators: expected a list"),
        (T, [cylinder(), 3], {}, r"actuators\[1\]: expected a dhp.cycles.Cylinder or Motor"),
        (
            T,
            [cylinder(), cylinder()],
            {},
            r'actuators\[1\] \("boom"\)\.name: actuators\[0\] has the same name',
        ),
        (T, None, {"margin": -1.0}, "margin: must be >= 0"),
        (T, None, {"standby_pressure": np.nan}, "standby_pressure: must be finite"),
        (T, None, {"moving_flow": "0"}, "moving_flow: expected a real number"),
    ],
)
def test_bad_times_lists_and_settings_are_named(times, actuators, sensing, match):
    if actuators is None:
        n = len(times)
        actuators = [cycles.Cylinder("boom", A_P, A_R, np.ones(n), velocity=np.ones(n))]
    with pytest.raises(dhp.InputError, match=match):
        # A bad load-sensing setting is refused where it is made, named as it was.
        load_sensing = dhp.LoadSensing(**sensing) if sensing else None
        cycles.from_actuators(times, actuators, load_sensing=load_sensing)
