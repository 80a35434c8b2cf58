/*
 * binding.h -- what the binding's files (csrc/py/) share; the only headers
 * besides them that know CPython and NumPy.  Not part of the C core.
 *
 * Every function of the binding that another of its files calls starts with
 * ws_py_; each file includes this header, and module.c defines the
 * module.  NO_IMPORT_ARRAY / PY_ARRAY_UNIQUE_SYMBOL: the NumPy C-API table
 * is imported once (module.c) and shared by the files.
 */
#ifndef WS_PY_BINDING_H
#define WS_PY_BINDING_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_23_API_VERSION
#define PY_ARRAY_UNIQUE_SYMBOL ws_py_ARRAY_API
#define PY_UFUNC_UNIQUE_SYMBOL ws_py_UFUNC_API
#ifndef WS_PY_MODULE_C
#define NO_IMPORT_ARRAY
#define NO_IMPORT_UFUNC
#endif
#include <numpy/arrayobject.h>
#include <numpy/ufuncobject.h>

#include <string.h>

#include "../wheelset.h"

/* ---- strided element access (the gather from NumPy's strides) -------- */

static inline double get_d(const char *p)
{
    double v;
    memcpy(&v, p, sizeof v);   /* strided data need not be aligned */
    return v;
}

static inline void put_d(char *p, double v) { memcpy(p, &v, sizeof v); }

static inline void get_vec4(const char *p, npy_intp stride, double v[4])
{
    for (int k = 0; k < 4; k++) v[k] = get_d(p + k * stride);
}

static inline void put_vec4(char *p, npy_intp stride, const double v[4])
{
    for (int k = 0; k < 4; k++) put_d(p + k * stride, v[k]);
}

/* A parameter set from a strided core dimension. */
static inline void load_q(ws_normalized *q, const char *p, npy_intp stride)
{
    double v[WS_NNORM];
    for (int k = 0; k < WS_NNORM; k++) v[k] = get_d(p + k * stride);
    ws_normalized_load(q, v);
}

static inline void load_p(ws_wheelset *w, const char *p, npy_intp stride)
{
    double v[WS_NPHYS];
    for (int k = 0; k < WS_NPHYS; k++) v[k] = get_d(p + k * stride);
    ws_wheelset_load(w, v);
}

/* The module's state: the events' structured dtype, built once. */
typedef struct {
    PyArray_Descr *event_dtype;
} ws_py_state;

/* module.c: the core's interrupt poll for calls made with the GIL released:
 * takes the GIL back for a moment and runs Python's signal handlers
 * (PyErr_CheckSignals); nonzero (the exception set, KeyboardInterrupt for
 * Ctrl-C) stops the core's loop with WS_EINTR. */
int ws_py_poll_signals(void *ctx);
extern const ws_interrupt ws_py_interrupt;

/* module_ufuncs.c: add the ufuncs to the module. */
/* A ufunc of the core: PyUFunc keeps the loop, data and types arrays it is
 * given, so each one's arrays live in static storage that is never written;
 * signature NULL for an elementwise ufunc. */
typedef struct {
    const char *name;
    PyUFuncGenericFunction loop[1];
    void *data[1];
    char *types;
    int nin, nout;
    const char *signature;
    const char *doc;
} ws_py_ufunc_spec;
int ws_py_add_ufunc(PyObject *module, ws_py_ufunc_spec *s);
int ws_py_add_ufuncs(PyObject *module);
int ws_py_add_mechanics_ufuncs(PyObject *module);

/* module_solvers.c: the plain functions of the simulations, the creep
 * models and the Hopf point; module_orbits.c: those of the orbits, their
 * continuation and the Coulomb model's spectra. */
extern PyMethodDef ws_py_solver_methods[];
extern PyMethodDef ws_py_orbit_methods[];
/* module_contact.c: the contact geometry's. */
extern PyMethodDef ws_py_contact_methods[];

/* convert.c: the conversions the files share.  A vector of exactly n floats
 * (what names it in the error); a smooth creep model's code; a checked
 * Normalized; a march's visiting order (indices into n values, a new array
 * of *count sizes to free); new arrays holding copies (1-D or (n, width),
 * (n, d1[, d2]), int32); d[key] = value taking value's reference (-1 with
 * the exception set, also for a NULL value); the events' structured array;
 * a cycle map's fields (ws_cycle). */
int ws_py_parse_vector(PyObject *obj, double *out, Py_ssize_t n, const char *what);
int ws_py_get_smooth_model(int code, ws_creep_model *model, const char *fname);
PyObject *ws_py_copy_doubles(const double *src, size_t n, npy_intp width);
PyObject *ws_py_events_array(PyObject *module, const ws_trajectory *tr, size_t ne);
int ws_py_put_item(PyObject *d, const char *key, PyObject *value);
int ws_py_put_cycle(PyObject *d, const ws_cycle *cyc);
int ws_py_get_normalized(PyObject *obj, ws_normalized *q, const char *fname);
/* a physical parameter set from a sequence: pv and p loaded from it (unchecked: the core
 * checks it); -1 with the exception set */
int ws_py_get_wheelset(PyObject *obj, double pv[WS_NPHYS], ws_wheelset *p, const char *fname);
int ws_py_get_order(PyObject *obj, npy_intp n, size_t **order, npy_intp *count,
                     const char *fname);
PyObject *ws_py_copy_shaped(const double *src, size_t n, npy_intp d1, npy_intp d2);
PyObject *ws_py_copy_ints(const int *src, size_t n);


/* module.c: raise the exception of a core status that is an error of the
 * call itself (EPARAM, EARG: ValueError; ENOMEM: MemoryError) and return
 * -1; 0 for the others, whose numerical failures the Python layer reports
 * with context (its message from ws_status_message). */
int ws_py_raise_status(int status, const char *fname);

#endif /* WS_PY_BINDING_H */
