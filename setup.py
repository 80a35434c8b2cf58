"""Build of the compiled core, wheelset._core. Metadata lives in pyproject.toml."""
import os
from concurrent.futures import ThreadPoolExecutor

import numpy
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext



def _source_lists(path="csrc/sources.mk"):
    """The C sources by group, from the one list csrc/Makefile includes too."""
    groups = {}
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), path)) as fh:
        for line in fh:
            line = line.split("#", 1)[0]
            if "=" in line:
                name, files = line.split("=", 1)
                groups[name.strip()] = files.split()
    return groups


SOURCES = _source_lists()


class ParallelBuildExt(build_ext):
    """build_ext compiling the sources of an extension on every core (the
    compiler class compiles them one after another)."""

    def build_extension(self, ext):
        serial = self.compiler.compile

        def compile_all(sources, *args, **kwargs):
            with ThreadPoolExecutor(max(1, os.cpu_count() or 1)) as pool:
                groups = list(pool.map(lambda src: serial([src], *args, **kwargs), sources))
            return [obj for group in groups for obj in group]

        self.compiler.compile = compile_all
        try:
            super().build_extension(ext)
        finally:
            del self.compiler.compile   # the class's own method again


setup(
    cmdclass={"build_ext": ParallelBuildExt},
    ext_modules=[
        Extension(
            "wheelset._core",
            sources=[f"csrc/{name}" for name in SOURCES["BINDING"] + SOURCES["CORE"]],
            depends=[f"csrc/{name}" for name in
                     SOURCES["HEADERS"] + SOURCES["BINDING_HEADERS"] + ["sources.mk"]],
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
