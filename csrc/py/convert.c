/*
 * convert.c -- the binding's conversions shared by its files: arguments
 * from Python (vectors, models, parameter sets, visiting orders) and
 * results to Python (arrays, dicts, the events' structured array).
 */
#include <stdlib.h>

#include "binding.h"

/* Exactly n floats from a sequence (a parameter vector or a state). */
int ws_py_parse_vector(PyObject *obj, double *out, Py_ssize_t n, const char *what)
{
    PyObject *tup = PySequence_Tuple(obj);
    if (tup == NULL) return -1;
    int rc = 0;
    if (PyTuple_GET_SIZE(tup) != n) {
        PyErr_Format(PyExc_ValueError, "%s must hold %zd numbers, got %zd", what, n,
                     PyTuple_GET_SIZE(tup));
        rc = -1;
    }
    for (Py_ssize_t i = 0; rc == 0 && i < n; i++) {
        out[i] = PyFloat_AsDouble(PyTuple_GET_ITEM(tup, i));
        if (out[i] == -1.0 && PyErr_Occurred()) rc = -1;
    }
    Py_DECREF(tup);
    return rc;
}

/* A smooth creep model's enum value: any but WS_CREEP_COULOMB. */
int ws_py_get_smooth_model(int code, ws_creep_model *model, const char *fname)
{
    if (code < 0 || code >= WS_NCREEP || code == WS_CREEP_COULOMB) {
        PyErr_Format(PyExc_ValueError, "%s: model must be a smooth creep law's code "
                     "(CREEP_SMOOTH), got %d", fname, code);
        return -1;
    }
    *model = (ws_creep_model)code;
    return 0;
}

/* A new 1-D or 2-D float64 array holding a copy of n (x width) doubles. */
PyObject *ws_py_copy_doubles(const double *src, size_t n, npy_intp width)
{
    npy_intp dims[2] = {(npy_intp)n, width};
    PyObject *arr = PyArray_SimpleNew(width > 0 ? 2 : 1, dims, NPY_DOUBLE);
    if (arr == NULL) return NULL;
    if (n > 0) memcpy(PyArray_DATA((PyArrayObject *)arr), src,
                      n * (size_t)(width > 0 ? width : 1) * sizeof(double));
    return arr;
}

/* The first ne events of tr as the structured array of the module's
 * event dtype (packed: t f8 at 0, kind i1 at 8, x, y, phi f8 at 9, 17, 25). */
PyObject *ws_py_events_array(PyObject *module, const ws_trajectory *tr, size_t ne)
{
    ws_py_state *st = (ws_py_state *)PyModule_GetState(module);
    if (st == NULL) return NULL;
    npy_intp dims[1] = {(npy_intp)ne};
    Py_INCREF(st->event_dtype);   /* PyArray_NewFromDescr steals it */
    PyObject *arr = PyArray_NewFromDescr(&PyArray_Type, st->event_dtype, 1, dims, NULL, NULL,
                                         0, NULL);
    if (arr == NULL) return NULL;
    char *rec = (char *)PyArray_DATA((PyArrayObject *)arr);
    for (size_t i = 0; i < ne; i++, rec += 33) {
        memcpy(rec, &tr->et[i], 8);
        memcpy(rec + 8, &tr->ekind[i], 1);
        memcpy(rec + 9, &tr->ex[i], 8);
        memcpy(rec + 17, &tr->ey[i], 8);
        memcpy(rec + 25, &tr->ephi[i], 8);
    }
    return arr;
}

/* d[key] = value, taking the reference to value (which may be NULL after a
 * failed constructor: then -1 with the exception set). */
int ws_py_put_item(PyObject *d, const char *key, PyObject *value)
{
    if (value == NULL) return -1;
    const int rc = PyDict_SetItemString(d, key, value);
    Py_DECREF(value);
    return rc;
}

/* The fields of a cycle map (ws_cycle) into the dict d: n_stick, X, period,
 * stick, dlevel; -1 on error. */
int ws_py_put_cycle(PyObject *d, const ws_cycle *cyc)
{
    return (ws_py_put_item(d, "n_stick", PyLong_FromSize_t(cyc->n_stick)) < 0 ||
            ws_py_put_item(d, "X", ws_py_copy_doubles(cyc->X, 2, 2)) < 0 ||
            ws_py_put_item(d, "period", PyFloat_FromDouble(cyc->period)) < 0 ||
            ws_py_put_item(d, "stick", Py_BuildValue("(dd)", cyc->stick_x, cyc->stick_y)) < 0 ||
            ws_py_put_item(d, "dlevel", PyFloat_FromDouble(cyc->dlevel)) < 0) ? -1 : 0;
}

/* A checked normalised parameter set from a sequence; -1 with ValueError. */
int ws_py_get_normalized(PyObject *obj, ws_normalized *q, const char *fname)
{
    double qv[WS_NNORM];
    char what[64];
    snprintf(what, sizeof what, "%s: q", fname);
    if (ws_py_parse_vector(obj, qv, WS_NNORM, what) < 0) return -1;
    ws_normalized_load(q, qv);
    if (ws_normalized_check(q, NULL) != WS_OK) {
        PyErr_Format(PyExc_ValueError, "%s: invalid parameters", fname);
        return -1;
    }
    return 0;
}

/* The visiting order of a march: indices into n values, as a new array of
 * sizes (free it); *count its length (>= 1).  -1 with ValueError. */
int ws_py_get_order(PyObject *obj, npy_intp n, size_t **order, npy_intp *count,
                     const char *fname)
{
    *order = NULL;
    PyArrayObject *ord = (PyArrayObject *)PyArray_FROM_OTF(obj, NPY_INTP, NPY_ARRAY_IN_ARRAY);
    if (ord == NULL) return -1;
    int rc = -1;
    const npy_intp m = PyArray_SIZE(ord);
    const npy_intp *oi = (const npy_intp *)PyArray_DATA(ord);
    if (PyArray_NDIM(ord) != 1 || m < 1) {
        PyErr_Format(PyExc_ValueError, "%s: order must be 1-D and not empty", fname);
    } else if ((*order = malloc((size_t)m * sizeof **order)) == NULL) {
        PyErr_NoMemory();
    } else {
        rc = 0;
        for (npy_intp k = 0; k < m && rc == 0; k++) {
            if (oi[k] < 0 || oi[k] >= n) {
                PyErr_Format(PyExc_ValueError, "%s: order holds an index out of range", fname);
                rc = -1;
            } else {
                (*order)[k] = (size_t)oi[k];
            }
        }
        if (rc < 0) {
            free(*order);
            *order = NULL;
        }
    }
    *count = m;
    Py_DECREF(ord);
    return rc;
}

/* A new float64 array of shape (n, d1[, d2]) holding a copy of the data. */
PyObject *ws_py_copy_shaped(const double *src, size_t n, npy_intp d1, npy_intp d2)
{
    npy_intp dims[3] = {(npy_intp)n, d1, d2};
    PyObject *arr = PyArray_SimpleNew(d2 > 0 ? 3 : 2, dims, NPY_DOUBLE);
    if (arr == NULL) return NULL;
    if (n > 0) memcpy(PyArray_DATA((PyArrayObject *)arr), src,
                      n * (size_t)(d1 * (d2 > 0 ? d2 : 1)) * sizeof(double));
    return arr;
}

PyObject *ws_py_copy_ints(const int *src, size_t n)
{
    npy_intp dims[1] = {(npy_intp)n};
    PyObject *arr = PyArray_SimpleNew(1, dims, NPY_INT32);
    if (arr == NULL) return NULL;
    int32_t *d = (int32_t *)PyArray_DATA((PyArrayObject *)arr);
    for (size_t i = 0; i < n; i++) d[i] = (int32_t)src[i];
    return arr;
}

int ws_py_get_wheelset(PyObject *obj, double pv[WS_NPHYS], ws_wheelset *p, const char *fname)
{
    char what[64];
    snprintf(what, sizeof what, "%s: p", fname);
    if (!PyTuple_Check(obj) || PyTuple_GET_SIZE(obj) != WS_NPHYS + 1) {
        if (ws_py_parse_vector(obj, pv, WS_NPHYS, what) < 0) return -1;
        ws_wheelset_load(p, pv);
        return 0;
    }
    /* the WS_NPHYS numbers and a geometry table (ws_wheelset.geom): a C-contiguous
     * float64 array of WS_GEOM_ROW columns, which obj (the caller's argument)
     * keeps alive for the call */
    PyObject *nums = PyTuple_GetSlice(obj, 0, WS_NPHYS);
    if (nums == NULL) return -1;
    const int rc = ws_py_parse_vector(nums, pv, WS_NPHYS, what);
    Py_DECREF(nums);
    if (rc < 0) return -1;
    ws_wheelset_load(p, pv);
    PyObject *t = PyTuple_GET_ITEM(obj, WS_NPHYS);
    if (!PyArray_Check(t) || PyArray_TYPE((PyArrayObject *)t) != NPY_DOUBLE ||
        PyArray_NDIM((PyArrayObject *)t) != 2 ||
        PyArray_DIM((PyArrayObject *)t, 1) != WS_GEOM_ROW ||
        PyArray_DIM((PyArrayObject *)t, 0) < 2 ||
        !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)t)) {
        PyErr_Format(PyExc_TypeError, "%s: its geometry table must be a C-contiguous float64 "
                     "array of at least 2 rows and %d columns", what, WS_GEOM_ROW);
        return -1;
    }
    p->geom_n = (size_t)PyArray_DIM((PyArrayObject *)t, 0);
    p->geom = (const double *)PyArray_DATA((PyArrayObject *)t);
    if (ws_wheelset_check(p, NULL) != WS_OK || ws_geometry_check(p) != WS_OK) {
        PyErr_Format(PyExc_ValueError, "%s: invalid parameters or geometry table", what);
        return -1;
    }
    return 0;
}
