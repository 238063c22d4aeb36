"""What a change of combination costs in the plant: :func:`switching_cost`.

A commutation from combination *a* to *b* at a demand (q, p) is run in the plant
(:func:`dhp.simulate`, the load-sensing load at the constant pressure `p`, the
controller following the plan *a* then *b* through :meth:`dhp.Policy.follow`) and held
against two runs that stay on *a* and on *b*: the switch's cost is what it adds to the
losses (shaft energy that does not reach the load, ∫P_in dt − ∫p_L·q_m dt − the change of
stored energy) beyond the time-weighted steady losses of the two, and its shortfall the
volume the load misses against them. Everything a commutation does in the circuit is in
that difference: compressing a unit's outlet volume to system pressure, venting it, the
valves throttling while they travel, the speed step, the flow dip or peak and the
pressure it costs. A shortfall is a cost too, paid later or by the machine: a switch
whose energy is negative under-delivers for a while rather than saving anything.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from dhp._checks import real
from dhp._dhp import Circuit, InputError, Policy
from dhp._extrapolation import ExtrapolationWarning
from dhp.cycles import LS_MARGIN, Cycle
from dhp.pump import DigitalPump
from dhp.summary import Summary

__all__ = ["SwitchingCost", "switching_cost"]

#: Time on the first combination before the switch, s: well past the start's settling.
BEFORE = 0.5


@dataclass(frozen=True)
class SwitchingCost:
    """One commutation's cost in the plant (see the module docs). SI units.

    ``energy`` (J) is the extra loss, ``shortfall`` (m³) the volume the load missed,
    both against steady running on the two combinations; ``balance_error`` the largest
    energy-balance error of the runs behind them (their accuracy).
    """

    from_combination: int
    to_combination: int
    q: float
    p: float
    energy: float
    shortfall: float
    balance_error: float


def _loss(s: Summary) -> float:
    return s.energy_in - s.energy_load - s.energy_stored_change


def switching_cost(
    pump: DigitalPump,
    from_combination: int,
    to_combination: int,
    q: float,
    p: float,
    *,
    settle: float = 1.5,
    circuit: Circuit | None = None,
) -> SwitchingCost:
    """The plant's cost of switching `pump` from `from_combination` to `to_combination`
    (bit masks, as frames and :meth:`dhp.Policy.follow` name them) at demand `q` (m³/s)
    and pump pressure `p` (Pa, above the load-sensing margin), with `settle` s after the
    switch for the circuit to come back to steady state (the 5 L system volume of the
    paper's circuit takes about a second).

    Raises :class:`dhp.InputError` when a combination cannot serve the demand there (it
    would not be what runs), or for bad arguments.
    """
    if not isinstance(pump, DigitalPump):
        raise InputError(f"pump: expected a dhp.DigitalPump, got {type(pump).__name__}")
    q, p, settle = real(q, "q"), real(p, "p"), real(settle, "settle")
    if not (np.isfinite(q) and q > 0):
        raise InputError(f"q: a demand > 0 (m³/s), got {q}")
    if not (np.isfinite(p) and p > LS_MARGIN):
        raise InputError(f"p: a pump pressure above the {LS_MARGIN:g} Pa margin, got {p}")
    if not (np.isfinite(settle) and settle > 0):
        raise InputError(f"settle: a time > 0 (s), got {settle}")
    masks = {"from_combination": from_combination, "to_combination": to_combination}
    for name, mask in masks.items():
        if isinstance(mask, bool) or not isinstance(mask, (int, np.integer)):
            raise InputError(f"{name}: a combination bit mask (int), got {mask!r}")
    if pump.best_many([q], [p])["status"][0] != "feasible":
        raise InputError(f"q: the pump cannot serve {q:g} m³/s at {p:g} Pa")
    duration = BEFORE + settle
    cycle = Cycle(
        np.array([0.0, duration]),
        np.array([q, q]),
        pressures=np.array([p, p]),
        interpolation="linear",
        name="switch",
    )

    def run(a: int, b: int) -> tuple[Summary, np.ndarray, np.ndarray]:
        from dhp.simulation import simulate

        plan = Policy.follow([0.0, BEFORE], [int(a), int(b)])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            result = simulate(pump, cycle, policy=plan, circuit=circuit)
        frame = result.frame
        return result.summary, frame["t"].to_numpy(), frame["active"].to_numpy()

    a, b = int(from_combination), int(to_combination)
    switched, t, active = run(a, b)
    for name, mask, when in (
        ("from_combination", a, t < BEFORE),
        ("to_combination", b, t > BEFORE + 0.05),
    ):
        if not (active[when] == mask).all():
            raise InputError(
                f"{name}: combination {mask:#b} cannot serve {q:g} m³/s at {p:g} Pa "
                "within the speed range (the controller ran another)"
            )
    steady_a = run(a, a)[0]
    steady_b = run(b, b)[0]
    w = BEFORE / duration
    energy = _loss(switched) - (w * _loss(steady_a) + (1 - w) * _loss(steady_b))
    p_load = p - LS_MARGIN

    def volume(s: Summary) -> float:
        return s.energy_load / p_load

    shortfall = w * volume(steady_a) + (1 - w) * volume(steady_b) - volume(switched)
    balance = max(abs(s.energy_balance_error) for s in (switched, steady_a, steady_b))
    return SwitchingCost(a, b, q, p, float(energy), float(shortfall), float(balance))
