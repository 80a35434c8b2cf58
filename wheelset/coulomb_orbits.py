"""Periodic orbits of the Coulomb model: slip-roll cycles and rolling orbits.

A slip-roll cycle alternates a ROLL phase (the exact ellipses of eq (7) inside
the slip ellipse (12)), a SLIP event where the rolling orbit leaves (12), a
slipping phase (eq (6)) and a STICK event back on Sigma.  Rolling conserves
the level ``l = sqrt(lam^2 x^2 + y^2)``, and where a rolling orbit leaves (12)
depends on ``l`` only, so the return map on the STICK events is the
one-dimensional map ``l -> P(l)`` of the stick levels: a cycle is a fixed point
of ``P`` (taken over two STICK events, one on each side of the track).

Its stability comes from the monodromy matrix, assembled along the computed
cycle from

* the slipping phases' variational equations ``dPhi/dt = J Phi`` of eq (6),
  integrated in C (:func:`wheelset._core.slip_variational`) from just after
  the departure (creep speed ``eps_dep``) to just before the arrival
  (``eps_arr``), where the Jacobian's ``1/|u|`` terms would be singular;
* the saltation at STICK, which drops the creep components (the rolling set
  has dimension 2; at ``u = 0`` the lateral and yaw velocities are those of
  rolling, so (x, y) carry over unchanged);
* the exact rolling flow ``R(t)`` of eq (7);
* the saltation at SLIP, an event ``S(x, y) = 0`` of (12) whose two fields
  agree there (the departure is tangential, ``udot* = 0`` on (12)); the time
  shift ``dt = -(grad S . dxy) / (grad S . f_roll)`` of the departure enters
  the slipping phase as the creep perturbation ``-udot dt`` at ``eps_dep``.

The monodromy based at the stick point has the form ``diag(0, 0, X)``:
multipliers ``0, 0`` (the collapse onto Sigma), the trivial ``1`` and the
nontrivial ``mu = P'(l*)``.  The neglected layers contribute ``O(eps)``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from . import _core
from ._args import as_float_array, normalized_vector
from .analysis import amplitude_limits
from .orbits import OrbitError, PeriodicOrbit, _amplitude
from .params import Normalized
from .simulate import EventKind, Mode, SimulationError, simulate

_RTOL, _ATOL = 1e-11, 1e-13

#: A regime-1 parameter set with stable slip-roll cycles for omega above about
#: 4.7 rad/s (found by scanning the stick-level map of random parameter sets;
#: the default wheelset has none, see :func:`stick_level_map`).
EXAMPLE = Normalized(omega=6.648449201807155, lam=3.47694032254505, eta=1.5314835439222663,
                     alpha_x=9.793708086673702, alpha_y=1.4913015955221907,
                     kappa=0.40022546257124236)


def _scale(q: Normalized) -> float:
    """The velocity scale of the simulator's layer (kappa / max rate)."""
    return q.kappa / max(q.omega, q.alpha_x, q.alpha_y)


def _level(q: Normalized, x: float, y: float) -> float:
    return math.sqrt((q.lam * x) ** 2 + y ** 2)


def _rolling_matrix(q: Normalized, t: float) -> np.ndarray:
    """d(x, y)(t) / d(x, y)(0) of eq (7): x' = -(omega/lam) y, y' = lam omega x."""
    c, s = math.cos(q.omega * t), math.sin(q.omega * t)
    return np.array([[c, -s / q.lam], [q.lam * s, c]])


def _grad_slip(q: Normalized, x: float, y: float) -> np.ndarray:
    w2 = q.omega ** 2
    return np.array([2 * (q.alpha_x ** 2 - w2) ** 2 * x,
                     2 * q.eta ** 2 * (q.alpha_y ** 2 - w2) ** 2 * y])


def _f_roll(q: Normalized, x: float, y: float) -> np.ndarray:
    return np.array([-(q.omega / q.lam) * y, q.lam * q.omega * x])


def _run(q: Normalized, z0: np.ndarray, t_end: float, n_stick: int, t_eval: Any = None):
    """Simulate until n_stick STICK events (or t_end); the trajectory."""
    try:
        tr = simulate(q, z0, t_end, t_eval=t_eval, rtol=_RTOL, atol=_ATOL,
                      max_events=4 * n_stick + 8)
    except SimulationError as exc:
        tr = exc.trajectory
    return tr


def _sticks(tr) -> np.ndarray:
    return tr.events[tr.events["kind"] == EventKind.STICK]


def _cycle(q: Normalized, B: np.ndarray, n_stick: int, horizon: float):
    """From the rolling state at B = (x, y), the events of n_stick episodes
    (roll, SLIP, slip, STICK) and the trajectory sampled at every step."""
    z0 = np.array([0.0, 0.0, B[0], B[1]])
    tr = _run(q, z0, horizon, n_stick)
    ev = tr.events
    kinds = ev["kind"]
    st = np.nonzero(kinds == EventKind.STICK)[0]
    if len(st) < n_stick:
        return tr, None
    last = st[n_stick - 1]
    seq = kinds[:last + 1]
    expect = np.tile([EventKind.SLIP, EventKind.STICK], n_stick)
    if len(seq) != len(expect) or not np.all(seq == expect):
        raise OrbitError("the cycle near the guess is not a plain slip-roll cycle "
                         f"(events {[EventKind(k).name for k in seq]}); only cycles of "
                         "alternating SLIP and STICK events are supported")
    return tr, ev[:last + 1]


def _monodromy(q: Normalized, tr, ev, eps_dep: float, eps_arr: float):
    """The 2 x 2 block X of the monodromy at the first stick point of ev
    (which holds n pairs SLIP, STICK from a rolling start), and its period.

    Perturbations (x, y) at the start (rolling) are carried: rolling to the
    SLIP event; the departure map to the state at creep speed eps_dep; the
    variational equations to creep speed eps_arr; STICK; rolling to the next
    SLIP event or, after the last STICK, to the end of the period."""
    t_all, z_all = tr.t, tr.z
    u_all = np.hypot(z_all[:, 0], z_all[:, 1])
    slips = ev[ev["kind"] == EventKind.SLIP]
    sticks = ev[ev["kind"] == EventKind.STICK]
    X = np.eye(2)
    t_roll_start = 0.0          # rolling since this time, from (x, y) = start
    for k in range(len(slips)):
        ts, xe, ye = slips["t"][k], slips["x"][k], slips["y"][k]
        X = _rolling_matrix(q, ts - t_roll_start) @ X
        # departure: the first sample after the SLIP with creep speed >= eps_dep
        after = np.nonzero((t_all > ts) & (u_all >= eps_dep))[0]
        if len(after) == 0 or t_all[after[0]] >= sticks["t"][k]:
            raise OrbitError("the slipping phase is too short to carry the variational "
                             "equations (its creep speed stays below the layer)")
        i1 = after[0]
        z1, t1 = z_all[i1], t_all[i1]
        g = _grad_slip(q, xe, ye)
        fr = _f_roll(q, xe, ye)
        f1 = np.empty(4)
        f1[:] = _core.slipping_rhs(np.array(q.values()), z1)
        # dz(t1) = [-udot(z1) dt_e; R (dxy + f_roll(E) dt_e) - f_xy(z1) dt_e]
        # with dt_e = -(g . dxy) / (g . f_roll) the shift of the exit time and
        # R the rolling flow over t1 - ts (the creep part of d z1 / d exit
        # point is O(eps_dep))
        D = np.zeros((4, 2))
        dte = -g / (g @ fr)
        D[:2, :] = -np.outer(f1[:2], dte)
        R1 = _rolling_matrix(q, t1 - ts)
        D[2:, :] = R1 + np.outer(R1 @ fr - f1[2:], dte)
        z2, Phi, elapsed, _, status = _core.slip_variational(
            q.values(), z1.tolist(), 2.0 * (sticks["t"][k] - t1) + 1.0, eps_arr, _RTOL, _ATOL,
            10_000_000)
        if status != _core.OK:
            raise OrbitError(f"the variational equations of the slip phase failed "
                             f"(status {status})")
        # STICK: the creep components drop out, (x, y) carry over
        X = (Phi @ D)[2:, :] @ X
        t_roll_start = t1 + elapsed
    # rolling on to the last STICK's time, the end of the period
    X = _rolling_matrix(q, sticks["t"][-1] - t_roll_start) @ X
    return X, float(sticks["t"][-1])


def coulomb_orbit(q: Any, z_guess: Any, *, tol: float = 1e-9, max_iter: int = 30,
                  eps_dep: float = 1e-7, eps_arr: float = 1e-8) -> PeriodicOrbit:
    """A periodic orbit of the Coulomb model near ``z_guess``.

    ``z_guess`` is a normalised state ``(u_x, u_y, x, y)``.  If the
    simulator from it never leaves the rolling set, the orbit is the rolling
    ellipse through its first rolling point: period ``2 pi / omega``,
    multipliers ``1, 1, 0, 0`` (the level is conserved; neutral, not
    stable).  Otherwise the orbit is a slip-roll cycle: a fixed point of the
    return map of stick levels over two STICK events, found by Newton's
    method with the map's derivative from the variational equations and
    saltation matrices (see the module's text), to ``tol`` relative in the
    level.  ``eps_dep`` and ``eps_arr`` (relative to the velocity scale
    ``kappa / max(omega, alpha_x, alpha_y)``) bound the layers where the
    variational equations are replaced by the saltation rules.

    ``state0`` is the rolling state at the first STICK event, ``period`` the
    time to the same point again.  Raises :class:`OrbitError` where there is
    no cycle to converge to (for example where the levels creep towards the
    grazing orbit at ``A_max``, whose multiplier is 1).
    """
    if not isinstance(q, Normalized):
        normalized_vector(q)   # the TypeError naming q
    from .orbits import _count, _positive, _state4

    z = _state4(z_guess, "z_guess")

    tol = _positive(tol, "tol")
    max_iter = _count(max_iter, "max_iter")
    eps_dep = _positive(eps_dep, "eps_dep") * _scale(q)
    eps_arr = _positive(eps_arr, "eps_arr") * _scale(q)
    if not q.omega > 0:
        raise OrbitError("omega = 0: the rolling set is at rest, no orbit")
    T_roll = 2.0 * math.pi / q.omega
    horizon = 50.0 * T_roll
    tr = _run(q, z, horizon, 2)
    st = _sticks(tr)
    if len(st) == 0:
        if len(tr.events) == 0 and tr.mode[-1] == Mode.ROLL:
            return _rolling_orbit(q, tr.z[-1, 2:])   # rolling all along
        raise OrbitError("the simulation from z_guess never reaches the rolling set")
    B = np.array([st["x"][0], st["y"][0]])
    after = tr.events[tr.events["t"] > st["t"][0]]
    if len(after) == 0:
        return _rolling_orbit(q, B)
    lev = _level(q, *B)
    for it in range(1, max_iter + 1):
        trc, ev = _cycle(q, B, 2, horizon)
        if ev is None:
            a_max = float(amplitude_limits(q)[2])
            why = (f" (at or below A_max = {a_max:.6g} m: it rolls for ever; near the "
                   "grazing orbit at A_max the return map's derivative tends to 1 and the "
                   "levels creep towards it)") if lev <= a_max * (1 + 1e-9) else ""
            raise OrbitError(f"from the stick level {lev:.6g} m the cycle does not come "
                             f"back to the rolling set twice{why}")
        sticks = ev[ev["kind"] == EventKind.STICK]
        B2 = np.array([sticks["x"][-1], sticks["y"][-1]])
        lev2 = _level(q, *B2)
        X, _ = _monodromy(q, trc, ev, eps_dep, eps_arr)
        # d lev2 / d lev: a radial perturbation of B, measured by the level
        grad2 = np.array([q.lam ** 2 * B2[0], B2[1]]) / lev2
        dP = float(grad2 @ X @ (B / lev))
        gap = lev2 - lev
        if abs(gap) <= tol * lev:
            if np.linalg.norm(B2 - B) <= 10 * tol * lev:
                return _finish(q, B, ev, X, trc, it)
            # the level is that of the cycle, but B (a scaled start) need not
            # lie on it: its own stick point does; one more round from there
            B, lev = B2, lev2
            continue
        if not abs(dP - 1.0) > 1e-12:
            raise OrbitError("the return map's derivative is 1: a grazing or "
                             "degenerate orbit, Newton cannot go on")
        step = -gap / (dP - 1.0)
        step = max(-0.2 * lev, min(0.2 * lev, step))
        lev_new = lev + step
        if not lev_new > 0:
            raise OrbitError("Newton left the positive stick levels")
        B = B2 * (lev_new / lev2)   # on the ray of the cycle's stick point
        lev = lev_new
    raise OrbitError(f"no slip-roll cycle near the guess: Newton did not converge in "
                     f"{max_iter} iterations (last levels {lev:.8g} -> {lev2:.8g} m)")


def _finish(q: Normalized, B: np.ndarray, ev, X: np.ndarray, tr, it: int) -> PeriodicOrbit:
    sticks = ev[ev["kind"] == EventKind.STICK]
    period = float(sticks["t"][-1])
    te = np.linspace(0.0, period, 2001)
    z0 = np.array([0.0, 0.0, B[0], B[1]])
    samp = simulate(q, z0, period, t_eval=te, rtol=_RTOL, atol=_ATOL)
    M = np.zeros((4, 4))
    M[2:, 2:] = X
    mu = np.linalg.eigvals(M).astype(complex)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    others = np.delete(mu, np.argmin(np.abs(mu - 1.0)))
    end = np.array([sticks["x"][-1], sticks["y"][-1]])
    scale = np.max(np.abs(samp.z), axis=0)
    closure = float(np.max(np.abs(end - B) / scale[2:]))
    return PeriodicOrbit(state0=z0, period=period, multipliers=mu,
                         amplitude=_amplitude(samp.t, samp.z[:, 3:]),
                         stable=bool(np.all(np.abs(others) < 1.0)), monodromy=M,
                         closure=closure, iterations=it, model="coulomb", params=q,
                         t=samp.t, s=samp.z)


def _rolling_orbit(q: Normalized, B: np.ndarray) -> PeriodicOrbit:
    T = 2.0 * math.pi / q.omega
    te = np.linspace(0.0, T, 401)
    z0 = np.array([0.0, 0.0, B[0], B[1]])
    samp = simulate(q, z0, T, t_eval=te, rtol=_RTOL, atol=_ATOL)
    M = np.zeros((4, 4))
    M[2:, 2:] = _rolling_matrix(q, T)
    mu = np.linalg.eigvals(M).astype(complex)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    scale = np.max(np.abs(samp.z), axis=0)
    closure = float(np.max(np.abs(samp.z[-1, 2:] - z0[2:]) / scale[2:]))
    # rolling keeps lam^2 x^2 + y^2, so the largest |y| is the level
    return PeriodicOrbit(state0=z0, period=T, multipliers=mu,
                         amplitude=_level(q, B[0], B[1]), stable=False,
                         monodromy=M, closure=closure, iterations=0, model="coulomb",
                         params=q, t=samp.t, s=samp.z)


def stick_level_map(q: Any, levels: Any) -> np.ndarray:
    """The return map of the stick levels over one STICK event.

    For each level ``l`` [m] (of ``sqrt(lam^2 x^2 + y^2)``), the rolling
    orbit from ``(x, y) = (0, l)`` is simulated to its first STICK, whose
    level is the map's argument, and on to the second, its value: returns an
    ``(n, 2)`` array of (argument, value), ``nan`` where the orbit does not
    leave (12) or does not stick again.  A slip-roll cycle is where the two
    agree; the sign of their difference tells whether cycles grow or shrink.
    """
    if not isinstance(q, Normalized):
        normalized_vector(q)
    lv = as_float_array(levels, "levels").astype(np.float64).ravel()
    if not (np.isfinite(lv).all() and np.all(lv > 0)):
        raise ValueError("levels must be finite and positive")
    out = np.full((len(lv), 2), np.nan)
    horizon = 50.0 * 2.0 * math.pi / q.omega if q.omega > 0 else 1.0
    for i, l0 in enumerate(lv):
        tr = _run(q, np.array([0.0, 0.0, 0.0, l0]), horizon, 2)
        st = _sticks(tr)
        if len(st) >= 2:
            out[i] = [_level(q, st["x"][0], st["y"][0]), _level(q, st["x"][1], st["y"][1])]
    return out


@dataclass(frozen=True)
class CoulombFamily:
    """Slip-roll cycles of the Coulomb model against omega (the others fixed).

    Arrays over ``omega`` [rad/s]: ``amplitude`` (largest ``|y|`` [m]),
    ``a_max`` (eq (13)'s ``A_max`` there), ``period``, ``mu`` (the
    nontrivial multiplier), ``trivial`` (the trivial one), ``closure`` and
    ``stable``; ``nan`` / False where no cycle was found (``found``)."""

    omega: np.ndarray
    amplitude: np.ndarray
    a_max: np.ndarray
    period: np.ndarray
    mu: np.ndarray
    trivial: np.ndarray
    closure: np.ndarray
    stable: np.ndarray
    found: np.ndarray


def coulomb_orbit_family(q: Any, omegas: Any, z_guess: Any, *,
                         tol: float = 1e-9) -> CoulombFamily:
    """Follow a slip-roll cycle in ``omega`` (natural continuation).

    ``omegas`` [rad/s] are visited from the one nearest ``q.omega`` outwards
    in both directions, each cycle started from its neighbour's stick point
    (the first from ``z_guess``; where Newton fails the step is halved, up
    to five times); where it still fails the rest of that side is left
    ``nan``.
    """
    if not isinstance(q, Normalized):
        normalized_vector(q)
    om = as_float_array(omegas, "omegas").astype(np.float64).ravel()
    if om.size == 0 or not (np.isfinite(om).all() and np.all(om > 0)):
        raise ValueError("omegas must be finite and positive")
    n = len(om)
    cols = {k: np.full(n, np.nan) for k in ("amplitude", "a_max", "period", "mu", "trivial",
                                             "closure")}
    found = np.zeros(n, bool)
    stable = np.zeros(n, bool)
    order = np.argsort(om)
    start = int(np.argmin(np.abs(om[order] - q.omega)))
    def reach(target: float, guess: np.ndarray, prev: Optional[float]) -> PeriodicOrbit:
        """The cycle at omega = target from the one at prev (state guess),
        halving the step up to 5 times where Newton does not converge."""
        if prev is None:
            first = coulomb_orbit(dataclasses.replace(q, omega=target), guess, tol=tol)
            if first.iterations == 0:
                raise OrbitError(f"a rolling orbit at omega = {target}")
            return first
        steps = 1
        for _ in range(6):
            try:
                o, g, w_prev = None, guess, prev
                for j in range(1, steps + 1):
                    w = prev + (target - prev) * j / steps
                    qw = dataclasses.replace(q, omega=w)
                    # the guess keeps its level relative to A_max, which moves
                    # with omega (below A_max it would roll for ever)
                    ratio = (amplitude_limits(qw)[2] /
                             amplitude_limits(dataclasses.replace(q, omega=w_prev))[2])
                    o = coulomb_orbit(qw, g * ratio, tol=tol)
                    if o.iterations == 0:   # it rolled for ever: no cycle reached
                        raise OrbitError(f"a rolling orbit at omega = {w}")
                    g, w_prev = o.state0, w
                return o
            except OrbitError:
                steps *= 2
        raise OrbitError(f"no cycle reached at omega = {target}")

    for side in (order[start::-1], order[start:]):
        guess = np.asarray(z_guess, dtype=float)
        prev = None
        for i in side:
            qi = dataclasses.replace(q, omega=float(om[i]))
            cols["a_max"][i] = amplitude_limits(qi)[2]
            try:
                o = reach(float(om[i]), guess, prev)
            except OrbitError:
                break
            prev = float(om[i])
            found[i] = True
            stable[i] = o.stable
            mu = o.multipliers
            k1 = int(np.argmin(np.abs(mu - 1.0)))
            rest = np.delete(mu, k1)
            cols["amplitude"][i] = o.amplitude
            cols["period"][i] = o.period
            cols["trivial"][i] = mu[k1].real
            cols["mu"][i] = rest[np.argmax(np.abs(rest))].real
            cols["closure"][i] = o.closure
            guess = o.state0
    return CoulombFamily(omega=om, stable=stable, found=found, **cols)


__all__ = ["EXAMPLE", "coulomb_orbit", "coulomb_orbit_family", "CoulombFamily",
           "stick_level_map"]
