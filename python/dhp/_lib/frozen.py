"""Immutable wrappers of compiled objects: pump units and drives set their attributes
once, in the constructor, and hand out copies under other names."""

from __future__ import annotations

from typing import Any, TypeVar

from dhp import _dhp

__all__ = ["Frozen"]

_F = TypeVar("_F", bound="Frozen")


class Frozen:
    """Attributes set once, in the constructor (through :meth:`_set`), then never again."""

    __slots__ = ()

    _core: Any
    name: str
    report: Any

    def _set(self, **values: Any) -> None:
        for key, value in values.items():
            object.__setattr__(self, key, value)

    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError(
            f"{type(self).__name__} is immutable: cannot set '{key}' "
            "(use .renamed(name) for a copy under another name)"
        )

    def __delattr__(self, key: str) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable: cannot delete '{key}'")

    def renamed(self: _F, name: str) -> _F:
        """A copy under another `name` (the same maps and report)."""
        if not isinstance(name, str) or not name:
            raise _dhp.InputError(f"name: a non-empty string, got {name!r}")
        copy = object.__new__(type(self))
        copy._set(_core=self._core, name=name, report=self.report)
        return copy
