"""Reading tables from files: what :mod:`dhp.maps`, :mod:`dhp.drives` and
:mod:`dhp.cycles` share.

:func:`load` turns a CSV or Parquet file into a :class:`~dhp._lib.table.Table` whose
columns carry dhp's names, as its :class:`dhp.FileFormat` says the file is written (each
field not given is found: :mod:`dhp._lib.dialect`), and :func:`from_frame` does the same
for a polars DataFrame already in memory. A table knows where each of its rows came
from, so every refusal names the file, the line and the row and column. Which columns
exist, and what they mean, is the caller's :class:`~dhp._lib.table.Schema`.

Files as they come (CSV):

- Text must be UTF-8 (a byte-order mark is fine) unless ``encoding=`` says otherwise;
  UTF-16, NUL bytes and bytes of another encoding are refused, naming the line (and the
  cell). Line ends may be LF, CRLF or CR. ``#`` lines are comments; blank lines at the
  end are ignored.
- The separator is ``,``, or ``;`` or a tab when the header line holds it and no ``,``
  outside quotes (``separator=`` to say so). The decimal mark is ``.``, or ``,`` where a
  ``;``- or tab-separated file writes its numbers with commas and never with points
  (``decimal=`` to say so); a file mixing both is refused. Thousands separators are
  never read.
- Lines above the header (a data sheet's title, dates) are skipped: the header is the
  first line that names one of the schema's columns, or the line after ``skip_rows=``
  lines. When no line names one, the error quotes the line that looks like the header.
- ``columns={"Speed [rpm]": "speed_rpm", ...}`` maps the file's own headers to dhp's
  names (``None`` ignores a column). Without it, headers are read ignoring case and
  surrounding spaces; the error for an unknown header suggests the nearest dhp name.
- A leading index column as pandas writes it (header ``""``, ``Unnamed: 0``, ``index``
  or ``__index_level_0__``, holding 0…n−1 or 1…n) is dropped, and so is a column with
  neither header nor values (a separator at the end of every line).

(``encoding=``, ``separator=`` … are the fields of :class:`dhp.FileFormat`.)
"""

from __future__ import annotations

import dataclasses
import difflib
import io
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import polars as pl

from dhp._lib import dialect
from dhp._lib.fileformat import FileFormat, codec, column_pairs
from dhp._lib.hints import nearest, suggest
from dhp._lib.table import Schema, Table

__all__ = ["Schema", "Table", "from_frame", "load", "nearest", "suggest"]

PARQUET = (".parquet", ".pq")
TEXT = (".csv", ".txt", ".tsv", ".dat", "")
INDEX_NAMES = ("", "unnamed: 0", "index", "__index_level_0__")
_DUPLICATED = re.compile(r"^(.*)_duplicated_\d+$")  # polars' name for a repeated header

Fail = Callable[..., Exception]  # builds the schema's error for a message (and a line)


def load(path: str | Path, schema: Schema, format: FileFormat | None = None) -> Table:
    """Read a CSV or Parquet file into a :class:`Table` (see the module docs), written as
    `format` says (None: every field found from the file).

    Raises FileNotFoundError for a missing file and ``schema.error`` for everything else
    that cannot be read, naming the file (and line, row and column where there is one).
    """
    path = Path(path)
    source = str(path)
    format = FileFormat() if format is None else format

    def fail(message: str) -> Exception:
        return schema.error(f"{source}: {message}")

    if not path.exists():
        raise FileNotFoundError(f"{source}: no such file")
    _check_mapping(format.columns, schema, fail)
    suffix = path.suffix.lower()
    if suffix in PARQUET:
        given = {
            "skip_rows": format.skip_rows,
            "separator": format.separator,
            "decimal": format.decimal,
            "encoding": None if codec(format.encoding) == "utf-8" else format.encoding,
        }
        for option, value in given.items():
            if value is not None:
                raise fail(f"{option}= applies to CSV files; this is a Parquet file")
        if path.stat().st_size == 0:
            raise fail("the file is empty")
        try:
            frame = pl.read_parquet(path)
        # A damaged Parquet file can make the reader panic (PanicException is not an
        # Exception): it is a file that cannot be read like any other.
        except (pl.exceptions.PolarsError, pl.exceptions.PanicException, OSError) as exc:
            raise fail(f"cannot be read as Parquet: {dialect.first_line(exc)}") from exc
        return _named(frame, source, schema, format.columns, header_line=None, lines=None)
    if suffix in (".xlsx", ".xls", ".xlsm", ".ods"):
        raise fail("spreadsheets are not read: save the sheet as CSV (UTF-8) or Parquet")
    if suffix not in TEXT:
        raise fail(f"unknown file type '{suffix}': use .csv or .parquet")
    return _load_text(path, schema, format)


def from_frame(
    frame: pl.DataFrame,
    source: str,
    schema: Schema,
    *,
    columns: Mapping[str, str | None] | None = None,
) -> Table:
    """A polars DataFrame as a :class:`Table` (headers mapped as :func:`load` does)."""
    _check_mapping(columns, schema, lambda m: schema.error(f"{source}: {m}"))
    return _named(frame, source, schema, columns, header_line=None, lines=None)


def _check_mapping(columns: Mapping[str, str | None] | None, schema: Schema, fail: Fail) -> None:
    """Every target of ``columns=`` is a dhp name (or None), and no two share one."""
    if columns is None:
        return
    seen: dict[str, str] = {}
    for header, target in column_pairs(columns, fail):
        if target is None:
            continue
        name = target.strip().lower()
        if name not in schema.valid:
            near = suggest(target, schema.valid)
            raise fail(
                f"columns={{{header!r}: {target!r}}}: '{target}' is not a dhp column name"
                + (f"; did you mean '{near}'?" if near else "")
                + f" (names: {', '.join(sorted(schema.names))})"
            )
        if name in seen:
            raise fail(
                f"columns= maps both {seen[name]!r} and {header!r} to '{name}': one column per name"
            )
        seen[name] = header


def _named(
    frame: pl.DataFrame,
    source: str,
    schema: Schema,
    columns: Mapping[str, str | None] | None,
    *,
    header_line: int | None,
    lines: Sequence[int] | None,
    decimal: str = ".",
) -> Table:
    """Drop index and empty columns, then name the columns as dhp does."""
    where = f"{source}:{header_line}:" if header_line is not None else f"{source}:"

    def fail(message: str) -> Exception:
        return schema.error(f"{where} {message}")

    repeated = _duplicated_header(frame.columns)
    if repeated is not None:
        raise fail(f"column '{repeated}': appears more than once in the header")
    frame = _drop_index(frame)
    mapping = {k.strip(): v for k, v in (columns or {}).items()}
    missing = [k for k in mapping if k not in {c.strip() for c in frame.columns}]
    if missing:
        near = difflib.get_close_matches(missing[0], [c.strip() for c in frame.columns], n=1)
        raise fail(
            f"columns= names {missing[0]!r}, but the file has no such column"
            + (f" (nearest: {near[0]!r})" if near else "")
            + f"; its columns are {', '.join(repr(c) for c in frame.columns)}"
        )
    headers: dict[str, str] = {}
    mapped: set[str] = set()
    keep: list[str] = []
    rename: dict[str, str] = {}
    for position, raw in enumerate(frame.columns, start=1):
        key = raw.strip()
        if key in mapping:
            target = mapping[key]
            if target is None:
                continue
            name = target.strip().lower()
            mapped.add(name)
        else:
            name = key.lower()
        if name == "" or name.startswith("unnamed: "):
            cells = frame.get_column(raw).head(3).to_list()
            seen = ", ".join(repr(str(c)[:20]) for c in cells) + (", …" if frame.height > 3 else "")
            index = " and is not a row index 0, 1, 2, … or 1, 2, 3, …" if position == 1 else ""
            raise fail(
                f"column {position} has no header{index} (it holds {seen}): give it a dhp "
                f"name ({schema.example}, …) or remove it"
            )
        if name in headers:
            first = headers[name]
            if name in mapped:
                why = (
                    f"columns= maps a header to {name}, and the file has both {first!r} and {raw!r}"
                )
            else:
                why = (
                    f"columns {first!r} and {raw!r} both read as {name} (headers are read "
                    "ignoring case and surrounding spaces)"
                )
            raise fail(f"{why}: one column per name")
        headers[name] = raw
        keep.append(raw)
        rename[raw] = name
    frame = _select(frame, [frame.columns.index(c) for c in keep])
    frame.columns = [rename[c] for c in keep]
    return Table(
        frame=frame,
        source=source,
        schema=schema,
        headers=headers,
        mapped=frozenset(mapped),
        header_line=header_line,
        lines=lines,
        decimal=decimal,
    )


def _duplicated_header(columns: Sequence[str]) -> str | None:
    """The first column name a CSV header repeats (polars renamed the repeat), or None."""
    for column in columns:
        match = _DUPLICATED.match(column)
        if match and match.group(1) in columns:
            return match.group(1)
    return None


def _drop_index(frame: pl.DataFrame) -> pl.DataFrame:
    """Without a leading pandas index column and without columns that have neither a
    header nor any value."""
    filled = [
        i
        for i, c in enumerate(frame.columns)
        if not (
            (c.strip() == "" or c.strip().lower().startswith("unnamed: "))
            and frame.get_column(c).null_count() == frame.height
            and frame.height > 0
        )
    ]
    frame = _select(frame, filled)
    if frame.width < 2 or frame.columns[0].strip().lower() not in INDEX_NAMES:
        return frame
    first = frame.get_column(frame.columns[0])
    if first.dtype == pl.String:
        first = first.str.strip_chars().cast(pl.Int64, strict=False)
    elif first.dtype.is_integer():
        first = first.cast(pl.Int64)
    else:
        return frame
    if frame.height == 0 or first.null_count():
        return frame
    values = first.to_numpy()
    counting = np.arange(frame.height)
    if np.array_equal(values, counting) or np.array_equal(values, counting + 1):
        return _select(frame, list(range(1, frame.width)))
    return frame


def _select(frame: pl.DataFrame, positions: list[int]) -> pl.DataFrame:
    """The columns at `positions` (by position: names such as ``*`` or ``^a$`` would
    be patterns to polars' selectors)."""
    if positions == list(range(frame.width)):
        return frame
    return pl.DataFrame([frame.to_series(i) for i in positions])


def _drop_blank_tail(frame: pl.DataFrame) -> pl.DataFrame:
    """Blank lines at the end of a CSV (polars reads them as all-empty rows)."""
    if frame.width == 0 or frame.height == 0:
        return frame
    filled = np.flatnonzero(~frame.select(pl.all_horizontal(pl.all().is_null())).to_series())
    return frame.head(int(filled[-1]) + 1 if filled.size else 0)


def _load_text(path: Path, schema: Schema, format: FileFormat) -> Table:
    source = str(path)

    def fail(message: str, line: int | None = None) -> Exception:
        return schema.error(f"{source}{f':{line}' if line else ''}: {message}")

    data = path.read_bytes()
    if not data:
        raise fail("the file is empty")
    lines, undecodable = dialect.decode(data, format.encoding, fail)
    if not any(line.strip() and not line.startswith("#") for line in lines):
        raise fail("no rows: the file holds only blank or comment lines")

    mapping = {k.strip(): v for k, v in (format.columns or {}).items()}
    header, sep = dialect.find_header(
        lines, schema, mapping, format.skip_rows, format.separator, fail
    )
    if undecodable:
        dialect.refuse_undecodable(lines, header, sep, format.encoding, fail, schema, source)

    body = "\n".join(lines[header:]) + "\n"
    try:
        raw = pl.read_csv(
            io.BytesIO(body.encode("utf-8")),
            separator=sep,
            comment_prefix="#",
            infer_schema=False,
            quote_char='"',
        )
    except (pl.exceptions.PolarsError, pl.exceptions.PanicException, OSError) as exc:
        raise dialect.diagnose(lines, header, sep, exc, fail) from exc
    # File line of each row: the lines after the header that are not comments, when
    # they map one to one onto the rows (no quoted line breaks).
    data_lines: Sequence[int] = (
        [i + 1 for i in range(header + 1, len(lines)) if not lines[i].startswith("#")]
        if "\n#" in body
        else range(header + 2, len(lines) + 1)
    )
    row_lines = data_lines if len(data_lines) == raw.height else None
    frame = _drop_blank_tail(raw)
    table = _named(frame, source, schema, format.columns, header_line=header + 1, lines=row_lines)
    decimal = format.decimal or dialect.detect_decimal(table, sep)
    return dataclasses.replace(table, decimal=decimal)
