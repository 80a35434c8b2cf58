"""Release-shaped packaging: one version, the licence, the
citation, the console script.  The sdist and the wheel themselves are built
and checked in CI (.ci/run, stages "release" and "sanitizers and the sdist";
.ci/check_dist.py): each is installed with its dependencies in a fresh
environment, the wheel's runs the sdist's tests and the main job, the
sdist's (built there with the sanitizers) the sanitizer selection of them
and the main job."""
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

import wheelset as ws

# not in the sanitizer pass: reads the source and the metadata
pytestmark = pytest.mark.no_sanitizer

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
