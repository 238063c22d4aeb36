"""What the ingestion reports of pump maps (:class:`dhp.maps.MapReport`) and drive maps
(:class:`dhp.drives.DriveReport`) share: how :meth:`describe` lays a report out for a
human. A leaf module (it imports nothing from dhp), so the reports stay leaves too.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

__all__ = ["RPM_PER_RAD_S", "describe"]

RPM_PER_RAD_S = 60 / (2 * math.pi)  # dhp.units' factor, without importing dhp


def describe(head: str, rows: Iterable[tuple[str, str]], notes: Iterable[str]) -> str:
    """`head` on the first line, then one line per (label, text) row and per note,
    indented, the labels in one column (``"  data  speed 500–1700 rpm, ..."``)."""
    lines = [head, *(f"  {label:<5} {text}" for label, text in rows)]
    lines += [f"  note  {n}" for n in notes]
    return "\n".join(lines)
