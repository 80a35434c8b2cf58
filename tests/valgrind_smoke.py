"""Every entry point of the binding, on success and on its error paths,
twice each: the script valgrind runs (CI, PYTHONMALLOC=malloc, with
csrc/py/valgrind-python.supp).  Not a pytest module: under valgrind pytest's
own start-up would cost minutes."""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from test_leaks import CALLS  # noqa: E402

for name, call, exc in CALLS:
    for _ in range(2):
        try:
            call()
        except Exception as e:   # the expected error paths
            if exc is None or not isinstance(e, exc):
                raise
print(f"valgrind smoke: {len(CALLS)} entry points and error paths ran")
