"""numpydoc's validation of every public docstring (issue 20, item 3).

Every public function and class of ``wheelset`` and ``ws.study`` passes all
of numpydoc's checks but three that the project does not ask for (SA01 "See
Also", EX01 "Examples", ES01 "extended summary").  The docstrings written in
prose before the documentation issue do not yet list every parameter in a
Parameters section (PR01, PR07, PR04) or have a Returns section (RT01): they
are in NOT_YET, which may only shrink; a name that passes is removed from it.
"""
import pytest

import wheelset as ws

validate = pytest.importorskip("numpydoc.validate").validate

NAMES = ([n for n in ws.__all__ if n not in ("examples", "study")] +
         [f"study.{n}" for n in ws.study.__all__])
NOT_ASKED = {"SA01", "EX01", "ES01"}

#: the checks each prose docstring still fails (to be emptied)
NOT_YET = {
    "slip_function": {'PR01', 'PR07', 'RT01'},
    "amplitude_limits": {'PR07', 'RT01'},
    "crossover_frequencies": {'PR01', 'RT01'},
    "regime": {'PR01', 'RT01'},
    "udot_limit": {'PR01', 'RT01'},
    "uphidot_limit": {'PR01', 'RT01'},
    "rolling_exit": {'PR01', 'RT01'},
    "rolling_level": {'PR01', 'RT01'},
    "slip_gradient": {'PR01', 'RT01'},
    "slip_ellipse": {'PR01', 'RT01'},
    "flange_friction_limit": {'PR01', 'RT01'},
    "LimitDirections": {'PR01'},
    "limit_directions": {'PR07', 'RT01'},
    "repelling_direction": {'PR01', 'RT01'},
    "slipping_rhs": {'PR01', 'RT01'},
    "rolling_rhs": {'PR01', 'RT01'},
    "creep_rhs": {'PR01', 'PR07'},
    "creep_forces": {'PR01', 'RT01'},
    "to_normalized_state": {'PR01', 'RT01'},
    "to_physical_state": {'PR01', 'RT01'},
    "Mode": {'PR01'},
    "EventKind": {'PR01'},
    "Trajectory": {'PR01'},
    "SimulationError": {'PR01'},
    "Batch": {'PR01'},
    "simulate_many": {'PR04', 'PR07', 'RT01'},
    "CreepTrajectory": {'PR01'},
    "simulate_creep": {'PR07', 'RT01'},
    "coulomb_limit": {'PR01', 'RT01'},
    "creep_jacobian": {'PR01', 'RT01'},
    "linear_eigenvalues": {'PR01', 'RT01'},
    "linear_critical_speed": {'PR01', 'RT01'},
    "HopfPoint": {'PR01'},
    "hopf_point": {'PR01', 'RT01'},
    "PeriodicOrbit": {'PR01'},
    "OrbitBranch": {'PR01'},
    "OrbitBifurcation": {'PR01'},
    "periodic_orbit": {'PR01', 'RT01'},
    "continue_orbits": {'PR01', 'RT01'},
    "hunting_branch": {'PR01', 'RT01'},
    "CoulombFamily": {'PR01'},
    "coulomb_orbit_family": {'PR01', 'RT01'},
    "stick_level_map": {'PR01', 'RT01'},
    "HopfCurve": {'PR01'},
    "hopf_curve": {'PR01', 'RT01'},
    "FoldCurve": {'PR01'},
    "fold_curve": {'PR01', 'RT01'},
    "GrazingCurve": {'PR01'},
    "grazing_curve": {'PR01', 'RT01'},
    "poincare_section": {'PR07'},
    "bifurcation_diagram": {'PR01', 'RT01'},
    "lyapunov_exponents": {'PR01', 'RT01'},
    "study.outcome_map": {'PR01', 'RT01'},
    "study.save": {'PR01'},
    "study.load": {'PR01', 'RT01'},
}


@pytest.mark.parametrize("name", NAMES)
def test_docstring_passes_numpydoc(name):
    errors = [(c, m) for c, m in validate(f"wheelset.{name}")["errors"] if c not in NOT_ASKED]
    allowed = NOT_YET.get(name, set())
    bad = [f"{c}: {m}" for c, m in errors if c not in allowed]
    assert not bad, "\n".join(bad)
    # the list only shrinks: what passes now must leave it
    assert {c for c, _ in errors} >= allowed, f"{name} passes {allowed - {c for c, _ in errors}}"


def test_not_yet_names_are_public():
    assert set(NOT_YET) <= set(NAMES)
