"""Type stub of the compiled core, wheelset._core (see csrc/module.c)."""
from typing import Optional

import numpy as np

NPHYS: int
NNORM: int

# Generalized ufuncs: the parameter vector is a core dimension, (6) for the
# normalised set of Table 2, (11) for the physical one.
slip_function: np.ufunc          # (6),(),()->()
amplitude_limits: np.ufunc       # (6),()->(),(),()
crossover_frequencies: np.ufunc  # (6)->(),()
regime: np.ufunc                 # (6)->() int8
udot_limit: np.ufunc             # (6),(),(),()->()
uphidot_limit: np.ufunc          # (6),(),(),()->()
rolling_exit: np.ufunc           # (6),(),()->(),(),()
slipping_rhs: np.ufunc           # (6),(4)->(4)
rolling_rhs: np.ufunc            # (6),(4)->(4)
creep_rhs_linear: np.ufunc       # (11),(4)->(4)
creep_rhs_tanh: np.ufunc         # (11),(4)->(4)
to_normalized_state: np.ufunc    # (11),(4)->(4)
normalize: np.ufunc              # (11)->(6)

def check_wheelset(m: float, J: float, b: float, r: float, h: float, s_y: float,
                   s_psi: float, C: float, k_x: float, k_y: float, v: float) -> Optional[str]: ...
def check_normalized(omega: float, lam: float, eta: float, alpha_x: float,
                     alpha_y: float, kappa: float) -> Optional[str]: ...
limit_directions: np.ufunc       # (6),(),()->(4),(4),(4),()  phi, udot, dphi, count
repelling_direction: np.ufunc    # (6),(),()->()
creep_jacobian_linear: np.ufunc  # (11),(4)->(4,4)
creep_forces_linear: np.ufunc    # (11),(),()->(),()
creep_forces_tanh: np.ufunc      # (11),(),()->(),()
creep_forces_coulomb: np.ufunc   # (11),(),()->(),()
creep_jacobian_tanh: np.ufunc    # (11),(4)->(4,4)

OK: int
EDOMAIN: int
ESTEP: int
EMAXSTEPS: int
EMAXEVENTS: int

def simulate(q: tuple, z0: tuple, t_end: float, t_eval: Optional[np.ndarray], rtol: float,
             atol: float, max_events: int, max_steps: int, layer: float) -> tuple: ...
def simulate_many(q: tuple, z0s: np.ndarray, t_end: float, t_eval: np.ndarray, rtol: float,
                  atol: float, max_events: int, max_steps: int, layer: float,
                  threads: int) -> tuple: ...
def simulate_creep(p: tuple, s0: tuple, t_end: float, t_eval: Optional[np.ndarray], model: int,
                   rtol: float, atol: float, max_steps: int) -> tuple: ...
def creep_flow(p: tuple, s0: list, T: float, model: int, rtol: float, atol: float,
               max_steps: int, variational: int
               ) -> tuple[np.ndarray, Optional[np.ndarray], Optional[np.ndarray], int, int]: ...
def slip_variational(q: tuple, z1: list, t_max: float, u_stop: float, rtol: float,
                     atol: float, max_steps: int
                     ) -> tuple[np.ndarray, np.ndarray, float, int, int]: ...
