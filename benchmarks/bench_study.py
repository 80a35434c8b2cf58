"""outcome_map: trajectories per second serially, on 2 processes, on a 2-worker dask cluster.

    python benchmarks/bench_study.py [--speeds N] [--amplitudes M] [--repeat R]

The default is 80 speeds x 50 amplitudes: 4000 one-second trajectories.  Each
speed is M trajectories through simulate_many; sweep groups the speeds into
about four tasks per worker, interleaved (task k holds speeds k, k + m, ...)
so that their costs match.  Times are the best of R runs with the workers
already started (start-up, about a second for the process pool and a few for
dask, is not included: it is paid once a session).  The overhead is the time
beyond half the serial time, per task.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import wheelset as ws

sys.path.insert(0, os.path.dirname(__file__))
from _timing import best_time  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=80)
    parser.add_argument("--amplitudes", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    p = ws.Wheelset.default()
    speeds = np.linspace(10, 60, args.speeds)
    amps = np.linspace(0.2, 2.0, args.amplitudes) * 0.07
    n = len(speeds) * len(amps)
    run = lambda ex: ws.study.outcome_map(p, speeds, amps, 1.0, executor=ex, progress=False)
    t_serial, ref = best_time(lambda: run(None), args.repeat)
    tasks = math.ceil(len(speeds) / math.ceil(len(speeds) / 8))   # sweep's default, 2 workers
    print(f"{n} trajectories of 1 s ({len(speeds)} speeds of {len(amps)} amplitudes, "
          f"{tasks} tasks on 2 workers)")
    print(f"serial        {t_serial:7.2f} s  {n / t_serial:8.0f} trajectories/s")
    with ProcessPoolExecutor(2) as ex:
        run(ex)   # start the workers
        t_proc, ds = best_time(lambda: run(ex), args.repeat)
    assert ds.identical(ref)
    print(f"2 processes   {t_proc:7.2f} s  {n / t_proc:8.0f} trajectories/s  "
          f"speed-up {t_serial / t_proc:.2f}x  overhead/task "
          f"{(t_proc - t_serial / 2) / tasks * 1e3:+.1f} ms (target >= 1.8x)")
    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        ex = client.get_executor(pure=False)   # no reuse of identical tasks
        run(ex)
        t_dask, ds = best_time(lambda: run(ex), args.repeat)
    assert ds.identical(ref)
    print(f"dask, 2 workers {t_dask:5.2f} s  {n / t_dask:8.0f} trajectories/s  "
          f"speed-up {t_serial / t_dask:.2f}x  overhead/task "
          f"{(t_dask - t_serial / 2) / tasks * 1e3:+.1f} ms (target >= 1.8x)")


if __name__ == "__main__":
    main()
