"""What a release's artefacts must hold (issue 20, item 4), read from the files.

    python .ci/check_dist.py DIST

DIST holds the sdist and the wheel that ``python -m build`` made from it.
The sdist must carry what its tests, the C core's own tests, the notebooks,
the benchmarks, the docs and CI need, and nothing compiled; the wheel the
package with its compiled core, its stub and ``py.typed``, the licence and
the console script.  Exit 1 with the missing names, else print a summary.
"""
from __future__ import annotations

import sys
import tarfile
import zipfile
from pathlib import Path

SDIST_NEEDS = (
    "pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "LICENSE", "CITATION.cff",
    "CHANGELOG.md", "csrc/wheelset.h", "csrc/ws_internal.h", "csrc/py/binding.h",
    "csrc/Makefile", "csrc/sources.mk", "csrc/tests/test_core.c", "csrc/fuzz/fuzz_core.c", "tests/conftest.py", "tests/reference.py",
    "tests/reference_sim.py", "tests/regression/record.py", "wheelset/_core.pyi",
    "wheelset/py.typed", "notebooks/01_poster_results.ipynb", "benchmarks/bench_simulate.py",
    "docs/conf.py", ".ci/run", ".ci/check_dist.py",
)
WHEEL_NEEDS = ("wheelset/__init__.py", "wheelset/_core.pyi", "wheelset/py.typed")


def main(dist: Path) -> int:
    sdists = sorted(dist.glob("wheelset-*.tar.gz"))
    wheels = sorted(dist.glob("wheelset-*.whl"))
    if len(sdists) != 1 or len(wheels) != 1:
        print(f"check_dist: want one sdist and one wheel in {dist}, found "
              f"{[p.name for p in sdists + wheels]}")
        return 1
    problems = []
    with tarfile.open(sdists[0]) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
        binaries = sorted(m.name.split("/", 1)[1] for m in tar.getmembers()
                          if m.isfile() and tar.extractfile(m).read(4) == b"\x7fELF")
    problems += [f"sdist holds the binary {n}" for n in binaries]
    problems += [f"sdist lacks {n}" for n in SDIST_NEEDS if n not in names]
    problems += [f"sdist holds the built file {n}" for n in sorted(names)
                 if n.endswith((".so", ".o", ".pyc")) or "/_build/" in n]
    with zipfile.ZipFile(wheels[0]) as whl:
        members = set(whl.namelist())
        info = next(n.split("/")[0] for n in members if n.endswith(".dist-info/METADATA"))
        entry = whl.read(f"{info}/entry_points.txt").decode()
    problems += [f"wheel lacks {n}" for n in WHEEL_NEEDS if n not in members]
    if not any(n.startswith("wheelset/_core.") and n.endswith(".so") for n in members):
        problems.append("wheel lacks the compiled wheelset/_core")
    if f"{info}/licenses/LICENSE" not in members:
        problems.append("wheel lacks the licence")
    if "wheelset = wheelset.__main__:main" not in entry:
        problems.append("wheel lacks the console script 'wheelset'")
    tests = sorted(n for n in names if n.startswith("tests/test_") and n.endswith(".py"))
    if not tests:
        problems.append("sdist holds no tests")
    for p in problems:
        print("check_dist:", p)
    if not problems:
        print(f"check_dist: {sdists[0].name} ({len(names)} files, {len(tests)} test files), "
              f"{wheels[0].name} ({len(members)} files): ok")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(Path(sys.argv[1])))
