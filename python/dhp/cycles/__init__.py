"""Duty cycles: demanded flow over time.

:func:`paper` is dhp's reconstruction of the flow-demand cycle of COB-2021-1613 (its
figure 9): 12 steps over 60 s between 2 and 25 L/min, 26 s of it (43 %) at 2 L/min and
32 s at 3 L/min or less. The paper prints no numbers for it; each choice comes from its
text. The highest level, 25 L/min, is where the VDP reaches the "86 % of its maximum
displacement" of §4 (25/(28 cm³/rev · 1050 rpm) = 0.85). The lowest, 2 L/min, is the
least the DHP delivers without spilling (its 4 cm³/rev unit at 500 rpm) and the "lowest
flow rate requested" at which the paper quotes both pumps (DHP above 60 %, VDP below 40
%). The levels between (3, 5, 8, 10, 12, 15, 20 L/min) span the combinations of figure
3, and the steps of 4 to 6 s are long enough for the VDP's swash plate (τ = 0.14 s) and
the relief valve (0.12 s) to settle, as the plateaus of figures 9 to 11 do. The long
low-flow periods ("low demand cycles", §5) weigh the means: every mean is close to
linear in the share of time at 2 L/min, and the study's sensitivity table shows by how
much. §4 keeps the DHP at 1000 rpm on standby, which implies zero-demand periods
somewhere in the experiment; the paper's figures describe a cycle between about 2 and 25
L/min, so the reconstruction has none, and the sensitivity table shows what standby
before and after the work changes. Results on this cycle are comparable with the paper's
in kind, not to the decimal.

:func:`read` takes a user's cycle from CSV or Parquet: a ``t_s`` column, a flow column
(``flow_lpm``, ``flow_m3s``, ``flow_gpm``) and optionally a pressure column
(``pressure_mpa``, ``pressure_bar``, ``pressure_kpa``, ``pressure_pa``,
``pressure_psi``).

The package holds one concept per module, as the core does: :mod:`dhp.cycles.cycle`
(:class:`Cycle`, :func:`paper`, :data:`LS_MARGIN`), :mod:`dhp.cycles.read` (files),
:mod:`dhp.cycles.actuators` (:class:`Cylinder`, :class:`Motor`, :func:`from_actuators`)
and :mod:`dhp.cycles.random` (:func:`random`); every name is available here.
"""

from __future__ import annotations

from dhp.cycles.actuators import ActuatorCycle, Cylinder, Motor, from_actuators
from dhp.cycles.cycle import LS_MARGIN, Cycle, paper
from dhp.cycles.random import random
from dhp.cycles.read import read

__all__ = [
    "LS_MARGIN",
    "ActuatorCycle",
    "Cycle",
    "Cylinder",
    "Motor",
    "from_actuators",
    "paper",
    "random",
    "read",
]
