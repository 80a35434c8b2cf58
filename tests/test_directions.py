"""Limit directions on Sigma (docs/model.md section 4) against independent references.

The poster's claims are tested, not assumed: on 1e5 random points per regime
of Figure 4, a repelling direction exists exactly outside (12), it is unique
and equals the closed form of fact 3; the count is 2 or 4; and a brute-force
scan of eq (10) finds the same roots.
"""
import numpy as np
import pytest

import wheelset as ws
from reference import PQ, random_normalized, slip, udot, uphidot

TWO_PI = 2 * np.pi


def random_points(rng, qt, n):
    """Points spread over (12), with a share near the origin (inside the astroid)."""
    om, lam, eta, ax, ay, ka = qt
    X = ka * eta / abs(ax**2 - om**2)
    Y = ka / abs(ay**2 - om**2)
    scale = 10.0 ** rng.uniform(-3, 0.6, n)
    th = rng.uniform(0, TWO_PI, n)
    return X * scale * np.cos(th), Y * scale * np.sin(th)


def mu_repelling(qt, x, y):
    """Root mu_r > 0 of F(mu) = 1 by bisection (docs/model.md section 4, fact 3)."""
    P, Q = PQ(qt, x, y)
    a, b = qt[5] * qt[2], qt[5]
    lo = np.zeros_like(P)
    hi = np.hypot(P, Q)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        F = (P / (mid + a)) ** 2 + (Q / (mid + b)) ** 2
        lo = np.where(F > 1, mid, lo)
        hi = np.where(F > 1, hi, mid)
    mu = 0.5 * (lo + hi)
    return mu, np.arctan2(Q / (mu + b), P / (mu + a)) % TWO_PI


def angle_diff(a, b):
    d = np.abs(a - b) % TWO_PI
    return np.minimum(d, TWO_PI - d)


def scan_roots(qt, x, y, n_grid=2048):
    """Brute force: sign changes of eq (10) on a grid, refined by bisection."""
    phi = np.linspace(0, TWO_PI, n_grid + 1)
    h = uphidot(qt, phi[None, :], x[:, None], y[:, None])
    sign = np.signbit(h)
    change = sign[:, :-1] != sign[:, 1:]
    count = change.sum(axis=1)
    rows, cols = np.nonzero(change)
    lo, hi = phi[cols], phi[cols + 1]
    hlo = uphidot(qt, lo, x[rows], y[rows])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        hm = uphidot(qt, mid, x[rows], y[rows])
        same = np.signbit(hm) == np.signbit(hlo)
        lo, hlo = np.where(same, mid, lo), np.where(same, hm, hlo)
        hi = np.where(same, hi, mid)
    return count, rows, 0.5 * (lo + hi)


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_poster_claims_on_1e5_points(rng, regime):
    n_sets, n_pts = 20, 5000
    for _ in range(n_sets):
        qt = random_normalized(rng, regime)
        q = ws.Normalized(*qt)
        x, y = random_points(rng, qt, n_pts)
        d = ws.limit_directions(q, x, y)
        assert d.phi.shape == (n_pts, 4) and d.count.shape == (n_pts,)
        assert np.isin(d.count, [2, 4]).all()
        valid = ~np.isnan(d.phi)
        assert (valid.sum(axis=1) == d.count).all()
        # ascending, in [0, 2 pi), udot* is eq (11) there and eq (10) vanishes
        assert (np.diff(d.phi, axis=1)[valid[:, 1:]] > 0).all()
        assert ((d.phi[valid] >= 0) & (d.phi[valid] < TWO_PI)).all()
        P, Q = PQ(qt, x, y)
        size = (np.abs(P) + np.abs(Q) + qt[5] * qt[2])[:, None] * np.ones((1, 4))
        res = uphidot(qt, d.phi, x[:, None], y[:, None])
        assert (np.abs(res[valid]) <= 1e-13 * size[valid]).all()
        np.testing.assert_allclose(d.udot[valid], udot(qt, d.phi, x[:, None], y[:, None])[valid],
                                   rtol=0, atol=1e-13 * size.max())
        # 4 directions exactly inside the astroid (margin: exclude a thin shell)
        K = abs(qt[5] * (qt[2] - 1))
        ast = (np.abs(P) ** (2 / 3) + np.abs(Q) ** (2 / 3)) / K ** (2 / 3)
        clear = np.abs(ast - 1) > 1e-8
        assert ((d.count == 4) == (ast < 1))[clear].all()
        # fact 2: a repelling direction exists exactly outside (12); fact 3: unique
        S = slip(qt, x, y) / (qt[5] * qt[2]) ** 2
        n_rep = d.repelling.sum(axis=1)
        clear = np.abs(S) > 1e-9
        assert ((n_rep == 1) == (S > 0))[clear].all()
        assert (n_rep <= 1).all()
        # ... and it is the closed form of fact 3
        out = S > 1e-9
        mu_r, f_r = mu_repelling(qt, x[out], y[out])
        rep_phi = np.nansum(np.where(d.repelling[out], d.phi[out], np.nan), axis=1)
        rep_udot = np.nansum(np.where(d.repelling[out], d.udot[out], np.nan), axis=1)
        assert angle_diff(rep_phi, f_r).max() < 1e-12
        np.testing.assert_allclose(rep_udot, mu_r, rtol=1e-10, atol=1e-13 * size.max())
        r = ws.repelling_direction(q, x, y)
        assert np.isnan(r[S < -1e-9]).all()
        assert angle_diff(r[out], f_r).max() < 1e-12


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_against_brute_force_scan(rng, regime):
    for _ in range(4):
        qt = random_normalized(rng, regime)
        x, y = random_points(rng, qt, 3000)
        d = ws.limit_directions(ws.Normalized(*qt), x, y)
        count, rows, roots = scan_roots(qt, x, y)
        # the grid can miss two roots closer than its spacing: only there may it differ
        gap = np.nanmin(np.where(d.count[:, None] > 1,
                                 angle_diff(d.phi, np.roll(d.phi, 1, axis=1)), np.inf), axis=1)
        agree = count == d.count
        assert (agree | (gap < 2 * TWO_PI / 2048)).all()
        # each refined scan root is one of ours; where the root is simple, to 1e-12
        P, Q = PQ(qt, x, y)
        size = np.abs(P) + np.abs(Q) + qt[5] * qt[2]
        err = np.min(angle_diff(d.phi[rows], roots[:, None]), axis=1,
                     initial=np.inf, where=~np.isnan(d.phi[rows]))
        cos_, sin_ = np.cos(roots), np.sin(roots)
        k = qt[5] * (qt[2] - 1)
        slope = np.abs(-Q[rows] * sin_ - P[rows] * cos_ + k * (cos_**2 - sin_**2)) / size[rows]
        simple = slope > 1e-3
        assert err[simple].max() < 1e-12
        assert err.max() < 1e-6


def test_special_points():
    q = ws.Normalized(omega=1.0, lam=3.0, eta=2.5, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    # origin, eta != 1: eq (10) is kappa (eta-1) sin cos: the four axis directions
    d = ws.limit_directions(q, 0.0, 0.0)
    assert d.count == 4
    np.testing.assert_allclose(d.phi, [0, np.pi / 2, np.pi, 3 * np.pi / 2], atol=1e-15)
    np.testing.assert_allclose(d.udot, [-2.5, -1, -2.5, -1], rtol=1e-15)
    # origin, eta = 1: every direction is invariant
    q1 = ws.Normalized(omega=1.0, lam=3.0, eta=1.0, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    assert ws.limit_directions(q1, 0.0, 0.0).count == 0
    # eta = 1 elsewhere: +-(P, Q)/|(P, Q)|
    x, y = 0.3, -0.2
    P, Q = -(4 - 1) * x, -(2.25 - 1) * y
    d = ws.limit_directions(q1, x, y)
    expected = np.sort(np.array([np.arctan2(Q, P), np.arctan2(-Q, -P)]) % TWO_PI)
    np.testing.assert_allclose(d.phi[:2], expected, atol=1e-15)
    assert np.isclose(np.sort(d.udot[:2]), [-np.hypot(P, Q) - 1, np.hypot(P, Q) - 1]).all()
    # P = 0 (x = 0) and Q = 0 (y = 0): factorised forms, roots at pi included
    for xx, yy in [(0.0, 0.2), (0.0, 3.0), (0.2, 0.0), (3.0, 0.0), (0.0, -0.2), (-0.2, 0.0)]:
        d = ws.limit_directions(q, xx, yy)
        phi = d.phi[: d.count]
        assert np.abs(uphidot(q.values(), phi, xx, yy)).max() < 1e-15
        count, _, roots = scan_roots(q.values(), np.array([xx]), np.array([yy]), 4096)
        # the scan may see a root at a grid point twice or miss one at 0/2pi: compare sets
        assert all(angle_diff(phi, r).min() < 1e-9 for r in roots)
    assert np.pi in ws.limit_directions(q, 0.2, 0.0).phi
    assert np.pi in ws.limit_directions(q, 3.0, 0.0).phi


def test_near_p_zero_and_near_poles(rng):
    """Roots next to a pole of the secular equation keep full accuracy."""
    q = ws.Normalized(omega=1.0, lam=3.0, eta=4.0, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    qt = q.values()
    for eps in [1e-3, 1e-8, 1e-14, 1e-200, 1e-300]:
        for sx, sy in [(eps, 0.3), (0.3, eps), (eps, 2.0), (2.0, eps), (-eps, -0.3)]:
            d = ws.limit_directions(q, sx, sy)
            assert d.count in (2, 4)
            phi = d.phi[: d.count]
            P, Q = PQ(qt, sx, sy)
            assert np.abs(uphidot(qt, phi, sx, sy)).max() < 1e-14 * (abs(P) + abs(Q) + 3.0)
            # continuity: the directions at eps are close to those at exactly 0
            d0 = ws.limit_directions(q, sx if abs(sx) > 1e-2 else 0.0,
                                     sy if abs(sy) > 1e-2 else 0.0)
            if d0.count == d.count:
                assert angle_diff(phi, d0.phi[: d0.count]).max() < 1e-2 if eps > 1e-4 else \
                    angle_diff(phi, d0.phi[: d0.count]).max() < 10 * eps + 1e-15


def test_huge_and_tiny_coordinates():
    q = ws.Normalized(omega=1.0, lam=3.0, eta=2.5, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    qt = q.values()
    for s in [1e-300, 1e-150, 1e-20, 1e20, 1e150, 1e300]:
        x, y = 0.3 * s, -0.7 * s
        d = ws.limit_directions(q, x, y)
        if not np.isfinite(PQ(qt, x, y)).all():
            assert d.count == 0   # overflow in P, Q: reported, not a wrong answer
            continue
        assert d.count in (2, 4)
        phi = d.phi[: d.count]
        P, Q = PQ(qt, x, y)
        size = abs(P) + abs(Q) + 2.5
        assert np.abs(uphidot(qt, phi, x, y)).max() <= 1e-14 * size
    # huge: the directions tend to +-(P, Q); tiny: to the axes
    d = ws.limit_directions(q, 3e150, -7e150)
    P, Q = PQ(qt, 3e150, -7e150)
    assert angle_diff(d.phi[0], np.arctan2(Q, P) % TWO_PI) < 1e-12 or \
        angle_diff(d.phi[1], np.arctan2(Q, P) % TWO_PI) < 1e-12
    np.testing.assert_allclose(ws.limit_directions(q, 3e-300, 1e-300).phi,
                               [0, np.pi / 2, np.pi, 3 * np.pi / 2], atol=1e-12)


def test_near_double_roots():
    """On the astroid two roots merge; just inside they are both found."""
    q = ws.Normalized(omega=1.0, lam=3.0, eta=4.0, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    qt = q.values()
    K = 3.0
    for t in np.linspace(0.1, 1.4, 7):
        for shrink in [1 - 1e-3, 1 - 1e-6, 1 - 1e-9]:
            P, Q = K * np.cos(t) ** 3 * shrink, K * np.sin(t) ** 3 * shrink
            x, y = -P / (4 - 1), -Q / (2.25 - 1)
            d = ws.limit_directions(q, x, y)
            assert d.count == 4
            assert np.abs(uphidot(qt, d.phi, x, y)).max() < 1e-13 * (abs(P) + abs(Q) + K)
            d_out = ws.limit_directions(q, x * (1 + 2e-3), y * (1 + 2e-3))
            assert d_out.count == 2


def test_nan_and_shapes():
    q = ws.Wheelset.default().normalized()
    d = ws.limit_directions(q, np.nan, 0.0)
    assert d.count == 0 and np.isnan(d.phi).all()
    d = ws.limit_directions(q, np.zeros((3, 1)), np.zeros(5))
    assert d.phi.shape == (3, 5, 4) and d.count.shape == (3, 5)
    assert np.isnan(ws.repelling_direction(q, 0.0, 0.0))
    assert np.isnan(ws.repelling_direction(q, np.nan, 1.0))
    with pytest.raises(ValueError, match="broadcast"):
        ws.limit_directions(q, np.zeros(3), np.zeros(4))
    with pytest.raises(TypeError, match=r"\by\b"):
        ws.limit_directions(q, 0.0, "a")


def test_on_the_ellipse_mu_r_is_zero():
    """docs/model.md section 4: on (12), mu_r = 0 and f_r = (P/(kappa eta), Q/kappa)."""
    q = ws.Wheelset.default().normalized()
    qt = q.values()
    for th in np.linspace(0.1, 6.2, 9):
        x = q.kappa * q.eta * np.cos(th) / abs(q.alpha_x**2 - q.omega**2)
        y = q.kappa * np.sin(th) / abs(q.alpha_y**2 - q.omega**2)
        P, Q = PQ(qt, x, y)
        f = np.arctan2(Q / q.kappa, P / (q.kappa * q.eta)) % TWO_PI
        r = ws.repelling_direction(q, x, y)
        if np.isnan(r):      # rounding put the point just inside
            assert ws.slip_function(q, x, y) < 0
            assert abs(slip(qt, x, y)) < 1e-12 * (q.kappa * q.eta) ** 2
            continue
        assert angle_diff(r, f) < 1e-7
        assert abs(ws.udot_limit(q, r, x, y)) < 1e-6


def test_threads_give_the_same_numbers(rng):
    """Large calls are split over threads; the result must not depend on it,
    for 1-D, 2-D broadcast and mixed-dtype inputs."""
    q = ws.Normalized(omega=1.0, lam=3.0, eta=4.0, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    x = rng.uniform(-1.5, 1.5, 70_000)
    y = rng.uniform(-1.5, 1.5, 70_000)
    cases = [(x, y), (x[:, None], y[None, :3].astype(np.float32)), (x.reshape(700, 100), 0.25)]
    for a, b in cases:
        one = ws.limit_directions(q, a, b, threads=1)
        for nt in (2, 3, None):
            many = ws.limit_directions(q, a, b, threads=nt)
            for name in ("phi", "udot", "dphi", "count"):
                np.testing.assert_array_equal(getattr(many, name), getattr(one, name))
        np.testing.assert_array_equal(ws.repelling_direction(q, a, b, threads=3),
                                      ws.repelling_direction(q, a, b, threads=1))
    for bad, exc in [(0, ValueError), (-2, ValueError), (1.5, TypeError), ("2", TypeError),
                     (True, TypeError)]:
        with pytest.raises(exc, match="threads"):
            ws.limit_directions(q, x, y, threads=bad)
        with pytest.raises(exc, match="threads"):
            ws.repelling_direction(q, x, y, threads=bad)
    assert x.flags.writeable and np.isfinite(x).all()   # inputs untouched


def test_vectorised_blocks_match_single_points(rng):
    """Arrays go through the core in chunks of 64 points, four at a time
    (vectorised), the points with middle roots gathered within a chunk; each
    point alone goes through the scalar code.  The numbers are the same to
    the bit, special points mixed in included, and so is a strided view."""
    q = ws.Normalized(omega=1.0, lam=3.0, eta=4.0, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    x = rng.uniform(-1.5, 1.5, 4001)
    y = rng.uniform(-1.5, 1.5, 4001)
    x[::37] = 0.0
    y[::41] = 0.0
    x[5::53] = 1e-200
    y[7::59] = 1e200
    x[9::61] = np.nan
    many = ws.limit_directions(q, x, y, threads=1)
    strided = ws.limit_directions(q, x[::3], y[::3], threads=1)
    assert np.array_equal(strided.phi, many.phi[::3], equal_nan=True)
    for i in range(len(x)):
        one = ws.limit_directions(q, x[i], y[i])
        for name in ("phi", "udot", "dphi"):
            assert np.array_equal(getattr(one, name), getattr(many, name)[i], equal_nan=True)
        assert one.count == many.count[i]


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_kind_and_angle_stability_against_the_scan(rng, regime):
    """LimitDirections.kind, .attracting and .angle_stable against a
    classification made from the brute-force scan alone: a root is repelling
    where eq (11) (the NumPy formula) is positive there, and stable for the
    angle where eq (10) falls through zero as phi grows (its sign on the
    grid goes from + to -)."""
    for _ in range(3):
        qt = random_normalized(rng, regime)
        x, y = random_points(rng, qt, 2000)
        d = ws.limit_directions(ws.Normalized(*qt), x, y)
        n_grid = 2048
        count, rows, roots = scan_roots(qt, x, y, n_grid)
        step = TWO_PI / n_grid
        falling = uphidot(qt, roots + 0.25 * step, x[rows], y[rows]) < \
            uphidot(qt, roots - 0.25 * step, x[rows], y[rows])
        repelling = udot(qt, roots, x[rows], y[rows]) > 0
        # expected kind per point: 2 with a repelling root, else 1 (counts are 2 or 4)
        rep_any = np.zeros(len(x), bool)
        np.logical_or.at(rep_any, rows, repelling)
        ok = count == d.count
        assert ok.mean() > 0.99
        assert (d.kind[ok] == np.where(rep_any, 2, 1)[ok]).all()
        # each scan root against the direction of ours nearest to it
        j = np.nanargmin(np.where(np.isnan(d.phi[rows]), np.inf,
                                  angle_diff(d.phi[rows], roots[:, None])), axis=1)
        near = angle_diff(d.phi[rows, j], roots) < 1e-9
        # away from near-double roots, where the grid cannot tell the slope
        P, Q = PQ(qt, x, y)
        k = qt[5] * (qt[2] - 1)
        c, s = np.cos(roots), np.sin(roots)
        slope = np.abs(-Q[rows] * s - P[rows] * c + k * (c**2 - s**2)) / \
            (np.abs(P[rows]) + np.abs(Q[rows]) + qt[5] * qt[2])
        sel = near & ok[rows] & (slope > 1e-3)
        assert sel.mean() > 0.95
        assert (d.angle_stable[rows, j][sel] == falling[sel]).all()
        assert (d.attracting[rows, j][sel] == ~repelling[sel]).all()
        assert (d.repelling[rows, j][sel] == repelling[sel]).all()
