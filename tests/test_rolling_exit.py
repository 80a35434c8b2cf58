"""The exit of a rolling orbit (7) from the rolling region (12), with and without
the flange (docs/model.md sections 3, 6 and 9), against a dense scan of the exact orbit.

The reference (tests/reference.py, rolling_exit_scan_rows) samples the slip function
along the closed-form rolling orbit over one revolution, the orbit's times at
|y| = delta among the samples, refines the first upward crossing by Brent's method and
any sampled local maximum by a bounded search (orbits that only graze (12)).  It shares
nothing with the package's closed form (the roots of a piecewise quadratic in y).
"""
import numpy as np
import pytest

import wheelset as ws
from reference import random_normalized, rolling_exit_scan_rows, slip_rows

KINDS = ("on |y| = delta", "grazing (12)", "inside or near contact", "anywhere", "no flange")


def _cases(rng, n):
    """n random parameter sets and rolling starts, cycling through KINDS."""
    rows, x0, y0, kind = [], [], [], []
    for i in range(n):
        q6 = random_normalized(rng)
        a0 = float(ws.amplitude_limits(ws.Normalized(*q6))[2])
        k = i % len(KINDS)
        if k == 4:
            q = ws.Normalized(*q6)
        else:
            q = ws.Normalized(*q6, delta=a0 * rng.uniform(0.2, 1.2),
                              alpha_f=rng.uniform(0.3, 4.0) * max(q6[0], q6[4]))
        A = float(ws.amplitude_limits(q)[2])
        th = rng.uniform(0, 2 * np.pi)
        if k == 0:
            yy, xx = q.delta * rng.choice([-1.0, 1.0]), rng.uniform(-1.5, 1.5) * A / q.lam
        else:
            a = (A * (1 + rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-9, -5)) if k == 1
                 else A * rng.uniform(0.8, 1.6) if k == 2 else A * rng.uniform(0.3, 3.0))
            xx, yy = a * np.cos(th) / q.lam, a * np.sin(th)
        rows.append(q.values())
        x0.append(xx)
        y0.append(yy)
        kind.append(k)
    return np.array(rows), np.array(x0), np.array(y0), np.array(kind)


def _check_exits(rows, x0, y0, kind):
    t_ref, x_ref, y_ref = rolling_exit_scan_rows(rows, x0, y0)
    out = np.array([ws.rolling_exit(ws.Normalized(*r), a, b) for r, a, b in zip(rows, x0, y0)])
    t, xe, ye = out.T
    period = 2 * np.pi / rows[:, 0]
    never = np.isinf(t_ref)
    assert np.array_equal(np.isinf(t), never), [KINDS[k] for k in kind[np.isinf(t) != never]]
    assert np.all(np.isnan(xe[never])) and np.all(np.isnan(ye[never]))
    err = np.abs(t[~never] - t_ref[~never]) / period[~never]
    worst = float(err.max())
    assert worst < 1e-9, (worst, kind[~never][np.argmax(err)])
    # the exit point lies on (12), relative to kappa^2 eta^2
    scale = (rows[:, 5] * rows[:, 2]) ** 2
    s_exit = slip_rows(rows[~never], xe[~never], ye[~never]) / scale[~never]
    assert np.all(np.abs(s_exit[t[~never] > 0]) < 1e-8)
    return worst, int((~never).sum())


def test_the_issue_case_slips_at_the_first_root():
    # inside (12), in flange contact: the slip function first turns positive at
    # t = 0.959861 (a dense scan); the mirror root at t = 1.13453 comes later
    q = ws.Normalized(1.5, 1.6, 0.75, 3.4, 1.7, 2.0, delta=0.16, alpha_f=1.9)
    t_ref, x_ref, y_ref = rolling_exit_scan_rows(np.array([q.values()]), [0.0], [0.26],
                                                 n=200001)
    t, xe, ye = ws.rolling_exit(q, 0.0, 0.26)
    assert abs(t - t_ref[0]) < 1e-12 and abs(t - 0.959861) < 1e-6
    assert abs(xe - x_ref[0]) < 1e-12 and abs(ye - y_ref[0]) < 1e-12 and ye > 0
    tr = ws.simulate(q, [0.0, 0.0, 0.0, 0.26], 1.5)
    slips = tr.events[np.isin(tr.events["kind"], [ws.EventKind.STICK, ws.EventKind.SLIP,
                                                  ws.EventKind.CROSS])]
    assert slips["kind"][0] == ws.EventKind.SLIP and abs(slips["t"][0] - t_ref[0]) < 1e-9


def test_rolling_exit_against_a_dense_scan(rng):
    worst, n = _check_exits(*_cases(rng, 2000))
    assert n > 1000


@pytest.mark.slow
def test_rolling_exit_against_a_dense_scan_many():
    rng = np.random.default_rng(30)
    worst, n = _check_exits(*_cases(rng, 12000))
    assert n > 6000


def _coulomb_events(tr):
    ev = tr.events
    return ev[np.isin(ev["kind"], [ws.EventKind.STICK, ws.EventKind.SLIP, ws.EventKind.CROSS])]


def test_simulate_rolls_from_rest_until_the_scanned_exit(rng):
    assert _check_rest_starts(rng, 400) > 100


@pytest.mark.slow
def test_simulate_rolls_from_rest_until_the_scanned_exit_many():
    assert _check_rest_starts(np.random.default_rng(31), 3000) > 750


def _check_rest_starts(rng, n):
    """Starts at rest on Sigma: the first SLIP (no STICK or CROSS before it) at
    the scanned exit time; none where the scan finds none within t_end."""
    rows, x0, y0, kind = _cases(rng, n)
    t_ref, _, _ = rolling_exit_scan_rows(rows, x0, y0)
    n_checked = 0
    for r, a, b, tr_ref, k in zip(rows, x0, y0, t_ref, kind):
        q = ws.Normalized(*r)
        if not tr_ref > 0:   # a start outside (12) slips at once (no event)
            continue
        t_end = 1.25 * 2 * np.pi / q.omega
        ev = _coulomb_events(ws.simulate(q, [0.0, 0.0, a, b], t_end))
        if tr_ref > t_end:
            assert len(ev) == 0
            continue
        assert ev["kind"][0] == ws.EventKind.SLIP, (r, a, b)
        assert abs(ev["t"][0] - tr_ref) < 1e-9 * t_end, (r, a, b, ev["t"][0], tr_ref)
        n_checked += 1
    return n_checked


def test_simulate_after_a_stick_rolls_until_the_scanned_exit(rng):
    """Moving starts: a slipping trajectory sticks; from the stick point the
    rolling phase must end at the reference's exit time."""
    assert _check_moving_starts(rng, 300) > 50


@pytest.mark.slow
def test_simulate_after_a_stick_rolls_until_the_scanned_exit_many():
    assert _check_moving_starts(np.random.default_rng(32), 2000) > 350


def _check_moving_starts(rng, n):
    rows, _, _, kind = _cases(rng, n)
    n_checked = 0
    for r, k in zip(rows, kind):
        q = ws.Normalized(*r)
        A = float(ws.amplitude_limits(q)[2])
        th = rng.uniform(0, 2 * np.pi)
        a = A * rng.uniform(0.3, 1.5)
        vs = rng.uniform(0.05, 1.0) * q.kappa / max(q.omega, 1.0)
        ph = rng.uniform(0, 2 * np.pi)
        z0 = [vs * np.cos(ph), vs * np.sin(ph), a * np.cos(th) / q.lam, a * np.sin(th)]
        t_end = 3.0 * 2 * np.pi / q.omega
        ev = _coulomb_events(ws.simulate(q, z0, t_end))
        sticks = np.flatnonzero(ev["kind"] == ws.EventKind.STICK)
        if len(sticks) == 0:
            continue
        s = ev[sticks[0]]
        t_ref, _, _ = rolling_exit_scan_rows(np.array([r]), [s["x"]], [s["y"]])
        after = ev[sticks[0] + 1:]
        if s["t"] + t_ref[0] > t_end:
            assert len(after) == 0
            continue
        assert after["kind"][0] == ws.EventKind.SLIP
        assert abs(after["t"][0] - (s["t"] + t_ref[0])) < 1e-9 * t_end
        n_checked += 1
    return n_checked
