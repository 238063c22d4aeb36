"""The extrapolation policy: results that rely on a loss map beyond its data are
flagged (an ``extrapolated`` column in frames, ``extrapolated_time`` in summaries) and
announced with an :class:`ExtrapolationWarning`. Turn the warning into an error with the
standard filter::

    import warnings, dhp
    warnings.simplefilter("error", dhp.ExtrapolationWarning)

Far beyond the data (more than twice the maps' speeds or pressures) is an error by
default: a unit mistake, not a question the maps can answer.
"""

from __future__ import annotations

import warnings

__all__ = ["ExtrapolationWarning", "warn_if_extrapolated"]


class ExtrapolationWarning(UserWarning):
    """A result relies on a loss map beyond its data (outside its axes, or where no data
    support the grid)."""


def warn_if_extrapolated(seconds: float, duration: float, what: str, stacklevel: int = 3) -> None:
    """Warn that `what` spent `seconds` of `duration` on points beyond the maps' data."""
    if seconds > 0:
        share = 100 * seconds / duration if duration > 0 else 100.0
        warnings.warn(
            f"{what}: {seconds:.3g} s ({share:.1f} % of the run) relied on loss maps beyond "
            "their data; those numbers are the maps' extrapolation "
            "(see the 'extrapolated' columns; warnings.simplefilter('error', "
            "dhp.ExtrapolationWarning) makes this an error)",
            ExtrapolationWarning,
            stacklevel=stacklevel,
        )
