"""A second contact search for the tests and the benchmarks: the model's geometry (docs/model.md
section 10) written again in NumPy and SciPy, by brute force."""
import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq, minimize_scalar

from wheelset.contact import FACE_TO_TAPING_LINE

R0, FB, GAUGE, DEPTH = 0.46, 1.360, 1.435, 0.014
A = FB / 2 + FACE_TO_TAPING_LINE


def rail_in_side_coordinates(rail, inclination=0.0, depth=DEPTH):
    """The rail's spline in side coordinates (u outward, v up), as the model places it:
    inclined, the top at 0, the gauge point at GAUGE / 2 (written here again)."""
    c, s = np.cos(inclination), np.sin(inclination)
    u, v = rail.s * c - rail.z * s, rail.s * s + rail.z * c
    top = int(np.argmax(v))
    lo, hi = top, top
    while lo > 0 and u[lo - 1] < u[lo]:
        lo -= 1
    while hi + 1 < len(u) and u[hi + 1] > u[hi]:
        hi += 1
    u, v = u[lo:hi + 1], v[lo:hi + 1]
    k = top - lo
    sp = CubicSpline(u, v, bc_type="natural")
    # the top: the spline's highest point, where its slope vanishes next to the highest knot
    tops = [t for t in sp.derivative().roots(extrapolate=False)
            if u[max(k - 1, 0)] <= t <= u[min(k + 1, len(u) - 1)]]
    v_top = max([v[k]] + [float(sp(t)) for t in tops])
    # the gauge point: on the spline, depth below the top, the inner crossing nearest the top
    inner = np.nonzero(v[:k + 1] <= v_top - depth)[0][-1]
    ug = brentq(lambda t: float(sp(t)) - (v_top - depth), u[inner], u[inner + 1], xtol=1e-16)
    return CubicSpline(u + GAUGE / 2 - ug, v - v_top, bc_type="natural")


class BruteForce:
    """A second search: the gap of each side on 40,001 wheel points, the least refined by
    SciPy's bounded minimiser, the roll by brentq.  ``wheel`` is a profile or a pair
    (left, right)."""

    def __init__(self, wheel, rail, inclination=0.0, depth=DEPTH, radii=(R0, R0)):
        pair = wheel if isinstance(wheel, (tuple, list)) else (wheel, wheel)
        self.ws = [CubicSpline(p.s, p.z, bc_type="natural") for p in pair]
        self.w = self.ws[1]
        self.r = rail_in_side_coordinates(rail, inclination, depth)
        self.ss = [np.linspace(p.s[0], p.s[-1], 40001) for p in pair]
        self.s = self.ss[1]
        self.radii = radii

    def gap(self, s, d, p, r0=R0, side=1):
        ub, vb = A + s, -(r0 + self.ws[side](s))
        u = d + ub * np.cos(p) - vb * np.sin(p)
        v = ub * np.sin(p) + vb * np.cos(p)
        lo, hi = self.r.x[0], self.r.x[-1]
        return np.where((u >= lo) & (u <= hi), v - self.r(np.clip(u, lo, hi)), np.inf)

    def least(self, d, p, r0=R0, side=1):
        ss = self.ss[side]
        g = self.gap(ss, d, p, r0, side)
        k = int(np.argmin(g))
        h = ss[1] - ss[0]
        res = minimize_scalar(lambda s: float(self.gap(s, d, p, r0, side)),
                              bounds=(ss[k] - h, ss[k] + h), method="bounded",
                              options={"xatol": 1e-14})
        return (res.fun, res.x) if res.fun < g[k] else (g[k], ss[k])

    def at(self, y):
        rl, rr = self.radii
        F = lambda phi: self.least(-y, -phi, rl, 0)[0] - self.least(y, phi, rr, 1)[0]
        phi = brentq(F, -0.05, 0.05, xtol=1e-16)
        (gl, sl), (gr, sr) = self.least(-y, -phi, rl, 0), self.least(y, phi, rr, 1)
        return {"roll": phi, "s_left": sl, "s_right": sr,
                "dr": float(rr + self.ws[1](sr) - rl - self.ws[0](sl)),
                "height": -0.5 * (gl + gr)}

    def second_gap(self, y, phi, side=1):
        """How far the next local minimum of a side's gap is from contact (inf if none) at
        the roll phi: every local minimum of the 40,001-point scan that a local maximum
        separates from the least, refined by SciPy's bounded minimiser."""
        rl, rr = self.radii
        d, p, r0 = (y, phi, rr) if side else (-y, -phi, rl)
        ss = self.ss[side]
        g = self.gap(ss, d, p, r0, side)
        h = ss[1] - ss[0]
        loc = np.nonzero((g[1:-1] <= g[:-2]) & (g[1:-1] <= g[2:]) & np.isfinite(g[1:-1]))[0] + 1
        refined = []
        for k in loc:
            res = minimize_scalar(lambda s: float(self.gap(s, d, p, r0, side)),
                                  bounds=(ss[k] - h, ss[k] + h), method="bounded",
                                  options={"xatol": 1e-14})
            refined.append((min(res.fun, g[k]), k))
        least, kl = min(refined)
        others = []
        for gk, k in refined:
            between = g[min(k, kl):max(k, kl) + 1]
            if k != kl and between.max() > max(gk, least):
                others.append(gk)
        return min(others) - least if others else np.inf
