"""A CSV file's dialect, found from the file: its encoding (UTF-8 unless told; UTF-16,
NUL bytes and bytes of another encoding refused, naming line and cell), its separator
(``,``, or ``;`` / a tab when the header line holds it and no ``,``), its header line
(the first line naming a column of the reader's schema, or the line after ``skip_rows``
lines) and its decimal mark (``,`` where a ``;``/tab file writes its numbers with commas
and never with points). What :class:`dhp.FileFormat` gives is taken as given; each
refusal says what was seen and what to pass.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Callable, Mapping, Sequence

import polars as pl

from dhp._lib.fileformat import codec
from dhp._lib.hints import mapping_hint
from dhp._lib.table import COMMA_NUMBER, POINT_NUMBER, Schema, Table

__all__ = [
    "SCAN_LINES",
    "decode",
    "detect_decimal",
    "diagnose",
    "find_header",
    "first_line",
    "guess_separator",
    "printable",
    "refuse_undecodable",
    "split",
]

SCAN_LINES = 1000  # lines searched for the header

Fail = Callable[..., Exception]  # builds the schema's error for a message (and a line)


# --- encoding ----------------------------------------------------------------------------


def decode(data: bytes, encoding: str, fail: Fail) -> tuple[list[str], bool]:
    """The file's lines (byte-order mark removed, LF, CRLF and CR line ends alike), and
    whether some bytes were not `encoding` text (kept as lone surrogates, refused by
    :func:`refuse_undecodable` once the header is known)."""
    name = codec(encoding) or encoding
    if name in ("utf-8", "utf-8-sig"):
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
        text = data.decode(name)
        undecodable = False
    except UnicodeDecodeError:
        # Undecodable bytes become lone surrogates, reported once the header is known.
        text = data.decode(name, errors="surrogateescape")
        undecodable = True
    text = text.removeprefix("\ufeff").replace("\r\n", "\n").replace("\r", "\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final line end
    return lines, undecodable


def printable(text: str) -> str:
    """Text with undecodable bytes shown as ``\\xNN``."""
    return re.sub(r"[\udc80-\udcff]", lambda m: f"\\x{ord(m.group()) - 0xDC00:02x}", text)


def refuse_undecodable(
    lines: list[str],
    header: int,
    sep: str,
    encoding: str,
    fail: Fail,
    schema: Schema,
    source: str,
) -> None:
    """Refuse the first byte the encoding could not decode, naming line, row, column."""
    bad = re.compile(r"[\udc80-\udcff]")
    utf8 = codec(encoding) in ("utf-8", "utf-8-sig")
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
        fields = split(line, sep)
        column = next((f for f in fields if bad.search(f)), None)
        where = f"{source}:{i + 1}: "
        if i == header:
            where += f"column '{printable((column or '').strip())}'"
        else:
            headers = split(lines[header], sep)
            k = next((n for n, f in enumerate(fields) if bad.search(f)), 0)
            name = headers[k].strip() if k < len(headers) else f"{k + 1}"
            rows = [j for j in range(header + 1, i + 1) if not lines[j].startswith("#")]
            where += f"row {len(rows)}, column '{name}'"
        raise schema.error(f"{where}: {why}")


# --- separator and header ----------------------------------------------------------------


def split(line: str, sep: str) -> list[str]:
    """The fields of one line (quotes honoured)."""
    try:
        return next(csv.reader([line], delimiter=sep, quotechar='"'), [])
    except csv.Error:
        return line.split(sep)


def guess_separator(line: str) -> str:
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


def find_header(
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
        sep = separator or guess_separator(line)
        names = _names(split(line, sep), mapping)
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
                f"{_shown(guess_separator(lines[other]))}, but separator="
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
            f"({printable(lines[commented][:60])!r}): remove its '#'",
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
    names = _names(split(line, guess_separator(line)), mapping)
    return any(n in schema.names for n in names)


def _shown(separator: str) -> str:
    return "tabs" if separator == "\t" else repr(separator)


def _quote_fields(line: str, separator: str | None) -> str:
    fields = split(line, separator or guess_separator(line))
    shown = ", ".join(repr(printable(f.strip())) for f in fields[:12])
    return shown + (f" and {len(fields) - 12} more" if len(fields) > 12 else "")


def _rename_hint(line: str, separator: str | None, schema: Schema) -> str:
    fields = [f.strip() for f in split(line, separator or guess_separator(line))]
    hint = mapping_hint(fields, schema.names)
    if hint:
        return f". Rename the columns as dhp names them, or map them: {hint}"
    return f". Name the columns as dhp does ({schema.example}), or map them with columns="


def _likely_header(lines: list[str], candidates: list[int], separator: str | None) -> int | None:
    """The first line of text fields followed by a line with as many fields, or None."""

    def fields(i: int) -> list[str]:
        return split(lines[i], separator or guess_separator(lines[i]))

    for k, i in enumerate(candidates[:-1]):
        mine = [f.strip() for f in fields(i)]
        if len(mine) < 2 or any(not f or _is_number(f) for f in mine):
            continue
        nxt = candidates[k + 1]
        sep = separator or guess_separator(lines[i])
        if len(split(lines[nxt], sep)) == len(mine):
            return i
    return None


def _is_number(text: str) -> bool:
    try:
        float(text.replace(",", "."))
    except ValueError:
        return False
    return True


# --- what polars could not parse, the decimal mark ---------------------------------------


def diagnose(lines: list[str], header: int, sep: str, exc: BaseException, fail: Fail) -> Exception:
    """A polars parse error restated: which line has more fields than the header."""
    width = len(split(lines[header], sep))
    row = 0
    for i in range(header + 1, len(lines)):
        if lines[i].startswith("#"):
            continue
        row += 1
        n = len(split(lines[i], sep))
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
    return fail(f"cannot be read as CSV: {first_line(exc)}")


def detect_decimal(table: Table, sep: str) -> str:
    """',' where a ';'/tab file writes numbers with commas and never with points."""
    frame = table.frame.select([c for c in table.frame.columns if c in table.schema.names]).select(
        pl.col(pl.String)
    )
    if sep == "," or frame.width == 0 or frame.height == 0:
        return "."
    first_comma = _first_match(frame, COMMA_NUMBER)
    if first_comma is None:
        return "."
    first_point = _first_match(frame, POINT_NUMBER)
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


def first_line(exc: BaseException) -> str:
    """The first line of an exception's message (its type's name when it has none)."""
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__
