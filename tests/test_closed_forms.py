"""Closed forms (12)-(14) and limits (10)-(11) against NumPy formulas."""
import numpy as np
import pytest

import wheelset as ws
from reference import amplitudes, random_normalized, rolling_solution, slip, udot, uphidot

RTOL = 1e-12


def layouts(a):
    """The same values in the memory layouts and dtypes a user may pass."""
    a = np.asarray(a, dtype=np.float64)
    yield "contiguous", a, a
    yield "list", a.tolist(), a
    yield "big-endian", a.astype(">f8"), a
    yield "fortran", np.asfortranarray(a), a
    big = np.zeros(a.shape + (3,))
    big[..., 1] = a
    yield "strided", big[..., 1], a
    yield "float32", a.astype(np.float32), a.astype(np.float32).astype(np.float64)
    yield "object", a.astype(object), a
    yield "int", np.round(a * 100).astype(np.int64), np.round(a * 100)


def close(actual, expected, rtol=RTOL, scale=None):
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape
    err = np.abs(actual - expected)
    bound = rtol * (np.abs(expected) if scale is None else scale)
    assert np.all(err <= bound), float(np.max(err / np.maximum(bound, 1e-300)))


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_slip_function_matches_formula(rng, regime):
    for _ in range(20):
        qt = random_normalized(rng, regime)
        q = ws.Normalized(*qt)
        x = rng.normal(size=(7, 5))
        y = rng.normal(size=(5,))
        om, lam, eta, ax, ay, ka = qt
        for name, xs, xv in layouts(x):
            # scale: the terms of (12), so cancellation near the ellipse is fair
            scale = ((ax**2 - om**2) ** 2 * xv**2 + eta**2 * (ay**2 - om**2) ** 2 * y**2
                     + (ka * eta) ** 2)
            close(ws.slip_function(q, xs, y), slip(qt, xv, y), scale=scale)


def test_amplitude_limits_match_formula(rng):
    for _ in range(50):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        omega = rng.uniform(0, 10, size=(3, 4))
        for name, o, ov in layouts(omega):
            got = ws.amplitude_limits(q, o)
            for g, e in zip(got, amplitudes(qt, ov)):
                close(g, e)
        # default omega is q.omega, scalar in, float out
        a1, a2, am = ws.amplitude_limits(q)
        assert isinstance(a1, float) and isinstance(am, float)
        close(am, amplitudes(qt, qt[0])[2])


def test_amplitude_resonances_are_infinite():
    q = ws.Normalized(omega=1.0, lam=3.0, eta=1.5, alpha_x=2.0, alpha_y=1.5, kappa=1.0)
    with np.errstate(all="raise"):
        a1, a2, am = ws.amplitude_limits(q, [2.0, 1.5])
    assert np.isinf(a1[0]) and np.isfinite(a2[0]) and am[0] == a2[0]
    assert np.isinf(a2[1]) and am[1] == a1[1]


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_a_max_is_largest_rolling_ellipse_inside_12(rng, regime):
    """docs/model.md section 5: the rolling ellipse (8) of amplitude A_max touches (12) from inside."""
    th = np.linspace(0, 2 * np.pi, 20001)
    for _ in range(30):
        qt = random_normalized(rng, regime)
        q = ws.Normalized(*qt)
        a_max = ws.amplitude_limits(q)[2]
        lam = qt[1]
        for factor, inside in [(1 - 1e-9, True), (1 + 1e-6, False)]:
            A = a_max * factor
            s = ws.slip_function(q, A * np.cos(th) / lam, A * np.sin(th))
            assert (np.max(s) < 0) == inside


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_crossover_frequencies_are_where_a1_equals_a2(rng, regime):
    for _ in range(100):
        qt = random_normalized(rng, regime)
        q = ws.Normalized(*qt)
        w1, w2 = ws.crossover_frequencies(q)
        om, lam, eta, ax, ay, ka = qt
        a1, a2, _ = amplitudes(qt, w1)
        assert abs(a1 - a2) <= 1e-10 * a1
        # omega_I lies between the two resonances
        assert min(ax, ay) <= w1 <= max(ax, ay)
        if regime == 1:
            assert np.isnan(w2)
        else:
            a1, a2, _ = amplitudes(qt, w2)
            assert abs(a1 - a2) <= 1e-10 * a1
        assert ws.regime(q) == regime


def test_crossover_frequencies_are_the_only_crossings(rng):
    """A sign change of A_1 - A_2 on a fine grid happens only at omega_I, omega_II."""
    for _ in range(30):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        w = np.linspace(1e-3, 3 * max(qt[3], qt[4]), 200001)
        a1, a2, _ = amplitudes(qt, w)
        d = np.log(a1) - np.log(a2)
        idx = np.nonzero(np.diff(np.sign(d)))[0]
        found = np.sort(np.array([x for x in ws.crossover_frequencies(q) if np.isfinite(x)]))
        crossings = w[idx]
        assert len(crossings) == len(found)
        assert np.all(np.abs(crossings - found) <= 2 * (w[1] - w[0]))


def test_limits_match_formulas(rng):
    for _ in range(50):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        phi = rng.uniform(-7, 7, size=(4, 1, 3))
        x = rng.normal(size=(2, 1))
        y = rng.normal(size=(3,))
        P, Q = -(qt[3] ** 2 - qt[0] ** 2) * x, -(qt[4] ** 2 - qt[0] ** 2) * y
        scale = np.abs(P) + np.abs(Q) + qt[5] * max(qt[2], 1)
        for name, ps, pv in layouts(phi):
            close(ws.udot_limit(q, ps, x, y), udot(qt, pv, x, y), scale=scale)
            close(ws.uphidot_limit(q, ps, x, y), uphidot(qt, pv, x, y), scale=scale)


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_rolling_exit_is_the_first_crossing(rng, regime):
    """The exit time solves (8) = (12) exactly and nothing earlier crosses."""
    for _ in range(100):
        qt = random_normalized(rng, regime)
        q = ws.Normalized(*qt)
        lam, eta, ka = qt[1], qt[2], qt[5]
        a_max = ws.amplitude_limits(q)[2]
        A = a_max * rng.uniform(1.01, 3.0)
        th0 = rng.uniform(0, 2 * np.pi)
        x0, y0 = A * np.cos(th0) / lam, A * np.sin(th0)
        t, xe, ye = ws.rolling_exit(q, x0, y0)
        if slip(qt, x0, y0) > 0:
            assert t == 0 and (xe, ye) == (x0, y0)
            continue
        assert 0 <= t <= np.pi / qt[0] + 1e-12
        xr, yr = rolling_solution(qt, x0, y0, t)
        assert abs(xr - xe) <= 1e-11 * A and abs(yr - ye) <= 1e-11 * A
        assert abs(slip(qt, xe, ye)) <= 1e-10 * (ka * eta) ** 2
        ts = np.linspace(0, t, 2001)[:-1]
        assert np.all(slip(qt, *rolling_solution(qt, x0, y0, ts)) < 1e-9 * (ka * eta) ** 2)
        # just after the exit the orbit is outside (12)
        xa, ya = rolling_solution(qt, x0, y0, t + 1e-6 / qt[0])
        assert slip(qt, xa, ya) > 0


def test_rolling_exit_below_a_max_never(rng):
    for _ in range(100):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        a_max = ws.amplitude_limits(q)[2]
        th = rng.uniform(0, 2 * np.pi, 10)
        A = a_max * rng.uniform(0, 0.999999, 10)
        t, xe, ye = ws.rolling_exit(q, A * np.cos(th) / qt[1], A * np.sin(th))
        assert np.all(np.isinf(t)) and np.all(np.isnan(xe))


def test_rolling_exit_at_exactly_a_max_is_never(rng):
    """The orbit of amplitude A_max touches (12) and rolls on (docs/model.md section 6)."""
    for _ in range(200):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        a_max = ws.amplitude_limits(q)[2]
        th = rng.uniform(0, 2 * np.pi)
        t, _, _ = ws.rolling_exit(q, a_max * np.cos(th) / qt[1], a_max * np.sin(th))
        assert np.isinf(t)
