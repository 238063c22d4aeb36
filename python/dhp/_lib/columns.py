"""What the column schemas of pump maps (:mod:`dhp.maps.columns`) and drive maps
(:mod:`dhp.drives.columns`) share: the text columns both keep unread, which quantity each
column of a table gives, and the parts of the message for columns a schema does not know.
Each schema's names, units and hints stay with it.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence

from dhp._lib.table import Table

__all__ = ["IGNORED", "also_unknown", "by_quantity", "known", "unknown"]

#: Text columns a data table may carry beside its numbers; kept, never read as numbers.
IGNORED = frozenset({"comment", "note", "source", "curve"})


def unknown(table: Table, units: Collection[str]) -> list[str]:
    """The columns of `table` that are neither in `units` nor text (:data:`IGNORED`)."""
    return [c for c in table.frame.columns if c not in units and c not in IGNORED]


def also_unknown(table: Table, others: Sequence[str]) -> str:
    """``"; also unknown: 'a', 'b'"`` for the unknown columns after the first, or ``""``."""
    return "; also unknown: " + ", ".join(table.header(c) for c in others) if others else ""


def known(units: Collection[str]) -> str:
    """``"; known columns are ... (and ... for text)"``: every name a schema reads."""
    return (
        "; known columns are "
        + ", ".join(sorted(units))
        + " (and "
        + ", ".join(sorted(IGNORED))
        + " for text)"
    )


def by_quantity(
    table: Table,
    units: Mapping[str, tuple[str, float]],
    ignored: Collection[str],
    required: Mapping[str, str],
) -> dict[str, str]:
    """Quantity -> column of `table` (whose columns are all in `units` or `ignored`),
    refusing a quantity given twice and a `required` one missing (its hint: the
    column names that give it). Shared by pump maps and drive maps."""
    found: dict[str, str] = {}
    for column in table.frame.columns:
        if column in ignored:
            continue
        quantity = units[column][0]
        if quantity in found:
            raise table.fail(
                f"{quantity} is given twice, also as {table.header(found[quantity])}",
                column=column,
            )
        found[quantity] = column
    for quantity, hint in required.items():
        if quantity not in found:
            raise table.fail(
                f"no {quantity} column: add one of {hint}; the columns are "
                + ", ".join(table.header(c) for c in table.frame.columns)
            )
    return found
