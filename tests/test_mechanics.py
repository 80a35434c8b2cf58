"""Contact mechanics (wheelset.mechanics: Hertz, Kalker's coefficients, FASTSIM, Polach)
against references written here with NumPy and SciPy (docs/model.md section 11)."""
import dataclasses

import numpy as np
import pytest
from scipy.special import ellipe, ellipk

import wheelset as ws
from wheelset import _core
from wheelset.profiles import Profile

from reference_mechanics import E, E_STAR, G, NU, fastsim_numpy, hertz_reference, polach_numpy


def test_elliptic_integrals_against_scipy():
    m = np.r_[0.0, np.logspace(-16, -1, 40), np.linspace(0.1, 0.99, 90),
              1 - np.logspace(-2, -12, 30)]
    K, Ee = _core.ellip_ke(m)
    np.testing.assert_allclose(K, ellipk(m), rtol=1e-14, atol=0)
    np.testing.assert_allclose(Ee, ellipe(m), rtol=1e-14, atol=0)
    with np.errstate(invalid="ignore"):   # NaN for what the core refuses
        K, Ee = _core.ellip_ke(np.array([-0.1, 1.0, np.nan]))
    assert np.isnan(K).all() and np.isnan(Ee).all()


@pytest.mark.parametrize("A, B", [(1.087, 1.667), (1.087, 0.6), (1.0, 1.0), (1.0, 40.0),
                                  (25.0, 1.0), (1.0, 1.0 + 1e-3), (3.0, 2.0), (1.0, 1e4)])
def test_hertz_against_a_scipy_computation(A, B):
    h = ws.hertz_contact(70e3, A, B, E=E, nu=NU)
    ref = hertz_reference(70e3, A, B)
    np.testing.assert_allclose([h.a, h.b, h.p0, h.approach], ref, rtol=1e-12)


def test_hertz_circle_closed_form_and_symmetry():
    N, R = np.array([1e3, 7e4, 2e5]), 0.3
    h = ws.hertz_contact(N, 1 / (2 * R), 1 / (2 * R))
    a = (3 * N * R / (4 * E_STAR)) ** (1 / 3)
    np.testing.assert_allclose(h.a, a, rtol=1e-14)
    np.testing.assert_allclose(h.b, a, rtol=1e-14)
    np.testing.assert_allclose(h.p0, 3 * N / (2 * np.pi * a**2), rtol=1e-14)
    np.testing.assert_allclose(h.approach, a**2 / R, rtol=1e-14)
    # next to the circle (where the reference's K - E would cancel): continuous
    h = ws.hertz_contact(N, 1 / (2 * R), (1 + 1e-9) / (2 * R))
    np.testing.assert_allclose([h.a, h.b], [a, a], rtol=1e-9)
    # either axis the longer: swapping A and B swaps a and b
    A, B = np.array([0.5, 1.2, 7.0]), np.array([2.0, 0.9, 0.07])
    h1, h2 = ws.hertz_contact(7e4, A, B), ws.hertz_contact(7e4, B, A)
    np.testing.assert_allclose([h1.a, h1.b, h1.p0], [h2.b, h2.a, h2.p0], rtol=1e-13)
    # the load's 1/3 power: a and b scale with N^(1/3)
    h3 = ws.hertz_contact(8 * 7e4, A, B)
    np.testing.assert_allclose(h3.a, 2 * h1.a, rtol=1e-13)


def test_hertz_bad_arguments_are_named():
    with pytest.raises(ValueError, match="normal_load"):
        ws.hertz_contact(-1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="B"):
        ws.hertz_contact(1.0, 1.0, np.nan)
    with pytest.raises(ValueError, match="nu"):
        ws.hertz_contact(1.0, 1.0, 1.0, nu=0.7)
    with pytest.raises(ValueError, match="broadcast"):
        ws.hertz_contact([1.0, 2.0], [1.0, 2.0, 3.0], 1.0)
    with pytest.raises(TypeError, match="A"):
        ws.hertz_contact(1.0, "x", 1.0)
    with pytest.raises(ValueError, match="ratio"):
        ws.hertz_contact(1.0, 1.0, 1e13)


# Kalker's Table E.3 (1990), written out again: rows g = 0.1 .. 1.0, columns nu = 0, 0.25, 0.5
KALKER_A_LESS = {   # a/b = g
    "C11": [[2.51, 3.31, 4.85], [2.59, 3.37, 4.81], [2.68, 3.44, 4.80], [2.78, 3.53, 4.82],
            [2.88, 3.62, 4.83], [2.98, 3.72, 4.91], [3.09, 3.81, 4.97], [3.19, 3.91, 5.05],
            [3.29, 4.01, 5.12], [3.40, 4.12, 5.20]],
    "C23": [[.334, .473, .731], [.483, .603, .809], [.607, .715, .889], [.720, .823, .977],
            [.827, .929, 1.07], [.930, 1.03, 1.18], [1.03, 1.14, 1.29], [1.13, 1.25, 1.40],
            [1.23, 1.36, 1.51], [1.33, 1.47, 1.63]],
}
KALKER_B_LESS_C22 = [[10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51],
                     [4.84, 5.48, 6.31], [4.37, 4.90, 5.56], [4.06, 4.50, 5.04],
                     [3.82, 4.21, 4.67], [3.65, 3.99, 4.39], [3.51, 3.81, 4.16],
                     [3.40, 3.67, 3.98]]


# C33 (the spin moment), both halves: rows g = 0.1 .. 1.0, columns nu = 0, 0.25, 0.5
KALKER_C33 = {
    "a_less": [[6.42, 8.28, 11.7], [3.46, 4.27, 5.66], [2.49, 2.96, 3.72], [2.02, 2.32, 2.77],
               [1.74, 1.93, 2.22], [1.56, 1.68, 1.86], [1.43, 1.50, 1.60], [1.34, 1.37, 1.42],
               [1.27, 1.27, 1.27], [1.21, 1.19, 1.16]],
    "b_less": [[.795, .526, .228], [.828, .601, .341], [.868, .674, .446], [.912, .747, .549],
               [.958, .819, .650], [1.01, .892, .751], [1.05, .965, .852], [1.10, 1.04, .954],
               [1.16, 1.11, 1.06], [1.21, 1.19, 1.16]],
}


def test_kalker_coefficients_exact_at_the_table_entries():
    g = np.arange(1, 11) / 10
    for j, nu in enumerate((0.0, 0.25, 0.5)):
        c11, c22, c23, c33 = ws.kalker_coefficients(g, nu)
        np.testing.assert_allclose(c11, np.array(KALKER_A_LESS["C11"])[:, j], rtol=1e-14)
        np.testing.assert_allclose(c23, np.array(KALKER_A_LESS["C23"])[:, j], rtol=1e-14)
        np.testing.assert_allclose(c33, np.array(KALKER_C33["a_less"])[:, j], rtol=1e-14)
        _, c22b, _, c33b = ws.kalker_coefficients(1 / g, nu)
        np.testing.assert_allclose(c22b, np.array(KALKER_B_LESS_C22)[:, j], rtol=1e-14)
        np.testing.assert_allclose(c33b, np.array(KALKER_C33["b_less"])[:, j], rtol=1e-14)
    # C11 = C22 for nu = 0 (the table's own property); both halves meet at a/b = 1
    c11, c22, _, _ = ws.kalker_coefficients(np.linspace(0.1, 10, 50), 0.0)
    np.testing.assert_allclose(c11, c22, rtol=1e-14)
    lo, hi = ws.kalker_coefficients(1 - 1e-12, 0.3), ws.kalker_coefficients(1 + 1e-12, 0.3)
    np.testing.assert_allclose(lo, hi, rtol=1e-9)


def test_kalker_coefficients_approach_the_narrow_ellipse_asymptotes():
    # Kalker's closed forms for a/b = g -> 0 (the contact a strip across the
    # rail): C11 = pi^2 / (4 (1 - nu)), C22 = pi^2 / 4, C33 = pi^2 / (16 (1 - nu) g),
    # and C23 = pi sqrt(g) / 3 at nu = 0 (at nu > 0 it has a logarithmic term);
    # the table's rows g = 0.1 and 0.2 approach them (4.1 % and 12.2 % measured)
    nu = np.array([0.0, 0.25])
    err = []
    for g in (0.1, 0.2):
        c11, c22, c23, c33 = ws.kalker_coefficients(g, nu)
        ratios = np.r_[c11 * 4 * (1 - nu) / np.pi**2, c22 * 4 / np.pi**2,
                       c33 * 16 * (1 - nu) * g / np.pi**2, c23[0] * 3 / (np.pi * np.sqrt(g))]
        err.append(np.abs(ratios - 1))
    assert err[0].max() < 0.05 and err[1].max() < 0.13
    assert np.all(err[0] < err[1])


def test_kalker_forces_are_the_linear_theory():
    a, b, G_ = 6.3e-3, 4.9e-3, 8.1e10
    xi, eta, phi = np.array([1e-4, 0, 0, 2e-4]), np.array([0, 1e-4, 0, -3e-4]), \
        np.array([0, 0, 0.2, 0.1])
    c11, c22, c23, c33 = ws.kalker_coefficients(a / b, 0.28)
    Fx, Fy, Mz = ws.kalker_forces(a, b, G_, xi, eta, phi, nu=0.28)
    np.testing.assert_allclose(Fx, -G_ * a * b * c11 * xi, rtol=1e-15)
    np.testing.assert_allclose(Fy, -G_ * a * b * (c22 * eta + np.sqrt(a * b) * c23 * phi),
                               rtol=1e-14, atol=1e-20)
    np.testing.assert_allclose(Mz, G_ * (a * b) ** 1.5 * c23 * eta - G_ * (a * b) ** 2 * c33 * phi,
                               rtol=1e-14, atol=1e-20)
    # the small-creepage limit of FASTSIM for the forces (within its 0.5 / n^2 grid error)
    F = ws.fastsim(a, b, 70e3, 0.3, G_, 1e-7, -2e-7, 0.0, nu=0.28, nx=100, ny=100)
    Fk = ws.kalker_forces(a, b, G_, 1e-7, -2e-7, 0.0, nu=0.28)
    np.testing.assert_allclose(F[:2], Fk[:2], rtol=1e-3)
    with pytest.raises(ValueError, match="phi"):
        ws.kalker_forces(a, b, G_, 0.0, 0.0, np.nan)
    with pytest.raises(ValueError, match="a_over_b"):
        ws.kalker_forces(a, 20 * a, G_, 0.0, 0.0, 0.0)


def test_kalker_interpolation_between_the_entries():
    # linear in g between rows; in nu the parabola through 1/C (at the nodes of nu)
    c11 = ws.kalker_coefficients(0.35, 0.25)[0]
    assert c11 == pytest.approx(0.5 * (3.44 + 3.53), rel=1e-14)
    t = np.array(KALKER_A_LESS["C11"][4])            # g = 0.5
    nu = 0.28
    w = [(nu - .25) * (nu - .5) / .125, -nu * (nu - .5) / .0625, nu * (nu - .25) / .125]
    assert ws.kalker_coefficients(0.5, nu)[0] == pytest.approx(1 / np.dot(w, 1 / t), rel=1e-14)
    with pytest.raises(ValueError, match="a_over_b"):
        ws.kalker_coefficients(0.05)
    with pytest.raises(ValueError, match="nu"):
        ws.kalker_coefficients(1.0, -0.1)


@pytest.mark.parametrize("xi, eta, phi", [(1e-4, 0, 0), (0, 2e-4, 0), (0, 0, 0.3),
                                          (5e-4, -8e-4, 0.5), (3e-3, 1e-3, -1.0),
                                          (2e-2, 0, 0)])
def test_fastsim_against_a_numpy_strip_integration(xi, eta, phi):
    a, b, N, mu = 6.3e-3, 4.9e-3, 70e3, 0.3
    F = ws.fastsim(a, b, N, mu, G, xi, eta, phi, nx=40, ny=30)
    ref = fastsim_numpy(a, b, N, mu, xi, eta, phi, nx=40, ny=30)
    scale = max(abs(np.array(ref))[:2].max(), 1.0)
    np.testing.assert_allclose(F[:2], ref[:2], rtol=1e-12, atol=1e-12 * scale)
    assert F[2] == pytest.approx(ref[2], rel=1e-12, abs=1e-12 * scale * a)


def test_fastsim_limits_linear_theory_and_coulomb():
    a, b, N, mu = 6.3e-3, 4.9e-3, 70e3, 0.3
    c11, c22, c23, _ = ws.kalker_coefficients(a / b)
    # small creepage: Kalker's linear forces, the error falling as 1/n^2 (0.5 / n^2 measured)
    errs = []
    for n in (10, 40, 160):
        Fx, _, _ = ws.fastsim(a, b, N, mu, G, 1e-6, 0.0, 0.0, nx=n, ny=n)
        errs.append(abs(Fx / (-G * a * b * c11 * 1e-6) - 1))
    assert errs[0] > 10 * errs[1] > 100 * errs[2] and errs[2] < 5e-5
    _, Fy, _ = ws.fastsim(a, b, N, mu, G, 0.0, 1e-6, 0.0, nx=160, ny=160)
    assert Fy / (-G * a * b * c22 * 1e-6) == pytest.approx(1, abs=5e-5)
    _, Fy, _ = ws.fastsim(a, b, N, mu, G, 0.0, 0.0, 1e-5, nx=160, ny=160)
    assert Fy / (-G * (a * b) ** 1.5 * c23 * 1e-5) == pytest.approx(1, abs=5e-5)
    # large creepage: the full slip, mu N against the creepage
    Fx, Fy, _ = ws.fastsim(a, b, N, mu, G, 0.3, 0.4, 0.0, nx=160, ny=160)
    assert np.hypot(Fx, Fy) / (mu * N) == pytest.approx(1, abs=1e-12)
    # ... along (xi / L1, eta / L2), the marching's direction (FASTSIM's, not the creepage's)
    assert Fx / Fy == pytest.approx(0.3 * c11 / (0.4 * c22), rel=1e-3)
    # the force never exceeds mu N, and grows with the creepage
    xi = np.linspace(0, 0.02, 41)
    Fx, _, _ = ws.fastsim(a, b, N, mu, G, xi, 0.0, 0.0)
    assert np.all(np.diff(-Fx) >= 0) and np.all(-Fx <= mu * N * (1 + 1e-12))


def test_fastsim_bad_arguments_are_named():
    args = (6e-3, 5e-3, 7e4, 0.3, G, 1e-3, 0.0, 0.0)
    with pytest.raises(ValueError, match="mu"):
        ws.fastsim(*args[:3], -0.1, *args[4:])
    with pytest.raises(ValueError, match="a/b"):
        ws.fastsim(6e-2, 5e-3, *args[2:])
    with pytest.raises(ValueError, match="nx"):
        ws.fastsim(*args, nx=0)
    with pytest.raises(TypeError, match="ny"):
        ws.fastsim(*args, ny=2.5)
    with pytest.raises(ValueError, match="xi"):
        ws.fastsim(*args[:5], np.inf, *args[6:])


@pytest.mark.parametrize("friction", ["dry", "wet"])
def test_polach_against_his_formula_and_its_limits(friction):
    a, b, N, V = 6.3e-3, 4.9e-3, 70e3, 30.0
    xi = np.array([1e-5, 1e-3, -4e-3, 2e-2, 0.1])
    eta = np.array([0.0, 5e-4, 1e-3, -1e-2, 0.05])
    law = ws.mechanics.POLACH_LAWS[friction]
    F = ws.polach_force(N, a, b, xi, eta, speed=V, friction=friction)
    np.testing.assert_allclose(F, polach_numpy(N, a, b, xi, eta, V, law), rtol=1e-13)
    # small creepage: (kA + kS) / 2 times Kalker's linear force
    c11 = ws.kalker_coefficients(a / b)[0]
    Fx, _ = ws.polach_force(N, a, b, 1e-9, 0.0, speed=V, friction=friction)
    assert Fx / (-G * a * b * c11 * 1e-9) == pytest.approx((law[3] + law[4]) / 2, rel=1e-6)
    # large creepage at standstill speed: mu0 N; at speed the friction falls towards A mu0
    Fx, _ = ws.polach_force(N, a, b, 1e3, 0.0, speed=0.0, friction=friction)
    assert -Fx / (law[0] * N) == pytest.approx(1, rel=1e-3)
    assert ws.polach_force(N, a, b, 0.0, 0.0, speed=V) == (0.0, 0.0)


def test_polach_bad_arguments_are_named():
    with pytest.raises(ValueError, match="friction"):
        ws.polach_force(7e4, 6e-3, 5e-3, 1e-3, 0.0, speed=1.0, friction="icy")
    with pytest.raises(ValueError, match="friction"):
        ws.polach_force(7e4, 6e-3, 5e-3, 1e-3, 0.0, speed=1.0, friction=(0.5, 0.4))
    with pytest.raises(ValueError, match="speed"):
        ws.polach_force(7e4, 6e-3, 5e-3, 1e-3, 0.0, speed=-1.0)


def test_wheelset_from_one_contact():
    # k = G a b C_ii of Hertz's ellipse (the SciPy reference) and Kalker's table, C = mu N
    base = ws.Wheelset.default()
    A, B, N = 0.5 / base.r, 0.5 / 0.3, 70e3
    p = ws.wheelset_from_contact(N, A=A, B=B, mu=0.3)
    a, b, _, _ = hertz_reference(N, A, B)
    c11, c22, _, _ = ws.kalker_coefficients(a / b, NU)
    assert p.k_x == pytest.approx(G * a * b * c11, rel=1e-12)
    assert p.k_y == pytest.approx(G * a * b * c22, rel=1e-12)
    assert p.C == pytest.approx(0.3 * N, rel=1e-15)
    assert (p.m, p.J, p.b, p.r, p.h, p.s_y, p.s_psi, p.v) == (
        base.m, base.J, base.b, base.r, base.h, base.s_y, base.s_psi, base.v)
    # the ellipse given directly, and a base of one's own
    q = ws.wheelset_from_contact(N, ellipse=(a, b), mu=0.1, base=dataclasses.replace(base, v=50.0))
    assert q.k_x == pytest.approx(p.k_x, rel=1e-12) and q.C == pytest.approx(0.1 * N) and q.v == 50.0
    # from a contact geometry: the wheel's radius and the profiles' curvatures at the contact
    y = np.linspace(-0.002, 0.002, 41)
    w = Profile(np.linspace(-0.04, 0.04, 801), -0.05 * np.linspace(-0.04, 0.04, 801), kind="wheel")
    t = np.linspace(-0.035, 0.035, 701)
    rail = Profile(t, -(0.3 - np.sqrt(0.3**2 - t**2)), kind="rail")
    g = ws.contact_geometry(w, rail, y, radius=base.r, inclination=0.0, gauge_depth=0.002)
    r = ws.wheelset_from_contact(N, geometry=g, y=0.0)
    i = 20
    Ag, Bg = 0.5 / g.r_right[i], 0.5 / 0.3            # a conical wheel: straight across
    ag, bg, _, _ = hertz_reference(N, Ag, Bg)
    c11g = ws.kalker_coefficients(ag / bg, NU)[0]
    assert r.k_x == pytest.approx(G * ag * bg * c11g, rel=1e-6)
    with pytest.raises(ValueError, match="exactly one"):
        ws.wheelset_from_contact(N, A=A, B=B, ellipse=(a, b))
    with pytest.raises(ValueError, match="exactly one"):
        ws.wheelset_from_contact(N)
    with pytest.raises(ValueError, match="normal_load"):
        ws.wheelset_from_contact(-N, A=A, B=B)
    with pytest.raises(TypeError, match="geometry"):
        ws.wheelset_from_contact(N, geometry=(1, 2))
