"""The data dhp ships, by name: one mechanism for the catalogs of pump units
(:mod:`dhp.catalog`) and of drives (:mod:`dhp.drives`).

A :class:`Catalog` is a folder of ``<name>.csv`` files read by one reader, each on its
first load and then shared (what the readers return is immutable). An unknown name is
the catalog's own error (an :class:`dhp.InputError` and a ``KeyError``) listing the
names there are.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path
from typing import Generic, TypeVar

from dhp._dhp import InputError

__all__ = ["Catalog"]

T = TypeVar("T")


class Catalog(Generic[T]):
    """The ``<name>.csv`` files of `folder`, read by `read(path, name)`.

    Args:
        folder: where the files are.
        what: what one entry is, for messages (``"unit"``: "no catalog unit 'x'").
        error: the class raised for an unknown name.
        read: reads one file into what :meth:`load` returns.
    """

    def __init__(
        self,
        folder: Path,
        what: str,
        error: type[InputError],
        read: Callable[[Path, str], T],
    ) -> None:
        self.folder = folder
        self.what = what
        self.error = error
        self._read = read
        self._loaded: dict[str, T] = {}
        self._lock = threading.Lock()  # two first loads at once still give one object

    def names(self) -> list[str]:
        """The names of the shipped entries, sorted."""
        return sorted(p.stem for p in self.folder.glob("*.csv"))

    def path(self, name: str) -> Path:
        """The data file of `name`; the catalog's error for a name it does not hold."""
        if not isinstance(name, str):
            raise InputError(
                f"name: a catalog {self.what}'s name (a str), got {type(name).__name__}"
            )
        candidate = self.folder / f"{name}.csv"
        known = self.names()
        if name not in known or not candidate.is_file():
            message = f"no catalog {self.what} '{name}'; known: {', '.join(known)}"
            spelled = name.strip().lower()
            if spelled != name and spelled in known:
                message += f"; did you mean '{spelled}'?"
            raise self.error(message)
        return candidate

    def load(self, name: str) -> T:
        """The entry `name`, read on its first load and the same object after."""
        path = self.path(name)
        with self._lock:
            if path.stem not in self._loaded:
                self._loaded[path.stem] = self._read(path, path.stem)
            return self._loaded[path.stem]
