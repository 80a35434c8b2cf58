"""Long-time dynamics: Poincare sections of the smooth creep models.

The section is ``dy/dt = 0`` passed from above (a lateral maximum of the
wheelset, one point a cycle), on eqs (1)-(4) with the tanh (3) or linear (4)
creep law and the flange of MODEL.md section 9.  The C core integrates with
the stiff integrator of :func:`wheelset.simulate_creep` and locates each
crossing on the dense output of its step (``ws_creep_section``), so the points
keep the integrator's accuracy without sampling.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _args, _core
from .params import real_number as real
from .simulate import SimulationError, failure_reason


def poincare_section(p: Any, s0: Any, t_end: float, *, model: str = "tanh",
                     t_transient: float = 0.0, rtol: float = 1e-10, atol: float = 1e-13,
                     max_points: int = 1_000_000, max_steps: int = 100_000_000,
                     return_times: bool = False) -> Any:
    """The Poincare section ``dy/dt = 0`` from above of the trajectory from ``s0``.

    Parameters
    ----------
    p : Wheelset
    s0 : array_like (4,)
        The start ``(y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s].
    t_end : float
        The end of the integration [s].
    model : {"tanh", "linear"}
        The creep law, eq (3) or (4).
    t_transient : float
        Crossings before this time [s] are left out.
    rtol, atol : float
        The integrator's tolerances (as :func:`wheelset.simulate_creep`).
    max_points : int
        The integration stops after this many section points.
    max_steps : int
    return_times : bool
        Also return the crossing times.

    Returns
    -------
    ndarray (n, 4)
        The states where ``dy/dt`` passes 0 from above (``y`` there is the
        lateral maximum of that cycle), in time order; with ``return_times``
        the pair ``(t, states)``.

    Raises :class:`~wheelset.SimulationError` if the integration fails.
    """
    _args.wheelset(p)
    code = _args.creep_model_code(model)
    s = _args.state(s0, "s0")
    t_end = real(t_end, "t_end")
    if not (math.isfinite(t_end) and t_end >= 0):
        raise ValueError(f"t_end must be finite and >= 0, got {t_end!r}")
    t_tr = real(t_transient, "t_transient")
    if not (0.0 <= t_tr <= t_end):
        raise ValueError(f"t_transient must lie in [0, t_end], got {t_transient!r}")
    rtol = _args.positive_float(rtol, "rtol")
    atol = _args.positive_float(atol, "atol")
    max_points = _args.positive_int(max_points, "max_points")
    max_steps = _args.positive_int(max_steps, "max_steps")
    r = _core.creep_section(p.values(), s, t_end, t_tr, code, rtol, atol, max_steps, max_points)
    if r["status"] != _core.OK:
        raise SimulationError(f"poincare_section stopped at t = {r['fail_t']:.17g} s: "
                              f"{failure_reason(r['status'])}", r["fail_t"],
                              r["s"][-1] if len(r["s"]) else s, r["status"], None)
    return (r["t"], r["s"]) if return_times else r["s"]


__all__ = ["poincare_section"]
