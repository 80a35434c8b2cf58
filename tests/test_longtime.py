"""Long-time dynamics (issue 19, item 1 so far): the Poincare section.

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
from reference import creep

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
        ws.poincare_section(P60.normalized(), [1e-3, 0, 0, 0], 1.0)
    with pytest.raises(ws.SimulationError):
        ws.poincare_section(P60, [1e-3, 0, 0, 0], 10.0, max_steps=10)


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
        ws.lyapunov_exponents(P60.normalized(), [1e-3, 0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="model"):
        ws.lyapunov_exponents(P60, [1e-3, 0, 0, 0], 1.0, model="coulomb")
