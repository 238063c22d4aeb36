"""Designs (tuples of unit displacements, m³/rad) and the families their units come
from: :func:`binary`, :func:`equal`, :func:`geometric`, :func:`grid`, :func:`family_unit`.

The families take displacements in m³/rad, as the rest of dhp does
(``grid([units.cc_per_rev(s) for s in (4, 5.5, 8)], 3)``). Until the next release they
still take cm³/rev, each time with a :class:`DeprecationWarning`: under the keywords
they had (``sizes_cc=``, ``min_total_cc=``, ``max_total_cc=``, ``smallest_cc=``,
``total_cc=``), and where a displacement is given as before 0.3, in cm³/rev, in place of
the same argument in m³/rad: a displacement above :data:`LARGEST` (1e-3 m³/rad,
6 283 cm³/rev, more than any pump's) is read as cm³/rev. Given in cm³/rev, a family's
designs are those it gave before, bit for bit (each size computed in cm³/rev, then
converted); the sweep configuration's ``sizes_cc`` and ``total_cc`` keys are read the
same way (:func:`grid_in` and its siblings take the unit).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from dhp import _dhp, catalog
from dhp._lib.settings import reject_unknown, warn_deprecated, warn_deprecated_unit
from dhp.pump.unit import FixedUnit
from dhp.units import M3RAD_PER_CC_REV

__all__ = [
    "LARGEST",
    "TOTAL_TOLERANCE",
    "Design",
    "binary",
    "equal",
    "family_unit",
    "geometric",
    "grid",
]


Design = tuple[float, ...]

#: A displacement above this (m³/rad; 6 283 cm³/rev, more than any pump's) given to a
#: family is one in cm³/rev, as before 0.3 (deprecated).
LARGEST = 1e-3
#: A design's total within this share of a bound of :func:`grid` is on the bound: sizes
#: converted from cm³/rev round (4 + 8 + 8 cm³/rev in m³/rad is not exactly
#: 20 cm³/rev in m³/rad, nor is 3.3 + 7.1 exactly 10.4).
TOTAL_TOLERANCE = 1e-9

#: SI per unit of the displacements a family is given in: m³/rad, cm³/rev.
SI, CC_REV = 1.0, M3RAD_PER_CC_REV


def from_cc(values: Iterable[float]) -> Design:
    """A design given in cm³/rev, in m³/rad."""
    return _scaled(values, CC_REV)


def _scaled(values: Iterable[float], unit: float) -> Design:
    """Sizes in a unit (`unit`: SI per it) as a design in m³/rad."""
    return tuple(float(v) * unit for v in values)


def binary(n: int, smallest: float | None = None, **deprecated: Any) -> Design:
    """Binary-coded sizes 1 : 2 : 4 … from `smallest` (m³/rad); ``smallest_cc=`` in
    cm³/rev is deprecated."""
    given, unit = _displacement("dhp.sweep.binary", "smallest", smallest, deprecated)
    reject_unknown(deprecated, "binary")
    return binary_in(n, _required(given, "binary", "smallest"), unit)


def equal(n: int, total: float | None = None, **deprecated: Any) -> Design:
    """`n` equal units summing to `total` (m³/rad); ``total_cc=`` in cm³/rev is
    deprecated."""
    given, unit = _displacement("dhp.sweep.equal", "total", total, deprecated)
    reject_unknown(deprecated, "equal")
    return equal_in(n, _required(given, "equal", "total"), unit)


def geometric(n: int, ratio: float, total: float | None = None, **deprecated: Any) -> Design:
    """Sizes in geometric progression with `ratio`, scaled to sum to `total` (m³/rad);
    ``total_cc=`` in cm³/rev is deprecated."""
    given, unit = _displacement("dhp.sweep.geometric", "total", total, deprecated)
    reject_unknown(deprecated, "geometric")
    return geometric_in(n, ratio, _required(given, "geometric", "total"), unit)


def grid(
    sizes: Sequence[float] | None = None,
    n: int | Sequence[int] | None = None,
    *,
    min_total: float | None = None,
    max_total: float | None = None,
    **deprecated: Any,
) -> list[Design]:
    """Every multiset of `n` sizes from `sizes` (m³/rad; ascending within a design),
    optionally only those whose total displacement lies within [`min_total`,
    `max_total`] (m³/rad; a total within :data:`TOTAL_TOLERANCE` of a bound is on it).
    `sizes` and `n` are both needed (their defaults stand only for the deprecated
    ``sizes_cc=``, cm³/rev, as are ``min_total_cc=`` and ``max_total_cc=``)."""
    where = "dhp.sweep.grid"
    given, unit = _displacement(where, "sizes", sizes, deprecated)
    low, low_unit = _displacement(where, "min_total", min_total, deprecated)
    high, high_unit = _displacement(where, "max_total", max_total, deprecated)
    reject_unknown(deprecated, "grid")
    return grid_in(
        _required(given, "grid", "sizes"),
        _required(n, "grid", "n"),
        _into(low, low_unit, unit),
        _into(high, high_unit, unit),
        unit,
    )


def binary_in(n: int, smallest: float, unit: float) -> Design:
    """:func:`binary` with `smallest` in a unit (`unit`: m³/rad per it)."""
    return _scaled((smallest * 2**i for i in range(n)), unit)


def equal_in(n: int, total: float, unit: float) -> Design:
    """:func:`equal` with `total` in a unit (`unit`: m³/rad per it)."""
    return _scaled([total / n] * n, unit)


def geometric_in(n: int, ratio: float, total: float, unit: float) -> Design:
    """:func:`geometric` with `total` in a unit (`unit`: m³/rad per it)."""
    raw = np.array([ratio**i for i in range(n)])
    return _scaled(raw / raw.sum() * total, unit)


def grid_in(
    sizes: Sequence[float],
    n: int | Sequence[int],
    min_total: float | None,
    max_total: float | None,
    unit: float,
) -> list[Design]:
    """:func:`grid` with the sizes and the bounds in one unit (`unit`: m³/rad per it)."""
    counts = [n] if isinstance(n, int) else list(n)
    ordered = sorted(float(s) for s in sizes)
    lo = -np.inf if min_total is None else min_total - TOTAL_TOLERANCE * abs(min_total)
    hi = np.inf if max_total is None else max_total + TOTAL_TOLERANCE * abs(max_total)
    return [
        _scaled(c, unit)
        for k in counts
        for c in itertools.combinations_with_replacement(ordered, k)
        if lo <= sum(c) <= hi
    ]


def _displacement(
    where: str, name: str, value: Any, deprecated: dict[str, Any]
) -> tuple[Any, float]:
    """`name` as given and the unit it is in (m³/rad per it): its deprecated keyword
    ``{name}_cc`` (popped from `deprecated`) or a value above :data:`LARGEST` is in
    cm³/rev, with a warning at the family's caller; otherwise m³/rad."""
    old = f"{name}_cc"
    if old in deprecated:
        warn_deprecated(where, old, f"{name}= (m³/rad)", stacklevel=3)
        if value is not None:
            raise _dhp.InputError(f"{name}, {old}: give one ({name}, in m³/rad)")
        return deprecated.pop(old), CC_REV
    if value is not None and _above_largest(value):
        warn_deprecated_unit(
            where,
            f"{name}={value!r}",
            "cm³/rev",
            f"{name}= in m³/rad (dhp.units.cc_per_rev); until then a displacement above "
            f"{LARGEST:g} m³/rad is read as cm³/rev",
            stacklevel=3,
        )
        return value, CC_REV
    return value, SI


def _into(value: float | None, given: float, unit: float) -> float | None:
    """`value`, in a unit `given` (m³/rad per it), in the unit `unit`."""
    if value is None or given == unit:
        return value
    return float(value) * given / unit


def _above_largest(value: Any) -> bool:
    """Whether a displacement, or any of several, is above :data:`LARGEST` (what is not a
    number is left for the family to refuse as before)."""
    try:
        values = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        return False
    return bool((values > LARGEST).any())


def _required(value: Any, function: str, name: str) -> Any:
    """`value`, or the TypeError Python gives for a missing argument."""
    if value is None:
        raise TypeError(f"{function}() missing 1 required argument: {name!r}")
    return value


def family_unit(
    family: Sequence[FixedUnit], displacement: float, name: str | None = None
) -> FixedUnit:
    """The unit of `displacement` (m³/rad) a sweep builds from `family`."""
    members = family_units(family)
    core = _dhp.family_unit([m._core for m in members], float(displacement))
    return FixedUnit._from_core(core, name or f"{displacement / M3RAD_PER_CC_REV:.3g} cc/rev")


def family_units(family: Sequence[FixedUnit] | FixedUnit | None) -> list[FixedUnit]:
    """The family's members: the shipped gear series by default."""
    if family is None:
        members: list[object] = [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    elif isinstance(family, FixedUnit):
        members = [family]
    else:
        members = list(family)
    units = [u for u in members if isinstance(u, FixedUnit)]
    if not units or len(units) != len(members):
        raise _dhp.InputError("family: the sweep builds its units from fixed units' maps")
    return units


def checked_design(k: int, design: Iterable[float]) -> Design:
    """Design `k` as a tuple of floats, each a positive displacement."""
    try:
        d = tuple(float(x) for x in design)
    except (TypeError, ValueError):
        d = ()
    if not d or any(not (np.isfinite(x) and x > 0) for x in d):
        raise _dhp.InputError(
            f"designs[{k}]: displacements must be positive numbers (m³/rad), got {design!r}"
        )
    return d
