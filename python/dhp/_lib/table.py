"""A table read from a file or frame (:class:`Table`), the columns a reader knows
(:class:`Schema`), and the errors a table raises: every refusal names the file, the line
and the row and column (:meth:`Table.fail`); :meth:`Table.numbers` turns a column into
floats or says which cell is not a number.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import polars as pl
from numpy.typing import NDArray

__all__ = ["COMMA_NUMBER", "POINT_NUMBER", "Schema", "Table"]

COMMA_NUMBER = re.compile(r"^[+-]?\d*,\d+(?:[eE][+-]?\d+)?$")
POINT_NUMBER = re.compile(r"^[+-]?\d*\.\d+(?:[eE][+-]?\d+)?$")


@dataclass(frozen=True)
class Schema:
    """The columns a reader knows, and how it reports bad input.

    Args:
        names: dhp column names (lower case) that carry data.
        ignored: text columns that are kept but never read as numbers.
        error: the exception class raised (``dhp.MapError``, ``dhp.InputError``).
        example: a few names for messages (``"speed_rpm, pressure_bar, flow_lpm"``).
    """

    names: frozenset[str]
    error: type[Exception]
    example: str
    ignored: frozenset[str] = field(default_factory=frozenset)

    @property
    def valid(self) -> frozenset[str]:
        return self.names | self.ignored


@dataclass(frozen=True, eq=False)
class Table:
    """A table read from a file or frame: columns named as dhp names them.

    ``frame`` holds the columns under their dhp names (or, for columns the schema does
    not know, the file's header in lower case without surrounding spaces); ``headers``
    gives the file's own header of each, for messages. ``lines[i]`` is the file line of
    row ``i`` (CSV files; ``None`` where rows do not map onto lines one to one).
    """

    frame: pl.DataFrame
    source: str
    schema: Schema
    headers: dict[str, str]
    mapped: frozenset[str] = frozenset()  # dhp names that ``columns=`` assigned
    header_line: int | None = None
    lines: Sequence[int] | None = None
    decimal: str = "."

    @property
    def height(self) -> int:
        return self.frame.height

    def header(self, column: str) -> str:
        """How a message names `column`: the file's header, and the dhp name it maps to."""
        raw = self.headers.get(column, column)
        if column in self.mapped:
            return f"'{raw}' (read as {column})"
        return f"'{raw}'"

    def fail(self, message: str, row: int | None = None, column: str | None = None) -> Exception:
        """The schema's error for `message` at 1-based data `row` and `column`, both
        optional: ``file:line: row r, column 'c': message`` (the line where known)."""
        line = None
        if row is not None and self.lines is not None and 0 < row <= len(self.lines):
            line = self.lines[row - 1]
        elif row is None and column is not None:
            line = self.header_line
        where = self.source + (f":{line}:" if line is not None else "")
        parts = []
        if row is not None:
            parts.append(f"row {row}")
        if column is not None:
            parts.append(f"column {self.header(column)}")
        if parts:
            where += (" " if line is not None else ", ") + ", ".join(parts)
        return self.schema.error(f"{where}: {message}")

    def numbers(self, column: str, *, required: bool) -> NDArray[np.float64]:
        """`column` as floats, NaN where a cell is empty.

        Refuses text that is not a number, non-numeric column types, non-finite values
        and (when `required`) empty cells, naming row and column.
        """
        series = self.frame.get_column(column)
        if series.dtype == pl.String:
            text = series.str.strip_chars()
            if self.decimal == ",":
                point = text.str.contains(".", literal=True).fill_null(False)
                if point.any():
                    i = int(point.arg_true()[0])
                    raise self.fail(
                        f"'{series[i]}' holds a '.', but the decimal mark of this file is ',': "
                        "write numbers without thousands separators",
                        row=i + 1,
                        column=column,
                    )
                text = text.str.replace(",", ".", literal=True)
            cast = text.cast(pl.Float64, strict=False)
            bad = cast.is_null() & text.is_not_null() & (text != "")
            if bad.any():
                i = int(bad.arg_true()[0])
                raise self.fail(
                    f"'{series[i]}' is not a number{_number_hint(str(series[i]), self.decimal)}",
                    row=i + 1,
                    column=column,
                )
            series = cast
        elif series.dtype != pl.Null and not series.dtype.is_numeric():
            raise self.fail(f"expected numbers, got {series.dtype}", column=column)
        values = series.cast(pl.Float64).to_numpy().astype(np.float64, copy=True)
        missing = np.isnan(values) & series.is_null().to_numpy()
        if required and missing.any():
            i = int(np.flatnonzero(missing)[0])
            blank = bool(self.frame.row(i) == (None,) * self.frame.width)
            raise self.fail(
                "value is missing"
                + ("; the row is empty (a blank line inside the table?)" if blank else ""),
                row=i + 1,
                column=column,
            )
        nonfinite = ~np.isfinite(values) & ~missing
        if nonfinite.any():
            i = int(np.flatnonzero(nonfinite)[0])
            raise self.fail(f"value must be finite, got {values[i]}", row=i + 1, column=column)
        return values


def _number_hint(cell: str, decimal: str) -> str:
    text = cell.strip()
    if decimal == "." and COMMA_NUMBER.match(text):
        return " (a decimal comma? pass decimal=',')"
    if text.endswith("%"):
        return " (write percentages without '%', in a column named ..._pct)"
    return ""
