"""A reproducible fast-varying cycle (issue 15): ``dhp.cycles.random`` gives band-limited
flow and pressure with stated statistics, the same for a seed on every platform."""

from __future__ import annotations

import numpy as np
import pytest

import dhp
from dhp import cycles
from dhp import units as u


def test_seed_0_gives_the_same_cycle_on_every_platform():
    # Guards platform reproducibility: the generator (SplitMix64 streams, Box–Muller,
    # the exactly discretised filter, the idle chain) is dhp's own, so these values
    # must not change with the OS, the CPU, numpy or the compiler. They were computed
    # once; rounding to 9 significant digits leaves room for a last-bit difference of a
    # platform's ln/cos in Box–Muller, but any change to the draws or their order fails.
    c = cycles.random(10.0, seed=0)
    expected = {
        0: (2.00797926e-4, 15207914.8),
        1: (1.89497490e-4, 15770340.9),
        137: (3.17085102e-4, 19789218.6),
        500: (1.74086996e-4, 4744914.51),
        1000: (6.54867270e-5, 9614834.76),
    }
    for k, (q, p) in expected.items():
        assert float(c.flows[k]) == pytest.approx(q, rel=1e-8), k
        assert float(c.pressures[k]) == pytest.approx(p, rel=1e-8), k
    assert float(c.flows.sum()) == pytest.approx(0.202175269, rel=1e-8)
    assert float(c.pressures.sum()) == pytest.approx(13734460171.4, rel=1e-8)


def test_the_same_seed_repeats_and_other_seeds_differ():
    a, b = cycles.random(30.0, seed=42), cycles.random(30.0, seed=42)
    assert np.array_equal(a.flows, b.flows) and np.array_equal(a.pressures, b.pressures)
    others = [cycles.random(30.0, seed=s) for s in (0, 1, 2**64 - 1)]
    for other in others:
        assert not np.allclose(other.flows, a.flows)
    assert cycles.random(30.0, seed=np.uint64(42)).name == "random(seed=42)"


def test_it_is_marked_synthetic_and_sampled_as_asked():
    c = cycles.random(12.0, seed=7)
    assert c.name == "random(seed=7)" and c.has_pressures and c.interpolation == "linear"
    assert c.times[0] == 0.0 and c.times[-1] == 12.0 and c.times.size == 1201
    np.testing.assert_allclose(np.diff(c.times), 0.01, rtol=1e-9)
    # The step is the nearest to output_period that divides the duration evenly.
    odd = cycles.random(1.0, seed=7, output_period=0.3, bandwidth=0.5)
    np.testing.assert_allclose(odd.times, [0, 1 / 3, 2 / 3, 1.0])


def _spectrum_share_above(x: np.ndarray, frequency: float, dt: float) -> float:
    power = np.abs(np.fft.rfft(x - x.mean())) ** 2
    f = np.fft.rfftfreq(x.size, dt)
    return float(power[f > frequency].sum() / power[1:].sum())


def test_the_defaults_stay_in_their_bounds_and_clip_as_stated():
    c = cycles.random(2000.0, seed=11)
    q, p = c.flows, c.pressures
    assert q.min() == 0.0 and q.max() == pytest.approx(u.lpm(32.0))
    assert p.min() == pytest.approx(u.mpa(2.0)) and p.max() == pytest.approx(u.mpa(27.0))
    # Clipping is stated in the docstring: about 2 % of the working time at each bound
    # (14 ± 7 L/min is 2σ from 0 and 2.6σ from 32; 14 ± 6 MPa 2σ from 2, 2.2σ from 27).
    at_max = np.mean(q >= u.lpm(32.0) * (1 - 1e-12))
    assert 0.001 < at_max < 0.02
    assert "clipped" in (cycles.random.__doc__ or "").lower()


def test_working_values_have_the_stated_mean_std_and_correlation():
    # No idling and bounds far away, so nothing clips: the moments are the stated ones.
    # Over 2000 s with correlation times of ~0.3 s the sampling error of the mean is
    # ~1.7 % of a standard deviation; the tolerances are several times that.
    c = cycles.random(
        2000.0,
        seed=5,
        idle_share=0.0,
        max_flow=1.0,
        min_pressure=0.0,
        max_pressure=1e9,
        mean_flow=u.lpm(20.0),
        flow_std=u.lpm(4.0),
        mean_pressure=u.mpa(12.0),
        pressure_std=u.mpa(3.0),
        correlation=0.6,
    )
    q, p = c.flows, c.pressures
    assert q.mean() == pytest.approx(u.lpm(20.0), abs=0.1 * u.lpm(4.0))
    assert q.std() == pytest.approx(u.lpm(4.0), rel=0.06)
    assert p.mean() == pytest.approx(u.mpa(12.0), abs=0.1 * u.mpa(3.0))
    assert p.std() == pytest.approx(u.mpa(3.0), rel=0.06)
    assert np.corrcoef(q, p)[0, 1] == pytest.approx(0.6, abs=0.05)
    anti = cycles.random(500.0, seed=5, idle_share=0.0, correlation=-0.8)
    assert np.corrcoef(anti.flows, anti.pressures)[0, 1] < -0.5


def test_idle_takes_the_stated_share_of_time_at_zero_flow_and_standby():
    # A working flow 5σ above 0, so zero flow means idle. The idle chain's share over
    # 4000 s (about 530 idle periods) has a sampling error of about 0.01.
    c = cycles.random(
        4000.0,
        seed=9,
        mean_flow=u.lpm(20.0),
        flow_std=u.lpm(4.0),
        idle_share=0.3,
        mean_idle=2.0,
        standby_pressure=u.mpa(2.5),
    )
    idle = c.flows == 0.0
    assert idle.mean() == pytest.approx(0.3, abs=0.04)
    np.testing.assert_allclose(c.pressures[idle], u.mpa(2.5))
    starts = np.flatnonzero(np.diff(idle.astype(int)) == 1)
    mean_length = idle.sum() * 0.01 / starts.size
    assert mean_length == pytest.approx(2.0, rel=0.15)
    busy = cycles.random(300.0, seed=9, mean_flow=u.lpm(20.0), flow_std=u.lpm(4.0), idle_share=0.0)
    assert not (busy.flows == 0).any()


@pytest.mark.parametrize("bandwidth", [0.5, 1.5, 4.0])
def test_the_cycle_is_band_limited(bandwidth):
    # A second-order Butterworth puts 1.1 % of its power above 3× its corner; the idle
    # periods fade in and out, so they add little above it.
    c = cycles.random(1000.0, seed=3, bandwidth=bandwidth)
    for x in (c.flows, c.pressures):
        assert _spectrum_share_above(x, 3 * bandwidth, 0.01) < 0.03
    # And it does vary: most of the power is above a tenth of the corner.
    assert _spectrum_share_above(c.flows, bandwidth / 10, 0.01) > 0.5


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"duration": 0.0}, "duration: must be > 0"),
        ({"duration": np.inf}, "duration: must be finite"),
        ({"duration": "10"}, "duration: expected a real number"),
        ({"output_period": -0.01}, "output_period: must be > 0"),
        ({"duration": 1e6, "output_period": 1e-3}, "output_period: .* at most 1e7"),
        ({"seed": -1}, r"seed: must be in \[0, 2\*\*64\)"),
        ({"seed": 2**64}, r"seed: must be in \[0, 2\*\*64\)"),
        ({"seed": 1.0}, "seed: expected an int"),
        ({"seed": True}, "seed: expected an int"),
        ({"flow_std": -1e-5}, "flow_std: must be >= 0"),
        ({"pressure_std": np.nan}, "pressure_std: must be finite"),
        ({"max_flow": 0.0}, "max_flow: must be > 0"),
        ({"mean_flow": u.lpm(40.0)}, r"mean_flow: must be in \[0, "),
        ({"mean_flow": -1e-5}, r"mean_flow: must be in \[0, "),
        ({"min_pressure": u.mpa(30.0)}, "max_pressure: .* is below min_pressure"),
        ({"min_pressure": -1.0}, "min_pressure: must be >= 0"),
        ({"max_pressure": 1e11}, "max_pressure: .* beyond any hydraulic pressure"),
        ({"mean_pressure": u.mpa(1.0)}, r"mean_pressure: must be in \["),
        ({"standby_pressure": u.mpa(30.0)}, r"standby_pressure: must be in \["),
        ({"bandwidth": 0.0}, "bandwidth: must be > 0"),
        ({"bandwidth": 30.0}, "bandwidth: .* cycles per step"),
        ({"bandwidth": 1e-4}, "bandwidth: .* cycles per step"),
        ({"correlation": 1.5}, r"correlation: must be in \[-1, 1\]"),
        ({"idle_share": 1.0}, r"idle_share: must be in \[0, 1\)"),
        ({"idle_share": -0.1}, r"idle_share: must be in \[0, 1\)"),
        ({"mean_idle": 0.0}, "mean_idle: must be > 0"),
        ({"mean_idle": 0.001}, "mean_idle: .* shorter than the step"),
        ({"idle_share": 0.999}, "idle_share: .* shorter than the step"),
    ],
)
def test_every_argument_is_checked_and_named(kwargs, match):
    args = {"duration": 10.0, "seed": 0} | kwargs
    duration, seed = args.pop("duration"), args.pop("seed")
    with pytest.raises(dhp.InputError, match=match):
        cycles.random(duration, seed, **args)
