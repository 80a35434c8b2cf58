"""Argument handling shared by the public functions.

Every public function coerces and checks its arguments here, naming each
argument in its error messages, before it hands them to a ufunc of the C core
(``wheelset._core``), which then does the broadcasting and the loops.
"""
from __future__ import annotations

import os
import re
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Optional, Sequence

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


#: Below this many points a ufunc call stays on the calling thread.
PARALLEL_MIN = 1 << 15


def thread_count(threads: Any) -> int:
    """``threads`` checked: ``None`` means the machine's CPU count."""
    if threads is None:
        return os.cpu_count() or 1
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
        raise TypeError(f"threads must be an integer or None, got {type(threads).__name__}")
    if threads < 1:
        raise ValueError(f"threads must be at least 1, got {threads}")
    return int(threads)


def _output_layout(ufunc: np.ufunc) -> list[tuple[tuple[int, ...], np.dtype]]:
    """Core shape and dtype of each output of a gufunc with one type loop."""
    cores = re.findall(r"\(([^)]*)\)", ufunc.signature.split("->")[1])
    codes = ufunc.types[0].split("->")[1]
    return [(tuple(int(d) for d in c.split(",") if d), np.dtype(code))
            for c, code in zip(cores, codes)]


def _call_split(ufunc: np.ufunc, params: np.ndarray, arrays: list[np.ndarray],
                cores: list[int], threads: int) -> Optional[Any]:
    """The ufunc on ``threads`` threads, the loop's first axis split between
    them (the core releases the GIL; each point is computed as in one call,
    so the numbers are the same).  ``None`` where splitting does not pay."""
    loop_shapes = [params.shape[:-1]] + [a.shape[:-1] if c else a.shape
                                         for a, c in zip(arrays, cores)]
    shape = np.broadcast_shapes(*loop_shapes)
    n = int(np.prod(shape)) if shape else 1
    if threads < 2 or n < PARALLEL_MIN or not shape or shape[0] < 2:
        return None
    threads = min(threads, shape[0], max(1, 2 * n // PARALLEL_MIN))
    ops = [np.broadcast_to(params, shape + params.shape[-1:])]
    ops += [np.broadcast_to(a, shape + ((c,) if c else ())) for a, c in zip(arrays, cores)]
    outs = [np.empty(shape + core, dtype) for core, dtype in _output_layout(ufunc)]
    edges = np.linspace(0, shape[0], threads + 1).astype(int)

    def run(k: int) -> None:
        lo, hi = edges[k], edges[k + 1]
        ufunc(*(op[lo:hi] for op in ops), out=tuple(o[lo:hi] for o in outs))

    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(run, range(threads)))
    return tuple(outs) if len(outs) > 1 else outs[0]


def call_ufunc(
    ufunc: np.ufunc,
    params: np.ndarray,
    operands: Sequence[tuple[str, Any, int]],
    out: Any = None,
    threads: int = 1,
) -> Any:
    """Check ``operands`` and call one of the core's ufuncs.

    ``operands`` holds ``(name, value, core)`` triples, where ``core`` is the
    required length of the last axis (4 for a state) or 0 for a pointwise
    argument. The loop dimensions of all operands must broadcast together.
    With ``threads > 1`` and no ``out``, a large call is split over threads.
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
        if threads > 1:
            split = _call_split(ufunc, params, arrays, [c for _, _, c in operands], threads)
            if split is not None:
                return split
        return ufunc(params, *arrays)
    return ufunc(params, *arrays, out=out)


def creep_model(model: Any, allowed: Sequence[str] = ("linear", "tanh")) -> str:
    """Check a creep model name."""
    if not isinstance(model, str):
        raise TypeError(f"model must be a string, one of {list(allowed)}, got {type(model).__name__}")
    if model not in allowed:
        raise ValueError(f"model must be one of {list(allowed)}, got {model!r}")
    return model
