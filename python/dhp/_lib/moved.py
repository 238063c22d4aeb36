"""The modules that moved in 0.3.0 (issue 27) keep working for one release: each old
module is a thin one whose attributes come from the new one, with a
:class:`DeprecationWarning` naming the new path."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["forward"]


def forward(old: str, new: str) -> Callable[[str], Any]:
    """A module ``__getattr__`` for the old module `old`: every public name is taken from
    the module `new` (imported on first access), with a DeprecationWarning."""

    def __getattr__(name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(new), name)
        warnings.warn(
            f"{old} is deprecated and goes in 0.4; use {new}.{name}",
            DeprecationWarning,
            stacklevel=2,
        )
        return value

    return __getattr__
