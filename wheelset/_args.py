"""Argument handling shared by the public functions.

Every public function coerces and checks its arguments here, naming each
argument in its error messages, before it hands them to a ufunc of the C core
(``wheelset._core``), which then does the broadcasting and the loops.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .params import Normalized, Wheelset


def as_float_array(value: Any, name: str) -> np.ndarray:
    """Return ``value`` as an array NumPy can cast safely to float64.

    Integer, boolean and floating arrays of any byte order and layout pass
    through unchanged (the ufunc casts them); object arrays are converted
    element by element. Complex, string, datetime and other dtypes raise
    ``TypeError``; ragged nested sequences raise ``ValueError``.
    """
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{name} must be array-like of real numbers: {exc}") from None
    kind = arr.dtype.kind
    if kind in "biuf":
        return arr
    if kind == "O":
        try:
            return arr.astype(np.float64)
        except (TypeError, ValueError):
            raise TypeError(
                f"{name} must hold real numbers; its objects cannot be converted to float"
            ) from None
    raise TypeError(f"{name} must be an array of real numbers, got dtype {arr.dtype}")


def normalized_vector(q: Any, name: str = "q") -> np.ndarray:
    """The (6,) parameter vector of Table 2 for ``q`` (Normalized or Wheelset)."""
    if isinstance(q, Wheelset):
        q = q.normalized()
    if not isinstance(q, Normalized):
        raise TypeError(
            f"{name} must be a wheelset.Normalized (or Wheelset), got {type(q).__name__}"
        )
    return np.array(q.values(), dtype=np.float64)


def wheelset_vector(p: Any, name: str = "p") -> np.ndarray:
    """The (11,) physical parameter vector of ``p`` (a Wheelset)."""
    if not isinstance(p, Wheelset):
        raise TypeError(f"{name} must be a wheelset.Wheelset, got {type(p).__name__}")
    return np.array(p.values(), dtype=np.float64)


def call_ufunc(
    ufunc: np.ufunc,
    params: np.ndarray,
    operands: Sequence[tuple[str, Any, int]],
    out: Any = None,
) -> Any:
    """Check ``operands`` and call one of the core's ufuncs.

    ``operands`` holds ``(name, value, core)`` triples, where ``core`` is the
    required length of the last axis (4 for a state) or 0 for a pointwise
    argument. The loop dimensions of all operands must broadcast together.
    """
    arrays = []
    loop_shapes = []
    for name, value, core in operands:
        arr = as_float_array(value, name)
        if core:
            if arr.ndim < 1 or arr.shape[-1] != core:
                raise ValueError(f"{name} must have shape (..., {core}), got {arr.shape}")
            loop_shapes.append(arr.shape[:-1])
        else:
            loop_shapes.append(arr.shape)
        arrays.append(arr)
    if len(arrays) > 1:
        try:
            np.broadcast_shapes(*loop_shapes)
        except ValueError:
            described = ", ".join(
                f"{name} {shape}" for (name, _, _), shape in zip(operands, loop_shapes)
            )
            raise ValueError(f"arguments do not broadcast together: {described}") from None
    if out is None:
        return ufunc(params, *arrays)
    return ufunc(params, *arrays, out=out)


def creep_model(model: Any, allowed: Sequence[str] = ("linear", "tanh")) -> str:
    """Check a creep model name."""
    if not isinstance(model, str):
        raise TypeError(f"model must be a string, one of {list(allowed)}, got {type(model).__name__}")
    if model not in allowed:
        raise ValueError(f"model must be one of {list(allowed)}, got {model!r}")
    return model
