"""Vector fields of the model: eqs (6), (7) and (1)-(4).

The state is the last axis of the array (any leading shape); the result has
the shape of the broadcast input.  Computed by the C core as generalized
ufuncs with the GIL released.
"""
from __future__ import annotations

from typing import Any

from . import _core
from ._args import CREEP_MODELS, call_ufunc, creep_model, normalized_vector, wheelset_vector


def slipping_rhs(q: Any, z: Any, *, out: Any = None) -> Any:
    """Slipping dynamics with Coulomb friction, eq (6).

    ``z = (u_x, u_y, x, y)`` [m/s, m/s, m, m], shape ``(..., 4)``; returns
    ``dz/dt``.  On Sigma (``u_x = u_y = 0``) the force direction is undefined
    and the first two components are ``nan``.

    Parameters
    ----------
    q : Normalized
        The normalised parameters (Table 2).
    z : array_like, shape ``(..., 4)``
        States ``(u_x, u_y, x, y)`` [m/s, m/s, m, m].
    out : ndarray, optional
        Where to write the result (as a NumPy ufunc's ``out``).

    Returns
    -------
    ndarray, shape ``(..., 4)``
        ``dz/dt``.
    """
    return call_ufunc(_core.slipping_rhs, normalized_vector(q), [("z", z, 4)], out)


def rolling_rhs(q: Any, z: Any, *, out: Any = None) -> Any:
    """Pure-rolling dynamics, eq (7): ``(0, 0, -(omega/lam) y, lam omega x)``.

    Parameters
    ----------
    q : Normalized
        The normalised parameters (Table 2).
    z : array_like, shape ``(..., 4)``
        States ``(u_x, u_y, x, y)``; only ``x`` and ``y`` enter.
    out : ndarray, optional
        Where to write the result (as a NumPy ufunc's ``out``).

    Returns
    -------
    ndarray, shape ``(..., 4)``
        ``dz/dt``.
    """
    return call_ufunc(_core.rolling_rhs, normalized_vector(q), [("z", z, 4)], out)


def creep_rhs(p: Any, s: Any, model: str = "tanh", *, out: Any = None) -> Any:
    """Physical equations of motion (1)-(2) with a smooth creep model.

    Parameters
    ----------
    p : Wheelset
        The physical parameters.
    s : array_like, shape ``(..., 4)``
        ``(y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s].
    model : {"tanh", "linear"}
        The creep law, eq (3) or eq (4).
    out : ndarray, optional
        Where to write the result (as a NumPy ufunc's ``out``).

    Returns
    -------
    ndarray, shape ``(..., 4)``
        ``ds/dt`` [m/s, rad/s, m/s^2, rad/s^2].
    """
    return call_ufunc(_core.creep_rhs, wheelset_vector(p), [("s", s, 4)], out,
                      code=CREEP_MODELS[creep_model(model)])


def creep_forces(p: Any, u_x: Any, u_y: Any, model: str = "tanh") -> tuple[Any, Any]:
    """Creep forces ``(F_x, F_y)`` [N] per wheel at creep velocities [m/s].

    ``model``: ``"linear"`` (eq 4, ``-k u/v``), ``"tanh"`` (eq 3) or
    ``"coulomb"`` (eq 5, ``-C u_i/u``; ``nan`` at ``u = 0``, where the law is
    set-valued).  Broadcasts like a ufunc.

    Parameters
    ----------
    p : Wheelset
        The physical parameters.
    u_x, u_y : array_like
        Creep velocities [m/s]; broadcast together.
    model : {"tanh", "linear", "coulomb"}
        The creep law, eq (3), (4) or (5).

    Returns
    -------
    F_x : ndarray
        The longitudinal force [N] per wheel.
    F_y : ndarray
        The lateral force [N] per wheel.
    """
    code = CREEP_MODELS[creep_model(model, tuple(CREEP_MODELS))]
    return call_ufunc(_core.creep_forces, wheelset_vector(p), [("u_x", u_x, 0), ("u_y", u_y, 0)],
                      code=code)


def to_normalized_state(p: Any, s: Any, *, out: Any = None) -> Any:
    """Physical state to normalised state, eq (2) and Table 2.

    ``z = (b dpsi + v h/r y, dy - v psi, b psi, y)``; ``s`` has shape
    ``(..., 4)``.  Time is not rescaled.

    Parameters
    ----------
    p : Wheelset
        The physical parameters.
    s : array_like, shape ``(..., 4)``
        Physical states ``(y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s].
    out : ndarray, optional
        Where to write the result (as a NumPy ufunc's ``out``).

    Returns
    -------
    ndarray, shape ``(..., 4)``
        ``z = (u_x, u_y, x, y)`` [m/s, m/s, m, m].
    """
    return call_ufunc(_core.to_normalized_state, wheelset_vector(p), [("s", s, 4)], out)


def to_physical_state(p: Any, z: Any, *, out: Any = None) -> Any:
    """Normalised state to physical state: the inverse of eq (2) and Table 2.

    ``s = (y, x/b, u_y + v x/b, (u_x - v h/r y)/b)``
    [m, rad, m/s, rad/s] from ``z = (u_x, u_y, x, y)``; shape ``(..., 4)``.

    Parameters
    ----------
    p : Wheelset
        The physical parameters.
    z : array_like, shape ``(..., 4)``
        Normalised states ``(u_x, u_y, x, y)`` [m/s, m/s, m, m].
    out : ndarray, optional
        Where to write the result (as a NumPy ufunc's ``out``).

    Returns
    -------
    ndarray, shape ``(..., 4)``
        ``s = (y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s].
    """
    return call_ufunc(_core.to_physical_state, wheelset_vector(p), [("z", z, 4)], out)


__all__ = ["slipping_rhs", "rolling_rhs", "creep_rhs", "creep_forces", "to_normalized_state",
           "to_physical_state"]
