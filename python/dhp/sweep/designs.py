"""Designs (tuples of unit displacements, m³/rad) and the families their units come
from: :func:`binary`, :func:`equal`, :func:`geometric`, :func:`grid`, :func:`family_unit`.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence

import numpy as np

from dhp import _dhp, catalog
from dhp.pump.unit import FixedUnit
from dhp.units import M3RAD_PER_CC_REV

__all__ = ["Design", "binary", "equal", "family_unit", "geometric", "grid"]


Design = tuple[float, ...]


def from_cc(values: Iterable[float]) -> Design:
    return tuple(float(v) * M3RAD_PER_CC_REV for v in values)


def binary(n: int, smallest_cc: float) -> Design:
    """Binary-coded sizes 1 : 2 : 4 … from `smallest_cc` (cm³/rev)."""
    return from_cc(smallest_cc * 2**i for i in range(n))


def equal(n: int, total_cc: float) -> Design:
    """`n` equal units summing to `total_cc`."""
    return from_cc([total_cc / n] * n)


def geometric(n: int, ratio: float, total_cc: float) -> Design:
    """Sizes in geometric progression with `ratio`, scaled to sum to `total_cc`."""
    raw = np.array([ratio**i for i in range(n)])
    return from_cc(raw / raw.sum() * total_cc)


def grid(
    sizes_cc: Sequence[float],
    n: int | Sequence[int],
    *,
    min_total_cc: float | None = None,
    max_total_cc: float | None = None,
) -> list[Design]:
    """Every multiset of `n` sizes from `sizes_cc` (ascending within a design), optionally
    only those whose total displacement lies within [`min_total_cc`, `max_total_cc`]."""
    counts = [n] if isinstance(n, int) else list(n)
    sizes = sorted(float(s) for s in sizes_cc)
    lo = -np.inf if min_total_cc is None else min_total_cc
    hi = np.inf if max_total_cc is None else max_total_cc
    return [
        from_cc(c)
        for k in counts
        for c in itertools.combinations_with_replacement(sizes, k)
        if lo <= sum(c) <= hi
    ]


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
