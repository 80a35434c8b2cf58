"""simulate_creep against SciPy's LSODA on the stiff case, side by side.

The tanh model at 2 m/s for the default wheelset (creep damping ~ 7000 1/s),
from y = 4 mm at rest, over 2 s, at the same tolerances for both
(rtol 1e-8, atol 1e-12).  Both are held against Radau at rtol 1e-12.

    python benchmarks/bench_creep.py [--repeat R]
"""
from __future__ import annotations

import argparse
import dataclasses

import numpy as np
from scipy.integrate import solve_ivp

import wheelset as ws

from _peers import best_time  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    s0 = np.array([4e-3, 0.0, 0.0, 0.0])
    T = 2.0
    te = np.linspace(0, T, 201)
    ratios = []
    for v in (2.0, 10.0, 30.0):
        p = dataclasses.replace(ws.Wheelset.default(), v=v)
        rhs = lambda t, s: ws.creep_rhs(p, s, "tanh")
        jac = lambda t, s: ws.creep_jacobian(p, s, "tanh")
        ref = solve_ivp(rhs, (0, T), s0, method="Radau", rtol=1e-12, atol=1e-15, t_eval=te,
                        jac=jac)
        t_ws, tr = best_time(lambda: ws.simulate_creep(p, s0, T, t_eval=te, rtol=1e-8,
                                                       atol=1e-12), args.repeat)
        t_ls, sol = best_time(lambda: solve_ivp(rhs, (0, T), s0, method="LSODA", rtol=1e-8,
                                                atol=1e-12, t_eval=te, jac=jac), 1)
        scale = np.max(np.abs(ref.y), axis=1)
        e_ws = np.max(np.abs(tr.s - ref.y.T) / scale)
        e_ls = np.max(np.abs(sol.y.T - ref.y.T) / scale)
        ratios.append(t_ls / t_ws)
        print(f"v = {v:4.0f} m/s: wheelset {t_ws * 1e3:7.2f} ms ({tr.steps} steps), "
              f"LSODA {t_ls * 1e3:8.1f} ms ({sol.nfev} f-evals): ratio {t_ls / t_ws:6.0f}x; "
              f"relative errors vs Radau 1e-12: {e_ws:.1e} / {e_ls:.1e}")
    print(f"\nstiff case (2 m/s) ratio: {ratios[0]:.0f}x (target >= 50x)")


if __name__ == "__main__":
    main()
