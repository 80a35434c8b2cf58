"""Where the Coulomb simulator's steps go: a histogram by creep speed.

For the simulate tests' four cases and the benchmark's case (15 time units,
rtol 1e-10), the steps of a slip phase binned by u / scale at their ends
(scale = kappa / max(omega, alpha_x, alpha_y), the velocity scale of the
layer), with the band of Radau steps next to Sigma and the 8(5,3) pair above
it (default) and without them
(band=False: Dormand-Prince 5(4) throughout, the method of wheelset 0.1), in
one run.  Without t_eval every step end is a sample, so the samples count
the accepted steps (rejected ones are in the totals only).

    python benchmarks/step_histogram.py
"""
from __future__ import annotations

import numpy as np

import wheelset as ws

CASES = [
    ("regime 1", (2.0, 3.0, 1.5, 3.0, 1.0, 1.0), (0.0, 0.0, 0.0, 0.5)),
    ("regime 2", (1.5, 3.0, 1.5, 1.6, 1.0, 1.0), (0.5, 0.3, 0.0, 0.96)),
    ("regime 3", (1.4, 3.0, 1.5, 1.0, 1.5, 1.0), (0.0, 0.0, 0.0, 1.1)),
    ("CROSS", (2.0, 3.0, 4.0, 2.0, 1.5, 1.0), (0.5, 0.3, 0.0, 0.686)),
    ("benchmark", (1.0, 3.0, 2.0, 1.2, 0.8, 1.0), (0.0, 0.0, 0.0, 1.3)),
]
EDGES = np.array([0.0, 1e-8, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, np.inf])
T = 15.0


def start(q: ws.Normalized, z0: tuple) -> np.ndarray:
    """The start; a rolling start's y is given in units of A_max (regime 3, benchmark)."""
    z = np.array(z0, float)
    if z[0] == z[1] == 0.0 and z[3] > 1.0:
        z[3] *= ws.amplitude_limits(q)[2]
    return z


def main() -> None:
    labels = ["<1e-8", "1e-8..", "1e-6..", "1e-5..", "1e-4..", "1e-3..", "1e-2..", ">=0.1"]
    print(f"{'case':<10} {'method':<6} {'steps':>6} {'f-evals':>8}  slip steps by u/scale: "
          + " ".join(f"{x:>7}" for x in labels))
    totals = {True: 0, False: 0}
    for name, qt, z0 in CASES:
        q = ws.Normalized(*qt)
        z = start(q, z0) if name in ("regime 3", "benchmark") else np.array(z0, float)
        scale = q.kappa / max(q.omega, q.alpha_x, q.alpha_y)
        for band in (False, True):
            tr = ws.simulate(q, z, T, band=band)
            slip = tr.mode == ws.Mode.SLIP
            h, _ = np.histogram(tr.u[slip] / scale, EDGES)
            totals[band] += tr.steps
            print(f"{name:<10} {'band' if band else 'DP5':<6} {tr.steps:6d} {tr.nfev:8d}  "
                  f"{'':22}" + " ".join(f"{x:7d}" for x in h))
    print(f"\ntotal steps: Dormand-Prince throughout {totals[False]}, with the band "
          f"{totals[True]}: {totals[False] / totals[True]:.2f}x fewer (target >= 3x)")


if __name__ == "__main__":
    main()
