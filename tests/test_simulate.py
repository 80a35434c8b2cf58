"""ws.simulate against independent references (issue: docs/model.md section 6).

- a SciPy DOP853 event loop with the same semantics (reference_sim.py);
- a Moreau-type time-stepping scheme (implicit Coulomb law, no events),
  which converges at first order;
- the tanh-regularised model, converging as its width goes to 0;
- exact rolling solutions and the exact first slip time.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import reference_sim as rs
import wheelset as ws
from reference import rolling_solution, slip

# (name, Table 2 parameters, z0): runs of 15 time units with >= 10 transitions
CASES = [
    ("regime 1", (2.0, 3.0, 1.5, 3.0, 1.0, 1.0), "roll", 0.5),
    ("regime 2", (1.5, 3.0, 1.5, 1.6, 1.0, 1.0), "z", (0.5, 0.3, 0.0, 0.96)),
    ("regime 3", (1.4, 3.0, 1.5, 1.0, 1.5, 1.0), "amax", 1.1),
    ("CROSS, eta = 4", (2.0, 3.0, 4.0, 2.0, 1.5, 1.0), "z", (0.5, 0.3, 0.0, 0.686)),
]


def start(qt, kind, value):
    if kind == "z":
        return np.array(value, dtype=float)
    if kind == "roll":
        return np.array([0.0, 0.0, 0.0, value])
    a_max = ws.amplitude_limits(ws.Normalized(*qt))[2]
    return np.array([0.0, 0.0, 0.0, value * a_max])


@pytest.mark.parametrize("name,qt,kind,value", CASES, ids=[c[0] for c in CASES])
@pytest.mark.slow
def test_events_match_independent_reference(name, qt, kind, value):
    q = ws.Normalized(*qt)
    z0 = start(qt, kind, value)
    tr = ws.simulate(q, z0, 15.0)
    events, z_end = rs.simulate(qt, z0, 15.0)
    assert len(tr.events) >= 10
    assert len(tr.events) == len(events)
    assert list(tr.events["kind"]) == [e[1] for e in events]
    ref = np.array([(e[0], e[2], e[3]) for e in events])
    np.testing.assert_allclose(tr.events["t"], ref[:, 0], rtol=0, atol=1e-7)
    np.testing.assert_allclose(tr.events["x"], ref[:, 1], rtol=0, atol=1e-7)
    np.testing.assert_allclose(tr.events["y"], ref[:, 2], rtol=0, atol=1e-7)
    np.testing.assert_allclose(tr.z[-1], z_end, rtol=0, atol=1e-7)
    assert tr.t[-1] == 15.0
    if "CROSS" in name:
        assert tr.count(ws.EventKind.CROSS) >= 1
    # kinds follow the semantics: after STICK comes SLIP (rolling ends at (12))
    kinds = list(tr.events["kind"])
    for a, b in zip(kinds, kinds[1:]):
        if a == ws.EventKind.STICK:
            assert b == ws.EventKind.SLIP
    # STICK and CROSS happen inside / outside (12) (independent formula)
    s = slip(qt, tr.events["x"], tr.events["y"])
    assert np.all(s[tr.events["kind"] == 1] < 0)
    assert np.all(s[tr.events["kind"] == 3] > 0)
    # rolling samples are on Sigma, slipping ones off it
    assert np.all(tr.u[tr.mode == ws.Mode.ROLL] == 0)


BENCH_CASE = ("benchmark", (1.0, 3.0, 2.0, 1.2, 0.8, 1.0), "amax", 1.3)


@pytest.mark.parametrize("name,qt,kind,value", CASES + [BENCH_CASE],
                         ids=[c[0] for c in CASES + [BENCH_CASE]])
@pytest.mark.slow
def test_band_and_dormand_prince_agree_with_a_converged_reference(name, qt, kind, value):
    # The Radau band next to Sigma (default) and Dormand-Prince throughout
    # (band=False) are two methods for the same trajectory: both within 1e-9
    # of the reference at its tightest (DOP853 rtol 1e-13, extrapolation from
    # 1e-8 of the velocity scale), and the band with about 3x fewer steps.
    q = ws.Normalized(*qt)
    z0 = start(qt, kind, value)
    events, z_end = rs.simulate(qt, z0, 3.5, eps=1e-8)
    t_ref = np.array([e[0] for e in events])
    runs = {band: ws.simulate(q, z0, 3.5, band=band) for band in (True, False)}
    assert len(events) >= 2
    for band, tr in runs.items():
        assert list(tr.events["kind"]) == [e[1] for e in events], band
        np.testing.assert_allclose(tr.events["t"], t_ref, rtol=0, atol=1e-9)
        np.testing.assert_allclose(tr.z[-1], z_end, rtol=0, atol=1e-9)
    assert runs[True].steps < runs[False].steps / 2


@pytest.mark.slow
def test_arrival_at_the_start_of_a_long_layer_step():
    # Found on random parameter sets: a layer step of 2e-3 began 1e-7 before
    # u = 0; the root search's secant point rounded onto the step's start and
    # the search returned the step's far end, a STICK 4.9e-4 late.
    qt = (4.06312269891413, 4.157121781304672, 8.131965451843579, 19.05377999205603,
          1.3283024966460975, 2.1462182892562525)
    z0 = np.array([0.31684541759793505, -0.33908504581281285, 0.1233794853649625,
                   0.1718293823045028])
    # the reference's arrivals extrapolated from u = 1e-6 of the velocity
    # scale (its default): 75 s here, against 310 s from 1e-8, whose departures
    # take 5x the steps; both agree with the package to the tolerances below
    events, z_end = rs.simulate(qt, z0, 8.0, eps=1e-6)
    t_ref = np.array([e[0] for e in events])
    assert len(events) == 14
    # the 0.1 method (band=False) drifts to 1.1e-9 over the 14 events
    for band, tol in ((True, 1e-9), (False, 2e-9)):
        tr = ws.simulate(ws.Normalized(*qt), z0, 8.0, band=band)
        assert list(tr.events["kind"]) == [e[1] for e in events], band
        np.testing.assert_allclose(tr.events["t"], t_ref, rtol=0, atol=tol)
        np.testing.assert_allclose(tr.z[-1], z_end, rtol=0, atol=tol)


@pytest.mark.parametrize("regime", [1, 2, 3])
def test_first_slip_of_rolling_orbit_is_exact(regime):
    from test_closed_forms import random_normalized

    rng = np.random.default_rng(regime)
    for _ in range(20):
        qt = random_normalized(rng, regime)
        q = ws.Normalized(*qt)
        a1, a2, a_max = ws.amplitude_limits(q)
        # an orbit that crosses (12): A_max < A < max(A_1, A_2)
        A = a_max * rng.uniform(1.02, min(2.0, 0.98 * max(a1, a2) / a_max))
        # a start on the orbit inside (12): its innermost point
        th = np.linspace(0, 2 * np.pi, 10001)
        xs, ys = A * np.cos(th) / qt[1], A * np.sin(th)
        i = np.argmin(slip(qt, xs, ys))
        t_exact = rs.roll_exit(qt, xs[i], ys[i], 10 * np.pi / qt[0])
        tr = ws.simulate(q, [0, 0, xs[i], ys[i]], 1.01 * t_exact + 1e-6)
        first = tr.events[0]
        assert first["kind"] == ws.EventKind.SLIP
        assert abs(first["t"] - t_exact) < 1e-9 * max(1.0, t_exact)
        xe, ye = rolling_solution(qt, xs[i], ys[i], t_exact)
        assert abs(first["x"] - xe) < 1e-9 and abs(first["y"] - ye) < 1e-9


def test_pure_rolling_drift_over_1000_periods():
    for qt in [c[1] for c in CASES]:
        q = ws.Normalized(*qt)
        a_max = ws.amplitude_limits(q)[2]
        A = 0.9 * a_max
        x0, y0 = A * np.cos(0.3) / qt[1], A * np.sin(0.3)
        T = 2 * np.pi / qt[0]
        tr = ws.simulate(q, [0, 0, x0, y0], 1000 * T)
        assert len(tr.events) == 0 and np.all(tr.mode == ws.Mode.ROLL)
        amp2 = qt[1] ** 2 * tr.z[:, 2] ** 2 + tr.z[:, 3] ** 2
        assert np.max(np.abs(amp2 / A**2 - 1)) < 1e-12
        # and it is the exact solution (7)
        xr, yr = rolling_solution(qt, x0, y0, tr.t)
        assert np.max(np.abs(tr.z[:, 2] - xr)) < 1e-10 * A


def moreau(qt, z0, T, n):
    """Moreau-type time stepping: implicit Coulomb law, explicit coupling."""
    om, lam, eta, ax, ay, ka = qt
    h = T / n
    ux, uy, x, y = z0
    for _ in range(n):
        fx = ux + h * (-(ax**2 - om**2) * x + om / lam * uy)
        fy = uy + h * (-(ay**2 - om**2) * y - lam * om * ux)
        a, b = h * ka * eta, h * ka
        if (fx / a) ** 2 + (fy / b) ** 2 <= 1:      # stick: the force fits the disk
            ux, uy = 0.0, 0.0
        else:                                        # slip: |u_new| = r solves
            lo, hi = 0.0, np.hypot(fx, fy)           # (fx/(r+a))^2 + (fy/(r+b))^2 = 1
            for _ in range(60):
                r = 0.5 * (lo + hi)
                if (fx / (r + a)) ** 2 + (fy / (r + b)) ** 2 > 1:
                    lo = r
                else:
                    hi = r
            r = 0.5 * (lo + hi)
            ux, uy = fx * r / (r + a), fy * r / (r + b)
        x, y = x + h * (ux - om / lam * y), y + h * (uy + lam * om * x)
    return np.array([ux, uy, x, y])


def test_moreau_time_stepping_converges_to_it_at_first_order():
    qt, z0, T = CASES[1][1], np.array(CASES[1][3]), 3.0
    tr = ws.simulate(ws.Normalized(*qt), z0, T)
    assert len(tr.events) >= 2          # a STICK and a SLIP inside [0, T]
    errs = [np.max(np.abs(moreau(qt, z0, T, n) - tr.z[-1])) for n in (2000, 4000, 8000)]
    assert errs[0] > errs[1] > errs[2]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((rates > 0.7) & (rates < 1.4)), rates
    assert errs[-1] < 1e-2


@pytest.mark.slow
def test_tanh_regularised_model_converges_to_it():
    qt, z0, T = CASES[1][1], np.array(CASES[1][3]), 2.0
    tr = ws.simulate(ws.Normalized(*qt), z0, T)
    errs = []
    for width in (1e-2, 1e-3, 1e-4):
        sol = solve_ivp(rs.tanh_rhs, (0, T), z0, method="Radau", rtol=1e-10, atol=1e-13,
                        args=(qt, width))
        errs.append(np.max(np.abs(sol.y[:, -1] - tr.z[-1])))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 5e-3


@pytest.mark.slow
def test_t_eval_dense_output_and_modes():
    qt, z0 = CASES[0][1], start(*CASES[0][1:])
    q = ws.Normalized(*qt)
    te = np.linspace(0, 15, 1501)
    a = ws.simulate(q, z0, 15.0, t_eval=te)
    b = ws.simulate(q, z0, 15.0)
    assert np.array_equal(a.t, te) and a.z.shape == (1501, 4)
    assert len(a.events) == len(b.events)
    np.testing.assert_allclose(a.events["t"], b.events["t"], atol=1e-12)
    # dense output against the reference at a few times (run the reference to them)
    for t in (1.0, 4.0, 7.5):
        _, z_ref = rs.simulate(qt, z0, t)
        i = int(round(t * 100))
        np.testing.assert_allclose(a.z[i], z_ref, atol=1e-7)
    # rolling samples have u = 0; slipping ones u > 0
    assert np.all(a.u[a.mode == ws.Mode.ROLL] == 0)
    assert np.all(a.u[(a.mode == ws.Mode.SLIP) & (a.t > 0)] > 0)   # t = 0: on Sigma


def test_start_on_sigma_outside_12_slips_without_an_event_at_zero():
    qt = CASES[1][1]
    q = ws.Normalized(*qt)
    a_max = ws.amplitude_limits(q)[2]
    tr = ws.simulate(q, [0, 0, 0, 1.5 * a_max], 1.0)
    assert tr.mode[0] == ws.Mode.SLIP and (len(tr.events) == 0 or tr.events["t"][0] > 0)
    assert tr.u[len(tr.u) // 4] > 0
    tr = ws.simulate(q, [0, 0, 0, 0.5 * a_max], 1.0)
    assert np.all(tr.mode == ws.Mode.ROLL) and len(tr.events) == 0


def test_failures_are_reported():
    qt, z0 = CASES[0][1], start(*CASES[0][1:])
    q = ws.Normalized(*qt)
    with pytest.raises(ws.SimulationError, match="max_events") as info:
        ws.simulate(q, z0, 15.0, max_events=3)
    err = info.value
    assert len(err.trajectory.events) == 3 and 0 < err.t < 15
    with pytest.raises(ws.SimulationError, match="max_steps") as info:
        ws.simulate(q, z0, 15.0, max_steps=50)
    assert info.value.trajectory.t[-1] <= info.value.t


@pytest.mark.parametrize("kwargs,exc,word", [
    (dict(z0=[0, 0, 0]), ValueError, "z0"),
    (dict(z0="abcd"), TypeError, "z0"),
    (dict(z0=[0, 0, np.nan, 0]), ValueError, "z0"),
    (dict(t_end=-1.0), ValueError, "t_end"),
    (dict(t_end=np.inf), ValueError, "t_end"),
    (dict(t_end="1"), TypeError, "t_end"),
    (dict(t_eval=[2.0, 1.0]), ValueError, "t_eval"),
    (dict(t_eval=[0.0, 99.0]), ValueError, "t_eval"),
    (dict(t_eval=[[0.0]]), ValueError, "t_eval"),
    (dict(rtol=0.0), ValueError, "rtol"),
    (dict(atol=-1.0), ValueError, "atol"),
    (dict(max_events=0), ValueError, "max_events"),
    (dict(max_events=2.5), TypeError, "max_events"),
    (dict(layer=0.0), ValueError, "layer"),
    (dict(band=1), TypeError, "band"),
    (dict(band="yes"), TypeError, "band"),
    (dict(q=(1, 2, 3, 4, 5, 6)), TypeError, "q"),
])
def test_bad_arguments(kwargs, exc, word):
    args = dict(q=ws.Normalized(*CASES[0][1]), z0=[0.1, 0.0, 0.0, 0.1], t_end=1.0)
    args.update(kwargs)
    q, z0, t_end = args.pop("q"), args.pop("z0"), args.pop("t_end")
    with pytest.raises(exc, match=word):
        ws.simulate(q, z0, t_end, **args)


def test_inputs_not_modified():
    z0 = np.array([0.5, 0.3, 0.0, 0.96])
    te = np.linspace(0, 1, 11)
    z0c, tec = z0.copy(), te.copy()
    ws.simulate(ws.Normalized(*CASES[1][1]), z0, 1.0, t_eval=te)
    assert np.array_equal(z0, z0c) and np.array_equal(te, tec)


def test_simulate_many_is_simulate_one_by_one():
    q = ws.Normalized(*CASES[1][1])
    rng = np.random.default_rng(5)
    z0s = np.column_stack([rng.normal(size=(24, 2)) * 0.5, rng.normal(size=(24, 2)) * 0.3])
    z0s[:4, :2] = 0.0                       # starts on Sigma, rolling or not
    te = np.linspace(0, 6, 121)
    runs = [ws.simulate_many(q, z0s, 6.0, t_eval=te, threads=k) for k in (1, 2, 3)]
    for b in runs[1:]:
        assert np.array_equal(b.z, runs[0].z) and np.array_equal(b.n_events, runs[0].n_events)
    z, n_events, final_mode, status, counts = runs[0]
    assert z.shape == (24, 121, 4) and np.all(status == 0)
    assert np.array_equal(counts.sum(axis=1), n_events)
    for i, z0 in enumerate(z0s):
        one = ws.simulate(q, z0, 6.0, t_eval=te)
        assert np.array_equal(one.z, z[i])
        assert len(one.events) == n_events[i] and one.mode[-1] == final_mode[i]
        assert [one.count(k) for k in ws.EventKind if k != ws.EventKind.JUMP] == list(counts[i])


def test_simulate_many_flags_failures_per_trajectory():
    q = ws.Normalized(*CASES[0][1])
    z0s = np.array([start(*CASES[0][1:]), [0.0, 0.0, 0.0, 0.01]])
    te = np.linspace(0, 15, 31)
    b = ws.simulate_many(q, z0s, 15.0, t_eval=te, max_events=3)
    assert b.status[0] != 0 and b.status[1] == 0
    assert np.isnan(b.z[0, -1]).all() and np.isfinite(b.z[1]).all()
    with pytest.raises(ValueError, match="z0s"):
        ws.simulate_many(q, np.zeros((3, 3)), 1.0, t_eval=[0.0, 1.0])
    with pytest.raises(TypeError, match="t_eval"):
        ws.simulate_many(q, np.zeros((3, 4)), 1.0, t_eval=None)
    with pytest.raises(ValueError, match="threads"):
        ws.simulate_many(q, np.zeros((3, 4)), 1.0, t_eval=[0.0, 1.0], threads=0)
