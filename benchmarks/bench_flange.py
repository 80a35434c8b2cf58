"""The cost of flange contact (docs/model.md section 9), against peers, in one run.

For the default wheelset and the same wheelset with its flange
(``Wheelset.with_flange()``), side by side:
  1. the Coulomb simulator (``ws.simulate``) from slipping and rolling starts,
     against the tests' SciPy DOP853 event loop (tests/reference_sim.py, rtol
     1e-13, terminal events at |y| = delta with the flange) on the same start;
  2. the tanh creep model (``ws.simulate_creep``, rtol 1e-10) against
     ``solve_ivp(Radau)`` with terminal events at |y| = delta (one side's field
     at a time, tests/reference.py's ``flange_reference``, rtol 1e-10);
  3. the hunting branch (``ws.hunting_branch``) without and with the flange.
Prints the times, steps, events, the accuracy of wheelset against the peer
(largest difference of the event times) and the ratios: wheelset without a
flange against with one (the flange's cost) and against the peer.

    python benchmarks/bench_flange.py [--repeat R]
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from _peers import best_time as timed  # noqa: E402
from _peers import reference, reference_sim  # noqa: E402  (the tests' references)

flange_reference = reference.flange_reference

import wheelset as ws  # noqa: E402


def event_error(a: np.ndarray, b: list) -> float:
    """Largest difference of the event times; inf if the kinds differ."""
    if len(a) != len(b) or any(int(k) != e[1] for k, e in zip(a["kind"], b)):
        return float("inf")
    return float(max((abs(t - e[0]) for t, e in zip(a["t"], b)), default=0.0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    free, flange = ws.Wheelset.default(), ws.Wheelset.with_flange()

    print("Coulomb model (normalised time units)")
    print(f"  {'start':<26} {'flange':<7} {'wheelset':>10} {'steps':>6} {'events':>7} "
          f"{'DOP853 loop':>12} {'ratio':>7} {'event dt':>9}")
    qf = flange.normalized()
    a_max = float(ws.amplitude_limits(qf)[2])
    starts = [("slipping, y = 20 mm", [0.3, 0.1, 0.0, 0.02], 1.5),
              ("rolling, y = 1.3 A_max", [0.0, 0.0, 0.0, 1.3 * a_max], 1.5),
              ("slipping, small", [0.05, -0.2, 0.002, -0.006], 1.5)]
    for name, z0, T in starts:
        times, kinds = {}, {}
        for label, p in (("no", free), ("yes", flange)):
            q = p.normalized()
            t_ws, tr = timed(lambda: ws.simulate(q, z0, T), args.repeat)
            t_ref, (ev, _) = timed(lambda: reference_sim.simulate(q.values(), z0, T), 1)
            err = event_error(tr.events, ev)
            print(f"  {name:<26} {label:<7} {t_ws * 1e3:>8.3f}ms {tr.steps:>6} "
                  f"{len(tr.events):>7} {t_ref * 1e3:>10.1f}ms {t_ref / t_ws:>7.0f} {err:>9.1e}")
            times[label] = t_ws
            kinds[label] = [int(k) for k in tr.events["kind"] if k <= ws.EventKind.CROSS]
        same = " (the same transitions)" if kinds["no"] == kinds["yes"] else \
            f" (different motions: transitions {kinds['no']} and {kinds['yes']})"
        print(f"  {'':<26} time with / without the flange: x{times['yes'] / times['no']:.2f}"
              f"{same}")

    print("\ntanh creep model, physical units (s)")
    print(f"  {'start':<26} {'flange':<7} {'wheelset':>10} {'steps':>6} {'events':>7} "
          f"{'Radau+events':>12} {'ratio':>7} {'event dt':>9}")
    for name, s0, T in (("y = 20 mm at rest", [0.02, 0.0, 0.0, 0.0], 0.5),
                        ("psi = 10 mrad, dpsi/dt", [0.0, 0.01, 0.0, 0.5], 0.5)):
        for label, p in (("no", free), ("yes", flange)):
            t_ws, tr = timed(lambda: ws.simulate_creep(p, s0, T, rtol=1e-10, atol=1e-14),
                             args.repeat)
            if label == "yes":
                t_ref, (ev, _, _) = timed(lambda: flange_reference(p.values(), s0, T, "tanh",
                                                                   rtol=1e-10, atol=1e-15), 1)
                err = event_error(tr.events, ev)
                ref = f"{t_ref * 1e3:>10.1f}ms {t_ref / t_ws:>7.0f} {err:>9.1e}"
                t_with = t_ws
            else:
                ref = f"{'':>12} {'':>7} {'':>9}"
                t_without = t_ws
            print(f"  {name:<26} {label:<7} {t_ws * 1e3:>8.3f}ms {tr.steps:>6} "
                  f"{len(tr.events):>7} {ref}")
        print(f"  {'':<26} time with / without the flange: x{t_with / t_without:.2f}")

    print("\nhunting branch (tanh model), s")
    rows = {}
    for label, p in (("no", free), ("yes", flange)):
        t_br, br = timed(lambda: ws.hunting_branch(p), 1)
        rows[label] = t_br
        print(f"  flange {label:<4} {t_br:>7.2f} s  {len(br.v):>4} points, fold "
              f"{', '.join(f'{v:.6g}' for v in br.fold_v)} m/s at "
              f"{', '.join(f'{a * 1e3:.4g}' for a in br.fold_amplitude)} mm")
    print(f"  cost of the flange: x{rows['yes'] / rows['no']:.2f}")


if __name__ == "__main__":
    main()
