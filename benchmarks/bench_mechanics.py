"""FASTSIM's cost per evaluation against the NumPy strip integration, side by side.

One contact (the default wheel on its rail: 70 kN, a = 6.3 mm, b = 4.9 mm, mu = 0.3) at
creepages from adhesion to full slip, on Kalker's usual grids: ``ws.fastsim`` on an array
of 2,000 creepage pairs (one call, the C loop) against the test suite's NumPy version
(``tests/reference_mechanics.py``: all strips at once, one call per evaluation), timed on
``--sample`` of the pairs and scaled.  The two agree to rounding (printed).  Hertz's
ellipse is timed beside SciPy's ``ellipk``/``ellipe`` with ``brentq`` (the test's reference).

    python benchmarks/bench_mechanics.py [--sample N] [--repeat R]
"""
from __future__ import annotations

import argparse

import numpy as np

import wheelset as ws
from _peers import best_time, reference_mechanics as ref


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=40)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    a, b, N, mu, G = 6.3e-3, 4.9e-3, 70e3, 0.3, ref.G
    rng = np.random.default_rng(1)
    xi, eta = rng.uniform(-5e-3, 5e-3, (2, 2000))
    phi = rng.uniform(-1.0, 1.0, 2000)
    pick = np.linspace(0, 1999, args.sample).astype(int)
    for n in (10, 20, 40):
        t_pkg, F = best_time(lambda: ws.fastsim(a, b, N, mu, G, xi, eta, phi, nx=n, ny=n),
                             args.repeat)
        t_np, R = best_time(lambda: [ref.fastsim_numpy(a, b, N, mu, xi[i], eta[i], phi[i],
                                                       nx=n, ny=n) for i in pick], 1)
        per_pkg, per_np = t_pkg / len(xi), t_np / len(pick)
        diff = max(abs(F[0][i] - r[0]) + abs(F[1][i] - r[1]) for i, r in zip(pick, R))
        print(f"FASTSIM {n}x{n}:  package {per_pkg * 1e6:8.1f} us   NumPy {per_np * 1e6:8.1f} us"
              f"   ratio {per_np / per_pkg:6.0f}x   max |F difference| {diff:.1e} N")
    A = rng.uniform(0.5, 2.0, 200)
    B = rng.uniform(0.2, 30.0, 200)
    t_pkg, h = best_time(lambda: ws.hertz_contact(N, A, B), args.repeat)
    t_sc, _ = best_time(lambda: [ref.hertz_reference(N, A[i], B[i]) for i in range(20)], 1)
    print(f"Hertz ellipse:  package {t_pkg / 200 * 1e6:8.2f} us   SciPy brentq "
          f"{t_sc / 20 * 1e6:8.1f} us   ratio {t_sc / 20 / (t_pkg / 200):6.0f}x")


if __name__ == "__main__":
    main()
