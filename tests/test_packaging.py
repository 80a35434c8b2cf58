"""Release-shaped packaging (issue 20, item 4): one version, the licence, the
citation, the console script; the sdist and the wheel built as a release
builds them, each installed in a fresh virtual environment and run there."""
import re
import subprocess
import sys
import tarfile
from importlib import metadata
from pathlib import Path

import pytest

import wheelset as ws

ROOT = Path(__file__).resolve().parents[1]


def _pyproject_version():
    text = (ROOT / "pyproject.toml").read_text()
    return re.search(r'^version = "([^"]+)"', text, re.M).group(1)


def test_one_version():
    v = _pyproject_version()
    assert ws.__version__ == metadata.version("wheelset") == v
    cff = (ROOT / "CITATION.cff").read_text()
    assert re.findall(r'^\s*version: "([^"]+)"', cff, re.M) == [v, v]
    assert "## Unreleased" in (ROOT / "CHANGELOG.md").read_text()


def test_licence_and_citation():
    lic = (ROOT / "LICENSE").read_text()
    assert lic.startswith("BSD 3-Clause License") and "Neither the name" in lic
    assert 'license = "BSD-3-Clause"' in (ROOT / "pyproject.toml").read_text()
    cff = (ROOT / "CITATION.cff").read_text()
    assert "Antali" in cff and "Stépán" in cff and "license: BSD-3-Clause" in cff


def test_console_script():
    exe = Path(sys.executable).parent / "wheelset"
    if not exe.exists():
        pytest.skip("the console script is made by pip install")
    res = subprocess.run([str(exe), "report", "--help"], capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 0 and res.stdout.startswith("usage: wheelset report")
    bad = subprocess.run([str(exe), "report", "--speed", "-3", "--out", "/nonexistent/x"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "speed" in bad.stderr


def _fresh_venv(where, deps_from):
    """A virtual environment that sees ``deps_from``'s packages after its own
    (a .pth line: the editable install's finder there is not run), so an
    artefact installed with --no-deps is what ``import wheelset`` finds."""
    import venv

    venv.EnvBuilder(with_pip=True).create(where)
    py = where / "bin" / "python"
    site = subprocess.run([str(py), "-c",
                           "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    Path(site, "test-deps.pth").write_text(deps_from + "\n")
    return py


@pytest.mark.slow
def test_wheel_and_sdist_install_and_run(tmp_path):
    """python -m build makes the sdist (as a release builds it, isolated) and
    the wheel from it; the sdist holds what its tests need; each is installed
    in a fresh virtual environment and runs tests from the sdist (closed
    forms, fields, parameters, packaging) and the main job there."""
    pytest.importorskip("build")
    dist = tmp_path / "dist"
    res = subprocess.run([sys.executable, "-m", "build", "--outdir", str(dist), str(ROOT)],
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    (sdist,) = dist.glob("wheelset-*.tar.gz")
    (wheel,) = dist.glob("wheelset-*.whl")
    with tarfile.open(sdist) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
        tar.extractall(tmp_path / "src", filter="data")
    # the sdist holds what its tests need
    for need in ("tests/reference.py", "tests/reference_sim.py", "tests/conftest.py",
                 "tests/regression/record.py", "csrc/wheelset.h", "csrc/ws_internal.h",
                 "csrc/py/binding.h", "csrc/Makefile", "LICENSE", "CITATION.cff",
                 "CHANGELOG.md", "wheelset/_core.pyi", "wheelset/py.typed",
                 "notebooks/01_poster_results.ipynb", "benchmarks/bench_simulate.py", ".ci/run"):
        assert need in names, need
    assert not any(n.endswith((".so", ".o", ".pyc")) for n in names)
    (src,) = (tmp_path / "src").iterdir()
    deps = [p for p in sys.path if p.endswith("site-packages")][0]
    for name, artefact in (("wheel", wheel), ("sdist", sdist)):
        py = _fresh_venv(tmp_path / name, deps)
        res = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", str(artefact)],
                             capture_output=True, text=True, timeout=900)
        assert res.returncode == 0, res.stderr[-2000:]
        where = subprocess.run([str(py), "-c", "import wheelset; print(wheelset.__file__, "
                                "wheelset.__version__)"], cwd=tmp_path, capture_output=True,
                               text=True, check=True).stdout
        assert where.startswith(str(tmp_path / name)) and ws.__version__ in where
        tests = [str(src / "tests" / f) for f in ("test_closed_forms.py", "test_fields.py",
                                                  "test_params.py", "test_packaging.py")]
        res = subprocess.run([str(py), "-m", "pytest", "-q", "-p", "no:cacheprovider",
                              "-m", "not slow", *tests], cwd=tmp_path, capture_output=True,
                             text=True, timeout=900)
        assert res.returncode == 0, res.stdout[-3000:]
        out = tmp_path / f"report_{name}"
        res = subprocess.run([str(tmp_path / name / "bin" / "wheelset"), "report", "--quick",
                              "--quiet", "--out", str(out)], cwd=tmp_path, capture_output=True,
                             text=True, timeout=900)
        assert res.returncode == 0, res.stderr[-2000:]
        assert (out / "summary.json").exists() and (out / "fig4_amplitude_limits.png").exists()
