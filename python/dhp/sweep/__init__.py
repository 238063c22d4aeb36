"""Design sweeps: which units, which sizes, for this duty cycle?

A design is a tuple of unit displacements (m³/rad). Each unit's loss maps come from a
*family* of units (default: the shipped gear series azpw-4, azpw-5.5, azpw-8): at a
member's displacement its own maps, between members their loss maps blended linearly in
displacement, outside the family the nearest member scaled ∝ D (gear pumps of one series
differ mostly in gear width). Every design is scored over each cycle, quasi-statically,
by the compiled core on all cores: a flow-only cycle at every load pressure (a relief
valve, ``load_pressure_pa``), a cycle with pressures on its own pressures (the
load-sensing load of :func:`dhp.simulate`, ``load_pressure_pa`` null). :func:`mix` weighs
several cycles into a machine's working day; :func:`sized` scales designs to a cycle's
flow. Columns, SI and each named with its unit (:func:`in_display_units`
gives kJ, MPa, L/min, cm³/rev for tables and figures):

- ``displacements_m3_rad`` (the design, m³/rad), ``total_displacement_m3_rad``,
  ``n_units``, ``cycle``, ``load_pressure_pa``;
- ``useful_efficiency`` — demanded hydraulic energy / shaft energy (a design that must
  oversupply at low flow pays for the excess it relieves);
- ``cycle_efficiency`` — delivered hydraulic energy / shaft energy;
- ``mean_eta_g`` — time mean of η_g while there is a demand (the paper's metric);
- ``extrapolated_s``: time the design's operating points relied on loss maps beyond
  their data (a :class:`dhp.ExtrapolationWarning` says so when any row has it);
- ``energy_in_j`` (shaft energy per cycle), ``energy_useful_j``, ``energy_out_j``
  (delivered into the system), and under a load-sensing load ``energy_metering_j``
  (lost across the metering orifice) and ``energy_relief_j`` (over the safety valve);
  ``duration_s`` of the cycle: the figures of :class:`dhp.Summary`, in J;
- ``unserved_s`` (time the demand could not be met exactly) and
  ``covers_cycle`` (no such time: filter on it before ranking, or undersized designs
  that simply cannot deliver the peak look efficient),
  ``commutations``, ``flow_min_m3s`` / ``flow_max_m3s`` (coverage at the load),
  ``flow_resolution_m3s`` (largest gap between the combinations' flows at the lowest
  speed: the paper's figure 3a problem).

:func:`run` can write results to a folder of Parquet chunks as they finish; a rerun
with the same inputs skips the finished chunks (a killed sweep loses nothing finished,
duplicates nothing, and a chunk that does not read back is recomputed). Each chunk is
written to a ``.tmp`` file and renamed, and its name carries a digest of its bytes
(``chunk-000012-<sha256[:16]>.parquet``): a damaged file, or one not holding that chunk's
rows and columns, is recomputed rather than reused. A folder whose chunks dhp < 0.3 wrote
(columns in kJ, MPa, L/min, cm³/rev) is refused, not mixed with SI chunks.

>>> from dhp import sweep, units
>>> [round(units.to_cc_per_rev(d), 9) for d in sweep.binary(3, units.cc_per_rev(2.0))]
[2.0, 4.0, 8.0]
>>> sizes = [units.cc_per_rev(s) for s in (4, 5.5, 8)]  # m³/rad
>>> len(sweep.grid(sizes, 3, max_total=units.cc_per_rev(20)))  # multisets of three sizes
8

The design families take displacements in m³/rad (:mod:`dhp.sweep.designs`; cm³/rev,
as before 0.3, still works for this release, with a :class:`DeprecationWarning`).

The package holds :mod:`dhp.sweep.designs` (designs and families), :mod:`dhp.sweep.run`
(:func:`run` and its execution: chunks, resume, Dask), :mod:`dhp.sweep.sized`,
:mod:`dhp.sweep.optimize`, :mod:`dhp.sweep.pareto`, :mod:`dhp.sweep.mix` (:func:`mix`),
:mod:`dhp.sweep.columns` (the columns' units and their display) and
:mod:`dhp.sweep.config` (the ``dhp sweep`` configuration file); every public name
is here.
"""

from __future__ import annotations

from dhp.sweep.columns import in_display_units
from dhp.sweep.designs import binary, equal, family_unit, geometric, grid
from dhp.sweep.mix import MIX as MIX  # the mix rows' cycle name, as before
from dhp.sweep.mix import mix
from dhp.sweep.optimize import OptimizeResult, optimize
from dhp.sweep.pareto import pareto
from dhp.sweep.run import run
from dhp.sweep.sized import flow_percentile, sized

__all__ = [
    "OptimizeResult",
    "binary",
    "equal",
    "family_unit",
    "flow_percentile",
    "geometric",
    "grid",
    "in_display_units",
    "mix",
    "optimize",
    "pareto",
    "run",
    "sized",
]
