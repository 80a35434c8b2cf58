"""The cost of a contact geometry: the smooth models on a table against the conical model.

The default wheelset and the same wheelset on the table of its own cone (``dr = 2 h y``,
``e = b``, no angles, no normal-load force: the same motion, to the integrators' tolerance)
and on S1002/UIC60 1:20 (the profiles' table, each side's Hertz ellipse), side by side in
one run: a tanh-model simulation of 5 s at 50 m/s, the Coulomb model's event simulation of
5 s at 30 m/s with low friction (``ws.simulate_coulomb`` against ``ws.simulate``: a slip-roll
run of 70 events), and the hunting branch by continuation (``ws.hunting_branch``). Prints the
times and the ratios (the issue's target: at most 3x).

    python benchmarks/bench_geometry.py [--repeat R] [--quick]
"""
from __future__ import annotations

import argparse
import dataclasses

import numpy as np

import wheelset as ws
from _peers import best_time


def cone_geometry(h: float, b: float, r: float, y: np.ndarray) -> ws.ContactGeometry:
    """A cone on knife-edge rails as a geometry table."""
    return ws.ContactGeometry.knife_edge(y, 2 * h * y, e=b, radius=r)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="the simulation only")
    args = parser.parse_args()
    p = ws.Wheelset.default()
    q = ws.with_geometry(p, cone_geometry(p.h, p.b, p.r, np.linspace(-0.3, 0.3, 2001)),
                         wheel_load=0, creep="constant")
    g = ws.contact_geometry(ws.profiles.s1002(), ws.profiles.uic60(),
                            np.linspace(-0.011, 0.011, 2001), inclination=1 / 20)
    real = ws.with_geometry(p, g, wheel_load=70e3, mu=0.3)
    s0 = [3e-3, 0.0, 0.0, 0.0]

    def sim(w):
        return lambda: ws.simulate_creep(dataclasses.replace(w, v=50.0), s0, 5.0, model="tanh",
                                         t_eval=np.linspace(0, 5, 101))
    t_p, a = best_time(sim(p), args.repeat)
    t_q, b = best_time(sim(q), args.repeat)
    t_r, _ = best_time(sim(real), args.repeat)
    err = np.abs(a.s - b.s).max() / np.abs(a.s).max()
    print(f"simulate_creep 5 s, tanh: cone {t_p * 1e3:.2f} ms, cone's table {t_q * 1e3:.2f} ms "
          f"({t_q / t_p:.2f}x, the same motion to {err:.1e}), S1002/UIC60 1:20 "
          f"{t_r * 1e3:.2f} ms ({t_r / t_p:.2f}x)")
    # the Coulomb model: slip, stick and rolling events (C = 2 kN at 40 m/s: 71 events)
    pc = dataclasses.replace(p, C=2e3, v=40.0)
    qc = ws.with_geometry(pc, q.geometry.geometry, wheel_load=0, creep="constant")
    z0 = [0.0, 0.0, 0.0, 0.01]
    s0c = ws.rolling_state_on(qc, 0.01, 0.0)
    t_c, ca = best_time(lambda: ws.simulate(pc.normalized(), z0, 5.0), args.repeat)
    t_g, cb = best_time(lambda: ws.simulate_coulomb(qc, s0c, 5.0), args.repeat)
    t_g5, cb5 = best_time(lambda: ws.simulate_coulomb(qc, s0c, 5.0, layer=1e-5), args.repeat)
    ref = ws.simulate(pc.normalized(), z0, 5.0, rtol=1e-12, atol=1e-14, layer=1e-8)

    def worst(tr):
        n = min(len(ref.events), len(tr.events))
        return np.abs(ref.events["t"][:n] - tr.events["t"][:n]).max()
    print(f"Coulomb model 5 s, {len(ca.events)} events: simulate {t_c * 1e3:.2f} ms (events "
          f"within {worst(ca):.1e} s of its converged run), simulate_coulomb on the cone's table "
          f"{t_g * 1e3:.2f} ms ({t_g / t_c:.2f}x, within {worst(cb):.1e} s), at layer=1e-5 "
          f"{t_g5 * 1e3:.2f} ms ({t_g5 / t_c:.2f}x, within {worst(cb5):.1e} s)")
    if args.quick:
        return
    t_bp, b1 = best_time(lambda: ws.hunting_branch(p), args.repeat)
    t_bq, b2 = best_time(lambda: ws.hunting_branch(q), args.repeat)
    # the same cone on 601 points: the table's values are smoothed within their rounding,
    # so the knots' density no longer shows in the cost (the interpolating spline's slope
    # wiggled by eps r / dy, which the variational equations' step control saw: 3.1x on
    # 2,001 points, 1.7x on 601, before the smoothing)
    q601 = ws.with_geometry(p, cone_geometry(p.h, p.b, p.r, np.linspace(-0.3, 0.3, 601)),
                            wheel_load=0, creep="constant")
    t_b6, b3 = best_time(lambda: ws.hunting_branch(q601), args.repeat)
    print(f"hunting_branch (continuation): cone {t_bp:.3f} s, cone's table {t_bq:.3f} s on "
          f"2001 points ({t_bq / t_bp:.2f}x), {t_b6:.3f} s on 601 points ({t_b6 / t_bp:.2f}x); "
          f"nonlinear critical speeds {b1.nonlinear_critical_speed:.6f}, "
          f"{b2.nonlinear_critical_speed:.6f}, {b3.nonlinear_critical_speed:.6f} m/s")


if __name__ == "__main__":
    main()
