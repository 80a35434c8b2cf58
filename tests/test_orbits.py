"""Periodic orbits of the smooth creep models and their continuation in speed.

References: SciPy's DOP853 at rtol 1e-12 on the NumPy formula of eqs (1)-(3)
(tests/reference.py) for the closure and for a finite-difference monodromy
matrix; long simulations for the stable cycles' amplitudes; the linear
model's eigenvalues for the Hopf point.
"""
import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import wheelset as ws
from reference import creep

# not in the sanitizer pass: Python continuation loops over creep_flow, which test_leaks drives with their error paths
pytestmark = pytest.mark.no_sanitizer

P = ws.Wheelset.default()


def at(v):
    return dataclasses.replace(P, v=v)


def flow(p, s0, T):
    """SciPy's flow of the NumPy equations. DOP853: at 60 m/s over one period the
    tanh model is not stiff, and it is 40x faster than Radau at the same
    accuracy (both close the cycle to 2e-12)."""
    sol = solve_ivp(lambda t, s: creep(p.values(), s, "tanh"), (0.0, T), s0, method="DOP853",
                    rtol=1e-12, atol=1e-15)
    assert sol.success
    return sol.y[:, -1]


@pytest.fixture(scope="module")
def orbit60():
    p = at(60.0)
    guess = ws.simulate_creep(p, [1e-3, 0, 0, 0], 20.0).s[-1]   # settles on the cycle
    return ws.periodic_orbit(p, guess)


@pytest.fixture(scope="module")
def branch(orbit60):
    return ws.continue_orbits(at(60.0), orbit60, [50.0, 70.0])


@pytest.mark.slow
def test_orbit_closes_under_an_independent_integrator(orbit60):
    o = orbit60
    scale = np.max(np.abs(o.s), axis=0)
    end = flow(o.params, o.state0, o.period)
    assert np.max(np.abs(end - o.state0) / scale) < 1e-8
    assert o.closure < 1e-9
    assert abs(o.state0[2]) < 1e-12 * scale[2]            # on the section dy/dt = 0
    assert 0.1 < o.amplitude < 0.2 and o.stable
    # the period is the first return: half a period later y is at its minimum
    half = flow(o.params, o.state0, o.period / 2)
    np.testing.assert_allclose(half, -o.state0, atol=1e-7 * scale.max())


@pytest.mark.slow
def test_multipliers_against_a_finite_difference_monodromy(orbit60):
    o = orbit60
    scale = np.max(np.abs(o.s), axis=0)
    fd = np.empty((4, 4))
    for k in range(4):
        h = 1e-5 * scale[k]
        e = np.zeros(4)
        e[k] = h
        fd[:, k] = (flow(o.params, o.state0 + e, o.period)
                    - flow(o.params, o.state0 - e, o.period)) / (2 * h)
    # compare in the orbit's scaled coordinates
    S = np.diag(scale)
    Mi = np.linalg.inv(S) @ o.monodromy @ S
    Mf = np.linalg.inv(S) @ fd @ S
    assert np.max(np.abs(Mi - Mf)) < 1e-5
    mu_fd = np.linalg.eigvals(fd)
    for mu in o.multipliers:
        assert np.min(np.abs(mu_fd - mu)) < 1e-5
    assert abs(o.trivial_multiplier - 1.0) < 1e-6
    assert o.multipliers.dtype.kind == "c"
    others = np.delete(o.multipliers, np.argmin(np.abs(o.multipliers - 1)))
    assert np.all(np.abs(others) < 1)


def test_rough_guesses():
    """A state near, not on, the cycle: found after the transient."""
    for v, guess in ((60.0, [0.1, 0, 0, 0]), (65.0, [0.01, 0, 0, 0])):
        o = ws.periodic_orbit(at(v), guess)
        assert o.stable and 0.13 < o.amplitude < 0.14 and o.closure < 1e-9


def test_guess_with_period_and_failures(orbit60):
    o = orbit60
    p = o.params
    again = ws.periodic_orbit(p, o.state0 * (1 + 1e-3), period=o.period * 1.001)
    np.testing.assert_allclose(again.period, o.period, rtol=1e-9)
    np.testing.assert_allclose(again.state0, o.state0, atol=1e-8 * np.abs(o.s).max())
    # below the fold (55.76 m/s) and far from it there is no cycle to find
    with pytest.raises(ws.OrbitError):
        ws.periodic_orbit(at(30.0), [0.1, 0, 0, 0], period=0.2)
    for kwargs, exc, word in [
        (dict(p="x"), TypeError, "p"),
        (dict(s_guess=[0.1, 0, 0]), ValueError, "s_guess"),
        (dict(s_guess=[np.nan, 0, 0, 0]), ValueError, "s_guess"),
        (dict(model="coulomb"), ValueError, "model"),
        (dict(model=3), TypeError, "model"),
        (dict(tol=-1.0), ValueError, "tol"),
        (dict(tol="a"), TypeError, "tol"),
        (dict(max_iter=0), ValueError, "max_iter"),
        (dict(period=0.0), ValueError, "period"),
    ]:
        args = dict(p=p, s_guess=o.state0, period=o.period)
        args.update(kwargs)
        with pytest.raises(exc, match=word):
            ws.periodic_orbit(args.pop("p"), args.pop("s_guess"), **args)


def test_branch_is_subcritical_with_one_fold(branch):
    b = branch
    assert b.multipliers.dtype.kind == "c" and b.multipliers.shape == (len(b.v), 4)
    v_crit = ws.linear_critical_speed(P)
    assert b.linear_critical_speed == v_crit
    assert len(b.fold_v) == 1
    v_fold, a_fold = b.fold_v[0], b.fold_amplitude[0]
    assert 50.0 < v_fold < v_crit                 # subcritical: cycles below v_crit
    assert b.nonlinear_critical_speed == v_fold
    assert np.all(b.v >= v_fold - 1e-9)
    # stable above the fold's amplitude, unstable below it
    assert np.all(b.stable[b.amplitude > a_fold * 1.001])
    assert not np.any(b.stable[b.amplitude < a_fold * 0.999])
    # the unstable arm ends on the equilibrium at the Hopf point
    small = np.argmin(b.amplitude)
    assert b.amplitude[small] < 0.05 * b.amplitude.max()
    assert abs(b.v[small] - v_crit) < 0.01
    # the fold, checked by shooting at fixed speed: orbits 2 mm/s above it,
    # none 2 mm/s below
    k = np.argmin(np.abs(b.amplitude - a_fold))
    above = ws.periodic_orbit(at(v_fold + 2e-3), b.states[k], period=b.period[k])
    assert abs(above.amplitude - a_fold) < 0.01
    with pytest.raises(ws.OrbitError):
        ws.periodic_orbit(at(v_fold - 2e-3), b.states[k], period=b.period[k])
    # a nontrivial multiplier passes through 1 at the fold
    mod = np.abs(b.multipliers)
    second = np.sort(mod, axis=1)[:, -2]
    assert np.min(np.abs(second - 1.0)) < 0.05


def test_branch_amplitudes_agree_with_long_simulations(branch):
    b = branch
    stable = np.nonzero(b.stable & (b.v > 57.0))[0]
    for i in stable[[0, len(stable) // 2, -1]]:
        p = at(float(b.v[i]))
        T = b.period[i]
        te = np.linspace(40.0, 40.0 + 3 * T, 3001)
        tr = ws.simulate_creep(p, [2e-3, 0, 0, 0], te[-1], t_eval=te, rtol=1e-10, atol=1e-14)
        assert abs(np.max(np.abs(tr.s[:, 0])) - b.amplitude[i]) < 1e-5 * b.amplitude[i]


def test_bistability_between_the_fold_and_the_hopf_point(branch):
    """Between v_fold and v_crit a small disturbance dies out while the
    hunting cycle persists; well below the fold the cycle does not exist."""
    b = branch
    v = 0.5 * (b.fold_v[0] + b.linear_critical_speed)
    p = at(v)
    big = b.states[np.argmax(b.amplitude)]
    te = np.linspace(30.0, 31.0, 501)
    on = ws.simulate_creep(p, big, 31.0, t_eval=te)
    off = ws.simulate_creep(p, [5e-3, 0, 0, 0], 31.0, t_eval=te)
    assert np.max(np.abs(on.s[:, 0])) > 0.1
    assert np.max(np.abs(off.s[:, 0])) < 5e-3
    below = ws.simulate_creep(at(b.fold_v[0] - 1.0), big, 31.0, t_eval=te)
    assert np.max(np.abs(below.s[:, 0])) < 1e-3


def test_continuation_arguments(orbit60):
    p = at(60.0)
    with pytest.raises(TypeError, match="orbit"):
        ws.continue_orbits(p, "orbit", [50, 70])
    with pytest.raises(ValueError, match="speeds"):
        ws.continue_orbits(p, orbit60, [60])
    with pytest.raises(ValueError, match="speeds"):
        ws.continue_orbits(p, orbit60, [50, np.inf])
    # speeds that do not hold p.v: the interval is widened to include it
    part = ws.continue_orbits(p, orbit60, [62, 64], max_points=30)
    assert part.v.min() <= 60.0 + 1e-9 and part.v.max() <= 64.0
    assert part.folds.shape == (len(part.fold_v), 2)
    # p at another speed: the branch starts at the orbit's own
    other = ws.continue_orbits(at(30.0), orbit60, [58, 62], max_points=3)
    assert np.any(np.abs(other.v - 60.0) < 1e-9)
    with pytest.raises(ValueError, match="step"):
        ws.continue_orbits(p, orbit60, [50, 70], step=0)
    with pytest.raises(TypeError, match="max_points"):
        ws.continue_orbits(p, orbit60, [50, 70], max_points=2.5)
    # a short branch: max_points bounds the work
    short = ws.continue_orbits(p, orbit60, [50, 70], max_points=2)
    assert len(short.v) <= 5 and np.all(np.isfinite(short.amplitude))
