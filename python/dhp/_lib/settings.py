"""The settings objects at the door: a :class:`dhp.ControlSettings`,
:class:`dhp.IntegratorSettings` or :class:`dhp.LoadSensing` as given (or the core's
defaults), with the flat keywords they replace still taken for one release, each with a
:class:`DeprecationWarning` that names its replacement. No default is written here: every
one comes from the core.
"""

from __future__ import annotations

import warnings
from typing import Any

from dhp._dhp import ControlSettings, InputError, IntegratorSettings, LoadSensing, Policy
from dhp._lib.checks import real

__all__ = [
    "CONTROL_KEYWORDS",
    "INTEGRATOR_KEYWORDS",
    "LOAD_SENSING_KEYWORDS",
    "control_settings",
    "integrator_settings",
    "load_sensing_settings",
    "reject_unknown",
    "warn_deprecated",
    "warn_deprecated_unit",
]

#: The flat keywords :class:`dhp.ControlSettings` replaces: old name -> its setting.
CONTROL_KEYWORDS = {
    "control_period": "control_period",
    "switch_margin": "switch_margin",
    "policy": "policy",
    "speed_follows_valves": "commutation",
}

#: The flat keywords :class:`dhp.IntegratorSettings` replaces.
INTEGRATOR_KEYWORDS = ("rtol", "atol_scale", "fixed_step", "max_step")


def warn_deprecated(where: str, old: str, new: str, stacklevel: int) -> None:
    """Warns that `where`'s keyword `old` is deprecated for `new`."""
    warnings.warn(
        f"{where}: the keyword {old}= is deprecated and will be removed in the next "
        f"release; pass {new} instead",
        DeprecationWarning,
        stacklevel=stacklevel + 1,
    )


def warn_deprecated_unit(where: str, what: str, unit: str, new: str, stacklevel: int) -> None:
    """Warns that `where`'s `what`, given in `unit` as before, is deprecated for `new`."""
    warnings.warn(
        f"{where}: {what} in {unit} is deprecated and will be refused in the next "
        f"release; give {new}",
        DeprecationWarning,
        stacklevel=stacklevel + 1,
    )


def control_settings(
    control: object, legacy: dict[str, Any], where: str, *, stacklevel: int = 3
) -> ControlSettings:
    """`control` (None: the core's defaults), with the deprecated keywords of
    :data:`CONTROL_KEYWORDS` popped from `legacy` and applied over it."""
    if control is None:
        settings = ControlSettings()
    elif isinstance(control, ControlSettings):
        settings = control
    else:
        raise InputError(
            f"control: expected a dhp.ControlSettings (e.g. dhp.ControlSettings("
            f"switch_margin=0.02)), got {type(control).__name__}"
        )
    changes: dict[str, Any] = {}
    for old, new in CONTROL_KEYWORDS.items():
        if old not in legacy:
            continue
        value = legacy.pop(old)
        if old == "speed_follows_valves":
            warn_deprecated(
                where, old, "control=dhp.ControlSettings(commutation='follows_valves')", stacklevel
            )
            if not isinstance(value, bool):
                raise InputError(f"speed_follows_valves: expected a bool, got {value!r:.40}")
            changes[new] = "follows_valves" if value else "stepped"
        elif old == "policy":
            warn_deprecated(where, old, "control=dhp.ControlSettings(policy=...)", stacklevel)
            changes[new] = Policy.greedy() if value is None else value  # None was greedy
        else:
            warn_deprecated(where, old, f"control=dhp.ControlSettings({new}=...)", stacklevel)
            changes[new] = real(value, old)
    return settings.replace(**changes) if changes else settings


def integrator_settings(
    integrator: object, legacy: dict[str, Any], where: str, *, stacklevel: int = 3
) -> IntegratorSettings:
    """`integrator` (None: the core's defaults), with the deprecated keywords of
    :data:`INTEGRATOR_KEYWORDS` popped from `legacy` and applied over it."""
    if integrator is None:
        settings = IntegratorSettings()
    elif isinstance(integrator, IntegratorSettings):
        settings = integrator
    else:
        raise InputError(
            f"integrator: expected a dhp.IntegratorSettings (e.g. dhp.IntegratorSettings("
            f"rtol=1e-6)), got {type(integrator).__name__}"
        )
    given = {k: legacy.pop(k) for k in INTEGRATOR_KEYWORDS if k in legacy}
    if not given:
        return settings
    for old in given:
        warn_deprecated(where, old, f"integrator=dhp.IntegratorSettings({old}=...)", stacklevel)
    merged = {
        "rtol": settings.rtol,
        "atol_scale": settings.atol_scale,
        "fixed_step": settings.fixed_step,
        "max_step": settings.max_step,
    }
    for k, v in given.items():
        merged[k] = None if k == "fixed_step" and v is None else real(v, k)
    return IntegratorSettings(**merged)


#: The flat keywords :class:`dhp.LoadSensing` replaces.
LOAD_SENSING_KEYWORDS = ("margin", "standby_pressure", "moving_flow", "relief_pressure")


def load_sensing_settings(
    load_sensing: object,
    legacy: dict[str, Any],
    where: str,
    *,
    names: tuple[str, ...] = ("margin", "relief_pressure"),
    stacklevel: int = 3,
) -> LoadSensing | None:
    """`load_sensing` (None stays None: the core's defaults where the cycle gives
    pressures), with the deprecated keywords `names` (of :data:`LOAD_SENSING_KEYWORDS`:
    those `where` took) popped from `legacy` and applied over it (each None given is the
    default, as it was)."""
    if load_sensing is not None and not isinstance(load_sensing, LoadSensing):
        raise InputError(
            f"load_sensing: expected a dhp.LoadSensing (e.g. dhp.LoadSensing(margin=2e6)), "
            f"got {type(load_sensing).__name__}"
        )
    given = {k: legacy.pop(k) for k in names if k in legacy}
    given = {k: v for k, v in given.items() if v is not None}
    if not given:
        return load_sensing
    for old in given:
        warn_deprecated(where, old, f"load_sensing=dhp.LoadSensing({old}=...)", stacklevel)
    base = load_sensing if load_sensing is not None else LoadSensing()
    merged: dict[str, Any] = {
        "margin": base.margin,
        "standby_pressure": base.standby_pressure,
        "moving_flow": base.moving_flow,
        "relief_pressure": base.relief_pressure,
    }
    merged.update({k: real(v, k) for k, v in given.items()})
    return LoadSensing(**merged)


def reject_unknown(legacy: dict[str, Any], where: str) -> None:
    """What is left of `legacy` is no keyword of `where`: the TypeError Python gives."""
    if legacy:
        name = next(iter(legacy))
        raise TypeError(f"{where}() got an unexpected keyword argument {name!r}")
