"""The smooth models on a contact geometry (wheelset.geometry_model, docs/model.md section 12)
against a cone's results and against SciPy's Radau on a right-hand side written here."""
import dataclasses
import pickle

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.interpolate import CubicSpline

import wheelset as ws
from wheelset import _args, _core

from reference_mechanics import G, hertz_reference


def cone_geometry(h, b, r, y):
    """Conical wheels on knife-edge rails as a table: dr = 2 h y, e = b, no angles."""
    return ws.ContactGeometry.knife_edge(y, 2 * h * y, e=b, radius=r)


@pytest.fixture(scope="module")
def cone():
    p = ws.Wheelset.default()
    return p, ws.with_geometry(p, cone_geometry(p.h, p.b, p.r, np.linspace(-0.3, 0.3, 601)),
                               wheel_load=0, creep="constant")


@pytest.mark.parametrize("model", ["linear", "tanh", "polach_dry"])
def test_a_cone_table_gives_the_cone(cone, model):
    p, q = cone
    assert q.values() == pytest.approx(p.values(), rel=1e-13)
    a = ws.simulate_creep(dataclasses.replace(p, v=50.0), [3e-3, 0, 0, 0], 5.0, model=model,
                          t_eval=np.linspace(0, 5, 51))
    b = ws.simulate_creep(dataclasses.replace(q, v=50.0), [3e-3, 0, 0, 0], 5.0, model=model,
                          t_eval=np.linspace(0, 5, 51))
    err = np.abs(b.s - a.s).max(axis=0) / np.abs(a.s).max(axis=0)
    assert err.max() < 1e-9, err
    np.testing.assert_allclose(ws.linear_eigenvalues(q, [20.0, 56.0, 80.0], model=model),
                               ws.linear_eigenvalues(p, [20.0, 56.0, 80.0], model=model),
                               rtol=1e-12)
    assert ws.linear_critical_speed(q, model=model) == pytest.approx(
        ws.linear_critical_speed(p, model=model), rel=1e-12)


def test_a_cone_table_gives_the_cones_hunting_branch_and_ramp(cone):
    p, q = cone
    b1, b2 = ws.hunting_branch(p), ws.hunting_branch(q)
    assert b2.nonlinear_critical_speed == pytest.approx(b1.nonlinear_critical_speed, rel=1e-10)
    r1 = ws.critical_speed(p, "ramp", deceleration=2.0)
    r2 = ws.critical_speed(q, "ramp", deceleration=2.0)
    assert r2.v == pytest.approx(r1.v, rel=1e-9)


@pytest.fixture(scope="module")
def s1002():
    y = np.linspace(-0.011, 0.011, 1101)
    g = ws.contact_geometry(ws.profiles.s1002(), ws.profiles.uic60(), y)
    p = dataclasses.replace(ws.Wheelset.default(), v=70.0)
    return g, ws.with_geometry(p, g, wheel_load=70e3, mu=0.3)


def reference_table(g, W, mu):
    """The table of docs/model.md section 12 written again: its columns (Hertz by SciPy,
    Kalker's coefficients) and a natural cubic spline in each region between the jumps
    (each side's line extended to them); table(y, nu) the values or their nu-th derivative."""
    r0 = 0.5 * (np.interp(0.0, g.y, g.r_left) + np.interp(0.0, g.y, g.r_right))
    E, nu = 2.1e11, 0.28
    cols = [g.r_left - r0, g.r_right - r0, g.e, np.cos(g.gamma_left), np.cos(g.gamma_right),
            -W * (np.tan(g.gamma_right) - np.tan(g.gamma_left))]
    for side, (r, gam) in enumerate(((g.r_left, g.gamma_left), (g.r_right, g.gamma_right))):
        N = W / np.cos(gam)
        B = -0.5 * (g.curvature_wheel[:, side] + g.curvature_rail[:, side])
        ab = np.array([hertz_reference(n, 0.5 / rr, bb)[:2] for n, rr, bb in zip(N, r, B)])
        c11, c22, _, _ = ws.kalker_coefficients(np.clip(ab[:, 0] / ab[:, 1], 0.1, 10.0), nu)
        cols += [G * ab[:, 0] * ab[:, 1] * c11, G * ab[:, 0] * ab[:, 1] * c22]
    cols += [mu * W / np.cos(g.gamma_left), mu * W / np.cos(g.gamma_right)]
    F = np.column_stack(cols)
    # the knots: the table's y and its jumps (each side's line extended to the jump);
    # a natural cubic spline of each column through each smooth region's knots
    y, pieces = g.y, []
    edges = [0] + [int(np.searchsorted(y, yj)) for yj in np.sort(g.jumps)] + [len(y)]
    for j, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        ys, fs = list(y[a:b]), list(F[a:b])
        if j > 0:      # the jump at the region's left end: the region's first line extended
            yj = np.sort(g.jumps)[j - 1]
            ys.insert(0, yj)
            fs.insert(0, F[a] + (F[a + 1] - F[a]) * (yj - y[a]) / (y[a + 1] - y[a]))
        if j < len(edges) - 2:   # and at its right end, its last line
            yj = np.sort(g.jumps)[j]
            ys.append(yj)
            fs.append(F[b - 1] + (F[b - 1] - F[b - 2]) * (yj - y[b - 1]) / (y[b - 1] - y[b - 2]))
        pieces.append((ys[0], ys[-1], CubicSpline(ys, np.array(fs), bc_type="natural")))

    def table(yy, nu=0):
        for lo, hi, sp in pieces:
            if yy <= hi or hi == pieces[-1][1]:
                return sp(yy, nu)
    return table, r0


def reference_field(g, p, W, mu):
    """The field of docs/model.md section 12 on reference_table's columns."""
    table, r0 = reference_table(g, W, mu)

    def field(t, s):
        rl, rr, e, cl, cr, fn, kxl, kyl, kxr, kyr, Cl, Cr = table(s[0])
        w = s[2] - p.v * s[1]
        Fy, Mz = fn, 0.0
        for sg, rho, c, kx, ky, C in ((-1, rl, cl, kxl, kyl, Cl), (1, rr, cr, kxr, kyr, Cr)):
            ux, uy = -sg * e * s[3] - p.v * rho / r0, w / c
            u = np.hypot(ux, uy)
            fx = -C * ux / u * np.tanh(kx * u / (C * p.v)) if u > 0 else 0.0
            fy = -C * uy / u * np.tanh(ky * u / (C * p.v)) if u > 0 else 0.0
            Fy += fy * c
            Mz -= sg * e * fx
        return [s[2], s[3], (-p.s_y * s[0] + Fy) / p.m, (-p.s_psi * s[1] + Mz) / p.J]
    return field


def against_radau(g, q, t_end, n, ref_tol, tol):
    """simulate_creep (tanh, from 4 mm at rest) against SciPy's Radau on reference_field
    (70 kN, mu 0.3): each component's largest error over its largest value, and the
    largest |y| [m]."""
    s0, t = [4e-3, 0.0, 0.0, 0.0], np.linspace(0, t_end, n)
    ref = solve_ivp(reference_field(g, q, 70e3, 0.3), (0, t_end), s0, method="Radau",
                    t_eval=t, rtol=ref_tol[0], atol=ref_tol[1])
    assert ref.success
    tr = ws.simulate_creep(q, s0, t_end, model="tanh", t_eval=t, rtol=tol[0], atol=tol[1])
    err = np.abs(tr.s - ref.y.T).max(axis=0) / np.abs(ref.y.T).max(axis=0)
    return err, np.abs(tr.s[:, 0]).max()


def test_s1002_on_uic60_against_radau_on_a_numpy_field():
    # 1:20 inclination: the contact's jumps lie at +-5.98 mm only, outside this motion
    # (the table's kinks every 0.02 mm limit both integrators to about 1e-9)
    g = ws.contact_geometry(ws.profiles.s1002(), ws.profiles.uic60(),
                            np.linspace(-0.011, 0.011, 1101), inclination=1 / 20)
    assert np.all(np.abs(g.jumps) > 5.9e-3)
    q = ws.with_geometry(dataclasses.replace(ws.Wheelset.default(), v=70.0), g,
                         wheel_load=70e3, mu=0.3)
    err, y_max = against_radau(g, q, 1.5, 31, (1e-11, 1e-14), (1e-11, 1e-14))
    assert err.max() < 3e-8, err
    assert y_max < 5.9e-3


def test_the_linearisation_against_the_numpy_fields_jacobian(s1002):
    g, q = s1002
    field = reference_field(g, q, 70e3, 0.3)
    # the reference field's Jacobian at the centre by central differences
    jac = np.empty((4, 4))
    for j, d in enumerate((1e-9, 1e-9, 1e-7, 1e-7)):
        ds = np.zeros(4)
        ds[j] = d
        jac[:, j] = (np.array(field(0, ds)) - np.array(field(0, -ds))) / (2 * d)
    lam = np.linalg.eigvals(jac)
    lam = lam[np.argsort(-lam.real, kind="stable")]
    np.testing.assert_allclose(ws.linear_eigenvalues(q, [q.v])[0], lam, rtol=1e-6)
    assert q.b == pytest.approx(float(np.interp(0.0, g.y, g.e)), rel=1e-12)
    assert q.r == pytest.approx(np.interp(0.0, g.y, g.r_left), rel=1e-15)
    assert q.s_y == ws.Wheelset.default().s_y
    cone = q.conical()
    assert cone.s_y > q.s_y   # the normal loads' stiffness at the centre
    assert ws.linear_critical_speed(q) == ws.linear_critical_speed(cone)


def test_geometry_wheelsets_are_refused_where_not_supported(s1002):
    _, q = s1002
    with pytest.raises(ValueError, match="contact geometry"):
        q.normalized()
    with pytest.raises(ValueError, match="contact geometry"):
        ws.stability_chart(q, "h", [0.1, 0.2], model="tanh")
    with pytest.raises(ValueError, match="contact geometry"):
        ws.creep_jacobian(q, [0, 0, 0, 0])
    with pytest.raises(TypeError, match="geometry"):
        ws.with_geometry(ws.Wheelset.default(), "S1002")
    with pytest.raises(ValueError, match="dr"):
        ws.ContactGeometry.knife_edge([0.0, 1e-3], [0.0])
    with pytest.raises(ValueError, match="radius"):
        ws.ContactGeometry.knife_edge([0.0, 1e-3], [0.0, 1e-4], radius=-1.0)
    with pytest.raises(ValueError, match="wheel_load"):
        ws.with_geometry(ws.Wheelset.default(), s1002[0])
    with pytest.raises(ws.SimulationError):   # leaves the table's +-11 mm
        ws.simulate_creep(dataclasses.replace(q, v=120.0), [1e-3, 0, 0, 0], 20.0, model="linear")
    assert pickle.loads(pickle.dumps(q)).values() == q.values()


@pytest.mark.slow
def test_s1002_on_uic60_140_through_its_jumps_against_radau(s1002):
    # 1:40: the contact jumps at +-0.21 mm (tread) and +-4.85, +-6.25 mm (the flange's root)
    # are crossed; the integrator stops on each (Radau steps over them: at rtol 1e-12 it
    # fails with a step below the spacing of doubles, at 1e-10 it gets through)
    err, y_max = against_radau(*s1002, 0.6, 13, (1e-10, 1e-13), (1e-12, 1e-15))
    assert err.max() < 1e-6, err
    assert y_max > 4.85e-3


def test_the_monodromy_through_the_jumps_against_finite_differences(s1002):
    # the variational equations cross each contact jump with its saltation matrix:
    # the flow's derivatives against central differences of the flow (1:40, three jumps
    # crossed per swing)
    _, q = s1002
    q = dataclasses.replace(q, v=90.0)
    s0, T, rt, at = np.array([1e-3, 0.0, 0.0, 0.0]), 0.3, 1e-12, 1e-15

    def flow(w, s, var):
        return _core.creep_flow(_args.core_args(w), s, T, _args.CREEP_MODELS["tanh"], rt, at,
                                10_000_000, var)
    r = flow(q, s0, 2)
    assert r["status"] == 0
    fd = np.empty((4, 4))
    for j, d in enumerate((1e-7, 1e-7, 1e-5, 1e-5)):
        e = np.zeros(4)
        e[j] = d
        fd[:, j] = (flow(q, s0 + e, 0)["sT"] - flow(q, s0 - e, 0)["sT"]) / (2 * d)
    assert np.abs(r["phi"] - fd).max() < 1e-6 * np.abs(fd).max()
    dv = 1e-4
    fv = (flow(dataclasses.replace(q, v=90.0 + dv), s0, 0)["sT"]
          - flow(dataclasses.replace(q, v=90.0 - dv), s0, 0)["sT"]) / (2 * dv)
    assert np.abs(r["dsdv"] - fv).max() < 1e-4 * np.abs(fv).max()


# ---- the Coulomb model's rolling on a geometry (the poster's analysis carried over) ----

def test_rolling_slip_and_directions_of_a_cone_are_the_posters(cone):
    p, q = cone
    y, psi = np.array([0.01, -0.03, 0.05]), np.array([0.002, 0.001, -0.004])
    sl = ws.rolling_slip(q, y, psi)
    n = p.normalized()
    x = p.b * psi
    np.testing.assert_allclose(sl.P, -(n.alpha_x**2 - n.omega**2) * x, rtol=1e-9)
    np.testing.assert_allclose(sl.Q, -(n.alpha_y**2 - n.omega**2) * y, rtol=1e-9)
    np.testing.assert_allclose([sl.kappa, sl.eta], [[n.kappa] * 3, [n.eta] * 3], rtol=1e-12)
    d, ref = ws.rolling_directions(q, y, psi), ws.limit_directions(n, x, y)
    np.testing.assert_array_equal(d.count, ref.count)
    np.testing.assert_allclose(d.phi, ref.phi, rtol=1e-8)
    np.testing.assert_allclose(d.udot, ref.udot, rtol=1e-8)


def test_rolling_amplitude_limit_of_a_cone_is_eq_13(cone):
    p, q = cone
    v = np.array([10.0, 30.0, 45.0, 60.0, 80.0])
    ref = [ws.amplitude_limits(dataclasses.replace(p, v=float(s)).normalized())[2] for s in v]
    np.testing.assert_allclose(ws.rolling_amplitude_limit(q, v), ref, rtol=2e-6)


def reference_rolling(table, r0, p, v):
    """The rolling kinematics y' = v psi, psi' = -v dr / (2 e r) and the slip function
    (P / (kappa eta))^2 + (Q / kappa)^2 of docs/model.md section 12, written here."""
    def kin(t, s):
        f = table(s[0])
        return [v * s[1], -v * (f[1] - f[0]) / (2 * f[2] * r0)]

    def slip(y, psi):
        f, d = table(y), table(y, 1)
        e, dr, C = f[2], f[1] - f[0], 0.5 * (f[10] + f[11])
        P = psi * (-e * p.s_psi / p.J - v * v * d[2] * dr / (2 * e * r0)
                   + v * v * (d[1] - d[0]) / (2 * r0))
        Q = (-p.s_y * y + f[5]) / p.m + v * v * dr / (2 * e * r0)
        kappa, eta = 2 * C / p.m, p.m * e * e / p.J
        return (P / (kappa * eta)) ** 2 + (Q / kappa) ** 2
    return kin, slip


def brute_force_amax(g, p, W, mu, v):
    """A_max by brute force: the rolling orbit from (y_hat, 0) integrated by SciPy for half
    a swing, the slip function on it (reference_rolling), and brentq on y_hat for its
    largest value to reach 1."""
    kin, slip = reference_rolling(*reference_table(g, W, mu), p, v)

    def smax(a):
        turn = lambda t, s: s[1] if t > 0 else 1.0   # psi = 0 again: the other turning point
        turn.terminal, turn.direction = True, 1
        sol = solve_ivp(kin, (0, 10.0), [a, 0.0], events=turn, rtol=1e-11, atol=1e-14,
                        dense_output=True, max_step=0.002)
        return max(slip(*sol.sol(t)) for t in np.linspace(0, sol.t[-1], 801)) - 1.0
    return brentq(smax, 1e-3, 5.9e-3, xtol=1e-9)


@pytest.mark.parametrize("v", [30.0, 80.0])
def test_rolling_amplitude_limit_on_s1002_against_a_brute_force_orbit_scan(v):
    # 1:20: the contact's jumps at +-5.98 mm, beyond the orbits that first slip
    c = ws.examples.COOPERRIDER
    g = ws.contact_geometry(ws.profiles.s1002(), ws.profiles.uic60(),
                            np.linspace(-0.012, 0.012, 2401), radius=c["r"], inclination=1 / 20)
    base = ws.Wheelset(m=c["m"], J=c["J"], b=c["b"], r=c["r"], h=0.1, s_y=c["s_y"],
                       s_psi=c["s_psi"], C=c["mu"] * c["wheel_load"], k_x=1e7, k_y=1e7, v=v)
    q = ws.with_geometry(base, g, wheel_load=c["wheel_load"], mu=c["mu"])
    a = float(ws.rolling_amplitude_limit(q, [v])[0])
    assert a < 5.9e-3
    assert a == pytest.approx(brute_force_amax(g, q, c["wheel_load"], c["mu"], v), rel=2e-4)


def test_rolling_cannot_cross_a_contact_jump():
    # S1002/UIC60 1:40: the tread's jump at 0.21 mm bounds every rolling orbit
    q, _ = ws.examples.cooperrider(n=481)
    a = ws.rolling_amplitude_limit(q, [20.0, 60.0, 100.0])
    jumps = q.geometry.geometry.jumps
    np.testing.assert_allclose(a, np.min(jumps[jumps > 0]), rtol=1e-9)
    with pytest.raises(TypeError, match="ProfiledWheelset"):
        ws.rolling_amplitude_limit(ws.Wheelset.default(), [30.0])
    with pytest.raises(ValueError, match="speeds"):
        ws.rolling_amplitude_limit(q, [-1.0])


def test_rolling_exit_on_a_cone_is_the_posters_exact_exit(cone):
    p, q = cone
    p, q = dataclasses.replace(p, v=45.0), dataclasses.replace(q, v=45.0)
    y0, psi0 = np.array([0.05, 0.15, 0.02, -0.12]), np.array([0.0, -0.002, 0.0, 0.003])
    r = ws.rolling_exit_on(q, y0, psi0)
    t, x, y = ws.rolling_exit(p.normalized(), p.b * psi0, y0)
    np.testing.assert_array_equal(np.isfinite(r.t), np.isfinite(t))
    fin = np.isfinite(t)
    np.testing.assert_allclose(r.t[fin], t[fin], rtol=1e-8)
    np.testing.assert_allclose(r.y[fin], y[fin], rtol=1e-8)
    np.testing.assert_allclose(p.b * r.psi[fin], x[fin], rtol=1e-8)
    assert set(r.reason[fin]) == {1} and set(r.reason[~fin]) == {0}


def test_rolling_exit_on_s1002_against_scipy_events():
    # 1:20 at 60 m/s: the kinematics and the slip function written here, solve_ivp's events
    c = ws.examples.COOPERRIDER
    q, _ = ws.examples.cooperrider(v=60.0, inclination=1 / 20, n=1201)
    g = q.geometry.geometry
    kin, slip_of = reference_rolling(*reference_table(g, c["wheel_load"], c["mu"]), q, q.v)
    slip = lambda t, s: slip_of(s[0], s[1]) - 1.0
    slip.terminal, slip.direction = True, 1
    y0, psi0 = 4e-3, 2e-3      # a start inside the rolling region on an orbit that slips
    assert slip(0, [y0, psi0]) < 0
    ref = solve_ivp(kin, (0, 2.0), [y0, psi0], events=slip, rtol=1e-12, atol=1e-15,
                    max_step=1e-3)
    r = ws.rolling_exit_on(q, y0, psi0, rtol=1e-12, atol=1e-15)
    assert int(r.reason) == 1
    assert float(r.t) == pytest.approx(ref.t_events[0][0], rel=1e-7)
    np.testing.assert_allclose([float(r.y), float(r.psi)], ref.y_events[0][0], rtol=1e-6)
    # on 1:40 the orbit through the tread's jump ends there
    q40, _ = ws.examples.cooperrider(v=60.0, n=601)
    j = q40.geometry.geometry.jumps
    r = ws.rolling_exit_on(q40, [1.5e-4, 0.0], [3e-4, 1e-3])
    assert list(r.reason) == [2, 2]
    np.testing.assert_allclose(r.y, j[j > 0].min(), rtol=1e-9)


def test_ramp_on_profiles_against_constant_speed_runs():
    # True's ramp on S1002/UIC60 1:40 (hunting dies out far below the linear critical
    # speed): constant-speed runs from a 1 mm disturbance keep hunting 3 m/s above where the
    # ramp lost it and die out 1 m/s below
    q, _ = ws.examples.cooperrider(n=1201)
    lin = ws.linear_critical_speed(q)
    r = ws.critical_speed(q, "ramp", deceleration=2.0, v_start=1.08 * lin, v_end=0.35 * lin,
                          s0=[5e-3, 0, 0, 0], settle=10.0)
    assert r.v < 0.7 * lin
    for dv, hunts in ((3.0, True), (-1.0, False)):
        tr = ws.simulate_creep(dataclasses.replace(q, v=r.v + dv), [1e-3, 0, 0, 0], 30.0,
                               model="tanh", t_eval=np.linspace(0, 30, 3001))
        assert (np.abs(tr.s[-300:, 0]).max() > 1e-4) == hunts, (dv, np.abs(tr.s[-300:, 0]).max())


def test_sections_and_exponents_on_a_cone_table(cone):
    p, q = cone
    p60, q60 = dataclasses.replace(p, v=60.0), dataclasses.replace(q, v=60.0)
    s0 = [5e-3, 0.0, 0.0, 0.0]
    a = ws.poincare_section(p60, s0, 4.0, t_transient=1.0)
    b = ws.poincare_section(q60, s0, 4.0, t_transient=1.0)
    assert a.shape == b.shape
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-8 * np.abs(a).max())
    la = ws.lyapunov_exponents(p60, s0, 4.0, t_transient=1.0)
    lb = ws.lyapunov_exponents(q60, s0, 4.0, t_transient=1.0)
    np.testing.assert_allclose(lb, la, rtol=1e-6, atol=1e-6)
