"""Broadcasting user inputs onto the flat float64 arrays the compiled core takes."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def flat_inputs(*values: ArrayLike) -> tuple[list[FloatArray], tuple[int, ...], bool]:
    """Broadcast `values` together; return them flat and contiguous, the shape, and
    whether every input was a scalar (so the caller can hand back floats)."""
    arrays = [np.asarray(v, dtype=np.float64) for v in values]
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


def apply(fn: Callable[..., Any], *values: ArrayLike) -> Any:
    """Call a compiled elementwise function on broadcast inputs, restoring the shape."""
    flat, shape, scalar = flat_inputs(*values)
    out = fn(*flat)
    if isinstance(out, tuple):
        return tuple(_restore(o, shape, scalar) for o in out)
    return _restore(out, shape, scalar)


def _restore(out: np.ndarray, shape: Sequence[int], scalar: bool) -> Any:
    if scalar:
        return out.reshape(()).item()
    return out.reshape(shape)
