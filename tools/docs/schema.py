"""MkDocs hook: the tables of a summary's figures and a trace's columns, from the core's
one definition of each (dhp-core ``summary::FIGURES`` and ``plant::TRACE_COLUMNS``,
read through ``dhp._dhp``). A page's ``<!-- schema: summary -->`` or
``<!-- schema: trace -->`` marker is replaced by the table, so the docs cannot drift
from what the code returns.
"""

from __future__ import annotations

from typing import Any

from dhp import _dhp

PUMPS = {"both": "both", "digital": "digital pump", "variable": "variable pump"}


def _table(header: str, rows: list[tuple[str, ...]]) -> str:
    cells = header.strip("|").split("|")
    lines = [header, "|" + "|".join("---" for _ in cells) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def tables() -> dict[str, str]:
    """The tables by marker name."""
    summary = _table(
        "| field | unit | meaning |",
        [(f"`{n}`", u, m) for n, u, m, _ in _dhp.summary_schema()],
    )
    trace = _table(
        "| column | unit | pump | meaning |",
        [(f"`{n}`", u, PUMPS[p], m) for n, u, m, p in _dhp.trace_schema()]
        + [("`flow_unit_{i}`", "m³/s", PUMPS["digital"], "unit i's flow into the system")],
    )
    return {"summary": summary, "trace": trace}


def on_page_markdown(markdown: str, **_: Any) -> str:
    for name, table in tables().items():
        markdown = markdown.replace(f"<!-- schema: {name} -->", table)
    return markdown
