"""Smooth creep models: stiff integration, linear stability, the Coulomb limit.

References: the exact matrix-exponential solution of the linear model;
SciPy's Radau (below 20 m/s, where it is stiff) or DOP853 at rtol 1e-12 on
the NumPy formula of eqs (1)-(3) in tests/reference.py; eigenvalues of a Jacobian assembled in the test; and
the package's own Coulomb simulator (validated in test_simulate.py) as the
limit k -> infinity.
"""
import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import brentq

import wheelset as ws
from reference import central_jacobian, creep, to_z

P = ws.Wheelset.default()
SPEEDS = [2.0, 10.0, 30.0, 50.0, 70.0]


def at_speed(v, **kw):
    return dataclasses.replace(P, v=v, **kw)


def linear_matrix(p):
    """A of ds/dt = A s for the linear model, from the formula in the test."""
    return np.column_stack([creep(p.values(), e, "linear") for e in np.eye(4)])


@pytest.mark.parametrize("v", SPEEDS)
def test_linear_model_is_its_matrix_exponential(v):
    p = at_speed(v)
    A = linear_matrix(p)
    rng = np.random.default_rng(int(v))
    for _ in range(3):
        s0 = rng.normal(size=4) * [3e-3, 1e-3, 1e-2, 1e-2]
        te = np.linspace(0, 2.0, 41)
        tr = ws.simulate_creep(p, s0, 2.0, model="linear", t_eval=te)
        exact = np.array([expm(A * t) @ s0 for t in te])
        scale = np.max(np.abs(exact), axis=0)
        assert np.max(np.abs(tr.s - exact) / scale) < 1e-7
        assert np.array_equal(tr.t, te)


def scipy_flow(p, s0, T, te):
    """SciPy on the NumPy equations at rtol 1e-12: Radau where the creep
    damping (k / (m v), up to 1.6e3 1/s at 2 m/s) makes the model stiff over
    1 s, DOP853 from 30 m/s (rates below 600 1/s: its steps are set by the
    accuracy, and it is 40x faster there)."""
    method = "Radau" if p.v < 20.0 else "DOP853"
    return solve_ivp(lambda t, s: creep(p.values(), s, "tanh"), (0, T), s0, method=method,
                     rtol=1e-12, atol=1e-15, t_eval=te)


@pytest.mark.parametrize("v", SPEEDS)
@pytest.mark.slow
def test_tanh_model_against_scipy(v):
    p = at_speed(v)
    s0 = np.array([4e-3, 1e-3, 0.0, 0.0])
    T = 1.0
    te = np.linspace(0, T, 21)
    tr = ws.simulate_creep(p, s0, T, model="tanh", t_eval=te, rtol=1e-10, atol=1e-14)
    ref = scipy_flow(p, s0, T, te)
    scale = np.max(np.abs(ref.y), axis=1)
    assert np.max(np.abs(tr.s - ref.y.T) / scale) < 1e-7


@pytest.mark.parametrize("v", [2.0, 30.0, 70.0])
@pytest.mark.slow
def test_dense_output_between_steps(v):
    """Samples between the steps (2001 of them, about 10-100 per step) hold
    the accuracy of the steps, including the stiff start at 2 m/s, and do not
    change the steps."""
    p = at_speed(v)
    s0 = np.array([4e-3, 1e-3, 0.0, 0.0])
    T = 1.0
    te = np.linspace(0, T, 2001)
    free = ws.simulate_creep(p, s0, T, model="tanh", rtol=1e-10, atol=1e-14)
    tr = ws.simulate_creep(p, s0, T, model="tanh", t_eval=te, rtol=1e-10, atol=1e-14)
    assert tr.steps == free.steps and len(free.t) < len(te) / 5
    ref = scipy_flow(p, s0, T, te)
    scale = np.max(np.abs(ref.y), axis=1)
    assert np.max(np.abs(tr.s - ref.y.T) / scale) < 1e-7
    np.testing.assert_array_equal(tr.s[-1], free.s[-1])
    # linear model: the dense output against the matrix exponential
    A = linear_matrix(p)
    lin = ws.simulate_creep(p, s0, T, model="linear", t_eval=te)
    exact = np.array([expm(A * t) @ s0 for t in te[::20]])
    scale = np.max(np.abs(exact), axis=0)
    assert np.max(np.abs(lin.s[::20] - exact) / scale) < 1e-7


def test_jacobian_against_finite_differences(rng):
    for model in ("linear", "tanh"):
        for v in SPEEDS:
            p = at_speed(v)
            for _ in range(5):
                s = rng.normal(size=4) * [3e-3, 1e-3, 1e-2, 1e-2] * 10.0 ** rng.uniform(-3, 1)
                jac = ws.creep_jacobian(p, s, model)
                fd = central_jacobian(lambda x: creep(p.values(), x, model), s)
                assert np.allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    # regular at zero creep, where the tanh model is the linear one
    z = np.zeros(4)
    np.testing.assert_allclose(ws.creep_jacobian(P, z, "tanh"), ws.creep_jacobian(P, z, "linear"),
                               rtol=1e-15)


def test_linear_eigenvalues_and_critical_speed():
    v = np.array(SPEEDS)
    lam = ws.linear_eigenvalues(P, v)
    assert lam.shape == (5, 4) and lam.dtype.kind == "c"
    for i, vi in enumerate(v):
        ref = np.linalg.eigvals(linear_matrix(at_speed(vi)))
        np.testing.assert_allclose(np.sort_complex(lam[i]), np.sort_complex(ref), rtol=1e-10)
        assert np.all(np.diff(lam[i].real) <= 0)
    growth = lambda vv: np.max(np.linalg.eigvals(linear_matrix(at_speed(vv))).real)
    grid = np.linspace(1, 200, 400)
    first = grid[np.argmax([growth(g) > 0 for g in grid])]
    v_ref = brentq(growth, first - (grid[1] - grid[0]), first, xtol=1e-13, rtol=1e-14)
    v_crit = ws.linear_critical_speed(P)
    assert abs(v_crit - v_ref) <= 1e-6 * v_ref
    assert 50 < v_crit < 65        # docs/model.md section 8: near 57 m/s
    # a wheelset without conicity-driven instability in range: inf
    assert ws.linear_critical_speed(P, v_max=20.0) == np.inf


def test_coulomb_limit_converges_monotonically():
    """k_x, k_y x 10, 100, 1000 at fixed C: tanh -> Coulomb (docs/model.md section 1)."""
    q = P.normalized()
    a_max = ws.amplitude_limits(q)[2]
    s0 = np.array([1.3 * a_max, 0.0, 0.0, 0.0])   # at rest, y = 1.3 A_max: slips at once
    T = 0.5
    te = np.linspace(0, T, 201)
    coul = ws.simulate(q, to_z(P.values(), s0), T, t_eval=te)
    errs = []
    for factor in (10, 100, 1000):
        p = dataclasses.replace(P, k_x=P.k_x * factor, k_y=P.k_y * factor)
        tr = ws.simulate_creep(p, s0, T, model="tanh", t_eval=te, rtol=1e-10, atol=1e-14)
        z = ws.to_normalized_state(p, tr.s)
        errs.append(np.max(np.abs(z[:, 2:] - coul.z[:, 2:])))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 0.05 * a_max


def test_stiff_low_speed_and_failures():
    p = at_speed(2.0)
    tr = ws.simulate_creep(p, [4e-3, 0, 0, 0], 2.0)
    assert tr.t[-1] == 2.0 and np.isfinite(tr.s).all()
    with pytest.raises(ws.SimulationError, match="max_steps"):
        ws.simulate_creep(p, [4e-3, 0, 0, 0], 2.0, max_steps=5)


@pytest.mark.parametrize("kwargs,exc,word", [
    (dict(model="coulomb"), ValueError, "model"),
    (dict(model=1), TypeError, "model"),
    (dict(s0=[0, 0, 0]), ValueError, "s0"),
    (dict(t_end=-1.0), ValueError, "t_end"),
    (dict(t_eval=[1.0, 0.5]), ValueError, "t_eval"),
    (dict(rtol=0.0), ValueError, "rtol"),
    (dict(p=P.normalized()), TypeError, r"\bp\b"),
])
def test_bad_arguments(kwargs, exc, word):
    args = dict(p=P, s0=[1e-3, 0, 0, 0], t_end=1.0)
    args.update(kwargs)
    p, s0, t_end = args.pop("p"), args.pop("s0"), args.pop("t_end")
    with pytest.raises(exc, match=word):
        ws.simulate_creep(p, s0, t_end, **args)


def test_eigenvalue_bad_arguments():
    with pytest.raises(ValueError, match="speeds"):
        ws.linear_eigenvalues(P, [10.0, -1.0])
    with pytest.raises(ValueError, match="speeds"):
        ws.linear_eigenvalues(P, [[10.0]])
    with pytest.raises(TypeError, match=r"\bp\b"):
        ws.linear_critical_speed(P.normalized())
    for bad in (-1.0, 0.0, np.nan):
        with pytest.raises(ValueError, match="v_max"):
            ws.linear_critical_speed(P, v_max=bad)
    with pytest.raises(TypeError, match="v_max"):
        ws.linear_critical_speed(P, v_max="a")


def test_creep_forces_match_eqs_3_to_5(rng):
    p = P
    C, kx, ky, v = p.C, p.k_x, p.k_y, p.v
    ux = rng.normal(size=50) * 10.0 ** rng.uniform(-6, 0, 50)
    uy = rng.normal(size=50) * 10.0 ** rng.uniform(-6, 0, 50)
    u = np.hypot(ux, uy)
    fx, fy = ws.creep_forces(p, ux, uy, "linear")
    np.testing.assert_allclose(fx, -kx * ux / v, rtol=1e-14)
    fx, fy = ws.creep_forces(p, ux, uy, "tanh")
    np.testing.assert_allclose(fx, -C * ux / u * np.tanh(kx * u / (C * v)), rtol=1e-12)
    np.testing.assert_allclose(fy, -C * uy / u * np.tanh(ky * u / (C * v)), rtol=1e-12)
    fx, fy = ws.creep_forces(p, ux, uy, "coulomb")
    np.testing.assert_allclose(np.hypot(fx, fy), C, rtol=1e-14)
    assert np.isnan(ws.creep_forces(p, 0.0, 0.0, "coulomb")).all()
    with pytest.raises(ValueError, match="model"):
        ws.creep_forces(p, 0.0, 0.0, "cubic")
