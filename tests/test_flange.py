"""Flange contact (MODEL.md section 9): parameters and the pointwise fields.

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
from reference import PQ, central_jacobian, creep, slip, slipping, table2, udot, uphidot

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


@pytest.mark.parametrize("call", [
    lambda: ws.simulate(PF.normalized(), [0, 0, 0, 0.005], 1.0),
    lambda: ws.simulate_many(PF.normalized(), np.zeros((2, 4)), 1.0, t_eval=[0.0, 1.0]),
    lambda: ws.simulate_creep(PF, [0.001, 0, 0, 0], 1.0),
    lambda: ws.amplitude_limits(PF.normalized()),
    lambda: ws.rolling_exit(PF.normalized(), 0.0, 0.005),
    lambda: ws.study.outcome_map(PF, [30.0], [0.005], 0.1, progress=False),
])
def test_what_does_not_handle_the_flange_yet_says_so(call):
    with pytest.raises(ValueError, match="flange"):
        call()
