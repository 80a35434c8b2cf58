"""Long-time dynamics: Poincare sections, bifurcation diagrams and Lyapunov exponents.

Reference: SciPy's DOP853 at rtol 1e-12 on the NumPy equations
(tests/reference.py) with the event dy/dt = 0 crossed downwards, located by
SciPy's own root finder on its dense output; and the periodic orbit found by
shooting, which a settled section must repeat.
"""
import dataclasses
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import wheelset as ws
from reference import creep, slipping

P60 = dataclasses.replace(ws.Wheelset.default(), v=60.0)


def scipy_section(p, s0, t_end, model="tanh"):
    def ev(t, s):
        return s[2]   # dy/dt
    ev.direction = -1
    sol = solve_ivp(lambda t, s: creep(p.values(), s, model), (0, t_end), s0,
                    method="DOP853", rtol=1e-12, atol=1e-15, events=ev)
    # SciPy counts the start itself (dy = 0 there, then falling); a start on
    # the section is not a passage from above
    keep = sol.t_events[0] > 0
    return sol.t_events[0][keep], sol.y_events[0][keep]


@pytest.mark.slow
def test_section_against_scipy_events():
    s0 = [2e-3, 0.0, 0.0, 0.0]
    t, pts = ws.poincare_section(P60, s0, 3.0, return_times=True)
    t_ref, ref = scipy_section(P60, s0, 3.0)
    assert len(t) == len(t_ref) > 10
    np.testing.assert_allclose(t, t_ref, rtol=0, atol=1e-9)
    scale = np.max(np.abs(ref), axis=0)
    scale[2] = np.max(np.abs(ref[:, 3]))   # dy = 0 there: the velocities' scale
    assert np.max(np.abs(pts - ref) / scale) < 1e-7
    assert np.all(np.abs(pts[:, 2]) < 1e-9 * scale[2])   # on the section
    # only downward crossings: y is a maximum of each cycle
    acc = creep(P60.values(), pts, "tanh")[:, 2]
    assert np.all(acc < 0)


@pytest.mark.slow
def test_section_with_the_flange_against_scipy():
    """Conicity 0.3 with the flange at 60 m/s, from 2 delta: a cycle on the
    flange; DOP853 steps over the flange's kinks by rejecting steps, the
    package stops on them."""
    p = dataclasses.replace(ws.Wheelset.with_flange(), h=0.3, v=60.0)
    s0 = [2 * p.delta, 0.0, 0.0, 0.0]
    t, pts = ws.poincare_section(p, s0, 5.0, return_times=True)
    t_ref, ref = scipy_section(p, s0, 5.0)
    assert len(t) == len(t_ref) > 40 and np.all(pts[:, 0] > p.delta)   # on the flange
    np.testing.assert_allclose(t, t_ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(pts[:, 0], ref[:, 0], rtol=0, atol=1e-10)


@pytest.mark.slow
def test_settled_section_is_the_stable_cycle():
    o = ws.periodic_orbit(P60, ws.simulate_creep(P60, [1e-3, 0, 0, 0], 20.0).s[-1])
    pts = ws.poincare_section(P60, [1e-3, 0, 0, 0], 40.0, t_transient=35.0)
    assert len(pts) > 20
    # a cycle has one lateral maximum: every point is the orbit's start (y > 0) ...
    top = pts[pts[:, 0] > 0]
    np.testing.assert_allclose(top, np.tile(o.state0, (len(top), 1)),
                               atol=1e-8 * np.max(np.abs(o.s)))


def test_max_points_transient_and_bad_input():
    pts = ws.poincare_section(P60, [2e-3, 0, 0, 0], 3.0, max_points=5)
    assert pts.shape == (5, 4)
    t, _ = ws.poincare_section(P60, [2e-3, 0, 0, 0], 3.0, t_transient=2.0, return_times=True)
    assert np.all(t >= 2.0)
    assert ws.poincare_section(P60, [0, 0, 0, 0], 1.0).shape == (0, 4)   # at rest: none
    with pytest.raises(ValueError, match="t_transient"):
        ws.poincare_section(P60, [1e-3, 0, 0, 0], 1.0, t_transient=2.0)
    with pytest.raises(ValueError, match="t_end"):
        ws.poincare_section(P60, [1e-3, 0, 0, 0], np.inf)
    with pytest.raises(ValueError, match="s0"):
        ws.poincare_section(P60, [1e-3, 0, 0], 1.0)
    with pytest.raises(ValueError, match="model"):
        ws.poincare_section(P60, [1e-3, 0, 0, 0], 1.0, model="coulomb")
    with pytest.raises(ValueError, match="max_points"):
        ws.poincare_section(P60, [1e-3, 0, 0, 0], 1.0, max_points=0)
    with pytest.raises(TypeError, match="p"):
        ws.poincare_section("P60", [1e-3, 0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="model"):
        ws.poincare_section(P60.normalized(), [1e-3, 0, 0, 0], 1.0, model="tanh")
    with pytest.raises(ws.SimulationError):
        ws.poincare_section(P60, [1e-3, 0, 0, 0], 10.0, max_steps=10)


# ---- the Coulomb model's section --------------------------------------------

Q_SR = ws.examples.SLIP_ROLL_EXAMPLE   # slip-roll cycles (docs/model.md section 7)


def test_coulomb_section_of_a_rolling_orbit_is_exact():
    """Inside A_max the wheelset rolls for ever on the ellipse (8): its
    section points are the maxima of y(t) = y0 cos(omega t) + lam x0
    sin(omega t) (eq 7): y = A, x = 0, at t = (theta + 2 pi k) / omega."""
    q = Q_SR
    a_max = ws.amplitude_limits(q)[2]
    x0, y0 = 0.3 * a_max / q.lam, -0.4 * a_max
    t, pts = ws.poincare_section(q, [0.0, 0.0, x0, y0], 40.0, return_times=True)
    amp, theta = np.hypot(y0, q.lam * x0), np.arctan2(q.lam * x0, y0)
    k = np.arange(0, 100)
    t_ref = (theta + 2 * np.pi * k) / q.omega
    t_ref = t_ref[(t_ref > 0) & (t_ref <= 40.0)]
    np.testing.assert_allclose(t, t_ref, rtol=0, atol=1e-12 * 40)
    np.testing.assert_allclose(pts[:, 3], amp, rtol=1e-13)
    np.testing.assert_allclose(pts[:, :3], 0.0, atol=1e-13 * amp)
    # the transient drops the early ones, max_points stops the run
    t2, _ = ws.poincare_section(q, [0.0, 0.0, x0, y0], 40.0, t_transient=20.0,
                                return_times=True, max_points=3)
    np.testing.assert_array_equal(t2, t[t >= 20.0][:3])


@pytest.mark.slow
def test_coulomb_section_against_the_reference_simulator():
    """A start rolling above A_max: slip, stick, ... onto the slip-roll
    cycle.  The first two section points against the state of the
    independent event-driven reference (tests/reference_sim.py, SciPy DOP853
    in the slipping phases) at the same times, where its dy/dt vanishes."""
    import reference_sim as rs
    q = Q_SR
    qt = tuple(q.values())
    z0 = [0.0, 0.0, 0.0, 1.3 * ws.amplitude_limits(q)[2]]
    t, pts = ws.poincare_section(q, z0, 2.5, return_times=True)
    assert len(t) == 2
    tr = ws.simulate(q, z0, 2.5)
    assert len(tr.events) > 2                          # it has slipped and stuck
    for tk, zk in zip(t, pts):
        _, z_ref = rs.simulate(qt, z0, tk)
        # (test_simulate's tolerance for the events and end states)
        np.testing.assert_allclose(zk, z_ref, rtol=0, atol=1e-9)
        assert abs(z_ref[1] + q.lam * q.omega * z_ref[2]) < 1e-9
        # a maximum: dy/dt falls through 0 (eq 6's d(u_y)/dt + lam omega dx/dt < 0)
        dz = slipping(qt, zk)
        assert dz[1] + q.lam * q.omega * dz[2] < 0


def test_coulomb_section_settles_on_the_slip_roll_cycle():
    """After the transient one point a period of the cycle that
    ws.periodic_orbit finds by Newton on the stick-level map (a second
    method): the times one period apart, the points all alike."""
    q = Q_SR
    z0 = [0.0, 0.0, 0.0, 1.3 * ws.amplitude_limits(q)[2]]
    t, pts = ws.poincare_section(q, z0, 60.0, t_transient=40.0, return_times=True)
    orbit = ws.periodic_orbit(q, ws.simulate(q, z0, 40.0).z[-1])
    assert len(t) > 10
    np.testing.assert_allclose(np.diff(t), orbit.period, rtol=1e-8)
    np.testing.assert_allclose(pts, np.tile(pts[-1], (len(pts), 1)), rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.max(pts[:, 3]), orbit.amplitude, rtol=1e-4)


def test_coulomb_bifurcation_diagram_and_bad_input():
    pytest.importorskip("xarray")
    q = Q_SR
    a_max = ws.amplitude_limits(q)[2]
    ds = ws.bifurcation_diagram(q, [q.omega, 1.05 * q.omega], s0=[0, 0, 0, 1.3 * a_max],
                                t_end=30.0, t_transient=20.0, n_points=20, progress=False)
    assert ds.section.dims == ("omega", "point", "component")
    assert list(ds.component.values) == ["u_x", "u_y", "x", "y"]
    n = int(ds["count"][0])
    ref = ws.poincare_section(q, [0, 0, 0, 1.3 * a_max], 30.0, t_transient=20.0,
                              max_points=20)
    np.testing.assert_array_equal(ds.section.values[0, :n], ref)
    with pytest.raises(ValueError, match="model"):
        ws.bifurcation_diagram(q, [1.0], model="tanh")
    with pytest.raises(ValueError, match="model"):
        ws.poincare_section(q, [0, 0, 0, 0.1], 1.0, model="linear")
    with pytest.raises(ValueError, match="t_transient"):
        ws.poincare_section(q, [0, 0, 0, 0.1], 1.0, t_transient=2.0)
    with pytest.raises(ValueError, match="z0|s0"):
        ws.poincare_section(q, [0, 0, 0.1], 1.0)
    with pytest.raises(ws.SimulationError):
        ws.poincare_section(q, [0.0, 0.0, 0.0, 1.3 * a_max], 30.0, max_steps=10)


@pytest.mark.slow
def test_bifurcation_diagram():
    """Below the fold (50 m/s) a 1 mm disturbance dies out; at 60 m/s it
    settles on the hunting cycle, whose start on the section every point
    after the transient repeats; the same numbers on threads."""
    pytest.importorskip("xarray")
    kw = dict(t_end=40.0, t_transient=35.0, n_points=40, progress=False)
    ds = ws.bifurcation_diagram(ws.Wheelset.default(), [50.0, 60.0], **kw)
    assert ds.section.dims == ("v", "point", "component")
    assert list(ds.point_status.values) == [0, 0]
    y = ds.section.sel(component="y").values
    # (decayed to the tolerances, the steps outgrow the period and the section
    # may record nothing at all)
    assert int(ds["count"][0]) == 0 or np.nanmax(np.abs(y[0])) < 1e-6
    o = ws.periodic_orbit(P60, ws.simulate_creep(P60, [1e-3, 0, 0, 0], 20.0).s[-1])
    n = int(ds["count"][1])
    assert 20 < n <= 40 and np.isnan(y[1, n:]).all()
    np.testing.assert_allclose(ds.section.values[1, :n], np.tile(o.state0, (n, 1)),
                               atol=1e-8 * np.max(np.abs(o.s)))
    with ThreadPoolExecutor(2) as ex:
        ds2 = ws.bifurcation_diagram(ws.Wheelset.default(), [50.0, 60.0], executor=ex, **kw)
    np.testing.assert_array_equal(ds2.section.values, ds.section.values)
    with pytest.raises(ValueError, match="speeds"):
        ws.bifurcation_diagram(P60, [-1.0], **kw)
    with pytest.raises(ValueError, match="t_transient"):
        ws.bifurcation_diagram(P60, [60.0], t_end=1.0, t_transient=2.0)
    with pytest.raises(ValueError, match="model"):
        ws.bifurcation_diagram(P60, [60.0], model="coulomb")


@pytest.mark.slow
def test_lyapunov_exponents_of_a_stable_cycle_are_its_floquet_exponents():
    """Averaged over whole periods from a start on the cycle: the trivial
    exponent 0 and the real multiplier's log|mu|/T to 1e-6; the complex pair
    of multipliers (|mu| 0.46) to 1e-6 in its mean (QR splits a rotating pair
    unevenly, by a bounded factor: each alone within 1.5 / t, t the averaging
    time)."""
    o = ws.periodic_orbit(P60, ws.simulate_creep(P60, [1e-3, 0, 0, 0], 20.0).s[-1])
    T = o.period
    mu = o.multipliers
    ref = np.sort(np.log(np.abs(mu)) / T)[::-1]
    lam, t, run = ws.lyapunov_exponents(P60, o.state0, 220 * T, t_transient=20 * T,
                                        tau=T / 4, return_history=True)
    assert np.all(np.diff(lam) <= 0) and run.shape == (800, 4) and t[-1] == pytest.approx(220 * T)
    assert abs(lam[0] - ref[0]) < 1e-6 and abs(lam[3] - ref[3]) < 1e-6 * abs(ref[3])
    assert np.sum(np.abs(mu.imag) > 1e-9) == 2   # the pair
    assert abs(lam[1] + lam[2] - ref[1] - ref[2]) < 1e-6
    assert np.max(np.abs(lam[1:3] - ref[1:3])) < 1.5 / (200 * T)


@pytest.mark.slow
def test_lyapunov_exponents_at_the_equilibrium_and_the_divergence():
    """At s = 0 below the critical speed: the real parts of the linear
    eigenvalues (two complex pairs: the slow pair's mean to 1e-6, the fast
    pair's, -350 1/s, to 1e-4: it decays by e^-17 an interval, to where the
    absolute tolerance of the variational equations counts; each within 1%);
    on a transient: the sum equals the time average of trace J, the Jacobian
    by central differences of the NumPy equations along a sampled trajectory
    (Simpson's rule)."""
    from scipy.integrate import simpson

    from reference import central_jacobian

    p40 = dataclasses.replace(ws.Wheelset.default(), v=40.0)
    ev = np.sort(ws.linear_eigenvalues(p40, [40.0])[0].real)[::-1]
    lam = ws.lyapunov_exponents(p40, [0, 0, 0, 0], 20.0, t_transient=5.0)
    assert abs(lam[:2].mean() / ev[:2].mean() - 1) < 1e-6
    assert abs(lam[2:].mean() / ev[2:].mean() - 1) < 1e-4
    np.testing.assert_allclose(lam, ev, rtol=1e-2)
    p58 = dataclasses.replace(ws.Wheelset.default(), v=58.0)
    s0 = [5e-3, 0, 0, 0]
    lam = ws.lyapunov_exponents(p58, s0, 6.0, t_transient=1.0)
    te = np.linspace(1.0, 6.0, 20001)
    tr = ws.simulate_creep(p58, s0, 6.0, t_eval=np.r_[0.0, te], rtol=1e-11, atol=1e-14)
    trace = [np.trace(central_jacobian(lambda s: creep(p58.values(), s, "tanh"), si))
             for si in tr.s[1:]]
    assert abs(lam.sum() / (simpson(trace, x=te) / 5.0) - 1) < 1e-6


def test_lyapunov_bad_input():
    with pytest.raises(ValueError, match="t_transient"):
        ws.lyapunov_exponents(P60, [1e-3, 0, 0, 0], 1.0, t_transient=1.0)
    with pytest.raises(ValueError, match="tau"):
        ws.lyapunov_exponents(P60, [1e-3, 0, 0, 0], 1.0, tau=-1.0)
    with pytest.raises(ValueError, match="s0"):
        ws.lyapunov_exponents(P60, [1e-3, 0], 1.0)
    with pytest.raises(TypeError, match="p"):
        ws.lyapunov_exponents("P60", [1e-3, 0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="model"):
        ws.lyapunov_exponents(P60, [1e-3, 0, 0, 0], 1.0, model="coulomb")
    q = Q_SR
    with pytest.raises(ValueError, match="model"):
        ws.lyapunov_exponents(q, [0, 0, 0, 0.01], 1.0, model="tanh")
    with pytest.raises(ValueError, match="episodes"):
        ws.lyapunov_exponents(q, [0, 0, 0, 0.01], 1.0, episodes=0)
    with pytest.raises(ValueError, match="fewer than two STICK"):
        ws.lyapunov_exponents(q, [0, 0, 0, 1.3 * ws.amplitude_limits(q)[2]], 0.5)
    qx = ws.Normalized(2.0, 3.0, 4.0, 2.0, 1.5, 1.0)
    with pytest.raises(ValueError, match="both crosses"):     # STICKs, then CROSSes
        ws.lyapunov_exponents(qx, [0.5, 0.3, 0.0, 0.686], 15.6)
    with pytest.raises(ValueError, match="fewer than three times"):
        ws.lyapunov_exponents(qx, [0.5, 0.3, 0.0, 0.686], 10.0, t_transient=7.0)


# ---- the Coulomb model's exponents ------------------------------------------

def test_coulomb_exponents_of_the_slip_roll_cycle():
    """On the stable slip-roll cycle: -inf twice (the collapse onto Sigma at
    each STICK), the flow direction's 0, and log|mu| / T with the
    multiplier mu = d l_2 / d l_0 of the stick levels two STICKs on, from
    central differences of plain simulations (no saltation, no variational
    equations): to 1e-6 (the issue asks 1e-4)."""
    q = Q_SR
    z0 = [0.0, 0.0, 0.0, 1.3 * ws.amplitude_limits(q)[2]]
    lam, t, run = ws.lyapunov_exponents(q, z0, 100.0, t_transient=40.0, return_history=True)
    assert np.all(np.isneginf(lam[2:]))
    # the cycle's stick point, from the settled simulation
    st = ws.simulate(q, z0, 40.0).events
    st = st[st["kind"] == ws.EventKind.STICK][-1]
    x, y = st["x"], st["y"]
    level = np.hypot(q.lam * x, y)
    eps = 1e-5
    out = []
    for e in (-eps, eps):
        tr = ws.simulate(q, [0, 0, x * (1 + e), y * (1 + e)], 5.0, rtol=1e-12, atol=1e-14)
        s2 = tr.events[tr.events["kind"] == ws.EventKind.STICK][1]
        out.append((np.hypot(q.lam * s2["x"], s2["y"]), s2["t"]))
    mu = (out[1][0] - out[0][0]) / (2 * eps * level)
    period = 0.5 * (out[0][1] + out[1][1])
    assert 0 < mu < 1                                    # stable
    assert abs(lam[0]) < 1e-6
    np.testing.assert_allclose(lam[1], np.log(mu) / period, rtol=1e-6)
    assert len(t) == len(run) > 3 and np.all(np.diff(t) > 0)


def test_coulomb_exponents_through_crossings():
    """A stable slip-cross cycle (eta = 4.01: the motion crosses Sigma twice
    a period, CROSS events only).  Against log|mu| / T of the multipliers of
    its monodromy by central differences of plain simulations from a point
    half-way between two crossings (the event-driven simulator at rtol
    1e-12: no variational equations, no saltation): the three finite
    exponents to 1e-4; the fourth is -inf (each crossing drops the arrival
    angle: rank 3; the differences give a multiplier at their noise, 1e-5 of the
    next)."""
    q = ws.Normalized(2.8246955442269743, 3.4475606623645962, 4.010954000680592,
                      2.6435106914689235, 0.5839639382636609, 1.0)
    z0 = np.array([-0.62295547, -0.36613368, -0.27212949, -0.15815008])
    ev = ws.simulate(q, z0, 100.0, rtol=1e-12, atol=1e-14).events
    assert np.all(ev[ev["t"] > 40]["kind"] == ws.EventKind.CROSS)
    tc = ev["t"][ev["kind"] == ws.EventKind.CROSS]
    T = tc[-1] - tc[-3]
    zm = ws.simulate(q, z0, 0.5 * (tc[-3] + tc[-2]), rtol=1e-12, atol=1e-14).z[-1]

    def flow(z):
        return ws.simulate(q, z, T, rtol=1e-12, atol=1e-14).z[-1]

    h = 1e-6
    M = np.column_stack([(flow(zm + h * e) - flow(zm - h * e)) / (2 * h) for e in np.eye(4)])
    mu = np.sort(np.abs(np.linalg.eigvals(M)))[::-1]
    assert abs(mu[0] - 1) < 1e-5 and mu[3] < 1e-4 * mu[2]
    lam, t, run = ws.lyapunov_exponents(q, z0, 200.0, t_transient=60.0, return_history=True)
    np.testing.assert_allclose(lam[1:3], np.log(mu[1:3]) / T, rtol=1e-4)
    assert abs(lam[0]) < 1e-6
    assert np.isneginf(lam[3]) and np.all(np.isneginf(run[:, 3]))


def test_coulomb_exponents_rolling_and_slipping():
    """Rolling inside A_max for ever: exactly (0, 0, -inf, -inf).  Slipping
    without an event: the exponents of the tangent map over the window, whose
    QR factor's diagonal comes from central differences of SciPy's DOP853
    flow of the NumPy eq (6) (rtol 1e-12); their sum is the time average of
    the divergence of eq (6), -(eta kappa u_y^2 + kappa u_x^2) / u^3."""
    from scipy.integrate import quad, solve_ivp

    q = Q_SR
    qt = q.values()
    a_max = ws.amplitude_limits(q)[2]
    lam = ws.lyapunov_exponents(q, [0.0, 0.0, 0.2 * a_max / q.lam, 0.5 * a_max], 30.0)
    np.testing.assert_array_equal(lam, [0.0, 0.0, -np.inf, -np.inf])
    z0 = np.array([0.5, 0.3, 0.0, 0.1])
    T = 0.3
    tr = ws.simulate(q, z0, T)
    assert len(tr.events) == 0 and np.all(tr.mode == ws.Mode.SLIP)
    lam = ws.lyapunov_exponents(q, z0, T, tau=T / 7)

    def flow(z):
        sol = solve_ivp(lambda t, z: slipping(qt, z), (0, T), z, method="DOP853", rtol=1e-12,
                        atol=1e-14, dense_output=True)
        return sol

    h = 1e-6
    Phi = np.column_stack([(flow(z0 + h * e).y[:, -1] - flow(z0 - h * e).y[:, -1]) / (2 * h)
                           for e in np.eye(4)])
    ref = np.sort(np.log(np.abs(np.diag(np.linalg.qr(Phi)[1]))) / T)[::-1]
    np.testing.assert_allclose(lam, ref, rtol=1e-5, atol=1e-6)
    sol = flow(z0)

    def div(t):
        ux, uy = sol.sol(t)[:2]
        u = np.hypot(ux, uy)
        return -(q.eta * q.kappa * uy**2 + q.kappa * ux**2) / u**3

    np.testing.assert_allclose(lam.sum(), quad(div, 0, T, epsabs=1e-12)[0] / T, rtol=1e-7)

