"""Long-time dynamics: Poincare sections and Lyapunov exponents of the smooth creep models.

The section is ``dy/dt = 0`` passed from above (a lateral maximum of the
wheelset, one point a cycle), on eqs (1)-(4) with the tanh (3) or linear (4)
creep law and the flange of MODEL.md section 9.  The C core integrates with
the stiff integrator of :func:`wheelset.simulate_creep` and locates each
crossing on the dense output of its step (``ws_creep_section``), so the points
keep the integrator's accuracy without sampling.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any, Optional

import numpy as np

from . import _args, _core
from .params import Wheelset
from .params import real_number as real
from .simulate import SimulationError, failure_reason
from .stability import linear_eigenvalues
from .study import sweep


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



def lyapunov_exponents(p: Any, s0: Any, t_end: float, *, model: str = "tanh",
                       t_transient: float = 0.0, tau: Optional[float] = None,
                       rtol: float = 1e-10, atol: float = 1e-13,
                       return_history: bool = False) -> Any:
    """The Lyapunov spectrum of the smooth creep models from ``s0``.

    The trajectory and its variational equations ``dPhi/dt = J(s) Phi`` (the
    analytic Jacobian; with a flange the one-sided Jacobians, no saltation:
    the field is continuous) are integrated in C over intervals of length
    ``tau`` [s] (default: a quarter of the linear model's period at ``p.v``,
    adjusted so that whole intervals fill ``[t_transient, t_end]``); after
    each, the propagated basis is re-orthonormalised by QR (Benettin et al.),
    and the exponents are the time averages of ``log |R_ii|`` over
    ``[t_transient, t_end]`` [s].  During the transient the basis is
    propagated and re-orthonormalised too, so it is aligned when the
    averaging starts.

    Returns the 4 exponents [1/s], descending; with ``return_history`` also
    ``(t, running)``: the running averages after each interval, whose spread
    over the last half is a convergence estimate.  Checks: on a stable cycle
    they are ``log |mu_i| / T`` of the Floquet multipliers (averaging over
    whole periods), at the equilibrium the real parts of the eigenvalues,
    and their sum is the time average of the divergence ``trace J``.
    """
    _args.wheelset(p)
    code = _args.creep_model_code(model)
    s = _args.state(s0, "s0")
    t_end = real(t_end, "t_end")
    t_tr = real(t_transient, "t_transient")
    if not (math.isfinite(t_end) and 0.0 <= t_tr < t_end):
        raise ValueError(f"t_transient must lie in [0, t_end) and t_end be finite, got "
                         f"{t_transient!r}, {t_end!r}")
    rtol = _args.positive_float(rtol, "rtol")
    atol = _args.positive_float(atol, "atol")
    if tau is None:
        w = float(np.max(np.abs(linear_eigenvalues(p, [p.v])[0].imag)))
        tau = 0.25 * 2.0 * math.pi / w if w > 0 else 0.01 * (t_end - t_tr)
    tau = _args.positive_float(tau, "tau")
    n_tr = int(math.ceil(t_tr / tau)) if t_tr > 0 else 0
    n_avg = max(1, int(math.ceil((t_end - t_tr) / tau)))
    Q = np.eye(4)
    state = s.copy()
    sums = np.zeros(4)
    running = np.empty((n_avg, 4))
    times = np.empty(n_avg)
    pv = p.values()
    for k in range(n_tr + n_avg):
        dt = t_tr / n_tr if k < n_tr else (t_end - t_tr) / n_avg
        r = _core.creep_flow(pv, state, dt, code, rtol, atol, 100_000_000, 1)
        if r["status"] != _core.OK:
            raise SimulationError(f"lyapunov_exponents: the flow failed near t = "
                                  f"{k * dt:.6g} s: {failure_reason(r['status'])}", k * dt,
                                  state, r["status"], None)
        state = r["sT"]
        Q, R = np.linalg.qr(r["phi"] @ Q)
        d = np.diag(R)
        # a sign convention of QR: keep the basis' orientation (R_ii > 0)
        Q = Q * np.sign(d)
        if k >= n_tr:
            j = k - n_tr
            sums += np.log(np.abs(d))
            times[j] = (j + 1) * dt
            running[j] = sums / times[j]
    lam = running[-1]
    order = np.argsort(-lam, kind="stable")
    lam = lam[order]
    return (lam, t_tr + times, running[:, order]) if return_history else lam


def _section_at_speed(p: Wheelset, v: float, s0: tuple, t_end: float, t_transient: float,
                      model: str, n_points: int) -> dict:
    """The section at one speed, padded with NaN to n_points (a study's task)."""
    pts = poincare_section(dataclasses.replace(p, v=float(v)), s0, t_end, model=model,
                           t_transient=t_transient, max_points=n_points)
    out = np.full((n_points, 4), np.nan)
    out[:len(pts)] = pts
    return {"section": out, "count": len(pts)}


def bifurcation_diagram(p: Any, speeds: Any, *, s0: Any = (1e-3, 0.0, 0.0, 0.0),
                        t_end: float = 100.0, t_transient: float = 50.0,
                        n_points: int = 500, model: str = "tanh",
                        executor: Optional[Any] = None, progress: bool = True) -> Any:
    """A brute-force bifurcation diagram: the Poincare section at each speed.

    At each speed [m/s] the trajectory from ``s0`` runs to ``t_end`` [s] and
    its section points after ``t_transient`` [s] (at most ``n_points``) are
    kept; one speed is one task of :func:`wheelset.study.sweep` (any
    executor, a failed speed is recorded, not raised).

    Returns an ``xarray.Dataset`` over ``(v, point, component)``:
    ``section`` (the states, NaN past ``count``; ``component`` is ``y, psi,
    dy, dpsi`` in m, rad, m/s, rad/s), ``count`` and the study's
    ``point_status``/``point_error``.  The lateral maxima ``section[..., 0]``
    against ``v`` are the diagram.
    """
    _args.wheelset(p)
    model = _args.creep_model(model)
    s = tuple(float(x) for x in _args.state(s0, "s0"))
    sp = _args.positive_array(np.ravel(_args.as_float_array(speeds, "speeds")), "speeds")
    t_end = real(t_end, "t_end")
    t_tr = real(t_transient, "t_transient")
    if not (math.isfinite(t_end) and 0.0 <= t_tr <= t_end):
        raise ValueError(f"t_transient must lie in [0, t_end] and t_end be finite, got "
                         f"{t_transient!r}, {t_end!r}")
    n_points = _args.positive_int(n_points, "n_points")
    task = functools.partial(_section_at_speed, p, s0=s, t_end=t_end, t_transient=t_tr,
                             model=model, n_points=n_points)
    ds = sweep(task, {"v": sp}, executor=executor, progress=progress,
               attrs={"params": repr(p), "model": model, "t_end": t_end,
                      "t_transient": t_tr})
    ds = ds.rename({"section_dim0": "point", "section_dim1": "component"})
    return ds.assign_coords(component=["y", "psi", "dy", "dpsi"])


__all__ = ["poincare_section", "bifurcation_diagram", "lyapunov_exponents"]
