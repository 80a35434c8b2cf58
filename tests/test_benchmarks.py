"""The benchmarks still run, on inputs too small to time anything: nothing
else calls them, and they reach into the package by names a change can move
(bench_directions unpacked ``Normalized.values()`` into six names until the
flange gave it eight).  Their figures are read by running them in full."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


def _run(script, *args):
    done = subprocess.run([sys.executable, str(BENCH / script), *args], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


@pytest.mark.skipif(not BENCH.is_dir(), reason="no benchmarks/ beside the tests")
def test_direction_and_step_benchmarks_run():
    out = _run("bench_directions.py", "--points", "2000", "--repeat", "1")
    assert "counts agree on 100.000% of points" in out
    # the step counts are deterministic: the band's saving, issue 16's target
    fewer = re.search(r"with the band \d+: ([\d.]+)x fewer", _run("step_histogram.py"))
    assert fewer and float(fewer.group(1)) >= 3.0


@pytest.mark.slow
@pytest.mark.skipif(not BENCH.is_dir(), reason="no benchmarks/ beside the tests")
def test_study_benchmark_runs():
    pytest.importorskip("distributed")
    out = _run("bench_study.py", "--speeds", "3", "--amplitudes", "2", "--repeat", "1")
    assert "local_cluster" in out and "2 processes" in out


@pytest.mark.slow
@pytest.mark.skipif(not BENCH.is_dir(), reason="no benchmarks/ beside the tests")
def test_contact_benchmark_runs():
    out = _run("bench_contact.py", "--sample", "2", "--repeat", "1")
    assert "ratio" in out and "jumps" in out


@pytest.mark.slow
@pytest.mark.skipif(not BENCH.is_dir(), reason="no benchmarks/ beside the tests")
def test_mechanics_benchmark_runs():
    out = _run("bench_mechanics.py", "--sample", "4", "--repeat", "1")
    assert out.count("FASTSIM") == 3 and "Hertz" in out


@pytest.mark.skipif(not BENCH.is_dir(), reason="no benchmarks/ beside the tests")
def test_geometry_benchmark_runs():
    out = _run("bench_geometry.py", "--repeat", "1", "--quick")
    assert "cone's table" in out and "x" in out
