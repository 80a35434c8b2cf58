"""Linear stability of the linear creep model: eigenvalues and the critical speed.

With the linear creep law (4) the wheelset is the linear 4-D system
``ds/dt = A(v) s`` (MODEL.md section 7); its eigenvalues against the speed
``v`` give the linear critical (hunting) speed where the largest real part
crosses 0.  ``A(v)`` is the analytic Jacobian computed by the C core.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._args import (call_ufunc, creep_model, positive_array, positive_float, wheelset,
                    wheelset_vector)
from .params import Wheelset

_CREEP_JACOBIAN = {"linear": _core.creep_jacobian_linear, "tanh": _core.creep_jacobian_tanh}


def creep_jacobian(p: Any, s: Any, model: str = "tanh") -> np.ndarray:
    """The Jacobian ``d(ds/dt)/ds`` of eqs (1)-(4) at states ``s`` (..., 4) -> (..., 4, 4)."""
    ufunc = _CREEP_JACOBIAN[creep_model(model)]
    return call_ufunc(ufunc, wheelset_vector(p), [("s", s, 4)])


def linear_eigenvalues(p: Any, speeds: Any) -> np.ndarray:
    """Eigenvalues [1/s] of the linear creep model at each speed [m/s].

    Returns a complex array of shape ``(len(speeds), 4)``, each row sorted by
    real part, largest first.
    """
    wheelset(p)
    v = positive_array(speeds, "speeds", min_size=0)
    vecs = np.tile(np.array(p.values()), (len(v), 1))
    vecs[:, 10] = v
    with np.errstate(over="ignore", invalid="ignore"):   # checked just below
        jac = _core.creep_jacobian_linear(vecs, np.zeros(4))
    if not np.isfinite(jac).all():
        raise ValueError("p: the linear model's matrix overflows (is not finite) at these "
                         "parameters and speeds; they are outside any physical range")
    lam = np.linalg.eigvals(jac) if len(v) else np.zeros((0, 4), complex)
    order = np.argsort(-lam.real, axis=-1, kind="stable")
    return np.take_along_axis(lam, order, axis=-1)


def _growth(p: Wheelset, v: float) -> float:
    return float(linear_eigenvalues(p, [v])[0, 0].real)


def linear_critical_speed(p: Any, *, v_max: float = 1e4, rtol: float = 1e-12) -> float:
    """The lowest speed [m/s] at which the linear creep model loses stability.

    The largest real part of the eigenvalues crosses 0 there (the hunting
    speed).  Found on a logarithmic grid from 0.01 m/s to ``v_max`` and
    refined by bisection to ``rtol``; ``inf`` if it is stable up to ``v_max``.
    """
    wheelset(p)
    v_max = positive_float(v_max, "v_max")
    rtol = positive_float(rtol, "rtol")
    if not v_max > 0.01:
        raise ValueError(f"v_max must exceed 0.01 m/s, got {v_max!r}")
    grid = np.geomspace(0.01, float(v_max), 2001)
    growth = linear_eigenvalues(p, grid)[:, 0].real
    unstable = np.nonzero(growth > 0)[0]
    if len(unstable) == 0:
        return float("inf")
    i = unstable[0]
    if i == 0:
        return float(grid[0])
    lo, hi = float(grid[i - 1]), float(grid[i])
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if _growth(p, mid) > 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


__all__ = ["creep_jacobian", "linear_eigenvalues", "linear_critical_speed"]

