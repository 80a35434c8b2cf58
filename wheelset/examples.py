"""Example parameter sets of the package, in one place.

Each is a :class:`~wheelset.Normalized` (Table 2) set chosen to show one
thing the default wheelset (:meth:`wheelset.Wheelset.default`) does not:

- :data:`REGIME_EXAMPLES`: one set for each panel of the poster's Figure 4;
- :data:`LARGE_ETA_EXAMPLE`: a large inertia factor, where four invariant
  directions reach outside the slip ellipse (12);
- :data:`SLIP_ROLL_EXAMPLE`: a regime-1 set with stable slip-roll cycles of
  the Coulomb model (the default wheelset has none).
"""
from __future__ import annotations

import math

from .params import Normalized

#: One parameter set for each of the three regimes of Figure 4.
REGIME_EXAMPLES = {
    1: Normalized(omega=1.0, lam=3.0, eta=1.5, alpha_x=3.0, alpha_y=1.0, kappa=1.0),
    2: Normalized(omega=1.0, lam=3.0, eta=1.5, alpha_x=1.6, alpha_y=1.0, kappa=1.0),
    3: Normalized(omega=1.0, lam=3.0, eta=1.5, alpha_x=1.0, alpha_y=1.5, kappa=1.0),
}

#: A set with a large eta, where four directions reach outside (12).
LARGE_ETA_EXAMPLE = Normalized(omega=1.0, lam=3.0, eta=4.0, alpha_x=2.0, alpha_y=1.5, kappa=1.0)

#: A regime-1 parameter set with stable slip-roll cycles for omega above about
#: 4.13 rad/s (found by scanning the stick-level map of random parameter sets;
#: the default wheelset has none, see :func:`wheelset.stick_level_map`).
SLIP_ROLL_EXAMPLE = Normalized(omega=6.648449201807155, lam=3.47694032254505,
                               eta=1.5314835439222663, alpha_x=9.793708086673702,
                               alpha_y=1.4913015955221907, kappa=0.40022546257124236)


def example_points(q: Normalized) -> tuple[tuple[float, float], tuple[float, float]]:
    """Two rolling points ``(x, y)`` [m] for the poster's Figure 2.

    Inside (12), where ``(P, Q) = (K/4, K/4)`` with ``K = |kappa (eta - 1)|``
    (inside the astroid: four attracting directions when ``eta != 1``), and
    outside (12), at 1.3 times the ellipse's radius in the direction 50
    degrees.
    """
    ax2 = q.alpha_x**2 - q.omega**2
    ay2 = q.alpha_y**2 - q.omega**2
    K = abs(q.kappa * (q.eta - 1.0))
    inside = (-0.25 * K / ax2, -0.25 * K / ay2)
    th = math.radians(50.0)
    outside = (1.3 * q.kappa * q.eta * math.cos(th) / abs(ax2),
               1.3 * q.kappa * math.sin(th) / abs(ay2))
    return (float(inside[0]), float(inside[1])), (float(outside[0]), float(outside[1]))


__all__ = ["REGIME_EXAMPLES", "LARGE_ETA_EXAMPLE", "SLIP_ROLL_EXAMPLE", "example_points"]
