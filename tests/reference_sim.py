"""An independent reference simulation of the Coulomb model (docs/model.md section 6).

A Python event loop around SciPy's DOP853 at tight tolerances, written from
docs/model.md without any of the package's numerics or its method:

- SLIP: the full eq (6) in Cartesian z, down to u = EPS (a terminal event);
  the rest of the way to u = 0 by a second-order Taylor extrapolation along
  the arrival direction.
- ROLL: the exact solution (7); the exit time found by a fine scan of (12)
  along the orbit and bisection.
- Departure from u = 0 (SLIP from rolling, or CROSS): a Taylor start along
  the repelling direction, found by bisection of the secular equation
  (docs/model.md section 4, fact 3), up to u ~ EPS; then the full eq (6).
- The flange (docs/model.md section 9), when the parameter tuple has one: in SLIP one
  side's field at a time with terminal events at y = +-delta (kinds 4
  outwards, 5 inwards); in ROLL the crossings of the exact orbit found by a
  scan and bisection.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from reference import PQ, flange, rolling_solution, slip, slipping

EPS = 1e-6          # relative to the velocity scale, like the package's layer
RTOL, ATOL = 1e-13, 1e-16


def tanh_rhs(t, z, qt, width):
    """Eq (6) with the Coulomb law regularised: u_i/u -> (u_i/u) tanh(u/width)."""
    om, lam, eta, ax, ay, ka = qt[:6]
    ux, uy, x, y = z
    u = np.hypot(ux, uy)
    g = np.tanh(u / width) / u if u > 1e-3 * width else 1.0 / width
    return [-(ax**2 - om**2) * x + om / lam * uy - eta * ka * ux * g,
            -(ay**2 - om**2) * y - lam * om * ux - ka * uy * g,
            ux - om / lam * y, uy + lam * om * x]


def mu_r(qt, x, y):
    """The repelling root mu_r >= 0 of F(mu) = 1 and its direction (fact 3)."""
    P, Q = PQ(qt, x, y)
    a, b = qt[5] * qt[2], qt[5]
    lo, hi = 0.0, float(np.hypot(P, Q)) + 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (P / (mid + a)) ** 2 + (Q / (mid + b)) ** 2 > 1:
            lo = mid
        else:
            hi = mid
    mu = 0.5 * (lo + hi)
    return mu, np.arctan2(Q / (mu + b), P / (mu + a))


def roll_exit(qt, x0, y0, t_max):
    """First time in (0, t_max] at which the rolling orbit leaves (12), or None."""
    om = qt[0]
    if slip(qt, x0, y0) > 0:
        return 0.0
    n = 4000
    ts = np.linspace(0, min(t_max, 2 * np.pi / om), n + 1)
    s = slip(qt, *rolling_solution(qt, x0, y0, ts))
    idx = np.nonzero(s > 0)[0]
    if len(idx) == 0:
        return None
    lo, hi = ts[idx[0] - 1], ts[idx[0]]
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if slip(qt, *rolling_solution(qt, x0, y0, mid)) > 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def slipping_side(qt, z, side):
    """Eq (6) with the flange spring of one side (-1, 0, +1) of the dead band,
    continued smoothly past |y| = delta."""
    dz = slipping(tuple(qt[:6]), z)
    if side:
        delta, af = flange(qt)
        dz[1] -= af**2 * (z[3] - side * delta)
    return dz


def side_of(qt, y):
    delta = flange(qt)[0]
    return int(np.sign(y)) if abs(y) > delta else 0


def roll_flange_events(qt, x0, y0, t0, t_max):
    """Where the rolling orbit from (x0, y0) at t0 passes |y| = delta in
    (0, t_max): a scan of |y| - delta and bisection; [(t, kind, x, y)]."""
    delta = flange(qt)[0]
    if not np.isfinite(delta) or t_max <= 0:
        return []
    om = qt[0]
    n = int(np.ceil(t_max / (2 * np.pi / om) * 4000)) + 2
    ts = np.linspace(0.0, t_max, n)
    g = np.abs(rolling_solution(qt, x0, y0, ts)[1]) - delta
    out = []
    for k in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]:
        lo, hi = ts[k], ts[k + 1]
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            gm = abs(rolling_solution(qt, x0, y0, mid)[1]) - delta
            if np.sign(gm) == np.sign(g[k]):
                lo = mid
            else:
                hi = mid
        tm = 0.5 * (lo + hi)
        x, y = rolling_solution(qt, x0, y0, tm)
        out.append((t0 + tm, 4 if g[k] < 0 else 5, x, y))
    return out


def _kin(qt, u, phi, x, y):
    om, lam = qt[0], qt[1]
    return u * np.cos(phi) - om / lam * y, u * np.sin(phi) + lam * om * x


def depart(qt, x, y, quadratic, eps):
    """Taylor start from u = 0 along the repelling direction up to u ~ eps.

    Returns (dt, z).  quadratic: u grows like t^2 (leaving from the ellipse,
    mu_r = 0 at the start) rather than like t (a CROSS, mu_r > 0)."""
    om, lam = qt[0], qt[1]
    if quadratic:
        # mu_r grows linearly along the rolling flow: estimate its rate
        d0 = 1e-3 / max(om, 1.0)
        xr, yr = rolling_solution(qt, x, y, d0)
        rate = mu_r(qt, xr, yr)[0] / d0
        dt = np.sqrt(2 * eps / rate)
        xr, yr = rolling_solution(qt, x, y, dt)
        mu, phi = mu_r(qt, xr, yr)
        u = 0.5 * mu * dt              # u = int mu_r = mu(dt) dt / 2
        share = dt / 3                  # int u ds = u(dt) dt / 3
    else:
        mu, phi = mu_r(qt, x, y)
        dt = eps / mu
        xr, yr = rolling_solution(qt, x, y, dt)
        mu, phi = mu_r(qt, xr, yr)
        u = mu * dt
        share = dt / 2
    xr = xr + u * np.cos(phi) * share
    yr = yr + u * np.sin(phi) * share
    return dt, np.array([u * np.cos(phi), u * np.sin(phi), xr, yr])


def simulate(qt, z0, t_end, max_events=1000, method="DOP853", rtol=None, atol=None,
             eps=None, stats=None):
    """Events [(t, kind, x, y)] (kinds 1 STICK, 2 SLIP, 3 CROSS) and the final z.

    method, rtol, atol (relative to the velocity scale) and eps: the SciPy
    integrator and its tolerances, and the level below which arrivals are
    extrapolated (defaults: DOP853, RTOL, ATOL, EPS).  stats: a dict that
    receives the integrator's steps ("steps") and right-hand-side
    evaluations ("nfev"), summed over the slipping phases."""
    om, lam, eta, ax, ay, ka = qt[:6]
    scale = ka / max(om, ax, ay)
    eps = (EPS if eps is None else eps) * scale
    rtol = RTOL if rtol is None else rtol
    atol = ATOL if atol is None else atol
    delta = flange(qt)[0]
    t = 0.0
    z = np.asarray(z0, dtype=float)
    events = []
    side = side_of(qt, z[3])
    if np.hypot(z[0], z[1]) == 0:
        mode = "roll" if slip(qt, z[2], z[3]) < 0 else "depart_cross"
    else:
        mode = "slip"
    while t < t_end and len(events) < max_events:
        if mode == "roll":
            te = roll_exit(qt, z[2], z[3], t_end - t)
            fl = roll_flange_events(qt, z[2], z[3], t, t_end - t if te is None else te)
            events.extend(fl)
            if fl:
                side = side_of(qt, 2 * fl[-1][3])   # beyond the last crossing
                side = 0 if fl[-1][1] == 5 else side
            if te is None or t + te >= t_end:
                x, y = rolling_solution(qt, z[2], z[3], t_end - t)
                return events, np.array([0, 0, x, y])
            x, y = rolling_solution(qt, z[2], z[3], te)
            t += te
            events.append((t, 2, x, y))
            dt, z = depart(qt, x, y, True, eps)
            t += dt
            mode = "slip"
        elif mode == "depart_cross":
            dt, z = depart(qt, z[2], z[3], False, eps)
            t += dt
            mode = "slip"
        else:
            def low(t, z):
                return np.hypot(z[0], z[1]) - eps
            low.terminal, low.direction = True, -1
            evs = [low]
            if np.isfinite(delta):
                if side == 0:
                    out_p = (lambda t, z: z[3] - delta)
                    out_m = (lambda t, z: z[3] + delta)
                    out_p.direction, out_m.direction = 1.0, -1.0
                    evs += [out_p, out_m]
                else:
                    back = (lambda t, z, s=side: z[3] - s * delta)
                    back.direction = -float(side)
                    evs.append(back)
                for e in evs[1:]:
                    e.terminal = True
            rhs = (lambda t, z, s=side: slipping_side(qt, z, s))
            sol = solve_ivp(rhs, (t, t_end), z, method=method, rtol=rtol, atol=atol * scale,
                            events=evs)
            if stats is not None:
                stats["steps"] = stats.get("steps", 0) + sol.t.size - 1
                stats["nfev"] = stats.get("nfev", 0) + sol.nfev
            if sol.status == 0:
                return events, sol.y[:, -1]
            hit = [i for i, te in enumerate(sol.t_events) if len(te)][0]
            if hit > 0:   # the flange's surface: the other side's field from here
                t = sol.t_events[hit][0]
                z = sol.y_events[hit][0].copy()
                events.append((t, 4 if side == 0 else 5, z[2], z[3]))
                side = side_of(qt, 2 * z[3]) if side == 0 else 0
                continue
            t = sol.t_events[0][0]
            z = sol.y_events[0][0]
            # second-order Taylor extrapolation to u = 0 along the arrival direction
            dz = slipping(qt, z)
            u = np.hypot(z[0], z[1])
            phi = np.arctan2(z[1], z[0])
            udot = (z[0] * dz[0] + z[1] * dz[1]) / u
            # d(udot)/dt along the way, from the kinematics of (x, y)
            h = 1e-6 * u / abs(udot)
            z2 = z + h * dz
            dz2 = slipping(qt, z2)
            udot2 = (z2[0] * dz2[0] + z2[1] * dz2[1]) / np.hypot(z2[0], z2[1])
            uddot = (udot2 - udot) / h
            dt = -u / udot
            dt = dt - 0.5 * uddot * dt**2 / udot
            x = z[2] + dz[2] * dt + 0.5 * dt**2 * (-om / lam * dz[3])
            y = z[3] + dz[3] * dt + 0.5 * dt**2 * (lam * om * dz[2])
            t += dt
            if slip(qt, x, y) < 0:
                events.append((t, 1, x, y))
                z = np.array([0, 0, x, y])
                mode = "roll"
            else:
                events.append((t, 3, x, y))
                z = np.array([0, 0, x, y])
                mode = "depart_cross"
    return events, z
