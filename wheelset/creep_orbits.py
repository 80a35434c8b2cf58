"""Periodic orbits of the smooth creep models: shooting, Floquet, continuation.

MODEL.md section 7.  For the smooth creep models (eqs 1-2 with the tanh law
(3) or the linear law (4)) a periodic orbit is a zero of

    G(s0, T) = (phi_T(s0) - s0,  dy0),

the flow over one period back to its start, with the phase fixed on the
Poincare section ``dy/dt = 0`` (the start is a turning point of the lateral
motion).  Newton's method on ``G`` needs the monodromy matrix
``M = d phi_T / d s0``, which the C core integrates with the orbit as the
variational equations ``dPhi/dt = J(s) Phi`` (analytic Jacobian, same stiff
integrator as :func:`wheelset.simulate_creep`); its eigenvalues are the
Floquet multipliers.  Continuation in the speed ``v`` (pseudo-arclength,
through folds) adds the sensitivity ``d phi_T / dv`` from
``dpsi/dt = J psi + df/dv``.

The Coulomb model's slip-roll cycles are in :mod:`wheelset.coulomb_orbits`;
:func:`wheelset.periodic_orbit` chooses between the two.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any, Optional

import numpy as np

from . import _args, _core
from .fields import creep_rhs
from .orbit_types import OrbitBranch, OrbitError, PeriodicOrbit, floquet, sampled_amplitude
from .params import Wheelset
from .simulate import failure_reason, simulate_creep
from .stability import linear_critical_speed, linear_eigenvalues


# ---- the smooth models ------------------------------------------------------

_RTOL = 1e-11
_ATOL = 1e-14


def _flow(p: Wheelset, model: str, s0: np.ndarray, T: float, variational: int,
          rtol: float = _RTOL, atol: float = _ATOL, max_steps: int = 10_000_000):
    r = _core.creep_flow(p.values(), s0, float(T), _args.CREEP_MODELS[model], rtol, atol,
                         max_steps, variational)
    if r["status"] != _core.OK:
        raise OrbitError(f"the flow failed at v = {p.v} m/s over T = {T} s: "
                         f"{failure_reason(r['status'])}")
    return r["sT"], r["phi"], r["dsdv"]


def sample_orbit(p: Wheelset, model: str, s0: np.ndarray, T: float, n: int = 801):
    """``n`` samples ``(t [s], s)`` of the orbit from ``s0`` over one period ``T`` [s]."""
    te = np.linspace(0.0, T, n)
    tr = simulate_creep(p, s0, T, model=model, t_eval=te, rtol=_RTOL, atol=_ATOL,
                        max_steps=10_000_000)
    return tr.t, tr.s


def _section_guess(p: Wheelset, model: str, s: np.ndarray, T_lin: float, periods: int,
                   last: bool):
    """From s, two successive maxima of y (dy/dt from + to -, y > 0) in a
    simulation of ``periods`` linear periods, the first two or (``last``) the
    last two: the state at the first of them and the time between them."""
    per = 200
    te = np.linspace(0.0, periods * T_lin, periods * per + 1)
    tr = simulate_creep(p, s, te[-1], model=model, t_eval=te, rtol=1e-9, atol=1e-13,
                        max_steps=10_000_000)
    dy = tr.s[:, 2]
    idx = np.nonzero((dy[:-1] > 0) & (dy[1:] <= 0) & (tr.s[:-1, 0] > 0))[0]
    if len(idx) < 2:
        raise OrbitError(f"no two lateral maxima within {periods} linear periods of "
                         "s_guess; give period= and a state on the section dy/dt = 0")
    pick = idx[-2:] if last else idx[:2]
    times = [te[i] + (te[i + 1] - te[i]) * dy[i] / (dy[i] - dy[i + 1]) for i in pick]
    s_sec = _flow(p, model, s, times[0], 0, 1e-10, 1e-14)[0] if times[0] > 0 else s
    return s_sec, times[1] - times[0]


def _check_model_params(p: Any, model: Any) -> str:
    if not isinstance(p, Wheelset):
        raise TypeError(f"p must be a wheelset.Wheelset (or a Normalized for the Coulomb "
                        f"model), got {type(p).__name__}")
    return _args.creep_model(model)


def _linear_period(p: Wheelset) -> float:
    lam = linear_eigenvalues(p, [p.v])[0]
    w = float(np.max(np.abs(lam.imag)))
    if not w > 0:
        raise OrbitError(f"the linear model has no oscillatory mode at v = {p.v} m/s")
    return 2.0 * math.pi / w


def _newton_smooth(p: Wheelset, model: str, s0: np.ndarray, T: float, scale: np.ndarray,
                   tol: float, max_iter: int):
    """Newton on G(s0, T) = (phi_T(s0) - s0, dy0); returns s0, T, M, iterations."""
    D = np.concatenate([scale, [T]])
    for it in range(1, max_iter + 1):
        sT, M, _ = _flow(p, model, s0, T, 1)
        f_T = creep_rhs(p, sT, model)
        G = np.concatenate([sT - s0, [s0[2]]])
        A = np.zeros((5, 5))
        A[:4, :4] = M - np.eye(4)
        A[:4, 4] = f_T
        A[4, 2] = 1.0
        try:
            dx = np.linalg.solve(A * D, -G) * D   # in scaled unknowns
        except np.linalg.LinAlgError:
            raise OrbitError("singular shooting system (an orbit with a multiplier 1 "
                             "besides the trivial one, or the equilibrium)") from None
        # damp steps that would more than halve or double the period
        lim = 0.5 * T
        if abs(dx[4]) > lim:
            dx *= lim / abs(dx[4])
        s0 = s0 + dx[:4]
        T = T + dx[4]
        if np.max(np.abs(s0) / scale) < 1e-8:
            raise OrbitError("Newton converged to the equilibrium s = 0, not to an orbit")
        if np.max(np.abs(dx[:4]) / scale) < tol and abs(dx[4]) < tol * T:
            sT, M, _ = _flow(p, model, s0, T, 1)
            return s0, T, M, sT, it
    raise OrbitError(f"Newton did not converge in {max_iter} iterations")


def _finish_smooth(p: Wheelset, model: str, s0: np.ndarray, T: float, M: np.ndarray,
                   sT: np.ndarray, it: int) -> PeriodicOrbit:
    t, s = sample_orbit(p, model, s0, T)
    scale = np.max(np.abs(s), axis=0)
    closure = float(np.max(np.abs(sT - s0) / scale))
    mu, stable = floquet(M)
    return PeriodicOrbit(state0=s0, period=float(T), multipliers=mu,
                         amplitude=sampled_amplitude(t, s), stable=stable, monodromy=M,
                         closure=closure, iterations=it, model=model, params=p, t=t, s=s)


def creep_orbit(p: Any, s_guess: Any, *, model: str = "tanh",
                period: Optional[float] = None, tol: float = 1e-10,
                max_iter: int = 30) -> PeriodicOrbit:
    """A periodic orbit of a smooth creep model near a guess, by Newton shooting.

    ``p`` a :class:`Wheelset`, ``model`` ``"tanh"`` (eq 3, the default) or
    ``"linear"`` (eq 4); ``s_guess`` is a physical state ``(y, psi, dy/dt,
    dpsi/dt)`` [m, rad, m/s, rad/s] near the orbit.  Without ``period`` [s]
    the guess is run for four periods of the linear model and the first two
    maxima of ``y`` give the start on the section ``dy/dt = 0`` and the
    period (if Newton fails from there, the last two maxima of forty
    periods, where a transient towards a stable orbit has settled); with
    ``period``, ``s_guess`` is used as it is.  Newton's method on the flow
    map of eqs (1)-(3), with the monodromy matrix from the variational
    equations, stops when the update is below ``tol`` (relative to the
    orbit's size in each component, and to the period).

    Raises :class:`OrbitError` where Newton does not converge or ends on the
    equilibrium.
    """
    model = _check_model_params(p, model)
    s = _args.state(s_guess, "s_guess")
    tol = _args.positive_float(tol, "tol")
    max_iter = _args.positive_int(max_iter, "max_iter")
    if period is not None:
        starts = [lambda: (s.copy(), _args.positive_float(period, "period"))]
    else:
        T_lin = _linear_period(p)
        # near the guess first (an unstable orbit drifts away); then, for a
        # rough guess of a stable orbit, after the transient has settled
        starts = [lambda: _section_guess(p, model, s, T_lin, 4, last=False),
                  lambda: _section_guess(p, model, s, T_lin, 40, last=True)]
    error: Optional[OrbitError] = None
    for start in starts:
        try:
            s0, T = start()
            t, samples = sample_orbit(p, model, s0, T, 201)
            scale = np.maximum(np.max(np.abs(samples), axis=0), 1e-12)
            s0, T, M, sT, it = _newton_smooth(p, model, s0, T, scale, tol, max_iter)
            return _finish_smooth(p, model, s0, T, M, sT, it)
        except OrbitError as exc:
            error = exc
    assert error is not None
    raise error


# ---- continuation in the speed ---------------------------------------------

class ShootingContinuation:
    """Pseudo-arclength continuation of G(s0, T, v) = 0 in scaled unknowns
    (also the corrector of :mod:`wheelset.charts`' fold curve)."""

    def __init__(self, p: Wheelset, model: str, scale: np.ndarray, tol: float):
        self.p, self.model, self.tol = p, model, tol
        self.D = scale   # scales of (s0 (4), T, v)

    def system(self, X: np.ndarray):
        """G and its Jacobian at the scaled point X."""
        x = X * self.D
        p = dataclasses.replace(self.p, v=float(x[5]))
        s0, T = x[:4], x[4]
        sT, M, dv = _flow(p, self.model, s0, T, 2)
        f_T = creep_rhs(p, sT, self.model)
        G = np.concatenate([sT - s0, [s0[2]]])
        A = np.zeros((5, 6))
        A[:4, :4] = M - np.eye(4)
        A[:4, 4] = f_T
        A[:4, 5] = dv
        A[4, 2] = 1.0
        return G, A * self.D, M, sT

    @staticmethod
    def tangent(A: np.ndarray, prev: Optional[np.ndarray]) -> np.ndarray:
        if prev is None:
            tau = np.linalg.svd(A)[2][-1]
        else:
            tau = np.linalg.solve(np.vstack([A, prev]), np.r_[np.zeros(5), 1.0])
        return tau / np.linalg.norm(tau)

    def correct(self, Y: np.ndarray, tau: np.ndarray, max_iter: int = 8):
        """Newton on (G(X), tau . (X - Y)) = 0 from the predictor Y."""
        X = Y.copy()
        try:
            for it in range(1, max_iter + 1):
                G, A, M, sT = self.system(X)
                H = np.concatenate([G, [tau @ (X - Y)]])
                dX = np.linalg.solve(np.vstack([A, tau]), -H)
                # a corrector that runs far from the predictor has lost the branch
                if not np.all(np.isfinite(dX)) or np.max(np.abs(dX)) > 0.5:
                    return None
                X = X + dX
                if np.max(np.abs(dX)) < self.tol:
                    G, A, M, sT = self.system(X)
                    return X, A, M, sT, it
        except (OrbitError, ValueError, np.linalg.LinAlgError):
            return None   # a speed <= 0 or a failed flow: a shorter step may do
        return None


def continue_orbits(p: Any, orbit: PeriodicOrbit, speeds: Any, *, model: Optional[str] = None,
                    step: float = 0.01, max_points: int = 400,
                    tol: float = 1e-9) -> OrbitBranch:
    """Pseudo-arclength continuation of a periodic orbit's branch in the speed.

    From ``orbit`` (from :func:`wheelset.periodic_orbit`; the branch starts at its
    speed, with the other parameters of ``p``) the branch of
    zeros of ``G(s0, T, v) = (phi_T(s0; v) - s0, dy0)`` is followed in both
    directions through folds, with steps of ``step`` (in unknowns scaled by
    the start orbit's size, its period and its speed; adapted to the Newton
    iterations, at most 2 ``step``) until it leaves ``[min(speeds),
    max(speeds)]`` [m/s] (widened to include ``p.v``), its amplitude falls below 1e-2 of the largest on
    the branch or it passes through zero (it ends on the equilibrium at a
    Hopf point), or ``max_points`` points per direction.
    Each point's Floquet multipliers come from the variational equations.
    Folds (sign changes of ``dv`` along the branch) are located by bisection
    on the tangent's ``v`` component.

    ``model`` defaults to the orbit's.  Raises :class:`OrbitError` if the
    start does not converge.
    """
    if not isinstance(orbit, PeriodicOrbit):
        raise TypeError(f"orbit must be a PeriodicOrbit, got {type(orbit).__name__}")
    if orbit.model == "coulomb":
        raise ValueError("continue_orbits follows the smooth models' orbits; for the "
                         "Coulomb model see coulomb_orbit_family")
    model = _check_model_params(p, orbit.model if model is None else model)
    # the branch starts at the orbit's own speed (p's other parameters)
    if isinstance(orbit.params, Wheelset) and orbit.params.v != p.v:
        p = dataclasses.replace(p, v=orbit.params.v)
    sp = _args.positive_array(np.ravel(_args.as_float_array(speeds, "speeds")), "speeds",
                              min_size=2)
    # the interval of speeds to cover, taken to include the start's
    v_lo, v_hi = min(float(sp.min()), p.v), max(float(sp.max()), p.v)
    step = _args.positive_float(step, "step")
    max_points = _args.positive_int(max_points, "max_points")
    tol = _args.positive_float(tol, "tol")

    scale = np.concatenate([np.max(np.abs(orbit.s), axis=0), [orbit.period, p.v]])
    cont = ShootingContinuation(p, model, scale, tol)
    X0 = np.concatenate([orbit.state0, [orbit.period, p.v]]) / scale
    got = cont.correct(X0, np.r_[np.zeros(5), 1.0])   # v fixed: polish the start
    if got is None:
        raise OrbitError("the start orbit does not converge at fixed v")
    X0, A0, M0, sT0, _ = got
    tau0 = cont.tangent(A0, None)

    def record(X, M):
        x = X * scale
        pv = dataclasses.replace(p, v=float(x[5]))
        t, s = sample_orbit(pv, model, x[:4], x[4], 401)
        mu, stable = floquet(M)
        return dict(v=x[5], amplitude=sampled_amplitude(t, s), period=x[4], mu=mu, stable=stable,
                    state=x[:4].copy())

    start = record(X0, M0)
    amp_max = start["amplitude"]
    arms, folds = [], []
    for sign in (-1.0, 1.0):
        tau = sign * tau0
        X, pts, ds = X0, [], step
        for _ in range(max_points):
            got = None
            while ds >= 1e-6 * step:
                got = cont.correct(X + ds * tau, tau)
                if got is not None:
                    break
                ds *= 0.5
            if got is None:
                break
            Xn, An, Mn, _, it = got
            # through the Hopf point the branch comes back as its own mirror
            # image (the start on the section then has y < 0): the end
            if Xn[0] <= 0.0:
                break
            tau_n = cont.tangent(An, tau)
            if tau_n[5] * tau[5] < 0:   # a fold between X and Xn
                folds.append(_locate_fold(cont, X, tau, ds, scale))
            X, tau = Xn, tau_n
            pt = record(X, Mn)
            if not (v_lo <= pt["v"] <= v_hi):
                break
            pts.append(pt)
            amp_max = max(amp_max, pt["amplitude"])
            if pt["amplitude"] < 1e-2 * amp_max:
                break
            ds = min(ds * (1.5 if it <= 3 else (1.0 if it <= 5 else 0.5)), 2 * step)
        arms.append(pts)
    points = arms[0][::-1] + [start] + arms[1]
    fold_v = np.array([f[0] for f in folds])
    fold_a = np.array([f[1] for f in folds])
    v = np.array([q["v"] for q in points])
    order = np.argsort(fold_v)
    return OrbitBranch(
        v=v, amplitude=np.array([q["amplitude"] for q in points]),
        period=np.array([q["period"] for q in points]),
        multipliers=np.array([q["mu"] for q in points]),
        stable=np.array([q["stable"] for q in points]),
        states=np.array([q["state"] for q in points]),
        fold_v=fold_v[order], fold_amplitude=fold_a[order],
        linear_critical_speed=float(linear_critical_speed(p)),
        nonlinear_critical_speed=float(min(v.min(), fold_v.min() if len(fold_v) else np.inf)),
        model=model, params=p)


def _locate_fold(cont: ShootingContinuation, X: np.ndarray, tau: np.ndarray, ds: float,
                 scale: np.ndarray) -> tuple[float, float]:
    """Bisection in the arclength step from X for the point where the
    tangent's v component vanishes; returns (v, amplitude) there."""
    lo, hi = 0.0, ds
    best = None
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        got = cont.correct(X + mid * tau, tau)
        if got is None:
            break
        Xm, Am, Mm, _, _ = got
        tm = cont.tangent(Am, tau)
        best = Xm
        if tm[5] * tau[5] > 0:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-6 * ds:
            break
    if best is None:
        best = X
    x = best * scale
    pv = dataclasses.replace(cont.p, v=float(x[5]))
    t, s = sample_orbit(pv, cont.model, x[:4], x[4], 401)
    return float(x[5]), sampled_amplitude(t, s)


def hunting_branch(p: Any, speeds: Any = None, *, model: str = "tanh",
                   step: float = 0.01) -> OrbitBranch:
    """The hunting branch of a wheelset: the limit cycle found just above the
    linear critical speed and continued in speed.

    The cycle is found by a simulation at ``1.06 v_crit`` from a 1 mm
    disturbance, settled for 40 s, then polished by :func:`creep_orbit`
    and continued by :func:`continue_orbits` over ``speeds`` (default
    ``[0.85, 1.25] v_crit``) [m/s].  Raises :class:`OrbitError` if the
    disturbance dies out there (no cycle above ``v_crit``) or the linear
    model is stable at all speeds.
    """
    model = _check_model_params(p, model)
    v_crit = linear_critical_speed(p)
    if not math.isfinite(v_crit):
        raise OrbitError("the linear model is stable at all speeds: no hunting branch")
    sp = [0.85 * v_crit, 1.25 * v_crit] if speeds is None else speeds
    v0 = 1.06 * v_crit
    p0 = dataclasses.replace(p, v=v0)
    tr = simulate_creep(p0, [1e-3, 0.0, 0.0, 0.0], 40.0, model=model, max_steps=10_000_000)
    if not np.max(np.abs(tr.s[-100:, 0])) > 1e-4:
        raise OrbitError(f"a disturbance dies out at 1.06 v_crit = {v0:.4g} m/s: no cycle")
    orbit = creep_orbit(p0, tr.s[-1], model=model)
    return continue_orbits(p0, orbit, sp, model=model, step=step)


__all__ = ["creep_orbit", "continue_orbits", "hunting_branch"]
