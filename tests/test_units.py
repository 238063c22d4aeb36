"""Unit converters (dhp.units)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dhp import units as u


@pytest.mark.parametrize(
    ("forward", "backward", "value", "si"),
    [
        (u.rpm, u.to_rpm, 1000.0, 1000.0 * 2 * math.pi / 60),
        (u.lpm, u.to_lpm, 6.0, 1e-4),
        (u.bar, u.to_bar, 200.0, 20e6),
        (u.mpa, u.to_mpa, 10.0, 10e6),
        (u.cc_per_rev, u.to_cc_per_rev, 4.0, 4e-6 / (2 * math.pi)),
    ],
)
def test_converters_hit_known_values_and_invert(forward, backward, value, si):
    assert forward(value) == pytest.approx(si, rel=1e-15)
    assert backward(forward(value)) == pytest.approx(value, rel=1e-15)


def test_paper_values():
    # DESIGN.md: 500–1700 rpm is 52.36–178.02 rad/s; 4 cm³/rev is 6.36e-7 m³/rad.
    assert u.rpm(500) == pytest.approx(52.36, abs=5e-3)
    assert u.rpm(1700) == pytest.approx(178.02, abs=5e-3)
    assert u.cc_per_rev(4) == pytest.approx(6.36e-7, rel=1e-3)
    assert u.rpm(1050) == pytest.approx(109.95, abs=1e-2)


def test_converters_take_arrays():
    values = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(u.to_bar(u.bar(values)), values)
