"""What a message suggests for a header or name a reader does not know: the dhp name a
data sheet's header most likely means (``"Speed [rpm]"`` → ``speed_rpm``), the nearest
name by spelling, and the ``columns={...}`` mapping that would read a file. Only ever
offered in a message, never applied.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Sequence

__all__ = ["mapping_hint", "nearest", "suggest"]

_UNIT_WORDS = (  # how data sheets write units, and how dhp names them (suggestions only)
    ("[%]", "_pct"),
    ("%", "_pct"),
    ("1/min", "rpm"),
    ("u/min", "rpm"),
    ("min-1", "rpm"),
    ("min⁻¹", "rpm"),
    ("l/min", "lpm"),
    ("cm³/rev", "cc_rev"),
    ("cm3/rev", "cc_rev"),
    ("cc/rev", "cc_rev"),
    ("cm^3/rev", "cc_rev"),
    ("m³/s", "m3s"),
    ("m3/s", "m3s"),
    ("m³/rad", "m3_rad"),
    ("rad/s", "rad_s"),
    ("n·m", "nm"),
    ("n.m", "nm"),
    ("η", "eta"),
)


def suggest(header: str, valid: Iterable[str], *, close: bool = True) -> str | None:
    """The dhp name a header most likely means (``"Speed [rpm]"`` → ``speed_rpm``), or
    None: the header with its unit written as dhp writes it, or (`close`) the nearest
    name by spelling. Only ever offered in a message, never applied."""
    valid = sorted(valid)
    key = header.strip().lower()
    for word, name in _UNIT_WORDS:
        key = key.replace(word, f"_{name}")
    key = re.sub(r"[^0-9a-z]+", "_", key).strip("_")
    if key in valid:
        return key
    return nearest(key, valid) if close else None


def nearest(name: str, valid: Iterable[str]) -> str | None:
    """The closest of `valid` to `name` by spelling, or None if none is close."""
    found = difflib.get_close_matches(name.strip().lower(), sorted(valid), n=1, cutoff=0.6)
    return found[0] if found else None


def mapping_hint(headers: Sequence[str], valid: Iterable[str]) -> str:
    """``columns={'Speed [rpm]': 'speed_rpm', ...}`` for the headers with a suggestion."""
    pairs = [(h, suggest(h, valid)) for h in headers]
    shown = [f"{h!r}: {s!r}" for h, s in pairs if s is not None]
    return "columns={" + ", ".join(shown) + "}" if shown else ""
