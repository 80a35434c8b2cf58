"""Slip-roll cycles of the Coulomb model: closure, multipliers, existence.

References: the independent SciPy event loop (tests/reference_sim.py) for
the closure; finite differences of the exact event-driven return map for
the multiplier; long simulations for the convergence rate; the exact
rolling solution for the rolling orbits.
"""
import dataclasses
import math

import numpy as np
import pytest

import reference_sim as rs
import wheelset as ws
from wheelset.coulomb_orbits import coulomb_orbit_family, stick_level_map

# a regime-1 parameter set with a stable slip-roll cycle (found by scanning
# the stick-level map of random parameter sets)
Q = ws.Normalized(omega=6.648449201807155, lam=3.47694032254505, eta=1.5314835439222663,
                  alpha_x=9.793708086673702, alpha_y=1.4913015955221907,
                  kappa=0.40022546257124236)
A = float(ws.amplitude_limits(Q)[2])


def level(q, x, y):
    return np.sqrt((q.lam * x) ** 2 + y ** 2)


@pytest.fixture(scope="module")
def cycle():
    return ws.periodic_orbit(Q, [0.0, 0.0, 0.0, 1.5 * A])


@pytest.mark.slow
def test_cycle_closes_under_the_reference_event_loop(cycle):
    o = cycle
    assert o.model == "coulomb" and o.iterations >= 1
    events, z_end = rs.simulate(Q.values(), o.state0, o.period * (1 + 1e-9) + 1e-12,
                                max_events=20)
    kinds = [e[1] for e in events]
    assert kinds == [2, 1, 2, 1]                    # SLIP, STICK, SLIP, STICK
    t_last, _, x, y = events[-1]
    assert abs(t_last - o.period) < 1e-8 * o.period
    assert np.hypot(x - o.state0[2], y - o.state0[3]) < 1e-8 * np.abs(o.s[:, 2:]).max()
    assert o.closure < 1e-8
    assert 1.0 < o.amplitude / A < 3.0


def test_multiplier_against_finite_differences_of_the_return_map(cycle):
    o = cycle
    l0 = level(Q, *o.state0[2:])

    def P(lv):
        B = o.state0[2:] * lv / l0
        try:
            ev = ws.simulate(Q, [0, 0, *B], 2 * o.period, rtol=1e-12, atol=1e-14,
                             max_events=10).events
        except ws.SimulationError as exc:
            ev = exc.trajectory.events
        st = ev[ev["kind"] == ws.EventKind.STICK]
        return level(Q, st["x"][1], st["y"][1])

    h = 1e-5
    fd = (P(l0 * (1 + h)) - P(l0 * (1 - h))) / (2 * h * l0)
    mu = o.multipliers
    trivial = mu[np.argmin(np.abs(mu - 1))]
    rest = np.delete(mu, np.argmin(np.abs(mu - 1)))
    mu_nt = rest[np.argmax(np.abs(rest))]
    assert abs(mu_nt.real - fd) < 1e-6 and abs(mu_nt.imag) == 0
    assert abs(trivial - 1) < 1e-6
    assert np.sum(np.abs(mu) < 1e-12) == 2          # the collapse onto Sigma
    assert mu.dtype.kind == "c"                     # complex, as for the smooth models
    assert o.stable == (abs(mu_nt) < 1)


def test_long_simulation_converges_at_the_multiplier_rate(cycle):
    o = cycle
    l0 = level(Q, *o.state0[2:])
    B = o.state0[2:] * 1.02
    try:
        ev = ws.simulate(Q, [0, 0, *B], 8 * o.period, max_events=60).events
    except ws.SimulationError as exc:
        ev = exc.trajectory.events
    st = ev[ev["kind"] == ws.EventKind.STICK]
    gaps = level(Q, st["x"][1::2], st["y"][1::2]) - l0      # every period
    ratios = gaps[1:4] / gaps[:3]
    rest = np.delete(o.multipliers, np.argmin(np.abs(o.multipliers - 1)))
    mu_nt = rest[np.argmax(np.abs(rest))].real
    np.testing.assert_allclose(ratios, mu_nt, rtol=0.05)


def test_rolling_orbits_are_neutral():
    o = ws.periodic_orbit(Q, [0.0, 0.0, 0.3 * A / Q.lam, 0.5 * A])
    assert o.iterations == 0 and not o.stable
    assert abs(o.period - 2 * math.pi / Q.omega) < 1e-14
    np.testing.assert_allclose(np.sort(np.abs(o.multipliers)), [0, 0, 1, 1], atol=1e-12)
    assert o.closure < 1e-10
    x0, y0 = o.state0[2:]
    np.testing.assert_allclose(o.amplitude, level(Q, x0, y0), rtol=1e-6)


def test_family_in_omega_and_the_default_wheelset():
    fam = coulomb_orbit_family(Q, [6.0, Q.omega, 7.5], [0.0, 0.0, 0.0, 1.5 * A])
    assert fam.found.all() and fam.stable.all()
    assert np.all(np.diff(fam.amplitude / fam.a_max) > 0)   # larger with omega
    assert np.all(np.diff(fam.mu) < 0) and np.all(np.abs(fam.trivial - 1) < 1e-6)
    assert np.all(fam.closure < 1e-8)
    # the default wheelset at 45 m/s: the stick levels creep down towards A_max
    # (P(l) < l just above it) and Newton finds no cycle
    q = dataclasses.replace(ws.Wheelset.default(), v=45.0).normalized()
    a = float(ws.amplitude_limits(q)[2])
    m = stick_level_map(q, [1.005 * a, 1.02 * a])
    assert np.all(m[:, 1] < m[:, 0]) and np.all(m[:, 1] > a)
    with pytest.raises(ws.OrbitError):
        ws.periodic_orbit(q, [0.0, 0.0, 0.0, 1.02 * a])


def test_bad_input():
    with pytest.raises(ValueError, match="z_guess"):
        ws.periodic_orbit(Q, [0, 0, 0])
    with pytest.raises(ValueError, match="z_guess"):
        ws.periodic_orbit(Q, [0, 0, np.nan, 0])
    with pytest.raises(ValueError, match="model"):
        ws.periodic_orbit(Q, [0, 0, 0, A], model="tanh")
    with pytest.raises(ValueError, match="tol"):
        ws.periodic_orbit(Q, [0, 0, 0, A], tol=0)
    with pytest.raises(ValueError, match="levels"):
        stick_level_map(Q, [-1.0])
    with pytest.raises(ValueError, match="omegas"):
        coulomb_orbit_family(Q, [np.nan], [0, 0, 0, A])
    with pytest.raises(TypeError, match="q"):
        stick_level_map("q", [1.0])


@pytest.mark.slow
def test_family_is_born_at_a_grazing_orbit():
    """Down in omega the cycles shrink onto A_max (a grazing bifurcation from
    the rolling orbit that touches (12)): at omega = 4.2 a cycle within 3% of
    A_max, at 4.1 none (the start sticks and rolls for ever)."""
    q42 = dataclasses.replace(Q, omega=4.2)
    a42 = float(ws.amplitude_limits(q42)[2])
    fam = coulomb_orbit_family(Q, [4.2, 4.5, Q.omega], [0.0, 0.0, 0.0, 1.5 * A])
    assert fam.found.all()
    assert 1.0 < fam.amplitude[0] / a42 < 1.03 and 0 < fam.mu[0] < 1
    # at 4.1 no cycle: from every start above A_max the slipping wheelset
    # sticks once, at a level below A_max, and rolls for ever
    q41 = dataclasses.replace(Q, omega=4.1)
    a41 = float(ws.amplitude_limits(q41)[2])
    for f in (1.02, 1.2, 1.5, 2.0, 3.0):
        tr = ws.simulate(q41, [0.0, 0.0, 0.0, f * a41], 60 * 2 * math.pi / q41.omega,
                         max_events=50)
        assert list(tr.events["kind"]) == [ws.EventKind.STICK]
        assert tr.mode[-1] == ws.Mode.ROLL
        assert level(q41, tr.events["x"][0], tr.events["y"][0]) < a41
    # so the return map of stick levels is undefined there (no second STICK)
    assert np.isnan(stick_level_map(q41, a41 * np.array([1.01, 1.1, 1.5]))).all()
    # and the orbit search ends on the rolling orbit through the stick point
    o = ws.periodic_orbit(q41, [0.0, 0.0, 0.0, 1.02 * a41])
    assert o.iterations == 0 and not o.stable
    assert o.amplitude < a41
    np.testing.assert_allclose(np.sort(np.abs(o.multipliers)), [0, 0, 1, 1], atol=1e-12)
