"""Critical speeds by True's definitions (wheelset.critical_speed): the Hopf point, the fold
of the hunting branch, and a simulated speed ramp against SciPy's DOP853 on the NumPy
equations with the speed falling continuously."""
import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import wheelset as ws
from wheelset.critical import _from_fold
from reference import creep

P = ws.Wheelset.default()


def test_linear_and_nonlinear_critical_speeds():
    lin = ws.critical_speed(P, "linear")
    assert lin.v == pytest.approx(ws.hopf_point(P).v, rel=1e-10)
    assert lin.method == "linear" and lin.params.v == lin.v and len(lin.t) == 0
    non = ws.critical_speed(P, "nonlinear")
    assert non.v == ws.hunting_branch(P).nonlinear_critical_speed
    assert non.v < lin.v                                  # subcritical: the fold lies below
    dry = ws.critical_speed(P, "linear", model="polach_dry")
    assert dry.v == pytest.approx(ws.hopf_point(P, model="polach_dry").v, rel=1e-10)


def test_ramp_approaches_the_fold_from_below_as_the_deceleration_falls():
    fold = ws.critical_speed(P, "nonlinear").v
    vs = [ws.critical_speed(P, "ramp", deceleration=a).v for a in (2.0, 0.5, 0.1)]
    assert vs[0] < vs[1] < vs[2] < fold
    # the hold's own error: a finer hold moves the answer by little
    fine = ws.critical_speed(P, "ramp", deceleration=0.5, hold=0.005).v
    assert abs(fine - vs[1]) < 0.02
    # and constant speeds agree: at the ramp's answer + 0.5 m/s (below the fold) the
    # hunting started there dies out, at the fold + 0.3 m/s it persists
    r = ws.critical_speed(P, "ramp", deceleration=0.5)
    v0 = 1.1 * ws.linear_critical_speed(P)       # the ramp's start and its hunting state
    start = ws.simulate_creep(dataclasses.replace(P, v=v0), [1e-3, 0, 0, 0], 30.0).s[-1]
    for v, dies in ((r.v + 0.5, True), (fold + 0.3, False)):
        sec = ws.poincare_section(dataclasses.replace(P, v=v), start, 400.0)
        assert (abs(sec[-1, 0]) < 0.5 * abs(sec[0, 0])) == dies


@pytest.mark.slow
def test_ramp_against_scipy_with_a_continuous_speed():
    a, v0, v1 = 2.0, 60.0, 35.0
    r = ws.critical_speed(P, "ramp", deceleration=a, v_start=v0, v_end=v1, settle=30.0)
    # the same settling and the ramp with v(t) = v0 - a t, by SciPy
    p0 = dataclasses.replace(P, v=v0)
    settle = solve_ivp(lambda t, s: creep(p0.values(), s, "tanh"), (0, 30.0), [1e-3, 0, 0, 0],
                       method="DOP853", rtol=1e-11, atol=1e-14)
    T = (v0 - v1) / a

    def rhs(t, s):
        return creep(dataclasses.replace(P, v=v0 - a * t).values(), s, "tanh")

    top = lambda t, s: s[2]
    top.direction = -1.0
    sol = solve_ivp(rhs, (0, T), settle.y[:, -1], method="DOP853", rtol=1e-11, atol=1e-14,
                    events=top)
    t_ref, y_ref = sol.t_events[0], sol.y_events[0][:, 0]
    n = min(len(t_ref), len(r.t), 40)
    np.testing.assert_allclose(r.t[:n], t_ref[:n], rtol=0, atol=2e-3)
    np.testing.assert_allclose(r.amplitude[:n], y_ref[:n], rtol=2e-3)
    above = np.nonzero(y_ref >= 1e-4)[0][-1]
    assert r.speed[above] == pytest.approx(v0 - a * t_ref[above], abs=0.05)


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="method"):
        ws.critical_speed(P, "fastest")
    with pytest.raises(ValueError, match="model"):
        ws.critical_speed(P, "nonlinear", model="linear")
    with pytest.raises(ValueError, match="v_end"):
        ws.critical_speed(P, "ramp", v_start=50.0, v_end=60.0)
    with pytest.raises(ValueError, match="v_end"):
        ws.critical_speed(P, "ramp", deceleration=2.0, v_end=55.0)    # still hunting there
    with pytest.raises(ValueError, match="deceleration"):
        ws.critical_speed(P, "ramp", deceleration=-1.0)
    with pytest.raises(ValueError, match="v_start"):
        ws.critical_speed(P, "ramp", v_start=30.0, v_end=20.0)        # no hunting at 30 m/s
    with pytest.raises(TypeError, match="p"):
        ws.critical_speed("fast")


def test_hunting_basin_bounds_the_starts_that_hunt():
    b = ws.hunting_basin(P, [55.9, 56.6], n_scan=16, t_end=120.0)
    assert np.all(np.isfinite(b.disturbance))
    assert np.all(b.unstable_amplitude < b.stable_amplitude)
    for v, y, a_u, a_s in zip(b.speeds, b.disturbance, b.unstable_amplitude, b.stable_amplitude):
        p = dataclasses.replace(P, v=float(v))
        level = np.sqrt(a_u * a_s)
        last = lambda y0: abs(ws.poincare_section(p, [y0, 0, 0, 0], 120.0)[-1, 0])
        assert last(1.01 * y) > level > last(0.99 * y)     # the boundary, to its tolerance
        # no start of the scan below it hunts (the scan's grid, geometric from a_u / 100)
        grid = np.geomspace(1e-2 * a_u, 4 * a_s, 16)
        assert all(last(g) < level for g in grid[grid < y][-3:])


def test_hunting_basin_takes_a_branch_and_reads_its_cycles_from_the_lowest_fold():
    # a piece that folds again (v up to 2, back to 1.5, up to 3): the first pair from the fold
    # that brackets each speed, by hand
    v, a = np.array([0.0, 1.0, 2.0, 1.5, 3.0]), np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    np.testing.assert_allclose(_from_fold(v, a, np.array([0.5, 1.8, 2.5, 3.5])),
                               [0.5, 1.8, 3.0 + 1.0 / 1.5, np.nan])
    br = ws.hunting_branch(P)
    a1 = ws.hunting_basin(P, [56.2], n_scan=8, t_end=30.0)
    a2 = ws.hunting_basin(P, [56.2], n_scan=8, t_end=30.0, branch=br)
    np.testing.assert_array_equal(a1.disturbance, a2.disturbance)
    with pytest.raises(TypeError, match="branch"):
        ws.hunting_basin(P, [56.2], branch=[br])
    with pytest.raises(ValueError, match="branch"):
        ws.hunting_basin(dataclasses.replace(P, m=1.1 * P.m), [56.2], branch=br)
    with pytest.raises(ValueError, match="branch"):
        ws.hunting_basin(P, [56.2], model="polach_dry", branch=br)
    with pytest.raises(ValueError, match="speeds"):   # beyond the branch's unstable cycles
        ws.hunting_basin(P, [float(np.max(br.v[:int(np.argmin(br.v)) + 1])) + 1e-6],
                         branch=br)


@pytest.mark.slow
def test_hunting_basin_on_profiles_against_constant_speed_runs():
    # the Cooperrider wheelset on S1002/UIC60 1:40: the branch folds three times, its
    # unstable cycles sit just above the tread's jump; at 90 m/s a start 3 % above the
    # basin's boundary hunts and one 3 % below dies out (simulate_creep, 40 s)
    q, _ = ws.examples.cooperrider()
    br = ws.hunting_branch(q, speeds=[60.0, 118.0])
    assert len(br.fold_v) == 3
    b = ws.hunting_basin(q, [90.0], branch=br, t_end=40.0, n_scan=12)
    y, a_u, a_s = b.disturbance[0], b.unstable_amplitude[0], b.stable_amplitude[0]
    assert a_u < y < a_s
    qv = dataclasses.replace(q, v=90.0)
    last = lambda y0: np.abs(ws.simulate_creep(qv, [y0, 0, 0, 0], 40.0, t_eval=np.linspace(
        35.0, 40.0, 501), rtol=1e-9, atol=1e-13).s[:, 0]).max()
    assert last(1.03 * y) > np.sqrt(a_u * a_s) > last(0.97 * y)


@pytest.mark.slow
def test_hunting_basin_boundary_against_scipy():
    v = 56.6
    b = ws.hunting_basin(P, [v], n_scan=16)
    p = dataclasses.replace(P, v=v)
    top = lambda t, s: s[2]
    top.direction = -1.0
    level = np.sqrt(b.unstable_amplitude[0] * b.stable_amplitude[0])
    for factor, hunts in ((1.02, True), (0.98, False)):
        sol = solve_ivp(lambda t, s: creep(p.values(), s, "tanh"), (0, 120.0),
                        [factor * b.disturbance[0], 0, 0, 0], method="DOP853", rtol=1e-10,
                        atol=1e-13, events=top)
        assert (abs(sol.y_events[0][-1, 0]) > level) == hunts
