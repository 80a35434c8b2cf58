"""Periodic orbits of the smooth creep models: shooting, Floquet, continuation.

docs/model.md section 7.  For the smooth creep models (eqs 1-2 with the tanh law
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
from .orbit_types import (OrbitBifurcation, OrbitBranch, OrbitError, PeriodicOrbit, floquet,
                          sampled_amplitude, split_trivial)
from .params import Wheelset
from .simulate import failure_reason, simulate_creep
from .stability import linear_critical_speed, linear_eigenvalues


# ---- the smooth models ------------------------------------------------------

_RTOL = 1e-11
_ATOL = 1e-14
#: Newton's residual at the flow's noise floor: this many times _RTOL (_newton_smooth)
_NOISE = 100.0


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
    """Newton on G(s0, T) = (phi_T(s0) - s0, dy0); returns s0, T, M, iterations.

    Converged when the update is below ``tol``, or when Newton has stalled on
    the flow's own error: the residual within ``_NOISE`` times the flow's
    ``rtol`` of the orbit's size and the update no longer shrinking (next to
    a Hopf point the shooting matrix's condition number is ~1e8, so the
    updates cannot fall below ~1e8 times the flow's error).
    """
    D = np.concatenate([scale, [T]])
    last_step = math.inf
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
        d_state, d_period = float(np.max(np.abs(dx[:4]) / scale)), abs(dx[4]) / T
        step = max(d_state, d_period)
        stalled = (it >= 3 and step > 0.5 * last_step and step < math.sqrt(tol) and
                   np.max(np.abs(G[:4]) / scale) < _NOISE * _RTOL)
        if (d_state < tol and d_period < tol) or stalled:
            sT, M, _ = _flow(p, model, s0, T, 1)
            return s0, T, M, sT, it
        last_step = step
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
    orbit's size in each component, and to the period), or when it stalls
    with the residual at the flow's own error (100 times its ``rtol`` of
    1e-11) and the update below ``sqrt(tol)``: next to a Hopf point the
    shooting matrix is ill-conditioned (condition ~1e8), and updates below
    that floor say nothing.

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
                    tol: float = 1e-9, doublings: int = 1) -> OrbitBranch:
    """Pseudo-arclength continuation of a periodic orbit's branch in the speed.

    Its bifurcations are located and its period doublings followed.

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

    Between consecutive points the sign changes of four test functions are
    located by an Illinois iteration in the arclength (each trial a corrected
    point of the branch):

    - fold: the tangent's ``v`` component (:attr:`OrbitBranch.fold_v`);
    - period doubling: ``det(M + I)``, a real multiplier through -1;
    - torus (Neimark-Sacker): ``|mu|^2 - 1`` of a complex pair of multipliers;
    - branch point: ``det [dG/dX; tangent]``, a multiplier through +1 where
      another branch crosses (for the symmetric wheelset, where cycles of
      broken symmetry bifurcate; a fold, also a multiplier 1, keeps its sign).

    They are listed in :attr:`OrbitBranch.bifurcations` (all but the folds).
    At a period doubling the branch is switched onto the doubled cycles
    (``doublings`` levels deep; 0 only locates them): from the critical
    eigenvector ``w``, the cycle of period ``2T`` with ``w . (s0 - s0*) = 0.005``
    (scaled) is found with ``v`` free, then continued both ways until it ends
    as above, comes back to within ``w . (s0 - s0*) = 0.00125`` of the single
    cycle (beyond lie the same cycles started half a period later) or
    collapses onto it (its halves agree to 1e-3); the doubled branches are
    :attr:`OrbitBranch.doubled`.

    ``model`` defaults to the orbit's.  Raises :class:`OrbitError` if the
    start does not converge.

    Parameters
    ----------
    p : Wheelset
        The parameters (``v`` varies along the branch; it starts at the orbit's).
    orbit : PeriodicOrbit
        A cycle of a smooth model, from :func:`wheelset.periodic_orbit`.
    speeds : array_like
        The range of speeds to cover [m/s] (its minimum and maximum).
    model : {"tanh", "linear"}, optional
        The creep law (default: the orbit's).
    step : float
        The arclength step in scaled unknowns.
    max_points : int
        The most points in each direction.
    tol : float
        Newton's tolerance in scaled unknowns.
    doublings : int
        How many levels of period doubling to follow (0 to 8).

    Returns
    -------
    OrbitBranch
        The branch in its order, with folds, bifurcations and doubled branches.

    Raises
    ------
    OrbitError
        If the start does not converge.

    Examples
    --------
    >>> import dataclasses
    >>> import wheelset as ws
    >>> p = dataclasses.replace(ws.Wheelset.default(), v=60.0)
    >>> orb = ws.periodic_orbit(p, [0.005, 0.0, 0.0, 0.0])
    >>> br = ws.continue_orbits(p, orb, [60.0, 55.0])   # down in speed, through the fold
    >>> [round(float(v), 2) for v in br.fold_v]          # the nonlinear critical speed [m/s]
    [55.76]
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
    doublings = _args.positive_int(doublings, "doublings", maximum=8, minimum=0)

    scale = np.concatenate([np.max(np.abs(orbit.s), axis=0), [orbit.period, p.v]])
    cont = ShootingContinuation(p, model, scale, tol)
    X0 = np.concatenate([orbit.state0, [orbit.period, p.v]]) / scale
    got = cont.correct(X0, np.r_[np.zeros(5), 1.0])   # v fixed: polish the start
    if got is None:
        raise OrbitError("the start orbit does not converge at fixed v")
    X0, A0, M0, _, _ = got
    tracer = _Tracer(cont, step, max_points, v_lo, v_hi, doublings, halves=False)
    return tracer.branch(X0, A0, M0)


@dataclasses.dataclass
class _Point:
    """A corrected point of a branch with what its tests need."""
    X: np.ndarray
    A: np.ndarray
    M: np.ndarray
    tau: np.ndarray


def _tests(pt: _Point) -> dict[str, float]:
    """The test functions at a point (see :func:`continue_orbits`)."""
    mu = np.linalg.eigvals(pt.M)
    _, others = split_trivial(mu.astype(complex))
    pair = others[np.abs(others.imag) > 1e-9 * np.maximum(1.0, np.abs(others))]
    return {"fold": float(pt.tau[5]),
            "period-doubling": float(np.real(np.prod(mu + 1.0))),
            "torus": float(np.abs(pair[0]) ** 2 - 1.0) if len(pair) >= 2 else math.nan,
            "branch-point": float(np.linalg.det(np.vstack([pt.A, pt.tau])))}


class _Tracer:
    """Follows one branch of G = 0 both ways from a start, locating the
    sign changes of the test functions between points."""

    def __init__(self, cont: ShootingContinuation, step: float, max_points: int,
                 v_lo: float, v_hi: float, doublings: int, halves: bool):
        self.cont, self.step, self.max_points = cont, step, max_points
        self.v_lo, self.v_hi, self.doublings, self.halves = v_lo, v_hi, doublings, halves
        # (w, X*, a): an arm ends where w . (X - X*) falls below a
        self.guard: Optional[tuple[np.ndarray, np.ndarray, float]] = None

    def record(self, X: np.ndarray, M: np.ndarray) -> dict:
        x = X * self.cont.D
        pv = dataclasses.replace(self.cont.p, v=float(x[5]))
        t, s = sample_orbit(pv, self.cont.model, x[:4], x[4], 401)
        mu, stable = floquet(M)
        # a doubled cycle whose halves agree has collapsed onto the single one
        gap = float(np.max(np.abs(s[200] - s[0]) / self.cont.D[:4]))
        return dict(v=x[5], amplitude=sampled_amplitude(t, s), period=x[4], mu=mu,
                    stable=stable, state=x[:4].copy(), gap=gap)

    def locate(self, a: _Point, b: _Point, ds: float, kind: str, fa: float,
               fb: float) -> tuple[_Point, bool]:
        """Illinois iteration in the arclength from ``a`` (predictor
        ``a.X + s a.tau``, 0 <= s <= ds) for the zero of test ``kind``; the
        point, and whether the test passes through zero there (not a jump of
        its sign, as at a corner of the branch where the cycle grazes the
        flange's corner)."""
        lo, hi, f_lo, f_hi, best = 0.0, ds, fa, fb, b
        side, f_best = 0, min(abs(fa), abs(fb))
        for _ in range(40):
            s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            if not lo < s < hi:
                s = 0.5 * (lo + hi)
            got = self.cont.correct(a.X + s * a.tau, a.tau)
            if got is None:
                break
            X, A, M, _, _ = got
            best = _Point(X, A, M, self.cont.tangent(A, a.tau))
            f = _tests(best)[kind]
            if not math.isfinite(f):
                break
            f_best = abs(f)
            if f == 0.0:
                break
            if (f > 0) == (f_lo > 0):
                lo, f_lo = s, f
                if side == -1:
                    f_hi *= 0.5
                side = -1
            else:
                hi, f_hi = s, f
                if side == 1:
                    f_lo *= 0.5
                side = 1
            if hi - lo < 1e-10 * ds:
                break
        return best, f_best < 1e-3 * max(abs(fa), abs(fb))

    def arm(self, start: _Point, sign: float, amp_max: float):
        """One direction: the points, and the located bifurcations as
        (kind, _Point) pairs."""
        cont, step = self.cont, self.step
        cur = _Point(start.X, start.A, start.M, sign * start.tau)
        tests = _tests(cur)
        pts, found, ds = [], [], step
        for _ in range(self.max_points):
            got = None
            while ds >= 1e-6 * step:
                got = cont.correct(cur.X + ds * cur.tau, cur.tau)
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
            if self.guard is not None and self.guard[0] @ (Xn - self.guard[1]) < self.guard[2]:
                break
            nxt = _Point(Xn, An, Mn, cont.tangent(An, cur.tau))
            tests_n = _tests(nxt)
            for kind, f in tests_n.items():
                f0 = tests[kind]
                if math.isfinite(f0) and math.isfinite(f) and (f0 > 0) != (f > 0):
                    at, zero = self.locate(cur, nxt, ds, kind, f0, f)
                    if zero or kind == "fold":
                        found.append((kind, at))
            cur, tests = nxt, tests_n
            pt = self.record(cur.X, cur.M)
            if not (self.v_lo <= pt["v"] <= self.v_hi):
                break
            if self.halves and pt["gap"] < 1e-3:
                break
            pts.append(pt)
            amp_max = max(amp_max, pt["amplitude"])
            if pt["amplitude"] < 1e-2 * amp_max:
                break
            ds = min(ds * (1.5 if it <= 3 else (1.0 if it <= 5 else 0.5)), 2 * step)
        return pts, found, amp_max

    def branch(self, X0: np.ndarray, A0: np.ndarray, M0: np.ndarray) -> OrbitBranch:
        """Both directions from X0."""
        cont = self.cont
        start_pt = _Point(X0, A0, M0, cont.tangent(A0, None))
        start = self.record(X0, M0)
        amp_max = start["amplitude"]
        arms: dict[float, list] = {}
        found = []
        for sign in (-1.0, 1.0):
            arms[sign], f, amp_max = self.arm(start_pt, sign, amp_max)
            found += f
        points = arms.get(-1.0, [])[::-1] + [start] + arms.get(1.0, [])
        bifs, doubled = [], []
        for kind, pt in found:
            rec = self.record(pt.X, pt.M)
            bifs.append(OrbitBifurcation(kind=kind, v=float(rec["v"]),
                                         amplitude=rec["amplitude"], period=float(rec["period"]),
                                         state=rec["state"], multipliers=rec["mu"]))
            if kind == "period-doubling" and self.doublings > 0:
                d = self.doubled(pt)
                if d is not None:
                    doubled.append(d)
        bifs.sort(key=lambda b: b.v)
        folds = [b for b in bifs if b.kind == "fold"]
        v = np.array([q["v"] for q in points])
        fold_v = np.array([b.v for b in folds])
        return OrbitBranch(
            v=v, amplitude=np.array([q["amplitude"] for q in points]),
            period=np.array([q["period"] for q in points]),
            multipliers=np.array([q["mu"] for q in points]),
            stable=np.array([q["stable"] for q in points]),
            states=np.array([q["state"] for q in points]),
            fold_v=fold_v, fold_amplitude=np.array([b.amplitude for b in folds]),
            linear_critical_speed=float(linear_critical_speed(cont.p)),
            nonlinear_critical_speed=float(min(v.min(), fold_v.min() if len(fold_v) else np.inf)),
            model=cont.model, params=cont.p,
            bifurcations=tuple(b for b in bifs if b.kind != "fold"), doubled=tuple(doubled))

    def doubled(self, pd: _Point, eps: float = 0.005) -> Optional[OrbitBranch]:
        """Switches at a period doubling onto the cycles of twice the period
        and follows them; None where no doubled cycle is found."""
        cont = self.cont
        x = pd.X * cont.D
        mu, V = np.linalg.eig(pd.M)
        w = np.real(V[:, int(np.argmin(np.abs(mu + 1.0)))])
        pv = dataclasses.replace(cont.p, v=float(x[5]))
        f0 = creep_rhs(pv, x[:4], cont.model)
        w = w - w[2] / f0[2] * f0        # along the flow back onto the section
        D2 = cont.D.copy()
        D2[4] *= 2.0
        cont2 = ShootingContinuation(cont.p, cont.model, D2, cont.tol)
        tw = np.r_[w / D2[:4], 0.0, 0.0]
        tw /= np.linalg.norm(tw)
        x2 = x.copy()
        x2[4] *= 2.0         # the cycle twice round: the doubled cycle's guess
        got = cont2.correct(x2 / D2 + eps * tw, tw)
        if got is None:
            return None
        X2, A2, M2, _, _ = got
        tracer = _Tracer(cont2, self.step, self.max_points, self.v_lo, self.v_hi,
                         self.doublings - 1, halves=True)
        if tracer.record(X2, M2)["gap"] < 1e-3:
            return None      # Newton went back to the single cycle
        # towards the single cycle the arm stops a quarter of the way from
        # the switch: through it lie the same cycles again, started half a
        # period later (-w)
        tracer.guard = (tw, x2 / D2, 0.25 * eps)
        return tracer.branch(X2, A2, M2)


def hunting_branch(p: Any, speeds: Any = None, *, model: str = "tanh",
                   step: float = 0.01) -> OrbitBranch:
    """The hunting branch of a wheelset, continued in speed.

    The limit cycle is found just above the linear critical speed.

    The cycle is found by a simulation at ``1.06 v_crit`` from a 1 mm
    disturbance, settled for 40 s, then polished by :func:`creep_orbit`
    and continued by :func:`continue_orbits` over ``speeds`` (default
    ``[0.85, 1.25] v_crit``) [m/s].  Raises :class:`OrbitError` if the
    disturbance dies out there (no cycle above ``v_crit``) or the linear
    model is stable at all speeds.

    Parameters
    ----------
    p : Wheelset
        The physical parameters (``v`` is not used).
    speeds : array_like, optional
        The range of speeds [m/s] (default ``[0.85, 1.25] v_crit``).
    model : {"tanh", "linear"}
        The creep law.
    step : float
        The continuation's arclength step, as for :func:`continue_orbits`.

    Returns
    -------
    OrbitBranch
        The hunting branch.

    Raises
    ------
    OrbitError
        If no cycle is found above the critical speed.

    Examples
    --------
    >>> import wheelset as ws
    >>> br = ws.hunting_branch(ws.Wheelset.default())
    >>> round(br.linear_critical_speed, 2), round(br.nonlinear_critical_speed, 2)   # m/s
    (56.7, 55.76)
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
