"""Bad input, inputs untouched, memory flat, out= and odd shapes."""
import gc
import tracemalloc

import numpy as np
import pytest

import wheelset as ws

# not in the sanitizer pass: reads the source
pytestmark = pytest.mark.no_sanitizer

P = ws.Wheelset.default()
Q = P.normalized()

POINTWISE = {
    "slip_function": (lambda *a, **k: ws.slip_function(Q, *a, **k), ("x", "y")),
    "udot_limit": (lambda *a, **k: ws.udot_limit(Q, *a, **k), ("phi", "x", "y")),
    "uphidot_limit": (lambda *a, **k: ws.uphidot_limit(Q, *a, **k), ("phi", "x", "y")),
    "rolling_exit": (lambda *a, **k: ws.rolling_exit(Q, *a, **k), ("x", "y")),
    "amplitude_limits": (lambda *a, **k: ws.amplitude_limits(Q, *a, **k), ("omega",)),
}
STATEWISE = {
    "slipping_rhs": lambda s: ws.slipping_rhs(Q, s),
    "rolling_rhs": lambda s: ws.rolling_rhs(Q, s),
    "creep_rhs_tanh": lambda s: ws.creep_rhs(P, s, "tanh"),
    "creep_rhs_linear": lambda s: ws.creep_rhs(P, s, "linear"),
    "to_normalized_state": lambda s: ws.to_normalized_state(P, s),
}
BAD_VALUES = [
    ("strings", np.array(["a", "b"]), TypeError),
    ("complex", np.array([1 + 1j]), TypeError),
    ("object", np.array([object()], dtype=object), TypeError),
    ("datetime", np.array(["2020-01-01"], dtype="datetime64[D]"), TypeError),
    ("ragged", [[1.0, 2.0], [3.0]], ValueError),
    ("dict", {"a": 1}, TypeError),
]


@pytest.mark.parametrize("fname", POINTWISE)
@pytest.mark.parametrize("label,bad,exc", BAD_VALUES)
def test_pointwise_bad_values_name_the_argument(fname, label, bad, exc):
    func, names = POINTWISE[fname]
    for i, name in enumerate(names):
        args = [0.1] * len(names)
        args[i] = bad
        with pytest.raises(exc, match=rf"\b{name}\b"):
            func(*args)


@pytest.mark.parametrize("fname", [f for f, (_, n) in POINTWISE.items() if len(n) > 1])
def test_pointwise_shapes_that_do_not_broadcast(fname):
    func, names = POINTWISE[fname]
    args = [np.zeros(3)] * len(names)
    args[-1] = np.zeros(4)
    with pytest.raises(ValueError, match="broadcast") as info:
        func(*args)
    assert names[-1] in str(info.value)


@pytest.mark.parametrize("fname", STATEWISE)
@pytest.mark.parametrize("shape", [(), (3,), (2, 5), (4, 3)])
def test_state_wrong_trailing_dimension(fname, shape):
    with pytest.raises(ValueError, match=r"\(\.\.\., 4\)"):
        STATEWISE[fname](np.zeros(shape))


@pytest.mark.parametrize("fname", STATEWISE)
@pytest.mark.parametrize("label,bad,exc", BAD_VALUES[:4])
def test_state_bad_dtype(fname, label, bad, exc):
    with pytest.raises(exc, match=r"\bs\b|\bz\b"):
        STATEWISE[fname](np.resize(bad, (2, 4)))


def test_unknown_model_and_wrong_parameter_types():
    with pytest.raises(ValueError, match="model"):
        ws.creep_rhs(P, np.zeros(4), "coulomb-ish")
    with pytest.raises(TypeError, match="model"):
        ws.creep_rhs(P, np.zeros(4), 3)
    with pytest.raises(TypeError, match=r"\bp\b"):
        ws.creep_rhs(Q, np.zeros(4), "tanh")
    with pytest.raises(TypeError, match=r"\bq\b"):
        ws.slip_function((1, 2, 3, 4, 5, 6), 0.0, 0.0)
    # a Wheelset is accepted where a Normalized is expected
    assert ws.slip_function(P, 0.0, 0.0) == ws.slip_function(Q, 0.0, 0.0)


def test_zero_d_empty_and_out():
    assert isinstance(ws.slip_function(Q, 0.01, 0.02), float)
    assert ws.slip_function(Q, np.zeros((0, 3)), 1.0).shape == (0, 3)
    assert ws.slipping_rhs(Q, np.zeros((0, 4))).shape == (0, 4)
    out = np.empty(5)
    r = ws.slip_function(Q, np.linspace(0, 1, 5), 0.0, out=out)
    assert r is out and np.all(out == ws.slip_function(Q, np.linspace(0, 1, 5), 0.0))
    out4 = np.empty((2, 4))
    assert ws.rolling_rhs(Q, np.ones((2, 4)), out=out4) is out4


def _all_calls(rng):
    x = rng.normal(size=50)
    s = rng.normal(size=(50, 4)) * 0.01
    yield lambda: ws.slip_function(Q, x, x)
    yield lambda: ws.udot_limit(Q, x, x, x)
    yield lambda: ws.uphidot_limit(Q, x, x, x)
    yield lambda: ws.amplitude_limits(Q, x)
    yield lambda: ws.rolling_exit(Q, x, x)
    yield lambda: ws.crossover_frequencies(Q)
    yield lambda: ws.slipping_rhs(Q, s)
    yield lambda: ws.creep_rhs(P, s, "tanh")
    yield lambda: ws.to_normalized_state(P, s)
    yield lambda: P.normalized()


def _raising_calls():
    yield lambda: ws.slip_function(Q, np.zeros(3), np.zeros(4))
    yield lambda: ws.slipping_rhs(Q, np.zeros((3, 5)))
    yield lambda: ws.creep_rhs(P, np.zeros(4), "nope")
    yield lambda: ws.udot_limit(Q, np.array(["a"]), 0.0, 0.0)
    yield lambda: ws.Wheelset(**{**P.__dict__, "v": -1.0})


def test_inputs_not_modified(rng):
    x = rng.normal(size=(3, 4))
    s = rng.normal(size=(3, 4))
    x0, s0 = x.copy(), s.copy()
    ws.slip_function(Q, x, x)
    ws.udot_limit(Q, x, x, x)
    ws.slipping_rhs(Q, s)
    ws.creep_rhs(P, s, "tanh")
    ws.to_normalized_state(P, s)
    ws.rolling_exit(Q, x, x)
    assert np.array_equal(x, x0) and np.array_equal(s, s0)
    ro = np.ones(4)
    ro.flags.writeable = False
    ws.slipping_rhs(Q, ro)  # read-only input is fine


@pytest.mark.slow
def test_memory_flat_over_thousands_of_calls(rng):
    calls = list(_all_calls(rng))
    raising = list(_raising_calls())

    def round_():
        for c in calls:
            c()
        for c in raising:
            try:
                c()
            except (ValueError, TypeError):
                pass

    for _ in range(200):   # warm caches
        round_()
    gc.collect()
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    for _ in range(3000):
        round_()
    gc.collect()
    grown = tracemalloc.get_traced_memory()[0] - base
    tracemalloc.stop()
    assert grown < 100_000, grown
