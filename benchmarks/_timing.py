"""Timing helper shared by the benchmark scripts."""
from __future__ import annotations

import time
from typing import Any, Callable


def best_time(func: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """The best wall time [s] of ``repeat`` calls of ``func``, and its last result."""
    best, out = float("inf"), None
    for _ in range(max(repeat, 1)):
        t0 = time.perf_counter()
        out = func()
        best = min(best, time.perf_counter() - t0)
    return best, out
