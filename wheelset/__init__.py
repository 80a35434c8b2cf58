"""wheelset: nonsmooth dynamics of a railway wheelset with Coulomb friction.

The model is Antali & Stepan's poster "Oscillations of railway wheelsets with
discontinuous model of the contact forces"; equation numbers in docstrings
are the poster's.  The numerics live in a C core (``wheelset._core``).
"""
from importlib import metadata as _metadata

from .params import Normalized, Wheelset
from .analysis import (amplitude_limits, crossover_frequencies, flange_friction_limit, regime,
                       rolling_exit, rolling_level, slip_ellipse, slip_function, slip_gradient,
                       udot_limit, uphidot_limit)
from .directions import LimitDirections, limit_directions, repelling_direction
from .fields import (creep_forces, creep_rhs, rolling_rhs, slipping_rhs, to_normalized_state,
                     to_physical_state)
from .simulate import (Batch, CreepTrajectory, EventKind, Mode, SimulationError, Trajectory,
                       coulomb_limit, simulate, simulate_creep, simulate_many)
from .stability import (HopfPoint, creep_jacobian, hopf_point, linear_critical_speed,
                        linear_eigenvalues)
from .orbits import (OrbitBifurcation, OrbitBranch, OrbitError, PeriodicOrbit, continue_orbits,
                     hunting_branch, periodic_orbit)
from .coulomb_orbits import CoulombFamily, coulomb_orbit_family, stick_level_map
from .charts import FoldCurve, GrazingCurve, HopfCurve, fold_curve, grazing_curve, hopf_curve
from .longtime import lyapunov_exponents, poincare_section
from .explorer import Explorer, explore
from . import examples, profiles, study
from .profiles import Profile
from .mechanics import (HertzContact, fastsim, hertz_contact, kalker_coefficients, kalker_forces,
                        polach_force, wheelset_from_contact)
from .contact import (ConicityFunction, ContactGeometry, conicity_function, contact_geometry,
                      equivalent_conicity)
from .geometry_model import (GeometryTable, ProfiledCycle, ProfiledTrajectory, ProfiledWheelset,
                             RollingExit, RollingSlip, rolling_amplitude_limit,
                             rolling_directions, rolling_exit_on, rolling_level_on, rolling_slip, rolling_state_on,
                             simulate_coulomb, slip_roll_cycle_on, stick_level_map_on,
                             with_geometry)
from .study import bifurcation_diagram, stability_chart
from .critical import CriticalSpeed, HuntingBasin, critical_speed, hunting_basin

try:   # the version in one place: the package metadata (pyproject.toml)
    __version__ = _metadata.version("wheelset")
except _metadata.PackageNotFoundError:   # a source tree that was never installed
    __version__ = "unknown"

__all__ = [
    "Wheelset", "Normalized",
    "slip_function", "amplitude_limits", "crossover_frequencies", "regime",
    "udot_limit", "uphidot_limit", "rolling_exit", "rolling_level", "slip_gradient",
    "slip_ellipse", "flange_friction_limit",
    "LimitDirections", "limit_directions", "repelling_direction",
    "slipping_rhs", "rolling_rhs", "creep_rhs", "creep_forces", "to_normalized_state",
    "to_physical_state",
    "Mode", "EventKind", "Trajectory", "SimulationError", "simulate",
    "Batch", "simulate_many", "CreepTrajectory", "simulate_creep", "coulomb_limit",
    "creep_jacobian", "linear_eigenvalues", "linear_critical_speed", "HopfPoint", "hopf_point",
    "PeriodicOrbit", "OrbitBranch", "OrbitBifurcation", "OrbitError", "periodic_orbit",
    "continue_orbits", "hunting_branch",
    "CoulombFamily", "coulomb_orbit_family", "stick_level_map",
    "HopfCurve", "hopf_curve", "FoldCurve", "fold_curve", "GrazingCurve", "grazing_curve",
    "stability_chart", "poincare_section", "bifurcation_diagram", "lyapunov_exponents",
    "Profile", "ContactGeometry", "contact_geometry", "equivalent_conicity",
    "ConicityFunction", "conicity_function", "GeometryTable", "ProfiledWheelset", "with_geometry",
    "RollingSlip", "rolling_slip", "rolling_directions", "rolling_amplitude_limit",
    "RollingExit", "rolling_exit_on", "ProfiledTrajectory", "simulate_coulomb",
    "rolling_level_on", "rolling_state_on", "stick_level_map_on", "ProfiledCycle", "slip_roll_cycle_on",
    "HertzContact", "hertz_contact", "kalker_coefficients", "kalker_forces", "fastsim", "polach_force",
    "wheelset_from_contact", "CriticalSpeed", "critical_speed", "HuntingBasin", "hunting_basin",
    "Explorer", "explore", "examples", "study",
]
