"""Simulation of the Coulomb model, event by event (docs/model.md section 6).

:func:`simulate` integrates the slipping dynamics (6) with explicit
Dormand-Prince pairs (5(4), and 8(5,3) at tight tolerances) and L-stable
Radau IIA steps next to Sigma, follows pure rolling (7) exactly, and locates and
classifies every transition: STICK (slipping reaches Sigma inside (12)), SLIP
(a rolling orbit reaches (12)) and CROSS (slipping reaches Sigma outside (12)
and leaves at once along the repelling direction).  All in C, with the GIL
released.
"""
from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from typing import Any, NamedTuple, Optional

import numpy as np

from . import _core
from . import _args
from .analysis import amplitude_limits
from .fields import to_normalized_state


class Mode(enum.IntEnum):
    """Mode of a sample: slipping (eq 6) or pure rolling (eq 7)."""

    SLIP = _core.MODE_SLIP
    ROLL = _core.MODE_ROLL


class EventKind(enum.IntEnum):
    """Kind of a transition, docs/model.md section 6."""

    STICK = _core.EVENT_STICK   #: slipping reaches u = 0 inside (12): rolling from there
    SLIP = _core.EVENT_SLIP     #: a rolling orbit reaches (12): slipping begins
    CROSS = _core.EVENT_CROSS   #: slipping reaches u = 0 outside (12) and leaves at once
    FLANGE_ON = _core.EVENT_FLANGE_ON     #: ``|y|`` passes the flange clearance delta outwards
    FLANGE_OFF = _core.EVENT_FLANGE_OFF   #: ``|y|`` passes delta inwards (docs/model.md section 9)
    JUMP = _core.EVENT_JUMP   #: on a contact geometry, ``y`` passes a contact jump (section 12)


#: The kinds the conical model's simulations log (:func:`simulate_many` counts them).
CONICAL_KINDS = tuple(k for k in EventKind if k != EventKind.JUMP)


#: The dtype of :attr:`Trajectory.events` (built by the binding).
EVENT_DTYPE = _core.EVENT_DTYPE


@dataclass(frozen=True)
class Trajectory:
    """A simulated trajectory of the Coulomb model.

    Attributes
    ----------
    t : ndarray (n,)
        Times [s]: ``t_eval`` if given, else the integrator's steps and every
        event; always ending at ``t_end``.
    z : ndarray (n, 4)
        States ``(u_x, u_y, x, y)`` [m/s, m/s, m, m].
    mode : ndarray (n,) of int8
        :class:`Mode` of each sample.
    events : structured ndarray
        Fields ``t``, ``kind`` (:class:`EventKind`), ``x``, ``y`` and ``phi``
        [rad]: the arrival direction for STICK and CROSS, the departure
        direction for SLIP, the creep angle for FLANGE_ON and FLANGE_OFF
        (NaN while rolling, where ``u = 0``; ``|y| = delta`` there exactly).
    steps : int
        Runge-Kutta steps taken (accepted and rejected; Dormand-Prince and,
        in the band next to Sigma, Radau IIA).
    nfev : int
        Evaluations of the slipping field (6) by the steps.
    """

    t: np.ndarray
    z: np.ndarray
    mode: np.ndarray
    events: np.ndarray
    steps: int
    nfev: int = 0

    @property
    def u(self) -> np.ndarray:
        """Creep speed ``hypot(u_x, u_y)`` [m/s]."""
        return np.hypot(self.z[:, 0], self.z[:, 1])

    def count(self, kind: EventKind) -> int:
        """Number of events of ``kind``."""
        return int(np.count_nonzero(self.events["kind"] == kind))


class SimulationError(RuntimeError):
    """A simulation that could not go on: where and when, and what was done.

    Parameters
    ----------
    message : str
        What happened.
    t : float
        Where it stopped [s].
    z : ndarray, shape ``(4,)``
        The state there.
    status : int
        The core's status code.
    trajectory : Trajectory or None
        The part computed before it stopped.
    """

    def __init__(self, message: str, t: float, z: np.ndarray, status: int,
                 trajectory: Trajectory) -> None:
        super().__init__(message)
        self.t = t
        self.z = z
        self.status = status
        self.trajectory = trajectory

    def __reduce__(self) -> tuple:
        # pickled with all its attributes, so it crosses process boundaries
        return (type(self), (self.args[0], self.t, self.z, self.status, self.trajectory))


def failure_reason(status: int) -> str:
    """The core's sentence for a failure status (``ws_status_message``)."""
    return _core.status_message(int(status))


def simulate(q: Any, z0: Any, t_end: float, *, t_eval: Any = None, rtol: float = 1e-10,
             atol: float = 1e-12, max_events: int = 100_000, max_steps: int = 10_000_000,
             layer: float = 1e-6, max_samples: int = 10_000_000, band: bool = True) -> Trajectory:
    """Simulate the Coulomb model (6)-(7) from ``z0`` over ``[0, t_end]``.

    Parameters
    ----------
    q : Normalized (or Wheelset)
    z0 : array_like (4,)
        Initial state ``(u_x, u_y, x, y)`` [m/s, m/s, m, m].  With
        ``u_x = u_y = 0`` the start is on Sigma: rolling inside (12),
        slipping outside, leaving along the repelling direction (the start is
        not an event).
    t_end : float
        Final time [s].
    t_eval : array_like, optional
        Ascending times in ``[0, t_end]`` at which to sample (dense output).
    rtol, atol : float
        Error tolerances of the steps, ``rtol`` in ``[1e-14, 1e-2]`` and
        ``atol`` at most ``1e-3``: Dormand-Prince away from Sigma (the
        8(5,3) pair above the band when ``rtol <= 1e-9`` and ``band``, else
        5(4)); Radau IIA in the band next to Sigma, whose error estimate (of
        order 3 for a method of order 5) is held to ``rtol**0.9``.
    max_events, max_steps : int
        Limits; reaching one raises :class:`SimulationError`.
    layer : float
        Width of the layer next to Sigma, relative to the velocity scale
        ``kappa / max(omega, alpha_x, alpha_y)``, in which the creep angle is
        slaved to its invariant direction (error O(layer^2)).
    band : bool
        Integrate the stiff band next to Sigma (``u`` from the layer width
        to 0.05 of the velocity scale, and wherever the Dormand-Prince steps
        are held by stability) by L-stable Radau IIA steps, which the angular
        time scale ``u / kappa`` does not limit (default).  ``False``:
        Dormand-Prince 5(4) throughout, the method of wheelset 0.1 (about 5x
        the steps at ``rtol=1e-10``); the two agree to the tolerance.

    max_samples : int
        Without ``t_eval``, the most samples kept (a sample at every step
        and event: 41 bytes each in C and as much again in the arrays
        returned, so the default 10^7 is about 0.8 GB); beyond it the
        simulation stops with :class:`SimulationError`.  With ``t_eval`` the
        samples are those asked for.

    Returns
    -------
    Trajectory

    Raises
    ------
    SimulationError
        On step-size underflow, ``max_steps``, ``max_events`` or
        ``max_samples`` (with the time and state where it stopped and the
        partial trajectory).
    KeyboardInterrupt
        On Ctrl-C (SIGINT), within about a millisecond: the C loop polls
        Python's signal handlers every 256 steps.

    Notes
    -----
    With a flange (``q.delta`` finite; docs/model.md section 9) the slipping
    field has the dead-band spring's term, and ``|y| = delta`` is a switching
    surface: every slipping step that would cross it (Dormand-Prince, the
    slaved layer, Radau in the band) is taken again to end on it (the time
    from the dense output), a FLANGE_ON or FLANGE_OFF event is recorded, and
    the integration goes on with the other side's field.  Rolling is
    kinematic, so a rolling phase's crossings come in closed form; its exit
    is the first root of (12) with the flange's ``Q`` along the orbit.

    A start whose creep speed is below a hundredth of the layer's width
    starts on Sigma, and a departure from (12) whose creep speed does not
    grow (an orbit that only touches (12)) sticks again: docs/model.md
    section 6.

    Examples
    --------
    >>> import wheelset as ws
    >>> q = ws.Wheelset.default().normalized()
    >>> tr = ws.simulate(q, [0.0, 0.0, 0.0, 0.09], 1.0)   # at rest on Sigma, outside (12)
    >>> ev = tr.events[0]
    >>> ws.EventKind(ev["kind"]).name, round(float(ev["t"]), 4)
    ('STICK', 0.1174)
    >>> ws.Mode(tr.mode[-1]).name, float(tr.t[-1])
    ('ROLL', 1.0)
    """
    qv = _args.normalized_vector(q)
    z = _args.state(z0)
    t_end, te = _args.times(t_end, t_eval)
    opts = _args.sim_options(rtol, atol, max_events, max_steps, layer, band)
    max_samples = _args.positive_int(max_samples, "max_samples")
    r = _core.simulate(qv, z, t_end, te, *opts, max_samples, -1.0)
    traj = Trajectory(t=r["t"], z=r["z"], mode=r["mode"], events=r["events"],
                      steps=r["steps"], nfev=r["nfev"])
    if r["status"] != _core.OK:
        fail_t, fail_z = r["fail_t"], np.array(r["fail_z"])
        raise SimulationError(
            f"simulation stopped at t = {fail_t:.17g} s, z = {list(r['fail_z'])}: "
            f"{failure_reason(r['status'])}", fail_t, fail_z, r["status"], traj)
    return traj


#: The dtype of :attr:`CreepTrajectory.events`: time ``t`` [s], ``kind``
#: (:class:`EventKind`) and the state ``s`` (4,) there [m, rad, m/s, rad/s].
CREEP_EVENT_DTYPE = np.dtype([("t", "<f8"), ("kind", "i1"), ("s", "<f8", (4,))])


def _empty_creep_events() -> np.ndarray:
    return np.zeros(0, dtype=CREEP_EVENT_DTYPE)


@dataclass(frozen=True)
class CreepTrajectory:
    """A trajectory of a smooth creep model, physical units.

    Attributes
    ----------
    t : ndarray (n,)
        Times [s].
    s : ndarray (n, 4)
        States ``(y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s].
    steps : int
        Steps taken (accepted and rejected).
    events : structured ndarray (:data:`CREEP_EVENT_DTYPE`)
        Where ``|y|`` passes the flange clearance: ``FLANGE_ON`` outwards,
        ``FLANGE_OFF`` inwards (docs/model.md section 9); empty without a flange.
    """

    t: np.ndarray
    s: np.ndarray
    steps: int
    events: np.ndarray = dataclasses.field(default_factory=_empty_creep_events)

    def count(self, kind: "EventKind") -> int:
        """Number of events of ``kind``."""
        return int(np.count_nonzero(self.events["kind"] == kind))


def simulate_creep(p: Any, s0: Any, t_end: float, *, model: str = "tanh", t_eval: Any = None,
                   rtol: float = 1e-8, atol: float = 1e-12,
                   max_steps: int = 1_000_000) -> CreepTrajectory:
    """Simulate eqs (1)-(3) (tanh creep) or (1), (2), (4) (linear creep) in SI units.

    Realistic creep coefficients make the system stiff, so the integrator is
    implicit: the linearly implicit Euler method with the analytic Jacobian,
    extrapolated to order 8 (SEULEX-type), in C with the GIL released;
    samples between steps come from its dense output (error O(h^8), built from
    the damped internal stages, so stiff components are not amplified).

    With a flange (``p.delta`` finite; docs/model.md section 9) the dead-band
    spring acts in the lateral equation, and ``|y| = delta`` is a switching
    surface: a step that crosses it is taken again to end on it (the time
    from the dense output), the crossing is recorded in ``.events``, and
    the integration goes on with the other side's field, so the order is
    kept on both sides.

    Parameters
    ----------
    p : Wheelset
        The physical parameters.
    s0 : array_like, shape ``(4,)``
        Initial state ``(y, psi, dy/dt, dpsi/dt)`` [m, rad, m/s, rad/s].
    t_end : float
        Final time [s].
    model : {"tanh", "linear"}
        The creep law, eq (3) or eq (4).
    t_eval : array_like, optional
        Ascending sample times in ``[0, t_end]``, by dense output (they do
        not change the steps).  Without it, every step is a sample.
    rtol, atol : float
        Error tolerances (atol in the units of each component).
    max_steps : int
        Limit; reaching it raises :class:`SimulationError`.

    Returns
    -------
    CreepTrajectory
        The samples, the flange's events, the steps taken.

    Examples
    --------
    >>> import wheelset as ws
    >>> p = ws.Wheelset.default()            # 30 m/s: below the critical speed
    >>> tr = ws.simulate_creep(p, [1e-3, 0.0, 0.0, 0.0], 2.0, model="tanh")
    >>> tr.s.shape[1], float(tr.t[-1])
    (4, 2.0)
    >>> bool(abs(tr.s[-1, 0]) < 1e-3)          # the lateral motion [m] decays
    True
    """
    _args.wheelset(p, geometry=True)
    code = _args.creep_model_code(model)
    s = _args.state(s0, "s0")
    t_end, te = _args.times(t_end, t_eval)
    rtol, atol = _args.tolerances(rtol, atol)
    max_steps = _args.positive_int(max_steps, "max_steps")
    r = _core.simulate_creep(_args.core_args(p), s, t_end, te, code, rtol, atol, max_steps)
    events = np.zeros(len(r["event_t"]), dtype=CREEP_EVENT_DTYPE)
    events["t"], events["kind"], events["s"] = r["event_t"], r["event_kind"], r["event_s"]
    traj = CreepTrajectory(t=r["t"], s=r["s"], steps=r["steps"], events=events)
    if r["status"] != _core.OK:
        fail_t = r["fail_t"]
        raise SimulationError(f"simulate_creep stopped at t = {fail_t:.17g} s: "
                              f"{failure_reason(r['status'])}",
                              fail_t, r["s"][-1] if len(r["s"]) else s, r["status"], traj)
    return traj


def coulomb_limit(p: Any, factors: Any = (10, 100, 1000), *, s0: Any = None, t_end: float = 0.5,
                  samples: int = 201, model: str = "tanh") -> dict[str, np.ndarray]:
    """The tanh model converging to the Coulomb model as k_x, k_y grow at fixed C.

    Runs :func:`simulate_creep` (tanh) with the creep coefficients multiplied
    by each of ``factors`` and :func:`simulate` (Coulomb) from the same state
    (by default at rest with ``y = 1.3 A_max``, which slips at once), and
    returns ``{"factor": ..., "error": ...}``: the largest difference [m] of
    ``(x, y)`` over ``samples`` times in ``[0, t_end]``.  With Polach's laws
    (``model="polach_dry"``, ``"polach_wet"``) the limit is Coulomb friction
    falling with the slip velocity, so the error stops falling where that fall
    (``C (1 - A)(1 - exp(-B u))``) is what is left.

    Parameters
    ----------
    p : Wheelset
        The physical parameters.
    factors : sequence of float
        The multipliers of ``k_x`` and ``k_y``.
    s0 : array_like, optional
        The common start, physical state [m, rad, m/s, rad/s].
    t_end : float
        The time compared [s].
    samples : int
        The sample times in ``[0, t_end]``.
    model : str
        The smooth saturating law: ``"tanh"`` (eq 3), ``"polach_dry"`` or ``"polach_wet"``.

    Returns
    -------
    dict
        ``{"factor": ndarray, "error": ndarray}``, the error in [m].
    """
    _args.wheelset(p)
    model = _args.creep_model(model)
    if model == "linear":
        raise ValueError("model: the linear law does not saturate (it has no Coulomb limit)")
    f = _args.positive_array(factors, "factors")
    t_end = _args.positive_float(t_end, "t_end")
    samples = _args.positive_int(samples, "samples")
    q = p.normalized()
    if s0 is None:
        s0 = [1.3 * float(amplitude_limits(q)[2]), 0.0, 0.0, 0.0]
    s0 = _args.state(s0, "s0")
    te = np.linspace(0.0, float(t_end), int(samples))
    coul = simulate(q, to_normalized_state(p, s0), t_end, t_eval=te)
    errors = []
    for factor in f:
        pk = dataclasses.replace(p, k_x=p.k_x * factor, k_y=p.k_y * factor)
        tr = simulate_creep(pk, s0, t_end, model=model, t_eval=te, rtol=1e-10,
                            atol=1e-14)
        z = to_normalized_state(pk, tr.s)
        errors.append(float(np.max(np.abs(z[:, 2:] - coul.z[:, 2:]))))
    return {"factor": f, "error": np.array(errors)}


#: The largest output :func:`simulate_many` allocates [bytes]: a clear error
#: before a multi-GB allocation (raise it deliberately for bigger batches).
MAX_BATCH_BYTES = 4 * 2**30


class Batch(NamedTuple):
    """Result of :func:`simulate_many` (unpacks as a tuple).

    Attributes
    ----------
    z : ndarray, shape ``(N, len(t_eval), 4)``
        The states at ``t_eval`` (``nan`` after a failure).
    n_events : ndarray, shape ``(N,)``, int64
        The events of each trajectory.
    final_mode : ndarray, shape ``(N,)``, int8
        The mode (:class:`Mode`) at ``t_end`` (whatever the last of ``t_eval``);
        -1 where the trajectory failed before it.
    status : ndarray, shape ``(N,)``, int
        0 where the trajectory finished, else the failure code of
        :class:`SimulationError`.
    event_counts : ndarray, shape ``(N, 5)``, int64
        The events by kind, one column per :class:`EventKind` in order
        (STICK, SLIP, CROSS, FLANGE_ON, FLANGE_OFF); the rows sum to
        ``n_events``.
    """

    z: np.ndarray
    n_events: np.ndarray
    final_mode: np.ndarray
    status: np.ndarray
    event_counts: np.ndarray


def _batch_cap(n_traj: int, n_eval: int) -> None:
    """The ValueError of a batch whose samples (32 bytes each, in C and in the
    array returned) would pass MAX_BATCH_BYTES."""
    size = 32 * n_traj * n_eval
    if size > MAX_BATCH_BYTES:
        raise ValueError(f"z0s and t_eval ask for {n_traj} x {n_eval} samples "
                         f"({size / 2**30:.3g} GiB), above the cap of "
                         f"{MAX_BATCH_BYTES / 2**30:g} GiB (wheelset.simulate.MAX_BATCH_BYTES); "
                         "split the batch or sample fewer times")


def simulate_many(q: Any, z0s: Any, t_end: float, *, t_eval: Any, threads: Optional[int] = None,
                  rtol: float = 1e-10, atol: float = 1e-12, max_events: int = 100_000,
                  max_steps: int = 10_000_000, layer: float = 1e-6, band: bool = True) -> Batch:
    """Many trajectories of :func:`simulate` at once, on C threads.

    The same numbers as ``N`` calls of :func:`simulate` (each trajectory is
    computed alone; the thread count changes only the speed).  Failures do
    not raise: they are flagged per trajectory in ``status``, with ``nan``
    states after them.

    Parameters
    ----------
    q : Normalized
        The normalised parameters (Table 2).
    z0s : array_like, shape ``(N, 4)``
        Initial states ``(u_x, u_y, x, y)``.
    t_end : float
        Final time [s].
    t_eval : array_like
        Ascending sample times in ``[0, t_end]`` (required).
    threads : int, optional
        Number of threads (default: the machine's CPU count).
    rtol, atol : float
        The error tolerances, as for :func:`simulate`.
    max_events, max_steps : int
        The caps of each trajectory, as for :func:`simulate`.
    layer : float
        The slaved layer's width, as for :func:`simulate`.
    band : bool
        Radau IIA steps in the stiff band, as for :func:`simulate`.

    Returns
    -------
    Batch
        The states at ``t_eval``, event counts, final modes and statuses.

    Examples
    --------
    >>> import numpy as np
    >>> import wheelset as ws
    >>> q = ws.Wheelset.default().normalized()
    >>> b = ws.simulate_many(q, [[0, 0, 0, 0.09], [0, 0, 0, 0.01]], 1.0,
    ...                      t_eval=np.linspace(0.0, 1.0, 11))
    >>> b.z.shape
    (2, 11, 4)
    >>> [ws.Mode(m).name for m in b.final_mode], b.status.tolist()
    (['ROLL', 'ROLL'], [0, 0])
    """
    qv = _args.normalized_vector(q)
    z = _args.states(z0s, "z0s")
    if t_eval is None:
        raise TypeError("t_eval is required (the common sample times)")
    # the cap first where t_eval is an array (a broadcast view can dwarf memory)
    if isinstance(t_eval, np.ndarray):
        _batch_cap(len(z), t_eval.size)
    t_end, te = _args.times(t_end, t_eval)
    _batch_cap(len(z), len(te))
    opts = _args.sim_options(rtol, atol, max_events, max_steps, layer, band)
    threads = _args.thread_count(threads)
    r = _core.simulate_many(qv, z, t_end, te, *opts, threads)
    return Batch(r["z"], r["n_events"], r["final_mode"], r["status"], r["event_counts"])


__all__ = ["Mode", "EventKind", "Trajectory", "SimulationError", "simulate", "EVENT_DTYPE",
           "Batch", "simulate_many", "CreepTrajectory", "simulate_creep", "coulomb_limit",
           "failure_reason"]
