"""Apply each of the four one-line reference leaks of issue 15 (and a C-level
one) to the binding on a scratch worktree, rebuild, and run the leak checks:
each must be caught.  Not part of CI (it rebuilds five times).

    git worktree add /tmp/mut HEAD
    python3 -m venv /tmp/mutvenv && /tmp/mutvenv/bin/pip install numpy pytest "setuptools>=77"
    cd /tmp/mut && /tmp/mutvenv/bin/python tools/leak_mutants.py

Prints, for each mutant, the leak tests that fail and what valgrind says.
"""
import os
import subprocess
import sys

SRC = "csrc/py/module_solvers.c"
MUTANTS = {
    "simulate: Py_XDECREF(teval) dropped":
        ("fail:\n    Py_XDECREF(teval);\n    ws_trajectory_free(&tr);",
         "fail:\n    ws_trajectory_free(&tr);"),
    "simulate_many: Py_XDECREF(z0s) dropped": ("    Py_XDECREF(z0s);\n", ""),
    "creep_flow: an extra Py_INCREF(Py_None)":
        ("    if ((out = PyDict_New()) == NULL) return NULL;\n    if (put_item(out, \"sT\"",
         "    Py_INCREF(Py_None);\n    if ((out = PyDict_New()) == NULL) return NULL;\n"
         "    if (put_item(out, \"sT\""),
    "simulate_many: the n_events array leaked":
        ("        PyObject *items[5] = {(PyObject *)z, (PyObject *)nev,",
         "        Py_INCREF(nev);\n        PyObject *items[5] = {(PyObject *)z, (PyObject *)nev,"),
    "simulate: the trajectory not freed (C level)":
        ("fail:\n    Py_XDECREF(teval);\n    ws_trajectory_free(&tr);",
         "fail:\n    Py_XDECREF(teval);"),
}


def main() -> None:
    py = sys.executable
    env = {**os.environ, "PYTHONPATH": os.getcwd()}
    orig = open(SRC).read()
    try:
        for name, (old, new) in MUTANTS.items():
            assert old in orig, name
            open(SRC, "w").write(orig.replace(old, new, 1))
            subprocess.run([py, "setup.py", "-q", "build_ext", "--inplace"], check=True,
                           capture_output=True)
            r = subprocess.run([py, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                                "tests/test_leaks.py"], capture_output=True, text=True, env=env)
            failed = [line.split("[", 1)[1].split("] - ")[0] for line in r.stdout.splitlines()
                      if line.startswith("FAILED")]
            v = subprocess.run(["valgrind", "--leak-check=full", "--show-leak-kinds=definite",
                                "--errors-for-leak-kinds=definite", "--error-exitcode=1",
                                "--suppressions=csrc/py/valgrind-python.supp", py,
                                "tests/valgrind_smoke.py"], capture_output=True, text=True,
                               env={**env, "PYTHONMALLOC": "malloc"})
            lost = [x for x in v.stderr.splitlines() if "definitely lost:" in x]
            print(f"{name}:\n  leak tests failing: {failed or 'none'}\n  valgrind exit "
                  f"{v.returncode}, {lost[-1].split('== ')[-1] if lost else ''}")
    finally:
        open(SRC, "w").write(orig)
        subprocess.run([py, "setup.py", "-q", "build_ext", "--inplace"], capture_output=True)


if __name__ == "__main__":
    main()
