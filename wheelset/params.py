"""Parameter sets: the physical wheelset and its normalised form (Table 2)."""
from __future__ import annotations

import math
import numbers
import dataclasses
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from . import _core


def real_number(value: Any, name: str) -> float:
    """A real number as a float: a TypeError naming ``name`` for what is not
    one (bools, complex, long double, which would be rounded silently), a
    ValueError where float would overflow.  (The one coercion of a scalar;
    :mod:`wheelset._args` uses it too.)"""
    if type(value) is float:   # the common case, without the ABC checks below
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or (
            isinstance(value, np.floating) and value.dtype.itemsize > 8):
        raise TypeError(f"{name} must be a real number (float64 or narrower), "
                        f"got {type(value).__name__}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{name} must be finite, got a number too large for float64") from None


def _coerce_fields(obj: Any) -> None:
    """Turn every field into a float, refusing what is not a real number."""
    cls = type(obj).__name__
    for f in fields(obj):
        object.__setattr__(obj, f.name, real_number(getattr(obj, f.name), f"{cls}.{f.name}"))


#: the rules of the fields that are not "finite and positive"
_RULES = {"delta": "positive (math.inf: no flange)", "k_f": "finite and >= 0",
          "alpha_f": "finite and >= 0"}


class _Validated:
    """Pickling through the constructor, so that an unpickled parameter set is
    checked like a new one (a pickle is data from elsewhere); and the one way
    to drop the flange."""

    #: The field that holds the flange's stiffness (k_f, or alpha_f normalised).
    _FLANGE_FIELD = ""

    def without_flange(self) -> Any:
        """The same parameters with no flange (``delta = inf`` and a zero
        flange stiffness), docs/model.md section 9.

        Returns
        -------
        Wheelset or Normalized
            A copy of the same type.
        """
        return dataclasses.replace(self, delta=math.inf,   # type: ignore[type-var]
                                   **{self._FLANGE_FIELD: 0.0})

    def __reduce__(self) -> tuple:
        return (type(self), self.values())   # type: ignore[attr-defined]

    def __setstate__(self, state: dict) -> None:
        # pickles written before __reduce__ (by field): set and check them
        for name, value in state.items():
            object.__setattr__(self, name, value)
        self.__post_init__()   # type: ignore[attr-defined]


@dataclass(frozen=True)
class Wheelset(_Validated):
    """Physical parameters of the wheelset, SI units (the poster's Table 1).

    All must be finite and positive, except ``delta > 0``, which may be
    ``math.inf``, and ``k_f >= 0``; a bad value raises ``ValueError`` (or
    ``TypeError`` for a non-number) naming the field.  :meth:`with_flange`
    gives the default wheelset with a published flange.

    Parameters
    ----------
    m : float
        Mass [kg].
    J : float
        Yaw moment of inertia [kg m^2].
    b : float
        Half track width (half the contact-point spacing) [m].
    r : float
        Rolling radius [m].
    h : float
        Equivalent conicity [-].
    s_y : float
        Lateral suspension stiffness [N/m].
    s_psi : float
        Yaw suspension stiffness [N m/rad].
    C : float
        Coulomb friction force per wheel, ``mu * N`` [N].
    k_x, k_y : float
        Creep coefficients (Kalker's f11, f22) [N].
    v : float
        Speed [m/s].
    delta : float
        Flange clearance [m]; ``math.inf`` (the default) means no flange.
    k_f : float
        Flange stiffness of the dead-band spring of docs/model.md section 9 [N/m],
        ``>= 0`` (default 0: no flange force).
    """

    m: float
    J: float
    b: float
    r: float
    h: float
    s_y: float
    s_psi: float
    C: float
    k_x: float
    k_y: float
    v: float
    delta: float = math.inf
    k_f: float = 0.0
    _FLANGE_FIELD = "k_f"

    def __post_init__(self) -> None:
        _coerce_fields(self)
        bad = _core.check_wheelset(self.values())
        if bad is not None:
            raise ValueError(f"Wheelset.{bad} must be {_RULES.get(bad, 'finite and positive')}, "
                             f"got {getattr(self, bad)!r}")

    @classmethod
    def default(cls) -> "Wheelset":
        """The default wheelset of docs/model.md section 8.

        Sources (figures only):

        - ``m = 1420 kg``, ``J = 751 kg m^2``: a metro trailer-car wheelset,
          Hindawi Math. Probl. Eng. 2020, art. 1584624, Table 6;
        - ``r = 0.43 m``: Huo & Dai, Shock and Vibration 2019, 2015465, Table 1;
        - ``b = 0.7465 m``: half the contact-point spacing of standard gauge
          (1.493 m);
        - ``h = 0.1``: a typical equivalent conicity;
        - ``k_x = 10.0e6 N``, ``k_y = 9.4e6 N``: Kalker's f11, f22 for the
          Cooperrider / Kaas-Petersen contact ellipse a = 6.578 mm,
          b = 3.934 mm, G = 8.08e10 Pa;
        - ``C = 21e3 N``: friction coefficient 0.3 at 70 kN wheel load;
        - ``v = 30 m/s``;
        - ``s_y = 1.0e6 N/m``, ``s_psi = 1.0e6 N m/rad``: an assumed
          effective suspension, which puts the set in the middle regime of
          the poster's Figure 4.
        """
        return cls(m=1420.0, J=751.0, b=0.7465, r=0.43, h=0.1, s_y=1.0e6,
                   s_psi=1.0e6, C=21e3, k_x=10.0e6, k_y=9.4e6, v=30.0)

    @classmethod
    def with_flange(cls) -> "Wheelset":
        """The default wheelset with flange contact (docs/model.md section 9).

        ``delta = 9.1 mm``, ``k_f = 1.823e7 N/m``: the flange clearance and
        the stiffness of the dead-band flange spring of the Cooperrider
        bogie model as used in the bifurcation studies of True and
        co-workers (True & Kaas-Petersen, 1984; Knudsen, Feldberg & True,
        1992), figures only.
        """
        return dataclasses.replace(cls.default(), delta=0.0091, k_f=1.823e7)

    def values(self) -> tuple[float, ...]:
        """The fields as a tuple, in declaration order."""
        return (self.m, self.J, self.b, self.r, self.h, self.s_y, self.s_psi,
                self.C, self.k_x, self.k_y, self.v, self.delta, self.k_f)

    @property
    def has_flange(self) -> bool:
        """Whether the flange acts anywhere: a finite clearance and ``k_f > 0``."""
        return math.isfinite(self.delta) and self.k_f > 0.0

    def normalized(self) -> "Normalized":
        """The normalised parameters of Table 2 (computed by the C core)."""
        vec = _core.normalize(np.array(self.values(), dtype=np.float64))
        return Normalized(*(float(x) for x in vec))

    def omega_per_speed(self) -> float:
        """``omega / v = sqrt(h/(b r))`` [rad/m]: omega is proportional to v."""
        return self.normalized().omega / self.v


@dataclass(frozen=True)
class Normalized(_Validated):
    """Normalised parameters of the Coulomb model, the poster's Table 2.

    All finite, ``omega >= 0``, ``alpha_f >= 0``, ``delta > 0`` (may be
    ``math.inf``) and the others positive; a bad value raises
    ``ValueError`` (or ``TypeError``) naming the field.

    Parameters
    ----------
    omega : float
        Kinematic angular frequency ``v sqrt(h/(b r))`` [rad/s], >= 0.
    lam : float
        Geometric factor ``sqrt(r/(h b))`` [-].
    eta : float
        Inertia factor ``m b^2 / J`` [-].
    alpha_x : float
        Yaw natural frequency ``sqrt(s_psi/J)`` [rad/s].
    alpha_y : float
        Lateral natural frequency ``sqrt(s_y/m)`` [rad/s].
    kappa : float
        Normalised friction ``2 C / m`` [m/s^2].
    delta : float
        Flange clearance [m]; ``math.inf`` (the default): no flange.
    alpha_f : float
        Flange frequency ``sqrt(k_f / m)`` [rad/s], ``>= 0`` (default 0).
    """

    omega: float
    lam: float
    eta: float
    alpha_x: float
    alpha_y: float
    kappa: float
    delta: float = math.inf
    alpha_f: float = 0.0
    _FLANGE_FIELD = "alpha_f"

    def __post_init__(self) -> None:
        _coerce_fields(self)
        bad = _core.check_normalized(self.values())
        if bad is not None:
            rule = "finite and >= 0" if bad == "omega" else _RULES.get(bad, "finite and positive")
            raise ValueError(f"Normalized.{bad} must be {rule}, got {getattr(self, bad)!r}")

    def values(self) -> tuple[float, ...]:
        """The fields as a tuple, in declaration order."""
        return (self.omega, self.lam, self.eta, self.alpha_x, self.alpha_y, self.kappa,
                self.delta, self.alpha_f)

    @property
    def has_flange(self) -> bool:
        """Whether the flange acts anywhere: a finite clearance and ``alpha_f > 0``."""
        return math.isfinite(self.delta) and self.alpha_f > 0.0


# the parameter vectors the core reads are the fields in this order (the core's WS_P_*
# and WS_Q_* indices): one check here, so that no module types an index of its own
if (tuple(f.name for f in fields(Wheelset)) != _core.PHYS_FIELDS or
        tuple(f.name for f in fields(Normalized)) != _core.NORM_FIELDS):   # pragma: no cover
    raise ImportError("wheelset: the parameter dataclasses and the C core disagree on the "
                      f"parameter layout: {_core.PHYS_FIELDS}, {_core.NORM_FIELDS}")

#: The index of each field in a Wheelset's parameter vector (Wheelset.values()).
PHYS_INDEX = {name: i for i, name in enumerate(_core.PHYS_FIELDS)}
#: The index of each field in a Normalized's parameter vector (Normalized.values()).
NORM_INDEX = {name: i for i, name in enumerate(_core.NORM_FIELDS)}

__all__ = ["Wheelset", "Normalized"]
