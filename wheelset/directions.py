"""Limit directions on the rolling set Sigma, docs/model.md section 4, eqs (9)-(11).

At a rolling point ``(x, y)`` (``u_x = u_y = 0``) a trajectory can reach or
leave Sigma only along an invariant direction ``phi``, a root of
``uphidot*(phi) = 0`` (eq 10).  It is attracting where ``udot*(phi) < 0``
(eq 11) and repelling where ``udot*(phi) > 0``; and it is stable for the
angular dynamics where ``d uphidot*/d phi < 0``, which decides whether
trajectories arrive at (or leave) Sigma along it generically.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from . import _core
from ._args import call_ufunc, normalized_vector, thread_count


@dataclass(frozen=True)
class LimitDirections:
    """Invariant directions at points of Sigma; ``S`` is the broadcast shape.

    Attributes
    ----------
    phi : ndarray, shape ``S + (4,)``
        The directions [rad] in ``[0, 2 pi)``, ascending, ``nan``-padded.
    udot : ndarray, shape ``S + (4,)``
        ``udot*`` at each direction, eq (11) [m/s^2].
    dphi : ndarray, shape ``S + (4,)``
        ``d uphidot*/d phi`` at each direction [m/s^2/rad].
    count : ndarray of int, shape ``S``
        Number of directions: 2 or 4.  0 where every direction is invariant
        (``P = Q = 0`` with ``eta = 1``, e.g. the origin) or the point is not
        finite.
    """

    phi: np.ndarray
    udot: np.ndarray
    dphi: np.ndarray
    count: np.ndarray

    @property
    def attracting(self) -> np.ndarray:
        """``udot* < 0``: trajectories along it are pulled onto Sigma."""
        return self.udot < 0

    @property
    def repelling(self) -> np.ndarray:
        """``udot* > 0``: trajectories along it are pushed off Sigma."""
        return self.udot > 0

    @property
    def angle_stable(self) -> np.ndarray:
        """``d uphidot*/d phi < 0``: the direction attracts nearby angles."""
        return self.dphi < 0

    @property
    def kind(self) -> np.ndarray:
        """Per point: 0 no directions, 1 only attracting, 2 with a repelling one."""
        rep = np.any(self.repelling, axis=-1)
        return np.where(self.count == 0, 0, np.where(rep, 2, 1)).astype(np.int8)


def limit_directions(q: Any, x: Any, y: Any, *, threads: Optional[int] = None) -> LimitDirections:
    """All invariant directions at the rolling points ``(x, y)`` [m].

    The roots of eq (10) on ``[0, 2 pi)``, computed in C through the secular
    equation ``P^2/(mu + kappa eta)^2 + Q^2/(mu + kappa)^2 = 1`` (whose roots
    ``mu`` are ``udot*`` at the directions), robust for ``P = 0``, ``Q = 0``,
    ``eta = 1``, roots next to a pole and huge or tiny coordinates.  There
    are 4 directions exactly inside the astroid
    ``|P|^(2/3) + |Q|^(2/3) < |kappa (eta - 1)|^(2/3)``, 2 elsewhere.
    With one parameter set, the core works on chunks of 64 points, four at a
    time in SIMD vectors (AVX2 where the CPU has it), the points with four
    roots gathered so that the extra root pair fills whole vectors; the
    numbers are the same to the bit as one point at a time.

    Parameters
    ----------
    q : Normalized
        The normalised parameters (Table 2).
    x, y : array_like
        Normalised yaw ``b psi`` and lateral displacement [m]; broadcast together.
    threads : int, optional
        Threads for large inputs (default: the CPU count; calls of fewer
        than 32768 points stay on one).  The numbers do not depend on it.

    Returns
    -------
    LimitDirections
        The directions at each point, with their ``udot*`` and count.

    Examples
    --------
    >>> import wheelset as ws
    >>> q = ws.Wheelset.default().normalized()
    >>> d = ws.limit_directions(q, x=0.0, y=0.06)
    >>> int(d.count), d.phi[:2].round(4).tolist()
    (2, [1.5708, 4.7124])
    >>> d.attracting[:2].tolist(), d.angle_stable[:2].tolist()
    ([True, True], [False, True])
    """
    nt = thread_count(threads)
    phi, udot, dphi, count = call_ufunc(_core.limit_directions, normalized_vector(q),
                                        [("x", x, 0), ("y", y, 0)], threads=nt)
    return LimitDirections(np.asarray(phi), np.asarray(udot), np.asarray(dphi),
                           np.asarray(count))


def repelling_direction(q: Any, x: Any, y: Any, *, out: Any = None,
                        threads: Optional[int] = None) -> Any:
    """The unique repelling direction ``f_r`` [rad, in ``[0, 2 pi)``].

    Outside the slip ellipse (12) exactly one invariant direction repels
    (docs/model.md section 4, fact 3): ``f_r = (P/(mu_r + kappa eta),
    Q/(mu_r + kappa))`` with ``mu_r > 0`` the root of the monotone secular
    equation.  On the ellipse ``mu_r = 0``; strictly inside the result is
    ``nan``.  ``threads`` as in :func:`limit_directions` (not used with
    ``out``).

    Parameters
    ----------
    q : Normalized
        The normalised parameters (Table 2).
    x, y : array_like
        Normalised yaw ``b psi`` and lateral displacement [m]; broadcast together.
    out : ndarray, optional
        Where to write the result (as a NumPy ufunc's ``out``).
    threads : int, optional
        Threads for large inputs, as for :func:`limit_directions`.

    Returns
    -------
    ndarray
        ``f_r`` [rad] at each point, ``nan`` inside the ellipse.
    """
    nt = thread_count(threads)
    return call_ufunc(_core.repelling_direction, normalized_vector(q),
                      [("x", x, 0), ("y", y, 0)], out, threads=nt)


__all__ = ["LimitDirections", "limit_directions", "repelling_direction"]
