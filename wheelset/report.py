"""The main job: ``python -m wheelset report``.

Runs on :meth:`Wheelset.default` (or given speeds) with no other input, and
writes the poster's figures as PNG, ``summary.json`` with the key numbers and
a readable table on stdout.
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

from . import analysis
from .params import Wheelset
from .simulate import EventKind, Mode, coulomb_limit, simulate
from .stability import linear_critical_speed

REGIME_NAMES = {
    1: "1: alpha_x^2 > eta lam alpha_y^2",
    2: "2: eta lam alpha_y^2 > alpha_x^2 > alpha_y^2",
    3: "3: alpha_y^2 > alpha_x^2",
}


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
        "wheelset": dataclasses.asdict(p),
        "normalized": dataclasses.asdict(q),
        "regime": analysis.regime(q),
        "regime_name": REGIME_NAMES[analysis.regime(q)],
        "omega_I": _finite_or_none(w_I),
        "omega_II": _finite_or_none(w_II),
        "v_I": _finite_or_none(w_I / k),
        "v_II": _finite_or_none(w_II / k),
        "at_speed": at_speed,
        "linear_critical_speed": _finite_or_none(linear_critical_speed(p)),
    }


def _fmt(x: Optional[float], unit: str = "", scale: float = 1.0, digits: int = 5) -> str:
    return "none" if x is None else f"{x * scale:.{digits}g}{unit}"


def print_table(s: dict[str, Any], stream: TextIO = sys.stdout) -> None:
    """A readable table of :func:`summary` on ``stream``."""
    w = stream.write
    w("wheelset report: Antali & Stepan, Coulomb-friction wheelset\n\n")
    w("normalised parameters (Table 2)\n")
    units = {"omega": "rad/s", "lam": "-", "eta": "-", "alpha_x": "rad/s",
             "alpha_y": "rad/s", "kappa": "m/s^2"}
    for name, value in s["normalized"].items():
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
        formats: Sequence[str] = ("png",), progress: Optional[TextIO] = sys.stderr
        ) -> dict[str, Any]:
    """Write the report into directory ``out`` and return the summary.

    ``formats``: file formats of every figure (PNG always, SVG and PDF on
    request).  ``progress``: where to show a progress line per stage (None
    for silence).
    """
    formats = list(dict.fromkeys(["png", *formats]))
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    p = Wheelset.default() if wheelset is None else wheelset
    speeds = [p.v] if not speeds else [float(v) for v in speeds]
    for v in speeds:
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"speed must be finite and positive, got {v!r}")
    os.makedirs(out, exist_ok=True)
    start = time.perf_counter()
    s = summary(p, speeds)
    print_table(s, stream)

    files = []
    n_stages = 7 + (len(speeds) if len(speeds) > 1 else 2)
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
    save(plot.figure2(p), "fig2_limit_directions.png")
    step("Figure 4: largest amplitude without slip")
    save(plot.figure4(p, speeds), "fig4_amplitude_limits.png")
    step("Figure 3: rolling orbits and the slip ellipse")
    save(plot.figure3(p, speeds), "fig3_rolling_phase_portrait.png")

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
        amp = float(np.hypot(qv.lam * traj.z[-1, 2], traj.z[-1, 3]))
        s["simulations"].append({"v": v, "z0": z0, "t_end": t_end, "events": counts,
                                 "final_mode": Mode(int(traj.mode[-1])).name,
                                 "final_amplitude": amp, "A_max": a_max})
        stream.write(f"  simulation at v = {v:g} m/s from y = 1.3 A_max at rest: "
                     f"{counts}, final mode {Mode(int(traj.mode[-1])).name}, "
                     f"final amplitude {amp * 1e3:.4g} mm (A_max {a_max * 1e3:.4g} mm)\n")
        fig = plot.figure_trajectory(traj, qv, f"Coulomb model, v = {v:g} m/s, start at rest "
                                     f"on Sigma with y = 1.3 A_max")
        save(fig, f"trajectory_v{v:g}.png")

    # smooth creep models: forces, linear stability, the Coulomb limit
    step("creep forces and linear stability")
    save(plot.figure_creep(p), "creep_and_stability.png")
    step("the Coulomb limit of the tanh model")
    limit = coulomb_limit(p)
    s["coulomb_limit"] = {"factor": limit["factor"].tolist(), "error": limit["error"].tolist()}
    stream.write("  Coulomb limit, max |(x, y)| difference tanh - Coulomb against k factor: " +
                 ", ".join(f"x{f:g}: {e * 1e3:.3g} mm"
                           for f, e in zip(limit["factor"], limit["error"])) + "\n")
    save(plot.coulomb_limit(limit).figure, "coulomb_limit.png")

    # periodic orbits: the hunting branch of the tanh model, and what the
    # Coulomb model has
    step("periodic orbits: the hunting branch (tanh model)")
    from .orbits import hunting_branch

    br = hunting_branch(p)
    i_big = int(np.argmax(br.amplitude))
    s["hunting"] = {
        "model": br.model,
        "linear_critical_speed": br.linear_critical_speed,
        "nonlinear_critical_speed": br.nonlinear_critical_speed,
        "fold_v": br.fold_v.tolist(), "fold_amplitude": br.fold_amplitude.tolist(),
        "points": int(len(br.v)),
        "largest_cycle": {"v": float(br.v[i_big]), "amplitude": float(br.amplitude[i_big]),
                          "period": float(br.period[i_big]),
                          "multipliers_abs": np.abs(br.multipliers[i_big]).tolist()},
    }
    stream.write(f"  hunting (tanh model): Hopf at {br.linear_critical_speed:.5g} m/s, "
                 f"subcritical; fold at {', '.join(f'{v:.5g}' for v in br.fold_v)} m/s "
                 f"(amplitude {', '.join(f'{a * 1e3:.4g}' for a in br.fold_amplitude)} mm): "
                 f"nonlinear critical speed {br.nonlinear_critical_speed:.5g} m/s\n")
    save(plot.figure_bifurcation(br), "hunting_bifurcation.png")

    step("periodic orbits of the Coulomb model")
    from .coulomb_orbits import EXAMPLE, coulomb_orbit_family, stick_level_map

    maps = []
    for v in (40.0, 45.0, 50.0, 60.0, 80.0):
        qv = dataclasses.replace(p, v=v).normalized()
        a_max = float(analysis.amplitude_limits(qv)[2])
        maps.append((v, stick_level_map(qv, a_max * np.linspace(1.002, 1.3, 16)), a_max))
    a_ex = float(analysis.amplitude_limits(EXAMPLE)[2])
    fam = coulomb_orbit_family(EXAMPLE, np.linspace(3.0, 10.0, 29), [0.0, 0.0, 0.0, 1.5 * a_ex])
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
        "example": {"normalized": dataclasses.asdict(EXAMPLE),
                    "omega": fam.omega[fam.found].tolist(),
                    "amplitude_over_A_max": (fam.amplitude / fam.a_max)[fam.found].tolist(),
                    "mu": fam.mu[fam.found].tolist(), "trivial": fam.trivial[fam.found].tolist(),
                    "closure": fam.closure[fam.found].tolist()},
    }
    stream.write("  Coulomb model, default wheelset: stick-level map sign change (a cycle) "
                 f"at {[v for (v, _, _), c in zip(maps, crossings) if c] or 'no speed'}; "
                 f"example set: {int(fam.found.sum())} stable slip-roll cycles for omega in "
                 f"[{fam.omega[fam.found].min():.3g}, {fam.omega[fam.found].max():.3g}] rad/s, "
                 f"max closure {np.nanmax(fam.closure):.2g}\n")
    save(plot.coulomb_cycles(fam, maps), "coulomb_cycles.png")

    s["files"] = files
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(s, fh, indent=2)
    stream.write(f"  wrote {os.path.join(out, 'summary.json')}\n")
    stream.write(f"done in {time.perf_counter() - start:.1f} s\n")
    return s
