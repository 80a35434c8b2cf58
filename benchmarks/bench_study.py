"""outcome_map: trajectories per second serially, on 2 processes, on a 2-worker dask cluster.

    python benchmarks/bench_study.py [--speeds N] [--amplitudes M] [--repeat R]

The default is 80 speeds x 50 amplitudes: 4000 one-second trajectories.  Each
speed is M trajectories through simulate_many; sweep groups the speeds into
about four tasks per worker, interleaved (task k holds speeds k, k + m, ...)
so that their costs match.  The machine's speed drifts by tens of per cent
over minutes, so the three ways run in turn, R rounds, and each speed-up is
against the serial time of its own round (median and range printed).
Dask runs twice: a default LocalCluster, and one whose workers' statistical
profiler (distributed.worker.profile, a stack sample every 10 ms) is off.  In
one experiment the same tasks took 12-20% more CPU time inside default
workers than with the profiler off; a second one, minutes later, did not
reproduce it (the machine's own drift was larger).  The
workers are started before the rounds (start-up, printed apart, is not
included: it is paid once a session).  The overhead is the time beyond half
the serial time, per task.
"""
from __future__ import annotations

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import wheelset as ws


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=80)
    parser.add_argument("--amplitudes", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    p = ws.Wheelset.default()
    speeds = np.linspace(10, 60, args.speeds)
    amps = np.linspace(0.2, 2.0, args.amplitudes) * 0.07
    n = len(speeds) * len(amps)
    run = lambda ex: ws.study.outcome_map(p, speeds, amps, 1.0, executor=ex, progress=False)

    def timed(ex):
        t0 = time.perf_counter()
        out = run(ex)
        return time.perf_counter() - t0, out

    import dask
    import distributed

    t0 = time.perf_counter()
    pool = ProcessPoolExecutor(2)
    timed(pool)   # the workers start with the first run
    t1 = time.perf_counter()
    clusters, executors = [], {}
    for name, config in (("dask, 2 workers", {}),
                         ("dask, no profiler", {"distributed.worker.profile.enabled": False})):
        with dask.config.set(config):   # the workers take the config they start with
            cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                               processes=True, dashboard_address=None)
        client = distributed.Client(cluster, set_as_default=False)
        clusters += [client, cluster]
        executors[name] = client.get_executor(pure=False)   # no reuse of identical tasks
        timed(executors[name])
    start_pool, start_dask = t1 - t0, (time.perf_counter() - t1) / 2
    tasks = math.ceil(len(speeds) / math.ceil(len(speeds) / 8))   # sweep's default, 2 workers
    print(f"{n} trajectories of 1 s ({len(speeds)} speeds of {len(amps)} amplitudes, "
          f"{tasks} tasks on 2 workers); {args.repeat} rounds of serial, 2 processes, dask, "
          f"each ratio against the serial time of its own round; start-up not included "
          f"(process pool {start_pool:.1f} s, a dask cluster {start_dask:.1f} s, each with its "
          f"first run)")
    times: dict = {"serial": [], "2 processes": [], **{name: [] for name in executors}}
    try:
        for _ in range(args.repeat):
            t_s, ref = timed(None)
            times["serial"].append(t_s)
            for name, ex in (("2 processes", pool), *executors.items()):
                t, ds = timed(ex)
                assert ds.identical(ref), name
                times[name].append(t)
    finally:
        for c in clusters:
            c.close()
        pool.shutdown()
    serial = np.array(times["serial"])
    print(f"serial           median {np.median(serial):6.2f} s  "
          f"({serial.min():.2f}-{serial.max():.2f})  {n / np.median(serial):7.0f} trajectories/s")
    for name in ("2 processes", *executors):
        t = np.array(times[name])
        ratio = serial / t
        over = (np.median(t) - np.median(serial) / 2) / tasks * 1e3
        print(f"{name:16s} median {np.median(t):6.2f} s  ({t.min():.2f}-{t.max():.2f})  "
              f"speed-up median {np.median(ratio):.2f}x (rounds {ratio.min():.2f}-"
              f"{ratio.max():.2f}x, best times {serial.min() / t.min():.2f}x)  overhead/task "
              f"{over:+.1f} ms (target >= 1.8x)")


if __name__ == "__main__":
    main()
