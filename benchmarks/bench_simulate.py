"""The Coulomb simulator against its peers, side by side in one run.

Peers, on the same starts over 15 time units in three regimes and a CROSS case:
  1. scipy solve_ivp(method="Radau") on the tanh-regularised model (width 1e-4,
     rtol 1e-8): the usual way to simulate dry friction, and far less accurate;
  2. a Python event loop around solve_ivp doing the same job (the semantics of
     docs/model.md section 6) with the same method and tolerances as wheelset (RK45, i.e.
     Dormand-Prince 5(4), rtol 1e-10) and arrivals extrapolated from u = 1e-7
     of the velocity scale, which makes it about as accurate as wheelset;
  3. the strongest Python peer: the same event loop with DOP853 at rtol 1e-12
     (slaved departure, extrapolation from 1e-7), as accurate as wheelset;
  4. simulate_many on 1 and 2 threads.
Steps and right-hand-side evaluations are printed beside the times, for
wheelset as it is (Radau IIA in the stiff band next to Sigma) and with
band=False (Dormand-Prince 5(4) throughout, the method of 0.1), both timed
here.
Accuracy of each is measured against a converged reference (the event loop
with DOP853 at rtol 1e-13, extrapolating from 1e-8).  Prints times per
trajectory, errors and ratios.

    python benchmarks/bench_simulate.py [--repeat R]
"""
from __future__ import annotations

import argparse
import os

# OpenBLAS's idle worker threads (woken by the peers' small LU solves) would
# compete with the measured code on a small machine; 4 x 4 systems run on
# one thread either way.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from _peers import best_time as timed  # noqa: E402
from _peers import reference_sim  # noqa: E402  (the tests' independent event loop)

tanh_rhs = reference_sim.tanh_rhs

import wheelset as ws  # noqa: E402

CASES = [
    ("regime 1", (2.0, 3.0, 1.5, 3.0, 1.0, 1.0), (0.0, 0.0, 0.0, 0.5)),
    ("regime 2", (1.5, 3.0, 1.5, 1.6, 1.0, 1.0), (0.5, 0.3, 0.0, 0.96)),
    ("regime 3", (1.4, 3.0, 1.5, 1.0, 1.5, 1.0), (0.0, 0.0, 0.0, None)),
    ("CROSS", (2.0, 3.0, 4.0, 2.0, 1.5, 1.0), (0.5, 0.3, 0.0, 0.686)),
]
T = 15.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rows, counts = [], []
    print(f"{'case':<10} {'wheelset':>10} {'Radau tanh':>11} {'ratio':>7} "
          f"{'RK45 loop':>10} {'ratio':>7} {'DOP853 loop':>12} {'ratio':>7}   max errors vs "
          f"converged: final state wheelset / Radau tanh / RK45 / DOP853; event times "
          f"wheelset / RK45 / DOP853")
    for name, qt, z0 in CASES:
        q = ws.Normalized(*qt)
        if z0[3] is None:
            z0 = (0.0, 0.0, 0.0, 1.1 * ws.amplitude_limits(q)[2])
        z0 = np.array(z0)
        ev_ref, z_ref = reference_sim.simulate(qt, z0, T, eps=1e-8)
        t_ref = np.array([e[0] for e in ev_ref])
        t_ws, tr = timed(lambda: ws.simulate(q, z0, T), max(args.repeat, 5))
        t_dp, tr_dp = timed(lambda: ws.simulate(q, z0, T, band=False), max(args.repeat, 5))
        t_radau, sol = timed(lambda: solve_ivp(tanh_rhs, (0, T), z0, method="Radau", rtol=1e-8,
                                               atol=1e-12, args=(qt, 1e-4)), 1)
        t_loop, (ev_loop, z_loop) = timed(
            lambda: reference_sim.simulate(qt, z0, T, method="RK45", rtol=1e-10, atol=1e-12,
                                           eps=1e-7), 1)
        st853: dict = {}
        t_853, (ev_853, z_853) = timed(
            lambda: reference_sim.simulate(qt, z0, T, method="DOP853", rtol=1e-12, atol=1e-14,
                                           eps=1e-7, stats=st853), 1)
        e_ws = np.max(np.abs(tr.z[-1] - z_ref))
        e_radau = np.max(np.abs(sol.y[:, -1] - z_ref))
        e_loop = np.max(np.abs(z_loop - z_ref))
        e_853 = np.max(np.abs(z_853 - z_ref))
        t_8 = np.array([e[0] for e in ev_853])
        ev_8 = np.max(np.abs(t_8 - t_ref)) if len(t_8) == len(t_ref) else np.inf
        ev_ws = np.max(np.abs(tr.events["t"] - t_ref)) if len(t_ref) == len(tr.events) else np.inf
        t_l = np.array([e[0] for e in ev_loop])
        ev_l = np.max(np.abs(t_l - t_ref)) if len(t_l) == len(t_ref) else np.inf
        ev_dp = (np.max(np.abs(tr_dp.events["t"] - t_ref)) if len(t_ref) == len(tr_dp.events)
                 else np.inf)
        rows.append((t_radau / t_ws, t_loop / t_ws, t_853 / t_ws, t_dp / t_ws))
        counts.append((name, tr.steps, tr.nfev, tr_dp.steps, tr_dp.nfev, t_dp * 1e3, ev_dp,
                       sol.t.size - 1, sol.nfev, st853["steps"], st853["nfev"]))
        print(f"{name:<10} {t_ws * 1e3:8.2f}ms {t_radau:10.2f}s {t_radau / t_ws:7.0f} "
              f"{t_loop:9.2f}s {t_loop / t_ws:7.0f} {t_853:11.2f}s {t_853 / t_ws:7.0f}   "
              f"{e_ws:.1e} / {e_radau:.1e} / {e_loop:.1e} / {e_853:.1e};"
              f" {ev_ws:.1e} / {ev_l:.1e} / {ev_8:.1e}")
    r = np.array(rows)
    print(f"\n{'case':<10} {'wheelset steps':>15} {'f-evals':>9} | {'band=False steps':>16} "
          f"{'f-evals':>9} {'time':>8} {'events':>8} | {'Radau steps':>12} {'f-evals':>9} "
          f"{'DOP853 steps':>13} {'f-evals':>9}")
    for name, s_ws, f_ws, s_d, f_d, t_d, e_d, s_r, f_r, s_8, f_8 in counts:
        print(f"{name:<10} {s_ws:15d} {f_ws:9d} | {s_d:16d} {f_d:9d} {t_d:6.2f}ms {e_d:8.1e} | "
              f"{s_r:12d} {f_r:9d} {s_8:13d} {f_8:9d}")
    steps_band = sum(c[1] for c in counts)
    steps_dp = sum(c[3] for c in counts)
    print(f"\nsteps: band (Radau next to Sigma, DOP853 above) {steps_band}, band=False (Dormand-Prince "
          f"throughout, the 0.1 method) {steps_dp}: {steps_dp / steps_band:.2f}x fewer "
          f"(per case {', '.join(f'{c[3] / c[1]:.2f}x' for c in counts)}); time "
          f"{', '.join(f'{x:.2f}x' for x in r[:, 3])} faster")
    print(f"\nspeed ratio vs Radau on tanh (width 1e-4): min {r[:, 0].min():.0f}x "
          f"(target >= 300x)")
    print(f"speed ratio vs Python event loop (RK45):   min {r[:, 1].min():.0f}x")
    print(f"speed ratio vs Python event loop (DOP853, rtol 1e-12): min {r[:, 2].min():.0f}x "
          f"(target >= 1500x)")

    # threads: many starts of the regime-2 case
    qt = CASES[1][1]
    q = ws.Normalized(*qt)
    rng = np.random.default_rng(0)
    z0s = np.column_stack([rng.normal(size=(400, 2)) * 0.5, rng.normal(size=(400, 2)) * 0.3])
    te = np.linspace(0, T, 301)
    t1, b1 = timed(lambda: ws.simulate_many(q, z0s, T, t_eval=te, threads=1), args.repeat)
    t2, b2 = timed(lambda: ws.simulate_many(q, z0s, T, t_eval=te, threads=2), args.repeat)
    assert np.array_equal(b1.z, b2.z)
    print(f"\nsimulate_many, 400 trajectories: 1 thread {t1:.3f} s, 2 threads {t2:.3f} s, "
          f"speed-up {t1 / t2:.2f}x (target >= 1.9x), {400 / t2:.0f} trajectories/s")


if __name__ == "__main__":
    main()
