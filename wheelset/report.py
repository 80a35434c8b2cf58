"""The main job: ``python -m wheelset report``, and its composed figures.

Runs on :meth:`Wheelset.default` (or given speeds) with no other input, and
writes the poster's figures as PNG, ``summary.json`` with the key numbers and
a readable table on stdout.  The multi-panel figures (``figure2`` ...) are
composed here from the axes-level plots of :mod:`wheelset.plot`.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import time
from typing import Any, Optional, Sequence, TextIO

import numpy as np

from . import analysis, plot
from .coulomb_orbits import coulomb_orbit_family, stick_level_map
from .charts import chart_data
from .creep_orbits import continue_orbits, creep_orbit, hunting_branch
from .longtime import lyapunov_exponents, poincare_section
from .orbit_types import OrbitError
from .examples import LARGE_ETA_EXAMPLE, REGIME_EXAMPLES, SLIP_ROLL_EXAMPLE, example_points
from .params import Wheelset
from .simulate import EventKind, Mode, coulomb_limit, simulate, simulate_creep
from .stability import linear_critical_speed

REGIME_NAMES = {
    1: "1: alpha_x^2 > eta lam alpha_y^2",
    2: "2: eta lam alpha_y^2 > alpha_x^2 > alpha_y^2",
    3: "3: alpha_y^2 > alpha_x^2",
}


# ---- composed figures (made of wheelset.plot's axes-level plots) ----------
# (matplotlib is imported where a figure is made)

REGIME_LABELS = {
    1: r"$\alpha_x^2 > \eta\lambda\alpha_y^2$",
    2: r"$\eta\lambda\alpha_y^2 > \alpha_x^2 > \alpha_y^2$",
    3: r"$\alpha_y^2 > \alpha_x^2$",
}


def figure4(wheelset: Optional[Wheelset] = None, speeds: Sequence[float] = ()) -> Any:
    """Figure 4 in full: the three regimes (examples) and the given wheelset."""
    import matplotlib.pyplot as plt

    p = Wheelset.default() if wheelset is None else wheelset
    fig, axes = plt.subplots(2, 2, figsize=(11.0, 8.0), constrained_layout=True)
    for k, ax in zip((1, 2, 3), axes.flat):
        plot.amplitude_limit_curves(REGIME_EXAMPLES[k], ax,
                         title=f"regime {k}: {REGIME_LABELS[k]} (example)")
    q = p.normalized()
    r = analysis.regime(q)
    plot.amplitude_limit_curves(q, axes.flat[3], wheelset=p, speeds=tuple(speeds) or (p.v,),
                     title=f"the given wheelset (regime {r})")
    fig.suptitle("Largest amplitude without slip, eq (13)")
    return fig


def figure3(wheelset: Optional[Wheelset] = None, speeds: Sequence[float] = ()) -> Any:
    """Figure 3 for a wheelset at each of ``speeds`` [m/s] (default: its own).

    One panel per speed; when only one speed is given, a second panel at
    1.5 times that speed shows the generic picture, since near a crossover
    frequency (14) the ellipses (8) and (12) are nearly proportional and
    orbits above ``A_max`` leave (12) almost everywhere at once.
    """
    import matplotlib.pyplot as plt

    p = Wheelset.default() if wheelset is None else wheelset
    speeds = list(speeds) or [p.v]
    if len(speeds) == 1:
        speeds.append(1.5 * speeds[0])
    fig, axes = plt.subplots(1, len(speeds), figsize=(5.5 * len(speeds), 5.0),
                             constrained_layout=True, squeeze=False)
    for v, ax in zip(speeds, axes.flat):
        q = dataclasses.replace(p, v=v).normalized()
        plot.rolling_phase_portrait(q, ax)
        ax.set_title(f"v = {v:g} m/s ($\\omega$ = {q.omega:.3g} rad/s)", fontsize=10)
    fig.suptitle("Rolling orbits (8), the slip ellipse (12) and the exits to slipping")
    return fig


def figure2(wheelset: Optional[Wheelset] = None) -> Any:
    """Figure 2 in full: limit directions at two points, and maps of the plane."""
    import matplotlib.pyplot as plt

    p = Wheelset.default() if wheelset is None else wheelset
    q = p.normalized()
    fig, axes = plt.subplots(2, 2, figsize=(11.0, 10.0), constrained_layout=True)
    inside, outside = example_points(q)
    plot.limit_directions_sketch(q, *inside, axes[0, 0])
    axes[0, 0].set_title(f"inside (12): x = {inside[0] * plot.MM:.3g} mm, "
                         f"y = {inside[1] * plot.MM:.3g} mm", fontsize=10)
    plot.limit_directions_sketch(q, *outside, axes[0, 1])
    axes[0, 1].set_title(f"outside (12): x = {outside[0] * plot.MM:.3g} mm, "
                         f"y = {outside[1] * plot.MM:.3g} mm", fontsize=10)
    plot.direction_map(q, axes[1, 0])
    axes[1, 0].set_title(f"the given wheelset at v = {p.v:g} m/s (eta = {q.eta:.3g})",
                         fontsize=10)
    for point, marker, label in ((inside, "o", "point of the top left panel"),
                                 (outside, "s", "point of the top right panel")):
        axes[1, 0].plot(point[0] * plot.MM, point[1] * plot.MM, marker, color="k", ms=5,
                        label=label)
    # the legend with the markers; the four-direction region round the origin (an astroid
    # of about (eta - 1) / eta of the ellipse's size) is drawn enlarged in an inset
    leg = axes[1, 0].get_legend()
    shown = getattr(leg, "legend_handles", None) or leg.legendHandles   # matplotlib < 3.7
    handles = list(shown) + axes[1, 0].get_lines()[-2:]
    axes[1, 0].legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.9)
    zoom = max(2.0 * (q.eta - 1.0) / q.eta, 0.02)
    inset = axes[1, 0].inset_axes([0.03, 0.03, 0.34, 0.34])
    plot.direction_map(q, inset, extent=zoom, n=201)
    inset.get_legend().remove()
    hx, hy = (zoom * np.nanmax(np.abs(e)) * plot.MM for e in analysis.slip_ellipse(q))
    inset.set_xlim(-hx, hx)
    inset.set_ylim(-hy, hy)
    inset.plot(inside[0] * plot.MM, inside[1] * plot.MM, "o", color="k", ms=4)
    inset.set_xlabel("")
    inset.set_ylabel("")
    inset.tick_params(labelsize=6)
    inset.set_title(f"near the origin, enlarged {1.0 / zoom:.3g}x [mm]", fontsize=7)
    plot.direction_map(LARGE_ETA_EXAMPLE, axes[1, 1])
    axes[1, 1].set_title("example with eta = 4: four directions reach outside (12)",
                         fontsize=10)
    fig.suptitle("Limit directions on the rolling set, eqs (10)-(11)")
    return fig


def figure_trajectory(traj: Any, q: Any, title: str = "") -> Any:
    """Time series and phase portrait of one simulated trajectory."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12.0, 6.0), constrained_layout=True)
    grid = fig.add_gridspec(3, 2, width_ratios=[1.4, 1.0])
    axes = [fig.add_subplot(grid[0, 0])]
    axes += [fig.add_subplot(grid[i, 0], sharex=axes[0]) for i in (1, 2)]
    plot.trajectory_timeseries(traj, axes)
    plot.trajectory_phase_portrait(traj, q, fig.add_subplot(grid[:, 1]))
    if title:
        fig.suptitle(title)
    return fig


def figure_creep(p: Optional[Wheelset] = None) -> Any:
    """Creep-force curves and the stability diagram side by side."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12.0, 4.6), constrained_layout=True)
    plot.creep_force_curves(p, axes[0])
    plot.stability_diagram(p, axes[1])
    return fig


def figure_flange(p: Wheelset, branch: Any) -> Any:
    """Flange contact (docs/model.md section 9): Figure 4 with the clearance drawn
    in, where slip comes before flange contact over speed and friction, and
    the hunting branch of the tanh model with the flange."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(17.0, 4.8), constrained_layout=True)
    q = p.normalized()
    plot.amplitude_limit_curves(q, axes[0], wheelset=p, speeds=(p.v,),
                                title="Figure 4 of the wheelset with its flange clearance")
    # the legend below the panel: inside it would cover A_1 and A_2 near omega_I
    axes[0].legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=7,
                   frameon=False)
    plot.flange_range_map(p, axes[1])
    plot.bifurcation(branch, axes[2])
    axes[2].axhline(p.delta * plot.MM, color=plot.COLORS["flange"], lw=1.0,
                    label=rf"$\delta$ = {p.delta * plot.MM:.3g} mm")
    axes[2].legend(loc="best", fontsize=8)
    axes[2].set_title("hunting branch (tanh model) with the flange", fontsize=10)
    return fig


def flange_summary(p: Wheelset, branch: Any, speeds: Sequence[float]) -> dict[str, Any]:
    """The flange's figures for summary.json: A_max with and without the
    flange, the friction coefficient below which slip comes first, and the
    hunting branch with the flange."""
    free = p.without_flange()
    rows = []
    for v in speeds:
        pv = dataclasses.replace(p, v=float(v))
        rows.append({"v": float(v),
                     "A_max_poster": _finite_or_none(
                         analysis.amplitude_limits(dataclasses.replace(free, v=float(v))
                                                   .normalized())[2]),
                     "A_max_with_flange": _finite_or_none(
                         analysis.amplitude_limits(pv.normalized())[2]),
                     "friction_for_slip_before_flange": float(analysis.flange_friction_limit(p, v))})
    grid = np.linspace(5.0, 100.0, 96)
    mu_star = analysis.flange_friction_limit(p, grid)
    return {
        "delta": p.delta, "k_f": p.k_f, "wheel_load": analysis.DEFAULT_WHEEL_LOAD,
        "friction_coefficient": p.C / analysis.DEFAULT_WHEEL_LOAD,
        "at_speed": rows,
        "friction_for_slip_before_flange_grid": {"v": grid.tolist(),
                                                  "friction_coefficient": mu_star.tolist()},
        "friction_for_slip_before_flange_max_below_v_crit": float(
            mu_star[grid <= branch.linear_critical_speed].max()),
        "hunting": {"linear_critical_speed": branch.linear_critical_speed,
                    "nonlinear_critical_speed": branch.nonlinear_critical_speed,
                    "fold_v": branch.fold_v.tolist(),
                    "fold_amplitude": branch.fold_amplitude.tolist(),
                    "largest_amplitude": float(np.max(branch.amplitude)),
                    "stable_cycles": int(np.count_nonzero(branch.stable)),
                    "points": int(len(branch.v))},
    }


def figure_stability_charts(free: Any, flange: Any, delta: float) -> Any:
    """The stability chart against a parameter without and with the flange
    (each from :func:`wheelset.charts.chart_data` or
    :func:`wheelset.stability_chart`): the critical speeds, and how far
    below the linear one hunting can start (log scale)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12.4, 4.6), constrained_layout=True)
    plot.critical_speed_chart(flange, axes[0])
    axes[0].set_title(f"critical speeds, with the flange (delta = {delta * 1e3:.3g} mm)",
                      fontsize=10)
    plot.critical_speed_gap([(free, "without a flange"),
                             (flange, f"with the flange (delta = {delta * 1e3:.3g} mm)")],
                            axes[1])
    axes[1].set_title("how far below the linear critical speed hunting can start",
                      fontsize=10)
    return fig


def chart_summary(c: dict) -> dict[str, Any]:
    """A stability chart's numbers (:func:`wheelset.charts.chart_data`) for summary.json."""
    out: dict[str, Any] = {"param": c["param"], "values": np.asarray(c["values"]).tolist()}
    for k in ("v_hopf", "l1", "v_fold", "fold_amplitude", "v_fold_free"):
        if c.get(k) is not None:
            out[k] = [_finite_or_none(float(x)) for x in c[k]]
    out["fold_kind"] = [str(x) for x in c["fold_kind"]]
    out["bautin"] = [{"value": float(b[0]), "v": float(b[1])} for b in c["bautin"]]
    return out


def figure_bifurcation(branch: Any) -> Any:
    """The bifurcation diagram with an inset-like zoom on the fold and Hopf point."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12.0, 4.6), constrained_layout=True)
    plot.bifurcation(branch, axes[0])
    plot.bifurcation(branch, axes[1])
    v_c = branch.linear_critical_speed
    lo = min(branch.fold_v.min() if len(branch.fold_v) else v_c, v_c)
    w = max(v_c - lo, 0.2)
    axes[1].set_xlim(lo - 0.4 * w, v_c + 0.6 * w)
    axes[1].get_legend().remove()
    axes[1].set_title("zoom: the subcritical range, fold to Hopf point", fontsize=10)
    return fig


def figure_coulomb_cycles(family: Any,
                          level_maps: Sequence[tuple[float, np.ndarray, float]]) -> Any:
    """What the Coulomb model has for periodic orbits.

    Left: a family of slip-roll cycles against omega (``family`` from
    :func:`wheelset.coulomb_orbit_family`); right: the stick-level return map
    of the default wheelset at several speeds (``level_maps`` holds
    ``(v, map, A_max)``): no zero above ``A_max``, i.e. no slip-roll cycle.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12.0, 4.6), constrained_layout=True)
    plot.slip_roll_family(family, axes[0])
    axes[0].set_title("slip-roll cycles of a regime-1 parameter set (not the default)",
                      fontsize=10)
    plot.stick_level_maps(level_maps, axes[1])
    axes[1].set_title("default wheelset: return map of the stick levels", fontsize=10)
    return fig


def _section_period(pts: np.ndarray, k_max: int = 12, tol: float = 1e-6) -> Optional[int]:
    """The smallest k with the section points repeating every k (to ``tol``
    of the largest |y|), or None (no period up to k_max: chaos or slow)."""
    y = pts[:, 0]
    for k in range(1, min(k_max, len(y) // 2) + 1):
        if np.max(np.abs(y[k:] - y[:-k])) < tol * np.max(np.abs(y)):
            return k
    return None


def long_time_study(pf: Wheelset, h: float = 0.3, quick: bool = False) -> dict[str, Any]:
    """Issue 19's finding for the report: the wheelset with its flange at
    conicity ``h`` from a start at twice the clearance.

    The section's lateral maxima after 40 s over 76-114 m/s, the largest
    Lyapunov exponent (30 s averaging after 40 s, the last 5 of them with the
    basis aligning; its convergence the spread of the running estimate over
    the last half) over 80-112 m/s, the period
    doublings of the three-maxima cycle (the cycle at 88 m/s, continued over
    86-96 m/s with its doubled branch), the return map at 104 m/s, and the
    largest exponent of the wheelset at its own conicity at three speeds.
    """
    p3 = dataclasses.replace(pf, h=h)
    s0 = [2.0 * pf.delta, 0.0, 0.0, 0.0]
    out: dict[str, Any] = {"h": h, "linear_critical_speed": float(linear_critical_speed(p3)),
                           "start": s0}
    v_diag = np.linspace(76.0, 114.0, 20 if quick else 39)
    diag, mirror = [], []
    for v in v_diag:
        pv = dataclasses.replace(p3, v=float(v))
        pts = poincare_section(pv, s0, 58.0, t_transient=40.0, max_points=60)
        diag.append((float(v), pts[:, 0], _section_period(pts)))
        # the mirror image's maxima (the model is symmetric under s -> -s): minus the minima
        # of the run from s0, so that the diagram of |y| at the extrema does not jump where
        # the run settles on the other of two mirror-image cycles
        mirror.append(-poincare_section(pv, [-x for x in s0], 58.0, t_transient=40.0,
                                        max_points=60)[:, 0])
    out["diagram"] = diag
    out["diagram_minima"] = mirror

    def largest(p: Wheelset) -> tuple[float, float]:
        # the transient without the variational equations, 5 s to align the basis
        s40 = simulate_creep(p, s0, 35.0, t_eval=[35.0], rtol=1e-10, atol=1e-13,
                             max_steps=10_000_000).s[-1]
        lam, _, run = lyapunov_exponents(p, s40, 35.0, t_transient=5.0, tau=0.1,
                                         return_history=True)
        half = run[len(run) // 2:, 0]
        return float(lam[0]), float(half.max() - half.min())

    out["lyapunov"] = [(float(v), *largest(dataclasses.replace(p3, v=float(v))))
                       for v in np.arange(80.0, 112.1, 8.0 if quick else 4.0)]
    out["lyapunov_own"] = [(v, *largest(dataclasses.replace(pf, v=v)))
                           for v in (60.0, 100.0, 150.0)]
    # the three-maxima cycle and its period doublings
    out["branch"] = None
    p88 = dataclasses.replace(p3, v=88.0)
    t, pts = poincare_section(p88, s0, 50.0, t_transient=40.0, return_times=True)
    k = _section_period(pts)
    if k is not None:
        try:
            orbit = creep_orbit(p88, pts[k], period=float(t[k] - t[0]))
            out["branch"] = continue_orbits(p88, orbit, [86.0, 96.0], step=0.02)
        except OrbitError:
            pass
    out["section_period_88"] = k
    out["return_map"] = poincare_section(dataclasses.replace(p3, v=104.0), s0, 300.0,
                                         t_transient=40.0)[:, 0]
    return out


def long_time_summary(d: dict[str, Any]) -> dict[str, Any]:
    """The numbers of :func:`long_time_study` for summary.json."""
    lyap = d["lyapunov"]
    positive = [v for v, lam, spread in lyap if lam > 0.1 and lam > 2 * spread]
    br = d["branch"]
    pds = [] if br is None else [b.v for b in br.bifurcations if b.kind == "period-doubling"]
    pds2 = [] if br is None else [b.v for dbl in br.doubled for b in dbl.bifurcations
                                  if b.kind == "period-doubling"]
    return {
        "h": d["h"], "linear_critical_speed": d["linear_critical_speed"], "start": d["start"],
        "section_period": {f"{v:g}": k for v, _, k in d["diagram"]},
        "largest_exponent": [{"v": v, "exponent": lam, "spread_last_half": sp}
                             for v, lam, sp in lyap],
        "positive_exponent_speeds": positive,
        "chaos_range": [min(positive), max(positive)] if positive else None,
        "period_doubling_v": pds, "second_period_doubling_v": pds2,
        "return_map_points": int(len(d["return_map"])),
        "own_conicity_largest_exponent": [{"v": v, "exponent": lam, "spread_last_half": sp}
                                          for v, lam, sp in d["lyapunov_own"]],
    }


def figure_long_time(d: dict[str, Any], delta: float) -> Any:
    """Long-time dynamics with the flange: the bifurcation diagram, the
    largest Lyapunov exponent, the continued branch with its doublings, the
    return map in the chaotic range."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12.5, 9.0), constrained_layout=True)
    ax = axes[0, 0]
    minima = d.get("diagram_minima", [np.zeros(0)] * len(d["diagram"]))
    for (v, y, _), ymin in zip(d["diagram"], minima):
        # |y| at the extrema: the maxima above 0 and the minima below it, so that a cycle
        # and its mirror image (s -> -s) draw the same points
        y = np.abs(np.concatenate([y[y > 0], ymin[ymin < 0]]))
        ax.plot(np.full(len(y), v), y * plot.MM, "k.", ms=1.5)
    ax.axhline(delta * plot.MM, color=plot.COLORS["flange"], lw=0.8,
               label=rf"$\delta$ = {delta * plot.MM:.3g} mm")
    br = d["branch"]
    if br is not None:
        for b in br.bifurcations:
            if b.kind == "period-doubling":
                ax.axvline(b.v, color="tab:red", lw=0.8, ls="--")
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("|y| at the lateral maxima and minima [mm] (after 40 s)")
    ax.set_title(f"bifurcation diagram, conicity {d['h']:g} with the flange", fontsize=10)
    ax.legend(loc="lower left", fontsize=8)
    ax = axes[0, 1]
    v, lam, sp = np.array(d["lyapunov"]).T
    ax.errorbar(v, lam, yerr=sp, fmt="o-", ms=4, capsize=3,
                label=f"conicity {d['h']:g}")
    vo, lo, so = np.array(d["lyapunov_own"]).T
    ax.errorbar(vo, lo, yerr=so, fmt="s", ms=4, capsize=3, label="the wheelset's own conicity")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel("largest Lyapunov exponent [1/s]")
    ax.set_title("largest exponent (bars: spread of the running estimate, last half)",
                 fontsize=10)
    ax.legend(fontsize=8)
    ax = axes[1, 0]
    if br is not None:
        plot.orbit_branches(br, ax)
    ax.set_title("the three-maxima cycle continued (continue_orbits)", fontsize=10)
    ax = axes[1, 1]
    y = d["return_map"]
    ax.plot(y[:-1] * plot.MM, y[1:] * plot.MM, "k.", ms=2)
    ax.set_xlabel(r"$y_n$ [mm]")
    ax.set_ylabel(r"$y_{n+1}$ [mm]")
    ax.set_title(f"return map of the lateral maxima at 104 m/s ({len(y)} points)", fontsize=10)
    return fig


# ---- the report ------------------------------------------------------------

def _finite_or_none(x: float) -> Optional[float]:
    return float(x) if math.isfinite(x) else None


def summary(p: Wheelset, speeds: Sequence[float]) -> dict[str, Any]:
    """The key numbers of the closed forms for ``p`` at each of ``speeds`` [m/s]."""
    q = p.normalized()
    k = p.omega_per_speed()
    w_I, w_II = analysis.crossover_frequencies(q)
    at_speed = []
    for v in speeds:
        qv = dataclasses.replace(p, v=v).normalized()
        a1, a2, am = analysis.amplitude_limits(qv)
        at_speed.append({"v": float(v), "omega": qv.omega, "A_1": _finite_or_none(a1),
                         "A_2": _finite_or_none(a2), "A_max": _finite_or_none(am)})
    return {
        "wheelset": _json_fields(p),
        "normalized": _json_fields(q),
        "regime": analysis.regime(q),
        "regime_name": REGIME_NAMES[analysis.regime(q)],
        "omega_I": _finite_or_none(w_I),
        "omega_II": _finite_or_none(w_II),
        "v_I": _finite_or_none(w_I / k),
        "v_II": _finite_or_none(w_II / k),
        "at_speed": at_speed,
        "linear_critical_speed": _finite_or_none(linear_critical_speed(p)),
    }


def _json_fields(obj: Any) -> dict[str, Optional[float]]:
    """A parameter set's fields for JSON: an infinite clearance (no flange) is null."""
    return {k: _finite_or_none(v) for k, v in dataclasses.asdict(obj).items()}


def _fmt(x: Optional[float], unit: str = "", scale: float = 1.0, digits: int = 5) -> str:
    return "none" if x is None else f"{x * scale:.{digits}g}{unit}"


def print_table(s: dict[str, Any], stream: TextIO = sys.stdout) -> None:
    """A readable table of :func:`summary` on ``stream``."""
    w = stream.write
    w("wheelset report: Antali & Stepan, Coulomb-friction wheelset\n\n")
    w("normalised parameters (Table 2)\n")
    units = {"omega": "rad/s", "lam": "-", "eta": "-", "alpha_x": "rad/s",
             "alpha_y": "rad/s", "kappa": "m/s^2", "delta": "m", "alpha_f": "rad/s"}
    for name, value in s["normalized"].items():
        if value is None:
            w(f"  {name:<10} {'none':>12} (no flange)\n")
        else:
            w(f"  {name:<10} {value:>12.6g} {units[name]}\n")
    w(f"\nregime of Figure 4    {s['regime_name']}\n")
    w(f"omega_I  (eq 14)      {_fmt(s['omega_I'], ' rad/s')}   "
      f"= v {_fmt(s['v_I'], ' m/s')}\n")
    w(f"omega_II (eq 14)      {_fmt(s['omega_II'], ' rad/s')}   "
      f"= v {_fmt(s['v_II'], ' m/s')}\n")
    w(f"linear critical speed {_fmt(s['linear_critical_speed'], ' m/s')}   "
      f"(linear creep model (4), hunting)\n\n")
    w(f"  {'v [m/s]':>9} {'omega [rad/s]':>14} {'A_1 [mm]':>10} {'A_2 [mm]':>10} "
      f"{'A_max [mm]':>11}\n")
    for row in s["at_speed"]:
        w(f"  {row['v']:>9.4g} {row['omega']:>14.6g} {_fmt(row['A_1'], '', 1e3):>10} "
          f"{_fmt(row['A_2'], '', 1e3):>10} {_fmt(row['A_max'], '', 1e3):>11}\n")
    w("\n")


FORMATS = ("png", "svg", "pdf")


def run(out: str = "report", speeds: Optional[Sequence[float]] = None,
        wheelset: Optional[Wheelset] = None, stream: TextIO = sys.stdout,
        formats: Sequence[str] = ("png",), progress: Optional[TextIO] = sys.stderr,
        quick: bool = False) -> dict[str, Any]:
    """Write the report into directory ``out`` and return the summary.

    ``formats``: file formats of every figure (PNG always, SVG and PDF on
    request).  ``progress``: where to show a progress line per stage (None
    for silence).  ``quick``: stop after the creep models (the poster's
    figures, the simulations, linear stability and the Coulomb limit): no
    periodic orbits, flange contact or stability charts.
    """
    formats = list(dict.fromkeys(["png", *formats]))
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = Wheelset.default() if wheelset is None else wheelset
    speeds = [p.v] if not speeds else [float(v) for v in speeds]
    for v in speeds:
        if not (math.isfinite(v) and 0 < v <= MAX_SPEED):
            raise ValueError(f"speed must be positive and at most {MAX_SPEED:g} m/s "
                             f"(three times the fastest trains), got {v!r}")
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out must be a directory, but {out!r} is a file")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"out: cannot create the directory {out!r}: {exc.strerror}") from exc
    if not os.access(out, os.W_OK | os.X_OK):
        raise ValueError(f"out: the directory {out!r} is not writable")
    start = time.perf_counter()
    s = summary(p, speeds)
    print_table(s, stream)

    files = []
    n_stages = (5 if quick else 10) + (len(speeds) if len(speeds) > 1 else 2)
    stage = [0]

    def step(what: str) -> None:
        stage[0] += 1
        if progress is not None:
            progress.write(f"[{stage[0]}/{n_stages}] {what} ({time.perf_counter() - start:.1f} s)\n")
            progress.flush()

    def save(fig: Any, name: str) -> None:
        for fmt in formats:
            fname = name if fmt == "png" else name[:-4] + "." + fmt
            path = os.path.join(out, fname)
            fig.savefig(path, dpi=150)
            files.append(fname)
            stream.write(f"  wrote {path}\n")
        plt.close(fig)

    step("Figure 2: limit directions")
    save(figure2(p), "fig2_limit_directions.png")
    step("Figure 4: largest amplitude without slip")
    save(figure4(p, speeds), "fig4_amplitude_limits.png")
    step("Figure 3: rolling orbits and the slip ellipse")
    save(figure3(p, speeds), "fig3_rolling_phase_portrait.png")

    # simulated trajectories: from rest on Sigma at 1.3 A_max, at each speed
    # and, for a single speed, also at 1.5 times it (as in Figure 3)
    sim_speeds = list(speeds) if len(speeds) > 1 else [speeds[0], 1.5 * speeds[0]]
    s["simulations"] = []
    for v in sim_speeds:
        step(f"simulation at v = {v:g} m/s")
        qv = dataclasses.replace(p, v=v).normalized()
        a_max = float(analysis.amplitude_limits(qv)[2])
        z0 = [0.0, 0.0, 0.0, 1.3 * a_max]
        t_end = 1.0
        traj = simulate(qv, z0, t_end, t_eval=np.linspace(0.0, t_end, 4001))
        counts = {k.name: traj.count(k) for k in EventKind}
        amp = float(analysis.rolling_level(qv, traj.z[-1, 2], traj.z[-1, 3]))
        s["simulations"].append({"v": v, "z0": z0, "t_end": t_end, "events": counts,
                                 "final_mode": Mode(int(traj.mode[-1])).name,
                                 "final_amplitude": amp, "A_max": a_max})
        stream.write(f"  simulation at v = {v:g} m/s from y = 1.3 A_max at rest: "
                     f"{counts}, final mode {Mode(int(traj.mode[-1])).name}, "
                     f"final amplitude {amp * 1e3:.4g} mm (A_max {a_max * 1e3:.4g} mm)\n")
        fig = figure_trajectory(traj, qv, f"Coulomb model, v = {v:g} m/s, start at rest "
                                     f"on Sigma with y = 1.3 A_max")
        save(fig, f"trajectory_v{v:g}.png")

    # smooth creep models: forces, linear stability, the Coulomb limit
    step("creep forces and linear stability")
    save(figure_creep(p), "creep_and_stability.png")
    step("the Coulomb limit of the tanh model")
    limit = coulomb_limit(p)
    s["coulomb_limit"] = {"factor": limit["factor"].tolist(), "error": limit["error"].tolist()}
    stream.write("  Coulomb limit, max |(x, y)| difference tanh - Coulomb against k factor: " +
                 ", ".join(f"x{f:g}: {e * 1e3:.3g} mm"
                           for f, e in zip(limit["factor"], limit["error"])) + "\n")
    save(plot.coulomb_limit_convergence(limit).figure, "coulomb_limit.png")
    if quick:
        return _finish(s, files, out, stream, start)

    # periodic orbits: the hunting branch of the tanh model, and what the
    # Coulomb model has
    step("periodic orbits: the hunting branch (tanh model)")
    br = hunting_branch(p)
    i_big = int(np.argmax(br.amplitude))
    kind = "subcritical" if br.subcritical else "supercritical"
    n_stable = int(np.count_nonzero(br.stable))
    s["hunting"] = {
        "model": br.model,
        "hopf": kind,
        "stable_cycles": n_stable,
        "linear_critical_speed": br.linear_critical_speed,
        "nonlinear_critical_speed": br.nonlinear_critical_speed,
        "fold_v": br.fold_v.tolist(), "fold_amplitude": br.fold_amplitude.tolist(),
        "points": int(len(br.v)),
        "largest_cycle": {"v": float(br.v[i_big]), "amplitude": float(br.amplitude[i_big]),
                          "period": float(br.period[i_big]),
                          "multipliers_abs": np.abs(br.multipliers[i_big]).tolist()},
    }
    stream.write(f"  hunting (tanh model): Hopf at {br.linear_critical_speed:.5g} m/s, "
                 f"{kind}; {n_stable} of {len(br.v)} cycles stable; fold at {', '.join(f'{v:.5g}' for v in br.fold_v)} m/s "
                 f"(amplitude {', '.join(f'{a * 1e3:.4g}' for a in br.fold_amplitude)} mm): "
                 f"nonlinear critical speed {br.nonlinear_critical_speed:.5g} m/s\n")
    save(figure_bifurcation(br), "hunting_bifurcation.png")

    # flange contact: the given wheelset's flange, or the example's clearance
    step("flange contact: the physical range and hunting with the flange")
    pf = p if math.isfinite(p.delta) and p.k_f > 0 else dataclasses.replace(
        p, delta=Wheelset.with_flange().delta, k_f=Wheelset.with_flange().k_f)
    br_f = hunting_branch(pf)
    s["flange"] = flange_summary(pf, br_f, speeds)
    fl = s["flange"]
    stream.write(f"  flange (delta {pf.delta * 1e3:.3g} mm, k_f {pf.k_f:.4g} N/m): slip before "
                 f"flange contact needs a friction coefficient below " +
                 ", ".join(f"{r['friction_for_slip_before_flange']:.3g} at {r['v']:g} m/s"
                           for r in fl["at_speed"]) +
                 f" (the wheelset's: {fl['friction_coefficient']:.2g}); hunting with the "
                 f"flange: fold at "
                 f"{', '.join(f'{v:.6g}' for v in br_f.fold_v)} m/s (linear critical speed "
                 f"{br_f.linear_critical_speed:.6g} m/s), largest cycle "
                 f"{fl['hunting']['largest_amplitude'] * 1e3:.4g} mm\n")
    save(figure_flange(pf, br_f), "flange_contact.png")

    step("stability charts: the critical speeds against the conicity")
    h_grid = np.linspace(0.05, 0.4, 36)
    # one continuation: the chart with the flange holds the one without it
    # (the Hopf curve is the same, the fold without the flange is v_fold_free)
    ch_f = chart_data(pf, "h", h_grid)
    ch = dict(ch_f, v_fold=ch_f["v_fold_free"], fold_amplitude=ch_f["fold_amplitude_free"],
              fold_kind=np.where(ch_f["fold_kind"] == "grazing", "fold", ch_f["fold_kind"]),
              v_fold_free=None)
    s["stability_chart"] = {"without_flange": chart_summary(ch), "with_flange": chart_summary(ch_f)}
    at = [int(np.argmin(np.abs(h_grid - h))) for h in (0.1, 0.2, 0.3)]
    stream.write("  stability chart against the conicity h: " + "; ".join(
        f"h = {h_grid[i]:.3g}: Hopf {ch['v_hopf'][i]:.5g}, fold {ch['v_fold'][i]:.5g}, "
        f"with the flange {ch_f['v_fold'][i]:.5g} m/s" for i in at) + "\n")
    save(figure_stability_charts(ch, ch_f, pf.delta), "stability_chart_conicity.png")

    step("periodic orbits of the Coulomb model")
    maps = []
    for v in (40.0, 45.0, 50.0, 60.0, 80.0):
        qv = dataclasses.replace(p, v=v).normalized()
        a_max = float(analysis.amplitude_limits(qv)[2])
        maps.append((v, stick_level_map(qv, a_max * np.linspace(1.002, 1.3, 16)), a_max))
    a_ex = float(analysis.amplitude_limits(SLIP_ROLL_EXAMPLE)[2])
    fam = coulomb_orbit_family(SLIP_ROLL_EXAMPLE, np.linspace(3.0, 10.0, 29),
                               [0.0, 0.0, 0.0, 1.5 * a_ex])
    crossings = []
    for v, m, a_max in maps:
        d = m[:, 1] - m[:, 0]
        ok = np.isfinite(d)
        crossings.append(bool(np.any(np.diff(np.sign(d[ok])) != 0)))
    s["coulomb_orbits"] = {
        "default_wheelset": [{"v": v, "levels_over_A_max": (m[:, 0] / a).tolist(),
                              "next_over_A_max": (m[:, 1] / a).tolist(),
                              "fixed_point_between_samples": c}
                             for (v, m, a), c in zip(maps, crossings)],
        "example": {"normalized": _json_fields(SLIP_ROLL_EXAMPLE),
                    "omega": fam.omega[fam.found].tolist(),
                    "amplitude_over_A_max": (fam.amplitude / fam.a_max)[fam.found].tolist(),
                    "floquet_multiplier": fam.multiplier[fam.found].tolist(), "trivial": fam.trivial[fam.found].tolist(),
                    "closure": fam.closure[fam.found].tolist()},
    }
    stream.write("  Coulomb model, default wheelset: stick-level map sign change (a cycle) "
                 f"at {[v for (v, _, _), c in zip(maps, crossings) if c] or 'no speed'}; "
                 f"example set: {int(fam.found.sum())} stable slip-roll cycles for omega in "
                 f"[{fam.omega[fam.found].min():.3g}, {fam.omega[fam.found].max():.3g}] rad/s, "
                 f"max closure {np.nanmax(fam.closure):.2g}\n")
    save(figure_coulomb_cycles(fam, maps), "coulomb_cycles.png")

    step("long-time dynamics with the flange: sections, Lyapunov exponents, period doubling")
    lt = long_time_study(pf)
    s["long_time"] = long_time_summary(lt)
    lts = s["long_time"]
    cr = lts["chaos_range"]
    stream.write(f"  long-time dynamics, conicity {lt['h']:g} with the flange (linear critical "
                 f"speed {lt['linear_critical_speed']:.4g} m/s): period doubling at "
                 f"{', '.join(f'{v:.5g}' for v in lts['period_doubling_v']) or 'none'} m/s, "
                 f"again at {', '.join(f'{v:.5g}' for v in lts['second_period_doubling_v']) or 'none'}"
                 f" m/s; largest exponent positive at "
                 f"{'no speed sampled' if cr is None else f'{cr[0]:g}-{cr[1]:g} m/s'}; the "
                 f"wheelset's own conicity: " + ", ".join(
                     f"{r['exponent']:.3g} 1/s at {r['v']:g} m/s"
                     for r in lts["own_conicity_largest_exponent"]) + "\n")
    save(figure_long_time(lt, pf.delta), "long_time_dynamics.png")

    return _finish(s, files, out, stream, start)


#: The highest speed [m/s] the report takes: its figures and studies are scaled for
#: railway speeds (at 1e10 m/s the simulations' time scale is below 1e-9 s).
MAX_SPEED = 300.0

#: What a ``null`` in summary.json stands for (written into it as ``"null_means"``).
NULL_MEANS = ("null: a number that does not exist or is not finite: no flange (a clearance "
              "delta of null, with k_f and alpha_f 0), no crossover frequency, an amplitude "
              "limit or speed that is infinite (a resonance), no critical speed below the "
              "search's top, a point of a chart or study where no cycle was found")


def strict_json(obj: Any) -> Any:
    """``obj`` with every non-finite float (NaN, +-inf) replaced by ``None`` and
    NumPy scalars and arrays turned into Python numbers and lists, so that
    ``json.dump(..., allow_nan=False)`` writes strict JSON (RFC 8259 has no
    NaN or Infinity; ``JSON.parse`` refuses them)."""
    if isinstance(obj, dict):
        return {str(k): strict_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return strict_json(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


def _stale_files(out: str, files: list) -> list:
    """The files an earlier report listed in ``out``'s summary.json that this
    one does not write (a --quick report over a full one): only names the
    earlier summary gave, plain file names in ``out``."""
    try:
        with open(os.path.join(out, "summary.json")) as fh:
            old = json.load(fh).get("files", [])
    except (OSError, ValueError, AttributeError):
        return []
    keep = set(files)
    return [f for f in old if isinstance(f, str) and f not in keep and
            os.path.basename(f) == f and f not in ("", ".", "..", "summary.json") and
            os.path.isfile(os.path.join(out, f))]


def _finish(s: dict[str, Any], files: list, out: str, stream: TextIO,
            start: float) -> dict[str, Any]:
    """summary.json (strict JSON) with the list of files; the figures of an
    earlier report in ``out`` that this one does not replace are removed (and
    named); the closing line."""
    stale = _stale_files(out, files)
    for f in stale:
        os.remove(os.path.join(out, f))
        stream.write(f"  removed {os.path.join(out, f)} (an earlier report's, not written now)\n")
    s["files"] = files
    s["removed_stale"] = stale
    s["null_means"] = NULL_MEANS
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(strict_json(s), fh, indent=2, allow_nan=False)
    stream.write(f"  wrote {os.path.join(out, 'summary.json')}\n")
    stream.write(f"done in {time.perf_counter() - start:.1f} s\n")
    return s
