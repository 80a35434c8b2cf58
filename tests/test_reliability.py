"""Reliability: arbitrary arrays, regressions from fuzzing, threads, memory.

Every public function either returns a result of the documented shape or
raises ValueError/TypeError (or, for the simulator, SimulationError) naming
what is wrong: never a crash, a SystemError, a hang or another exception.
"""
import gc
import threading
import tracemalloc

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import wheelset as ws

Q = ws.Normalized(omega=1.5, lam=3.0, eta=1.5, alpha_x=1.6, alpha_y=1.0, kappa=1.0)
P = ws.Wheelset.default()
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)


def float_arrays(shape=shapes):
    """Arrays of any float value (NaN, inf, huge, tiny, subnormal), in several
    dtypes and byte orders, or integers."""
    dtypes = st.sampled_from([np.dtype(np.float64), np.dtype(np.float32), np.dtype(">f8"),
                              np.dtype(np.int64)])
    return dtypes.flatmap(lambda dt: hnp.arrays(
        dt, shape, elements=hnp.from_dtype(dt) if dt.kind == "f"
        else st.integers(-10**6, 10**6)))


def strided(a):
    """The same values as a non-contiguous view (when there is a dimension)."""
    if a.ndim == 0:
        return a
    big = np.repeat(a, 2, axis=-1)
    return big[..., ::2]


POINTWISE = [
    ("slip_function", lambda x, y: ws.slip_function(Q, x, y)),
    ("udot_limit", lambda x, y: ws.udot_limit(Q, x, x, y)),
    ("uphidot_limit", lambda x, y: ws.uphidot_limit(Q, y, x, y)),
    ("rolling_exit", lambda x, y: ws.rolling_exit(Q, x, y)),
    ("limit_directions", lambda x, y: ws.limit_directions(Q, x, y)),
    ("repelling_direction", lambda x, y: ws.repelling_direction(Q, x, y)),
]


@pytest.mark.parametrize("name,func", POINTWISE, ids=[p[0] for p in POINTWISE])
@SETTINGS
@given(data=st.data())
def test_pointwise_any_arrays(name, func, data):
    x = data.draw(float_arrays(), label="x")
    y = data.draw(float_arrays(), label="y")
    try:
        shape = np.broadcast_shapes(x.shape, y.shape)
    except ValueError:
        with pytest.raises(ValueError, match="broadcast"):
            func(x, y)
        return
    with np.errstate(all="ignore"):
        out = func(strided(x) if data.draw(st.booleans()) else x, y)
    first = out[0] if isinstance(out, tuple) else (out.phi if hasattr(out, "phi") else out)
    assert np.shape(first)[: len(shape)] == shape
    if name == "limit_directions":
        assert np.isin(out.count, [0, 2, 4]).all()
        ok = ~np.isnan(out.phi)
        assert ((out.phi[ok] >= 0) & (out.phi[ok] < 2 * np.pi)).all()


@pytest.mark.parametrize("bad,exc", [
    (np.array(["1.0"]), TypeError), (np.array([1 + 2j]), TypeError),
    (np.array([object()], dtype=object), TypeError), ([[1.0], [1.0, 2.0]], ValueError),
    (np.array([b"x"]), TypeError), (np.array([1], dtype="timedelta64[s]"), TypeError),
])
@pytest.mark.parametrize("name,func", POINTWISE + [
    ("amplitude_limits", lambda x, y: ws.amplitude_limits(Q, x)),
], ids=[p[0] for p in POINTWISE] + ["amplitude_limits"])
def test_pointwise_bad_dtypes_name_the_argument(name, func, bad, exc):
    with pytest.raises(exc, match=r"\bx\b|\bphi\b|\bomega\b"):
        func(bad, 0.0)


STATEWISE = [
    ("slipping_rhs", lambda s: ws.slipping_rhs(Q, s)),
    ("rolling_rhs", lambda s: ws.rolling_rhs(Q, s)),
    ("creep_rhs", lambda s: ws.creep_rhs(P, s, "tanh")),
    ("to_normalized_state", lambda s: ws.to_normalized_state(P, s)),
]


@pytest.mark.parametrize("name,func", STATEWISE, ids=[p[0] for p in STATEWISE])
@SETTINGS
@given(s=float_arrays(hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5)))
def test_statewise_any_arrays(name, func, s):
    if s.ndim == 0 or s.shape[-1] != 4:
        with pytest.raises(ValueError, match=r"\(\.\.\., 4\)"):
            func(s)
        return
    with np.errstate(all="ignore"):
        out = func(np.asfortranarray(s))
    assert out.shape == s.shape


@SETTINGS
@given(values=st.lists(st.one_of(any_float, st.integers(-5, 5), st.none(), st.text(max_size=2)),
                       min_size=11, max_size=11))
def test_parameters_any_values(values):
    try:
        p = ws.Wheelset(*values)
    except (ValueError, TypeError) as exc:
        assert "Wheelset." in str(exc)
        return
    q = p.normalized()
    assert all(np.isfinite(q.values()))


@settings(max_examples=60, deadline=None)
@given(z0=hnp.arrays(np.float64, 4, elements=st.floats(-3, 3)),
       t_end=st.floats(0, 3), on_sigma=st.booleans(),
       q=st.tuples(st.floats(0, 4), st.floats(1, 10), st.floats(0.5, 8), st.floats(0.2, 4),
                   st.floats(0.2, 4), st.floats(0.1, 4)))
def test_simulate_any_start(z0, t_end, on_sigma, q):
    if on_sigma:
        z0 = z0.copy()
        z0[:2] = 0
    try:
        tr = ws.simulate(ws.Normalized(*q), z0, t_end, max_steps=200_000, max_events=500)
    except ws.SimulationError as err:
        assert err.status in (ws._core.ESTEP, ws._core.EMAXSTEPS, ws._core.EMAXEVENTS,
                              ws._core.EDOMAIN)
        return
    assert tr.t[-1] == t_end and np.all(np.diff(tr.t) >= 0)
    assert np.all(tr.events["t"] <= t_end) and np.isfinite(tr.z).all()


@pytest.mark.parametrize("z0", [[np.inf, 0, 0, 0], [0, 0, np.nan, 0]])
def test_simulate_non_finite_start_is_refused(z0):
    with pytest.raises(ValueError, match="z0"):
        ws.simulate(Q, z0, 1.0)


def test_simulate_huge_start_ends_or_reports():
    """1e308 creep velocities overflow the field: a clear SimulationError, no crash."""
    try:
        tr = ws.simulate(Q, [1e308, 1e308, 0, 0], 1.0, max_steps=10_000)
    except ws.SimulationError as err:
        assert err.status in (ws._core.EDOMAIN, ws._core.ESTEP, ws._core.EMAXSTEPS)
    else:
        assert tr.t[-1] == 1.0 and np.all(np.diff(tr.t) >= 0)


# ---- regressions found by fuzzing the C core (csrc/fuzz) ------------------------

def test_regression_directions_under_rescaling():
    """Huge kappa forced a rescaling under which tiny P, Q became 0: 0/0."""
    q = ws.Normalized(omega=1.0, lam=3.0, eta=4.0, alpha_x=2.0, alpha_y=1.5, kappa=3e231)
    d = ws.limit_directions(q, 8e-308, 4.8e-299)
    assert d.count == 4 and np.isfinite(d.phi).all()


def test_regression_long_rolling_phase_is_bounded():
    """A rolling phase over a huge t_end was sampled without limit (out of memory)."""
    a_max = ws.amplitude_limits(Q)[2]
    tr = ws.simulate(Q, [0, 0, 0, 0.5 * a_max], 1e9)
    assert len(tr.t) <= 1_000_002 and tr.t[-1] == 1e9 and np.all(np.diff(tr.t) >= 0)


def test_regression_arrival_extrapolation_stays_before_t_end():
    """With all frequencies ~ 0 the layer width was absurd and an arrival was
    extrapolated past t_end, so the samples went back in time."""
    q = ws.Normalized(0.0, 3.0, 1.5, 1.0936683029334596e-303, 3.16e-322, 1.0000006221235935)
    tr = ws.simulate(q, [1.0002374649047852, 0.0, 5.06e-321, 0.0], 0.5000000000145519)
    assert np.all(np.diff(tr.t) >= 0) and np.all(tr.events["t"] <= 0.5000000000145519)


# ---- threads ---------------------------------------------------------------------

def test_eight_threads_give_bit_identical_results():
    rng = np.random.default_rng(3)
    x, y = rng.normal(size=(2, 20000)) * 0.5
    z0s = np.column_stack([rng.normal(size=(8, 2)) * 0.5, rng.normal(size=(8, 2)) * 0.3])
    serial_d = ws.limit_directions(Q, x, y)
    serial_t = [ws.simulate(Q, z, 5.0) for z in z0s]
    barrier = threading.Barrier(8)
    results, errors = [None] * 8, []

    def work(i):
        try:
            barrier.wait()
            d = ws.limit_directions(Q, x, y)
            t = ws.simulate(Q, z0s[i], 5.0)
            results[i] = (d, t)
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for i, (d, t) in enumerate(results):
        assert np.array_equal(d.phi, serial_d.phi, equal_nan=True)
        assert np.array_equal(d.udot, serial_d.udot, equal_nan=True)
        assert np.array_equal(t.z, serial_t[i].z) and np.array_equal(t.events, serial_t[i].events)


# ---- memory ----------------------------------------------------------------------

def _rss_bytes():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096


def _under_asan():
    """AddressSanitizer loaded (CI's sanitizer pass): its quarantine holds
    freed blocks back, up to 256 MB, so the resident size says nothing about
    leaks there (LeakSanitizer and valgrind cover the core instead)."""
    with open("/proc/self/maps") as fh:
        return "libasan" in fh.read()


@pytest.mark.slow
def test_memory_flat_over_simulations_including_failures():
    z0 = [0.5, 0.3, 0.0, 0.96]
    te = np.linspace(0, 2, 21)

    def round_():
        ws.simulate(Q, z0, 2.0)
        ws.simulate(Q, z0, 2.0, t_eval=te)
        ws.simulate_many(Q, np.array([z0, z0]), 2.0, t_eval=te, threads=2)
        ws.limit_directions(Q, te, te)
        for bad in (lambda: ws.simulate(Q, z0, 15.0, max_events=2),
                    lambda: ws.simulate(Q, z0, -1.0),
                    lambda: ws.simulate(Q, [0, 0], 1.0),
                    lambda: ws.simulate_many(Q, np.zeros((2, 3)), 1.0, t_eval=te)):
            try:
                bad()
            except (ValueError, TypeError, ws.SimulationError):
                pass

    for _ in range(50):
        round_()
    gc.collect()
    rss0 = _rss_bytes()
    tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0]
    for _ in range(1000):
        round_()
    gc.collect()
    grown = tracemalloc.get_traced_memory()[0] - base
    tracemalloc.stop()
    assert grown < 200_000, grown
    if not _under_asan():
        assert _rss_bytes() - rss0 < 20_000_000


def test_regression_subnormal_point_with_large_k():
    """Subnormal P, Q against a large kappa (eta - 1): the exact first guess was
    moved off the bracket's end and the tiny direction vector normalised to
    0 * inf (found by fuzzing in CI)."""
    w = 2261634.5098039214
    q = ws.Normalized(2261634.509803891, w, w, w, w, w)
    d = ws.limit_directions(q, 1.384706273005e-312, 5.304989477e-315)
    assert d.count == 4 and np.isfinite(d.phi).all()
    np.testing.assert_allclose(d.phi, [0, np.pi / 2, np.pi, 3 * np.pi / 2], atol=1e-12)


def test_regression_last_sample_is_t_end_exactly():
    """t + (t_end - t) rounded one ulp past t_end for huge times (found by fuzzing)."""
    q = ws.Normalized(0.0, 3.000000000007276, 1.5000000000000564, 2.33419537006e-313,
                      2.78134234385792e-309, 9.07195640553473e-310)
    z0 = [1.1277556536751618e45, 1.1278055297264741e45, 1.1278055297264741e45,
          1.1278055297264741e45]
    t_end = 1.1278055297264741e45
    tr = ws.simulate(q, z0, t_end, max_steps=20000, max_events=200)
    assert tr.t[-1] == t_end and np.all(np.diff(tr.t) >= 0)
