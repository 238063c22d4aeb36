"""Writes the fields of :class:`dhp.Summary` from the core's one list of summary figures
(dhp-core ``summary::FIGURES``, read through ``dhp._dhp.summary_schema``), so the
Python type is derived from the core and typed for editors and mypy.

    python tools/schema.py          # rewrite the block in python/dhp/plant/summary.py
    python tools/schema.py --check  # exit 1 if the block is not what the core says

``tests/test_schema.py`` runs the check: a figure added in the core and not written here
fails the tests until this script is run.
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

from dhp import _dhp

TARGET = Path(__file__).resolve().parents[1] / "python" / "dhp" / "plant" / "summary.py"
BEGIN = "    # --- figures: written by tools/schema.py from dhp-core summary::FIGURES ---\n"
END = "    # --- end of the figures ---\n"
TYPES = {"real": "float", "count": "int"}
WIDTH = 92  # the package's lines are at most 100 characters


def block() -> str:
    """The dataclass fields, one per figure, each with its unit and meaning."""
    lines = [BEGIN]
    for name, unit, meaning, kind in _dhp.summary_schema():
        lines.append(f"    {name}: {TYPES[kind]}\n")
        text = f"{meaning} [{unit}]"
        if len(text) + 10 <= WIDTH:
            lines.append(f'    """{text}"""\n')
            continue
        wrapped = textwrap.wrap(text, WIDTH - 4)
        lines.append(f'    """{wrapped[0]}\n')
        lines.extend(f"    {line}\n" for line in wrapped[1:-1])
        # (One line too long for the closing quotes: they go on their own.)
        last = wrapped[-1] if len(wrapped) > 1 else ""
        lines.append(f'    {last}"""\n')
    lines.append(END)
    return "".join(lines)


def rewritten(text: str) -> str:
    """`text` with its block replaced by :func:`block`."""
    start, end = text.index(BEGIN), text.index(END) + len(END)
    return text[:start] + block() + text[end:]


def main(argv: list[str]) -> int:
    text = TARGET.read_text(encoding="utf-8")
    new = rewritten(text)
    if "--check" in argv:
        if new != text:
            print(f"{TARGET}: the summary's fields differ from the core's; run tools/schema.py")
            return 1
        return 0
    TARGET.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
