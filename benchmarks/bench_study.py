"""outcome_map: trajectories per second serially, on 2 processes, on 2-worker dask clusters.

    python benchmarks/bench_study.py [--speeds N] [--amplitudes M] [--repeat R]

The default is 80 speeds x 50 amplitudes: 4000 one-second trajectories.  Each
speed is M trajectories through simulate_many; sweep groups the speeds into
tasks of decreasing size, each spread over the speeds (12 tasks on 2
workers, from 20 speeds to 1, see ws.study.sweep's chunksize).  Three
parallel ways: a process pool, a default dask LocalCluster (2 workers of 1
thread), and ws.study.local_cluster(2) (the same with the scheduler's and
workers' periodic work slowed or off and no task held in reserve by a
worker, see ws.study.COMPUTE_BOUND_DASK).  The machine's speed drifts by
tens of per cent over seconds to minutes, so each round runs the serial
study, then the three parallel ways in a rotating order; each parallel time
is compared with the mean of the serial times before and after its round
(R + 1 serial runs).  A cluster at rest costs CPU (a default one about 0.15
of a core), taken from whatever else runs, so each cluster is started for
its own run only, before the clock starts, and closed after it; the process
pool lives throughout (at rest it costs nothing).  Start-up, printed apart,
is not included: it is paid once a session.  Also printed: the CPU time the
calling process (where a LocalCluster's scheduler runs) spends during each
parallel run, and the overhead: the time beyond half the serial time, per
task.
"""
from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import wheelset as ws


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=80)
    parser.add_argument("--amplitudes", type=int, default=50)
    parser.add_argument("--repeat", type=int, default=10)
    args = parser.parse_args()
    p = ws.Wheelset.default()
    speeds = np.linspace(10, 60, args.speeds)
    amps = np.linspace(0.2, 2.0, args.amplitudes) * 0.07
    n = len(speeds) * len(amps)

    def timed(ex):
        t0, c0 = time.perf_counter(), time.process_time()
        out = ws.study.outcome_map(p, speeds, amps, 1.0, executor=ex, progress=False)
        return time.perf_counter() - t0, time.process_time() - c0, out

    import distributed

    def default_cluster():
        return distributed.Client(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None)

    # a cluster at rest still costs CPU (its scheduler and workers' periodic
    # work), which would be taken from the other ways' runs: each cluster
    # lives only for its own run, started (and warmed up by a small study,
    # the workers' imports) before the clock starts
    starters = {"dask default": default_cluster, "local_cluster": lambda: ws.study.local_cluster(2)}
    warm = lambda ex: ws.study.outcome_map(p, speeds[:2], amps[:2], 1.0, executor=ex,
                                           progress=False)
    t0 = time.perf_counter()
    pool = ProcessPoolExecutor(2)
    warm(pool)
    startup = {"2 processes": time.perf_counter() - t0}
    names = ["2 processes", *starters]
    tasks = len(ws.study._default_chunks(len(speeds), 2))   # sweep's default
    serial: list = []
    times: dict = {name: [] for name in names}
    cpu: dict = {name: [] for name in names}
    try:
        ref = timed(None)[2]
        for r in range(args.repeat):
            t_s, _, out = timed(None)
            assert out.identical(ref)
            serial.append(t_s)
            for name in names[r % 3:] + names[:r % 3]:
                client = None
                if name in starters:
                    t0 = time.perf_counter()
                    client = starters[name]()
                    warm(client)
                    startup.setdefault(name, time.perf_counter() - t0)
                try:
                    t, c, out = timed(client or pool)
                finally:
                    if client is not None:
                        client.close()
                assert out.identical(ref), name
                times[name].append(t)
                cpu[name].append(c)
        serial.append(timed(None)[0])
    finally:
        pool.shutdown()
    print(f"{n} trajectories of 1 s ({len(speeds)} speeds of {len(amps)} amplitudes, "
          f"{tasks} tasks on 2 workers); {args.repeat} rounds; each parallel time against the "
          f"mean serial time around its round; start-up not included ("
          + ", ".join(f"{k} {v:.1f} s" for k, v in startup.items())
          + ", with a small study importing the package in the workers)")
    s = np.array(serial)
    around = (s[:-1] + s[1:]) / 2
    print(f"serial           median {np.median(s):6.2f} s  ({s.min():.2f}-{s.max():.2f})  "
          f"{n / np.median(s):7.0f} trajectories/s")
    for name in names:
        t = np.array(times[name])
        ratio = around / t
        over = (np.median(t) - np.median(s) / 2) / tasks * 1e3
        print(f"{name:16s} median {np.median(t):6.2f} s  ({t.min():.2f}-{t.max():.2f})  "
              f"speed-up median {np.median(ratio):.2f}x (rounds {ratio.min():.2f}-"
              f"{ratio.max():.2f}x, best times {s.min() / t.min():.2f}x)  overhead/task "
              f"{over:+.1f} ms, calling process CPU {np.median(cpu[name]):.2f} s "
              f"(target >= 1.8x)")


if __name__ == "__main__":
    main()
