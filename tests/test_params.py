import dataclasses
import math
import pickle

import numpy as np
import pytest

import wheelset as ws
from reference import table2

# the poster's fields, all 'finite and positive' (the flange's have their own rules: test_flange.py)
FIELDS = [f.name for f in dataclasses.fields(ws.Wheelset)][:11]


def test_default_is_model_section_8():
    p = ws.Wheelset.default()
    assert p.values() == (1420.0, 751.0, 0.7465, 0.43, 0.1, 1.0e6, 1.0e6, 21e3, 10.0e6, 9.4e6, 30.0,
                          math.inf, 0.0)
    assert "1584624" in ws.Wheelset.default.__doc__  # the sources are given


def test_normalized_is_table_2(rng):
    for _ in range(200):
        vals = tuple(np.array(ws.Wheelset.default().values()[:11]) * rng.uniform(0.2, 5, 11))
        q = ws.Wheelset(*vals).normalized()
        np.testing.assert_allclose(q.values(), table2(*vals), rtol=1e-14)


def test_default_middle_regime():
    q = ws.Wheelset.default().normalized()
    assert ws.regime(q) == 2
    assert q.eta * q.lam * q.alpha_y**2 > q.alpha_x**2 > q.alpha_y**2


@pytest.mark.parametrize("name", FIELDS)
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, -math.inf])
def test_wheelset_bad_value_names_field(name, bad):
    with pytest.raises(ValueError, match=rf"Wheelset\.{name} "):
        dataclasses.replace(ws.Wheelset.default(), **{name: bad})


@pytest.mark.parametrize("name", FIELDS)
@pytest.mark.parametrize("bad", ["1.0", None, True, 1 + 2j, [1.0]])
def test_wheelset_bad_type_names_field(name, bad):
    with pytest.raises(TypeError, match=rf"Wheelset\.{name} "):
        dataclasses.replace(ws.Wheelset.default(), **{name: bad})


def test_normalized_validation():
    good = dict(omega=1.0, lam=3.0, eta=1.5, alpha_x=2.0, alpha_y=1.0, kappa=0.5)
    assert ws.Normalized(**{**good, "omega": 0.0}).omega == 0.0
    for name in good:
        with pytest.raises(ValueError, match=rf"Normalized\.{name} "):
            ws.Normalized(**{**good, name: -1.0})
        with pytest.raises(ValueError, match=rf"Normalized\.{name} "):
            ws.Normalized(**{**good, name: math.nan})
        with pytest.raises(TypeError, match=rf"Normalized\.{name} "):
            ws.Normalized(**{**good, name: "x"})


def test_numpy_scalars_and_ints_accepted():
    p = dataclasses.replace(ws.Wheelset.default(), m=np.float32(1400), v=40)
    assert isinstance(p.m, float) and p.m == 1400.0 and p.v == 40.0


def test_frozen_replace_pickle():
    p = ws.Wheelset.default()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.v = 3.0  # type: ignore[misc]
    p40 = dataclasses.replace(p, v=40.0)
    assert p40.v == 40.0 and p.v == 30.0
    q = p40.normalized()
    assert pickle.loads(pickle.dumps(p40)) == p40
    assert pickle.loads(pickle.dumps(q)) == q
    assert math.isclose(p40.omega_per_speed() * 40.0, q.omega, rel_tol=1e-15)


def test_without_flange_is_the_flange_free_copy():
    pf = ws.Wheelset.with_flange()
    free = pf.without_flange()
    assert free == ws.Wheelset.default() and not free.has_flange and pf.has_flange
    qf = pf.normalized()
    assert qf.without_flange() == ws.Wheelset.default().normalized()
    assert type(qf.without_flange()) is ws.Normalized
