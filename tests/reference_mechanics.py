"""Contact mechanics written again in NumPy and SciPy, for the tests and the benchmarks:
Hertz's ellipse by SciPy's elliptic integrals and brentq, FASTSIM over all strips at once,
Polach's formula (docs/model.md section 11)."""
import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

import wheelset as ws

E, NU = 2.1e11, 0.28
E_STAR = E / (2 * (1 - NU**2))
G = E / (2 * (1 + NU))


def hertz_reference(N, A, B):
    """Johnson (1985) section 4.2 written again: e^2 from B/A with SciPy's integrals and
    brentq, then a^3 = 3 N (K - E) / (2 pi E* A e^2), b = a sqrt(1 - e^2)."""
    lo, hi = min(A, B), max(A, B)
    rho = hi / lo

    def ratio(m):   # B/A of the ellipse with e^2 = m, A along the major axis
        return (ellipe(m) / (1 - m) - ellipk(m)) / (ellipk(m) - ellipe(m)) - rho

    m = 0.0 if rho == 1 else brentq(ratio, 1e-12, 1 - 1e-15, xtol=1e-300, rtol=1e-15)
    KmE_m = np.pi / 4 if m == 0 else (ellipk(m) - ellipe(m)) / m
    major = (3 * N * KmE_m / (2 * np.pi * E_STAR * lo)) ** (1 / 3)
    minor = major * np.sqrt(1 - m)
    p0 = 3 * N / (2 * np.pi * major * minor)
    approach = p0 * minor * ellipk(m) / E_STAR
    a, b = (major, minor) if A <= B else (minor, major)
    return a, b, p0, approach


def fastsim_numpy(a, b, N, mu, xi, eta, phi, nu=NU, nx=40, ny=40):
    """FASTSIM written again with NumPy, all strips at once: the flexibilities from the
    linear theory, the tractions at the elements' centres marched from each strip's
    leading edge, bounded by mu p with the parabolic pressure, the forces by the
    midpoint rule."""
    c11, c22, c23, _ = ws.kalker_coefficients(a / b, nu)
    L1, L2 = 8 * a / (3 * c11 * G), 8 * a / (3 * c22 * G)
    L3 = np.pi * a * np.sqrt(a / b) / (4 * c23 * G)
    dy = 2 * b / ny
    y = -b + (np.arange(ny) + 0.5) * dy
    ay = a * np.sqrt(1 - (y / b) ** 2)
    dx = 2 * ay / nx
    xc = ay[:, None] - dx[:, None] * (np.arange(nx)[None, :] + 0.5)
    prev = np.c_[ay, xc[:, :-1]]                                     # where each step starts
    px, py = np.zeros((ny, nx)), np.zeros((ny, nx))
    shape = np.maximum(0, 1 - (xc / a) ** 2 - (y[:, None] / b) ** 2)
    pmax = N / (shape * dx[:, None] * dy).sum()        # the discrete pressure sums to N
    qx0, qy0 = np.zeros(ny), np.zeros(ny)
    for i in range(nx):
        h = prev[:, i] - xc[:, i]
        qx = qx0 - (xi / L1 - phi * y / L3) * h
        qy = qy0 - eta / L2 * h - phi / L3 * 0.5 * (prev[:, i] ** 2 - xc[:, i] ** 2)
        bound = mu * pmax * np.maximum(0, 1 - (xc[:, i] / a) ** 2 - (y / b) ** 2)
        q = np.hypot(qx, qy)
        scale = np.where(q > bound, bound / np.where(q > 0, q, 1), 1.0)
        qx0, qy0 = qx * scale, qy * scale
        px[:, i], py[:, i] = qx0, qy0
    area = dx[:, None] * dy
    return (px * area).sum(), (py * area).sum(), ((xc * py - y[:, None] * px) * area).sum()


def polach_numpy(N, a, b, xi, eta, speed, law):
    mu0, A, B, kA, kS = law
    c11, c22, _, _ = ws.kalker_coefficients(a / b, NU)
    s = np.hypot(xi, eta)
    mu = mu0 * ((1 - A) * np.exp(-B * speed * s) + A)
    C = 3 * G / (8 * a) * np.hypot(c11 * xi / s, c22 * eta / s)
    eps = 2 / 3 * C * np.pi * a**2 * b * s / (N * mu)
    F = 2 * N * mu / np.pi * (kA * eps / (1 + (kA * eps) ** 2) + np.arctan(kS * eps))
    return -F * xi / s, -F * eta / s
