"""Periodic orbits of both models: :func:`periodic_orbit` chooses the method.

- The smooth creep models (``p`` a :class:`~wheelset.Wheelset`): Newton
  shooting on the section ``dy/dt = 0`` with the monodromy matrix from the
  variational equations, :func:`wheelset.creep_orbits.creep_orbit`;
  continuation in speed through folds, :func:`continue_orbits`.
- The Coulomb model (``p`` a :class:`~wheelset.Normalized`): slip-roll
  cycles as fixed points of the return map of stick levels, with saltation
  matrices, :func:`wheelset.coulomb_orbits.coulomb_orbit`.

docs/model.md section 7.  The result types are in :mod:`wheelset.orbit_types`.
"""
from __future__ import annotations

from typing import Any, Optional

from . import _args
from .coulomb_orbits import coulomb_orbit
from .creep_orbits import continue_orbits, creep_orbit, hunting_branch
from .orbit_types import OrbitBifurcation, OrbitBranch, OrbitError, PeriodicOrbit


def periodic_orbit(p: Any, s_guess: Any, *, model: Optional[str] = None,
                   period: Optional[float] = None, tol: float = 1e-10,
                   max_iter: int = 30) -> PeriodicOrbit:
    """A periodic orbit near a guess, by Newton shooting, with its Floquet multipliers.

    Smooth creep models (``p`` a :class:`~wheelset.Wheelset`, ``model``
    ``"tanh"``, the default, or ``"linear"``): ``s_guess`` is a physical state
    ``(y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s] near the orbit; see
    :func:`wheelset.creep_orbits.creep_orbit` (``period`` [s], if given, is
    the guess of the period and ``s_guess`` is taken to lie on the section).

    Coulomb model (``p`` a :class:`~wheelset.Normalized`; ``model`` must be
    omitted or ``"coulomb"``): ``s_guess`` is a normalised state ``(u_x,
    u_y, x, y)`` near a slip-roll cycle (or inside the rolling set, for a
    rolling orbit); see :func:`wheelset.coulomb_orbits.coulomb_orbit` (the
    multipliers from the slipping phases' variational equations and the
    saltation at STICK and SLIP); ``period`` is not used.

    Parameters
    ----------
    p : Wheelset or Normalized
        The model's parameters (this chooses the model).
    s_guess : array_like, shape ``(4,)``
        A state near the orbit.
    model : {"tanh", "linear", "coulomb"}, optional
        The creep law (default ``"tanh"``; ``"coulomb"`` for ``Normalized``).
    period : float, optional
        A guess of the period [s] (smooth models).
    tol : float
        Newton's tolerance on the scaled closure.
    max_iter : int
        The most Newton iterations.

    Returns
    -------
    PeriodicOrbit
        The orbit, its period and Floquet multipliers.

    Raises
    ------
    OrbitError
        Where Newton does not converge or ends on the equilibrium.

    Examples
    --------
    >>> import dataclasses
    >>> import wheelset as ws
    >>> p = dataclasses.replace(ws.Wheelset.default(), v=60.0)   # above the critical speed
    >>> orb = ws.periodic_orbit(p, [0.005, 0.0, 0.0, 0.0])
    >>> round(orb.period, 4), round(orb.amplitude * 1e3, 1), orb.stable   # s, mm
    (0.203, 136.6, True)
    """
    model = _args.model_of(p, model, geometry=True)
    if model == "coulomb":
        return coulomb_orbit(p, s_guess, tol=tol, max_iter=max_iter)
    return creep_orbit(p, s_guess, model=model, period=period, tol=tol, max_iter=max_iter)


__all__ = ["PeriodicOrbit", "OrbitBranch", "OrbitBifurcation", "OrbitError", "periodic_orbit", "continue_orbits",
           "hunting_branch"]
