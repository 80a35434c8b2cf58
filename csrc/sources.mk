# The C sources, listed once: csrc/Makefile includes this file and setup.py
# reads it (one "NAME = file file ..." line each, paths relative to csrc/).
# CORE is the pure-C core, BINDING the CPython/NumPy extension module around it.
CORE = params.c closed_form.c fields.c directions.c directions_simd.c rk.c radau.c coulomb.c cycles.c batch.c team.c creep.c hopf.c lyapunov.c linalg.c continuation.c shooting.c contact.c mechanics.c geometry_model.c coulomb_geometry.c
BINDING = py/module.c py/module_ufuncs.c py/module_solvers.c py/module_orbits.c py/convert.c py/module_contact.c py/module_mechanics.c
HEADERS = wheelset.h ws_internal.h directions.h dop853_tab.h
BINDING_HEADERS = py/binding.h
