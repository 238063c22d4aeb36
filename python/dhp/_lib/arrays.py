"""Broadcasting user inputs onto the flat float64 arrays the compiled core takes."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def real_array(value: ArrayLike, name: str) -> FloatArray:
    """`value` as float64, refusing what is not real numbers (strings, booleans, complex
    numbers, objects, dates) with the argument's name."""
    from dhp._dhp import InputError

    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected real numbers, got {type(value).__name__}") from exc
    if raw.dtype.kind not in "iuf":
        what = {"b": "booleans", "c": "complex numbers", "U": "strings", "S": "bytes"}.get(
            raw.dtype.kind, f"{raw.dtype} values"
        )
        raise InputError(f"{name}: expected real numbers, got {what} ({value!r:.60})")
    return raw.astype(np.float64, copy=False)


def flat_inputs(
    *values: ArrayLike, names: Sequence[str] | None = None
) -> tuple[list[FloatArray], tuple[int, ...], bool]:
    """Broadcast `values` (named `names` in errors) together; return them flat and
    contiguous, the shape, and whether every input was a scalar (so the caller can hand
    back floats)."""
    labels = list(names) if names is not None else [f"argument {i + 1}" for i in range(len(values))]
    arrays = [real_array(v, label) for v, label in zip(values, labels, strict=True)]
    scalar = all(a.ndim == 0 for a in arrays)
    try:
        shaped = np.broadcast_arrays(*arrays)
    except ValueError as exc:
        shapes = ", ".join(str(a.shape) for a in arrays)
        from dhp._dhp import InputError

        raise InputError(f"input shapes {shapes} do not broadcast together") from exc
    shape = shaped[0].shape
    flat = [np.ascontiguousarray(a).reshape(-1) for a in shaped]
    return flat, shape, scalar


def apply(fn: Callable[..., Any], *values: ArrayLike, names: Sequence[str] | None = None) -> Any:
    """Call a compiled elementwise function on broadcast inputs, restoring the shape."""
    flat, shape, scalar = flat_inputs(*values, names=names)
    out = fn(*flat)
    if isinstance(out, tuple):
        return tuple(_restore(o, shape, scalar) for o in out)
    return _restore(out, shape, scalar)


def _restore(out: np.ndarray, shape: Sequence[int], scalar: bool) -> Any:
    if scalar:
        return out.reshape(()).item()
    return out.reshape(shape)
