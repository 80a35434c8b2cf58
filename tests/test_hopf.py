"""The Hopf point and its first Lyapunov coefficient.

References: the eigenvalues of the linear model from NumPy/LAPACK (the
critical speed, the eigenvectors), and the amplitude-speed relation of the
small hunting cycles found by shooting and continuation, whose leading term
the normal form predicts: v - v_H = -omega l1 A^2 / (4 |q_y|^2 mu'(v_H)),
with mu' the speed derivative of the critical eigenvalues' real part.
"""
import dataclasses

import numpy as np
import pytest

import wheelset as ws

P0 = ws.Wheelset.default()


def test_hopf_point_solves_the_hopf_system():
    h = ws.hopf_point(P0)
    assert abs(h.v - ws.linear_critical_speed(P0)) < 1e-9 * h.v
    A = ws.creep_jacobian(h.params, np.zeros(4), "linear")
    lam = np.linalg.eigvals(A)
    k = np.argmax(lam.imag)
    assert abs(lam[k].real) < 1e-9 * abs(lam[k])
    assert abs(lam[k].imag - h.frequency) < 1e-9 * h.frequency
    np.testing.assert_allclose(A @ h.q, 1j * h.frequency * h.q, atol=1e-9 * np.abs(A).max())
    np.testing.assert_allclose(A.T @ h.p, -1j * h.frequency * h.p,
                               atol=1e-9 * np.abs(A).max() * np.abs(h.p).max())
    assert abs(np.vdot(h.q, h.q) - 1) < 1e-12 and abs(np.vdot(h.p, h.q) - 1) < 1e-10
    assert h.subcritical == (h.l1 > 0)


def test_first_lyapunov_coefficient_against_small_cycles():
    """The default wheelset's Hopf point is subcritical (the hunting branch
    turns at a fold below it): unstable small cycles just below v_H, found by
    shooting; their v(A) has the normal form's curvature."""
    h = ws.hopf_point(P0)
    assert h.subcritical
    e = 1e-4 * h.v
    mu = [ws.linear_eigenvalues(P0, [v])[0, 0].real for v in (h.v - e, h.v + e)]
    dmu = (mu[1] - mu[0]) / (2 * e)
    predicted = -h.frequency * h.l1 / (4 * abs(h.q[0]) ** 2 * dmu)
    amps, dvs = [], []
    for dv in (-1e-4, -5e-4, -1e-3, -2e-3):
        # a guess on the section dy/dt = 0 from the eigenvector, sized by the
        # normal form (only a start: shooting decides the cycle)
        rho = np.sqrt(dv / predicted) / (2 * abs(h.q[0]))
        guess = -2 * rho * (h.q * np.exp(-1j * np.angle(h.q[2]))).imag
        pv = dataclasses.replace(P0, v=h.v + dv)
        orb = ws.periodic_orbit(pv, guess, period=2 * np.pi / h.frequency, tol=1e-8)
        assert not orb.stable and orb.amplitude > 0
        amps.append(orb.amplitude)
        dvs.append(dv)
    A, dv = np.array(amps), np.array(dvs)
    c, d = np.linalg.lstsq(np.column_stack([A**2, A**4]), dv, rcond=None)[0]
    assert abs(c - predicted) < 1e-4 * abs(predicted)


def test_linear_model_and_bad_input():
    h = ws.hopf_point(P0, model="linear")
    assert h.l1 == 0.0 and not h.subcritical
    # a flange acts only beyond delta: the same Hopf point
    hf = ws.hopf_point(ws.Wheelset.with_flange())
    assert hf.v == ws.hopf_point(P0).v and hf.l1 == ws.hopf_point(P0).l1
    with pytest.raises(TypeError, match="p must be"):
        ws.hopf_point(P0.normalized())
    with pytest.raises(ValueError, match="model"):
        ws.hopf_point(P0, model="coulomb")
    with pytest.raises(ValueError, match="v_max"):
        ws.hopf_point(P0, v_max=10.0)
    stiff = dataclasses.replace(P0, s_y=1e3, s_psi=1e3)
    h2 = ws.hopf_point(stiff)
    assert np.isfinite(h2.l1) and h2.v > 0
