"""Flange contact (docs/model.md section 9): parameters and the pointwise fields.

The references are the NumPy formulas of tests/reference.py with the
dead-band spring written from section 9; the one-sided Jacobians are
checked by central differences away from |y| = delta.
"""
import dataclasses
import math
import pickle

import numpy as np
import pytest

import wheelset as ws
from wheelset.simulate import CREEP_EVENT_DTYPE
from reference import (PQ, central_jacobian, creep, flange_reference, slip, slipping, table2,
                       udot, uphidot)

P0 = ws.Wheelset.default()
PF = ws.Wheelset.with_flange()


def test_example_wheelset_and_normalisation():
    assert PF.delta == 0.0091 and PF.k_f == 1.823e7 and PF.has_flange
    assert not P0.has_flange and P0.delta == math.inf and P0.k_f == 0.0
    q = PF.normalized()
    ref = table2(*PF.values())
    np.testing.assert_allclose(q.values(), ref, rtol=1e-15)
    assert q.delta == PF.delta and q.has_flange
    assert math.isclose(q.alpha_f, math.sqrt(1.823e7 / 1420.0), rel_tol=1e-15)
    # the defaults are no flange, and pickle round trips keep the fields
    assert ws.Wheelset(*P0.values()[:11]) == P0
    for obj in (PF, q, ws.Normalized(1.0, 3.0, 1.5, 1.6, 1.0, 1.0, 0.2, 3.0)):
        assert pickle.loads(pickle.dumps(obj)) == obj


@pytest.mark.parametrize("field,value", [("delta", 0.0), ("delta", -0.01), ("delta", math.nan),
                                         ("delta", -math.inf), ("k_f", -1.0),
                                         ("k_f", math.inf), ("k_f", math.nan)])
def test_bad_flange_parameters_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"Wheelset.{field} "):
        dataclasses.replace(PF, **{field: value})
    nfield = "alpha_f" if field == "k_f" else field
    with pytest.raises(ValueError, match=f"Normalized.{nfield} "):
        dataclasses.replace(PF.normalized(), **{nfield: value})
    with pytest.raises(TypeError, match=f"Wheelset.{field}"):
        dataclasses.replace(PF, **{field: "1"})


def q_flange(rng):
    """A random Table 2 set with a clearance inside the slip ellipse's range."""
    om, lam, eta = rng.uniform(0.5, 3), rng.uniform(2, 6), rng.uniform(1, 4)
    ax, ay, ka = rng.uniform(1, 5), rng.uniform(0.5, 3), rng.uniform(0.2, 2)
    a2 = ka / abs(ay**2 - om**2)
    return ws.Normalized(om, lam, eta, ax, ay, ka, rng.uniform(0.2, 0.8) * a2,
                         rng.uniform(1, 10) * max(ay, om))


def test_pointwise_fields_against_the_dead_band_formulas(rng):
    for _ in range(20):
        q = q_flange(rng)
        qt = q.values()
        n = 400
        x = rng.normal(size=n) * 3 * q.delta
        y = rng.normal(size=n) * 3 * q.delta
        assert (np.abs(y) > q.delta).mean() > 0.2
        scale = max(1.0, np.abs(slip(qt, x, y)).max())
        np.testing.assert_allclose(ws.slip_function(q, x, y), slip(qt, x, y), rtol=1e-12,
                                   atol=1e-13 * scale)
        z = np.column_stack([rng.normal(size=(n, 2)), x, y])
        np.testing.assert_allclose(ws.slipping_rhs(q, z), slipping(qt, z), rtol=1e-12,
                                   atol=1e-12)
        phi = rng.uniform(0, 2 * np.pi, n)
        np.testing.assert_allclose(ws.udot_limit(q, phi, x, y), udot(qt, phi, x, y),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ws.uphidot_limit(q, phi, x, y), uphidot(qt, phi, x, y),
                                   rtol=1e-12, atol=1e-12)


def test_flange_term_is_the_dead_band_and_zero_inside():
    q = ws.Normalized(1.0, 3.0, 1.5, 1.6, 1.0, 1.0, 0.3, 4.0)
    q0 = dataclasses.replace(q, delta=math.inf, alpha_f=0.0)
    z = np.array([[0.1, 0.2, 0.05, y] for y in (-0.5, -0.3, 0.0, 0.29, 0.3, 0.31, 0.7)])
    d = ws.slipping_rhs(q, z)[:, 1] - ws.slipping_rhs(q0, z)[:, 1]
    # -alpha_f^2 (|y| - delta)_+ sign(y), written out
    expect = -16.0 * np.array([-0.2, 0.0, 0.0, 0.0, 0.0, 0.01, 0.4])
    np.testing.assert_allclose(d, expect, rtol=1e-12, atol=1e-15)
    # inside the clearance every number is the one without the flange, bit for bit
    inside = np.abs(z[:, 3]) <= q.delta
    assert np.array_equal(ws.slipping_rhs(q, z[inside]), ws.slipping_rhs(q0, z[inside]))
    assert np.array_equal(ws.slip_function(q, 0.05, z[inside, 3]),
                          ws.slip_function(q0, 0.05, z[inside, 3]))


def test_directions_solve_eq_10_with_the_flange(rng):
    for _ in range(10):
        q = q_flange(rng)
        x = rng.normal(size=200) * 2 * q.delta
        y = rng.choice([-1, 1], 200) * q.delta * rng.uniform(1.01, 3.0, 200)
        d = ws.limit_directions(q, x, y)
        P, Q = PQ(q.values(), x, y)
        K = max(1.0, q.kappa * q.eta)
        for k in range(4):
            ok = k < d.count
            phi = np.where(ok, d.phi[:, k], 0.0)
            r = uphidot(q.values(), phi, x, y)
            assert np.all(np.abs(r[ok]) <= 1e-9 * (K + np.hypot(P, Q)[ok]))
        # the repelling direction where the point slips: udot* > 0 along it
        outside = slip(q.values(), x, y) > 0
        rep = ws.repelling_direction(q, x[outside], y[outside])
        assert np.all(udot(q.values(), rep, x[outside], y[outside]) > 0)


def test_creep_rhs_and_one_sided_jacobian(rng):
    for v in (10.0, 30.0, 60.0):
        p = dataclasses.replace(PF, v=v)
        for model in ("linear", "tanh"):
            s = rng.normal(size=(200, 4)) * [0.01, 2e-3, 0.05, 0.02]
            np.testing.assert_allclose(ws.creep_rhs(p, s, model), creep(p.values(), s, model),
                                       rtol=1e-12, atol=1e-9)
            for si in s[:20]:
                if abs(abs(si[0]) - p.delta) < 1e-4:
                    continue   # central differences across the kink
                jac = ws.creep_jacobian(p, si, model)
                fd = central_jacobian(lambda x: creep(p.values(), x, model), si)
                assert np.allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    # the stiffness seen beyond the clearance is s_y + k_f
    s_out = np.array([0.02, 0.0, 0.0, 0.0])
    jac_out = ws.creep_jacobian(PF, s_out, "linear")
    jac_in = ws.creep_jacobian(PF, s_out * 0.1, "linear")
    assert math.isclose(jac_in[2, 0] - jac_out[2, 0], PF.k_f / PF.m, rel_tol=1e-12)


def test_slip_gradient_with_the_flange(rng):
    q = q_flange(rng)
    x = rng.normal(size=50) * q.delta
    y = rng.choice([-1, 1], 50) * q.delta * rng.uniform(1.05, 3.0, 50)
    gx, gy = ws.slip_gradient(q, x, y)
    h = 1e-4 * q.delta   # the slip function is quadratic on each side: no truncation error
    # central differences, exact up to the rounding of the slip function (absolute)
    fd_y = (slip(q.values(), x, y + h) - slip(q.values(), x, y - h)) / (2 * h)
    fd_x = (slip(q.values(), x + h, y) - slip(q.values(), x - h, y)) / (2 * h)
    np.testing.assert_allclose(gy, fd_y, rtol=1e-6, atol=1e-7 * np.abs(fd_y).max())
    np.testing.assert_allclose(gx, fd_x, rtol=1e-6, atol=1e-7 * np.abs(fd_x).max())


# ---- the smooth models in time: events on |y| = delta ---------------------

@pytest.mark.slow
@pytest.mark.parametrize("model", ["tanh", "linear"])
@pytest.mark.parametrize("s0", [[0.02, 0.0, 0.0, 0.0], [0.0, 0.01, 0.0, 0.5]])
def test_simulate_creep_stops_on_the_flange_like_scipy_radau(model, s0):
    """Events and samples against SciPy Radau with terminal events at y = +-delta
    (one side's field at a time), both at tight tolerances."""
    T = 0.5
    te = np.linspace(0.0, T, 26)
    tr = ws.simulate_creep(PF, s0, T, model=model, t_eval=te, rtol=1e-11, atol=1e-15)
    ev, s_end, samples = flange_reference(PF.values(), s0, T, model, rtol=1e-11, atol=1e-16,
                                          t_eval=te)
    assert len(ev) >= 2
    assert len(tr.events) == len(ev)
    np.testing.assert_array_equal(tr.events["kind"], [e[1] for e in ev])
    t_ref = np.array([e[0] for e in ev])
    assert np.max(np.abs(tr.events["t"] - t_ref)) < 1e-7 * T
    # on the surface, and the state there
    np.testing.assert_array_equal(np.abs(tr.events["s"][:, 0]), PF.delta)
    s_ref = np.array([e[2] for e in ev])
    scale = np.max(np.abs(samples), axis=0)
    assert np.max(np.abs(tr.events["s"] - s_ref) / scale) < 1e-7
    assert np.max(np.abs(tr.s - samples) / scale) < 1e-7
    # FLANGE_ON leaves the dead band, FLANGE_OFF enters it, alternately
    assert tr.count(ws.EventKind.FLANGE_ON) + tr.count(ws.EventKind.FLANGE_OFF) == len(ev)
    assert np.all(np.diff(tr.events["kind"]) != 0)


def test_creep_events_every_step_and_without_flange():
    tr = ws.simulate_creep(PF, [0.02, 0.0, 0.0, 0.0], 0.2)
    # without t_eval every step is a sample, the event steps among them
    for e in tr.events:
        i = np.searchsorted(tr.t, e["t"])
        assert tr.t[i] == e["t"]
        np.testing.assert_array_equal(tr.s[i], e["s"])
    free = ws.simulate_creep(P0, [0.02, 0.0, 0.0, 0.0], 0.2)
    assert free.events.shape == (0,) and free.events.dtype == CREEP_EVENT_DTYPE
    # a finite clearance without stiffness: the events, and the field of no flange
    soft = dataclasses.replace(PF, k_f=0.0)
    te = np.linspace(0.0, 0.2, 21)
    a = ws.simulate_creep(soft, [0.02, 0.0, 0.0, 0.0], 0.2, t_eval=te, rtol=1e-11)
    b = ws.simulate_creep(P0, [0.02, 0.0, 0.0, 0.0], 0.2, t_eval=te, rtol=1e-11)
    assert len(a.events) >= 1
    np.testing.assert_allclose(a.s, b.s, rtol=0, atol=1e-9 * np.abs(b.s).max())


def test_hunting_above_the_critical_speed_is_held_by_the_flange():
    """Above the linear critical speed the free wheelset hunts at ~0.14 m;
    with the flange the lateral amplitude stays a little above delta."""
    v = 1.05 * ws.linear_critical_speed(PF)
    pf = dataclasses.replace(PF, v=v)
    tr = ws.simulate_creep(pf, [0.001, 0.0, 0.0, 0.0], 20.0, rtol=1e-9,
                           t_eval=np.linspace(15.0, 20.0, 2001))
    amp = np.abs(tr.s[:, 0]).max()
    assert PF.delta < amp < PF.delta + 0.002
    assert tr.count(ws.EventKind.FLANGE_ON) > 20


# ---- periodic orbits of the smooth models with the flange -----------------

def _flange_cycle(v):
    pf = dataclasses.replace(PF, v=v)
    tr = ws.simulate_creep(pf, [0.001, 0.0, 0.0, 0.0], 30.0, rtol=1e-9)
    return pf, ws.periodic_orbit(pf, tr.s[-1], model="tanh")


def test_monodromy_across_flange_contact_against_finite_differences():
    """The flange-limited cycle crosses |y| = delta four times a period; the
    monodromy (variational equations, one-sided Jacobians, no saltation)
    against central differences of the flow map."""
    pf, orb = _flange_cycle(60.0)
    assert PF.delta < orb.amplitude < PF.delta + 0.002 and orb.stable
    tr = ws.simulate_creep(pf, orb.state0, orb.period, rtol=1e-12, atol=1e-16)
    assert tr.count(ws.EventKind.FLANGE_ON) == 2 and tr.count(ws.EventKind.FLANGE_OFF) == 2
    scale = np.max(np.abs(orb.s), axis=0)

    def flow(s0):
        return ws.simulate_creep(pf, s0, orb.period, rtol=1e-12, atol=1e-16).s[-1]

    fd = np.empty((4, 4))
    for k in range(4):
        e = np.zeros(4)
        e[k] = 1e-5 * scale[k]
        fd[:, k] = (flow(orb.state0 + e) - flow(orb.state0 - e)) / (2 * e[k])
    # compared in the orbit's scales: M_ik s_k / s_i
    rel = (orb.monodromy - fd) * scale[None, :] / scale[:, None]
    assert np.max(np.abs(rel)) < 1e-6
    # the trivial multiplier
    assert np.min(np.abs(orb.multipliers - 1.0)) < 1e-7


def test_hunting_branch_with_the_flange_folds_at_grazing():
    """The subcritical branch grows to A = delta, turns there (the fold) and
    continues as stable flange-limited cycles just above delta; the fold's
    speed checked by simulations on either side of it."""
    br = ws.hunting_branch(PF)
    assert len(br.fold_v) == 1
    v_fold, a_fold = br.fold_v[0], br.fold_amplitude[0]
    assert abs(a_fold - PF.delta) < 1e-4
    assert br.linear_critical_speed - 0.05 < v_fold < br.linear_critical_speed
    # unstable below delta, stable above, amplitudes within a few mm of delta up high
    small = br.amplitude < PF.delta
    assert not br.stable[small].any() and br.stable[~small].all()
    assert br.amplitude.max() < PF.delta + 0.003
    # second method: from a flange-limited cycle, a run 0.02 m/s above the fold
    # stays on a cycle; 0.02 m/s below it, the motion dies out
    _, orb = _flange_cycle(br.linear_critical_speed + 0.5)
    for dv, hunts in ((0.02, True), (-0.02, False)):
        pv = dataclasses.replace(PF, v=v_fold + dv)
        tr = ws.simulate_creep(pv, orb.state0, 60.0, rtol=1e-9,
                               t_eval=np.linspace(55.0, 60.0, 501))
        assert (np.abs(tr.s[:, 0]).max() > PF.delta) == hunts


# ---- closed forms with the flange ------------------------------------------

@pytest.mark.parametrize("v", [10.0, 30.0, 60.0, 100.0])
def test_amplitude_limit_with_the_flange_against_a_brute_force_scan(v):
    from reference import amplitude_with_flange
    q = dataclasses.replace(PF, v=v).normalized()
    A_1, A_2, A_max = ws.amplitude_limits(q)
    free = ws.amplitude_limits(dataclasses.replace(q, delta=math.inf, alpha_f=0.0))
    assert (A_1, A_2) == free[:2]
    ref = amplitude_with_flange(q.values(), A_hi=float(A_1) * 1.01)
    assert abs(A_max - ref) < 1e-10 * ref
    assert A_max > q.delta


def test_amplitude_limit_is_the_posters_within_the_clearance():
    q0 = P0.normalized()
    omega = np.linspace(0.2, 3.0, 41) * q0.omega
    free = np.array(ws.amplitude_limits(q0, omega))
    # a clearance above every A_max of the curve: bit for bit the poster's
    big = dataclasses.replace(PF, delta=float(free[2].max()) * 1.01).normalized()
    np.testing.assert_array_equal(np.array(ws.amplitude_limits(big, omega)), free)
    # a clearance inside: equal where A_max <= delta, changed where above
    qf = dataclasses.replace(PF, delta=float(np.median(free[2]))).normalized()
    A = np.array(ws.amplitude_limits(qf, omega))
    inside = free[2] <= qf.delta
    np.testing.assert_array_equal(A[2][inside], free[2][inside])
    assert np.all(A[2][~inside] != free[2][~inside]) and np.all(A[2][~inside] > qf.delta)


@pytest.mark.parametrize("v", [30.0, 100.0])
def test_rolling_exit_with_the_flange_against_a_scan(rng, v):
    from reference import rolling_exit_scan
    q = dataclasses.replace(PF, v=v).normalized()
    A_max = float(ws.amplitude_limits(q)[2])
    for _ in range(12):
        A = A_max * rng.uniform(1.001, 1.6)
        th = rng.uniform(0, 2 * np.pi)
        x0, y0 = A * np.cos(th) / q.lam, A * np.sin(th)
        if ws.slip_function(q, x0, y0) > 0:
            continue
        t, xe, ye = ws.rolling_exit(q, x0, y0)
        ref = rolling_exit_scan(q.values(), x0, y0)
        assert abs(t - ref) < 1e-10 * (2 * np.pi / q.omega)
        assert abs(ws.slip_function(q, xe, ye)) < 1e-9 * (q.kappa * q.eta) ** 2
    # an orbit below A_max never leaves
    t, xe, ye = ws.rolling_exit(q, 0.0, 0.999 * A_max)
    assert t == np.inf and np.isnan(xe)


# ---- the Coulomb simulator with the flange ---------------------------------

def _random_flange_case(rng):
    from reference import random_normalized
    q6 = random_normalized(rng)
    A0 = float(ws.amplitude_limits(ws.Normalized(*q6))[2])
    q = ws.Normalized(*q6, delta=A0 * rng.uniform(0.3, 0.9),
                      alpha_f=rng.uniform(1, 4) * max(q6[0], q6[4]))
    A = float(ws.amplitude_limits(q)[2])
    vs = 0.5 * q.kappa / q.omega
    z0 = [rng.normal() * vs, rng.normal() * vs, rng.normal() * A / q.lam, rng.normal() * A]
    return q, z0, 8.0 / q.omega * 2 * np.pi / 6


def _check_against_reference(q, z0, T, tol=1e-7):
    import reference_sim
    tr = ws.simulate(q, z0, T)
    ev, z_end = reference_sim.simulate(q.values(), z0, T)
    np.testing.assert_array_equal(tr.events["kind"], [e[1] for e in ev])
    t_ref = np.array([e[0] for e in ev])
    assert np.max(np.abs(tr.events["t"] - t_ref), initial=0.0) < tol * T
    fl = tr.events["kind"] >= ws.EventKind.FLANGE_ON
    np.testing.assert_array_equal(np.abs(tr.events["y"][fl]), q.delta)
    scale = np.array([q.kappa / q.omega] * 2 + [float(ws.amplitude_limits(q)[2])] * 2)
    assert np.max(np.abs(tr.z[-1] - z_end) / scale) < tol
    return tr


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_coulomb_simulation_with_the_flange_against_the_reference_loop(seed):
    """Random parameter sets with a clearance inside the poster's A_max and a
    random start: the event loop of tests/reference_sim.py (SciPy DOP853,
    terminal events at y = +-delta, one side's field at a time)."""
    rng = np.random.default_rng(100 + seed)
    for _ in range(3):
        q, z0, T = _random_flange_case(rng)
        _check_against_reference(q, z0, T)


def test_flange_events_of_the_default_wheelset_in_every_phase():
    """Slipping across the flange, sticking outside the clearance, rolling on
    an orbit that passes it (closed-form crossings): against the reference."""
    q = PF.normalized()
    tr = _check_against_reference(q, [0.3, 0.1, 0.0, 0.02], 1.5)
    kinds = list(tr.events["kind"])
    assert ws.EventKind.STICK in kinds and kinds.count(ws.EventKind.FLANGE_ON) >= 4
    roll = tr.events["t"] > tr.events["t"][kinds.index(ws.EventKind.STICK)]
    assert np.all(np.isnan(tr.events["phi"][roll]))   # crossings while rolling: u = 0
    # FLANGE_ON and FLANGE_OFF alternate
    fl = tr.events["kind"][tr.events["kind"] >= ws.EventKind.FLANGE_ON]
    assert np.all(np.diff(fl) != 0)
    # the 0.1 integrator (band=False) and samples at t_eval: the same events
    b = ws.simulate(q, [0.3, 0.1, 0.0, 0.02], 1.5, band=False)
    np.testing.assert_array_equal(b.events["kind"], tr.events["kind"])
    assert np.max(np.abs(b.events["t"] - tr.events["t"])) < 1e-8


def test_simulate_many_with_the_flange_is_simulate_bit_for_bit():
    rng = np.random.default_rng(5)
    q, z0, T = _random_flange_case(rng)
    z0s = np.array([z0, [0.0, 0.0, 0.0, 1.2 * float(ws.amplitude_limits(q)[2])], z0])
    te = np.linspace(0.0, T, 41)
    batch = ws.simulate_many(q, z0s, T, t_eval=te, threads=2)
    for i, z in enumerate(z0s):
        tr = ws.simulate(q, z, T, t_eval=te)
        np.testing.assert_array_equal(batch.z[i], tr.z)
        assert batch.n_events[i] == len(tr.events)


# ---- slip-roll cycles of the Coulomb model with the flange -----------------

def _level(q, x, y):
    return np.hypot(q.lam * x, y)


@pytest.mark.parametrize("fd_delta,fa", [(0.7, 1.0), (0.5, 3.0)])
def test_slip_roll_cycle_with_the_flange(fd_delta, fa):
    """The example's slip-roll cycle with a clearance inside its A_max: the
    cycle touches the flange, closes under the reference event loop, and its
    multiplier agrees with finite differences of the exact return map."""
    import reference_sim
    from wheelset.coulomb_orbits import EXAMPLE
    a0 = float(ws.amplitude_limits(EXAMPLE)[2])
    q = dataclasses.replace(EXAMPLE, delta=fd_delta * a0, alpha_f=fa * EXAMPLE.alpha_y)
    a = float(ws.amplitude_limits(q)[2])
    o = ws.periodic_orbit(q, [0.0, 0.0, 0.0, 1.5 * a])
    tr = ws.simulate(q, o.state0, o.period)
    assert tr.count(ws.EventKind.FLANGE_ON) >= 1 and o.stable
    events, _ = reference_sim.simulate(q.values(), o.state0, o.period * (1 + 1e-9) + 1e-12)
    model = [e for e in events if e[1] <= 3]
    assert [e[1] for e in model] == [2, 1, 2, 1]   # SLIP, STICK, SLIP, STICK
    t_last, _, x, y = model[-1]
    assert abs(t_last - o.period) < 1e-8 * o.period
    assert np.hypot(x - o.state0[2], y - o.state0[3]) < 1e-8 * np.abs(o.s[:, 2:]).max()
    l0 = _level(q, *o.state0[2:])

    def P(lv):
        B = o.state0[2:] * lv / l0
        ev = ws.simulate(q, [0, 0, *B], 2 * o.period, rtol=1e-12, atol=1e-14).events
        st = ev[ev["kind"] == ws.EventKind.STICK]
        return _level(q, st["x"][1], st["y"][1])

    h = 1e-5
    fd = (P(l0 * (1 + h)) - P(l0 * (1 - h))) / (2 * h * l0)
    mu = o.multipliers
    rest = np.delete(mu, np.argmin(np.abs(mu - 1)))
    assert abs(rest[np.argmax(np.abs(rest))].real - fd) < 1e-6


def test_default_wheelset_with_the_flange_has_no_slip_roll_cycle():
    """Without a flange the default wheelset has no slip-roll cycle; with one
    neither: the stick-level map lies below the diagonal wherever a second
    STICK comes, and from rolling starts above A_max the stick levels fall
    towards A_max (rolling on inside it, or creeping to the grazing orbit)."""
    for v in (30.0, 60.0):
        q = dataclasses.replace(PF, v=v).normalized()
        a = float(ws.amplitude_limits(q)[2])
        m = ws.stick_level_map(q, a * np.linspace(1.01, 1.6, 12))
        ok = np.isfinite(m[:, 1])
        assert np.all(m[ok, 1] < m[ok, 0])
        for f in (1.05, 1.2, 1.4):
            tr = ws.simulate(q, [0, 0, 0, f * a], 20 * 2 * np.pi / q.omega)
            st = tr.events[tr.events["kind"] == ws.EventKind.STICK]
            lv = _level(q, st["x"], st["y"])
            assert len(lv) >= 1 and np.all(np.diff(lv) < 0) and lv[-1] < f * a
            assert lv[-1] < 1.001 * a   # inside A_max, or within 0.1 % above it


def test_flange_friction_limit_is_where_A_max_meets_delta():
    """At mu* the poster's A_max (eq 13, NumPy formula) with C = mu* N equals
    delta; below it the wheelset slips inside the clearance."""
    from reference import amplitudes
    v = np.array([10.0, 30.0, 56.0, 80.0])
    mu = ws.flange_friction_limit(PF, v, wheel_load=70e3)
    assert mu.shape == v.shape and np.all(mu > 0)
    for vi, mi in zip(v, mu):
        for f, sign in ((1.0, 0), (0.9, -1), (1.1, 1)):
            pv = dataclasses.replace(PF, v=float(vi), C=f * mi * 70e3)
            q = table2(*pv.values())
            a_max = amplitudes(q, q[0])[2]
            if sign == 0:
                assert abs(a_max - PF.delta) < 1e-12 * PF.delta
            else:
                assert np.sign(a_max - PF.delta) == sign
    assert np.ndim(ws.flange_friction_limit(PF, 30.0)) == 0
    with pytest.raises(ValueError, match="delta"):
        ws.flange_friction_limit(P0, v)
    with pytest.raises(ValueError, match="wheel_load"):
        ws.flange_friction_limit(PF, v, wheel_load=-1.0)
    with pytest.raises(TypeError, match="p must be"):
        ws.flange_friction_limit(PF.normalized(), v)
