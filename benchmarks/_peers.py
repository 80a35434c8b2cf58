"""The one module through which the benchmarks reach their peers and helpers.

The peers are the test suite's independent references (``tests/reference.py``:
the model's equations in NumPy for SciPy's integrators; ``tests/reference_sim.py``:
an event-driven Coulomb simulator on SciPy's DOP853; ``tests/reference_contact.py``: a
brute-force contact search in NumPy and SciPy; ``tests/reference_mechanics.py``: Hertz,
FASTSIM and Polach in NumPy), loaded here by file path,
so that no benchmark edits ``sys.path`` or reaches into ``tests/`` itself; and the
timing helper every benchmark uses.
"""
from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path
from types import ModuleType
from typing import Any, Callable

TESTS = Path(__file__).resolve().parent.parent / "tests"


def _load(name: str) -> ModuleType:
    """tests/<name>.py as the module ``name`` (reference_sim imports reference by
    that name, so each is registered under its own)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, TESTS / f"{name}.py")
    if spec is None or spec.loader is None:
        raise ImportError(f"the benchmarks' peer {name} is not in {TESTS}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


reference = _load("reference")
reference_sim = _load("reference_sim")
reference_contact = _load("reference_contact")
reference_mechanics = _load("reference_mechanics")


def best_time(func: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """The best wall time [s] of ``repeat`` calls of ``func``, and its last result."""
    best, out = float("inf"), None
    for _ in range(max(repeat, 1)):
        t0 = time.perf_counter()
        out = func()
        best = min(best, time.perf_counter() - t0)
    return best, out


__all__ = ["reference", "reference_sim", "reference_contact", "reference_mechanics", "best_time"]
