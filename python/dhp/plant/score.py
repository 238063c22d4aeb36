"""The quasi-static scorer: :func:`score`, the plant's controller applied at every
control instant of a cycle with no dynamics — the quick answer a sweep or a first look
wants, in the same :class:`dhp.Summary` the plant returns.
"""

from __future__ import annotations

from typing import Any

from dhp import _dhp
from dhp._dhp import Circuit, ControlSettings, LoadSensing
from dhp._lib.checks import (
    circuit_or_default,
    cycle_core,
    load_pressure_or_none,
    pump_core,
)
from dhp._lib.extrapolation import warn_if_extrapolated
from dhp._lib.settings import control_settings, load_sensing_settings, reject_unknown
from dhp.cycles import Cycle
from dhp.plant.summary import Summary
from dhp.pump import DigitalPump, VariableDisplacementPump

__all__ = ["score"]


def score(
    pump: DigitalPump | VariableDisplacementPump,
    cycle: Cycle,
    load_pressure: float | None = None,
    *,
    load_sensing: LoadSensing | None = None,
    control: ControlSettings | None = None,
    circuit: Circuit | None = None,
    **deprecated: Any,
) -> Summary:
    """Score `pump` over `cycle` against its load, quasi-statically.

    The load is :func:`dhp.simulate`'s: the relief valve cracking at `load_pressure`
    (Pa) for a flow-only cycle, the load-sensing load (:class:`dhp.LoadSensing`) for a
    cycle with pressures. `control` is the controller's settings
    (:class:`dhp.ControlSettings`, as in :func:`dhp.simulate`; its ``commutation`` is
    the plant's alone: no valve travels here). The keywords ``control_period``,
    ``switch_margin``, ``policy`` (now in `control`), ``margin`` and ``relief_pressure``
    (now in `load_sensing`) still work for this release, with a
    :class:`DeprecationWarning`.

    At every control instant ``start + k·period`` the controller of :func:`dhp.simulate`
    decides for the demand (with its switching margin, and its handling of demands no
    combination serves exactly), and its steady point holds until the next instant, at
    the pressure the load settles to for the flow delivered. No valve dynamics,
    no stored energy: where the plant and the scorer differ, the difference is the
    dynamics (commutation transients, check-valve drops). `circuit` gives the relief
    valve (default: the paper's).
    """
    control = control_settings(control, deprecated, "dhp.score")
    sensing = load_sensing_settings(load_sensing, deprecated, "dhp.score")
    reject_unknown(deprecated, "score")
    raw = _dhp.score(
        pump_core(pump),
        cycle_core(cycle),
        load_pressure_or_none(load_pressure),
        control,
        circuit_or_default(circuit),
        sensing,
    )
    summary = Summary._from_core(raw)
    warn_if_extrapolated(summary.extrapolated_time, summary.duration, "dhp.score")
    return summary
