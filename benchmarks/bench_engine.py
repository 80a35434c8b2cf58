"""The package against the tree before issue 31 (the continuation in Python), side by side.

The earlier tree (commit ``BASE``, or ``--base``) is checked out into a
temporary worktree and installed once into a cache folder beside this
script's (``--cache``; needs git, and pip's build isolation: the network or
a wheel cache); each case then runs in a fresh interpreter for either tree,
best of ``--repeat`` calls, and the ratio old / new is printed:

- ``continue_orbits`` of the 60 m/s hunting cycle down to its fold;
- ``stability_chart`` over the conicity h (36 values, 0.05 to 0.4), without
  and with the flange;
- ``lyapunov_exponents`` over 2000 s at 60 m/s;
- a short ``simulate_creep`` call (0.01 s, the argument handling's cost).

    python benchmarks/bench_engine.py [--repeat R] [--base COMMIT]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: the last commit before issue 31's changes
BASE = "a7795ac"

CASE = r"""
import dataclasses, json, sys, time
import numpy as np
import wheelset as ws
name, repeat = sys.argv[1], int(sys.argv[2])
p = ws.Wheelset.default()
p60 = dataclasses.replace(p, v=60.0)
if name == "continuation":
    orb = ws.periodic_orbit(p60, [5e-3, 0.0, 0.0, 0.0])
    call = lambda: ws.continue_orbits(p60, orb, [60.0, 55.0])
elif name in ("chart", "chart with flange"):
    q = p if name == "chart" else ws.Wheelset.with_flange()
    call = lambda: ws.stability_chart(q, "h", np.linspace(0.05, 0.4, 36), progress=False)
elif name == "lyapunov":
    call = lambda: ws.lyapunov_exponents(p60, [1e-3, 0.0, 0.0, 0.0], 2000.0)
else:
    call = lambda: ws.simulate_creep(p60, [1e-3, 0.0, 0.0, 0.0], 0.01)
    repeat *= 2000
best = float("inf")
for _ in range(repeat):
    t = time.perf_counter()
    call()
    best = min(best, time.perf_counter() - t)
print(json.dumps({"best": best, "file": ws.__file__}))
"""

CASES = ("continuation", "chart", "chart with flange", "lyapunov", "simulate_creep 0.01 s")


def install_base(commit: str, cache: Path) -> Path:
    """The tree at ``commit`` installed into ``cache/<commit>`` (once)."""
    target = cache / commit
    if (target / "wheelset").is_dir():
        return target
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), commit],
                       check=True, capture_output=True)
        try:
            subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                            "--target", str(target), str(tree)], check=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                           check=False, capture_output=True)
    return target


def run(case: str, repeat: int, path: Path | None) -> float:
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = str(path)
    out = subprocess.run([sys.executable, "-c", CASE, case, str(repeat)], env=env, check=True,
                         capture_output=True, text=True, cwd=tempfile.gettempdir())
    res = json.loads(out.stdout.strip().splitlines()[-1])
    where = Path(res["file"]).resolve()
    if path is not None and path.resolve() not in where.parents:
        raise RuntimeError(f"the earlier tree was not imported: {where}")
    return float(res["best"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--base", default=BASE)
    parser.add_argument("--cache", type=Path, default=ROOT / "benchmarks" / ".base")
    args = parser.parse_args()
    old = install_base(args.base, args.cache)
    print(f"{'case':<24} {'before [s]':>12} {'now [s]':>12} {'ratio':>7}")
    for case in CASES:
        t_old = run(case, args.repeat, old)
        t_new = run(case, args.repeat, None)
        unit = 1.0
        print(f"{case:<24} {t_old * unit:12.5f} {t_new * unit:12.5f} {t_old / t_new:7.2f}x")


if __name__ == "__main__":
    main()
