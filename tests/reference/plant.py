"""An independent scipy reference of dhp's plant: the same equations, integrated by Radau.

This is a line-by-line port of the Rust plant in ``crates/dhp-core/src/plant/``; the Rust
source is the specification. What mirrors what:

- ``components.rs``
    - ``signed_sqrt``, ``DP_EPS``                       -> :func:`signed_sqrt`, ``DP_EPS``
    - ``Fluid::default``, ``ReliefValve::paper``,
      ``CheckValve::default``, ``OnOffValve::default``  -> :class:`Params` (``paper``)
    - ``ReliefValve::{area, cracking_pressure, flow, acceleration, static_opening,
      static_pressure}``                                -> ``Params.relief_*``
    - ``CheckValve::{static_opening, flow}``            -> ``Params.check_*``
    - ``OnOffValve::flow``                              -> ``Params.on_off_flow``
- ``circuit.rs``
    - ``CircuitParams::paper``                          -> :meth:`Params.paper`
    - ``end_stop``, ``project_pair``                    -> :func:`end_stop`, :func:`project_pair`
    - ``DigitalCircuit::{rhs, atol, project, measures}``-> :class:`DigitalPlant`
    - ``VariableCircuit::{rhs, atol, project, measures}`` -> :class:`VariablePlant`
- ``digital.rs``, ``variable.rs`` (the drivers)
    - ``simulate_digital`` (initial state, event loop, dead times, order of events,
      control instants ``start + k·period``)            -> :func:`simulate_digital`
    - ``settled_state``                                 -> :func:`steady_check_drop`
    - ``simulate_variable``                             -> :func:`simulate_variable`
- ``controller.rs``
    - ``DigitalController`` (``switch_margin`` hysteresis, fallbacks)
                                                        -> :func:`decide`
    - ``VariableController``                            -> :func:`fraction_for`
- ``recorder.rs``
    - ``Recorder`` (output instants, energies)          -> :class:`_Recorder`

The unit loss maps are dhp's own unit objects (``unit.leakage``, ``unit.loss_torque``),
and the controller asks dhp's own engine (``pump.best``, ``pump.candidates``,
``pump.evaluate``): this is a reference of the *plant integration*, the engine is shared.

Integration: ``scipy.integrate.solve_ivp(method="Radau")`` piecewise between events
(control instants, valve dead-time expiries, the cycle end), restarted at each event
with the inputs changed, as the Rust driver does. Differences from the Rust integrator
that are part of what a comparison measures:

- The Rust integrator (TR-BDF2, ``integrator.rs``) calls ``project`` after *every*
  accepted step, so a spool reaching its end stop is caught within one step and held
  there (an inelastic stop). ``end_stop`` alone does not hold it: it only freezes a
  spool that is at or past its stop *and* still pushed into it, so a spool arriving
  with speed swings through the stop and back under its own second-order dynamics.
  With ``stops="restart"`` (the default) the state is projected only at each segment
  restart (every control period at most); with ``stops="events"`` terminal events
  detect each crossing of a stop (by more than ``STOP_SLACK`` of the travel) and
  restart there with the state projected -- the limit of the Rust behaviour as its
  steps shrink.
- Energies: the Rust driver sums the trapezoidal rule over its accepted steps; here each
  Radau step's dense output is integrated by 3-point Gauss-Legendre quadrature.
- Outputs: Rust interpolates by cubic Hermite on each step; here Radau's dense output.

Tolerances: ``rtol`` as given, absolute tolerances ``atol_scale`` × circuit.rs ``atol``
(per component). For a tight reference use rtol 1e-9 with ``atol_scale=1e-3``
(0.01 Pa on pressures, 1e-12 m on the relief opening): rtol 1e-8 and 1e-9 then agree to
~1e-11 in pressure. Going lower on the absolute tolerances does not pay: at
``atol_scale=1e-4`` (relief spool velocity to 1e-10 m/s) Radau's steps collapse to
~1e-5 s on the VDP circuit in steady state and a 2 s window takes minutes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

__all__ = [
    "DP_EPS",
    "DigitalPlant",
    "Params",
    "ReferenceResult",
    "ReferenceTimeout",
    "VariablePlant",
    "decide",
    "fraction_for",
    "simulate",
    "simulate_digital",
    "simulate_variable",
    "steady_check_drop",
    "window",
]

# components.rs: regularisation pressure of the orifice laws, Pa.
DP_EPS = 1e3

# Travel past an end stop (as a share of the stop-to-stop travel) that triggers the
# projection event with stops="events".
STOP_SLACK = 1e-9

# circuit.rs
UNIT_STATES = 5
DIGITAL_OFFSET = 4

# Gauss-Legendre nodes on [0, 1] and weights, for the energy quadrature.
_GL_X = np.array([0.5 - math.sqrt(15.0) / 10.0, 0.5, 0.5 + math.sqrt(15.0) / 10.0])
_GL_W = np.array([5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0])


class ReferenceTimeout(RuntimeError):
    """The reference ran longer than its time limit."""


def signed_sqrt(x: Any, eps: float) -> Any:
    """components.rs ``signed_sqrt``: ``x / (x² + ε²)^¼``."""
    return x / np.sqrt(np.sqrt(x * x + eps * eps))


def end_stop(x: Any, v: Any, a: Any, lo: float, hi: float) -> tuple[Any, Any]:
    """circuit.rs ``end_stop``: (ẋ, v̇), zero while the pair is pushed into a stop."""
    stopped = ((x <= lo) & (v <= 0.0) & (a <= 0.0)) | ((x >= hi) & (v >= 0.0) & (a >= 0.0))
    return np.where(stopped, 0.0, v), np.where(stopped, 0.0, a)


def project_pair(y: np.ndarray, i: int, lo: float, hi: float) -> None:
    """circuit.rs ``project_pair`` (in place, on a 1-D state)."""
    if y[i] < lo:
        y[i] = lo
        y[i + 1] = max(y[i + 1], 0.0)
    elif y[i] > hi:
        y[i] = hi
        y[i + 1] = min(y[i + 1], 0.0)


@dataclass(frozen=True)
class Params:
    """components.rs + circuit.rs ``CircuitParams::paper``: every parameter."""

    # Fluid::default
    density: float = 870.0
    bulk_modulus: float = 1e9
    # ReliefValve::paper
    relief_diameter: float = 0.0025
    relief_opening_fraction: float = 1.0
    relief_discharge: float = 0.67
    relief_damping: float = 1200.0
    relief_spring: float = 10_000.0
    relief_max_opening: float = 0.0015
    relief_mass: float = 0.01
    relief_preload: float = 0.0
    relief_jet_angle: float = math.pi / 2
    # CircuitParams::paper
    system_volume: float = 5e-3
    unit_volume: float = 2e-6
    # CheckValve::default
    check_flow_coefficient: float = 7.5e-7
    check_cracking_pressure: float = 0.2e6
    check_opening_range: float = 0.05e6
    check_natural_frequency: float = 200.0
    check_damping_ratio: float = 0.7
    # OnOffValve::default
    on_off_diameter: float = 0.046
    on_off_opening_fraction: float = 1.0
    on_off_max_opening: float = 0.001
    on_off_discharge: float = 0.67
    on_off_natural_frequency_on: float = 206.9
    on_off_natural_frequency_off: float = 600.0
    on_off_damping_ratio: float = 0.7
    on_off_delay_on: float = 0.03
    on_off_delay_off: float = 0.067

    @classmethod
    def paper(cls, cracking_pressure: float) -> Params:
        """``CircuitParams::paper``: preload = p_crack·A_c/k_s (``ReliefValve::paper``)."""
        v = cls()
        preload = cracking_pressure * v.relief_area / v.relief_spring
        return cls(relief_preload=preload)

    # --- ReliefValve -------------------------------------------------------------------
    @property
    def relief_area(self) -> float:
        return math.pi * self.relief_diameter * self.relief_diameter / 4.0

    @property
    def relief_cracking_pressure(self) -> float:
        return self.relief_spring * self.relief_preload / self.relief_area

    @property
    def relief_edge(self) -> float:
        """c_d·π·d·f·sin φ (the flow area's gain)."""
        return (
            self.relief_discharge
            * math.pi
            * self.relief_diameter
            * self.relief_opening_fraction
            * math.sin(self.relief_jet_angle)
        )

    def relief_flow_force_rate(self, dp: Any) -> Any:
        """k_f = 2·c_d·Δp·π·d·f·sin φ·cos φ."""
        return 2.0 * self.relief_edge * math.cos(self.relief_jet_angle) * np.maximum(dp, 0.0)

    def relief_flow(self, x: Any, dp: Any) -> Any:
        return (
            self.relief_edge
            * np.minimum(np.maximum(x, 0.0), self.relief_max_opening)
            * math.sqrt(2.0 / self.density)
            * signed_sqrt(dp, DP_EPS)
        )

    def relief_acceleration(self, p: Any, x: Any, v: Any) -> Any:
        return (
            p * self.relief_area
            - self.relief_damping * v
            - self.relief_spring * (self.relief_preload + x)
            - self.relief_flow_force_rate(p) * np.maximum(x, 0.0)
        ) / self.relief_mass

    def relief_static_opening(self, p: float) -> float:
        stiffness = self.relief_spring + float(self.relief_flow_force_rate(p))
        return min(
            max((p * self.relief_area - self.relief_spring * self.relief_preload) / stiffness, 0.0),
            self.relief_max_opening,
        )

    def relief_static_pressure(self, q: float) -> float:
        """The static characteristic's root (``ReliefValve::static_pressure`` finds the
        same root by safeguarded Newton; bisection here, to 1e-9)."""
        crack = self.relief_cracking_pressure
        if q <= 0.0:
            return crack
        lo, hi = crack, crack + 1e6

        def passes(p: float) -> float:
            return float(self.relief_flow(self.relief_static_opening(p), p))

        while passes(hi) < q and hi < 1e10:
            hi = crack + 2.0 * (hi - crack)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if passes(mid) < q:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 1e-9 * hi:
                break
        return 0.5 * (lo + hi)

    # --- CheckValve --------------------------------------------------------------------
    def check_static_opening(self, dp: Any) -> Any:
        return np.minimum(
            np.maximum((dp - self.check_cracking_pressure) / self.check_opening_range, 0.0), 1.0
        )

    def check_flow(self, x: Any, dp: Any) -> Any:
        return (
            self.check_flow_coefficient
            * np.minimum(np.maximum(x, 0.0), 1.0)
            * signed_sqrt(np.maximum(dp, 0.0), DP_EPS)
        )

    # --- OnOffValve --------------------------------------------------------------------
    def on_off_flow(self, y: Any, dp: Any) -> Any:
        x = self.on_off_max_opening * (1.0 - np.minimum(np.maximum(y, 0.0), 1.0))
        return (
            self.on_off_discharge
            * math.pi
            * self.on_off_diameter
            * self.on_off_opening_fraction
            * x
            * math.sqrt(2.0 / self.density)
            * signed_sqrt(dp, DP_EPS)
        )


class DigitalPlant:
    """circuit.rs ``DigitalCircuit``. State
    ``[p_s, x_r, v_r, ω, (p_i, y_i, ẏ_i, c_i, ċ_i) per unit]``; the inputs
    (``speed_command``, ``spool_ref``, ``spool_wn``, ``active``) are held by the object
    and change only between segments.

    The per-unit lines of ``rhs`` and ``measures`` run on all units at once (the unit
    block of the state viewed as units × 5); the loss maps are asked unit by unit."""

    def __init__(self, units: Any, params: Params, motor_tau: float | None) -> None:
        self.units = list(units)
        self.params = params
        self.motor_tau = motor_tau
        n = len(self.units)
        self.displacements = np.array([float(u.displacement) for u in self.units])[:, None]
        self.speed_command = 0.0
        self.spool_ref = np.zeros((n, 1))
        self.spool_wn = np.full((n, 1), params.on_off_natural_frequency_off)
        self.active = 0

    @property
    def dim(self) -> int:
        return DIGITAL_OFFSET + UNIT_STATES * len(self.units)

    def _leakage(self, omega: np.ndarray, p: np.ndarray) -> np.ndarray:
        return np.stack([u.leakage(omega, p[i]) for i, u in enumerate(self.units)])

    def rhs(self, _t: float, y: np.ndarray) -> np.ndarray:
        """``DigitalCircuit::rhs``, vectorised over columns of `y`."""
        flat = y.ndim == 1
        if flat:
            y = y[:, None]
        pr = self.params
        nu, k = len(self.units), y.shape[1]
        ps, xr, vr, omega = y[0], y[1], y[2], y[3]
        beta = pr.bulk_modulus
        u = y[DIGITAL_OFFSET:].reshape(nu, UNIT_STATES, k)
        pi, spool, spool_v, check, check_v = (u[:, j] for j in range(UNIT_STATES))
        dy = np.empty_like(y)
        du = dy[DIGITAL_OFFSET:].reshape(nu, UNIT_STATES, k)
        cw, cz = pr.check_natural_frequency, pr.check_damping_ratio
        q_check = pr.check_flow(check, pi - ps)
        q_tank = pr.on_off_flow(spool, pi)
        into_system = q_check.sum(axis=0)
        # unit_flow(i, ω, p_i) = units[i].flow(ω, max(p_i, 0)) = ω·D_i − q_loss,i(ω, max(p_i, 0))
        unit_flow = omega * self.displacements - self._leakage(omega, np.maximum(pi, 0.0))
        du[:, 0] = beta / pr.unit_volume * (unit_flow - q_check - q_tank)
        wn, z = self.spool_wn, pr.on_off_damping_ratio
        a = wn * wn * (self.spool_ref - spool) - 2.0 * z * wn * spool_v
        du[:, 1], du[:, 2] = end_stop(spool, spool_v, a, 0.0, 1.0)
        target = pr.check_static_opening(pi - ps)
        a = cw * cw * (target - check) - 2.0 * cz * cw * check_v
        du[:, 3], du[:, 4] = end_stop(check, check_v, a, 0.0, 1.0)
        dy[0] = beta / pr.system_volume * (into_system - pr.relief_flow(xr, ps))
        a = pr.relief_acceleration(ps, xr, vr)
        dy[1], dy[2] = end_stop(xr, vr, a, 0.0, pr.relief_max_opening)
        if self.motor_tau is not None:
            dy[3] = (self.speed_command - omega) / self.motor_tau
        else:
            dy[3] = 0.0
        return dy[:, 0] if flat else dy

    def atol(self) -> np.ndarray:
        """``DigitalCircuit::atol``."""
        out = [10.0, 1e-9, 1e-6, 1e-6]
        for _ in self.units:
            out += [10.0, 1e-6, 1e-3, 1e-6, 1e-3]
        return np.array(out)

    def project(self, y: np.ndarray) -> None:
        """``DigitalCircuit::project``."""
        project_pair(y, 1, 0.0, self.params.relief_max_opening)
        for i in range(len(self.units)):
            b = DIGITAL_OFFSET + UNIT_STATES * i
            project_pair(y, b + 1, 0.0, 1.0)
            project_pair(y, b + 3, 0.0, 1.0)

    def stops(self) -> list[tuple[int, float, float]]:
        """(index, lo, hi) of every position with end stops."""
        out = [(1, 0.0, self.params.relief_max_opening)]
        for i in range(len(self.units)):
            b = DIGITAL_OFFSET + UNIT_STATES * i
            out += [(b + 1, 0.0, 1.0), (b + 3, 0.0, 1.0)]
        return out

    def measures(self, y: np.ndarray) -> dict[str, Any]:
        """``DigitalCircuit::measures``, vectorised over columns of `y`."""
        if y.ndim == 1:
            y = y[:, None]
        pr = self.params
        nu, k = len(self.units), y.shape[1]
        ps, xr, omega = y[0], y[1], y[3]
        u = y[DIGITAL_OFFSET:].reshape(nu, UNIT_STATES, k)
        pi, spool, check = u[:, 0], u[:, 1], u[:, 3]
        relief_flow = pr.relief_flow(xr, ps)
        q_check = pr.check_flow(check, pi - ps)
        q_tank = pr.on_off_flow(spool, pi)
        p_eval = np.maximum(pi, 0.0)
        q_loss = self._leakage(omega, p_eval)
        t_loss = np.stack([u.loss_torque(omega, p_eval[i]) for i, u in enumerate(self.units)])
        d = self.displacements
        active = np.array([[float(self.active >> i & 1)] for i in range(nu)])
        flow = q_check.sum(axis=0)
        two_beta = 2.0 * pr.bulk_modulus
        return {
            "flow": flow,
            "relief_flow": relief_flow,
            "power_in": ((pi * d + t_loss) * omega).sum(axis=0),
            "power_out": ps * flow,
            "pump_loss": (pi * q_loss + t_loss * omega).sum(axis=0),
            "valve_loss": ((pi - ps) * q_check + pi * q_tank).sum(axis=0),
            "relief_power": ps * relief_flow,
            "stored": ps * ps * pr.system_volume / two_beta
            + (pi * pi * pr.unit_volume / two_beta).sum(axis=0),
            "theoretical_flow": (active * omega * d).sum(axis=0),
        }


class VariablePlant:
    """circuit.rs ``VariableCircuit``. State ``[p_s, x_r, v_r, ε]``; input ``fraction_ref``."""

    def __init__(self, unit: Any, params: Params, speed: float, tau: float) -> None:
        self.unit = unit
        self.params = params
        self.speed = float(speed)
        self.tau = float(tau)
        self.max_displacement = float(unit.max_displacement)
        self.fraction_ref = 0.0
        self.active = 1

    @property
    def dim(self) -> int:
        return 4

    def rhs(self, _t: float, y: np.ndarray) -> np.ndarray:
        """``VariableCircuit::rhs``, vectorised over columns of `y`."""
        pr = self.params
        ps, xr, vr, eps = y[0], y[1], y[2], y[3]
        eps_c = np.minimum(np.maximum(eps, 0.0), 1.0)
        # unit.flow(ω, max(p_s, 0), clamp(ε)) = ω·ε·D − q_loss(ω, p, ε)
        q = self.speed * eps_c * self.max_displacement - self.unit.leakage(
            self.speed, np.maximum(ps, 0.0), eps_c
        )
        dy = np.empty_like(y)
        dy[0] = pr.bulk_modulus / pr.system_volume * (q - pr.relief_flow(xr, ps))
        a = pr.relief_acceleration(ps, xr, vr)
        dy[1], dy[2] = end_stop(xr, vr, a, 0.0, pr.relief_max_opening)
        dy[3] = (self.fraction_ref - eps) / self.tau
        return dy

    def atol(self) -> np.ndarray:
        """``VariableCircuit::atol``."""
        return np.array([10.0, 1e-9, 1e-6, 1e-7])

    def project(self, y: np.ndarray) -> None:
        """``VariableCircuit::project``."""
        project_pair(y, 1, 0.0, self.params.relief_max_opening)
        y[3] = min(max(y[3], 0.0), 1.0)

    def stops(self) -> list[tuple[int, float, float]]:
        # ε is clamped by project but has no velocity state (first-order lag); its
        # reference is always within [0, 1], so it never reaches a bound from inside.
        return [(1, 0.0, self.params.relief_max_opening)]

    def measures(self, y: np.ndarray) -> dict[str, Any]:
        """``VariableCircuit::measures`` (ε not clamped here, as in Rust)."""
        pr = self.params
        ps, xr, eps = y[0], y[1], y[3]
        omega = self.speed
        d = self.max_displacement
        p_eval = np.maximum(ps, 0.0)
        q_loss = self.unit.leakage(omega, p_eval, eps)
        flow = omega * eps * d - q_loss
        t_loss = self.unit.loss_torque(omega, p_eval, eps)
        relief_flow = pr.relief_flow(xr, ps)
        return {
            "flow": flow,
            "relief_flow": relief_flow,
            "power_in": (ps * eps * d + t_loss) * omega,
            "power_out": ps * flow,
            "pump_loss": ps * q_loss + t_loss * omega,
            "valve_loss": np.zeros_like(ps),
            "relief_power": ps * relief_flow,
            "stored": ps * ps * pr.system_volume / (2.0 * pr.bulk_modulus),
            "theoretical_flow": omega * eps * d,
        }


# --- controller (simulate.rs) ---------------------------------------------------------


def _mask(combination: Any) -> int:
    m = 0
    for i in combination:
        m |= 1 << int(i)
    return m


def decide(pump: Any, q: float, p: float, current: int | None, margin: float) -> tuple[int, float]:
    """controller.rs ``DigitalController``: (combination mask, speed) for demand `q` at
    pressure `p`."""
    q, p = max(q, 0.0), max(p, 0.0)
    point = pump.best(q, p)
    status = point.status
    if status == "feasible":
        mask = point.combination_mask
        if current is not None and current != mask and current != 0 and margin > 0.0:
            stay = next((c for c in pump.candidates(q, p) if c.combination_mask == current), None)
            if stay is not None and point.power_in >= stay.power_in * (1.0 - margin):
                return stay.combination_mask, stay.speed
        return mask, point.speed
    if status == "standby":
        return point.combination_mask, point.speed
    everything = (1 << len(pump.units)) - 1, pump.speed_range[1]
    if status == "above_maximum":
        return everything
    # below_minimum, unreachable: the least-power combination delivering at least the
    # demand at the lowest speed (ties: fewer units), else everything at full speed.
    slow = pump.speed_range[0]
    chosen = None
    for combo in pump.combinations():
        e = pump.evaluate(combo, slow, p)
        if e.flow >= q and (
            chosen is None
            or e.power_in < chosen.power_in
            or (e.power_in == chosen.power_in and len(combo) < len(chosen.combination))
        ):
            chosen = e
    if chosen is None:
        return everything
    return chosen.combination_mask, slow


def _instant_count(t0: float, t_end: float, period: float) -> int:
    """cycle.rs ``instant_count``: how many instants t0 + k·period fall before t_end."""
    n = 1
    while t0 + n * period < t_end:
        n += 1
    return n


def fraction_for(pump: Any, q: float, p: float) -> float:
    """simulate.rs ``fraction_for``."""
    point = pump.best(max(q, 0.0), max(p, 0.0))
    if point.status == "above_maximum":
        return 1.0
    return float(point.displacement_fraction)


def steady_check_drop(plant: DigitalPlant, mask: int, omega: float, p0: float) -> list[float]:
    """simulate.rs ``steady_check_drop``: per active unit, the check-valve drop that
    passes the unit's flow (bisection, 100 halvings)."""
    pr = plant.params
    out = []
    for i, unit in enumerate(plant.units):
        if not mask & (1 << i):
            out.append(0.0)
            continue
        lo, hi = pr.check_cracking_pressure, pr.check_cracking_pressure + 2e7
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            passes = float(pr.check_flow(pr.check_static_opening(mid), mid))
            delivered = omega * plant.displacements[i, 0] - unit.leakage(omega, p0 + mid)
            if passes < delivered:
                lo = mid
            else:
                hi = mid
        out.append(0.5 * (lo + hi))
    return out


# --- driver ---------------------------------------------------------------------------


@dataclass
class ReferenceResult:
    """Sampled signals (at dhp's output instants) and energies of a reference run."""

    t: np.ndarray
    pressure: np.ndarray
    flow: np.ndarray
    speed: np.ndarray
    active: np.ndarray
    displacement_fraction: np.ndarray
    power_in: np.ndarray
    energies: dict[str, float]
    commutations: int
    segments: int
    solves: int
    stop_events: int
    nfev: int
    njev: int
    nlu: int
    wall: float
    options: dict[str, Any] = field(default_factory=dict)


_ENERGY_KEYS = (
    ("shaft", "power_in"),
    ("output", "power_out"),
    ("pump_loss", "pump_loss"),
    ("valve_loss", "valve_loss"),
    ("relief", "relief_power"),
)


class _Recorder:
    """recorder.rs ``Recorder``: output instants t0 + j·h (an integer count, as in Rust)
    and energies (here by Gauss-Legendre quadrature on Radau's dense output)."""

    def __init__(self, t0: float, output_period: float, t_end: float) -> None:
        self.t0 = t0
        self.next_output = 0  # index j of the next output instant t0 + j·period
        self.output_period = output_period
        self.t_end = t_end
        self.rows: dict[str, list[float]] = {
            k: [] for k in ("t", "pressure", "flow", "speed", "active", "eps", "power_in")
        }
        self.energies = {k: 0.0 for k, _ in _ENERGY_KEYS}

    def sample(self, plant: Any, t: np.ndarray, states: np.ndarray, variable: bool) -> None:
        if t.size == 0:
            return
        m = plant.measures(states)
        r = self.rows
        r["t"].extend(t.tolist())
        r["pressure"].extend(states[0].tolist())
        r["flow"].extend(np.broadcast_to(m["flow"], t.shape).tolist())
        r["power_in"].extend(np.broadcast_to(m["power_in"], t.shape).tolist())
        if variable:
            r["speed"].extend([plant.speed] * t.size)
            r["eps"].extend(states[3].tolist())
        else:
            r["speed"].extend(states[3].tolist())
            r["eps"].extend([1.0] * t.size)
        r["active"].extend([plant.active] * t.size)

    def due(self, t1: float) -> np.ndarray:
        """The output instants up to `t1` (inclusive within 1e-12) not yet sampled."""
        out = []
        while True:
            at = self.t0 + self.next_output * self.output_period
            if at > t1 + 1e-12 or at > self.t_end + 1e-12:
                break
            out.append(at)
            self.next_output += 1
        return np.array(out)

    def integrate(self, plant: Any, sol: Any) -> None:
        ts = sol.t
        if ts.size < 2:
            return
        h = np.diff(ts)
        nodes = (ts[:-1, None] + h[:, None] * _GL_X[None, :]).ravel()
        m = plant.measures(sol.sol(nodes))
        for key, name in _ENERGY_KEYS:
            values = np.broadcast_to(m[name], nodes.shape).reshape(-1, _GL_X.size)
            self.energies[key] += float(np.sum(values @ _GL_W * h))


class _Segments:
    """Runs solve_ivp(Radau) from one event to the next, sampling and accumulating."""

    def __init__(
        self,
        plant: Any,
        rec: _Recorder,
        rtol: float,
        atol: np.ndarray,
        stops: str,
        time_limit: float | None,
        variable: bool,
    ) -> None:
        if stops not in ("restart", "events"):
            raise ValueError(f"stops: 'restart' or 'events', got {stops!r}")
        self.plant, self.rec, self.rtol, self.atol = plant, rec, rtol, atol
        self.stops, self.variable = stops, variable
        self.start = time.perf_counter()
        self.time_limit = time_limit
        self.segments = self.solves = self.stop_events = self.calls = 0
        self.nfev = self.njev = self.nlu = 0
        self.events: list[Any] = []
        if stops == "events":
            for index, lo, hi in plant.stops():
                slack = STOP_SLACK * (hi - lo)
                self.events.append(_stop_event(index, hi + slack, +1.0))
                self.events.append(_stop_event(index, lo - slack, -1.0))

    def _rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        self.calls += 1
        if self.time_limit is not None and self.calls % 256 == 0:
            self.check_time(t)
        return self.plant.rhs(t, y)

    def check_time(self, t: float) -> None:
        if self.time_limit is not None and time.perf_counter() - self.start > self.time_limit:
            raise ReferenceTimeout(
                f"scipy reference passed its {self.time_limit:.0f} s limit at t = {t:.3f} s"
            )

    def advance(self, t: float, target: float, y: np.ndarray) -> tuple[float, np.ndarray]:
        """Integrates from `t` to `target` (the Rust ``Integrator::advance``)."""
        if not t < target - 1e-15 * max(abs(target), 1.0):
            return t, y  # Rust takes no step: t stays
        self.check_time(t)
        self.segments += 1
        y = y.copy()
        self.plant.project(y)  # Rust projects after every step; here at each restart
        while True:
            sol = solve_ivp(
                self._rhs,
                (t, target),
                y,
                method="Radau",
                rtol=self.rtol,
                atol=self.atol,
                dense_output=True,
                vectorized=True,
                events=self.events or None,
            )
            self.solves += 1
            self.nfev += sol.nfev
            self.njev += sol.njev
            self.nlu += sol.nlu
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed at t = {sol.t[-1]:.6f} s: {sol.message}")
            t_stop = float(sol.t[-1])
            due = self.rec.due(target if sol.status == 0 else t_stop)
            if due.size:
                self.rec.sample(self.plant, due, sol.sol(due), self.variable)
            self.rec.integrate(self.plant, sol)
            y = sol.y[:, -1].copy()
            if sol.status == 0:
                return target, y
            # A spool passed an end stop: project, as the Rust step would have.
            self.stop_events += 1
            self.plant.project(y)
            t = t_stop
            if not t < target - 1e-15 * max(abs(target), 1.0):
                return target, y


def _stop_event(index: int, level: float, direction: float) -> Any:
    def event(_t: float, y: np.ndarray) -> float:
        return float(y[index] - level)

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = direction  # type: ignore[attr-defined]
    return event


def _atol(plant: Any, atol_scale: float | np.ndarray) -> np.ndarray:
    return plant.atol() * atol_scale


def simulate_digital(
    pump: Any,
    cycle: Any,
    load_pressure: float,
    *,
    rtol: float = 1e-4,
    atol_scale: float = 1.0,
    control_period: float = 0.01,
    output_period: float = 0.01,
    motor_tau: float | None = None,
    switch_margin: float = 0.01,
    stops: str = "restart",
    time_limit: float | None = None,
) -> ReferenceResult:
    """simulate.rs ``simulate_digital`` with scipy Radau as the integrator."""
    wall0 = time.perf_counter()
    params = Params.paper(load_pressure)
    n = len(pump.units)
    plant = DigitalPlant(pump.units, params, motor_tau)
    t0, t_end = float(cycle.times[0]), float(cycle.times[-1])

    def demand(t: float) -> float:
        return float(cycle.demand(t))

    # Start settled: the relief valve passing the first demand, the first decision in force.
    q0 = demand(t0)
    p0 = params.relief_static_pressure(q0)
    mask, speed = decide(pump, q0, p0, None, 0.0)
    y = np.zeros(plant.dim)
    y[0] = p0
    y[1] = params.relief_static_opening(p0)
    y[3] = speed
    plant.speed_command = speed
    plant.active = mask
    check_drop = steady_check_drop(plant, mask, speed, p0)
    for i in range(n):
        b = DIGITAL_OFFSET + UNIT_STATES * i
        if mask & (1 << i):
            y[b] = p0 + check_drop[i]
            y[b + 1] = 1.0
            y[b + 3] = float(params.check_static_opening(check_drop[i]))
            plant.spool_ref[i] = 1.0
            plant.spool_wn[i] = params.on_off_natural_frequency_on
    stored0 = float(np.asarray(plant.measures(y[:, None])["stored"]).item())

    rec = _Recorder(t0, output_period, t_end)
    seg = _Segments(plant, rec, rtol, _atol(plant, atol_scale), stops, time_limit, False)
    commutations = 0
    # Pending spool moves: (time, unit, reference, natural frequency).
    pending: list[tuple[float, int, float, float]] = []
    instants = _instant_count(t0, t_end, control_period)
    next_instant = 1
    t = t0
    rec.sample(plant, np.array([t0]), y[:, None], False)
    rec.next_output = 1

    while t < t_end:
        next_control = t0 + next_instant * control_period if next_instant < instants else math.inf
        next_valve = min((p[0] for p in pending), default=math.inf)
        target = min(next_control, next_valve, t_end)
        t, y = seg.advance(t, target, y)
        # Valve dead times that expire now.
        keep = []
        for entry in pending:
            when, unit, reference, wn = entry
            if when <= t + 1e-12:
                plant.spool_ref[unit] = reference
                plant.spool_wn[unit] = wn
            else:
                keep.append(entry)
        pending = keep
        if next_control <= t + 1e-12:
            next_instant += 1
            mask, speed = decide(pump, demand(t), float(y[0]), plant.active, switch_margin)
            if mask != plant.active:
                commutations += 1
                for i in range(n):
                    was, now = bool(plant.active & (1 << i)), bool(mask & (1 << i))
                    if was != now:
                        pending = [p for p in pending if p[1] != i]
                        if now:
                            pending.append(
                                (
                                    t + params.on_off_delay_on,
                                    i,
                                    1.0,
                                    params.on_off_natural_frequency_on,
                                )
                            )
                        else:
                            pending.append(
                                (
                                    t + params.on_off_delay_off,
                                    i,
                                    0.0,
                                    params.on_off_natural_frequency_off,
                                )
                            )
                plant.active = mask
            if speed != plant.speed_command:
                plant.speed_command = speed
                if motor_tau is None:
                    y = y.copy()
                    y[3] = speed

    energies = dict(rec.energies)
    energies["stored_change"] = (
        float(np.asarray(plant.measures(y[:, None])["stored"]).item()) - stored0
    )
    return _result(rec, seg, energies, commutations, wall0, rtol, atol_scale, stops)


def simulate_variable(
    pump: Any,
    cycle: Any,
    load_pressure: float,
    *,
    rtol: float = 1e-4,
    atol_scale: float = 1.0,
    control_period: float = 0.01,
    output_period: float = 0.01,
    stops: str = "restart",
    time_limit: float | None = None,
) -> ReferenceResult:
    """simulate.rs ``simulate_variable`` with scipy Radau as the integrator."""
    wall0 = time.perf_counter()
    params = Params.paper(load_pressure)
    t0, t_end = float(cycle.times[0]), float(cycle.times[-1])

    def demand(t: float) -> float:
        return float(cycle.demand(t))

    q0 = demand(t0)
    p0 = params.relief_static_pressure(q0)
    plant = VariablePlant(pump.unit, params, pump.speed, pump.tau)
    plant.fraction_ref = fraction_for(pump, q0, p0)
    y = np.array([p0, params.relief_static_opening(p0), 0.0, plant.fraction_ref])
    stored0 = float(np.asarray(plant.measures(y[:, None])["stored"]).item())
    rec = _Recorder(t0, output_period, t_end)
    seg = _Segments(plant, rec, rtol, _atol(plant, atol_scale), stops, time_limit, True)
    t = t0
    rec.sample(plant, np.array([t0]), y[:, None], True)
    rec.next_output = 1
    instants = _instant_count(t0, t_end, control_period)
    next_instant = 1
    while t < t_end:
        next_control = t0 + next_instant * control_period if next_instant < instants else math.inf
        target = min(next_control, t_end)
        t, y = seg.advance(t, target, y)
        if next_control <= t + 1e-12:
            next_instant += 1
            reference = fraction_for(pump, demand(t), float(y[0]))
            if reference != plant.fraction_ref:
                plant.fraction_ref = reference
    energies = dict(rec.energies)
    energies["stored_change"] = (
        float(np.asarray(plant.measures(y[:, None])["stored"]).item()) - stored0
    )
    return _result(rec, seg, energies, 0, wall0, rtol, atol_scale, stops)


def _result(
    rec: _Recorder,
    seg: _Segments,
    energies: dict[str, float],
    commutations: int,
    wall0: float,
    rtol: float,
    atol_scale: float,
    stops: str,
) -> ReferenceResult:
    r = rec.rows
    return ReferenceResult(
        t=np.array(r["t"]),
        pressure=np.array(r["pressure"]),
        flow=np.array(r["flow"]),
        speed=np.array(r["speed"]),
        active=np.array(r["active"], dtype=np.int64),
        displacement_fraction=np.array(r["eps"]),
        power_in=np.array(r["power_in"]),
        energies=energies,
        commutations=commutations,
        segments=seg.segments,
        solves=seg.solves,
        stop_events=seg.stop_events,
        nfev=seg.nfev,
        njev=seg.njev,
        nlu=seg.nlu,
        wall=time.perf_counter() - wall0,
        options={"rtol": rtol, "atol_scale": atol_scale, "stops": stops},
    )


def simulate(pump: Any, cycle: Any, load_pressure: float, **kwargs: Any) -> ReferenceResult:
    """The reference for a ``dhp.DigitalPump`` or ``dhp.VariableDisplacementPump``."""
    if hasattr(pump, "units"):
        return simulate_digital(pump, cycle, load_pressure, **kwargs)
    kwargs.pop("motor_tau", None)
    kwargs.pop("switch_margin", None)
    return simulate_variable(pump, cycle, load_pressure, **kwargs)


def window(cycle: Any, start: float, end: float) -> Any:
    """`cycle` restricted to [start, end] (a ``dhp.cycles.Cycle`` of the same kind)."""
    from dhp.cycles import Cycle

    if not start < end:
        raise ValueError(f"window: start {start} must be before end {end}")
    inner = [float(t) for t in cycle.times if start < t < end]
    times = [start, *inner, end]
    flows = [float(cycle.demand(t)) for t in times]
    return Cycle(
        np.array(times),
        np.array(flows),
        cycle.interpolation,
        name=f"{cycle.name}[{start:g}-{end:g}]",
    )
