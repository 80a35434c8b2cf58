"""Long-time dynamics: Poincare sections and Lyapunov exponents.

The section is ``dy/dt = 0`` passed from above (a lateral maximum of the
wheelset, one point a cycle), on eqs (1)-(4) with the tanh (3) or linear (4)
creep law and the flange of docs/model.md section 9.  The C core integrates with
the stiff integrator of :func:`wheelset.simulate_creep` and locates each
crossing on the dense output of its step (``ws_creep_section``), so the points
keep the integrator's accuracy without sampling.
"""
from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from . import _args, _core
from .params import Normalized
from .orbit_types import OrbitError
from .simulate import EventKind, Mode, SimulationError, failure_reason, simulate
from .stability import linear_eigenvalues


def poincare_section(p: Any, s0: Any, t_end: float, *, model: Optional[str] = None,
                     t_transient: float = 0.0, rtol: Optional[float] = None,
                     atol: Optional[float] = None, max_points: int = 1_000_000,
                     max_steps: int = 100_000_000, return_times: bool = False) -> Any:
    """The Poincare section ``dy/dt = 0`` from above of the trajectory from ``s0``.

    Smooth creep models (``p`` a :class:`~wheelset.Wheelset`): eqs (1)-(4),
    ``s0 = (y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s], time [s].
    Coulomb model (``p`` a :class:`~wheelset.Normalized`): eqs (6)-(7) by the
    event-driven simulator of :func:`wheelset.simulate` (its STICK, SLIP and
    CROSS semantics), ``s0 = z0 = (u_x, u_y, x, y)`` normalised, where
    ``dy/dt = u_y + lam omega x`` (eq 6; ``lam omega x`` while rolling), in
    the normalised time.  Either way each crossing is located in C on the
    dense output of the step that holds it (Illinois on 16 sub-intervals),
    and a rolling phase's crossings are the exact maxima of eq (7).

    Parameters
    ----------
    p : Wheelset or Normalized
        The model's parameters (``Normalized``: the Coulomb model).
    s0 : array_like, shape ``(4,)``
        The start.
    t_end : float
        The end of the integration [s] (normalised time for the Coulomb model).
    model : {"tanh", "linear", "coulomb"}, optional
        The creep law: eq (3) or (4) for a ``Wheelset`` (default ``"tanh"``);
        ``"coulomb"`` (the default and only choice) for ``Normalized``.
    t_transient : float
        Crossings before this time are left out.
    rtol, atol : float, optional
        The integrator's tolerances (defaults 1e-10 and 1e-13, as for
        :func:`wheelset.simulate_creep`; 1e-10 and 1e-12 for the Coulomb
        model, as :func:`wheelset.simulate`).
    max_points : int
        The integration stops after this many section points.
    max_steps : int
        The integrator's cap; reaching it raises :class:`SimulationError`.
    return_times : bool
        Also return the crossing times.

    Returns
    -------
    ndarray, shape ``(n, 4)``
        The states where ``dy/dt`` passes 0 from above (``y`` there is the
        lateral maximum of that cycle), in time order; with ``return_times``
        the pair ``(t, states)``.

    Raises
    ------
    SimulationError
        If the integration fails.

    Examples
    --------
    >>> import dataclasses
    >>> import wheelset as ws
    >>> p = dataclasses.replace(ws.Wheelset.default(), v=60.0)
    >>> orb = ws.periodic_orbit(p, [0.005, 0.0, 0.0, 0.0])
    >>> pts = ws.poincare_section(p, orb.state0, 3.0, t_transient=1.0)
    >>> pts.shape[1], bool(abs(pts[:, 0] - orb.amplitude).max() < 1e-6)   # one point, repeated
    (4, True)
    """
    model = _args.model_of(p, model, geometry=True)
    coulomb = model == "coulomb"
    code = None if coulomb else _args.CREEP_MODELS[model]
    s = _args.state(s0, "s0")
    t_end, t_tr = _args.window(t_end, t_transient)
    rtol, atol = _args.tolerances(1e-10 if rtol is None else rtol,
                                  (1e-12 if coulomb else 1e-13) if atol is None else atol)
    max_points = _args.positive_int(max_points, "max_points")
    max_steps = _args.positive_int(max_steps, "max_steps")
    if coulomb:
        # events are bounded by the steps; the sample cap is the point cap
        r = _core.simulate(_args.normalized_vector(p), s, t_end, None, rtol, atol,
                           _args.MAX_COUNT, max_steps, 1e-6, True, max_points, t_tr)
        points = r["z"]
        if r["status"] == _core.EMAXSAMPLES:   # max_points reached: the stop asked for
            r["status"] = _core.OK
    else:
        r = _core.creep_section(_args.core_args(p), s, t_end, t_tr, code, rtol, atol,
                                max_steps, max_points)
        points = r["s"]
    if r["status"] != _core.OK:
        raise SimulationError(f"poincare_section stopped at t = {r['fail_t']:.17g}: "
                              f"{failure_reason(r['status'])}", r["fail_t"],
                              points[-1] if len(points) else s, r["status"], None)
    return (r["t"], points) if return_times else points


def _spectrum(times: np.ndarray, running: np.ndarray, t0: float, extra: int = 0,
              return_history: bool = False, rank: Optional[int] = None) -> Any:
    """The exponents from the core's running means (a row after each averaged
    tangent map, at ``times`` since ``t0``), descending, padded with ``extra``
    times -inf (and -inf beyond ``rank``, where the tangent maps have that
    rank); with the history ``(t0 + times, running)``."""
    running = np.hstack([running, np.full((len(running), extra), -np.inf)])
    order = np.argsort(-running[-1], kind="stable")
    running = running[:, order]
    if rank is not None:
        running[:, rank:] = -np.inf
    lam = running[-1]
    if return_history:
        return lam, t0 + np.asarray(times), running
    return lam


#: The most QR renormalisations one call of lyapunov_exponents makes (t_end / tau).
MAX_RENORMALIZATIONS = 10_000_000


def lyapunov_exponents(p: Any, s0: Any, t_end: float, *, model: Optional[str] = None,
                       t_transient: float = 0.0, tau: Optional[float] = None,
                       rtol: Optional[float] = None, atol: Optional[float] = None,
                       episodes: int = 8, return_history: bool = False) -> Any:
    """The Lyapunov spectrum from ``s0``: the smooth creep models or the Coulomb model.

    Smooth creep models (``p`` a :class:`~wheelset.Wheelset`, ``model``
    ``"tanh"``, the default, or ``"linear"``; ``s0`` physical, times [s]):
    the trajectory and its variational equations ``dPhi/dt = J(s) Phi`` (the
    analytic Jacobian; with a flange the one-sided Jacobians, no saltation:
    the field is continuous) are integrated in C over intervals of length
    ``tau`` [s] (default: a quarter of the linear model's period at ``p.v``,
    adjusted so that whole intervals fill ``[t_transient, t_end]``); after
    each, the propagated basis is re-orthonormalised by QR (Benettin et al.),
    and the exponents are the time averages of ``log |R_ii|`` over
    ``[t_transient, t_end]`` [s].  During the transient the basis is
    propagated and re-orthonormalised too, so it is aligned when the
    averaging starts.  Checks: on a stable cycle they are ``log |mu_i| / T``
    of the Floquet multipliers (averaging over whole periods), at the
    equilibrium the real parts of the eigenvalues, and their sum is the time
    average of the divergence ``trace J``.

    Coulomb model (``p`` a :class:`~wheelset.Normalized`, ``s0 = z0``
    normalised, normalised time; ``model`` omitted or ``"coulomb"``).  A
    trajectory that sticks collapses onto the rolling set Sigma (dimension 2)
    in finite time, so two exponents are ``-inf``; the other two are those
    of the tangent map within Sigma from one STICK to the next, assembled in
    C as for :func:`wheelset.periodic_orbit`'s slip-roll cycles: the exact
    rolling flow (7), the saltation at SLIP, the slipping phase's
    variational equations (6), the rank drop at STICK.  The averaging runs
    from the first STICK after ``t_transient`` over whole episodes (QR after
    every ``episodes`` of them) to the last STICK before ``t_end``; the run
    of episodes just before ``t_transient`` aligns the basis first.  One
    exponent is the flow direction's 0, the other the mean of
    ``log |P'(l)|`` of the stick-level map per unit time.  A trajectory that
    rolls on through the window (inside ``A_max``): exactly ``(0, 0, -inf,
    -inf)`` (eq 7 is a rotation).  One that slips through the whole window
    without an event: the 4 exponents of eq (6)'s variational equations
    (intervals ``tau``, default a quarter of ``2 pi / max(omega, alpha_x,
    alpha_y)``).  One that crosses Sigma again and again (CROSS events
    only, large ``eta``): the slipping phases' variational equations from
    just after each CROSS to just before the next (1e-6 of the phase away),
    joined by the saltation through Sigma, which keeps the rolling
    coordinates and the radial creep perturbation's shift of the crossing
    time (``dt_c = -(f . du) / udot``, ``dz' = -(dz'/dt) dt_c``) and drops the
    angular one (the arrival direction is slaved): rank 3, one exponent
    ``-inf``; the crossings just before ``t_transient`` align the basis.
    Windows with both STICK and CROSS events, or with transitions but fewer
    than two STICKs (or three CROSSes), raise ``ValueError``.

    Returns the 4 exponents [1/s] (Coulomb: per unit normalised time),
    descending; with ``return_history`` also ``(t, running)``: the running
    averages after each interval (episode group), whose spread over the last
    half is a convergence estimate.  ``rtol``/``atol`` default to 1e-10 and
    1e-13 (Coulomb: 1e-11 and 1e-13, the slip-roll cycles' tolerances).

    Parameters
    ----------
    p : Wheelset or Normalized
        The model's parameters (``Normalized``: the Coulomb model).
    s0 : array_like, shape ``(4,)``
        The start: physical, or normalised ``z0`` for the Coulomb model.
    t_end : float
        The end of the averaging [s].
    model : {"tanh", "linear", "coulomb"}, optional
        The creep law (default ``"tanh"``, or ``"coulomb"`` for ``Normalized``).
    t_transient : float
        The averaging starts here [s].
    tau : float, optional
        The interval between QR steps [s].
    rtol, atol : float, optional
        The integrators' tolerances.
    episodes : int
        Coulomb model: slip-roll episodes between QR steps.
    return_history : bool
        Also return the running averages.

    Returns
    -------
    ndarray, shape ``(4,)``
        The exponents [1/s], descending; with ``return_history`` the triple
        ``(exponents, t, running)``.

    Examples
    --------
    >>> import dataclasses
    >>> import wheelset as ws
    >>> p = dataclasses.replace(ws.Wheelset.default(), v=60.0)
    >>> orb = ws.periodic_orbit(p, [0.005, 0.0, 0.0, 0.0])
    >>> lam = ws.lyapunov_exponents(p, orb.state0, 5.0, t_transient=1.0)   # 1/s
    >>> bool(abs(lam[0]) < 0.01), bool(lam[1] < 0)        # a stable cycle: 0, then negative
    (True, True)
    """
    model = _args.model_of(p, model, geometry=True)
    coulomb = model == "coulomb"
    code = None if coulomb else _args.CREEP_MODELS[model]
    s = _args.state(s0, "s0")
    t_end, t_tr = _args.window(t_end, t_transient, open_end=True)
    rtol, atol = _args.tolerances((1e-11 if coulomb else 1e-10) if rtol is None else rtol,
                                  1e-13 if atol is None else atol)
    episodes = _args.positive_int(episodes, "episodes")
    if tau is not None:
        tau = _args.positive_float(tau, "tau")
        n_qr = t_end / tau
        if not n_qr <= MAX_RENORMALIZATIONS:
            raise ValueError(f"tau must be at least t_end / {MAX_RENORMALIZATIONS:g} "
                             f"(one QR step each tau [s]): tau = {tau!r} asks for {n_qr:.3g}")
    if coulomb:
        return _coulomb_exponents(p, s, t_end, t_tr, tau, rtol, atol, episodes, return_history)
    if tau is None:
        w = float(np.max(np.abs(linear_eigenvalues(p, [p.v])[0].imag)))
        tau = 0.25 * 2.0 * math.pi / w if w > 0 else 0.01 * (t_end - t_tr)
    n_tr = int(math.ceil(t_tr / tau)) if t_tr > 0 else 0
    n_avg = max(1, int(math.ceil((t_end - t_tr) / tau)))
    # the intervals, their tangent maps and the QR steps: one call into C
    r = _core.creep_lyapunov(_args.core_args(p), s, code, t_tr, t_end, n_tr, n_avg, rtol, atol,
                             100_000_000, bool(return_history))
    if r["status"] != _core.OK:
        raise SimulationError(f"lyapunov_exponents: the flow failed near t = "
                              f"{r['fail_t']:.6g} s: {failure_reason(r['status'])}",
                              r["fail_t"], np.array(r["fail_s"]), r["status"], None)
    lam = np.asarray(r["sums"]) / (t_end - t_tr)
    order = np.argsort(-lam, kind="stable")
    if return_history:
        dt = (t_end - t_tr) / n_avg
        times = t_tr + dt * np.arange(1, n_avg + 1)
        return lam[order], times, r["running"][:, order]
    return lam[order]


def _coulomb_exponents(q: Normalized, z0: np.ndarray, t_end: float, t_tr: float,
                       tau: Optional[float], rtol: float, atol: float, episodes: int,
                       return_history: bool) -> Any:
    """The Coulomb model's spectrum (see :func:`lyapunov_exponents`)."""
    tr = simulate(q, z0, t_end, t_eval=[t_tr], rtol=rtol, atol=atol,
                  max_events=_args.MAX_COUNT, max_steps=100_000_000)
    model = tr.events[tr.events["kind"] <= EventKind.CROSS]
    first = int(np.searchsorted(model["t"], t_tr))     # the window's first event
    ev = model[first:]

    def before(kinds: tuple) -> np.ndarray:
        """The run of such transitions just before the window: where the
        basis aligns before the averaging starts."""
        j = first
        while j > 0 and model[j - 1]["kind"] in kinds:
            j -= 1
        return model[j:first]

    crosses = ev["kind"] == EventKind.CROSS
    if np.any(crosses):
        if not np.all(crosses):
            raise ValueError("between t_transient and t_end the trajectory both crosses "
                             "Sigma and sticks: only one kind of transition at a time is "
                             "supported (lengthen t_transient)")
        pre = before((EventKind.CROSS,))
        return _crossing_exponents(q, z0, np.r_[pre["t"], ev["t"]], len(pre), t_end, rtol,
                                   atol, return_history)
    sticks = ev[ev["kind"] == EventKind.STICK]
    if len(ev) == 0 or (len(sticks) == 1 and ev[-1]["kind"] == EventKind.STICK):
        if len(ev) or tr.mode[0] == Mode.ROLL:
            # rolling through the window: eq (7) is a rotation within Sigma
            dt = t_end - max(t_tr, ev[-1]["t"] if len(ev) else t_tr)
            return _spectrum(np.array([dt]), np.zeros((1, 2)), t_end - dt, 2, return_history)
        return _slipping_exponents(q, tr.z[0], t_tr, t_end, tau, rtol, atol, return_history)
    if len(sticks) < 2:
        raise ValueError("between t_transient and t_end the trajectory has transitions but "
                         "fewer than two STICK events: lengthen the window")
    pre = before((EventKind.STICK, EventKind.SLIP))
    pre = pre[pre["kind"] == EventKind.STICK]
    return _sticking_exponents(q, np.concatenate([pre, sticks]), len(pre), episodes, tr,
                               return_history)


def _sticking_exponents(q: Normalized, sticks: np.ndarray, n_align: int, episodes: int,
                        tr: Any, return_history: bool) -> Any:
    """Episodes from STICK to STICK (the first ``n_align`` only aligning
    the basis), their tangent maps from the core, with QR."""
    # the episodes' tangent maps from the core with QR (ws_stick_lyapunov): the
    # first vector along the rolling flow (7), which the episodes map onto
    # itself (X f(B_k) = f(B_k+1)): its exponent is 0 up to
    # log(|f(B_n)| / |f(B_0)|) / t, the other the rest of log |det X| / t
    B = np.array([sticks[0]["x"], sticks[0]["y"]])
    r = _core.stick_lyapunov(q.values(), np.ascontiguousarray(sticks["t"]), float(B[0]),
                             float(B[1]), n_align, episodes)
    if r["status"] != _core.OK:
        raise OrbitError("lyapunov_exponents: an episode is not a plain slip-roll cycle or its "
                         f"monodromy failed: {failure_reason(r['status'])}")
    if not len(r["times"]):
        raise SimulationError("lyapunov_exponents: the episodes did not repeat the "
                              "simulation's STICK events", float(sticks[0]["t"]), B,
                              _core.ECYCLE, tr)
    return _spectrum(r["times"], r["running"], float(sticks[n_align]["t"]), 2, return_history)


def _crossing_exponents(q: Normalized, z0: np.ndarray, t_cross: np.ndarray, n_align: int,
                        t_end: float, rtol: float, atol: float, return_history: bool) -> Any:
    """Slip phases from CROSS to CROSS, joined by the saltation through
    Sigma (the first ``n_align`` phases only aligning the basis)."""
    if len(t_cross) - n_align < 3:
        raise ValueError("between t_transient and t_end the trajectory crosses Sigma fewer "
                         "than three times: lengthen the window")
    gap = 1e-6 * np.diff(t_cross)
    t_after, t_before = t_cross[:-1] + gap, t_cross[1:] - gap
    z_after = simulate(q, z0, t_end, t_eval=t_after, rtol=rtol, atol=atol,
                       max_events=_args.MAX_COUNT, max_steps=100_000_000).z
    # the slipping phases, the saltation through each CROSS and the QR steps
    # in C (ws_cross_lyapunov; the basis' first vector along the flow, which
    # the crossings map onto itself)
    r = _core.cross_lyapunov(q.values(), np.ascontiguousarray(z_after), t_after, t_before[:-1],
                             n_align, rtol, atol)
    if r["status"] != _core.OK:
        k = int(r["fail_k"])
        raise SimulationError(f"lyapunov_exponents: the slipping flow failed after the "
                              f"CROSS at t = {t_cross[k]:.6g}: "
                              f"{failure_reason(r['status'])}", float(t_cross[k]),
                              z_after[k], r["status"], None)
    # each saltation has rank 3: the smallest exponent is -inf (the QR
    # factor's last entry is rounding, e^-25 an interval and below)
    return _spectrum(r["times"], r["running"], float(t_after[n_align]), 0, return_history,
                     rank=3)


def _slipping_exponents(q: Normalized, z: np.ndarray, t_tr: float, t_end: float,
                        tau: Optional[float], rtol: float, atol: float,
                        return_history: bool) -> Any:
    """Slipping through [t_tr, t_end] without an event: eq (6)'s variational
    equations in intervals, with QR."""
    if tau is None:
        tau = 0.25 * 2.0 * math.pi / max(q.omega, q.alpha_x, q.alpha_y)
    n = max(1, int(math.ceil((t_end - t_tr) / tau)))
    dt = (t_end - t_tr) / n
    # the intervals' variational equations and QR steps in C (ws_slip_lyapunov)
    r = _core.slip_lyapunov(q.values(), z, n, dt, rtol, atol)
    if r["status"] != _core.OK:
        k = int(r["fail_k"])
        raise SimulationError(f"lyapunov_exponents: the slipping flow failed near t = "
                              f"{t_tr + k * dt:.6g}: {failure_reason(r['status'])}",
                              t_tr + k * dt, np.array(r["fail_z"]), r["status"], None)
    return _spectrum(r["times"], r["running"], t_tr, 0, return_history)


__all__ = ["poincare_section", "lyapunov_exponents"]
