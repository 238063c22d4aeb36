r"""The loss model: a Wilson / McCandlish-Dorey form for positive-displacement pumps.

For a unit of (maximum) displacement D [m³/rad] at displacement fraction ε ∈ (0, 1]
(ε = 1 for a fixed unit), shaft speed ω [rad/s] and pressure rise Δp [Pa]::

    q_loss = Δp/μ · (c_s·D + c_s_eps·ε·D + k_s)                                [m³/s]
    T_loss = μ·ω·(c_v·D + c_v_eps·ε·D + k_v) + |Δp|·(c_f·D + c_f_eps·ε·D)
             + c_h_eps·Δp²·ε·D + t_0                                          [N·m]

    q_real = ω·ε·D − q_loss            η_v = q_real / (ω·ε·D)
    T_real = Δp·ε·D + T_loss           η_m = Δp·ε·D / T_real
    η_g = η_v·η_m

Leakage is laminar (the paper's Eq. 4: q_loss = k_leak·Δp with k_leak = (…)/μ); the
torque terms are the classical viscous (∝ μω), Coulomb (∝ Δp) and constant ones, plus
one Δp² term for mixed lubrication. Terms proportional to D are the **size law** of a
family whose members differ in one length (gear width, for the AZPW series); ``k_s``,
``k_v`` and ``t_0`` do not grow with D, so small members are relatively worse.

Fluid: ISO VG 46 mineral oil at 50 °C, ν ≈ 30 mm²/s (Walther/ASTM D341 through
46 mm²/s at 40 °C and 6.8 mm²/s at 100 °C), ρ = 870 kg/m³ (the paper's density), so
μ = ρ·ν = 0.026 Pa·s (:data:`VISCOSITY`).

SI throughout: m³/rad, rad/s, Pa, m³/s, N·m, Pa·s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import numpy.typing as npt

__all__ = ["DENSITY", "VISCOSITY", "LossModel", "SynthUnit"]

#: Dynamic viscosity of ISO VG 46 mineral oil at 50 °C (ν ≈ 30 mm²/s), Pa·s.
VISCOSITY: float = 0.026
#: Fluid density (the paper's value), kg/m³.
DENSITY: float = 870.0


@dataclass(frozen=True)
class LossModel:
    """Wilson / McCandlish-Dorey loss model of a positive-displacement pump.

    For a unit of (maximum) displacement ``D`` [m³/rad] at displacement fraction ``ε``::

        q_loss = Δp/μ·(c_s·D + c_s_eps·ε·D + k_s)                                [m³/s]
        T_loss = μ·ω·(c_v·D + c_v_eps·ε·D + k_v) + |Δp|·(c_f·D + c_f_eps·ε·D)
                 + c_h_eps·Δp²·ε·D + t_0                                          [N·m]

    Terms with ``_eps`` scale with the swept displacement ε·D; the others do not
    depend on ε. A fixed unit has all ``_eps`` coefficients zero, so ``eps`` has no
    effect on it.

    Attributes:
        mu: dynamic viscosity μ [Pa·s].
        c_s: laminar leakage proportional to D [-].
        c_s_eps: laminar leakage proportional to ε·D [-].
        k_s: size-independent laminar leakage, q = k_s·Δp/μ [m³].
        c_v: viscous drag proportional to D [-].
        c_v_eps: viscous drag proportional to ε·D [-].
        k_v: size-independent viscous drag, T = k_v·μ·ω [m³].
        c_f: Coulomb (pressure-proportional) friction proportional to D [-].
        c_f_eps: Coulomb friction proportional to ε·D [-].
        c_h_eps: friction proportional to Δp²·ε·D [1/Pa].
        t_0: constant friction torque [N·m].
    """

    mu: float = VISCOSITY  # Pa·s
    c_s: float = 0.0  # -
    c_s_eps: float = 0.0  # -
    k_s: float = 0.0  # m³
    c_v: float = 0.0  # -
    c_v_eps: float = 0.0  # -
    k_v: float = 0.0  # m³
    c_f: float = 0.0  # -
    c_f_eps: float = 0.0  # -
    c_h_eps: float = 0.0  # 1/Pa
    t_0: float = 0.0  # N·m

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"LossModel.{f.name} must be finite and >= 0, got {value!r}")
        if self.mu <= 0.0:
            raise ValueError(f"LossModel.mu must be > 0, got {self.mu!r}")

    def flow_loss(
        self,
        omega: npt.ArrayLike,
        dp: npt.ArrayLike,
        displacement: npt.ArrayLike,
        eps: npt.ArrayLike = 1.0,
    ) -> np.ndarray:
        """Leakage flow q_loss [m³/s] (laminar, so independent of ``omega``).

        Args:
            omega: shaft speed [rad/s].
            dp: pressure rise across the unit [Pa]; leakage follows its sign.
            displacement: the unit's (maximum) displacement D [m³/rad].
            eps: displacement fraction ε in (0, 1]; ignored by fixed units.

        Returns:
            Array of the broadcast shape of the arguments.
        """
        w, p, d, e = np.broadcast_arrays(
            *(np.asarray(a, dtype=float) for a in (omega, dp, displacement, eps))
        )
        conductance = (self.c_s * d + self.c_s_eps * e * d + self.k_s) / self.mu
        return np.asarray(p * conductance + 0.0 * w)

    def torque_loss(
        self,
        omega: npt.ArrayLike,
        dp: npt.ArrayLike,
        displacement: npt.ArrayLike,
        eps: npt.ArrayLike = 1.0,
    ) -> np.ndarray:
        """Loss torque T_loss [N·m]; at ``dp = 0`` it is the drag of a vented unit.

        Args:
            omega: shaft speed [rad/s].
            dp: pressure rise across the unit [Pa] (its magnitude is used).
            displacement: the unit's (maximum) displacement D [m³/rad].
            eps: displacement fraction ε in (0, 1]; ignored by fixed units.

        Returns:
            Array of the broadcast shape of the arguments.
        """
        w, p, d, e = np.broadcast_arrays(
            *(np.asarray(a, dtype=float) for a in (omega, dp, displacement, eps))
        )
        a = np.abs(p)
        viscous = self.mu * np.abs(w) * (self.c_v * d + self.c_v_eps * e * d + self.k_v)
        coulomb = a * (self.c_f * d + self.c_f_eps * e * d)
        high_load = self.c_h_eps * a * a * e * d
        return np.asarray(viscous + coulomb + high_load + self.t_0)


@dataclass(frozen=True)
class SynthUnit:
    """One representative unit: a displacement and the loss model that goes with it.

    Attributes:
        name: catalogue name, also the CSV file stem (e.g. ``'azpw-4'``).
        kind: ``'fixed'`` or ``'variable'``.
        displacement: displacement [m³/rad]; the maximum for a variable unit.
        model: its :class:`LossModel`.
        description: one line saying what it represents.
    """

    name: str
    kind: str
    displacement: float
    model: LossModel
    description: str

    def __post_init__(self) -> None:
        if self.kind not in ("fixed", "variable"):
            raise ValueError(f"SynthUnit.kind must be 'fixed' or 'variable', got {self.kind!r}")
        if not (math.isfinite(self.displacement) and self.displacement > 0.0):
            raise ValueError(f"SynthUnit.displacement must be > 0, got {self.displacement!r}")
