"""Drives from the data-sheet form of IEC 61800-9-2 / EN 50598-2 (and IEC 60034-2-3).

Those standards have drive makers publish **relative losses** (in % of a rated power)
at a few **standard operating points** given as (relative speed %, relative torque %):

- :data:`PDS_POINTS`, the power drive system (motor + converter), relative to the
  motor's rated speed and torque: (0, 25), (0, 50), (0, 100), (50, 25), (50, 50),
  (50, 100), (100, 50), (100, 100);
- :data:`CDM_POINTS`, the complete drive module (the converter alone), in relative
  motor stator frequency and relative torque-producing current: the same, with 90 %
  instead of 100 % speed (the (90, 100) point classifies a CDM, IE0–IE2);
- :data:`MOTOR_POINTS`, the motor alone on a converter (IEC 60034-2-3's seven load
  points): (25, 25), (25, 100), (50, 25), (50, 50), (50, 100), (90, 50), (90, 100).

The PDS and CDM sets are as the sources cited in ``docs/drives.md`` list them; the
motor set is given as we understand IEC 60034-2-3 and could not be checked against the
standard's text here. Any other set of points works too.

**Between and beyond the points** the standards interpolate by models of their own
(IEC 61800-9-2 Annex C for the CDM; IEC 60034-2-3 / IEC 61800-9-2 Annex E for the
motor) whose exact formulas are not reproduced here (they could not be confirmed).
dhp uses a physical loss model instead, fitted by non-negative least squares to the
given points (:class:`StandardLossModel`): with n = ω/ω_r and t = T/T_r,

    P_loss / P_ref = c0 + c1·n + c2·n² + c3·t + c4·t²         (every c_k >= 0)

— a constant (standby, magnetising and converter auxiliaries), friction and hysteresis
iron losses ∝ speed, windage and eddy-current iron losses ∝ speed², converter
conduction and switching losses ∝ current ∝ torque, and copper and on-state resistance
losses ∝ torque². Non-negative coefficients keep every loss physical (never below zero,
never falling with load); ``terms=`` chooses a subset. Beyond the last point the model
extrapolates with these same physical trends, and the grid flags those nodes as
extrapolated (outside the points' convex hull).

Mapping a CDM's relative frequency and torque-producing current onto shaft speed and
torque through the motor's rating is an approximation (exact for a motor with
constant flux, no slip and current in proportion to torque).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dhp import _dhp
from dhp._lib.arrays import real_array
from dhp._lib.checks import optional_real, real
from dhp.drives.drive import Drive, TorqueLimit, limit_curve
from dhp.drives.report import DriveReport

__all__ = [
    "CDM_POINTS",
    "DEFAULT_TERMS",
    "MOTOR_POINTS",
    "PDS_POINTS",
    "TERMS",
    "StandardLossModel",
    "fit_standard_points",
    "from_standard_points",
]

#: Standard operating points (speed %, torque %) of a power drive system (IEC 61800-9-2).
PDS_POINTS: tuple[tuple[float, float], ...] = (
    (0, 25), (0, 50), (0, 100), (50, 25), (50, 50), (50, 100), (100, 50), (100, 100),
)  # fmt: skip
#: Standard operating points (frequency %, torque-producing current %) of a complete
#: drive module (IEC 61800-9-2); (90, 100) is the classification point.
CDM_POINTS: tuple[tuple[float, float], ...] = (
    (0, 25), (0, 50), (0, 100), (50, 25), (50, 50), (50, 100), (90, 50), (90, 100),
)  # fmt: skip
#: The seven load points (speed %, torque %) of a converter-fed motor (IEC 60034-2-3),
#: as we understand the standard (not checked against its text).
MOTOR_POINTS: tuple[tuple[float, float], ...] = (
    (25, 25), (25, 100), (50, 25), (50, 50), (50, 100), (90, 50), (90, 100),
)  # fmt: skip

#: The loss model's terms in n = ω/ω_r and t = T/T_r.
TERMS: dict[str, str] = {
    "constant": "1 (standby, magnetising, auxiliaries)",
    "speed": "n (friction, hysteresis iron losses)",
    "speed2": "n² (windage, eddy-current iron losses)",
    "torque": "t (conduction and switching losses ∝ current)",
    "torque2": "t² (copper and on-state resistance losses)",
}
DEFAULT_TERMS: tuple[str, ...] = tuple(TERMS)


def _basis(
    terms: Sequence[str], n: NDArray[np.float64], t: NDArray[np.float64]
) -> NDArray[np.float64]:
    columns = {
        "constant": np.ones_like(n),
        "speed": n,
        "speed2": n * n,
        "torque": t,
        "torque2": t * t,
    }
    return np.stack([columns[k] for k in terms], axis=-1)


@dataclass(frozen=True)
class StandardLossModel:
    """Losses fitted to standard points: ``P_loss = P_ref·Σ c_k·φ_k(ω/ω_r, T/T_r)``.

    Attributes:
        terms: the model's terms (keys of :data:`TERMS`).
        coefficients: c_k (fractions of `reference_power`), each >= 0.
        reference_power: W, the power the relative losses refer to.
        rated_speed: ω_r, rad/s.
        rated_torque: T_r, N·m.
        residual_max: W, the largest |model − given| at the points.
    """

    terms: tuple[str, ...]
    coefficients: tuple[float, ...]
    reference_power: float
    rated_speed: float
    rated_torque: float
    residual_max: float

    def loss(self, omega: ArrayLike, torque: ArrayLike) -> NDArray[np.float64]:
        """Loss power (W) at shaft speed `omega` (rad/s) and torque `torque` (N·m)."""
        n = real_array(omega, "omega") / self.rated_speed
        t = real_array(torque, "torque") / self.rated_torque
        n, t = np.broadcast_arrays(n, t)
        out = _basis(self.terms, n, t) @ np.asarray(self.coefficients)
        return np.asarray(self.reference_power * out, dtype=np.float64)


def _nnls(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """min ‖a·x − b‖ subject to x >= 0 (Lawson and Hanson's active-set method)."""
    _, k = a.shape
    x = np.zeros(k)
    passive = np.zeros(k, bool)
    tol = 1e-12 * max(1.0, float(np.abs(a).max(initial=0.0)) * float(np.abs(b).max(initial=0.0)))
    for _ in range(3 * k + 10):
        w = a.T @ (b - a @ x)
        candidates = ~passive & (w > tol)
        if not candidates.any():
            break
        passive[int(np.argmax(np.where(candidates, w, -np.inf)))] = True
        while True:
            z = np.zeros(k)
            z[passive] = np.linalg.lstsq(a[:, passive], b, rcond=None)[0]
            if np.all(z[passive] > 0):
                x = z
                break
            bad = passive & (z <= 0)
            with np.errstate(divide="ignore", invalid="ignore"):
                alpha = np.min(np.where(bad, x / (x - z), np.inf))
            x = x + alpha * (z - x)
            passive &= x > 1e-15
            x[~passive] = 0.0
            if not passive.any():
                break
    return x


def _points(points: object, losses_pct: object) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    try:
        pts = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise _dhp.InputError(
            "points: (speed %, torque %) pairs, e.g. dhp.drives.PDS_POINTS"
        ) from None
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] == 0:
        raise _dhp.InputError(
            f"points: (speed %, torque %) pairs, e.g. dhp.drives.PDS_POINTS; got shape {pts.shape}"
        )
    losses = real_array(losses_pct, "losses_pct").ravel()  # type: ignore[arg-type]
    if losses.size != pts.shape[0]:
        raise _dhp.InputError(
            f"losses_pct: one relative loss per point ({pts.shape[0]} points, {losses.size} losses)"
        )
    if not np.all(np.isfinite(pts)):
        i = int(np.flatnonzero(~np.isfinite(pts).all(axis=1))[0])
        raise _dhp.InputError(f"points[{i}]: must be finite, got {tuple(pts[i])}")
    if np.any(pts < 0):
        i = int(np.flatnonzero((pts < 0).any(axis=1))[0])
        raise _dhp.InputError(f"points[{i}]: speed and torque % must be >= 0, got {tuple(pts[i])}")
    if not np.all(np.isfinite(losses)):
        i = int(np.flatnonzero(~np.isfinite(losses))[0])
        raise _dhp.InputError(f"losses_pct[{i}]: must be finite, got {losses[i]}")
    if np.any(losses < 0):
        i = int(np.flatnonzero(losses < 0)[0])
        raise _dhp.InputError(f"losses_pct[{i}]: a loss must be >= 0 %, got {losses[i]:g}")
    keys = np.round(pts, 9)
    for i in range(len(keys)):
        same = np.flatnonzero((keys == keys[i]).all(axis=1))
        j = int(same[0])
        if j < i and abs(losses[j] - losses[i]) > 5e-3 * max(losses[i], losses[j]) + 1e-12:
            raise _dhp.InputError(
                f"points[{j}] and points[{i}] are the same point {tuple(pts[i])} with "
                f"different losses ({losses[j]:g} % and {losses[i]:g} %)"
            )
    return pts, losses


def fit_standard_points(
    points: Sequence[tuple[float, float]] | ArrayLike,
    losses_pct: ArrayLike,
    *,
    rated_power: float,
    rated_speed: float,
    reference_power: float | None = None,
    terms: Sequence[str] = DEFAULT_TERMS,
) -> StandardLossModel:
    """The loss model (module docs) fitted to relative losses at standard points.

    Args:
        points: (speed %, torque %) pairs, e.g. :data:`PDS_POINTS`.
        losses_pct: the relative losses at `points`, % of `reference_power`.
        rated_power: the motor's rated shaft power, W (100 % torque is
            ``rated_power / rated_speed``).
        rated_speed: the motor's rated speed (100 % speed), rad/s.
        reference_power: W, what the percentages refer to; default `rated_power`
            (a CDM data sheet refers to the CDM's rated apparent power: pass it here).
        terms: the model's terms, a subset of :data:`TERMS`.

    Raises :class:`dhp.InputError` naming the argument.
    """
    p_r = real(rated_power, "rated_power")
    w_r = real(rated_speed, "rated_speed")
    if not (np.isfinite(p_r) and p_r > 0):
        raise _dhp.InputError(f"rated_power: a power > 0 (W), got {rated_power!r}")
    if not (np.isfinite(w_r) and w_r > 0):
        raise _dhp.InputError(f"rated_speed: a speed > 0 (rad/s), got {rated_speed!r}")
    p_ref = optional_real(reference_power, "reference_power")
    if p_ref is None:
        p_ref = p_r
    elif not (np.isfinite(p_ref) and p_ref > 0):
        raise _dhp.InputError(f"reference_power: a power > 0 (W), got {reference_power!r}")
    if isinstance(terms, str) or not all(isinstance(k, str) for k in terms):
        raise _dhp.InputError(f"terms: a sequence of names from {', '.join(TERMS)}")
    chosen = tuple(terms)
    unknown = [k for k in chosen if k not in TERMS]
    if unknown or not chosen or len(set(chosen)) != len(chosen):
        raise _dhp.InputError(
            f"terms: distinct names from {', '.join(TERMS)}, got {list(chosen)!r}"
        )
    pts, losses = _points(points, losses_pct)
    distinct = np.unique(np.round(pts, 9), axis=0).shape[0]
    if distinct < len(chosen):
        raise _dhp.InputError(
            f"points: {distinct} distinct points cannot fit {len(chosen)} terms "
            f"({', '.join(chosen)}); give more points or fewer terms="
        )
    n, t = pts[:, 0] / 100, pts[:, 1] / 100
    a = _basis(chosen, n, t)
    target = losses / 100
    coefficients = _nnls(a, target)
    residual = float(np.abs(a @ coefficients - target).max()) * p_ref
    return StandardLossModel(
        terms=chosen,
        coefficients=tuple(float(c) for c in coefficients),
        reference_power=p_ref,
        rated_speed=w_r,
        rated_torque=p_r / w_r,
        residual_max=residual,
    )


def from_standard_points(
    points: Sequence[tuple[float, float]] | ArrayLike,
    losses_pct: ArrayLike,
    *,
    rated_power: float,
    rated_speed: float,
    reference_power: float | None = None,
    torque_limit: TorqueLimit | None = None,
    inertia: float = 0.0,
    regenerative: bool = False,
    speed_nodes: ArrayLike | None = None,
    torque_nodes: ArrayLike | None = None,
    terms: Sequence[str] = DEFAULT_TERMS,
    name: str | None = None,
) -> Drive:
    """A :class:`Drive` from a data sheet's relative losses at standard operating points.

    Args:
        points: (speed %, torque %) pairs: :data:`PDS_POINTS` for a motor with its
            converter, :data:`CDM_POINTS` for a converter, :data:`MOTOR_POINTS` for a
            motor, or any other set.
        losses_pct: the relative losses at `points`, % of `reference_power`.
        rated_power: the motor's rated shaft power, W.
        rated_speed: the motor's rated speed, rad/s (e.g. ``dhp.units.rpm(1475)``).
        reference_power: what the percentages refer to (W); default `rated_power`.
        torque_limit: T_max(ω): one torque (N·m) or ``(speeds, torques)``; default the
            largest torque of the points (100 %: the rated torque).
        inertia: rotor inertia, kg·m².
        regenerative: whether braking power returns to the grid (:class:`Drive`).
        speed_nodes: the grid's speeds (rad/s); default 21 nodes from 0 to the rated
            speed (or the largest point's speed).
        torque_nodes: the grid's torques (N·m); default 21 nodes from 0 to the torque
            limit (or the largest point's torque).
        terms: the loss model's terms (:data:`TERMS`).
        name: a label.

    The losses between and beyond the points are the fitted model's (module docs);
    nodes outside the points' convex hull are flagged as extrapolated. The report's
    residual says how closely the model meets the given points. Raises
    :class:`dhp.InputError` naming the argument.
    """
    model = fit_standard_points(
        points,
        losses_pct,
        rated_power=rated_power,
        rated_speed=rated_speed,
        reference_power=reference_power,
        terms=terms,
    )
    pts, losses = _points(points, losses_pct)
    w_r, t_r = model.rated_speed, model.rated_torque
    point_speed = pts[:, 0] / 100 * w_r
    point_torque = pts[:, 1] / 100 * t_r
    residual = np.abs(model.loss(point_speed, point_torque) - losses / 100 * model.reference_power)
    limit_speeds, limit_torques = limit_curve(torque_limit, max(float(point_torque.max()), 1e-9))

    def nodes(given: ArrayLike | None, label: str, top: float) -> NDArray[np.float64]:
        if given is None:
            return np.linspace(0.0, top, 21)
        arr = real_array(given, label).ravel()
        if arr.size < 2 or not np.all(np.isfinite(arr)) or np.any(np.diff(arr) <= 0) or arr[0] < 0:
            raise _dhp.InputError(
                f"{label}: at least two finite, non-negative, strictly increasing values"
            )
        return arr

    s = nodes(speed_nodes, "speed_nodes", max(w_r, float(point_speed.max())))
    t = nodes(torque_nodes, "torque_nodes", max(max(limit_torques), float(point_torque.max())))
    mesh_s, mesh_t = np.meshgrid(s, t, indexing="ij")
    loss = model.loss(mesh_s, mesh_t)
    axes = [[float(v) for v in s], [float(v) for v in t]]
    covered = np.asarray(
        _dhp.coverage(axes, [np.ascontiguousarray(point_speed), np.ascontiguousarray(point_torque)])
    ).reshape(loss.shape)
    coefficients = ", ".join(
        f"{k} {100 * c:.3g} %" for k, c in zip(model.terms, model.coefficients, strict=True)
    )
    report = DriveReport(
        source="standard points",
        points=int(pts.shape[0]),
        given=("relative losses at standard points",),
        speed_data=(float(point_speed.min()), float(point_speed.max())),
        torque_data=(float(point_torque.min()), float(point_torque.max())),
        speed_grid=(float(s[0]), float(s[-1])),
        torque_grid=(float(t[0]), float(t[-1])),
        loss_extrapolated=float(1 - covered.mean()),
        loss_residual_max=float(residual.max()),
        loss_residual_rms=float(np.sqrt(np.mean(residual**2))),
        torque_limit="the torque_limit argument" if torque_limit is not None else "the points",
        inertia="the inertia argument",
        notes=(f"loss model fitted: {coefficients} of {model.reference_power:g} W",),
    )
    return Drive(
        s,
        t,
        loss,
        covered=covered,
        torque_limit=(np.asarray(limit_speeds), np.asarray(limit_torques)),
        inertia=inertia,
        regenerative=regenerative,
        rated_speed=w_r,
        rated_torque=t_r,
        name=name or "standard points",
        report=report,
    )
