"""Parameter studies: the same Dataset serially, on processes and on dask."""
import pickle
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

xr = pytest.importorskip("xarray")

import wheelset as ws
from study_funcs import quadratic, several, simulate_or_fail

P = ws.Wheelset.default()
SPEEDS = np.linspace(20, 60, 5)
AMPS = np.linspace(0.5, 2.0, 6) * 0.07


def test_sweep_scalar_and_dict_results():
    ds = ws.study.sweep(quadratic, {"a": [1, 2, 3], "b": [0.5, 1.5]}, progress=False)
    assert ds["result"].dims == ("a", "b") and ds["result"].shape == (3, 2)
    a, b = np.meshgrid([1, 2, 3], [0.5, 1.5], indexing="ij")
    np.testing.assert_array_equal(ds["result"].values, a * a + 10 * b)
    ds = ws.study.sweep(several, {"a": [1.0, 2.0], "b": [3.0, 4.0, 5.0]}, progress=False)
    assert set(ds.data_vars) == {"sum", "vec", "point_status", "point_error"}
    assert ds["vec"].shape == (2, 3, 3) and (ds["point_status"] == 0).all()
    assert float(ds["vec"].sel(a=2.0, b=4.0)[2]) == 8.0


def test_sweep_executors_give_identical_datasets():
    axes = {"a": np.arange(7.0), "b": np.linspace(0, 1, 5)}
    serial = ws.study.sweep(quadratic, axes, progress=False)
    with ThreadPoolExecutor(2) as ex:
        assert ws.study.sweep(quadratic, axes, executor=ex, progress=False,
                              chunksize=3).identical(serial)
    with ProcessPoolExecutor(2) as ex:
        assert ws.study.sweep(quadratic, axes, executor=ex, progress=False).identical(serial)


def test_sweep_failure_cancels_the_tasks_not_started():
    calls = []

    def slow_or_fail(a):
        calls.append(a)
        if a == 0.0:
            raise ValueError("the first point fails")
        time.sleep(0.2)   # ample time for the caller to cancel the rest
        return a

    with ThreadPoolExecutor(1) as ex:
        with pytest.raises(ValueError, match="first point"):
            ws.study.sweep(slow_or_fail, {"a": np.arange(20.0)}, executor=ex, chunksize=1,
                           progress=False, raise_errors=True)
    # the one worker had started at most the task after the failed one
    assert calls[0] == 0.0 and len(calls) <= 2, calls


def test_dask_results_travel_as_dask_would_ship_them():
    # a dask task's results are packed in one pickle, by cloudpickle as dask
    # itself would: a class made where pickle cannot find it still travels
    pytest.importorskip("cloudpickle")

    class Local:
        def __init__(self, a):
            self.a = a

    packed = ws.study._run_chunk_packed(lambda a: {"obj": Local(a), "x": np.arange(3.0) * a},
                                        [{"a": 1.0}, {"a": 2.0}])
    (s1, e1, r1), (s2, e2, r2) = pickle.loads(packed)
    assert (s1, e1, s2, e2) == (0, "", 0, "")
    assert type(r2["obj"]).__name__ == "Local" and r2["obj"].a == 2.0
    np.testing.assert_array_equal(r2["x"], [0.0, 2.0, 4.0])


def test_sweep_bad_arguments():
    with pytest.raises(TypeError, match="func"):
        ws.study.sweep(3, {"a": [1]})
    with pytest.raises(TypeError, match="axes"):
        ws.study.sweep(quadratic, [("a", [1])])
    with pytest.raises(ValueError, match="axis 'a'"):
        ws.study.sweep(quadratic, {"a": [[1, 2]], "b": [1]})
    with pytest.raises(ValueError, match="chunksize"):
        ws.study.sweep(quadratic, {"a": [1], "b": [1]}, chunksize=0)
    with pytest.raises(TypeError, match="executor"):
        ws.study.sweep(quadratic, {"a": [1], "b": [1]}, executor="processes")

    class NotAnExecutor:   # submit returns something that is not a Future
        def submit(self, fn, *args):
            return fn(*args)

    with pytest.raises(TypeError, match="executor.submit"):
        ws.study.sweep(quadratic, {"a": [1], "b": [1]}, executor=NotAnExecutor())
    with pytest.raises(ValueError, match="n_workers"):
        ws.study.local_cluster(0)
    with pytest.raises(TypeError, match="threads_per_worker"):
        ws.study.local_cluster(1, threads_per_worker=1.5)


def test_default_chunks_shrink_and_cover_every_point_once():
    for n in (1, 2, 5, 80, 97, 1000):
        for workers in (1, 2, 3, 8):
            chunks = ws.study._default_chunks(n, workers)
            assert sorted(i for c in chunks for i in c) == list(range(n)), (n, workers)
            sizes = [len(c) for c in chunks]
            assert sizes == sorted(sizes, reverse=True) and sizes[-1] == 1
            # each round of one chunk a worker takes half of what is left
            assert sizes[0] == -(-n // (2 * workers))
    assert [len(c) for c in ws.study._default_chunks(80, 2)] == [20, 20, 10, 10, 5, 5, 3, 3,
                                                                  1, 1, 1, 1]
    # the first chunk spreads over the grid: every quarter of it holds a quarter
    first = np.array(ws.study._default_chunks(80, 2)[0])
    assert np.array_equal(np.bincount(first // 20, minlength=4), [5, 5, 5, 5])
    assert ws.study._default_chunks(5, None) == [[0], [1], [2], [3], [4]]
    # a user's chunksize: equal interleaved chunks, the same numbers
    axes = {"a": np.arange(7.0), "b": np.linspace(0, 1, 5)}
    with ThreadPoolExecutor(2) as ex:
        assert ws.study.sweep(quadratic, axes, executor=ex, progress=False).identical(
            ws.study.sweep(quadratic, axes, executor=ex, progress=False, chunksize=4))


def test_outcome_map_against_simulate_and_closed_forms():
    ds = ws.study.outcome_map(P, SPEEDS, AMPS, 1.0, progress=False)
    assert ds["final_mode"].dims == ("v", "amplitude") and ds.attrs["m"] == P.m
    for i, v in enumerate(SPEEDS):
        q = ws.Normalized(*ws.Wheelset(**{**P.__dict__, "v": v}).normalized().values())
        a_max = ws.amplitude_limits(q)[2]
        np.testing.assert_allclose(ds["A_max"].values[i], a_max, rtol=1e-15)
        for j, A in enumerate(AMPS):
            tr = ws.simulate(q, [0, 0, 0, A], 1.0)
            assert ds["slip_events"].values[i, j] == tr.count(ws.EventKind.SLIP)
            assert ds["final_mode"].values[i, j] == tr.mode[-1]
            amp = np.hypot(q.lam * tr.z[-1, 2], tr.z[-1, 3])
            np.testing.assert_allclose(ds["final_amplitude"].values[i, j], amp, rtol=1e-9)
            if A <= a_max:   # below A_max the wheelset rolls for ever (docs/model.md section 6)
                assert ds["slip_fraction"].values[i, j] == 0 and ds["final_mode"].values[i, j] == 1


@pytest.mark.no_sanitizer   # worker processes that start slowly under the sanitizers
def test_outcome_map_processes_dask_and_saving(tmp_path):
    serial = ws.study.outcome_map(P, SPEEDS, AMPS, 1.0, progress=False)
    with ProcessPoolExecutor(2) as ex:
        assert ws.study.outcome_map(P, SPEEDS, AMPS, 1.0, executor=ex,
                                    progress=False).identical(serial)
    distributed = pytest.importorskip("distributed")
    import dask

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = ws.study.outcome_map(P, SPEEDS, AMPS, 1.0, executor=client.get_executor(),
                                       progress=False)
    assert on_dask.identical(serial)
    # a Client itself: one submission of all the tasks, one gathering; the
    # local cluster starts its workers with the compute-bound settings
    with ws.study.local_cluster(2) as client:
        settings = client.run(lambda: {k: dask.config.get(k) for k in ws.study.COMPUTE_BOUND_DASK})
        assert len(settings) == 2
        assert all(got == dict(ws.study.COMPUTE_BOUND_DASK) for got in settings.values())
        # the scheduler (in this process) hands a worker its next task only when it is free
        assert client.cluster.scheduler.WORKER_SATURATION == 1.0
        assert ws.study.outcome_map(P, SPEEDS, AMPS, 1.0, executor=client,
                                    progress=True).identical(serial)
        axes = {"v": [1.0, 2.0, 3.0]}
        failed = ws.study.sweep(simulate_or_fail, axes, executor=client, progress=False)
        assert failed.identical(ws.study.sweep(simulate_or_fail, axes, progress=False))
        with pytest.raises(ws.SimulationError) as info:   # whole, from the worker
            ws.study.sweep(simulate_or_fail, {"v": [1.0, 2.0]}, executor=client,
                           progress=False, raise_errors=True)
        assert info.value.status == ws._core.EMAXSTEPS and len(info.value.trajectory.t) > 0
        # the charts and the bifurcation diagram take the client too
        chart = ws.stability_chart(P, "h", [0.1, 0.2], model="linear", executor=client,
                                   pieces=2, progress=False)
        assert chart.identical(ws.stability_chart(P, "h", [0.1, 0.2], model="linear",
                                                  pieces=2, progress=False))
        assert client.run(lambda: 1)   # the workers are still there
        cluster = client.cluster
    assert cluster.status.name == "closed"
    path = tmp_path / "map.nc"
    ws.study.save(serial, str(path))
    back = ws.study.load(str(path))
    for name in serial.data_vars:
        np.testing.assert_array_equal(back[name].values, serial[name].values)
    assert back.attrs["k_x"] == P.k_x and back.attrs["model"] == "coulomb"


def test_outcome_map_reports_failures_of_both_models():
    """A failed point is NaN with the simulator's status, for every model."""
    for model in ("coulomb", "tanh", "linear"):
        # amplitudes above A_max (about 71 mm at 30 m/s): the Coulomb model slips
        ds = ws.study.outcome_map(P, [30.0, 40.0], [0.1, 0.12], 0.5, model=model, progress=False,
                                  max_steps=3)
        assert (ds["status"] == ws._core.EMAXSTEPS).all(), model
        assert np.isnan(ds["final_amplitude"]).all(), model
        ok = ws.study.outcome_map(P, [30.0], AMPS[:2], 0.2, model=model, progress=False)
        assert (ok["status"] == 0).all() and np.isfinite(ok["final_amplitude"]).all()


def test_outcome_map_tanh_and_bad_arguments():
    ds = ws.study.outcome_map(P, [30.0], AMPS[:2], 0.2, model="tanh", progress=False)
    assert np.all(ds["final_mode"] == -1) and np.isfinite(ds["final_amplitude"]).all()
    with pytest.raises(ValueError, match="model"):
        ws.study.outcome_map(P, [30.0], AMPS, 1.0, model="cubic")
    with pytest.raises(ValueError, match="speeds"):
        ws.study.outcome_map(P, [-1.0], AMPS, 1.0)
    with pytest.raises(ValueError, match="t_end"):
        ws.study.outcome_map(P, [30.0], AMPS, 0.0)
    with pytest.raises(TypeError, match=r"\bp\b"):
        ws.study.outcome_map(P.normalized(), [30.0], AMPS, 1.0)
