"""numpydoc's validation of every public docstring, and the entry points' examples.

Every public function and class of ``wheelset`` and ``ws.study`` passes all
of numpydoc's checks but three that the project does not ask for (SA01 "See
Also", EX01 "Examples", ES01 "extended summary"); a class whose constructor
arguments are all named under Parameters or Attributes (the dataclasses'
fields) meets PR01.
"""
import enum
import inspect

import pytest

import wheelset as ws

# not in the sanitizer pass: reads docstrings only (and runs their examples, the same calls as the rest)
pytestmark = pytest.mark.no_sanitizer

validate = pytest.importorskip("numpydoc.validate").validate
ClassDoc = pytest.importorskip("numpydoc.docscrape").ClassDoc

NAMES = ([n for n in ws.__all__ if n not in ("examples", "study")] +
         [f"study.{n}" for n in ws.study.__all__])
NOT_ASKED = {"SA01", "EX01", "ES01"}



def _documented_fields(cls) -> bool:
    """A class's constructor arguments all named under Parameters or
    Attributes (the dataclasses document their fields as Attributes); an
    enum's constructor is Enum's own."""
    if issubclass(cls, enum.Enum):
        return True
    doc = ClassDoc(cls)
    named = {n.strip() for sec in ("Parameters", "Attributes") for item in doc[sec]
             for n in item.name.split(",")}
    return set(inspect.signature(cls).parameters) <= named


@pytest.mark.parametrize("name", NAMES)
def test_docstring_passes_numpydoc(name):
    obj = ws.study if name.startswith("study.") else ws
    obj = getattr(obj, name.split(".")[-1])
    errors = [(c, m) for c, m in validate(f"wheelset.{name}")["errors"] if c not in NOT_ASKED
              and not (c == "PR01" and inspect.isclass(obj) and _documented_fields(obj))]
    assert not errors, "\n".join(f"{c}: {m}" for c, m in errors)


def test_every_public_name_is_checked():
    assert len(NAMES) == len(set(NAMES)) > 60


#: The main entry points: each has a short Examples section, run here as doctests.
ENTRY_POINTS = ["simulate", "simulate_many", "simulate_creep", "limit_directions",
                "amplitude_limits", "periodic_orbit", "continue_orbits", "hunting_branch",
                "stability_chart", "lyapunov_exponents", "poincare_section"]


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_entry_point_examples_run(name):
    import doctest

    obj = getattr(ws, name)
    assert "Examples\n" in obj.__doc__, f"{name} has no Examples section"
    tests = doctest.DocTestFinder(recurse=False).find(obj, name, globs={})
    assert tests and tests[0].examples, name
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0 and runner.tries > 0, f"{name}: {runner.failures} failed"


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_every_parameter_entry_is_a_parameter(name):
    """numpydoc reads an unindented line under Parameters as a parameter (a
    paragraph there renders as a bold block): every entry must be one."""
    from numpydoc.docscrape import FunctionDoc

    obj = getattr(ws, name)
    sig = set(inspect.signature(obj).parameters)
    for item in FunctionDoc(obj)["Parameters"]:
        for n in item.name.split(","):
            assert n.strip().lstrip("*") in sig, f"{name}: {item.name!r} is not a parameter"
