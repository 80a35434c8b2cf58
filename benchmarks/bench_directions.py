"""Limit directions: wheelset's C solver against what a NumPy user would write.

The NumPy peer solves eq (10) as the quartic in t = tan(phi/2),
    -Q t^4 - 2 (P + k) t^3 + 2 (k - P) t + Q = 0,   k = kappa (eta - 1),
through stacked companion matrices and np.linalg.eigvals, keeps the real
roots and evaluates eq (11) there.  Both run on the same 2e5 points in one
process; the script prints points per second and the speed ratio, for
wheelset on all the machine's cores (its default) and on one.

    python benchmarks/bench_directions.py [--points N] [--repeat R]
"""
from __future__ import annotations

import argparse
import os

# OpenBLAS's idle worker threads would compete with the measured threads on a
# small machine; the NumPy peer's 4 x 4 eigvals run on one thread either way.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import wheelset as ws  # noqa: E402

from _peers import best_time  # noqa: E402


def numpy_directions(q: ws.Normalized, x: np.ndarray, y: np.ndarray):
    om, lam, eta, ax, ay, ka = q.omega, q.lam, q.eta, q.alpha_x, q.alpha_y, q.kappa
    P = -(ax**2 - om**2) * x
    Q = -(ay**2 - om**2) * y
    k = ka * (eta - 1)
    coeffs = np.stack([-Q, -2 * (P + k), np.zeros_like(P), 2 * (k - P), Q], axis=-1)
    n = len(x)
    comp = np.zeros((n, 4, 4))
    comp[:, 1:, :-1] = np.eye(3)
    comp[:, :, -1] = -(coeffs[:, :0:-1] / coeffs[:, :1])
    t = np.linalg.eigvals(comp)
    real = np.abs(t.imag) <= 1e-9 * (1 + np.abs(t.real))
    phi = np.where(real, (2 * np.arctan(t.real)) % (2 * np.pi), np.nan)
    phi.sort(axis=-1)
    udot = P[:, None] * np.cos(phi) + Q[:, None] * np.sin(phi) - ka * (
        eta * np.cos(phi) ** 2 + np.sin(phi) ** 2)
    return phi, udot, real.sum(axis=-1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    q = ws.Normalized(omega=1.0, lam=3.0, eta=4.0, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    x = rng.uniform(-1.5, 1.5, args.points)
    y = rng.uniform(-1.5, 1.5, args.points)

    t_ws, d = best_time(lambda: ws.limit_directions(q, x, y), args.repeat)
    t_1, d1 = best_time(lambda: ws.limit_directions(q, x, y, threads=1), args.repeat)
    assert np.array_equal(d.phi, d1.phi, equal_nan=True)
    t_np, (phi_np, udot_np, count_np) = best_time(lambda: numpy_directions(q, x, y),
                                                 args.repeat)
    same = count_np == d.count
    err = np.nanmax(np.abs(phi_np[same] - d.phi[same]))
    print(f"points                      {args.points}")
    print(f"wheelset.limit_directions   {t_ws * 1e3:9.2f} ms   {args.points / t_ws:12.4g} points/s"
          f"   ({os.cpu_count()} threads)")
    print(f"  the same, threads=1        {t_1 * 1e3:9.2f} ms   {args.points / t_1:12.4g} points/s")
    print(f"numpy companion + eigvals   {t_np * 1e3:9.2f} ms   {args.points / t_np:12.4g} points/s")
    print(f"speed ratio (numpy / wheelset)   {t_np / t_ws:.1f}x   (target >= 30x); "
          f"single-threaded {t_np / t_1:.1f}x")
    print(f"counts agree on {same.mean() * 100:.3f}% of points; "
          f"max angle difference there {err:.2e} rad")


if __name__ == "__main__":
    main()
