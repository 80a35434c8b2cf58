"""Vector fields (6), (7), (1)-(4) and the state map against NumPy formulas."""
import numpy as np
import pytest

import wheelset as ws
from reference import creep, creep_scale, random_normalized, random_wheelset, rolling, slipping, to_z
from test_closed_forms import close, layouts


def states(rng, shape, scale):
    return rng.normal(size=shape + (4,)) * np.asarray(scale)


def test_slipping_rhs(rng):
    for _ in range(50):
        qt = random_normalized(rng)
        q = ws.Normalized(*qt)
        z = states(rng, (3, 5), 1.0)
        expected = slipping(qt, z)
        scale = np.abs(z).max() * (qt[3] ** 2 + qt[4] ** 2 + qt[0] ** 2) * qt[1] + qt[5] * qt[2]
        for name, zs, zv in layouts(z):
            if name == "int":
                continue  # integer states may sit exactly on Sigma
            close(ws.slipping_rhs(q, zs), slipping(qt, zv), scale=scale)
        assert ws.slipping_rhs(q, z).shape == expected.shape


def test_slipping_rhs_undefined_on_sigma():
    q = ws.Wheelset.default().normalized()
    dz = ws.slipping_rhs(q, [0.0, 0.0, 0.01, 0.02])
    assert np.isnan(dz[:2]).all() and np.isfinite(dz[2:]).all()


def test_rolling_rhs(rng):
    for _ in range(20):
        qt = random_normalized(rng)
        z = states(rng, (6,), 1.0)
        for name, zs, zv in layouts(z):
            close(ws.rolling_rhs(ws.Normalized(*qt), zs), rolling(qt, zv), rtol=1e-15)


@pytest.mark.parametrize("model", ["linear", "tanh"])
def test_creep_rhs(rng, model):
    for _ in range(50):
        pt = random_wheelset(rng)
        p = ws.Wheelset(*pt)
        # creep velocities from 1e-6 m/s (linear regime of tanh) to 1 m/s (saturated)
        s = states(rng, (4, 3), [5e-3, 5e-3, 1e-2, 1e-2]) * 10.0 ** rng.uniform(-4, 2, (4, 3, 1))
        expected = creep(pt, s, model)
        for name, ss, sv in layouts(s):
            if name == "int":
                continue
            e = creep(pt, sv, model)
            scale = creep_scale(pt, sv, model)
            close(ws.creep_rhs(p, ss, model), e, scale=scale)
        assert ws.creep_rhs(p, s, model).shape == expected.shape


def test_tanh_creep_is_regular_at_zero_creep():
    p = ws.Wheelset.default()
    # a state on the pure-rolling set: u_x = u_y = 0 exactly
    y, psi = 1e-3, 2e-4
    s = np.array([y, psi, p.v * psi, -p.v * p.h / p.r * y / p.b])
    close(ws.creep_rhs(p, s, "tanh"), ws.creep_rhs(p, s, "linear"), rtol=1e-15)
    assert np.isfinite(ws.creep_rhs(p, s, "tanh")).all()


def test_saturated_tanh_is_the_coulomb_model(rng):
    """Eqs (1)-(3) with saturated creep, mapped by (2), are exactly eq (6)."""
    p = ws.Wheelset.default()
    q = p.normalized()
    T = np.array([[p.v * p.h / p.r, 0, 0, p.b], [0, -p.v, 1, 0], [0, p.b, 0, 0], [1, 0, 0, 0]])
    for _ in range(100):
        s = rng.normal(size=4) * [1e-3, 1e-3, 3.0, 3.0]
        z = to_z(p.values(), s)
        if np.hypot(z[0], z[1]) < 1.5:   # k u/(C v) > 23: tanh == 1 in double
            continue
        dz_phys = T @ ws.creep_rhs(p, s, "tanh")
        dz = ws.slipping_rhs(q, z)
        close(dz_phys, dz, rtol=1e-12, scale=np.abs(dz).max() + q.kappa * q.eta)


def test_to_normalized_state(rng):
    for _ in range(20):
        pt = random_wheelset(rng)
        s = states(rng, (2, 3), [1e-2, 1e-3, 1e-1, 1e-2])
        for name, ss, sv in layouts(s):
            if name == "int":
                continue
            close(ws.to_normalized_state(ws.Wheelset(*pt), ss), to_z(pt, sv), rtol=1e-14,
                  scale=np.abs(to_z(pt, np.abs(sv))))


def test_creep_ufuncs_take_the_law_per_point(rng):
    """The core's creep ufuncs take the law's code as an operand (one ufunc per
    quantity): per point, each law's numbers as the wheelset function gives
    them; a code that is not a law (or the Coulomb law, which has no field
    here) gives NaN."""
    from wheelset import _core
    p = ws.Wheelset.default()
    s = states(rng, (6,), [1e-3, 1e-3, 1e-2, 1e-2])
    codes = np.array([_core.CREEP_LINEAR, _core.CREEP_TANH] * 3, dtype=np.int64)
    got = _core.creep_rhs(np.array(p.values()), s, codes)
    for i, c in enumerate(codes):
        name = _core.CREEP_NAMES[c]
        assert np.array_equal(got[i], ws.creep_rhs(p, s[i], name))
        assert np.array_equal(_core.creep_jacobian(np.array(p.values()), s[i], c),
                              ws.creep_jacobian(p, s[i], name))
    for bad in (_core.CREEP_COULOMB, 7, -1):
        assert np.isnan(_core.creep_rhs(np.array(p.values()), s[0], bad)).all()
        assert np.isnan(_core.creep_jacobian(np.array(p.values()), s[0], bad)).all()
    assert np.isnan(_core.creep_forces(np.array(p.values()), 0.1, 0.1, 7)).all()
    assert set(_core.CREEP_SMOOTH) < set(_core.CREEP_NAMES)
