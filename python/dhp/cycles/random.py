"""A reproducible, fast-varying synthetic duty cycle with pressure (:func:`random`)."""

from __future__ import annotations

import numpy as np

from dhp import _dhp
from dhp._dhp import InputError
from dhp._lib.checks import optional_real, real
from dhp.cycles.cycle import Cycle

__all__ = ["random"]


def _seed(value: object) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(f"seed: expected an int, got {type(value).__name__} {value!r:.40}")
    seed = int(value)
    if not 0 <= seed < 2**64:
        raise InputError(f"seed: must be in [0, 2**64), got {seed}")
    return seed


def random(
    duration: float,
    seed: int,
    *,
    output_period: float | None = None,
    mean_flow: float | None = None,
    flow_std: float | None = None,
    max_flow: float | None = None,
    mean_pressure: float | None = None,
    pressure_std: float | None = None,
    min_pressure: float | None = None,
    max_pressure: float | None = None,
    standby_pressure: float | None = None,
    bandwidth: float | None = None,
    correlation: float | None = None,
    idle_share: float | None = None,
    mean_idle: float | None = None,
) -> Cycle:
    """A synthetic, reproducible, fast-varying duty cycle with pressure: band-limited
    flow and pressure as a machine's load-sensing pump sees them, not a staircase.
    Named ``random(seed=…)`` so results on it read as synthetic. SI units.

    The defaults describe a mini-excavator-like cycle scaled to the catalog pumps: flow
    0-32 L/min around 14 ± 7 L/min, pressure 2-27 MPa around 14 ± 6 MPa, changing
    several times a second (``bandwidth`` 1.5 Hz), idle a fifth of the time in pauses of
    1.5 s on average, a point every ``output_period`` (0.01 s; the step used is the
    nearest one that divides ``duration``, s, evenly). The cycle is linear between its
    points.

    How it is made (docs/cycles.md has the details):

    - two unit-variance Gaussian processes, the output of a second-order Butterworth
      low-pass at ``bandwidth`` Hz driven by white noise, discretised exactly (so the
      spectrum falls 40 dB per decade above the corner, 1.1 % of the power beyond three
      times it, before clipping and idle periods);
    - flow ``mean_flow + flow_std·z₁`` and pressure ``mean_pressure + pressure_std·z₂``,
      correlated by ``correlation`` (in [−1, 1]) as in a real LS machine where more
      work means more flow at a higher load;
    - **clipped**: flow to ``[0, max_flow]`` (m³/s), pressure to ``[min_pressure,
      max_pressure]`` (Pa). ``mean_flow``/``flow_std`` and ``mean_pressure``/
      ``pressure_std`` are therefore the moments of the working values *before*
      clipping; with the defaults about 2.3 % of the working time sits at each lower
      bound, 0.5 % at the highest flow and 1.3–1.5 % at the highest pressure (the
      catalog's three-unit DHP tops out at 29.6 L/min and its maps at 25 MPa, so the
      defaults exercise its above-maximum and extrapolation handling, as a measured
      machine cycle did);
    - idle periods from a two-state Markov chain, idle ``idle_share`` (in [0, 1)) of the
      time on average in periods of ``mean_idle`` s on average: flow exactly 0 and
      pressure ``standby_pressure`` (Pa, in [min, max]; default ``min_pressure``). The
      working values fade in and out over half a period of the bandwidth (a raised
      cosine inside the working time), so idling puts no steps into the cycle.

    The random numbers are dhp's own (SplitMix64 streams, Box–Muller normals; no
    platform or library generator), so ``seed`` (an int in [0, 2**64)) gives the same
    cycle on every platform and version of numpy. Raises :class:`dhp.InputError`
    naming the argument for any value out of its domain (``duration`` and
    ``output_period`` > 0 and at most 10 million points, standard deviations >= 0,
    means within their bounds, ``min_pressure <= max_pressure``, ``bandwidth`` between
    1e-4 and 0.25 cycles per step, ...).

    >>> from dhp import cycles
    >>> c = cycles.random(10.0, seed=0)
    >>> c.name, c.times.size, c.has_pressures, c.interpolation
    ('random(seed=0)', 1001, True, 'linear')
    >>> bool((c.flows <= 32 / 60000 + 1e-12).all() and (c.pressures >= 2e6).all())
    True
    """
    seed = _seed(seed)
    settings = {
        "output_period": output_period,
        "mean_flow": mean_flow,
        "flow_std": flow_std,
        "max_flow": max_flow,
        "mean_pressure": mean_pressure,
        "pressure_std": pressure_std,
        "min_pressure": min_pressure,
        "max_pressure": max_pressure,
        "standby_pressure": standby_pressure,
        "bandwidth": bandwidth,
        "correlation": correlation,
        "idle_share": idle_share,
        "mean_idle": mean_idle,
    }
    core = _dhp.random_cycle(
        real(duration, "duration"),
        seed,
        **{name: optional_real(value, name) for name, value in settings.items()},
    )
    return Cycle._from_core(core, f"random(seed={seed})")
