"""Stability charts by continuation against repeated fixed-parameter runs, in one run.

For the default wheelset (and with ``--flange`` the one with its flange),
over ``--n`` conicities in [0.05, 0.4]:
  1. ``ws.stability_chart(p, "h", values)``: the Hopf curve continued in C,
     the fold of the hunting cycles continued along the shooting branch;
  2. the peer: at each conicity the linear critical speed by bisection on the
     eigenvalues (``ws.linear_critical_speed``) and the nonlinear one from a
     fresh ``ws.hunting_branch`` (pseudo-arclength continuation in the speed
     from a simulated cycle), which is what a user without the chart would
     run; with ``--peer-every K`` only every K-th conicity is run and the
     peer's time scaled up to all n (printed as such).
Prints both times, the ratio, and the largest differences between the two
(the Hopf speed, the fold speed: both methods are independent), and the time
on 2 processes.

    python benchmarks/bench_charts.py [--n 50] [--peer-every 1] [--flange]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import wheelset as ws  # noqa: E402


def peer(p: ws.Wheelset, h: float) -> tuple[float, float]:
    ph = dataclasses.replace(p, h=float(h))
    v_h = ws.linear_critical_speed(ph)
    br = ws.hunting_branch(ph, [0.3 * v_h, 1.25 * v_h])
    return v_h, float(br.nonlinear_critical_speed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--peer-every", type=int, default=1)
    ap.add_argument("--flange", action="store_true")
    args = ap.parse_args()
    p = ws.Wheelset.with_flange() if args.flange else ws.Wheelset.default()
    h = np.linspace(0.05, 0.4, args.n)
    t0 = time.perf_counter()
    ds = ws.stability_chart(p, "h", h, progress=False)
    t_chart = time.perf_counter() - t0
    with ProcessPoolExecutor(2) as ex:
        ex.submit(int, 0).result()   # workers started (start-up excluded)
        t0 = time.perf_counter()
        ds2 = ws.stability_chart(p, "h", h, executor=ex, pieces=2, progress=False)
        t_proc = time.perf_counter() - t0
    idx = np.arange(0, args.n, args.peer_every)
    t0 = time.perf_counter()
    ref = np.array([peer(p, h[i]) for i in idx])
    t_peer = (time.perf_counter() - t0) * args.n / len(idx)
    dh = np.max(np.abs(ds.v_hopf.values[idx] - ref[:, 0]) / ref[:, 0])
    df = np.max(np.abs(ds.v_fold.values[idx] - ref[:, 1]) / ref[:, 1])
    d2 = np.nanmax(np.abs(ds2.v_fold.values - ds.v_fold.values) / ds.v_fold.values)
    print(f"wheelset {'with' if args.flange else 'without'} a flange, {args.n} conicities "
          f"in [0.05, 0.4] ({set(ds.fold_kind.values)})")
    print(f"  stability_chart, serial:          {t_chart:8.2f} s")
    print(f"  stability_chart, 2 processes:     {t_proc:8.2f} s  ({t_chart / t_proc:.2f}x; "
          f"2 pieces, workers warm)")
    scaled = f" (measured at {len(idx)}, scaled to {args.n})" if len(idx) < args.n else ""
    print(f"  repeated hunting_branch + bisection: {t_peer:8.2f} s{scaled}")
    print(f"  ratio peer / chart: {t_peer / t_chart:.1f}x")
    print(f"  largest relative difference: Hopf speed {dh:.1e}, fold speed {df:.1e}; "
          f"2 processes vs serial {d2:.1e}")
    print(f"  Bautin points: {ds.bautin_value.values}")


if __name__ == "__main__":
    main()
