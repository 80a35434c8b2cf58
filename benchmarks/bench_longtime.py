"""A brute-force bifurcation diagram over speed, against a SciPy loop, in one run.

``ws.bifurcation_diagram`` of the wheelset with its flange and conicity 0.3
(where the flange-limited hunting turns chaotic near 95-107 m/s) over
``--speeds`` speeds in [60, 160] m/s, ``--points`` section points each after
a transient of ``--transient`` s, serially and on 2 processes; the peer is
SciPy's ``solve_ivp`` (Radau, rtol 1e-8, the section as an event
``dy/dt = 0`` downwards, the flange's kink smoothed by nothing: one side's
field is not enforced, so the peer is, if anything, flattered) on the NumPy
equations for ``--peer`` of the speeds over the first ``--peer-span`` s, its cost
scaled to the whole span (it is proportional to the time integrated).  Prints the times, the per-trajectory costs and their ratio, and
how far the two sections agree at the first speed.

    python benchmarks/bench_longtime.py [--speeds 200] [--points 500] [--transient 40] [--peer 2]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from _peers import reference  # noqa: E402  (the tests' NumPy equations)

creep = reference.creep

import wheelset as ws  # noqa: E402


def peer_section(p: ws.Wheelset, s0, t_end: float, t_transient: float, n: int) -> np.ndarray:
    vals = p.values()

    def ev(t, s):
        return s[2]
    ev.direction = -1
    sol = solve_ivp(lambda t, s: creep(vals, s, "tanh"), (0.0, t_end), s0, method="Radau",
                    rtol=1e-8, atol=1e-12, events=ev)
    # a start on the section (dy = 0, falling) is no passage from above
    keep = (sol.t_events[0] >= t_transient) & (sol.t_events[0] > 0)
    return sol.y_events[0][keep][:n]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=int, default=200)
    ap.add_argument("--points", type=int, default=500)
    ap.add_argument("--transient", type=float, default=40.0)
    ap.add_argument("--peer", type=int, default=2)
    ap.add_argument("--peer-span", type=float, default=5.0)
    args = ap.parse_args()
    p = dataclasses.replace(ws.Wheelset.with_flange(), h=0.3)
    speeds = np.linspace(60.0, 160.0, args.speeds)
    s0 = (2 * p.delta, 0.0, 0.0, 0.0)
    # the section of a ~0.2 s cycle: points + 20% margin after the transient
    t_end = args.transient + 0.25 * args.points
    kw = dict(s0=s0, t_end=t_end, t_transient=args.transient, n_points=args.points,
              progress=False)
    t0 = time.perf_counter()
    ds = ws.bifurcation_diagram(p, speeds, **kw)
    t_ser = time.perf_counter() - t0
    with ProcessPoolExecutor(2) as ex:
        ex.submit(int, 0).result()
        t0 = time.perf_counter()
        ds2 = ws.bifurcation_diagram(p, speeds, executor=ex, **kw)
        t_par = time.perf_counter() - t0
    assert np.array_equal(ds.section.values, ds2.section.values, equal_nan=True)
    # the peer over a shorter span (its cost is proportional to the time
    # integrated), scaled to t_end
    t_end_peer = min(t_end, args.peer_span)
    t0 = time.perf_counter()
    ref = [peer_section(dataclasses.replace(p, v=float(v)), s0, t_end_peer, 0.0, args.points)
           for v in speeds[:args.peer]]
    t_peer = (time.perf_counter() - t0) / args.peer * t_end / t_end_peer
    # the package's section over the peer's span, to compare
    t_sec, pts = ws.poincare_section(dataclasses.replace(p, v=float(speeds[0])), s0, t_end_peer,
                                     return_times=True)
    n0 = min(len(ref[0]), len(pts))
    diff = np.max(np.abs(ref[0][:n0, 0] - pts[:n0, 0])) if n0 else np.nan
    per = t_ser / len(speeds)
    print(f"{len(speeds)} speeds x {args.points} section points after {args.transient:g} s "
          f"(t_end {t_end:g} s), flange, h = 0.3")
    print(f"  bifurcation_diagram serial:      {t_ser:7.2f} s ({per * 1e3:.1f} ms a speed)")
    print(f"  bifurcation_diagram 2 processes: {t_par:7.2f} s ({t_ser / t_par:.2f}x), "
          f"target < 60 s")
    print(f"  SciPy Radau loop: {t_peer:.2f} s a speed (measured at {args.peer} over "
          f"{t_end_peer:g} s, scaled to {t_end:g} s): {t_peer / per:.0f}x the package's "
          f"per-trajectory cost")
    print(f"  the {n0} lateral maxima in the first {t_end_peer:g} s at {speeds[0]:g} m/s: "
          f"largest difference {diff:.1e} m (the peer at rtol 1e-8 without stopping on the "
          f"flange)")


if __name__ == "__main__":
    main()
