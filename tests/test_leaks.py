"""Reference and block leaks of every entry point of the binding, on success
and on each of its error paths.

Each call is made many times straight into ``wheelset._core`` (no Python
layer in between that could hide a leak behind its own temporaries); the
reference counts of the arguments and of ``None`` (not immortal before
Python 3.12) and ``sys.getallocatedblocks()`` must come back to where they
were.  A single leaked reference or array a call shows up as hundreds.
"""
import dataclasses
import gc
import sys

import numpy as np
import pytest

import wheelset as ws
from wheelset import _core

ROUNDS = 300
Q = np.array(ws.Normalized(1.5, 3.0, 1.5, 1.6, 1.0, 1.0).values())
P = np.array(ws.Wheelset.default().values())
P60 = dataclasses.replace(ws.Wheelset.default(), v=60.0)
Z0 = np.array([0.5, 0.3, 0.0, 0.96])
S0 = np.array([4e-3, 0.0, 0.0, 0.0])
TE = np.linspace(0.0, 0.5, 11)
EX = ws.examples.SLIP_ROLL_EXAMPLE
# a rolling start next to the example's slip-roll cycle (its first stick point)
_B = ws.simulate(EX, [0, 0, 0, 1.5 * float(ws.amplitude_limits(EX)[2])], 20.0).events[0]
B = (float(_B["x"]), float(_B["y"]))
# a conical wheel on circular rail heads (test_contact's), for the contact table
_CS = np.linspace(-0.07, 0.06, 14)
_CT = np.linspace(-0.06, 0.06, 601)
_EY = np.linspace(-0.01, 0.01, 21)
CONTACT = ([(_CS, -0.1 * _CS)] * 2, [(_CT, np.sqrt(0.09 - _CT**2) - 0.3)] * 2, (0.46, 0.46),
           0.75, 1.435, 1e-3, 0.0)

# a cone's geometry table (41 knots over +-0.2 m) on the default wheelset, for the geometry model
_GY = np.linspace(-0.2, 0.2, 41)
_GEO = ws.ContactGeometry.knife_edge(_GY, 0.2 * _GY, e=0.7465, radius=0.43)
PG = ws.with_geometry(ws.Wheelset.default(), _GEO, wheel_load=0, creep="constant").core_args()
GROWS = PG[-1]
# ... with a dead-band flange spring beside it (delta 20 mm, k_f 1e7 N/m)
PGF = PG[:11] + (0.02, 1e7) + PG[13:]

PF = np.array(ws.Wheelset.with_flange().values())
QF = np.array(ws.Wheelset.with_flange().normalized().values())
HQ = np.array([-0.03j, 0.015, 0.87, -0.02 + 0.49j])   # near the default's Hopf eigenvector
SIM = (1e-8, 1e-10, 1000, 100000, 1e-6, True)     # rtol, atol, max_events, max_steps, layer, band
LINEAR, TANH = _core.CREEP_LINEAR, _core.CREEP_TANH
# a hunting cycle of the default wheelset at 60 m/s (s0, T, v) and its scales
_O = ws.periodic_orbit(dataclasses.replace(ws.Wheelset.default(), v=60.0), [5e-3, 0.0, 0.0, 0.0])
X0 = np.r_[_O.state0, _O.period, 60.0]
XD = np.r_[np.max(np.abs(_O.s), axis=0), _O.period, 60.0]

# (name, call, exception or None): every entry point, then its error paths
CALLS = [
    ("simulate", lambda: _core.simulate(Q, Z0, 0.5, None, *SIM, 10**6, -1.0), None),
    ("simulate t_eval", lambda: _core.simulate(Q, Z0, 0.5, TE, *SIM, 10**6, -1.0), None),
    ("simulate failure", lambda: _core.simulate(Q, Z0, 0.5, TE, 1e-8, 1e-10, 1000, 3, 1e-6,
                                                True, 10**6, -1.0), None),
    ("simulate section", lambda: _core.simulate(Q, Z0, 0.5, None, *SIM, 10**6, 0.1), None),
    ("simulate section with t_eval", lambda: _core.simulate(Q, Z0, 0.5, TE, *SIM, 10**6, 0.1),
     ValueError),
    ("simulate bad q", lambda: _core.simulate(Q[:5], Z0, 0.5, TE, *SIM, 10**6, -1.0), ValueError),
    ("simulate q values", lambda: _core.simulate(-Q, Z0, 0.5, TE, *SIM, 10**6, -1.0), ValueError),
    ("simulate 2-D t_eval", lambda: _core.simulate(Q, Z0, 0.5, TE[None], *SIM, 10**6, -1.0),
     ValueError),
    ("simulate bad t_eval", lambda: _core.simulate(Q, Z0, 0.5, TE[::-1], *SIM, 10**6, -1.0),
     ValueError),
    ("simulate_many", lambda: _core.simulate_many(Q, Z0[None].repeat(3, 0), 0.5, TE, *SIM, 2),
     None),
    ("simulate_many bad z0s", lambda: _core.simulate_many(Q, Z0, 0.5, TE, *SIM, 2), ValueError),
    ("simulate_many 2-D t_eval", lambda: _core.simulate_many(Q, Z0[None], 0.5, TE[None], *SIM,
                                                             2), ValueError),
    ("simulate_many q values", lambda: _core.simulate_many(-Q, Z0[None], 0.5, TE, *SIM, 2),
     None),   # a per-trajectory status, not an exception
    ("simulate_creep", lambda: _core.simulate_creep(P, S0, 0.3, None, TANH, 1e-8, 1e-12, 10**5),
     None),
    ("simulate_creep t_eval", lambda: _core.simulate_creep(P, S0, 0.5, TE, LINEAR, 1e-8, 1e-12,
                                                           10**5), None),
    ("simulate_creep failure", lambda: _core.simulate_creep(P, S0, 0.5, TE, TANH, 1e-8, 1e-12,
                                                            2), None),
    ("simulate_creep bad model", lambda: _core.simulate_creep(P, S0, 0.5, TE, 7, 1e-8, 1e-12,
                                                              10), ValueError),
    ("simulate_creep 2-D t_eval", lambda: _core.simulate_creep(P, S0, 0.5, TE[None], TANH,
                                                               1e-8, 1e-12, 10), ValueError),
    ("simulate_creep p values", lambda: _core.simulate_creep(-P, S0, 0.5, TE, TANH, 1e-8, 1e-12,
                                                             10), ValueError),
    ("creep_flow 0", lambda: _core.creep_flow(P, S0, 0.05, TANH, 1e-8, 1e-12, 10**5, 0), None),
    ("creep_flow 1", lambda: _core.creep_flow(P, S0, 0.05, TANH, 1e-8, 1e-12, 10**5, 1), None),
    ("creep_flow 2", lambda: _core.creep_flow(P, S0, 0.05, TANH, 1e-8, 1e-12, 10**5, 2), None),
    ("creep_flow bad variational", lambda: _core.creep_flow(P, S0, 0.05, TANH, 1e-8, 1e-12,
                                                            10, 3), ValueError),
    ("creep_flow bad s0", lambda: _core.creep_flow(P, S0[:3], 0.05, TANH, 1e-8, 1e-12, 10, 0),
     ValueError),
    ("simulate_creep flange", lambda: _core.simulate_creep(PF, [0.02, 0, 0, 0], 0.1, TE * 0.2,
                                                           TANH, 1e-8, 1e-12, 10**5), None),
    ("simulate flange", lambda: _core.simulate(QF, [0.3, 0.1, 0.0, 0.02], 0.5, None, *SIM,
                                               10**6, -1.0), None),
    ("creep_lyapunov", lambda: _core.creep_lyapunov(P, S0, TANH, 0.01, 0.05, 1, 2, 1e-8, 1e-12,
                                                    10**5, True), None),
    ("creep_lyapunov no history", lambda: _core.creep_lyapunov(P, S0, TANH, 0.0, 0.05, 0, 2,
                                                               1e-8, 1e-12, 10**5, False), None),
    ("creep_lyapunov max_steps", lambda: _core.creep_lyapunov(P, S0, TANH, 0.0, 0.05, 0, 2, 1e-8,
                                                              1e-12, 3, True), None),
    ("creep_lyapunov bad n_average", lambda: _core.creep_lyapunov(P, S0, TANH, 0.0, 0.05, 0, 0,
                                                                  1e-8, 1e-12, 10, True),
     ValueError),
    ("creep_lyapunov coulomb", lambda: _core.creep_lyapunov(P, S0, 2, 0.0, 0.05, 0, 1, 1e-8,
                                                            1e-12, 10, True), ValueError),
    ("linear_critical_speed", lambda: _core.linear_critical_speed(P, 1e4, 1e-12), None),
    ("linear_critical_speed bad v_max", lambda: _core.linear_critical_speed(P, 0.001, 1e-12),
     ValueError),
    ("linear_critical_speed overflow", lambda: _core.linear_critical_speed(
        [1e-300, *P[1:5], 1e300, *P[6:]], 1e4, 1e-12), ValueError),
    ("linear_critical_speed bad p", lambda: _core.linear_critical_speed(P[:5], 1e4, 1e-12),
     ValueError),
    ("hopf_point", lambda: _core.hopf_point(P, TANH, 55.0, 30.0, HQ.real, HQ.imag), None),
    ("hopf_point bad q0", lambda: _core.hopf_point(P, TANH, 55.0, 30.0, [0, 0, 0], HQ.imag),
     ValueError),
    ("hopf_point bad guess", lambda: _core.hopf_point(P, TANH, -1.0, 30.0, HQ.real, HQ.imag),
     ValueError),
    ("creep_section", lambda: _core.creep_section(P, S0, 0.3, 0.0, TANH, 1e-8, 1e-12, 10**5,
                                                  100), None),
    ("creep_section flange", lambda: _core.creep_section(PF, [0.02, 0, 0, 0], 0.1, 0.0, TANH,
                                                         1e-8, 1e-12, 10**5, 100), None),
    ("creep_section bad transient", lambda: _core.creep_section(P, S0, 0.3, 0.5, TANH, 1e-8,
                                                                1e-12, 10**5, 100), ValueError),
    ("creep_section failure", lambda: _core.creep_section(P, S0, 0.5, 0.0, TANH, 1e-8, 1e-12,
                                                          3, 100), None),
    ("hopf_curve", lambda: _core.hopf_curve(P, TANH, 4, np.array([0.11, 0.12]), 55.0, 30.0,
                                            HQ.real, HQ.imag), None),
    ("hopf_curve empty", lambda: _core.hopf_curve(P, TANH, 4, np.zeros(0), 55.0, 30.0,
                                                  HQ.real, HQ.imag), None),
    ("hopf_curve bad field", lambda: _core.hopf_curve(P, TANH, 10, np.array([1.0]), 55.0, 30.0,
                                                      HQ.real, HQ.imag), ValueError),
    ("hopf_curve 2-D values", lambda: _core.hopf_curve(P, TANH, 4, np.ones((1, 1)), 55.0, 30.0,
                                                       HQ.real, HQ.imag), ValueError),
    ("hopf_curve bad start", lambda: _core.hopf_curve(P, TANH, 4, np.array([0.1]), -1.0, 30.0,
                                                      HQ.real, HQ.imag), ValueError),
    ("hopf_bautin", lambda: _core.hopf_bautin(P, TANH, 5, 1.5e6, 2.5e6,
                                              (62.0, 34.0, HQ.real, HQ.imag),
                                              (70.0, 38.0, HQ.real, HQ.imag)), None),
    ("hopf_bautin no sign change", lambda: _core.hopf_bautin(P, TANH, 4, 0.1, 0.12,
                                                             (55.0, 30.0, HQ.real, HQ.imag),
                                                             (52.0, 30.0, HQ.real, HQ.imag)),
     ValueError),
    ("slip_variational", lambda: _core.slip_variational(Q, Z0, 0.2, 0.0, 1e-8, 1e-10, 10**5),
     None),
    ("slip_variational bad z1", lambda: _core.slip_variational(Q, [0, 0, 0, 0], 0.2, 0.0, 1e-8,
                                                               1e-10, 10**5), ValueError),
    ("slip_roll_cycle", lambda: _core.slip_roll_cycle(EX.values(), *B, 1, 20.0, 1e-8, 1e-10, 16,
                                                      1e-7, 1e-8), None),
    ("slip_roll_cycle bad n", lambda: _core.slip_roll_cycle(EX.values(), *B, 0, 20.0, 1e-9,
                                                            1e-11, 16, 1e-7, 1e-8), ValueError),
    ("coulomb_orbit", lambda: _core.coulomb_orbit(EX.values(), [0.0, 0.0, *B], 1e-9, 1, 1e-7,
                                                  1e-8), None),
    ("coulomb_orbit rolling", lambda: _core.coulomb_orbit(EX.values(), [0.0, 0.0, 0.0, 1e-4],
                                                          1e-9, 1, 1e-7, 1e-8), None),
    ("coulomb_orbit bad tol", lambda: _core.coulomb_orbit(EX.values(), [0.0, 0.0, *B], 0.0, 30,
                                                          1e-7, 1e-8), ValueError),
    ("coulomb_orbit bad q", lambda: _core.coulomb_orbit(-np.array(EX.values()), [0.0, 0.0, *B],
                                                        1e-9, 30, 1e-7, 1e-8), ValueError),
    ("coulomb_family bad order", lambda: _core.coulomb_family(EX.values(), [4.5, 5.0], [0, 2], 0,
                                                              [0.0, 0.0, *B], 1e-9), ValueError),
    ("coulomb_family bad start", lambda: _core.coulomb_family(EX.values(), [4.5, 5.0], [0, 1], 2,
                                                              [0.0, 0.0, *B], 1e-9), ValueError),
    ("coulomb_family bad omega", lambda: _core.coulomb_family(EX.values(), [-4.5], [0], 0,
                                                              [0.0, 0.0, *B], 1e-9), ValueError),
    ("stick_level_map", lambda: _core.stick_level_map(EX.values(), [0.05, 0.2]), None),
    ("stick_level_map empty", lambda: _core.stick_level_map(EX.values(), np.zeros(0)), None),
    ("stick_level_map 2-D", lambda: _core.stick_level_map(EX.values(), np.ones((1, 1))),
     ValueError),
    ("stick_level_map bad q", lambda: _core.stick_level_map(-np.array(EX.values()), [0.1]),
     ValueError),
    ("simulate_creep geometry", lambda: _core.simulate_creep(PG, S0, 0.5, TE, TANH, 1e-8, 1e-10,
                                                             100000), None),
    ("simulate_creep geometry leaves it", lambda: _core.simulate_creep(
        PG, np.array([0.19, 0, 2.0, 0]), 0.5, None, TANH, 1e-8, 1e-10, 100000), None),
    ("simulate_creep bad geometry", lambda: _core.simulate_creep(
        PG[:-1] + (GROWS[:, :5],), S0, 0.5, TE, TANH, 1e-8, 1e-10, 100000), TypeError),
    ("simulate_creep geometry not increasing", lambda: _core.simulate_creep(
        PG[:-1] + (GROWS[::-1].copy(),), S0, 0.5, TE, TANH, 1e-8, 1e-10, 100000), ValueError),
    ("creep_flow geometry", lambda: _core.creep_flow(PG, S0, 0.3, TANH, 1e-9, 1e-12, 100000, 2),
     None),
    ("creep_linearised", lambda: _core.creep_linearised(PG, TANH), None),
    ("creep_linearised bad model", lambda: _core.creep_linearised(PG, 2), ValueError),
    ("geometry_spline", lambda: _core.geometry_spline(GROWS), None),
    ("geometry_spline bad shape", lambda: _core.geometry_spline(GROWS[:, :3]), ValueError),
    ("geometry_spline not increasing", lambda: _core.geometry_spline(GROWS[::-1]), ValueError),
    ("geom_sigma", lambda: _core.geom_sigma(PG, _GY[:5], _GY[:5]), None),
    ("geom_sigma lengths", lambda: _core.geom_sigma(PG, _GY[:5], _GY[:4]), ValueError),
    ("geom_amax", lambda: _core.geom_amax(PG, np.array([10.0, 30.0, -1.0])), None),
    ("geom_rolling_exit", lambda: _core.geom_rolling_exit(PG, _GY[18:21], _GY[18:21] * 0.01,
                                                          1.0, 1e-9, 1e-12), None),
    ("geom_rolling_exit off the table", lambda: _core.geom_rolling_exit(
        PG, np.array([0.5]), np.array([0.0]), 1.0, 1e-9, 1e-12), ValueError),
    ("geom_rolling_exit bad t_max", lambda: _core.geom_rolling_exit(
        PG, np.array([0.0]), np.array([0.0]), -1.0, 1e-9, 1e-12), ValueError),
    ("geom_amax no table", lambda: _core.geom_amax(P, np.array([10.0])), ValueError),
    ("geom_simulate", lambda: _core.geom_simulate(PG, [0.05, 0.0, 0.0, 0.0], 0.5, None, 1e-9,
                                                  1e-12, 1000, 10**6, 1e-6, 10**6), None),
    ("geom_simulate flange", lambda: _core.geom_simulate(PGF, [0.05, 0.0, 0.0, 0.0], 0.5, None,
                                                         1e-9, 1e-12, 1000, 10**6, 1e-6, 10**6),
     None),
    ("geom_amax flange", lambda: _core.geom_amax(PGF, np.array([10.0, 30.0])), None),
    ("geometry_spline smoothed", lambda: _core.geometry_spline(GROWS, np.full(12, 1e-16)), None),
    ("geometry_spline bad noise", lambda: _core.geometry_spline(GROWS, np.full(12, -1.0)),
     ValueError),
    ("geom_simulate t_eval", lambda: _core.geom_simulate(PG, [0.05, 0.0, 0.0, 0.0], 0.5, TE,
                                                         1e-9, 1e-12, 1000, 10**6, 1e-6,
                                                         10**6), None),
    ("geom_simulate capped", lambda: _core.geom_simulate(PG, [0.05, 0.0, 0.0, 0.0], 0.5, None,
                                                         1e-9, 1e-12, 1000, 20, 1e-6, 10**6),
     None),
    ("geom_simulate off the table", lambda: _core.geom_simulate(
        PG, [0.5, 0.0, 0.0, 0.0], 0.5, None, 1e-9, 1e-12, 1000, 10**6, 1e-6, 10**6), ValueError),
    ("geom_simulate leaves it", lambda: _core.geom_simulate(
        PG, [0.19, 0.0, 3.0, 0.0], 0.5, None, 1e-9, 1e-12, 1000, 10**6, 1e-6, 10**6), None),
    ("geom_simulate bad t_eval", lambda: _core.geom_simulate(
        PG, [0.05, 0.0, 0.0, 0.0], 0.5, np.array([0.3, 0.1]), 1e-9, 1e-12, 1000, 10**6, 1e-6,
        10**6), ValueError),
    ("geom_rolling_level", lambda: _core.geom_rolling_level(PG, _GY[18:21], _GY[18:21] * 0.01),
     None),
    ("geom_rolling_level lengths", lambda: _core.geom_rolling_level(PG, _GY[:3], _GY[:2]),
     ValueError),
    ("geom_rolling_state", lambda: _core.geom_rolling_state(PG, _GY[18:21], _GY[18:21]), None),
    ("geom_rolling_state no table", lambda: _core.geom_rolling_state(P, _GY[:2], _GY[:2]),
     ValueError),
    ("geom_stick_level_map", lambda: _core.geom_stick_level_map(PG, np.array([0.01, 0.3]), 2.0),
     None),
    ("geom_stick_level_map bad t_max", lambda: _core.geom_stick_level_map(
        PG, np.array([0.01]), -1.0), ValueError),
    ("geom_slip_roll_cycle none", lambda: _core.geom_slip_roll_cycle(PG, 0.01, 1e-9, 5, 2.0),
     None),
    ("geom_slip_roll_cycle bad level", lambda: _core.geom_slip_roll_cycle(PG, -0.01, 1e-9, 5,
                                                                          2.0), ValueError),
    ("geom_simulate no table", lambda: _core.geom_simulate(
        P, [0.05, 0.0, 0.0, 0.0], 0.5, None, 1e-9, 1e-12, 1000, 10**6, 1e-6, 10**6), ValueError),
    ("contact_table", lambda: _core.contact_table(*CONTACT, np.array([-0.001, 0.002]), 2e-3,
                                                  1e-7), None),
    ("contact_table off the rail", lambda: _core.contact_table(*CONTACT, np.array([0.3]),
                                                               2e-3, 1e-7), ValueError),
    ("contact_table bad profile", lambda: _core.contact_table(
        [(np.zeros(3), np.zeros(3))] * 2, *CONTACT[1:], np.zeros(1), 2e-3, 1e-7), ValueError),
    ("contact_table ragged", lambda: _core.contact_table(
        [(np.zeros(5), np.zeros(4))] * 2, *CONTACT[1:], np.zeros(1), 2e-3, 1e-7), ValueError),
    ("contact_table not pairs", lambda: _core.contact_table(3, *CONTACT[1:], np.zeros(1), 2e-3,
                                                            1e-7), TypeError),
    ("s1002", lambda: _core.s1002(np.linspace(-0.06, 0.05, 7)), None),
    ("s1002 bad", lambda: _core.s1002("x"), ValueError),
    ("uic60", lambda: _core.uic60(2e-4), None),
    ("uic60 bad", lambda: _core.uic60(1.0), ValueError),
    ("uic60 type", lambda: _core.uic60("x"), TypeError),
    ("hertz", lambda: _core.hertz(7e4, [1.0, 2.0], 1.5, 1.1e11), None),
    ("creep_ramp", lambda: _core.creep_ramp(P60.values(), [1e-3, 0, 0, 0], 20.0, 50.0, 0.05,
                                            1, 1e-8, 1e-12, 10**6), None),
    ("creep_ramp bad v_end", lambda: _core.creep_ramp(P60.values(), [1e-3, 0, 0, 0], 20.0,
                                                      70.0, 0.05, 1, 1e-8, 1e-12, 10**6),
     ValueError),
    ("creep_basin", lambda: _core.creep_basin(P60.values(), 1, [56.6], [1e-3], [0.2], [0.05],
                                              4, 2.0, 0.1, 1e-8, 1e-12, 10**6), None),
    ("creep_basin ragged", lambda: _core.creep_basin(P60.values(), 1, [56.6, 56.0], [1e-3],
                                                     [0.2], [0.05], 4, 2.0, 0.1, 1e-8, 1e-12,
                                                     10**6), ValueError),
    ("creep_ramp coulomb", lambda: _core.creep_ramp(P60.values(), [1e-3, 0, 0, 0], 20.0, 50.0,
                                                    0.05, 2, 1e-8, 1e-12, 10**6), ValueError),
    ("fastsim", lambda: _core.fastsim(6e-3, 5e-3, 7e4, 0.3, 8e10, 0.28, [1e-3, 1e-1], 0.0,
                                      0.5, 20, 30), None),
    ("polach", lambda: _core.polach(7e4, 6e-3, 5e-3, 8e10, 0.28, 1e-3, 0.0, 30.0, 0.55, 0.4,
                                    0.6, 1.0, 0.4), None),
    ("equivalent_conicity", lambda: _core.equivalent_conicity(
        _EY, 0.2 * _EY, 0.2 * _EY, 0.75, 0.46, [1e-3, 0.05]), None),
    ("equivalent_conicity ragged", lambda: _core.equivalent_conicity(
        _EY, 0.2 * _EY[1:], 0.2 * _EY, 0.75, 0.46, [1e-3]), ValueError),
    ("equivalent_conicity 2-D", lambda: _core.equivalent_conicity(
        _EY, 0.2 * _EY, 0.2 * _EY, 0.75, 0.46, [[1e-3]]), ValueError),
    ("equivalent_conicity bad e0", lambda: _core.equivalent_conicity(
        _EY, 0.2 * _EY, 0.2 * _EY, -0.75, 0.46, [1e-3]), ValueError),
    ("grazing_curve empty", lambda: _core.grazing_curve(EX.values(), 3, np.zeros(0), 4.2), None),
    ("grazing_curve bad field", lambda: _core.grazing_curve(EX.values(), 0, np.ones(1), 4.2),
     ValueError),
    ("grazing_curve 2-D", lambda: _core.grazing_curve(EX.values(), 3, np.ones((1, 1)), 4.2),
     ValueError),
    ("grazing_curve bad guess", lambda: _core.grazing_curve(EX.values(), 3, np.ones(1), -1.0),
     ValueError),
    ("check_wheelset", lambda: _core.check_wheelset(P), None),
    ("check_wheelset bad", lambda: _core.check_wheelset(-P), None),
    ("check_wheelset short", lambda: _core.check_wheelset(P[:3]), ValueError),
    ("check_normalized", lambda: _core.check_normalized(Q), None),
    ("check_normalized not a sequence", lambda: _core.check_normalized(3.0), TypeError),
    ("status_message", lambda: _core.status_message(5), None),
    ("ufunc", lambda: _core.limit_directions(Q, Z0, Z0, 2), None),
    ("ufunc bad shape", lambda: _core.slipping_rhs(Q, Z0[:3]), ValueError),
    # the continuation of creep cycles: its argument and start failures (the
    # full path below, a few hundred flows a call)
    ("orbit_branch bad model", lambda: _core.orbit_branch(P, X0, XD, 7, 0.05, 2, 1e-9, 55.0, 65.0,
                                                          1), ValueError),
    ("orbit_branch bad x0", lambda: _core.orbit_branch(P, X0[:5], XD, TANH, 0.05, 2, 1e-9, 55.0,
                                                       65.0, 1), ValueError),
    ("orbit_branch bad scale", lambda: _core.orbit_branch(P, X0, 0 * XD, TANH, 0.05, 2, 1e-9,
                                                          55.0, 65.0, 1), ValueError),
    ("orbit_branch bad doublings", lambda: _core.orbit_branch(P, X0, XD, TANH, 0.05, 2, 1e-9,
                                                              55.0, 65.0, 9), ValueError),
    ("orbit_branch no points", lambda: _core.orbit_branch(P, X0, XD, TANH, 0.05, 0, 1e-9, 55.0,
                                                          65.0, 1), ValueError),
    ("orbit_branch p values", lambda: _core.orbit_branch(-P, X0, XD, TANH, 0.05, 2, 1e-9, 55.0,
                                                         65.0, 1), ValueError),
    ("orbit_branch start fails", lambda: _core.orbit_branch(P, X0 * [1, 1, 1, 1, 1e-3, 1], XD,
                                                            TANH, 0.05, 2, 1e-9, 55.0, 65.0, 1),
     None),
    ("fold_march bad kind", lambda: _core.fold_march(P, TANH, 4, 7, 0.0, [0.1, 0.2], [0, 1], 0,
                                                     XD, X0 / XD, 1e-10), ValueError),
    ("fold_march bad order", lambda: _core.fold_march(P, TANH, 4, 0, 0.0, [0.1, 0.2], [0, 5], 0,
                                                      XD, X0 / XD, 1e-10), ValueError),
    ("fold_march bad start", lambda: _core.fold_march(P, TANH, 4, 0, 0.0, [0.1, 0.2], [0, 1], 2,
                                                      XD, X0 / XD, 1e-10), ValueError),
    ("fold_march speed field", lambda: _core.fold_march(P, TANH, 10, 0, 0.0, [0.1], [0], 0, XD,
                                                        X0 / XD, 1e-10), ValueError),
    ("fold_march no start", lambda: _core.fold_march(P, TANH, 4, 0, 0.0, [0.1], [0], 0, XD,
                                                     X0 / XD * 3, 1e-10), None),
    ("slip_lyapunov", lambda: _core.slip_lyapunov(Q, Z0, 3, 0.05, 1e-8, 1e-10), None),
    ("slip_lyapunov reaches Sigma", lambda: _core.slip_lyapunov(Q, Z0, 3, 50.0, 1e-8, 1e-10),
     None),
    ("slip_lyapunov no intervals", lambda: _core.slip_lyapunov(Q, Z0, 0, 0.05, 1e-8, 1e-10),
     ValueError),
    ("cross_lyapunov bad shapes", lambda: _core.cross_lyapunov(Q, Z0[None], [0.0], [], 0, 1e-8,
                                                               1e-10), ValueError),
    ("cross_lyapunov", lambda: _core.cross_lyapunov(Q, np.array([Z0, Z0]), [0.0, 0.05], [0.04],
                                                    0, 1e-8, 1e-10), None),
    ("stick_lyapunov bad align", lambda: _core.stick_lyapunov(EX.values(), [0.0, 1.0], *B, 2, 1),
     ValueError),
    ("stick_lyapunov bad q", lambda: _core.stick_lyapunov(-np.array(EX.values()), [0.0, 1.0], *B,
                                                          0, 1), ValueError),
    ("orbit_newton", lambda: _core.orbit_newton(P, TANH, X0[:4], X0[4], XD[:4], 1e-9, 1), None),
    ("orbit_newton equilibrium", lambda: _core.orbit_newton(P, TANH, X0[:4] * 1e-12, X0[4],
                                                            XD[:4], 1e-9, 3), None),
    ("orbit_newton bad scale", lambda: _core.orbit_newton(P, TANH, X0[:4], X0[4], 0 * XD[:4],
                                                          1e-9, 3), ValueError),
    ("orbit_newton bad max_iter", lambda: _core.orbit_newton(P, TANH, X0[:4], X0[4], XD[:4],
                                                             1e-9, 0), ValueError),
    ("orbit_tests", lambda: _core.orbit_tests(np.eye(5, 6).ravel(), np.eye(6)[5],
                                              np.eye(4).ravel()), None),
    ("orbit_tests bad M", lambda: _core.orbit_tests(np.eye(5, 6).ravel(), np.eye(6)[5],
                                                    np.eye(3).ravel()), ValueError),
]

ARGS = (Q, P, Z0, S0, TE)


def _state():
    gc.collect()
    return ([sys.getrefcount(a) for a in ARGS], sys.getrefcount(None),
            sys.getallocatedblocks())


@pytest.mark.parametrize("name,call,exc", CALLS, ids=[c[0] for c in CALLS])
def test_no_reference_or_block_leaks(name, call, exc):
    def once():
        if exc is None:
            call()
        else:
            with pytest.raises(exc):
                call()

    for _ in range(20):   # warm up caches (type objects, interned strings)
        once()
    refs0, none0, blocks0 = _state()
    for _ in range(ROUNDS):
        once()
    refs1, none1, blocks1 = _state()
    assert refs1 == refs0, f"{name}: argument references {refs0} -> {refs1}"
    if sys.version_info < (3, 12):   # None is immortal from 3.12 on
        assert abs(none1 - none0) < ROUNDS // 3, f"{name}: None {none0} -> {none1}"
    assert blocks1 - blocks0 < ROUNDS // 3, f"{name}: blocks {blocks0} -> {blocks1}"


def test_grazing_curve_keeps_no_references():
    """The grazing curve's full path (hundreds of simulations a call: too dear for the
    rounds above; LeakSanitizer checks its C allocations in CI's sanitizer pass)."""
    vals = np.array([EX.alpha_x])
    def call():
        return _core.grazing_curve(EX.values(), 3, vals, 4.2)
    call()
    refs0 = sys.getrefcount(vals)
    for _ in range(3):
        r = call()
        assert np.isfinite(r["omega"]).all() and r["omega"].shape == (1,)
    assert sys.getrefcount(vals) == refs0


def test_orbit_branch_keeps_no_references():
    """The continuation's full path (a short branch with its tests and
    records; LeakSanitizer checks its C allocations in CI's sanitizer pass)."""
    def call():
        return _core.orbit_branch(P.copy(), X0, XD, TANH, 0.05, 2, 1e-9, 55.0, 65.0, 1)
    call()
    refs0 = sys.getrefcount(X0), sys.getrefcount(XD)
    blocks0 = sys.getallocatedblocks()
    for _ in range(5):
        r = call()
        assert r["status"] == 0 and len(r["branches"]) == 1
        assert r["branches"][0]["x"].shape == (5, 6)
    del r
    gc.collect()
    assert (sys.getrefcount(X0), sys.getrefcount(XD)) == refs0
    assert sys.getallocatedblocks() - blocks0 < 50


def test_coulomb_family_keeps_no_references():
    """The Coulomb family's full path (a cycle a value, each a few simulations)."""
    om = np.array([EX.omega, EX.omega * 1.02])
    z = np.array([0.0, 0.0, *B])
    def call():
        return _core.coulomb_family(EX.values(), om, np.argsort(om), 0, z, 1e-9)
    call()
    refs0 = sys.getrefcount(om), sys.getrefcount(z)
    for _ in range(3):
        r = call()
        assert r["found"].all() and r["B"].shape == (2, 2)
    del r
    assert (sys.getrefcount(om), sys.getrefcount(z)) == refs0
