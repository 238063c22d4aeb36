"""The study of COB-2021-1613, end to end: ``dhp study`` and :func:`run`.

Four pumps over the same duty cycle at each load pressure, with full plant dynamics:

- **DHP (variable speed)** — the paper's digital pump: units 4, 5.5 and 8 cm³/rev on one
  shaft at 500–1700 rpm, best combination and speed for every demand.
- **VDP** — the conventional baseline as the paper ran it: 28 cm³/rev axial piston pump
  at 1050 rpm, swash plate τ = 0.14 s, displacement reference ε_ref = q/(ω·D)
  (the leakage is not compensated).
- **DHP (fixed speed)** — the same units at one speed (the paper's figure 3a), sized to
  the same maximum flow: the speed at which all units deliver the cycle's peak demand
  plus 5 %.
- **Single unit (variable speed)** — one fixed unit of the DHP's total displacement on a
  variable-speed drive (the paper's figure 1b): for the catalog's gear units by the loss
  model's own size law (:func:`dhp.synth.unit`), for a user's map scaled linearly.

The headline, ``mean_eta_g``, is the paper's metric: the time mean of the global
efficiency at the pump outlets (§3.1); ``mean_eta_system`` is after the valves. Each of
the paper's claims is checked as a row (:mod:`dhp.study.claims`), with the causes of
each difference named, and a sensitivity table (:mod:`dhp.study.sensitivity`) shows how
much the choices the paper leaves open move the four means. The paper's figures are
reported beside dhp's and never used to tune anything.

The frames :func:`run` returns (and the CSV files :func:`write` writes from them) are SI,
each column named with its unit (``energy_in_j``, ``load_pressure_pa``,
``flow_error_rms_m3s``, ``speed_rad_s``); :func:`in_display_units` gives them in kJ, MPa,
L/min and rpm, as ``dhp study`` prints them and the report and figures show them.

By concept: :mod:`~dhp.study.pumps` (the four pumps), :mod:`~dhp.study.compute` (the runs
and the table), :mod:`~dhp.study.claims`, :mod:`~dhp.study.sensitivity`,
:mod:`~dhp.study.report` (files and the HTML report).
"""

from __future__ import annotations

from dhp._lib.display import in_display_units
from dhp.study.claims import PAPER, claims
from dhp.study.compute import StudyResult, main_progress, run
from dhp.study.pumps import DHP, DHP_FIXED, SINGLE, VDP, study_pumps
from dhp.study.report import write

__all__ = [
    "DHP",
    "DHP_FIXED",
    "PAPER",
    "SINGLE",
    "VDP",
    "StudyResult",
    "claims",
    "in_display_units",
    "main_progress",
    "run",
    "study_pumps",
    "write",
]
