"""Reading tables from files: what :mod:`dhp.maps` and :mod:`dhp.cycles` share.

:func:`load` turns a CSV or Parquet file into a :class:`Table` whose columns carry dhp's
names, and :func:`from_frame` does the same for a polars DataFrame already in memory.
A table knows where each of its rows came from, so every refusal names the file, the
line and the row and column (:meth:`Table.fail`), and :meth:`Table.numbers` turns a
column into floats or says which cell is not a number. Which columns exist, and what
they mean, is the caller's :class:`Schema`.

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
"""

from __future__ import annotations

import codecs
import csv
import dataclasses
import difflib
import io
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import polars as pl
from numpy.typing import NDArray

__all__ = ["Schema", "Table", "from_frame", "load", "nearest", "suggest"]

PARQUET = (".parquet", ".pq")
TEXT = (".csv", ".txt", ".tsv", ".dat", "")
SCAN_LINES = 1000  # lines searched for the header
INDEX_NAMES = ("", "unnamed: 0", "index", "__index_level_0__")
_DUPLICATED = re.compile(r"^(.*)_duplicated_\d+$")  # polars' name for a repeated header
_COMMA_NUMBER = re.compile(r"^[+-]?\d*,\d+(?:[eE][+-]?\d+)?$")
_POINT_NUMBER = re.compile(r"^[+-]?\d*\.\d+(?:[eE][+-]?\d+)?$")

Fail = Callable[..., Exception]  # builds the schema's error for a message (and a line)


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
    if decimal == "." and _COMMA_NUMBER.match(text):
        return " (a decimal comma? pass decimal=',')"
    if text.endswith("%"):
        return " (write percentages without '%', in a column named ..._pct)"
    return ""


# --- names ---------------------------------------------------------------------------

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


def _mapping_hint(headers: Sequence[str], valid: Iterable[str]) -> str:
    """``columns={'Speed [rpm]': 'speed_rpm', ...}`` for the headers with a suggestion."""
    pairs = [(h, suggest(h, valid)) for h in headers]
    shown = [f"{h!r}: {s!r}" for h, s in pairs if s is not None]
    return "columns={" + ", ".join(shown) + "}" if shown else ""


# --- loading ---------------------------------------------------------------------------


def load(
    path: str | Path,
    schema: Schema,
    *,
    columns: Mapping[str, str | None] | None = None,
    skip_rows: int | None = None,
    separator: str | None = None,
    decimal: str | None = None,
    encoding: str = "utf-8",
) -> Table:
    """Read a CSV or Parquet file into a :class:`Table` (see the module docs).

    Raises FileNotFoundError for a missing file and ``schema.error`` for everything else
    that cannot be read, naming the file (and line, row and column where there is one).
    """
    path = Path(path)
    source = str(path)

    def fail(message: str) -> Exception:
        return schema.error(f"{source}: {message}")

    if not path.exists():
        raise FileNotFoundError(f"{source}: no such file")
    _check_mapping(columns, schema, fail)
    suffix = path.suffix.lower()
    if suffix in PARQUET:
        given = {
            "skip_rows": skip_rows,
            "separator": separator,
            "decimal": decimal,
            "encoding": None if _codec(encoding) == "utf-8" else encoding,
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
            raise fail(f"cannot be read as Parquet: {_first_line(exc)}") from exc
        return _named(frame, source, schema, columns, header_line=None, lines=None)
    if suffix in (".xlsx", ".xls", ".xlsm", ".ods"):
        raise fail("spreadsheets are not read: save the sheet as CSV (UTF-8) or Parquet")
    if suffix not in TEXT:
        raise fail(f"unknown file type '{suffix}': use .csv or .parquet")
    return _load_text(path, schema, columns, skip_rows, separator, decimal, encoding)


def _codec(encoding: str) -> str | None:
    """The codec's canonical name (``utf-8`` for ``UTF8``), or None if unknown."""
    try:
        return codecs.lookup(encoding).name
    except (LookupError, TypeError):
        return None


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


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _check_mapping(columns: Mapping[str, str | None] | None, schema: Schema, fail: Fail) -> None:
    """Every target of ``columns=`` is a dhp name (or None), and no two share one."""
    if columns is None:
        return
    if not isinstance(columns, Mapping):
        raise fail(
            f"columns= must map the file's headers to dhp names, got {type(columns).__name__}"
        )
    seen: dict[str, str] = {}
    for header, target in columns.items():
        if target is None:
            continue
        if not isinstance(header, str) or not isinstance(target, str):
            raise fail(f"columns={{{header!r}: {target!r}}}: headers and names are text")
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


# --- text files --------------------------------------------------------------------------


def _load_text(
    path: Path,
    schema: Schema,
    columns: Mapping[str, str | None] | None,
    skip_rows: int | None,
    separator: str | None,
    decimal: str | None,
    encoding: str,
) -> Table:
    source = str(path)

    def fail(message: str, line: int | None = None) -> Exception:
        return schema.error(f"{source}{f':{line}' if line else ''}: {message}")

    if skip_rows is not None and (
        isinstance(skip_rows, bool) or not isinstance(skip_rows, int) or skip_rows < 0
    ):
        raise fail(f"skip_rows= must be a whole number of lines >= 0, got {skip_rows!r}")
    if separator is not None and (
        not isinstance(separator, str) or len(separator) != 1 or separator in '"\r\n'
    ):
        raise fail(f"separator= must be one character such as ',' ';' or '\\t', got {separator!r}")
    if decimal is not None and decimal not in (".", ","):
        raise fail(f"decimal= must be '.' or ',', got {decimal!r}")
    if decimal is not None and decimal == separator:
        raise fail(f"decimal= and separator= are both {decimal!r}")
    codec = _codec(encoding)
    if codec is None:
        raise fail(f"encoding= {encoding!r} is not a known text encoding")

    data = path.read_bytes()
    if not data:
        raise fail("the file is empty")
    utf8 = codec in ("utf-8", "utf-8-sig")
    if utf8:
        if data.startswith((b"\xff\xfe", b"\xfe\xff")):
            raise fail(
                "cannot be read as CSV (UTF-8): it is UTF-16 text; save it as UTF-8, "
                "or pass encoding='utf-16'"
            )
        if b"\x00" in data[:4096]:
            raise fail(
                "cannot be read as CSV (UTF-8): it holds NUL bytes (UTF-16 or binary "
                "data?); save it as UTF-8 text"
            )
    try:
        text = data.decode(codec)
        undecodable = False
    except UnicodeDecodeError:
        # Undecodable bytes become lone surrogates, reported once the header is known.
        text = data.decode(codec, errors="surrogateescape")
        undecodable = True
    text = text.removeprefix("\ufeff").replace("\r\n", "\n").replace("\r", "\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final line end
    if not any(line.strip() and not line.startswith("#") for line in lines):
        raise fail("no rows: the file holds only blank or comment lines")

    mapping = {k.strip(): v for k, v in (columns or {}).items()}
    header, sep = _find_header(lines, schema, mapping, skip_rows, separator, fail)
    if undecodable:
        _refuse_undecodable(lines, header, sep, encoding, utf8, fail, schema, source)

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
        raise _diagnose(lines, header, sep, exc, fail) from exc
    # File line of each row: the lines after the header that are not comments, when
    # they map one to one onto the rows (no quoted line breaks).
    data_lines: Sequence[int] = (
        [i + 1 for i in range(header + 1, len(lines)) if not lines[i].startswith("#")]
        if "\n#" in body
        else range(header + 2, len(lines) + 1)
    )
    row_lines = data_lines if len(data_lines) == raw.height else None
    frame = _drop_blank_tail(raw)
    table = _named(frame, source, schema, columns, header_line=header + 1, lines=row_lines)
    return dataclasses.replace(table, decimal=decimal or _detect_decimal(table, sep))


def _split(line: str, sep: str) -> list[str]:
    """The fields of one line (quotes honoured)."""
    try:
        return next(csv.reader([line], delimiter=sep, quotechar='"'), [])
    except csv.Error:
        return line.split(sep)


def _guess_separator(line: str) -> str:
    """``;`` or a tab when the line holds it and no ``,`` outside quotes; else ``,``."""
    outside = re.sub(r'"[^"]*"', "", line)
    if "," not in outside:
        if ";" in outside:
            return ";"
        if "\t" in outside:
            return "\t"
    return ","


def _names(fields: Sequence[str], mapping: Mapping[str, str | None]) -> list[str | None]:
    out: list[str | None] = []
    for f in fields:
        key = f.strip()
        if key in mapping:
            target = mapping[key]
            out.append(None if target is None else target.strip().lower())
        else:
            out.append(key.lower())
    return out


def _find_header(
    lines: list[str],
    schema: Schema,
    mapping: Mapping[str, str | None],
    skip_rows: int | None,
    separator: str | None,
    fail: Fail,
) -> tuple[int, str]:
    """(index of the header line, separator)."""

    def content(i: int) -> bool:
        return bool(lines[i].strip()) and not lines[i].startswith("#")

    def names_columns_text(line: str) -> str | None:
        sep = separator or _guess_separator(line)
        names = _names(_split(line, sep), mapping)
        return sep if any(n in schema.names for n in names) else None

    def names_columns(i: int) -> str | None:
        return names_columns_text(lines[i])

    start = 0 if skip_rows is None else skip_rows
    if start >= len(lines):
        raise fail(f"skip_rows={skip_rows} skips the whole file ({len(lines)} lines)")
    candidates = [i for i in range(start, min(len(lines), start + SCAN_LINES)) if content(i)]
    if not candidates:
        raise fail(f"no rows: nothing but blank or comment lines after skip_rows={skip_rows}")
    if skip_rows is not None:
        first = candidates[0]
        sep = names_columns(first)
        if sep is not None:
            return first, sep
        later = next((i for i in candidates[1:] if names_columns(i)), None)
        raise fail(
            f"line {first + 1} (the header after skip_rows={skip_rows}) names none of "
            f"dhp's columns: {_quote_fields(lines[first], separator)}"
            + (
                f"; line {later + 1} does: pass skip_rows={later}"
                if later is not None
                else _rename_hint(lines[first], separator, schema)
            ),
            first + 1,
        )
    for i in candidates:
        sep = names_columns(i)
        if sep is not None:
            return i, sep
    scanned = min(len(lines), SCAN_LINES)
    if separator is not None:
        other = next((i for i in candidates if _would_name(lines[i], schema, mapping)), None)
        if other is not None:
            raise fail(
                f"line {other + 1} names dhp columns when split at "
                f"{_shown(_guess_separator(lines[other]))}, but separator="
                f"{separator!r} was given: leave separator= out or pass the file's separator",
                other + 1,
            )
    if mapping:
        keys = ", ".join(repr(k) for k in mapping)
        what = f"none of the headers in columns= ({keys}) appears in the first {scanned} lines"
    else:
        what = f"no line in the first {scanned} names a dhp column ({schema.example}, …)"
    commented = next(
        (
            i
            for i in range(scanned)
            if lines[i].startswith("#") and names_columns_text(lines[i].lstrip("#"))
        ),
        None,
    )
    if commented is not None:
        raise fail(
            f"{what}; line {commented + 1} would be the header but is a comment "
            f"({_printable(lines[commented][:60])!r}): remove its '#'",
            commented + 1,
        )
    looks = _likely_header(lines, candidates, separator)
    if looks is None:
        first = candidates[0]
        raise fail(
            f"{what}, and none looks like a header; line {first + 1} holds "
            f"{_quote_fields(lines[first], separator)}: add a header line naming the "
            f"columns ({schema.example}, …)",
            first + 1,
        )
    raise fail(
        f"{what}; line {looks + 1} looks like the header: "
        f"{_quote_fields(lines[looks], separator)}" + _rename_hint(lines[looks], separator, schema),
        looks + 1,
    )


def _would_name(line: str, schema: Schema, mapping: Mapping[str, str | None]) -> bool:
    """Whether `line`, split at its own separator, names one of the schema's columns."""
    names = _names(_split(line, _guess_separator(line)), mapping)
    return any(n in schema.names for n in names)


def _shown(separator: str) -> str:
    return "tabs" if separator == "\t" else repr(separator)


def _quote_fields(line: str, separator: str | None) -> str:
    fields = _split(line, separator or _guess_separator(line))
    shown = ", ".join(repr(_printable(f.strip())) for f in fields[:12])
    return shown + (f" and {len(fields) - 12} more" if len(fields) > 12 else "")


def _rename_hint(line: str, separator: str | None, schema: Schema) -> str:
    fields = [f.strip() for f in _split(line, separator or _guess_separator(line))]
    hint = _mapping_hint(fields, schema.names)
    if hint:
        return f". Rename the columns as dhp names them, or map them: {hint}"
    return f". Name the columns as dhp does ({schema.example}), or map them with columns="


def _likely_header(lines: list[str], candidates: list[int], separator: str | None) -> int | None:
    """The first line of text fields followed by a line with as many fields, or None."""

    def fields(i: int) -> list[str]:
        return _split(lines[i], separator or _guess_separator(lines[i]))

    for k, i in enumerate(candidates[:-1]):
        mine = [f.strip() for f in fields(i)]
        if len(mine) < 2 or any(not f or _is_number(f) for f in mine):
            continue
        nxt = candidates[k + 1]
        sep = separator or _guess_separator(lines[i])
        if len(_split(lines[nxt], sep)) == len(mine):
            return i
    return None


def _is_number(text: str) -> bool:
    try:
        float(text.replace(",", "."))
    except ValueError:
        return False
    return True


def _printable(text: str) -> str:
    """Text with undecodable bytes shown as ``\\xNN``."""
    return re.sub(r"[\udc80-\udcff]", lambda m: f"\\x{ord(m.group()) - 0xDC00:02x}", text)


def _refuse_undecodable(
    lines: list[str],
    header: int,
    sep: str,
    encoding: str,
    utf8: bool,
    fail: Fail,
    schema: Schema,
    source: str,
) -> None:
    """Refuse the first byte the encoding could not decode, naming line, row, column."""
    bad = re.compile(r"[\udc80-\udcff]")
    for i, line in enumerate(lines):
        found = bad.search(line)
        if found is None:
            continue
        byte = ord(found.group()) - 0xDC00
        if utf8:
            why = (
                f"not UTF-8 text (byte 0x{byte:02x}: Latin-1 or Windows-1252?): save the file "
                "as UTF-8, or pass encoding='cp1252'"
            )
        else:
            why = f"byte 0x{byte:02x} is not {encoding} text: pass the file's encoding="
        if i < header:
            raise fail(why, i + 1)
        fields = _split(line, sep)
        column = next((f for f in fields if bad.search(f)), None)
        where = f"{source}:{i + 1}: "
        if i == header:
            where += f"column '{_printable((column or '').strip())}'"
        else:
            headers = _split(lines[header], sep)
            k = next((n for n, f in enumerate(fields) if bad.search(f)), 0)
            name = headers[k].strip() if k < len(headers) else f"{k + 1}"
            rows = [j for j in range(header + 1, i + 1) if not lines[j].startswith("#")]
            where += f"row {len(rows)}, column '{name}'"
        raise schema.error(f"{where}: {why}")


def _diagnose(lines: list[str], header: int, sep: str, exc: BaseException, fail: Fail) -> Exception:
    """A polars parse error restated: which line has more fields than the header."""
    width = len(_split(lines[header], sep))
    row = 0
    for i in range(header + 1, len(lines)):
        if lines[i].startswith("#"):
            continue
        row += 1
        n = len(_split(lines[i], sep))
        if n > width:
            shown = "tab" if sep == "\t" else f"'{sep}'"
            hint = (
                "; numbers with decimal commas in a ','-separated file? Save it with ';' "
                "as the separator"
                if sep == "," and re.search(r"\d,\d", lines[i])
                else "; is the header on the right line (skip_rows=) and the separator "
                "right (separator=)?"
            )
            return fail(
                f"row {row} has {n} fields but the header (line {header + 1}) has {width}, "
                f"separated by {shown}{hint}",
                i + 1,
            )
    row = 0
    for i in range(header, len(lines)):
        if lines[i].count('"') % 2:
            where = "the header" if i == header else f"row {row}"
            return fail(
                f'{where} opens a quote (") it does not close, so the rest of the file '
                "would be one cell: close or remove the quote",
                i + 1,
            )
        row += 0 if lines[i].startswith("#") else 1
    return fail(f"cannot be read as CSV: {_first_line(exc)}")


def _detect_decimal(table: Table, sep: str) -> str:
    """',' where a ';'/tab file writes numbers with commas and never with points."""
    frame = table.frame.select([c for c in table.frame.columns if c in table.schema.names]).select(
        pl.col(pl.String)
    )
    if sep == "," or frame.width == 0 or frame.height == 0:
        return "."
    first_comma = _first_match(frame, _COMMA_NUMBER)
    if first_comma is None:
        return "."
    first_point = _first_match(frame, _POINT_NUMBER)
    if first_point is not None:
        (rc, cc), (rp, cp) = first_comma, first_point
        point = str(frame[rp, cp]).strip()
        thousands = re.fullmatch(r"[+-]?\d{1,3}(?:\.\d{3})+", point) is not None
        raise table.fail(
            f"the file writes numbers both with decimal commas (row {rc + 1}, column "
            f"{table.header(cc)}: '{frame[rc, cc]}') and decimal points (row {rp + 1}, "
            f"column {table.header(cp)}: '{frame[rp, cp]}')"
            + (" or thousands separators (not read: remove them)" if thousands else "")
            + ": pass decimal=',' or decimal='.'"
        )
    return ","


def _first_match(frame: pl.DataFrame, pattern: re.Pattern[str]) -> tuple[int, str] | None:
    """(row, column) of the first cell matching `pattern`, scanning column by column."""
    best: tuple[int, str] | None = None
    for column in frame.columns:
        hits = frame.get_column(column).str.strip_chars().str.contains(pattern.pattern)
        hits = hits.fill_null(False)
        if hits.any():
            row = int(hits.arg_true()[0])
            if best is None or row < best[0]:
                best = (row, column)
    return best
