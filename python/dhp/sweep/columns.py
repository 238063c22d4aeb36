"""The units of a sweep's columns. Frames (:func:`dhp.sweep.run`, :func:`dhp.sweep.mix`)
and the Parquet chunks they are written to are SI, each column named with its unit
(``energy_in_j``, ``load_pressure_pa``, ``flow_max_m3s``, ``displacements_m3_rad``,
``drive_rated_w``); :func:`in_display_units` gives the same frame in the units people
read (``energy_in_kj``, ``load_pressure_mpa``, ``flow_max_lpm``, ``displacements_cc``
in cm³/rev, ``drive_rated_kw``), for the command line's tables and files and for
figures. The conversion is :mod:`dhp._lib.display`'s, which the study's report shares.

>>> import polars as pl
>>> in_display_units(pl.DataFrame({"energy_in_j": [1500.0], "commutations": [3]})).to_dicts()
[{'energy_in_kj': 1.5, 'commutations': 3}]
"""

from __future__ import annotations

from dhp._lib.display import DISPLAY_UNITS, display_unit, in_display_units

__all__ = ["DISPLAY_UNITS", "display_unit", "in_display_units"]
