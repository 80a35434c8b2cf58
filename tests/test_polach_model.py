"""Polach's law as a creep model of the wheelset ("polach_dry", "polach_wet"; docs/model.md
section 11) against the NumPy formula written in tests/reference.py: the right-hand side,
its Jacobian by central differences, trajectories against SciPy's Radau at tight
tolerance, and its linear stability against the linear model of coefficients
(kA + kS)/2 k."""
import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import wheelset as ws
from reference import POLACH, central_jacobian, creep

P = ws.Wheelset.default()
MODELS = ("polach_dry", "polach_wet")


@pytest.mark.parametrize("model", MODELS)
def test_rhs_and_forces_against_the_formula(model):
    rng = np.random.default_rng(3)
    for v in (5.0, 30.0, 70.0):
        p = dataclasses.replace(P, v=v)
        s = rng.normal(size=(50, 4)) * [3e-3, 1e-3, 1e-2, 1e-2] * 10.0 ** rng.uniform(-4, 1, (50, 1))
        np.testing.assert_allclose(ws.creep_rhs(p, s, model), creep(p.values(), s, model),
                                   rtol=1e-12, atol=1e-12 * np.abs(creep(p.values(), s, model)).max())
    # large creep: the friction force, falling with the slip velocity to A C
    A = POLACH[model][0]
    Fx, Fy = ws.creep_forces(P, 1e3, 0.0, model)
    assert -Fx == pytest.approx(A * P.C, rel=1e-3) and Fy == 0.0
    Fx, _ = ws.creep_forces(P, 1e-1, 0.0, model)
    assert -Fx < P.C


@pytest.mark.parametrize("model", MODELS)
def test_jacobian_against_central_differences(model):
    rng = np.random.default_rng(5)
    for v in (2.0, 30.0, 70.0):
        p = dataclasses.replace(P, v=v)
        for _ in range(8):
            s = rng.normal(size=4) * [3e-3, 1e-3, 1e-2, 1e-2] * 10.0 ** rng.uniform(-3, 1)
            jac = ws.creep_jacobian(p, s, model)
            fd = central_jacobian(lambda x: creep(p.values(), x, model), s)
            assert np.allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    # at zero creep: the linear model's Jacobian with the coefficients (kA + kS) / 2 k
    lam1 = 0.5 * (POLACH[model][2] + POLACH[model][3])
    scaled = dataclasses.replace(P, k_x=lam1 * P.k_x, k_y=lam1 * P.k_y)
    np.testing.assert_allclose(ws.creep_jacobian(P, np.zeros(4), model),
                               ws.creep_jacobian(scaled, np.zeros(4), "linear"), rtol=1e-14)


@pytest.mark.parametrize("model", MODELS)
def test_trajectory_against_scipy_radau(model):
    p = dataclasses.replace(P, v=40.0)
    s0 = [4e-3, 0.0, 0.0, 0.0]
    te = np.linspace(0.0, 1.0, 21)
    tr = ws.simulate_creep(p, s0, 1.0, model=model, t_eval=te, rtol=1e-11, atol=1e-14)
    ref = solve_ivp(lambda t, s: creep(p.values(), s, model), (0.0, 1.0), s0, method="Radau",
                    rtol=1e-12, atol=1e-15, t_eval=te)
    scale = np.abs(ref.y.T).max(axis=0)
    assert np.max(np.abs(tr.s - ref.y.T) / scale) < 1e-7


@pytest.mark.parametrize("model", MODELS)
def test_linear_stability_is_the_scaled_linear_model(model):
    lam1 = 0.5 * (POLACH[model][2] + POLACH[model][3])
    scaled = dataclasses.replace(P, k_x=lam1 * P.k_x, k_y=lam1 * P.k_y)
    ev = ws.linear_eigenvalues(P, [20.0, 60.0], model=model)
    np.testing.assert_allclose(ev, ws.linear_eigenvalues(scaled, [20.0, 60.0]), rtol=1e-12)
    h = ws.hopf_point(P, model=model)
    assert h.v == pytest.approx(ws.linear_critical_speed(scaled), rel=1e-10)
