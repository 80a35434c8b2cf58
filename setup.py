"""Build of the compiled core, wheelset._core. Metadata lives in pyproject.toml."""
import numpy
from setuptools import Extension, setup

CORE_SOURCES = ["params.c", "closed_form.c", "fields.c", "directions.c",
                "directions_simd.c", "rk.c", "radau.c", "coulomb.c",
                "cycles.c", "batch.c", "creep.c", "hopf.c"]
BINDING_SOURCES = ["py/module.c", "py/module_ufuncs.c", "py/module_solvers.c"]

setup(
    ext_modules=[
        Extension(
            "wheelset._core",
            sources=[f"csrc/{name}" for name in BINDING_SOURCES + CORE_SOURCES],
            depends=["csrc/wheelset.h", "csrc/ws_internal.h", "csrc/directions.h", "csrc/dop853_tab.h", "csrc/py/binding.h"],
            include_dirs=["csrc", numpy.get_include()],
            define_macros=[("NPY_TARGET_VERSION", "NPY_1_23_API_VERSION")],
            # -ffp-contract=off: no FMA contraction, so event times are reproducible
            # across machines; -fno-math-errno: the core never reads errno.
            extra_compile_args=["-std=c11", "-Wall", "-Wextra", "-ffp-contract=off",
                                "-fno-math-errno", "-pthread"],
            extra_link_args=["-pthread"],
            libraries=["m"],
        )
    ]
)
