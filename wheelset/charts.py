"""Stability charts: the critical speeds against a second parameter.

Railway engineers read hunting off a chart of the critical speeds against a
design parameter (conicity ``h``, friction ``C``, suspension stiffness
``s_y``, ...).  Both curves of such a chart are continued here, not found
afresh at each parameter value:

* the **Hopf curve** ``v_H(param)``, where the centred equilibrium of
  eqs (1)-(4) loses stability: Newton's method on the Hopf system
  ``(A(v) - i omega) q = 0`` with a tangent predictor in the parameter, in
  C (``ws_hopf_curve``); its first Lyapunov coefficient ``l1`` at each point,
  and the generalised Hopf (Bautin) points where ``l1`` changes sign
  (``ws_hopf_bautin``);
* the **fold curve** of the hunting cycles (the nonlinear critical speed),
  see :func:`fold_curve`;
* for the Coulomb model, the **grazing curve** of the slip-roll cycles, see
  :func:`grazing_curve`.

:func:`wheelset.study.stability_chart` puts them into an ``xarray.Dataset``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np

from . import _core
from ._args import (CREEP_MODELS, creep_model, field_name, field_values, normalized,
                    positive_float, wheelset)
from .creep_orbits import hunting_branch, sample_orbit
from .orbit_types import OrbitError, sampled_amplitude
from .analysis import crossover_frequencies
from .params import NORM_INDEX, PHYS_INDEX, Normalized, Wheelset
from .stability import hopf_solve, linear_critical_speed, linear_eigenvalues

#: The Wheelset fields a chart can run over (every one but the speed).
CHART_FIELDS = tuple(f.name for f in dataclasses.fields(Wheelset) if f.name != "v")


def chart_param(param: Any) -> str:
    """Check a chart's parameter name (a Wheelset field other than ``v``)."""
    return field_name(param, CHART_FIELDS, "Wheelset", "the speed v")


def chart_values(p: Wheelset, param: str, values: Any) -> np.ndarray:
    """The parameter values as a 1-D float array, each a valid ``param``."""
    return field_values(p, param, values)


def _is_first_instability(p: Wheelset, param: str, x: float, v_h: float) -> bool:
    """No eigenvalue of the linear model crosses into the right half plane
    below ``v_h`` (on a 400-point logarithmic grid from 0.01 m/s): the
    continued Hopf point is still the linear critical speed."""
    if not v_h > 0.0101:
        return True
    grid = np.geomspace(0.01, v_h * (1.0 - 1e-7), 400)
    growth = linear_eigenvalues(dataclasses.replace(p, **{param: x}), grid)[:, 0].real
    return bool(np.all(growth < 0.0))


@dataclass(frozen=True)
class HopfCurve:
    """The Hopf curve ``v_H(param)`` of a wheelset (the linear critical speed).

    Attributes
    ----------
    param : str
        The Wheelset field varied.
    values : ndarray (n,)
        Its values, in the caller's order [the field's unit].
    v, frequency, l1 : ndarray (n,)
        The linear critical speed [m/s], the Hopf frequency [rad/s] and the
        first Lyapunov coefficient of ``model`` there (> 0 subcritical);
        ``nan`` where the equilibrium is stable up to ``v_max``.
    continued : ndarray (n,) bool
        True where the point came from the continuation, False where it was
        found afresh (the start, after a failed step, or where another mode
        became the first to lose stability).
    bautin : ndarray (k, 3)
        The generalised Hopf points ``(param value, v [m/s], omega [rad/s])``
        where ``l1 = 0`` between neighbouring values.
    model : str
    params : Wheelset
    """

    param: str
    values: np.ndarray
    v: np.ndarray
    frequency: np.ndarray
    l1: np.ndarray
    continued: np.ndarray
    bautin: np.ndarray
    model: str
    params: Wheelset


def hopf_curve(p: Any, param: Any, values: Any, *, model: str = "tanh",
               v_max: float = 1e4) -> HopfCurve:
    """Continue the Hopf point of ``p`` in ``(v, param)`` over ``values``.

    The start is :func:`wheelset.hopf_point` at the value nearest ``p``'s own;
    from there the Hopf system (eigenvalue ``i omega`` of ``A(v)``, docs/model.md
    section 7) is continued in C through the sorted values in both
    directions, by the tangent predictor and Newton's method.  Each point is
    checked to be the *first* loss of stability (no other eigenvalue
    unstable at a lower speed); where it is not, or where a step fails, the
    point is found afresh from the eigenvalues and the continuation goes on
    from there.  Between neighbours with opposite signs of ``l1`` (on one
    continued piece) the Bautin point is located to adjacent doubles.

    Parameters
    ----------
    p : Wheelset
        The physical parameters; ``v`` is the start's guess.
    param : str
        A field of :class:`~wheelset.Wheelset` other than ``v``.
    values : array_like
        The parameter's values [its SI unit].
    model : {"tanh", "linear"}
        The creep law whose ``l1`` is computed.
    v_max : float
        The highest speed searched for a fresh start [m/s].

    Returns
    -------
    HopfCurve
        The Hopf speed, frequency and ``l1`` over ``values``, the Bautin points.
    """
    wheelset(p)
    param = chart_param(param)
    vals = chart_values(p, param, values)
    model = creep_model(model)
    v_max = positive_float(v_max, "v_max")
    field = PHYS_INDEX[param]
    code = CREEP_MODELS[model]
    n = len(vals)
    out = {k: np.full(n, np.nan) for k in ("v", "omega", "l1")}
    q = np.full((n, 4), np.nan, complex)
    continued = np.zeros(n, bool)
    order = np.argsort(vals, kind="stable")
    start = int(np.argmin(np.abs(vals[order] - getattr(p, param))))

    def fresh(i: int) -> Optional[dict]:
        try:
            return hopf_solve(dataclasses.replace(p, **{param: float(vals[i])}), model, v_max)
        except ValueError:
            return None

    def put(i: int, r: dict, j: Optional[int] = None) -> None:
        for k in out:
            out[k][i] = r[k][j] if j is not None else r[k]
        q[i] = r["q"][j] if j is not None else r["q"]

    piece = np.full(n, -1)   # points continued from one start share its number
    first: dict = {}
    for side in (order[start::-1], order[start:]):
        side = list(side)
        k = 0
        while k < len(side):
            i = side[k]
            k += 1
            r0 = first.get(i) or fresh(i)
            if r0 is None:
                continue
            if i not in first:
                first[i] = r0
                piece[i] = len(first)
            put(i, r0)
            rest = side[k:]
            if not rest:
                break
            pi = dataclasses.replace(p, **{param: float(vals[i])})
            r = _core.hopf_curve(pi.values(), code, field, vals[rest], r0["v"], r0["omega"],
                                 r0["q"].real.copy(), r0["q"].imag.copy())
            for j, idx in enumerate(rest):
                if r["status"][j] != _core.OK or not _is_first_instability(
                        p, param, float(vals[idx]), float(r["v"][j])):
                    break
                put(idx, r, j)
                continued[idx] = True
                piece[idx] = piece[i]
                k += 1
    bautin = []
    for a, b in zip(order[:-1], order[1:]):
        if piece[a] < 0 or piece[a] != piece[b] or not out["l1"][a] * out["l1"][b] < 0:
            continue
        pa = dataclasses.replace(p, **{param: float(vals[a])})
        r = _core.hopf_bautin(pa.values(), code, field, float(vals[a]), float(vals[b]),
                              (out["v"][a], out["omega"][a], q[a].real.copy(), q[a].imag.copy()),
                              (out["v"][b], out["omega"][b], q[b].real.copy(), q[b].imag.copy()))
        bautin.append((r["par"], r["v"], r["omega"]))
    return HopfCurve(param=param, values=vals, v=out["v"], frequency=out["omega"],
                     l1=out["l1"], continued=continued,
                     bautin=np.array(bautin, float).reshape(-1, 3), model=model, params=p)


# ---- the fold of cycles in a second parameter --------------------------------

@dataclass(frozen=True)
class FoldCurve:
    """The fold of the hunting cycles against a parameter.

    The fold is the nonlinear critical speed of a subcritical Hopf
    bifurcation.

    Attributes
    ----------
    param : str
    values : ndarray (n,)
    v : ndarray (n,)
        The speed of the fold [m/s]; ``nan`` where none was found (where the
        Hopf point is supercritical there is none near it).
    amplitude, period : ndarray (n,)
        The fold cycle's largest ``|y|`` [m] and period [s].
    kind : ndarray (n,) of str
        ``"fold"`` (a smooth turning point of the branch), ``"grazing"``
        (with a flange: the branch turns where its cycle first touches
        ``|y| = delta``) or ``""``.
    continued : ndarray (n,) bool
        False where the point started a continuation (found by
        :func:`wheelset.hunting_branch`).
    v_free, amplitude_free : ndarray (n,)
        The fold of the branch without the flange (the same as ``v``,
        ``amplitude`` for a wheelset without one).
    model : str
    params : Wheelset
    """

    param: str
    values: np.ndarray
    v: np.ndarray
    amplitude: np.ndarray
    period: np.ndarray
    kind: np.ndarray
    continued: np.ndarray
    v_free: np.ndarray
    amplitude_free: np.ndarray
    model: str
    params: Wheelset


def _branch_start(p: Wheelset, model: str):
    """The flangeless hunting branch at p over [0.3, 1.05] v_crit, or None: the
    starts need its unstable part and its points round the fold (of a
    subcritical Hopf point, below v_crit), not the stable cycles above it,
    and only as guesses (twice the default step: half the points)."""
    v_crit = linear_critical_speed(p, model=model)
    if not math.isfinite(v_crit):
        return None
    try:
        return hunting_branch(p, [0.3 * v_crit, 1.05 * v_crit], model=model, step=0.02)
    except OrbitError:
        return None


def _unknowns(p: Wheelset, model: str, s0: np.ndarray, T: float, v: float):
    """Scales D (the orbit's size, its period, its speed) and X = x / D."""
    t, s = sample_orbit(dataclasses.replace(p, v=v), model, s0, T, 201)
    D = np.concatenate([np.maximum(np.max(np.abs(s), axis=0), 1e-12), [T, v]])
    return D, np.concatenate([s0, [T, v]]) / D


def fold_curve(p: Any, param: Any, values: Any, *, model: str = "tanh",
               hopf: Optional[HopfCurve] = None,
               on_point: Optional[Callable[[], None]] = None) -> FoldCurve:
    """Continue the fold of the hunting cycles of ``p`` in ``(v, param)``.

    At the value nearest ``p``'s own where the Hopf point is subcritical
    (``l1 > 0``, from ``hopf`` or :func:`hopf_curve`), :func:`hunting_branch`
    (without the flange) gives the fold; from there it is continued through
    the values by secant predictors, each fold located along the shooting
    problem's branch (docs/model.md section 7) by a pseudo-arclength corrector
    and a secant iteration on the tangent's ``v`` component (to 1e-10),
    all in one C call per start (``ws_orbit_fold_march``; a step is split
    into 2, 4, 8 pieces where it fails).  Where the continuation fails a new
    start is made at the next subcritical value.

    With a flange (``p.delta`` finite, ``p.k_f > 0``), where the flangeless
    fold cycle is wider than the clearance the unstable branch from the Hopf
    point reaches ``|y| = delta`` first and the flange-limited branch turns
    there; that grazing cycle is continued instead (``kind = "grazing"``).
    ``on_point()`` is called once for each value whose fold is found (a
    progress bar's tick).

    Parameters
    ----------
    p : Wheelset
        The physical parameters.
    param : str
        A field of :class:`~wheelset.Wheelset` other than ``v``.
    values : array_like
        The parameter's values [its SI unit].
    model : {"tanh", "linear"}
        The creep law.
    hopf : HopfCurve, optional
        The Hopf curve over the same values (computed if not given).
    on_point : callable, optional
        Called without arguments after each value.

    Returns
    -------
    FoldCurve
        The fold speed and amplitude over ``values``.
    """
    wheelset(p)
    param = chart_param(param)
    vals = chart_values(p, param, values)
    model = creep_model(model)
    if model != "tanh":
        raise ValueError(f"model: the fold of cycles needs the nonlinear tanh model, got {model!r}")
    if hopf is None:
        hopf = hopf_curve(p, param, vals, model=model)
    elif not (isinstance(hopf, HopfCurve) and hopf.param == param
              and np.array_equal(hopf.values, vals)):
        raise ValueError("hopf must be the HopfCurve of the same param and values")
    n = len(vals)
    out = {k: np.full(n, np.nan) for k in ("v", "amplitude", "period")}
    kind = np.full(n, "", dtype="<U8")
    continued = np.zeros(n, bool)
    flangeless = p.without_flange()
    flange = math.isfinite(p.delta) and p.k_f > 0.0
    order = np.argsort(vals, kind="stable")
    x0 = getattr(p, param)
    branches: dict = {}

    def branch(i: int):
        if i not in branches:
            branches[i] = _branch_start(dataclasses.replace(flangeless, **{param: float(vals[i])}),
                                        model)
        return branches[i]

    seen: set = set()

    def record(i: int, X: np.ndarray, D: np.ndarray, how: str, cont: bool) -> None:
        if on_point is not None and i not in seen:
            seen.add(i)
            on_point()
        x = X * D
        pv = dataclasses.replace(flangeless, **{param: float(vals[i])}, v=float(x[5]))
        t, s = sample_orbit(pv, model, x[:4], x[4], 401)
        out["v"][i], out["period"][i] = x[5], x[4]
        out["amplitude"][i] = sampled_amplitude(t, s)
        kind[i], continued[i] = how, cont

    def run(todo: np.ndarray, starter, how: str) -> None:
        """March from fresh starts (starter(i) -> (D, X) | None, the unknowns of
        a branch point near the sought cycle) until every index in todo (a
        subset of order) is reached or cannot start; the solves and the march
        are one call into C (ws_orbit_fold_march)."""
        code = _core.ORBIT_FOLD if how == "fold" else _core.ORBIT_GRAZING
        left = [int(i) for i in order if i in set(todo.tolist())]
        while left:
            k = int(np.argmin([abs(vals[i] - x0) for i in left]))
            i0 = left[k]
            st = starter(i0)
            r = None if st is None else _core.fold_march(
                flangeless.values(), CREEP_MODELS[model], PHYS_INDEX[param], code,
                p.delta if how == "grazing" else 0.0, vals, np.array(left), k, st[0], st[1],
                1e-10)
            if r is None or not r["reached"][i0]:
                left.remove(i0)
                continue
            for i in left:
                if r["reached"][i]:
                    record(i, r["X"][i], st[0], how, i != i0)
            left = [i for i in left if not r["reached"][i]]

    def fold_start(i: int):
        pi = dataclasses.replace(flangeless, **{param: float(vals[i])})
        br = branch(i)
        if br is None or len(br.fold_v) == 0:
            return None
        f = int(np.argmin(br.fold_v))
        j = int(np.argmin(np.abs(br.amplitude - br.fold_amplitude[f]) +
                          np.abs(br.v - br.fold_v[f]) / br.fold_v[f]))
        return _unknowns(pi, model, br.states[j], br.period[j], br.v[j])

    run(np.nonzero(hopf.l1 > 0)[0], fold_start, "fold")
    v_free, amplitude_free = out["v"].copy(), out["amplitude"].copy()
    if flange:
        # where the fold cycle is wider than the clearance (or none was
        # found), the branch from the Hopf point reaches the flange first
        wide = np.nonzero((hopf.l1 > 0) & ~(out["amplitude"] < p.delta))[0]

        def graze_start(i: int):
            pi = dataclasses.replace(flangeless, **{param: float(vals[i])})
            br = branch(i)
            if br is None:
                return None
            # the unstable part: from the Hopf end (smallest amplitude) to the fold
            j = int(np.argmin(np.abs(br.amplitude - p.delta) +
                              (~(br.v < hopf.v[i])) * 1e9))
            return _unknowns(pi, model, br.states[j], br.period[j], br.v[j])

        for key in out:
            out[key][wide] = np.nan
        kind[wide] = ""
        run(wide, graze_start, "grazing")
    return FoldCurve(param=param, values=vals, v=out["v"], amplitude=out["amplitude"],
                     period=out["period"], kind=kind, continued=continued, v_free=v_free,
                     amplitude_free=amplitude_free, model=model, params=p)


# ---- the grazing bifurcation of the Coulomb model's slip-roll cycles --------

#: The Normalized fields a grazing curve can run over (every one but omega).
GRAZING_FIELDS = tuple(f.name for f in dataclasses.fields(Normalized) if f.name != "omega")
#: The offsets of the stick level above A_max at which the return map is probed
#: (the C core's, ws_grazing_curve).
GRAZING_EPS = _core.GRAZING_EPS


@dataclass(frozen=True)
class GrazingCurve:
    """The grazing bifurcation of the Coulomb model's slip-roll cycles against a parameter.

    Attributes
    ----------
    param : str
        The Normalized field varied.
    values : ndarray (n,)
    omega : ndarray (n,)
        The frequency [rad/s] (normalised) where slip-roll cycles are born
        from the grazing rolling orbit at ``A_max``; ``nan`` where none was
        found.
    cycles_above : ndarray (n,) bool
        True where the cycles exist for ``omega`` above the curve (the return
        map just above ``A_max`` lies above the diagonal there).
    crossover : ndarray (n,)
        The crossover frequency ``omega_I`` of eq (14) at each value, for
        comparison.
    params : Normalized
    """

    param: str
    values: np.ndarray
    omega: np.ndarray
    cycles_above: np.ndarray
    crossover: np.ndarray
    params: Normalized


def grazing_curve(q: Any, param: Any, values: Any, *,
                  omega_guess: Optional[float] = None) -> GrazingCurve:
    """Continue the grazing bifurcation of slip-roll cycles in ``(omega, param)``.

    Slip-roll cycles are born from the rolling orbit of level ``A_max`` (eq
    13) that touches the slip ellipse (12): where the return map of the
    stick levels (:func:`wheelset.stick_level_map`) at the level
    ``A_max (1 + eps)`` changes from below to above the diagonal.  That
    ``omega`` depends linearly on ``eps`` (measured: slope 3.7331 for
    :data:`wheelset.examples.SLIP_ROLL_EXAMPLE`, constant from 1e-4 to 1e-7),
    so it is found by bisection at the two offsets :data:`GRAZING_EPS` and
    extrapolated to ``eps = 0``.  The first value's bracket is searched from
    ``omega_guess`` (default ``q.omega``) by widening steps; the next ones'
    from the previous points' linear extrapolation.

    Parameters
    ----------
    q : Normalized
        The normalised parameters (Table 2).
    param : str
        A field of :class:`~wheelset.Normalized` other than ``omega``.
    values : array_like
        The parameter's values.
    omega_guess : float, optional
        Where the first bracket is searched from [rad/s].

    Returns
    -------
    GrazingCurve
        The grazing ``omega`` over ``values``, with eq (14)'s crossover.
    """
    q = normalized(q)
    param = field_name(param, GRAZING_FIELDS, "Normalized", "omega")
    vals = field_values(q, param, values)
    w0 = q.omega if omega_guess is None else positive_float(omega_guess, "omega_guess")
    cross = np.array([crossover_frequencies(dataclasses.replace(q, **{param: float(x)}))[0]
                      for x in vals])
    # the scans, bisections and the walk over the values: one call into C
    # (ws_grazing_curve, the offsets GRAZING_EPS)
    r = _core.grazing_curve(q.values(), NORM_INDEX[param], vals, w0)
    omega, above = r["omega"], r["above"]
    return GrazingCurve(param=param, values=vals, omega=omega, cycles_above=above,
                        crossover=cross, params=q)


__all__ = ["HopfCurve", "hopf_curve", "FoldCurve", "fold_curve", "GrazingCurve",
           "grazing_curve", "CHART_FIELDS", "GRAZING_FIELDS"]
