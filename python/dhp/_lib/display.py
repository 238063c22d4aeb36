"""Display units for result frames. A frame dhp returns (a sweep's, :func:`dhp.sweep.run`;
the study's, :func:`dhp.study.run`) is SI, each column named with its unit
(``energy_in_j``, ``load_pressure_pa``, ``flow_max_m3s``, ``displacements_m3_rad``,
``drive_rated_w``, ``speed_rad_s``); :func:`in_display_units` gives the same frame in the
units people read (``energy_in_kj``, ``load_pressure_mpa``, ``flow_max_lpm``,
``displacements_cc`` in cm³/rev, ``drive_rated_kw``, ``speed_rpm``), for what the command
line prints and writes for people, the study's report and figures.

>>> import polars as pl
>>> in_display_units(pl.DataFrame({"load": ["20 MPa", "load sensing"],
...                                 "load_pressure_pa": [2e7, None]})).to_dicts()
[{'load': '20 MPa', 'load_pressure_mpa': 20.0}, {'load': 'load sensing', 'load_pressure_mpa': None}]
"""

from __future__ import annotations

import polars as pl

from dhp.units import M3RAD_PER_CC_REV, M3S_PER_LPM, PA_PER_MPA, RAD_S_PER_RPM

__all__ = ["DISPLAY_UNITS", "display_unit", "in_display_units"]

#: An SI column's unit suffix -> (the display suffix, SI per display unit, its symbol,
#: decimals kept). Displacements are rounded to 1e-6 cm³/rev (``4 + 8``, not
#: ``3.9999999999999996 + 8``); the rest are divided only, as :mod:`dhp.units` divides
#: (``speed_rad_s`` / :data:`~dhp.units.RAD_S_PER_RPM` is ``to_rpm``).
DISPLAY_UNITS: dict[str, tuple[str, float, str, int | None]] = {
    "_j": ("_kj", 1e3, "kJ", None),
    "_w": ("_kw", 1e3, "kW", None),
    "_pa": ("_mpa", PA_PER_MPA, "MPa", None),
    "_m3s": ("_lpm", M3S_PER_LPM, "L/min", None),
    "_m3_rad": ("_cc", M3RAD_PER_CC_REV, "cm³/rev", 6),
    "_rad_s": ("_rpm", RAD_S_PER_RPM, "rpm", None),
}


def display_unit(column: str) -> tuple[str, float, str, int | None] | None:
    """(its display name, SI per display unit, the unit's symbol, decimals kept) of an
    SI column, or None for one shown as it is (a count, an efficiency, seconds)."""
    for suffix, (shown, factor, symbol, decimals) in DISPLAY_UNITS.items():
        if column.endswith(suffix):
            return column[: -len(suffix)] + shown, factor, symbol, decimals
    return None


def in_display_units(frame: pl.DataFrame) -> pl.DataFrame:
    """`frame` (SI, as :func:`dhp.sweep.run` and :func:`dhp.study.run` return it) with
    each column in a unit of :data:`DISPLAY_UNITS` converted and renamed
    (``energy_in_j`` -> ``energy_in_kj``, a list column item by item); the other columns
    as they are, in the same order."""
    columns = []
    for column in frame.get_columns():
        unit = display_unit(column.name)
        if unit is None:
            columns.append(column)
            continue
        shown, factor, _, decimals = unit
        if isinstance(column.dtype, pl.List):
            items = pl.element() / factor
            items = items if decimals is None else items.round(decimals)
            converted = column.list.eval(items)
        else:
            # Divided as numpy divides (polars multiplies by 1/factor, an ulp apart from
            # the quotient); nulls (a cycle's own pressures) stay null.
            values = pl.Series(column.cast(pl.Float64).to_numpy() / factor)
            converted = values if decimals is None else values.round(decimals)
            converted = converted.set(column.is_null(), None)
        columns.append(converted.alias(shown))
    return pl.DataFrame(columns)
