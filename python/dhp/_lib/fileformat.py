"""How a data file is written: :class:`FileFormat`, the one object every reader of pump
maps, drive maps and cycles takes (``format=``), checked once, when it is made.

Each field left at its default is found from the file (see :mod:`dhp._lib.tables`):

>>> import dhp
>>> sheet = dhp.FileFormat(separator=";", decimal=",", skip_rows=2)
>>> sheet.replace(encoding="cp1252").encoding
'cp1252'
>>> dhp.FileFormat(decimal=";")
Traceback (most recent call last):
    ...
dhp.InputError: decimal= must be '.' or ',', got ';'

The flat keywords it replaces (``separator=``, ``decimal=``, ``skip_rows=``,
``encoding=``, ``columns=``) still work for one release: :func:`file_format` turns them
into a FileFormat with a :class:`DeprecationWarning` naming the replacement.
"""

from __future__ import annotations

import codecs
import dataclasses
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from dhp._dhp import InputError
from dhp._lib.settings import warn_deprecated

__all__ = ["KEYWORDS", "ColumnMap", "FileFormat", "codec", "column_pairs", "file_format"]

#: The reader keywords :class:`FileFormat` replaces, each the field of its name.
KEYWORDS = ("columns", "skip_rows", "separator", "decimal", "encoding")

Fail = Callable[[str], Exception]  # builds the error for a message


def codec(encoding: object) -> str | None:
    """The codec's canonical name (``utf-8`` for ``UTF8``), or None if unknown."""
    try:
        return codecs.lookup(encoding).name  # type: ignore[arg-type]
    except (LookupError, TypeError):
        return None


def column_pairs(columns: object, fail: Fail) -> Iterator[tuple[str, str | None]]:
    """The (header, dhp name or None) pairs of a ``columns=`` mapping, each checked as it
    is reached: a mapping of text to text or None."""
    if not isinstance(columns, Mapping):
        raise fail(
            f"columns= must map the file's headers to dhp names, got {type(columns).__name__}"
        )
    for header, target in columns.items():
        if not isinstance(header, str) or not (target is None or isinstance(target, str)):
            raise fail(f"columns={{{header!r}: {target!r}}}: headers and names are text")
        yield header, target


class ColumnMap(Mapping[str, "str | None"]):
    """An immutable ``columns=`` mapping (the file's headers to dhp names, in the order
    given): compares equal to the same dict, hashes, pickles."""

    __slots__ = ("_pairs",)

    _pairs: dict[str, str | None]

    def __init__(self, pairs: Iterable[tuple[str, str | None]]) -> None:
        object.__setattr__(self, "_pairs", dict(pairs))

    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError(f"ColumnMap is immutable: cannot set '{key}'")

    def __getitem__(self, header: str) -> str | None:
        return self._pairs[header]

    def __iter__(self) -> Iterator[str]:
        return iter(self._pairs)

    def __len__(self) -> int:
        return len(self._pairs)

    def __hash__(self) -> int:
        return hash(frozenset(self._pairs.items()))

    def __repr__(self) -> str:
        return repr(self._pairs)

    def __reduce__(self) -> tuple[type[ColumnMap], tuple[tuple[tuple[str, str | None], ...]]]:
        return ColumnMap, (tuple(self._pairs.items()),)


@dataclass(frozen=True, kw_only=True)
class FileFormat:
    """How a CSV data file is written; each field left at its default is found from the
    file. Every reader of data files (:func:`dhp.maps.read`, :func:`dhp.drives.read`,
    :func:`dhp.cycles.read`) takes one as ``format=``; ``dhp maps --separator ...`` and
    ``dhp study --cycle-separator ...`` build one from their options.

    Args:
        separator: the field separator, one character (``","``, ``";"``, ``"\\t"``).
            Default: ``,``, or ``;`` / a tab when the header line holds it and no ``,``.
        decimal: the decimal mark, ``"."`` or ``","``. Default: ``,`` where a ``;``- or
            tab-separated file writes its numbers with commas and never with points.
        skip_rows: lines above the header (a data sheet's title, dates). Default: the
            header is the first line that names one of the reader's columns.
        encoding: the text encoding (``"cp1252"`` for an old Excel export).
        columns: the file's own headers mapped to dhp's names, e.g.
            ``{"Speed [rpm]": "speed_rpm", "Remarks": None}`` (``None`` ignores a
            column). Default (None, or an empty mapping): headers are read ignoring
            case and surrounding spaces.

    A Parquet file has no dialect: there only ``columns`` applies. Made once and
    immutable; :meth:`replace` gives a changed copy. A bad field is a
    :class:`dhp.InputError` naming it.
    """

    separator: str | None = None
    decimal: str | None = None
    skip_rows: int | None = None
    encoding: str = "utf-8"
    columns: Mapping[str, str | None] | None = None

    def __post_init__(self) -> None:
        if self.columns is not None:
            pairs = tuple(column_pairs(self.columns, InputError))
            object.__setattr__(self, "columns", ColumnMap(pairs) if pairs else None)
        skip_rows, separator, decimal = self.skip_rows, self.separator, self.decimal
        if skip_rows is not None and (
            isinstance(skip_rows, bool) or not isinstance(skip_rows, int) or skip_rows < 0
        ):
            raise InputError(f"skip_rows= must be a whole number of lines >= 0, got {skip_rows!r}")
        if separator is not None and (
            not isinstance(separator, str) or len(separator) != 1 or separator in '"\r\n'
        ):
            raise InputError(
                f"separator= must be one character such as ',' ';' or '\\t', got {separator!r}"
            )
        if decimal is not None and decimal not in (".", ","):
            raise InputError(f"decimal= must be '.' or ',', got {decimal!r}")
        if decimal is not None and decimal == separator:
            raise InputError(f"decimal= and separator= are both {decimal!r}")
        if codec(self.encoding) is None:
            raise InputError(f"encoding= {self.encoding!r} is not a known text encoding")

    def replace(self, **changes: Any) -> FileFormat:
        """A copy with the fields in `changes` changed (and checked), the rest kept."""
        unknown = next((k for k in changes if k not in KEYWORDS), None)
        if unknown is not None:
            raise TypeError(f"FileFormat.replace() got an unexpected keyword argument {unknown!r}")
        return dataclasses.replace(self, **changes)


def file_format(
    format: object,
    deprecated: dict[str, Any],
    where: str,
    *,
    source: str,
    error: type[Exception],
    stacklevel: int = 3,
) -> FileFormat:
    """`format` (None: every field found from the file), or the deprecated keywords of
    :data:`KEYWORDS` popped from `deprecated`, each with a DeprecationWarning; both is
    an error. A bad keyword is `error` naming `source`, as it was before FileFormat."""
    if format is not None and not isinstance(format, FileFormat):
        raise InputError(
            f"format: expected a dhp.FileFormat (e.g. dhp.FileFormat(separator=';')), "
            f"got {type(format).__name__}"
        )
    names = [k for k in deprecated if k in KEYWORDS]  # in the order the caller gave them
    given = {k: deprecated.pop(k) for k in names}
    if not given:
        return format if format is not None else FileFormat()
    if format is not None:
        raise InputError(
            f"{where}: pass the file's format either as format=dhp.FileFormat(...) or as "
            f"the deprecated keywords ({', '.join(k + '=' for k in given)}), not both"
        )
    for old in given:
        warn_deprecated(where, old, f"format=dhp.FileFormat({old}=...)", stacklevel)
    try:
        return FileFormat(**given)
    except InputError as exc:
        raise error(f"{source}: {exc}") from None
