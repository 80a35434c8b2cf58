"""Independent NumPy formulas of the model, written from docs/model.md / the poster.

These are the test oracles: none of them calls the package's numerics.
"""
import math

import numpy as np


def table2(m, J, b, r, h, s_y, s_psi, C, k_x, k_y, v, delta=np.inf, k_f=0.0):
    """Normalised parameters (omega, lam, eta, alpha_x, alpha_y, kappa, delta, alpha_f)."""
    return (v * np.sqrt(h / (b * r)), np.sqrt(r / (h * b)), m * b**2 / J,
            np.sqrt(s_psi / J), np.sqrt(s_y / m), 2 * C / m, delta, np.sqrt(k_f / m))


def flange(q):
    """(delta, alpha_f) of a Table 2 tuple: (inf, 0) for the poster's six."""
    return (q[6], q[7]) if len(q) > 6 else (np.inf, 0.0)


def dead_band(y, delta):
    """g(y) = (|y| - delta)_+ sign(y), docs/model.md section 9 (a Python float for a float)."""
    if isinstance(y, float):
        return math.copysign(abs(y) - delta, y) if abs(y) > delta else 0.0
    y = np.asarray(y, dtype=float)
    return np.maximum(np.abs(y) - delta, 0.0) * np.sign(y)


def slip(q, x, y):
    om, lam, eta, ax, ay, ka = q[:6]
    delta, af = flange(q)
    if af > 0 and np.isfinite(delta):
        P, Q = PQ(q, x, y)
        return P**2 + eta**2 * Q**2 - ka**2 * eta**2
    return (ax**2 - om**2) ** 2 * x**2 + eta**2 * (ay**2 - om**2) ** 2 * y**2 - ka**2 * eta**2


def amplitudes(q, omega):
    """The poster's eq (13) (no flange)."""
    om, lam, eta, ax, ay, ka = q[:6]
    with np.errstate(divide="ignore"):
        a1 = ka * eta * lam / np.abs(ax**2 - omega**2)
        a2 = ka / np.abs(ay**2 - omega**2)
    return a1, a2, np.minimum(a1, a2)


def PQ(q, x, y):
    om, lam, eta, ax, ay, ka = q[:6]
    delta, af = flange(q)
    return -(ax**2 - om**2) * x, -(ay**2 - om**2) * y - af**2 * dead_band(y, delta)


def udot(q, phi, x, y):
    P, Q = PQ(q, x, y)
    eta, ka = q[2], q[5]
    return P * np.cos(phi) + Q * np.sin(phi) - ka * (eta * np.cos(phi) ** 2 + np.sin(phi) ** 2)


def uphidot(q, phi, x, y):
    P, Q = PQ(q, x, y)
    eta, ka = q[2], q[5]
    return Q * np.cos(phi) - P * np.sin(phi) + ka * (eta - 1) * np.sin(phi) * np.cos(phi)


def slipping(q, z):
    om, lam, eta, ax, ay, ka = q[:6]
    delta, af = flange(q)
    one = len(z) == 4 and np.ndim(z) == 1
    if one:   # one state (what SciPy's integrators ask for): Python floats, several times faster
        ux, uy, x, y = map(float, z)
        hypot = math.hypot
    else:
        ux, uy, x, y = np.moveaxis(np.asarray(z, dtype=float), -1, 0)
        hypot = np.hypot
    u, g = hypot(ux, uy), dead_band(y, delta)
    rows = [
        -(ax**2 - om**2) * x + om / lam * uy - eta * ka * ux / u,
        -(ay**2 - om**2) * y - af**2 * g - lam * om * ux - ka * uy / u,
        ux - om / lam * y,
        uy + lam * om * x,
    ]
    return np.array(rows) if one else np.stack(rows, axis=-1)


def rolling(q, z):
    om, lam = q[0], q[1]
    ux, uy, x, y = np.moveaxis(np.asarray(z, dtype=float), -1, 0)
    return np.stack([0 * x, 0 * x, -om / lam * y, lam * om * x], axis=-1)


def rolling_solution(q, x0, y0, t):
    """Exact solution of eq (7) (docs/model.md section 3)."""
    om, lam = q[0], q[1]
    c, s = np.cos(om * t), np.sin(om * t)
    return x0 * c - y0 / lam * s, y0 * c + lam * x0 * s


def creep(p, s, model):
    """Eqs (1)-(4) in physical units, with the flange spring of docs/model.md
    section 9; p is the tuple of Wheelset fields (11, or 13 with delta, k_f)."""
    m, J, b, r, h, s_y, s_psi, C, k_x, k_y, v = p[:11]
    delta, k_f = (p[11], p[12]) if len(p) > 11 else (np.inf, 0.0)
    one = len(s) == 4 and np.ndim(s) == 1
    if one:   # one state (SciPy's integrators): Python floats, several times faster
        y, psi, dy, dpsi = map(float, s)
        hypot, tanh = math.hypot, math.tanh
    else:
        y, psi, dy, dpsi = np.moveaxis(np.asarray(s, dtype=float), -1, 0)
        hypot, tanh = np.hypot, np.tanh
    g = dead_band(y, delta)
    ux = b * dpsi + v * h / r * y
    uy = dy - v * psi
    if model == "linear":
        Fx, Fy = -k_x * ux / v, -k_y * uy / v
    elif model in POLACH:
        Fx, Fy = polach_forces(ux, uy, k_x, k_y, C, v, POLACH[model], one)
    else:
        u = hypot(ux, uy)
        Fx = -C * ux / u * tanh(k_x * u / (C * v))
        Fy = -C * uy / u * tanh(k_y * u / (C * v))
    rows = [dy, dpsi, (-s_y * y - k_f * g + 2 * Fy) / m, (-s_psi * psi + 2 * b * Fx) / J]
    return np.array(rows) if one else np.stack(rows, axis=-1)


#: Polach's dry and wet parameters (A, B [s/m], kA, kS), Wear 258 (2005) Table 2, written
#: again; his mu0 is the model's C / N
POLACH = {"polach_dry": (0.40, 0.60, 1.00, 0.40), "polach_wet": (0.40, 0.20, 0.30, 0.75)}


def polach_forces(ux, uy, k_x, k_y, C, v, law, one=False):
    """Polach's law in the form of eq (3): per direction the saturation
    (2 C_w / pi)(kA e / (1 + kA^2 e^2) + atan(kS e)) of e_i = (pi/4) k_i u / (C_w v) along
    -u_i / u, the friction force C_w = C ((1 - A) exp(-B u) + A) falling with the slip
    velocity u = |(u_x, u_y)|."""
    A, B, kA, kS = law
    atan, exp, hypot = (math.atan, math.exp, math.hypot) if one else (np.arctan, np.exp, np.hypot)
    u = hypot(ux, uy)
    if one and u == 0.0:
        return 0.0, 0.0
    Cw = C * ((1 - A) * exp(-B * u) + A)
    out = []
    for k, ui in ((k_x, ux), (k_y, uy)):
        e = np.pi / 4 * k * u / (Cw * v)
        sat = 2 * Cw / np.pi * (kA * e / (1 + (kA * e) ** 2) + atan(kS * e))
        out.append(-sat * ui / u)
    return out[0], out[1]


def to_z(p, s):
    m, J, b, r, h, s_y, s_psi, C, k_x, k_y, v = p[:11]
    y, psi, dy, dpsi = np.moveaxis(np.asarray(s, dtype=float), -1, 0)
    return np.stack([b * dpsi + v * h / r * y, dy - v * psi, b * psi, y], axis=-1)


def random_normalized(rng, regime=None):
    """Random Table 2 parameters; regime 1, 2, 3 of Figure 4 or any."""
    while True:
        lam = rng.uniform(2, 10)
        eta = rng.uniform(1, 10)
        ay = rng.uniform(0.5, 5)
        ax = rng.uniform(0.5, 5) * np.sqrt(eta * lam)
        om = rng.uniform(0, 10)
        ka = rng.uniform(0.1, 5)
        r = 1 if ax**2 > eta * lam * ay**2 else (2 if ax**2 > ay**2 else 3)
        if regime is None or r == regime:
            return (om, lam, eta, ax, ay, ka)


def random_wheelset(rng):
    """Random physical parameters around the default wheelset."""
    base = np.array([1420.0, 751.0, 0.7465, 0.43, 0.1, 1.0e6, 1.0e6, 21e3, 10.0e6, 9.4e6, 30.0])
    return tuple(base * rng.uniform(0.3, 3.0, size=base.size))


def creep_scale(p, s, model):
    """Sum of the magnitudes of the terms of eqs (1)-(4): a fair error scale."""
    m, J, b, r, h, s_y, s_psi, C, k_x, k_y, v = p[:11]
    y, psi, dy, dpsi = np.moveaxis(np.abs(np.asarray(s, dtype=float)), -1, 0)
    ux = b * dpsi + v * h / r * y
    uy = dy + v * psi
    if model == "linear":
        Fx, Fy = k_x * ux / v, k_y * uy / v
    else:
        Fx = np.minimum(C, k_x * ux / v)
        Fy = np.minimum(C, k_y * uy / v)
    return np.stack([dy, dpsi, (s_y * y + 2 * Fy) / m, (s_psi * psi + 2 * b * Fx) / J], axis=-1)


def central_jacobian(f, s, rel=1e-7, floor=1e-6):
    """d f / d s at the state s by central differences, step rel * max(|s_j|, floor)."""
    s = np.asarray(s, dtype=float)
    fd = np.empty((len(s), len(s)))
    for j in range(len(s)):
        e = np.zeros(len(s))
        e[j] = rel * max(abs(s[j]), floor)
        fd[:, j] = (f(s + e) - f(s - e)) / (2 * e[j])
    return fd


def creep_side(p, s, model, side):
    """Eqs (1)-(4) with the flange spring of one side of the dead band
    (side -1, 0, +1), continued smoothly past |y| = delta."""
    s = np.asarray(s, dtype=float)
    free = tuple(p[:11]) + (np.inf, 0.0)
    ds = creep(free, s, model)
    if side:
        delta, k_f, m = p[11], p[12], p[0]
        ds[..., 2] -= k_f * (s[..., 0] - side * delta) / m
    return ds


def flange_reference(p, s0, t_end, model, rtol=1e-12, atol=1e-15, t_eval=None,
                     method="Radau"):
    """SciPy Radau (or ``method``) with terminal events at y = +-delta: one side's field at a
    time, restarted on the other side after each crossing.  Returns (events,
    final state, samples at t_eval): events as a list of (t, kind, state),
    kind 4 outwards (FLANGE_ON) and 5 inwards (FLANGE_OFF)."""
    from scipy.integrate import solve_ivp
    delta = p[11]
    s = np.array(s0, dtype=float)
    t = 0.0
    side = int(np.sign(s[0])) if abs(s[0]) > delta else 0
    events, samples = [], []
    te = np.asarray(t_eval if t_eval is not None else [], dtype=float)
    while t < t_end:
        if side == 0:
            evs = [lambda t, s: s[0] - delta, lambda t, s: s[0] + delta]
            for e in evs:
                e.terminal = True
            evs[0].direction, evs[1].direction = 1.0, -1.0
        else:
            ev = (lambda t, s: s[0] - side * delta)
            ev.terminal, ev.direction = True, -float(side)
            evs = [ev]
        sel = te[(te >= t) & (te <= t_end)]
        field = (lambda t, s, side=side: creep_side(p, s, model, side))
        jac = ({"jac": lambda t, s: central_jacobian(lambda x: field(t, x), s)}
               if method in ("Radau", "BDF", "LSODA") else {})
        sol = solve_ivp(field, (t, t_end), s, method=method, rtol=rtol, atol=atol, events=evs,
                        dense_output=True, **jac)
        assert sol.status >= 0, sol.message
        t_stop = sol.t[-1]
        for tt in sel[sel <= t_stop]:
            samples.append(sol.sol(tt))
        te = te[te > t_stop]
        if sol.status == 1:
            s = sol.y[:, -1].copy()
            t = t_stop
            new = (int(np.sign(s[0])) if side == 0 else 0)
            events.append((t, 4 if side == 0 else 5, s.copy()))
            side = new
        else:
            s = sol.y[:, -1]
            t = t_end
    return events, s, np.array(samples).reshape(-1, 4)


def orbit_slip_max(q, A, omega=None, n=4001):
    """The largest slip function (12) with the flange on the rolling orbit of
    level A (lam x = A cos th, y = A sin th): a grid over th refined by a
    bounded scalar search around each of the grid's best points."""
    from scipy.optimize import minimize_scalar
    q = tuple(q)
    if omega is not None:
        q = (omega,) + q[1:]
    lam = q[1]
    th = np.linspace(0.0, np.pi, n)
    S = slip(q, A * np.cos(th) / lam, A * np.sin(th))
    best = float(S.max())
    d = th[1] - th[0]
    for k in np.argsort(S)[-3:]:
        r = minimize_scalar(lambda t: -float(slip(q, A * np.cos(t) / lam, A * np.sin(t))),
                            bounds=(th[k] - d, th[k] + d), method="bounded",
                            options={"xatol": 1e-13})
        best = max(best, -float(r.fun))
    return best


def amplitude_with_flange(q, omega=None, A_hi=1.0):
    """A_max with the flange by brute force: the smallest level A whose orbit
    reaches S >= 0, by bisection over orbit_slip_max."""
    lo, hi = 0.0, A_hi
    assert orbit_slip_max(q, hi, omega) >= 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if orbit_slip_max(q, mid, omega) >= 0.0:
            hi = mid
        else:
            lo = mid
    return hi


def rolling_exit_scan(q, x0, y0, n=200001):
    """The first upward crossing of S = 0 along the rolling orbit from
    (x0, y0), by a fine scan over one revolution and Brent's method."""
    from scipy.optimize import brentq
    om, lam = q[0], q[1]
    X0 = lam * x0

    def S(t):
        c, s = np.cos(om * t), np.sin(om * t)
        return slip(q, (X0 * c - y0 * s) / lam, y0 * c + X0 * s)

    t = np.linspace(0.0, 2 * np.pi / om, n)
    v = S(t)
    k = np.nonzero((v[:-1] <= 0) & (v[1:] > 0))[0]
    if len(k) == 0:
        return np.inf
    return brentq(S, t[k[0]], t[k[0] + 1], xtol=1e-15, rtol=1e-15)


def slip_rows(qs, x, y):
    """The slip function (12) with the flange's Q (section 9) for parameter rows
    qs (N, 8) against points x, y of shape (N, ...): one row a parameter set."""
    qs = np.asarray(qs, dtype=float)
    col = [qs[:, k].reshape((-1,) + (1,) * (np.ndim(x) - 1)) for k in range(8)]
    om, lam, eta, ax, ay, ka, delta, af = col
    P = (ax**2 - om**2) * x
    Q = (ay**2 - om**2) * y + af**2 * np.maximum(np.abs(y) - delta, 0.0) * np.sign(y)
    return P**2 + eta**2 * Q**2 - (ka * eta) ** 2


def rolling_exit_scan_rows(qs, x0, y0, n=20001, chunk=200):
    """The first upward crossing of S = 0 along the rolling orbit (7) from each
    (x0[i], y0[i]) under the parameter row qs[i]: a dense scan of the exact orbit
    over one revolution (n points), refined by Brent's method; where S rises above
    0 between two samples that are both below it (an orbit that only grazes (12)),
    the sampled local maxima are refined by a bounded scalar search first.  t = 0
    where the start is outside (12) (S > 0), inf where the orbit stays inside;
    returns (t, x_exit, y_exit)."""
    from scipy.optimize import brentq, minimize_scalar
    qs = np.asarray(qs, dtype=float)
    x0 = np.asarray(x0, dtype=float)
    y0 = np.asarray(y0, dtype=float)
    N = len(qs)
    t_out = np.full(N, np.inf)
    for lo in range(0, N, chunk):
        sl = slice(lo, min(lo + chunk, N))
        om, lam = qs[sl, 0:1], qs[sl, 1:2]
        X0, Y0 = lam * x0[sl, None], y0[sl, None]
        # the samples include the orbit's four times at |y| = delta (y = A sin(th0 + om t)),
        # where S has a kink and an orbit can graze (12) at a corner
        A, th0 = np.hypot(X0, Y0), np.arctan2(Y0, X0)
        with np.errstate(invalid="ignore", divide="ignore"):
            a = np.arcsin(np.clip(qs[sl, 6:7] / A, -1.0, 1.0))
        kink = np.concatenate([a, np.pi - a, -a, np.pi + a], axis=1) - th0
        kink = np.where(np.isfinite(kink), np.mod(kink, 2 * np.pi), 0.0)
        t = np.sort(np.concatenate([np.linspace(0.0, 2 * np.pi, n)[None, :].repeat(len(om), 0),
                                    kink], axis=1), axis=1) / om
        c, sn = np.cos(om * t), np.sin(om * t)
        S = slip_rows(qs[sl], (X0 * c - Y0 * sn) / lam, Y0 * c + X0 * sn)
        up = (S[:, :-1] <= 0) & (S[:, 1:] > 0)
        peak = np.zeros_like(S, dtype=bool)
        peak[:, 1:-1] = (S[:, 1:-1] >= S[:, :-2]) & (S[:, 1:-1] >= S[:, 2:]) & (S[:, 1:-1] <= 0)
        for j in range(sl.stop - sl.start):
            i = lo + j
            if S[j, 0] > 0:
                t_out[i] = 0.0
                continue
            q1 = qs[i:i + 1]
            o, L, xa, ya = qs[i, 0], qs[i, 1], x0[i], y0[i]

            def f(tt):
                cc, ss = math.cos(o * tt), math.sin(o * tt)
                return float(slip_rows(q1, np.array([xa * cc - ya / L * ss]),
                                       np.array([ya * cc + L * xa * ss]))[0])
            brackets = [(float(t[j, k]), float(t[j, k + 1])) for k in np.flatnonzero(up[j])[:1]]
            for k in np.flatnonzero(peak[j]):
                if brackets and t[j, k - 1] >= brackets[0][0]:
                    break
                r = minimize_scalar(lambda tt: -f(tt), bounds=(t[j, k - 1], t[j, k + 1]),
                                    method="bounded", options={"xatol": 1e-14 * t[j, -1]})
                if -r.fun > 0:
                    brackets.insert(0, (float(t[j, k - 1]), float(r.x)))
                    break
            if brackets:
                ta, tb = min(brackets)
                t_out[i] = brentq(f, ta, tb, xtol=1e-15, rtol=1e-15)
    om, lam = qs[:, 0], qs[:, 1]
    fin = np.isfinite(t_out)
    c, sn = np.cos(np.where(fin, om * t_out, 0)), np.sin(np.where(fin, om * t_out, 0))
    xe = np.where(fin, x0 * c - y0 / lam * sn, np.nan)
    ye = np.where(fin, y0 * c + lam * x0 * sn, np.nan)
    return t_out, xe, ye
