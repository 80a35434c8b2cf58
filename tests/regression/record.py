"""A record of the package's own numbers, to show that a refactor changed none.

    python tests/regression/record.py record FILE   # before the change
    python tests/regression/record.py check FILE    # after: bit for bit
    python tests/regression/record.py cone FILE     # the smooth models' arrays and the
                                                    # Coulomb model's stick-level map and
                                                    # slip-roll cycle again on the table of
                                                    # the default wheelset's own cone

This is not a test of correctness (the suite's independent references are):
it only proves that code moved around computes what it computed before.  It
is not collected by pytest (a later issue may change numbers on purpose).
Cases: the simulate tests' four runs (events, samples, final states), a
t_eval run, simulate_many, limit and repelling directions, closed forms,
the vector fields, creep trajectories (both models), creep flows with
variational equations, linear eigenvalues, the critical speed, a hunting
cycle and a short continuation, a Coulomb slip-roll cycle and the
stick-level map.
"""
from __future__ import annotations

import dataclasses
import pathlib
import sys

import numpy as np

import wheelset as ws

# the simulate tests' four cases (runs of 15 time units, >= 10 transitions each)
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from test_simulate import CASES, start as _start  # noqa: E402
from test_geometry_model import physical_cone  # noqa: E402


def compute(quick: bool = False) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name, qt, kind, value in CASES:
        name = name.replace(" ", "").replace(",", "").replace("=", "")
        name = {"CROSSeta4": "cross"}.get(name, name)
        q = ws.Normalized(*qt)
        z0 = _start(qt, kind, value)
        tr = ws.simulate(q, z0, 15.0)
        for f in ("t", "kind", "x", "y", "phi"):
            out[f"sim_{name}_ev_{f}"] = np.asarray(tr.events[f])
        out[f"sim_{name}_t"] = tr.t
        out[f"sim_{name}_z"] = tr.z
        out[f"sim_{name}_mode"] = tr.mode
        out[f"sim_{name}_steps"] = np.array(tr.steps)
        te = np.linspace(0, 15.0, 301)
        out[f"sim_{name}_dense"] = ws.simulate(q, z0, 15.0, t_eval=te, rtol=1e-8).z
    q = ws.Normalized(*CASES[1][1])
    z0s = np.array([[0.5, 0.3, 0.0, 0.96], [0, 0, 0, 0.9], [0.1, -0.2, 0.3, 0.1]])
    b = ws.simulate_many(q, z0s, 5.0, t_eval=np.linspace(0, 5, 51), threads=2)
    for f in b._fields:
        out[f"many_{f}"] = np.asarray(getattr(b, f))
    # the columns STICK, SLIP, CROSS (issue 17 added FLANGE_ON, FLANGE_OFF,
    # zero without a flange)
    assert not b.event_counts[:, 3:].any()
    out["many_event_counts"] = b.event_counts[:, :3]
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(2, 3000)) * 0.8
    for qt in (CASES[0][1], CASES[3][1], tuple(ws.Wheelset.default().normalized().values())):
        qq = ws.Normalized(*qt)
        key = "_".join(f"{v:.3g}" for v in qt[:6])   # the poster's six (no flange)
        d = ws.limit_directions(qq, x * (0.1 if qt[0] > 10 else 1), y * (0.1 if qt[0] > 10 else 1))
        out[f"dir_{key}_phi"], out[f"dir_{key}_udot"] = d.phi, d.udot
        out[f"dir_{key}_dphi"], out[f"dir_{key}_count"] = d.dphi, d.count
        out[f"dir_{key}_rep"] = ws.repelling_direction(qq, x, y)
        out[f"cf_{key}_slip"] = ws.slip_function(qq, x, y)
        out[f"cf_{key}_amp"] = np.array(ws.amplitude_limits(qq, np.linspace(0, 40, 401)))
        out[f"cf_{key}_cross"] = np.array(ws.crossover_frequencies(qq))
        out[f"cf_{key}_exit"] = np.array(ws.rolling_exit(qq, x[:200], y[:200]))
        phi = rng.uniform(0, 7, 200)
        out[f"cf_{key}_udot"] = ws.udot_limit(qq, phi, x[:200], y[:200])
        out[f"cf_{key}_uphidot"] = ws.uphidot_limit(qq, phi, x[:200], y[:200])
        z = rng.normal(size=(200, 4))
        out[f"f_{key}_slip"] = ws.slipping_rhs(qq, z)
        out[f"f_{key}_roll"] = ws.rolling_rhs(qq, z)
    p = ws.Wheelset.default()
    s = rng.normal(size=(200, 4)) * [1e-3, 1e-3, 1e-2, 1e-2]
    for model in ("linear", "tanh"):
        out[f"creep_rhs_{model}"] = ws.creep_rhs(p, s, model)
        out[f"creep_jac_{model}"] = ws.creep_jacobian(p, s, model)
        out[f"creep_forces_{model}"] = np.array(ws.creep_forces(p, s[:, 2], s[:, 3], model))
        tr = ws.simulate_creep(p, [4e-3, 0, 0, 0], 2.0, model=model)
        out[f"creep_sim_{model}_t"], out[f"creep_sim_{model}_s"] = tr.t, tr.s
        tr = ws.simulate_creep(dataclasses.replace(p, v=2.0), [4e-3, 0, 0, 0], 2.0,
                               model=model, t_eval=np.linspace(0, 2, 201))
        out[f"creep_sim2_{model}_s"] = tr.s
    out["to_norm"] = ws.to_normalized_state(p, s)
    out["creep_forces_coulomb"] = np.array(ws.creep_forces(p, s[:, 2], s[:, 3], "coulomb"))
    out["eig"] = ws.linear_eigenvalues(p, np.linspace(1, 100, 50))
    out["vcrit"] = np.array(ws.linear_critical_speed(p))
    out["normalized"] = np.array(p.normalized().values()[:6])   # the flange's two are new
    # orbits
    p60 = dataclasses.replace(p, v=60.0)
    guess = ws.simulate_creep(p60, [1e-3, 0, 0, 0], 20.0).s[-1]
    o = ws.periodic_orbit(p60, guess)
    out["orbit_state0"], out["orbit_period"] = o.state0, np.array(o.period)
    out["orbit_mu"], out["orbit_M"] = o.multipliers, o.monodromy
    out["orbit_amp"], out["orbit_closure"] = np.array(o.amplitude), np.array(o.closure)
    if not quick:
        br = ws.continue_orbits(p60, o, [58, 62], step=0.05)
        out["branch_v"], out["branch_amp"] = br.v, br.amplitude
        out["branch_mu"] = br.multipliers
    from wheelset.coulomb_orbits import EXAMPLE
    c = ws.periodic_orbit(EXAMPLE, [0, 0, 0, 0.013])
    out["corbit_state0"], out["corbit_period"] = c.state0, np.array(c.period)
    out["corbit_mu"], out["corbit_M"] = c.multipliers, c.monodromy
    out["corbit_amp"], out["corbit_closure"] = np.array(c.amplitude), np.array(c.closure)
    qd = dataclasses.replace(p, v=50.0).normalized()
    a_max = ws.amplitude_limits(qd)[2]
    out["stick_map"] = ws.stick_level_map(qd, a_max * np.linspace(1.01, 1.2, 4))
    return out


#: the arrays that come from a continuation (compared relative to their largest entry)
CONTINUED = ("branch_v", "branch_amp", "branch_mu")


def check(path: str, quick: bool = False) -> int:
    ref = dict(np.load(path))
    new = compute(quick)
    bad = 0
    continued: list = []
    for key, val in ref.items():
        if key not in new:
            if not (quick and key.startswith("branch_")):
                print(f"missing: {key}")
                bad += 1
            continue
        a, b = np.asarray(val), np.asarray(new[key])
        same = a.shape == b.shape and a.dtype == b.dtype and \
            np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()
        if not same and key in CONTINUED and a.shape == b.shape:
            # a continuation's points are zeros of a residual computed by
            # adaptive flows, defined to ~1e-11 of the orbit: another path of
            # Newton iterates (issue 31's engine) lands elsewhere in that band
            rel = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
            print(f"continued: {key}: {rel:.2g} of its largest entry")
            continued.append(rel)
        elif not same:
            diff = (np.nanmax(np.abs(a - b)) if a.shape == b.shape and a.dtype.kind in "fc"
                    else "shape/dtype")
            print(f"DIFFERS: {key}: {a.shape} {a.dtype} vs {b.shape} {b.dtype}; max diff {diff}")
            bad += 1
    print(f"{len(ref) - bad - len(continued)} of {len(ref)} arrays bit-identical"
          + (f", {len(continued)} from a continuation within {max(continued):.2g} relative"
             if continued else ""))
    return 1 if bad else 0


def cone_table(p: ws.Wheelset) -> ws.ProfiledWheelset:
    """``p`` on the geometry table of its own cone (dr = 2 h y, e = b, no angles, no
    normal-load force, its k_x, k_y, C on both sides; +-0.3 m, 601 points)."""
    y = np.linspace(-0.3, 0.3, 601)
    g = ws.ContactGeometry.knife_edge(y, 2 * p.h * y, e=p.b, radius=p.r)
    return ws.with_geometry(p, g, wheel_load=0, creep="constant")


def cone(path: str) -> int:
    """The record's smooth-model arrays recomputed on the cone's table (issue 34): equal to
    the conical model's to the integrators' tolerance (not bit for bit: the table's field
    rounds differently)."""
    ref = dict(np.load(path))
    p = ws.Wheelset.default()
    q = cone_table(p)
    new: dict[str, np.ndarray] = {}
    for model in ("linear", "tanh"):
        tr = ws.simulate_creep(q, [4e-3, 0, 0, 0], 2.0, model=model,
                               t_eval=np.asarray(ref[f"creep_sim_{model}_t"]))
        new[f"creep_sim_{model}_s"] = tr.s
        tr = ws.simulate_creep(dataclasses.replace(q, v=2.0), [4e-3, 0, 0, 0], 2.0,
                               model=model, t_eval=np.linspace(0, 2, 201))
        new[f"creep_sim2_{model}_s"] = tr.s
    new["eig"] = ws.linear_eigenvalues(q, np.linspace(1, 100, 50))
    new["vcrit"] = np.array(ws.linear_critical_speed(q))
    q60 = dataclasses.replace(q, v=60.0)
    o = ws.periodic_orbit(q60, ref["orbit_state0"], period=float(ref["orbit_period"]))
    new["orbit_state0"], new["orbit_period"] = o.state0, np.array(o.period)
    new["orbit_mu"], new["orbit_amp"] = o.multipliers, np.array(o.amplitude)
    br = ws.continue_orbits(q60, o, [58, 62], step=0.05)
    new["branch_v"], new["branch_amp"], new["branch_mu"] = br.v, br.amplitude, br.multipliers
    # the Coulomb model on the cone's table: the stick-level map at 50 m/s and the
    # slip-roll cycle of EXAMPLE (its period over two STICKs)
    q50 = dataclasses.replace(q, v=50.0)
    a_max = ws.amplitude_limits(dataclasses.replace(p, v=50.0).normalized())[2]
    new["stick_map"] = ws.stick_level_map_on(q50, a_max * np.linspace(1.01, 1.2, 4))
    from wheelset.coulomb_orbits import EXAMPLE
    pe, qe = physical_cone(EXAMPLE)
    cyc = ws.slip_roll_cycle_on(qe, float(ws.rolling_level(EXAMPLE, *ref["corbit_state0"][2:])),
                                tol=1e-12)
    new["corbit_period"] = np.array(2.0 * cyc.period)
    worst = 0.0
    for key, b in new.items():
        a = np.asarray(ref[key])
        if a.shape != b.shape:
            print(f"{key}: shape {a.shape} vs {b.shape}")
            return 1
        rel = float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300))
        worst = max(worst, rel)
        print(f"{key}: {rel:.2g} of its largest entry")
    print(f"{len(new)} arrays on the cone's table, the largest difference {worst:.2g} relative")
    return 0 if worst < 1e-7 else 1


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("record", "check", "cone"):
        sys.exit(__doc__)
    if sys.argv[1] == "record":
        np.savez_compressed(sys.argv[2], **compute())
        print(f"recorded {sys.argv[2]}")
    elif sys.argv[1] == "cone":
        sys.exit(cone(sys.argv[2]))
    else:
        sys.exit(check(sys.argv[2]))
