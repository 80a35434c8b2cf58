"""Bifurcations of periodic orbits along continue_orbits' branches: period doubling located and switched onto, on the conicity-0.3
wheelset with its flange (the three-maxima cycle above 85 m/s).

References: SciPy (Radau at rtol 1e-12 with the flange's kinks as events,
tests/reference.py) for the closure of the located cycles and their
monodromy matrices by central differences; the package's long-time
Poincare section (a second method: plain simulation, no continuation) for
the attractor on either side of the doubling.
"""
import dataclasses

import numpy as np
import pytest

import wheelset as ws
from reference import flange_reference

# not in the sanitizer pass: long continuations (minutes under the sanitizers)
pytestmark = pytest.mark.no_sanitizer

P3 = dataclasses.replace(ws.Wheelset.with_flange(), h=0.3, v=88.0)


@pytest.fixture(scope="module")
def orbit():
    """The three-maxima cycle at 88 m/s (three section points a period) from
    a settled section."""
    t, pts = ws.poincare_section(P3, [2 * P3.delta, 0.0, 0.0, 0.0], 50.0, t_transient=40.0,
                                 return_times=True)
    scale = np.max(np.abs(pts), axis=0)
    scale[2] = scale[3]
    assert np.max(np.abs(pts[3] - pts[0]) / scale) < 1e-6
    return ws.periodic_orbit(P3, pts[3], period=t[3] - t[0])


@pytest.fixture(scope="module")
def branch(orbit):
    """Its branch over [86, 95] m/s."""
    return ws.continue_orbits(P3, orbit, [86.0, 95.0], step=0.02)


def scipy_flow(p, s0, T):
    return flange_reference(p.values(), s0, T, "tanh", method="DOP853")[1]


def scipy_monodromy(p, s0, T, rel=1e-6):
    """d phi_T / d s0 by central differences of the SciPy flow."""
    s0 = np.asarray(s0, dtype=float)
    scale = np.array([1e-2, 1e-3, 1.0, 0.1])
    M = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = rel * scale[j]
        M[:, j] = (scipy_flow(p, s0 + e, T) - scipy_flow(p, s0 - e, T)) / (2 * e[j])
    return M


def section_period(p, s0, t_transient=100.0, n=24):
    """The smallest k with section point i + k equal to point i (to 1e-7 of
    the state's scale) after a transient [s], from the package's plain
    simulation; None if none up to n / 2."""
    t, pts = ws.poincare_section(p, s0, t_transient + 20.0, t_transient=t_transient,
                                 return_times=True, max_points=n)
    assert len(pts) == n
    scale = np.max(np.abs(pts), axis=0)
    scale[2] = scale[3]
    for k in range(1, n // 2 + 1):
        if np.max(np.abs(pts[k:] - pts[:-k]) / scale) < 1e-7:
            return k
    return None


def test_one_period_doubling_on_the_single_cycle(branch):
    pds = [b for b in branch.bifurcations if b.kind == "period-doubling"]
    assert len(pds) == 1
    pd = pds[0]
    assert 86.0 < pd.v < 95.0
    # the multiplier through -1 there, and stable below, unstable above
    assert np.min(np.abs(pd.multipliers + 1.0)) < 1e-6
    below, above = branch.v < pd.v - 0.05, branch.v > pd.v + 0.05
    assert np.all(branch.stable[below]) and not np.any(branch.stable[above])


@pytest.mark.slow
def test_period_doubling_against_scipy(branch):
    """At the located doubling, SciPy closes the cycle and its monodromy (by
    central differences) has the multiplier -1."""
    pd = [b for b in branch.bifurcations if b.kind == "period-doubling"][0]
    p = dataclasses.replace(P3, v=pd.v)
    scale = np.array([1e-2, 1e-3, 1.0, 0.1])
    assert np.max(np.abs(scipy_flow(p, pd.state, pd.period) - pd.state) / scale) < 1e-8
    mu = np.linalg.eigvals(scipy_monodromy(p, pd.state, pd.period))
    assert np.min(np.abs(mu + 1.0)) < 1e-4
    assert np.min(np.abs(mu - 1.0)) < 1e-4          # the trivial one


@pytest.mark.slow
def test_the_attractor_doubles_across_the_located_point(branch):
    """The package's plain simulation from the cycle, settled: three section
    points a period 0.3 m/s below the doubling, six 0.3 m/s above."""
    pd = [b for b in branch.bifurcations if b.kind == "period-doubling"][0]
    s0 = pd.state + np.array([1e-5, 0.0, 0.0, 0.0])
    assert section_period(dataclasses.replace(P3, v=pd.v - 0.3), s0) == 3
    assert section_period(dataclasses.replace(P3, v=pd.v + 0.3), s0) == 6


def test_switched_onto_the_doubled_cycles(branch):
    assert len(branch.doubled) == 1
    d = branch.doubled[0]
    pd = [b for b in branch.bifurcations if b.kind == "period-doubling"][0]
    # born at the doubling (supercritical: on the side where the single cycle
    # is unstable), twice its period, stable just above it
    assert pd.v < d.v.min() < pd.v + 0.1
    np.testing.assert_allclose(d.period.min(), 2 * pd.period, rtol=1e-2)
    near = (d.v > pd.v + 0.1) & (d.v < pd.v + 1.0)
    assert np.any(near) and np.all(d.stable[near])
    # the doubled branch doubles again further up (the cascade to chaos)
    assert [b.kind for b in d.bifurcations].count("period-doubling") >= 1
    assert min(b.v for b in d.bifurcations if b.kind == "period-doubling") > pd.v + 1.0


@pytest.mark.slow
def test_doubled_cycle_against_scipy(branch):
    """A point of the doubled branch closes under SciPy's flow over its
    period, and not over half of it (it is not the single cycle twice)."""
    d = branch.doubled[0]
    k = int(np.argmin(np.abs(d.v - (d.v.min() + 0.5))))
    p = dataclasses.replace(P3, v=d.v[k])
    scale = np.array([1e-2, 1e-3, 1.0, 0.1])
    assert np.max(np.abs(scipy_flow(p, d.states[k], d.period[k]) - d.states[k]) / scale) < 1e-8
    half = scipy_flow(p, d.states[k], d.period[k] / 2)
    assert np.max(np.abs(half - d.states[k]) / scale) > 1e-4


def test_doublings_argument(orbit):
    for bad, exc in ((-1, ValueError), (9, ValueError), (1.5, TypeError), (True, TypeError)):
        with pytest.raises(exc, match="doublings"):
            ws.continue_orbits(P3, orbit, [86.0, 90.0], doublings=bad)


def test_detection_only(orbit):
    """doublings=0 locates the doubling without switching."""
    b = ws.continue_orbits(P3, orbit, [90.0, 92.0], step=0.02, doublings=0)
    assert [x.kind for x in b.bifurcations] == ["period-doubling"] and b.doubled == ()


def test_the_test_functions_on_constructed_monodromies():
    """The sign changes continue_orbits looks for, on monodromy matrices with
    known multipliers (a block-diagonal M = V diag V^-1 with the trivial 1):
    a real multiplier through -1 flips det(M + I) only; a complex pair through
    the unit circle flips |mu|^2 - 1 only (also a pair near -1: det(M + I)
    holds the factor |mu + 1|^2 > 0 and keeps its sign)."""
    from wheelset import _core
    from wheelset.creep_orbits import TEST_KINDS

    rng = np.random.default_rng(3)
    V = rng.normal(size=(4, 4))

    def point(blocks):
        D = np.zeros((4, 4))
        D[0, 0] = 1.0
        k = 1
        for b in blocks:
            b = np.atleast_2d(b)
            D[k:k + len(b), k:k + len(b)] = b
            k += len(b)
        f = _core.orbit_tests(np.eye(5, 6).ravel(), np.r_[np.zeros(5), 1.0],
                              (V @ D @ np.linalg.inv(V)).ravel())
        return dict(zip(TEST_KINDS, f))

    def rot(r, th):
        return r * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])

    def flips(a, b):
        ta, tb = point(a), point(b)
        return {k for k in ta if np.isfinite(ta[k]) and np.isfinite(tb[k])
                and (ta[k] > 0) != (tb[k] > 0)}

    assert flips([[-0.9], [0.3], [0.1]], [[-1.1], [0.3], [0.1]]) == {"period-doubling"}
    assert flips([rot(0.95, 1.0), [0.2]], [rot(1.05, 1.0), [0.2]]) == {"torus"}
    assert flips([rot(0.95, 3.0), [0.2]], [rot(1.05, 3.0), [0.2]]) == {"torus"}
    assert flips([[0.5], [0.3], [0.1]], [[0.6], [0.3], [0.1]]) == set()
