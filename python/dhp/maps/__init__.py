"""Reading manufacturer pump data into loss maps.

A data file (CSV or Parquet) holds one row per measured or digitised point. Column
names carry their unit; ingestion converts once to SI:

=====================  ==================================================================
quantity               accepted columns
=====================  ==================================================================
speed                  ``speed_rpm``, ``speed_rad_s``
pressure rise          ``pressure_bar``, ``pressure_mpa``, ``pressure_kpa``, ``pressure_pa``,
                       ``pressure_psi``
delivered flow         ``flow_lpm``, ``flow_m3s``, ``flow_gpm`` (US), or ``eta_v`` (fraction)
                       / ``eta_v_pct`` (percent)
shaft torque           ``torque_nm``, ``power_kw`` (shaft input power), or ``eta_m``
                       (fraction) / ``eta_m_pct`` (percent)
displacement setting   ``displacement_fraction`` (0–1) or ``displacement_pct`` (0–100;
                       variable units only)
displacement           ``displacement_cc_rev`` or ``displacement_m3_rad`` (or the
                       ``displacement`` argument, m³/rad; the maximum for a variable unit)
ignored text           ``comment``, ``note``, ``source``, ``curve``
=====================  ==================================================================

Flow and torque may be empty on some rows (flow and torque curves are often digitised
at different points); each loss map is fitted from the rows that have its quantity.

**Files as they come.** A data sheet export needs no editing; what cannot be found from
the file is said with a :class:`dhp.FileFormat` (``read(path, format=...)``): its
``columns`` map the file's own headers to these names
(``{"Speed [rpm]": "speed_rpm", "Remarks": None}``), lines above the header are skipped
(found, or ``skip_rows``), ``;``-separated files with decimal commas are recognised (or
``separator``, ``decimal``), Excel's byte-order mark and CRLF line ends are fine,
``encoding`` reads other encodings, and a leading pandas index column is dropped. See
:mod:`dhp._lib.tables` for the exact rules.

**Gridding.** Points may be scattered along a few curves. They are turned into loss
quantities (``q_loss = ω·D − q``, ``T_loss = T − Δp·D``) and fitted on a rectilinear
grid by regularised least squares (:func:`dhp._dhp.fit_grid`: the multilinear
interpolant closest to the data with the least curvature, so empty cells are filled
smoothly and the map extends linearly beyond the data). Laminar leakage vanishes with
the pressure difference, so the leakage fit is also held to ``q_loss(ω, 0) = 0``. Nodes
outside the data's convex hull are *extrapolated*; the :class:`MapReport` says how many
and where, and :meth:`dhp.FixedUnit.extrapolated` flags evaluations there.

**Refused data** (raise :class:`dhp.MapError` naming file, line, row and column, what was
seen and what to do): missing, unknown or ambiguous columns (with the nearest valid
name), columns whose unit cannot be told, non-finite or empty required values, negative
speed, pressure, flow or torque, an efficiency above 1 (100 %; beyond a 0.1 % rounding
allowance), duplicate points that disagree (by more than 0.5 %), too few points to span
a grid, a file mixing decimal commas and points, UTF-16 or bytes that are not the file's
encoding, repeated header names and blank lines inside the table.

Modules: :mod:`~dhp.maps.columns` (the column schema), :mod:`~dhp.maps.read` (files and
frames into units), :mod:`~dhp.maps.fit` (gridding through the core),
:mod:`~dhp.maps.report` (:class:`MapReport`), :mod:`~dhp.maps.scale` (:func:`scaled`).
"""

from __future__ import annotations

from dhp._dhp import DEFAULT_SMOOTHING, MapError

# The function `read` takes the package attribute from the submodule of that name.
from dhp.maps.read import read, read_frame
from dhp.maps.report import MapReport
from dhp.maps.scale import scaled

__all__ = ["DEFAULT_SMOOTHING", "MapError", "MapReport", "read", "read_frame", "scaled"]
