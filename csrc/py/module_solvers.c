/*
 * module_solvers.c -- the core's solvers as plain functions: the Coulomb
 * simulator (one and many trajectories), slip-roll cycles, the smooth creep
 * integrator and its flow map, the variational equations of a slip phase,
 * and the parameter checks.
 *
 * Each parses and converts its arguments, allocates what it returns with the
 * GIL held, releases the GIL only around the pure-C call, and returns its
 * results by name (a dict; the events as a NumPy structured array).  The
 * Python layer (wheelset/_args.py) has checked the arguments' values and
 * names them in its messages; what arrives here wrong is a TypeError or
 * ValueError all the same, never a crash.
 */
#include <stdlib.h>

#include "binding.h"

static const char *const phys_names[WS_NPHYS] = {
    "m", "J", "b", "r", "h", "s_y", "s_psi", "C", "k_x", "k_y", "v", "delta", "k_f"};
static const char *const norm_names[WS_NNORM] = {
    "omega", "lam", "eta", "alpha_x", "alpha_y", "kappa", "delta", "alpha_f"};

/* ---- argument conversion ---------------------------------------------- */

/* Exactly n floats from a sequence (a parameter vector or a state). */
static int parse_vector(PyObject *obj, double *out, Py_ssize_t n, const char *what)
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

/* t_eval: None (no samples) or a 1-D float array, held in *arr. */
static int get_teval(PyObject *obj, PyArrayObject **arr, const double **data, size_t *n)
{
    *arr = NULL;
    *data = NULL;
    *n = 0;
    if (obj == Py_None) return 0;
    *arr = (PyArrayObject *)PyArray_FROM_OTF(obj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (*arr == NULL) return -1;
    if (PyArray_NDIM(*arr) != 1) {
        PyErr_SetString(PyExc_ValueError, "t_eval must be 1-D");
        return -1;
    }
    *data = (const double *)PyArray_DATA(*arr);
    *n = (size_t)PyArray_DIM(*arr, 0);
    return 0;
}

/* A smooth creep model's enum value: WS_CREEP_LINEAR or WS_CREEP_TANH. */
static int get_smooth_model(int code, ws_creep_model *model, const char *fname)
{
    if (code != WS_CREEP_LINEAR && code != WS_CREEP_TANH) {
        PyErr_Format(PyExc_ValueError, "%s: model must be CREEP_LINEAR or CREEP_TANH, got %d",
                     fname, code);
        return -1;
    }
    *model = (ws_creep_model)code;
    return 0;
}

/* ---- results ------------------------------------------------------------ */

/* A new 1-D or 2-D float64 array holding a copy of n (x width) doubles. */
static PyObject *copy_doubles(const double *src, size_t n, npy_intp width)
{
    npy_intp dims[2] = {(npy_intp)n, width};
    PyObject *arr = PyArray_SimpleNew(width > 0 ? 2 : 1, dims, NPY_DOUBLE);
    if (arr == NULL) return NULL;
    if (n > 0) memcpy(PyArray_DATA((PyArrayObject *)arr), src,
                      n * (size_t)(width > 0 ? width : 1) * sizeof(double));
    return arr;
}

static PyObject *copy_int8(const signed char *src, size_t n)
{
    npy_intp dims[1] = {(npy_intp)n};
    PyObject *arr = PyArray_SimpleNew(1, dims, NPY_INT8);
    if (arr == NULL) return NULL;
    if (n > 0) memcpy(PyArray_DATA((PyArrayObject *)arr), src, n);
    return arr;
}

/* The first ne events of tr as the structured array of the module's
 * event dtype (packed: t f8 at 0, kind i1 at 8, x, y, phi f8 at 9, 17, 25). */
static PyObject *events_array(PyObject *module, const ws_trajectory *tr, size_t ne)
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
static int put_item(PyObject *d, const char *key, PyObject *value)
{
    if (value == NULL) return -1;
    const int rc = PyDict_SetItemString(d, key, value);
    Py_DECREF(value);
    return rc;
}

static PyObject *state_tuple(const double z[4])
{
    return Py_BuildValue("(dddd)", z[0], z[1], z[2], z[3]);
}

/* ---- the parameter checks ------------------------------------------------ */

/* Load n doubles into a parameter struct and check it (the core's check):
 * None, or the name of the first bad field. */
typedef int (*check_fn)(const double *v, int *bad);

static int check_p(const double *v, int *bad)
{
    ws_wheelset p;
    ws_wheelset_load(&p, v);
    return ws_wheelset_check(&p, bad);
}

static int check_q(const double *v, int *bad)
{
    ws_normalized q;
    ws_normalized_load(&q, v);
    return ws_normalized_check(&q, bad);
}

static PyObject *check_params(PyObject *args, Py_ssize_t n, check_fn check,
                              const char *const *names, const char *fname)
{
    PyObject *obj;
    double v[(int)WS_NPHYS > (int)WS_NNORM ? (int)WS_NPHYS : (int)WS_NNORM];
    if (!PyArg_ParseTuple(args, "O", &obj)) return NULL;
    if (parse_vector(obj, v, n, fname) < 0) return NULL;
    int bad = -1;
    if (check(v, &bad) == WS_OK) Py_RETURN_NONE;
    return PyUnicode_FromString(names[bad]);
}

static PyObject *py_check_wheelset(PyObject *self, PyObject *args)
{
    (void)self;
    return check_params(args, WS_NPHYS, check_p, phys_names, "check_wheelset: the parameters");
}

static PyObject *py_check_normalized(PyObject *self, PyObject *args)
{
    (void)self;
    return check_params(args, WS_NNORM, check_q, norm_names,
                        "check_normalized: the parameters");
}

static PyObject *py_status_message(PyObject *self, PyObject *args)
{
    (void)self;
    int status;
    if (!PyArg_ParseTuple(args, "i:status_message", &status)) return NULL;
    return PyUnicode_FromString(ws_status_message(status));
}

/* ---- the Coulomb simulator ------------------------------------------------ */

/*
 * simulate(q, z0, t_end, t_eval, rtol, atol, max_events, max_steps, layer, band, max_samples,
 *          section_from) -> {t, z, mode, events, steps, nfev, status, fail_t, fail_z}
 * section_from >= 0 (t_eval None): the samples are the section y' = 0 passed
 * from above, from that time on; negative: the usual samples.
 */
static PyObject *py_simulate(PyObject *self, PyObject *args)
{
    PyObject *qobj = NULL, *z0obj = NULL, *tevalobj = NULL, *out = NULL;
    PyArrayObject *teval = NULL;
    double t_end, qv[WS_NNORM], z0[4];
    unsigned long long max_events, max_steps;
    ws_sim_options opt;
    ws_trajectory tr;
    ws_trajectory_init(&tr);
    ws_sim_options_default(&opt);
    opt.interrupt = ws_py_interrupt;
    unsigned long long max_samples;
    double section_from;
    if (!PyArg_ParseTuple(args, "OOdOddKKdpKd:simulate", &qobj, &z0obj, &t_end, &tevalobj,
                          &opt.rtol, &opt.atol, &max_events, &max_steps, &opt.layer, &opt.band,
                          &max_samples, &section_from))
        return NULL;
    opt.section = section_from >= 0.0;
    opt.section_from = opt.section ? section_from : 0.0;
    opt.max_events = (size_t)max_events;
    opt.max_steps = (size_t)max_steps;
    opt.max_samples = (size_t)max_samples;
    if (parse_vector(qobj, qv, WS_NNORM, "simulate: q") < 0 ||
        parse_vector(z0obj, z0, 4, "simulate: z0") < 0)
        return NULL;
    const double *tev;
    size_t nev;
    if (get_teval(tevalobj, &teval, &tev, &nev) < 0) goto fail;
    ws_normalized q;
    ws_normalized_load(&q, qv);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_simulate(&q, z0, t_end, tev, nev, &opt, &tr);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "simulate") < 0) goto fail;
    if ((out = PyDict_New()) == NULL) goto fail;
    if (put_item(out, "t", copy_doubles(tr.t, tr.n, 0)) < 0 ||
        put_item(out, "z", copy_doubles(tr.z, tr.n, 4)) < 0 ||
        put_item(out, "mode", copy_int8(tr.mode, tr.n)) < 0 ||
        put_item(out, "events", events_array(self, &tr, tr.ne)) < 0 ||
        put_item(out, "steps", PyLong_FromSize_t(tr.steps)) < 0 ||
        put_item(out, "nfev", PyLong_FromSize_t(tr.nfev)) < 0 ||
        put_item(out, "status", PyLong_FromLong(tr.status)) < 0 ||
        put_item(out, "fail_t", PyFloat_FromDouble(tr.fail_t)) < 0 ||
        put_item(out, "fail_z", state_tuple(tr.fail_z)) < 0)
        Py_CLEAR(out);
fail:
    Py_XDECREF(teval);
    ws_trajectory_free(&tr);
    return out;
}

/*
 * simulate_many(q, z0s, t_end, t_eval, rtol, atol, max_events, max_steps, layer, band,
 *               threads) -> {z, n_events, event_counts, final_mode, status}
 */
static PyObject *py_simulate_many(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj = NULL, *z0obj = NULL, *tevalobj = NULL, *result = NULL;
    PyArrayObject *z0s = NULL, *teval = NULL;
    PyArrayObject *z = NULL, *nev = NULL, *counts = NULL, *fmode = NULL, *status = NULL;
    double t_end, qv[WS_NNORM];
    unsigned long long max_events, max_steps;
    int threads;
    ws_sim_options opt;
    ws_sim_options_default(&opt);
    opt.interrupt = ws_py_interrupt;
    if (!PyArg_ParseTuple(args, "OOdOddKKdpi:simulate_many", &qobj, &z0obj, &t_end, &tevalobj,
                          &opt.rtol, &opt.atol, &max_events, &max_steps, &opt.layer, &opt.band,
                          &threads))
        return NULL;
    opt.max_events = (size_t)max_events;
    opt.max_steps = (size_t)max_steps;
    if (parse_vector(qobj, qv, WS_NNORM, "simulate_many: q") < 0) return NULL;
    z0s = (PyArrayObject *)PyArray_FROM_OTF(z0obj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (z0s == NULL) goto fail;
    if (PyArray_NDIM(z0s) != 2 || PyArray_DIM(z0s, 1) != 4) {
        PyErr_SetString(PyExc_ValueError, "z0s must have shape (N, 4)");
        goto fail;
    }
    teval = (PyArrayObject *)PyArray_FROM_OTF(tevalobj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (teval == NULL) goto fail;
    if (PyArray_NDIM(teval) != 1) {
        PyErr_SetString(PyExc_ValueError, "t_eval must be 1-D");
        goto fail;
    }
    const npy_intp n = PyArray_DIM(z0s, 0), ne = PyArray_DIM(teval, 0);
    npy_intp dz[3] = {n, ne, 4}, d1[1] = {n}, d3[2] = {n, WS_NEVENTKINDS};
    z = (PyArrayObject *)PyArray_SimpleNew(3, dz, NPY_DOUBLE);
    nev = (PyArrayObject *)PyArray_SimpleNew(1, d1, NPY_LONGLONG);
    counts = (PyArrayObject *)PyArray_SimpleNew(2, d3, NPY_LONGLONG);
    fmode = (PyArrayObject *)PyArray_SimpleNew(1, d1, NPY_INT8);
    status = (PyArrayObject *)PyArray_SimpleNew(1, d1, NPY_INT);
    if (!z || !nev || !counts || !fmode || !status) goto fail;
    ws_normalized q;
    ws_normalized_load(&q, qv);
    int rc;
    Py_BEGIN_ALLOW_THREADS
    rc = ws_simulate_many(&q, (size_t)n, (const double *)PyArray_DATA(z0s), t_end,
                          (const double *)PyArray_DATA(teval), (size_t)ne, &opt, threads,
                          (double *)PyArray_DATA(z), (long long *)PyArray_DATA(nev),
                          (long long *)PyArray_DATA(counts), (signed char *)PyArray_DATA(fmode),
                          (int *)PyArray_DATA(status));
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(rc, "simulate_many") < 0) goto fail;
    if ((result = PyDict_New()) == NULL) goto fail;
    {
        /* put_item takes each reference, also on failure */
        static const char *const names[5] = {"z", "n_events", "event_counts", "final_mode",
                                             "status"};
        PyObject *items[5] = {(PyObject *)z, (PyObject *)nev, (PyObject *)counts,
                              (PyObject *)fmode, (PyObject *)status};
        z = nev = counts = fmode = status = NULL;
        for (int i = 0; i < 5; i++) {
            if (put_item(result, names[i], items[i]) < 0) {
                for (int j = i + 1; j < 5; j++) Py_DECREF(items[j]);
                Py_CLEAR(result);
                break;
            }
        }
    }
fail:
    Py_XDECREF(z0s);
    Py_XDECREF(teval);
    Py_XDECREF(z);
    Py_XDECREF(nev);
    Py_XDECREF(counts);
    Py_XDECREF(fmode);
    Py_XDECREF(status);
    return result;
}

/* The fields of a cycle map (ws_cycle) into the dict d: n_stick, X, period,
 * stick, dlevel; -1 on error. */
static int put_cycle(PyObject *d, const ws_cycle *cyc)
{
    return (put_item(d, "n_stick", PyLong_FromSize_t(cyc->n_stick)) < 0 ||
            put_item(d, "X", copy_doubles(cyc->X, 2, 2)) < 0 ||
            put_item(d, "period", PyFloat_FromDouble(cyc->period)) < 0 ||
            put_item(d, "stick", Py_BuildValue("(dd)", cyc->stick_x, cyc->stick_y)) < 0 ||
            put_item(d, "dlevel", PyFloat_FromDouble(cyc->dlevel)) < 0) ? -1 : 0;
}

/*
 * slip_roll_cycle(q, x0, y0, n_stick, horizon, rtol, atol, max_events, eps_dep, eps_arr)
 * -> {events, n_stick, X (2, 2), period, stick (x, y), dlevel, status, sim_status}
 * see ws_slip_roll_cycle; status WS_ECYCLE / WS_ESHORT / a variational
 * failure is returned, not raised (the orbit code words it).
 */
static PyObject *py_slip_roll_cycle(PyObject *self, PyObject *args)
{
    PyObject *qobj = NULL, *out = NULL;
    double qv[WS_NNORM], x0, y0, horizon, eps_dep, eps_arr;
    unsigned long long n_stick, max_events;
    ws_sim_options opt;
    ws_sim_options_default(&opt);
    opt.interrupt = ws_py_interrupt;
    if (!PyArg_ParseTuple(args, "OddKdddKdd:slip_roll_cycle", &qobj, &x0, &y0, &n_stick,
                          &horizon, &opt.rtol, &opt.atol, &max_events, &eps_dep, &eps_arr))
        return NULL;
    opt.max_events = (size_t)max_events;
    if (parse_vector(qobj, qv, WS_NNORM, "slip_roll_cycle: q") < 0) return NULL;
    ws_normalized q;
    ws_normalized_load(&q, qv);
    ws_trajectory tr;
    ws_cycle cyc;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_slip_roll_cycle(&q, x0, y0, (size_t)n_stick, horizon, &opt, eps_dep, eps_arr,
                                &tr, &cyc);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "slip_roll_cycle") < 0) goto fail;
    if ((out = PyDict_New()) == NULL) goto fail;
    if (put_item(out, "events", events_array(self, &tr, tr.ne)) < 0 ||
        put_cycle(out, &cyc) < 0 || put_item(out, "status", PyLong_FromLong(status)) < 0 ||
        put_item(out, "sim_status", PyLong_FromLong(tr.status)) < 0)
        Py_CLEAR(out);
fail:
    ws_trajectory_free(&tr);
    return out;
}

/* A checked normalised parameter set from a sequence; -1 with ValueError. */
static int get_normalized(PyObject *obj, ws_normalized *q, const char *fname)
{
    double qv[WS_NNORM];
    char what[64];
    snprintf(what, sizeof what, "%s: q", fname);
    if (parse_vector(obj, qv, WS_NNORM, what) < 0) return -1;
    ws_normalized_load(q, qv);
    if (ws_normalized_check(q, NULL) != WS_OK) {
        PyErr_Format(PyExc_ValueError, "%s: invalid parameters", fname);
        return -1;
    }
    return 0;
}

/* The visiting order of a march: indices into n values, as a new array of
 * sizes (free it); *count its length (>= 1).  -1 with ValueError. */
static int get_order(PyObject *obj, npy_intp n, size_t **order, npy_intp *count,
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

/*
 * coulomb_orbit(q, z, tol, max_iter, eps_dep, eps_arr) -> {status, kind, B (x, y),
 * and for kind CORBIT_CYCLE Newton's: reason, iterations, level, level_next,
 * events (of a failed cycle map), n_stick, X, period, stick, dlevel}
 * (ws_coulomb_orbit); a failed cycle map's status is returned, not raised.
 */
static PyObject *py_coulomb_orbit(PyObject *self, PyObject *args)
{
    PyObject *qobj = NULL, *zobj = NULL, *out = NULL;
    double z[4], tol, eps_dep, eps_arr;
    unsigned long long max_iter;
    ws_normalized q;
    if (!PyArg_ParseTuple(args, "OOdKdd:coulomb_orbit", &qobj, &zobj, &tol, &max_iter, &eps_dep,
                          &eps_arr) ||
        get_normalized(qobj, &q, "coulomb_orbit") < 0 ||
        parse_vector(zobj, z, 4, "coulomb_orbit: z") < 0)
        return NULL;
    ws_trajectory tr;
    ws_corbit o;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_coulomb_orbit(&q, z, tol, (size_t)max_iter, eps_dep, eps_arr, &ws_py_interrupt,
                              &tr, &o);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "coulomb_orbit") < 0) goto fail;
    if ((out = PyDict_New()) == NULL) goto fail;
    if (put_item(out, "status", PyLong_FromLong(status)) < 0 ||
        put_item(out, "kind", PyLong_FromLong(o.kind)) < 0 ||
        put_item(out, "B", Py_BuildValue("(dd)", o.kind == WS_CORBIT_CYCLE ? o.nw.x : o.x,
                                         o.kind == WS_CORBIT_CYCLE ? o.nw.y : o.y)) < 0 ||
        put_item(out, "events", events_array(self, &tr, tr.ne)) < 0 ||
        put_item(out, "reason", PyLong_FromLong(o.nw.reason)) < 0 ||
        put_item(out, "iterations", PyLong_FromSize_t(o.nw.iterations)) < 0 ||
        put_item(out, "level", PyFloat_FromDouble(o.nw.level)) < 0 ||
        put_item(out, "level_next", PyFloat_FromDouble(o.nw.level_next)) < 0 ||
        put_cycle(out, &o.nw.cyc) < 0)
        Py_CLEAR(out);
fail:
    ws_trajectory_free(&tr);
    return out;
}

/*
 * coulomb_family(q, omegas, order, start, z_guess, tol) -> {found, stable,
 * amplitude, a_max, period, multiplier, trivial, closure, B (n, 2)}
 * (ws_coulomb_family; order: indices into omegas by ascending omega).
 */
static PyObject *py_coulomb_family(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj, *wobj, *oobj, *zobj, *out = NULL;
    PyArrayObject *om = NULL;
    double z[4], tol;
    Py_ssize_t start;
    size_t *order = NULL;
    ws_family_row *rows = NULL;
    ws_normalized q;
    npy_intp no = 0;
    if (!PyArg_ParseTuple(args, "OOOnOd:coulomb_family", &qobj, &wobj, &oobj, &start, &zobj,
                          &tol) ||
        get_normalized(qobj, &q, "coulomb_family") < 0 ||
        parse_vector(zobj, z, 4, "coulomb_family: z_guess") < 0)
        return NULL;
    om = (PyArrayObject *)PyArray_FROM_OTF(wobj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (om == NULL) goto done;
    const npy_intp n = PyArray_SIZE(om);
    if (PyArray_NDIM(om) != 1 || get_order(oobj, n, &order, &no, "coulomb_family") < 0)
        goto done;
    if (no != n || start < 0 || start >= n) {
        PyErr_SetString(PyExc_ValueError, "coulomb_family: omegas and order must be of one "
                        "length, start a position in order");
        goto done;
    }
    if ((rows = malloc((size_t)n * sizeof *rows)) == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    const double *w = (const double *)PyArray_DATA(om);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_coulomb_family(&q, w, order, (size_t)n, (size_t)start, z, tol, &ws_py_interrupt,
                               rows);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "coulomb_family") < 0) goto done;
    {
        npy_intp dims[2] = {n, 2};
        static const char *const names[8] = {"amplitude", "a_max", "period", "multiplier",
                                             "trivial", "closure", "found", "stable"};
        PyArrayObject *a[8], *B = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
        int bad = B == NULL;
        for (int c = 0; c < 8; c++) {
            a[c] = bad ? NULL : (PyArrayObject *)PyArray_SimpleNew(1, dims,
                                                                   c < 6 ? NPY_DOUBLE : NPY_BOOL);
            bad |= a[c] == NULL;
        }
        if (!bad) {
            double *Bd = (double *)PyArray_DATA(B);
            for (npy_intp i = 0; i < n; i++) {
                const ws_family_row *r = &rows[i];
                const double col[6] = {r->amplitude, r->a_max, r->period, r->multiplier,
                                       r->trivial, r->closure};
                for (int c = 0; c < 6; c++) ((double *)PyArray_DATA(a[c]))[i] = col[c];
                ((npy_bool *)PyArray_DATA(a[6]))[i] = (npy_bool)(r->found != 0);
                ((npy_bool *)PyArray_DATA(a[7]))[i] = (npy_bool)(r->stable != 0);
                Bd[2 * i] = r->x;
                Bd[2 * i + 1] = r->y;
            }
            out = PyDict_New();
        }
        if (out != NULL) {
            for (int c = 0; c < 8 && out; c++)
                if (put_item(out, names[c], Py_NewRef((PyObject *)a[c])) < 0) Py_CLEAR(out);
            if (out && put_item(out, "B", Py_NewRef((PyObject *)B)) < 0) Py_CLEAR(out);
        }
        for (int c = 0; c < 8; c++) Py_XDECREF(a[c]);
        Py_XDECREF(B);
    }
done:
    free(order);
    free(rows);
    Py_XDECREF(om);
    return out;
}

/*
 * grazing_curve(q, field, values, omega_guess) -> {omega, above}; see
 * ws_grazing_curve (field: a normalised index other than omega).
 */
static PyObject *py_grazing_curve(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj = NULL, *vobj = NULL, *out = NULL, *om = NULL, *ab = NULL;
    double qv[WS_NNORM], w0;
    int field;
    if (!PyArg_ParseTuple(args, "OiOd:grazing_curve", &qobj, &field, &vobj, &w0)) return NULL;
    if (field <= WS_Q_OMEGA || field >= WS_NNORM) {
        PyErr_Format(PyExc_ValueError, "grazing_curve: field must index a normalised "
                     "parameter other than omega, got %d", field);
        return NULL;
    }
    if (parse_vector(qobj, qv, WS_NNORM, "grazing_curve: q") < 0) return NULL;
    PyArrayObject *arr = (PyArrayObject *)PyArray_FROM_OTF(vobj, NPY_DOUBLE,
                                                           NPY_ARRAY_IN_ARRAY);
    if (arr == NULL) return NULL;
    if (PyArray_NDIM(arr) != 1) {
        Py_DECREF(arr);
        PyErr_SetString(PyExc_ValueError, "grazing_curve: values must be 1-D");
        return NULL;
    }
    npy_intp dims[1] = {PyArray_DIM(arr, 0)};
    om = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
    ab = PyArray_SimpleNew(1, dims, NPY_BOOL);
    if (om == NULL || ab == NULL) goto done;
    ws_normalized q;
    ws_normalized_load(&q, qv);
    const double *values = (const double *)PyArray_DATA(arr);
    double *omega = (double *)PyArray_DATA((PyArrayObject *)om);
    unsigned char *above = (unsigned char *)PyArray_DATA((PyArrayObject *)ab);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_grazing_curve(&q, field, values, (size_t)dims[0], w0, &ws_py_interrupt, omega,
                              above);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "grazing_curve") < 0) goto done;
    if ((out = PyDict_New()) == NULL) goto done;
    if (put_item(out, "omega", Py_NewRef(om)) < 0 || put_item(out, "above", Py_NewRef(ab)) < 0)
        Py_CLEAR(out);
done:
    Py_DECREF(arr);
    Py_XDECREF(om);
    Py_XDECREF(ab);
    return out;
}

/* ---- the smooth creep models --------------------------------------------- */

/* The dict {t, s, event_t, event_kind, event_s, steps, status, fail_t} of a
 * smooth-model trajectory (NULL on error). */
static PyObject *creep_result(const ws_creep_trajectory *tr)
{
    PyObject *out = PyDict_New();
    if (out == NULL) return NULL;
    if (put_item(out, "t", copy_doubles(tr->t, tr->n, 0)) < 0 ||
        put_item(out, "s", copy_doubles(tr->s, tr->n, 4)) < 0 ||
        put_item(out, "event_t", copy_doubles(tr->et, tr->ne, 0)) < 0 ||
        put_item(out, "event_kind", copy_int8(tr->ekind, tr->ne)) < 0 ||
        put_item(out, "event_s", copy_doubles(tr->es, tr->ne, 4)) < 0 ||
        put_item(out, "steps", PyLong_FromSize_t(tr->steps)) < 0 ||
        put_item(out, "status", PyLong_FromLong(tr->status)) < 0 ||
        put_item(out, "fail_t", PyFloat_FromDouble(tr->fail_t)) < 0)
        Py_CLEAR(out);
    return out;
}

/*
 * simulate_creep(p, s0, t_end, t_eval, model, rtol, atol, max_steps)
 * -> {t, s, event_t, event_kind, event_s, steps, status, fail_t}; model:
 * CREEP_LINEAR or CREEP_TANH.
 */
static PyObject *py_simulate_creep(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL, *s0obj = NULL, *tevalobj = NULL, *out = NULL;
    PyArrayObject *teval = NULL;
    double pv[WS_NPHYS], s0[4], t_end, rtol, atol;
    int code;
    ws_creep_model model;
    unsigned long long max_steps;
    ws_creep_trajectory tr;
    memset(&tr, 0, sizeof tr);
    if (!PyArg_ParseTuple(args, "OOdOiddK:simulate_creep", &pobj, &s0obj, &t_end, &tevalobj,
                          &code, &rtol, &atol, &max_steps))
        return NULL;
    if (get_smooth_model(code, &model, "simulate_creep") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "simulate_creep: p") < 0 ||
        parse_vector(s0obj, s0, 4, "simulate_creep: s0") < 0)
        return NULL;
    const double *tev;
    size_t nev;
    if (get_teval(tevalobj, &teval, &tev, &nev) < 0) goto fail;
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_simulate_creep(&p, model, s0, t_end, tev, nev, rtol, atol, (size_t)max_steps,
                               &ws_py_interrupt, &tr);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "simulate_creep") < 0) goto fail;
    out = creep_result(&tr);
fail:
    Py_XDECREF(teval);
    ws_creep_trajectory_free(&tr);
    return out;
}

/*
 * creep_section(p, s0, t_end, t_transient, model, rtol, atol, max_steps, max_points)
 * -> the dict of simulate_creep with the section's points as (t, s); see
 * ws_creep_section.
 */
static PyObject *py_creep_section(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL, *s0obj = NULL, *out = NULL;
    double pv[WS_NPHYS], s0[4], t_end, t_tr, rtol, atol;
    int code;
    ws_creep_model model;
    unsigned long long max_steps, max_points;
    ws_creep_trajectory tr;
    memset(&tr, 0, sizeof tr);
    if (!PyArg_ParseTuple(args, "OOddiddKK:creep_section", &pobj, &s0obj, &t_end, &t_tr,
                          &code, &rtol, &atol, &max_steps, &max_points))
        return NULL;
    if (get_smooth_model(code, &model, "creep_section") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "creep_section: p") < 0 ||
        parse_vector(s0obj, s0, 4, "creep_section: s0") < 0)
        return NULL;
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_creep_section(&p, model, s0, t_end, t_tr, rtol, atol, (size_t)max_steps,
                              (size_t)max_points, &ws_py_interrupt, &tr);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "creep_section") == 0) out = creep_result(&tr);
    ws_creep_trajectory_free(&tr);
    return out;
}

/*
 * creep_flow(p, s0, T, model, rtol, atol, max_steps, variational)
 * -> {sT, phi, dsdv, steps, status}: variational 0: phi = dsdv = None;
 * 1: phi (4, 4) only; 2: phi and dsdv (4,).
 */
static PyObject *py_creep_flow(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL, *s0obj = NULL, *out = NULL;
    double pv[WS_NPHYS], s0[4], T, rtol, atol, y[4], m[16], d[4];
    int code, variational;
    ws_creep_model model;
    unsigned long long max_steps;
    if (!PyArg_ParseTuple(args, "OOdiddKi:creep_flow", &pobj, &s0obj, &T, &code, &rtol, &atol,
                          &max_steps, &variational))
        return NULL;
    if (get_smooth_model(code, &model, "creep_flow") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "creep_flow: p") < 0 ||
        parse_vector(s0obj, s0, 4, "creep_flow: s0") < 0)
        return NULL;
    if (variational < 0 || variational > 2) {
        PyErr_SetString(PyExc_ValueError, "creep_flow: variational must be 0, 1 or 2");
        return NULL;
    }
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    size_t steps = 0;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_creep_flow(&p, model, s0, T, rtol, atol, (size_t)max_steps, &ws_py_interrupt, y,
                           variational ? m : NULL, variational == 2 ? d : NULL, &steps);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "creep_flow") < 0) return NULL;
    if ((out = PyDict_New()) == NULL) return NULL;
    if (put_item(out, "sT", copy_doubles(y, 4, 0)) < 0 ||
        put_item(out, "phi", variational ? copy_doubles(m, 4, 4) : Py_NewRef(Py_None)) < 0 ||
        put_item(out, "dsdv", variational == 2 ? copy_doubles(d, 4, 0) : Py_NewRef(Py_None)) < 0 ||
        put_item(out, "steps", PyLong_FromSize_t(steps)) < 0 ||
        put_item(out, "status", PyLong_FromLong(status)) < 0)
        Py_CLEAR(out);
    return out;
}

/* A new (4,) complex128 array from real and imaginary parts. */
static PyObject *copy_complex4(const double re[4], const double im[4])
{
    npy_intp dims[1] = {4};
    PyObject *arr = PyArray_SimpleNew(1, dims, NPY_CDOUBLE);
    if (arr == NULL) return NULL;
    double *d = (double *)PyArray_DATA((PyArrayObject *)arr);
    for (int i = 0; i < 4; i++) {
        d[2 * i] = re[i];
        d[2 * i + 1] = im[i];
    }
    return arr;
}

/*
 * creep_lyapunov(p, s0, model, t_transient, t_end, n_transient, n_average, rtol, atol,
 *                max_steps, history) -> {sums, running, status, fail_t, fail_s};
 * see ws_creep_lyapunov (running: (n_average, 4) with history, else None).
 */
static PyObject *py_creep_lyapunov(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL, *s0obj = NULL, *out = NULL, *running = NULL;
    double pv[WS_NPHYS], s0[4], t_tr, t_end, rtol, atol, sums[4], fail_t, fail_s[4] = {0.0};
    int code, history;
    unsigned long long n_tr, n_avg, max_steps;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "OOiddKKddKp:creep_lyapunov", &pobj, &s0obj, &code, &t_tr,
                          &t_end, &n_tr, &n_avg, &rtol, &atol, &max_steps, &history))
        return NULL;
    if (get_smooth_model(code, &model, "creep_lyapunov") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "creep_lyapunov: p") < 0 ||
        parse_vector(s0obj, s0, 4, "creep_lyapunov: s0") < 0)
        return NULL;
    if (n_avg == 0 || n_avg > (unsigned long long)(NPY_MAX_INTP / 4) || n_tr > SIZE_MAX - n_avg) {
        PyErr_SetString(PyExc_ValueError, "creep_lyapunov: n_average must be in [1, 2**61)");
        return NULL;
    }
    double *rows = NULL;
    if (history) {
        npy_intp dims[2] = {(npy_intp)n_avg, 4};
        if ((running = PyArray_SimpleNew(2, dims, NPY_DOUBLE)) == NULL) return NULL;
        rows = (double *)PyArray_DATA((PyArrayObject *)running);
    }
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_creep_lyapunov(&p, model, s0, t_tr, t_end, (size_t)n_tr, (size_t)n_avg, rtol,
                               atol, (size_t)max_steps, &ws_py_interrupt, sums, rows, &fail_t,
                               fail_s);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "creep_lyapunov") < 0) {
        Py_XDECREF(running);
        return NULL;
    }
    if ((out = PyDict_New()) == NULL) {
        Py_XDECREF(running);
        return NULL;
    }
    /* running first: put_item takes the reference whatever happens */
    if (put_item(out, "running", running ? running : Py_NewRef(Py_None)) < 0 ||
        put_item(out, "sums", copy_doubles(sums, 4, 0)) < 0 ||
        put_item(out, "status", PyLong_FromLong(status)) < 0 ||
        put_item(out, "fail_t", PyFloat_FromDouble(fail_t)) < 0 ||
        put_item(out, "fail_s", copy_doubles(fail_s, 4, 0)) < 0)
        Py_CLEAR(out);
    return out;
}

/*
 * linear_critical_speed(p, v_max, rtol) -> float; see ws_linear_critical_speed
 * (ValueError naming p where the linear model's matrix is not finite).
 */
static PyObject *py_linear_critical_speed(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL;
    double pv[WS_NPHYS], v_max, rtol, v_crit;
    if (!PyArg_ParseTuple(args, "Odd:linear_critical_speed", &pobj, &v_max, &rtol)) return NULL;
    if (parse_vector(pobj, pv, WS_NPHYS, "linear_critical_speed: p") < 0) return NULL;
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_linear_critical_speed(&p, v_max, rtol, &v_crit);
    Py_END_ALLOW_THREADS
    if (status == WS_EDOMAIN) {
        PyErr_SetString(PyExc_ValueError,
                        "p: the linear model's matrix overflows (is not finite) at these "
                        "parameters and speeds; they are outside any physical range");
        return NULL;
    }
    if (ws_py_raise_status(status, "linear_critical_speed") < 0) return NULL;
    return PyFloat_FromDouble(v_crit);
}

/*
 * hopf_point(p, model, v0, omega0, q0_re, q0_im)
 * -> {v, omega, l1, q, p, iterations, status}; see ws_hopf_point.
 */
static PyObject *py_hopf_point(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL, *qrobj = NULL, *qiobj = NULL, *out = NULL;
    double pv[WS_NPHYS], qr[4], qi[4], v0, w0;
    int code;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "OiddOO:hopf_point", &pobj, &code, &v0, &w0, &qrobj, &qiobj))
        return NULL;
    if (get_smooth_model(code, &model, "hopf_point") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "hopf_point: p") < 0 ||
        parse_vector(qrobj, qr, 4, "hopf_point: q0_re") < 0 ||
        parse_vector(qiobj, qi, 4, "hopf_point: q0_im") < 0)
        return NULL;
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    ws_hopf h;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_hopf_point(&p, model, v0, w0, qr, qi, &h);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "hopf_point") < 0) return NULL;
    if ((out = PyDict_New()) == NULL) return NULL;
    if (put_item(out, "v", PyFloat_FromDouble(h.v)) < 0 ||
        put_item(out, "omega", PyFloat_FromDouble(h.omega)) < 0 ||
        put_item(out, "l1", PyFloat_FromDouble(h.l1)) < 0 ||
        put_item(out, "q", copy_complex4(h.q_re, h.q_im)) < 0 ||
        put_item(out, "p", copy_complex4(h.p_re, h.p_im)) < 0 ||
        put_item(out, "iterations", PyLong_FromLong(h.iterations)) < 0 ||
        put_item(out, "status", PyLong_FromLong(status)) < 0)
        Py_CLEAR(out);
    return out;
}

/* A dict {v, omega, l1, q, p} of one Hopf point (NULL on error). */
static PyObject *hopf_dict(const ws_hopf *h)
{
    PyObject *out = PyDict_New();
    if (out == NULL) return NULL;
    if (put_item(out, "v", PyFloat_FromDouble(h->v)) < 0 ||
        put_item(out, "omega", PyFloat_FromDouble(h->omega)) < 0 ||
        put_item(out, "l1", PyFloat_FromDouble(h->l1)) < 0 ||
        put_item(out, "q", copy_complex4(h->q_re, h->q_im)) < 0 ||
        put_item(out, "p", copy_complex4(h->p_re, h->p_im)) < 0)
        Py_CLEAR(out);
    return out;
}

/* The parameter vector, the model and a converged start from a guess
 * (v0, omega0, q0): shared by hopf_curve and hopf_bautin. */
static int hopf_start(PyObject *pobj, int code, double v0, double w0, PyObject *qrobj,
                      PyObject *qiobj, const char *fname, double pv[WS_NPHYS],
                      ws_creep_model *model, ws_hopf *h)
{
    double qr[4], qi[4];
    if (get_smooth_model(code, model, fname) < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, fname) < 0 ||
        parse_vector(qrobj, qr, 4, fname) < 0 || parse_vector(qiobj, qi, 4, fname) < 0)
        return -1;
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_hopf_point(&p, *model, v0, w0, qr, qi, h);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, fname) < 0) return -1;
    if (status != WS_OK) {
        PyErr_Format(PyExc_ValueError, "%s: the start does not converge to a Hopf point (%s)",
                     fname, ws_status_message(status));
        return -1;
    }
    return 0;
}

/*
 * hopf_curve(p, model, field, values, v0, omega0, q0_re, q0_im)
 * -> {v, omega, l1 (n,), q (n, 4) complex, status (n,) int8}; see ws_hopf_curve.
 * The start (v0, omega0, q0) is first converged at p.
 */
static PyObject *py_hopf_curve(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj, *vobj, *qrobj, *qiobj, *out = NULL;
    double pv[WS_NPHYS], v0, w0;
    int code, field;
    ws_creep_model model;
    ws_hopf start;
    if (!PyArg_ParseTuple(args, "OiiOddOO:hopf_curve", &pobj, &code, &field, &vobj, &v0, &w0,
                          &qrobj, &qiobj))
        return NULL;
    if (field < 0 || field >= WS_NPHYS || field == WS_P_V) {
        PyErr_Format(PyExc_ValueError, "hopf_curve: field must index a parameter other "
                     "than the speed, got %d", field);
        return NULL;
    }
    if (hopf_start(pobj, code, v0, w0, qrobj, qiobj, "hopf_curve", pv, &model, &start) < 0)
        return NULL;
    PyArrayObject *arr = (PyArrayObject *)PyArray_FROM_OTF(vobj, NPY_DOUBLE,
                                                           NPY_ARRAY_IN_ARRAY);
    if (arr == NULL) return NULL;
    if (PyArray_NDIM(arr) != 1) {
        Py_DECREF(arr);
        PyErr_SetString(PyExc_ValueError, "hopf_curve: values must be 1-D");
        return NULL;
    }
    const size_t n = (size_t)PyArray_DIM(arr, 0);
    const double *values = (const double *)PyArray_DATA(arr);
    ws_hopf *h = PyMem_RawCalloc(n > 0 ? n : 1, sizeof *h);
    int *st = PyMem_RawCalloc(n > 0 ? n : 1, sizeof *st);
    double *buf = PyMem_RawCalloc(n > 0 ? 3 * n : 1, sizeof *buf);
    signed char *st8 = PyMem_RawCalloc(n > 0 ? n : 1, 1);
    if (h == NULL || st == NULL || buf == NULL || st8 == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_hopf_curve(pv, model, field, values, n, &start, &ws_py_interrupt, h, st);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "hopf_curve") < 0) goto done;
    npy_intp dims[2] = {(npy_intp)n, 4};
    PyObject *q = PyArray_SimpleNew(2, dims, NPY_CDOUBLE);
    if (q == NULL) goto done;
    double *qd = (double *)PyArray_DATA((PyArrayObject *)q);
    for (size_t i = 0; i < n; i++) {
        buf[i] = h[i].v;
        buf[n + i] = h[i].omega;
        buf[2 * n + i] = h[i].l1;
        st8[i] = (signed char)st[i];
        for (int k = 0; k < 4; k++) {
            qd[8 * i + 2 * (size_t)k] = h[i].q_re[k];
            qd[8 * i + 2 * (size_t)k + 1] = h[i].q_im[k];
        }
    }
    if ((out = PyDict_New()) == NULL) {
        Py_DECREF(q);
        goto done;
    }
    if (put_item(out, "v", copy_doubles(buf, n, 0)) < 0 ||
        put_item(out, "omega", copy_doubles(buf + n, n, 0)) < 0 ||
        put_item(out, "l1", copy_doubles(buf + 2 * n, n, 0)) < 0 ||
        put_item(out, "q", q) < 0 ||
        put_item(out, "status", copy_int8(st8, n)) < 0)
        Py_CLEAR(out);
done:
    Py_DECREF(arr);
    PyMem_RawFree(h);
    PyMem_RawFree(st);
    PyMem_RawFree(buf);
    PyMem_RawFree(st8);
    return out;
}

/*
 * hopf_bautin(p, model, field, a, b, (v_a, omega_a, q_re_a, q_im_a), (v_b, ...))
 * -> {par, v, omega, l1, q, p}; the two ends are first converged at
 * p[field] = a and b.  See ws_hopf_bautin.
 */
static PyObject *py_hopf_bautin(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj, *qra, *qia, *qrb, *qib;
    double pv[WS_NPHYS], a, b, va, wa, vb, wb, par;
    int code, field;
    ws_creep_model model;
    ws_hopf ha, hb, hc;
    if (!PyArg_ParseTuple(args, "Oiidd(ddOO)(ddOO):hopf_bautin", &pobj, &code, &field, &a, &b,
                          &va, &wa, &qra, &qia, &vb, &wb, &qrb, &qib))
        return NULL;
    if (field < 0 || field >= WS_NPHYS || field == WS_P_V) {
        PyErr_Format(PyExc_ValueError, "hopf_bautin: field must index a parameter other "
                     "than the speed, got %d", field);
        return NULL;
    }
    if (parse_vector(pobj, pv, WS_NPHYS, "hopf_bautin: p") < 0) return NULL;
    pv[field] = a;
    PyObject *pa = copy_doubles(pv, WS_NPHYS, 0);
    if (pa == NULL) return NULL;
    int rc = hopf_start(pa, code, va, wa, qra, qia, "hopf_bautin", pv, &model, &ha);
    Py_DECREF(pa);
    if (rc < 0) return NULL;
    pv[field] = b;
    PyObject *pb = copy_doubles(pv, WS_NPHYS, 0);
    if (pb == NULL) return NULL;
    rc = hopf_start(pb, code, vb, wb, qrb, qib, "hopf_bautin", pv, &model, &hb);
    Py_DECREF(pb);
    if (rc < 0) return NULL;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_hopf_bautin(pv, model, field, a, b, &ha, &hb, &par, &hc);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "hopf_bautin") < 0) return NULL;
    if (status != WS_OK) {
        PyErr_Format(PyExc_ValueError, "hopf_bautin: %s", ws_status_message(status));
        return NULL;
    }
    PyObject *out = hopf_dict(&hc);
    if (out != NULL && put_item(out, "par", PyFloat_FromDouble(par)) < 0) Py_CLEAR(out);
    return out;
}

/*
 * slip_variational(q, z1, t_max, u_stop, rtol, atol, max_steps)
 * -> {z2, phi (4, 4), elapsed, steps, status}; see ws_slip_variational.
 */
static PyObject *py_slip_variational(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj = NULL, *z1obj = NULL, *out = NULL;
    double qv[WS_NNORM], z1[4], t_max, u_stop, zo[4], m[16], elapsed;
    unsigned long long max_steps;
    ws_sim_options opt;
    ws_sim_options_default(&opt);
    opt.interrupt = ws_py_interrupt;
    if (!PyArg_ParseTuple(args, "OOddddK:slip_variational", &qobj, &z1obj, &t_max, &u_stop,
                          &opt.rtol, &opt.atol, &max_steps))
        return NULL;
    opt.max_steps = (size_t)max_steps;
    if (parse_vector(qobj, qv, WS_NNORM, "slip_variational: q") < 0 ||
        parse_vector(z1obj, z1, 4, "slip_variational: z1") < 0)
        return NULL;
    ws_normalized q;
    ws_normalized_load(&q, qv);
    size_t steps = 0;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_slip_variational(&q, z1, t_max, u_stop, &opt, zo, m, &elapsed, &steps);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "slip_variational") < 0) return NULL;
    if ((out = PyDict_New()) == NULL) return NULL;
    if (put_item(out, "z2", copy_doubles(zo, 4, 0)) < 0 ||
        put_item(out, "phi", copy_doubles(m, 4, 4)) < 0 ||
        put_item(out, "elapsed", PyFloat_FromDouble(elapsed)) < 0 ||
        put_item(out, "steps", PyLong_FromSize_t(steps)) < 0 ||
        put_item(out, "status", PyLong_FromLong(status)) < 0)
        Py_CLEAR(out);
    return out;
}

/* ---- the continuation of periodic orbits (shooting.c) ------------------- */

/* A new float64 array of shape (n, d1[, d2]) holding a copy of the data. */
static PyObject *copy_shaped(const double *src, size_t n, npy_intp d1, npy_intp d2)
{
    npy_intp dims[3] = {(npy_intp)n, d1, d2};
    PyObject *arr = PyArray_SimpleNew(d2 > 0 ? 3 : 2, dims, NPY_DOUBLE);
    if (arr == NULL) return NULL;
    if (n > 0) memcpy(PyArray_DATA((PyArrayObject *)arr), src,
                      n * (size_t)(d1 * (d2 > 0 ? d2 : 1)) * sizeof(double));
    return arr;
}

static PyObject *copy_ints(const int *src, size_t n)
{
    npy_intp dims[1] = {(npy_intp)n};
    PyObject *arr = PyArray_SimpleNew(1, dims, NPY_INT32);
    if (arr == NULL) return NULL;
    int32_t *d = (int32_t *)PyArray_DATA((PyArrayObject *)arr);
    for (size_t i = 0; i < n; i++) d[i] = (int32_t)src[i];
    return arr;
}

/* The unknowns x = X D (n x 6), the records' column k, of a list. */
static PyObject *unscaled(const ws_cont_list *l, const double *D)
{
    npy_intp dims[2] = {(npy_intp)l->n, WS_ORBIT_NX};
    PyObject *arr = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (arr == NULL) return NULL;
    double *x = (double *)PyArray_DATA((PyArrayObject *)arr);
    for (size_t i = 0; i < l->n * WS_ORBIT_NX; i++) x[i] = l->X[i] * D[i % WS_ORBIT_NX];
    return arr;
}

static PyObject *rec_column(const ws_cont_list *l, int k)
{
    npy_intp dims[1] = {(npy_intp)l->n};
    PyObject *arr = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
    if (arr == NULL) return NULL;
    double *x = (double *)PyArray_DATA((PyArrayObject *)arr);
    for (size_t i = 0; i < l->n; i++) x[i] = l->rec[i * l->nrec + k];
    return arr;
}

static PyObject *arc_dict(const ws_orbit_arc *b)
{
    PyObject *d = PyDict_New();
    if (d == NULL) return NULL;
    const ws_cont_list *P = &b->points, *E = &b->events;
    if (put_item(d, "x", unscaled(P, b->D)) < 0 ||
        put_item(d, "M", copy_shaped(P->aux, P->n, 4, 4)) < 0 ||
        put_item(d, "amplitude", rec_column(P, 0)) < 0 ||
        put_item(d, "iterations", copy_ints(P->iters, P->n)) < 0 ||
        put_item(d, "event_kind", copy_ints(E->kind, E->n)) < 0 ||
        put_item(d, "event_zero", copy_ints(E->zero, E->n)) < 0 ||
        put_item(d, "event_x", unscaled(E, b->D)) < 0 ||
        put_item(d, "event_M", copy_shaped(E->aux, E->n, 4, 4)) < 0 ||
        put_item(d, "event_amplitude", rec_column(E, 0)) < 0 ||
        put_item(d, "scale", copy_doubles(b->D, WS_ORBIT_NX, 0)) < 0 ||
        put_item(d, "parent", PyLong_FromLong(b->parent)) < 0 ||
        put_item(d, "parent_event", PyLong_FromLong(b->parent_event)) < 0)
        Py_CLEAR(d);
    return d;
}

/*
 * orbit_branch(p, x0, D, model, step, max_points, tol, v_lo, v_hi, doublings)
 * -> {status, start_failed, branches: [dict per branch, the first the
 * start's, each with its parent branch and event]}; ws_orbit_branch.
 */
static PyObject *py_orbit_branch(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj, *xobj, *dobj, *out = NULL, *list = NULL;
    double pv[WS_NPHYS], x0[WS_ORBIT_NX], D[WS_ORBIT_NX], step, tol, v_lo, v_hi;
    int code, doublings;
    Py_ssize_t max_points;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "OOOidndddi:orbit_branch", &pobj, &xobj, &dobj, &code, &step,
                          &max_points, &tol, &v_lo, &v_hi, &doublings))
        return NULL;
    if (get_smooth_model(code, &model, "orbit_branch") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "orbit_branch: p") < 0 ||
        parse_vector(xobj, x0, WS_ORBIT_NX, "orbit_branch: x0") < 0 ||
        parse_vector(dobj, D, WS_ORBIT_NX, "orbit_branch: D") < 0)
        return NULL;
    if (max_points < 1) {
        PyErr_SetString(PyExc_ValueError, "orbit_branch: max_points must be >= 1");
        return NULL;
    }
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    ws_orbit_branches br;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_orbit_branch(&p, model, x0, D, step, (size_t)max_points, tol, v_lo, v_hi,
                             doublings, &ws_py_interrupt, &br);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "orbit_branch") < 0) goto done;
    if ((list = PyList_New(0)) == NULL) goto done;
    for (size_t i = 0; i < br.n; i++) {
        PyObject *d = arc_dict(&br.b[i]);
        if (d == NULL || PyList_Append(list, d) < 0) {
            Py_XDECREF(d);
            goto done;
        }
        Py_DECREF(d);
    }
    if ((out = PyDict_New()) == NULL) goto done;
    if (put_item(out, "status", PyLong_FromLong(status)) < 0 ||
        put_item(out, "start_failed", PyBool_FromLong(br.start_failed)) < 0 ||
        put_item(out, "branches", Py_NewRef(list)) < 0)
        Py_CLEAR(out);
done:
    Py_XDECREF(list);
    ws_orbit_branches_free(&br);
    return out;
}

/* orbit_tests(A (5, 6), tau (6,), M (4, 4)) -> (4,) the test functions. */
static PyObject *py_orbit_tests(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *aobj, *tobj, *mobj;
    double A[5 * WS_ORBIT_NX], tau[WS_ORBIT_NX], M[16], f[WS_ORBIT_NTESTS];
    if (!PyArg_ParseTuple(args, "OOO:orbit_tests", &aobj, &tobj, &mobj) ||
        parse_vector(aobj, A, 5 * WS_ORBIT_NX, "orbit_tests: A") < 0 ||
        parse_vector(tobj, tau, WS_ORBIT_NX, "orbit_tests: tau") < 0 ||
        parse_vector(mobj, M, 16, "orbit_tests: M") < 0)
        return NULL;
    ws_orbit_tests(A, tau, M, f);
    return copy_doubles(f, WS_ORBIT_NTESTS, 0);
}


/*
 * fold_march(p, model, field, kind, delta, values, order, start, D, X0, tol)
 * -> {X (n, 6) scaled, NaN where not reached; reached (n,) bool}
 * (ws_orbit_fold_march; order: indices into values, start: a position in order).
 */
static PyObject *py_fold_march(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj, *vobj, *oobj, *dobj, *xobj, *out = NULL;
    PyArrayObject *vals = NULL, *Xarr = NULL, *rarr = NULL;
    double pv[WS_NPHYS], D[WS_ORBIT_NX], X0[WS_ORBIT_NX], delta, tol;
    int code, field, kind;
    Py_ssize_t start;
    ws_creep_model model;
    size_t *order = NULL;
    if (!PyArg_ParseTuple(args, "OiiidOOnOOd:fold_march", &pobj, &code, &field, &kind, &delta,
                          &vobj, &oobj, &start, &dobj, &xobj, &tol))
        return NULL;
    if (get_smooth_model(code, &model, "fold_march") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "fold_march: p") < 0 ||
        parse_vector(dobj, D, WS_ORBIT_NX, "fold_march: D") < 0 ||
        parse_vector(xobj, X0, WS_ORBIT_NX, "fold_march: X0") < 0)
        return NULL;
    vals = (PyArrayObject *)PyArray_FROM_OTF(vobj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (vals == NULL) goto done;
    const npy_intp nv = PyArray_SIZE(vals);
    npy_intp no = 0;
    if (PyArray_NDIM(vals) != 1 || get_order(oobj, nv, &order, &no, "fold_march") < 0)
        goto done;
    if (start < 0 || start >= no) {
        PyErr_SetString(PyExc_ValueError, "fold_march: values must be 1-D, start a position in "
                        "order");
        goto done;
    }
    npy_intp dims[2] = {nv, WS_ORBIT_NX};
    Xarr = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    rarr = (PyArrayObject *)PyArray_ZEROS(1, dims, NPY_BOOL, 0);
    if (Xarr == NULL || rarr == NULL) goto done;
    double *X = (double *)PyArray_DATA(Xarr);
    unsigned char *reached = (unsigned char *)PyArray_DATA(rarr);
    for (npy_intp i = 0; i < nv * WS_ORBIT_NX; i++) X[i] = NAN;
    const double *v = (const double *)PyArray_DATA(vals);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_orbit_fold_march(pv, model, field, kind, delta, v, order, (size_t)no,
                                 (size_t)start, D, X0, tol, &ws_py_interrupt, X, reached);
    Py_END_ALLOW_THREADS
    for (npy_intp i = 0; i < nv; i++)   /* the values not reached stay NaN */
        if (!reached[i])
            for (int j = 0; j < WS_ORBIT_NX; j++) X[i * WS_ORBIT_NX + j] = NAN;
    if (ws_py_raise_status(status, "fold_march") < 0) goto done;
    if ((out = PyDict_New()) == NULL) goto done;
    if (put_item(out, "X", Py_NewRef((PyObject *)Xarr)) < 0 ||
        put_item(out, "reached", Py_NewRef((PyObject *)rarr)) < 0 ||
        put_item(out, "status", PyLong_FromLong(status)) < 0)
        Py_CLEAR(out);
done:
    free(order);
    Py_XDECREF(vals);
    Py_XDECREF(Xarr);
    Py_XDECREF(rarr);
    return out;
}

/* ---- the Coulomb model's Lyapunov spectrum (lyapunov.c) ----------------- */

/* {times, running (count, n), status, **extra} from a history (freed). */
static PyObject *history_dict(ws_lyap_history *h, int status, Py_ssize_t fail_k)
{
    PyObject *out = PyDict_New();
    if (out != NULL &&
        (put_item(out, "times", copy_doubles(h->times, h->count, 0)) < 0 ||
         put_item(out, "running", copy_doubles(h->running, h->count, h->n)) < 0 ||
         put_item(out, "status", PyLong_FromLong(status)) < 0 ||
         put_item(out, "fail_k", PyLong_FromSsize_t(fail_k)) < 0))
        Py_CLEAR(out);
    ws_lyap_history_free(h);
    return out;
}

/* The options of the Lyapunov runs: rtol, atol, 10^8 steps, the rest default. */
static void lyap_options(ws_sim_options *opt, double rtol, double atol)
{
    ws_sim_options_default(opt);
    opt->interrupt = ws_py_interrupt;
    opt->rtol = rtol;
    opt->atol = atol;
    opt->max_steps = 100000000;
}

/* slip_lyapunov(q, z0, n_int, dt, rtol, atol) -> {times, running, status, fail_k, fail_z}. */
static PyObject *py_slip_lyapunov(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj, *zobj;
    double z0[4], dt, rtol, atol, fail_z[4] = {NAN, NAN, NAN, NAN};
    Py_ssize_t n_int;
    ws_normalized q;
    if (!PyArg_ParseTuple(args, "OOnddd:slip_lyapunov", &qobj, &zobj, &n_int, &dt, &rtol,
                          &atol) ||
        get_normalized(qobj, &q, "slip_lyapunov") < 0 ||
        parse_vector(zobj, z0, 4, "slip_lyapunov: z0") < 0)
        return NULL;
    if (n_int < 1) {
        PyErr_SetString(PyExc_ValueError, "slip_lyapunov: n_int must be >= 1");
        return NULL;
    }
    ws_sim_options opt;
    lyap_options(&opt, rtol, atol);
    ws_lyap_history h;
    size_t fail_k = 0;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_slip_lyapunov(&q, z0, (size_t)n_int, dt, &opt, &h, &fail_k, fail_z);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "slip_lyapunov") < 0) {
        ws_lyap_history_free(&h);
        return NULL;
    }
    PyObject *out = history_dict(&h, status, (Py_ssize_t)fail_k);
    if (out != NULL && put_item(out, "fail_z", copy_doubles(fail_z, 4, 0)) < 0) Py_CLEAR(out);
    return out;
}

/* cross_lyapunov(q, z_after (m, 4), t_after (m,), t_before (m - 1,), n_align, rtol, atol)
 * -> {times, running, status, fail_k}. */
static PyObject *py_cross_lyapunov(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj, *zobj, *aobj, *bobj, *out = NULL;
    PyArrayObject *z = NULL, *ta = NULL, *tb = NULL;
    double rtol, atol;
    Py_ssize_t n_align;
    ws_normalized q;
    if (!PyArg_ParseTuple(args, "OOOOndd:cross_lyapunov", &qobj, &zobj, &aobj, &bobj, &n_align,
                          &rtol, &atol) ||
        get_normalized(qobj, &q, "cross_lyapunov") < 0)
        return NULL;
    z = (PyArrayObject *)PyArray_FROM_OTF(zobj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    ta = (PyArrayObject *)PyArray_FROM_OTF(aobj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    tb = (PyArrayObject *)PyArray_FROM_OTF(bobj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (z == NULL || ta == NULL || tb == NULL) goto done;
    const npy_intp m = PyArray_SIZE(ta);
    if (PyArray_NDIM(z) != 2 || PyArray_DIM(z, 0) != m || PyArray_DIM(z, 1) != 4 ||
        PyArray_NDIM(ta) != 1 || PyArray_NDIM(tb) != 1 || PyArray_SIZE(tb) != m - 1 || m < 2 ||
        n_align < 0) {
        PyErr_SetString(PyExc_ValueError, "cross_lyapunov: z_after (m, 4), t_after (m,), "
                        "t_before (m - 1,) with m >= 2, n_align >= 0");
        goto done;
    }
    ws_sim_options opt;
    lyap_options(&opt, rtol, atol);
    ws_lyap_history h;
    size_t fail_k = 0;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_cross_lyapunov(&q, (size_t)m, (const double *)PyArray_DATA(z),
                               (const double *)PyArray_DATA(ta), (const double *)PyArray_DATA(tb),
                               (size_t)n_align, &opt, &h, &fail_k);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "cross_lyapunov") < 0) {
        ws_lyap_history_free(&h);
        goto done;
    }
    out = history_dict(&h, status, (Py_ssize_t)fail_k);
done:
    Py_XDECREF(z);
    Py_XDECREF(ta);
    Py_XDECREF(tb);
    return out;
}

/* stick_lyapunov(q, stick_t (m,), x0, y0, n_align, episodes) -> {times, running, status}
 * (the cycle maps at rtol 1e-11, atol 1e-13). */
static PyObject *py_stick_lyapunov(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj, *tobj, *out = NULL;
    PyArrayObject *t = NULL;
    double x0, y0;
    Py_ssize_t n_align, episodes;
    ws_normalized q;
    if (!PyArg_ParseTuple(args, "OOddnn:stick_lyapunov", &qobj, &tobj, &x0, &y0, &n_align,
                          &episodes) ||
        get_normalized(qobj, &q, "stick_lyapunov") < 0)
        return NULL;
    t = (PyArrayObject *)PyArray_FROM_OTF(tobj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (t == NULL) return NULL;
    const npy_intp m = PyArray_SIZE(t);
    if (PyArray_NDIM(t) != 1 || m < 2 || n_align < 0 || n_align >= m || episodes < 1) {
        PyErr_SetString(PyExc_ValueError, "stick_lyapunov: stick_t (m,) with m >= 2, "
                        "0 <= n_align < m, episodes >= 1");
        goto done;
    }
    ws_sim_options opt;
    lyap_options(&opt, WS_CORBIT_RTOL, WS_CORBIT_ATOL);
    opt.max_steps = 10000000;
    ws_lyap_history h;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_stick_lyapunov(&q, (size_t)m, (const double *)PyArray_DATA(t), x0, y0,
                               (size_t)n_align, (size_t)episodes, &opt, &h);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "stick_lyapunov") < 0) {
        ws_lyap_history_free(&h);
        goto done;
    }
    out = history_dict(&h, status, 0);
done:
    Py_XDECREF(t);
    return out;
}

/*
 * orbit_newton(p, model, s0, T, scale, tol, max_iter) -> {status, reason,
 * iterations, s0, T, sT, M (4, 4)} (ws_orbit_newton; a failed flow's status
 * is returned with the iterate where it failed).
 */
static PyObject *py_orbit_newton(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj, *sobj, *cobj, *out = NULL;
    double pv[WS_NPHYS], s0[4], T, scale[4], tol;
    int code;
    Py_ssize_t max_iter;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "OiOdOdn:orbit_newton", &pobj, &code, &sobj, &T, &cobj, &tol,
                          &max_iter) ||
        get_smooth_model(code, &model, "orbit_newton") < 0 ||
        parse_vector(pobj, pv, WS_NPHYS, "orbit_newton: p") < 0 ||
        parse_vector(sobj, s0, 4, "orbit_newton: s0") < 0 ||
        parse_vector(cobj, scale, 4, "orbit_newton: scale") < 0)
        return NULL;
    if (max_iter < 1) {
        PyErr_SetString(PyExc_ValueError, "orbit_newton: max_iter must be >= 1");
        return NULL;
    }
    ws_wheelset p;
    ws_wheelset_load(&p, pv);
    ws_orbit_newton_result r;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_orbit_newton(&p, model, s0, T, scale, tol, (size_t)max_iter, &ws_py_interrupt,
                             &r);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "orbit_newton") < 0) return NULL;
    if ((out = PyDict_New()) == NULL) return NULL;
    if (put_item(out, "status", PyLong_FromLong(status)) < 0 ||
        put_item(out, "reason", PyLong_FromLong(r.reason)) < 0 ||
        put_item(out, "iterations", PyLong_FromSize_t(r.iterations)) < 0 ||
        put_item(out, "s0", copy_doubles(r.s0, 4, 0)) < 0 ||
        put_item(out, "T", PyFloat_FromDouble(r.T)) < 0 ||
        put_item(out, "sT", copy_doubles(r.sT, 4, 0)) < 0 ||
        put_item(out, "M", copy_doubles(r.M, 4, 4)) < 0)
        Py_CLEAR(out);
    return out;
}

PyMethodDef ws_py_solver_methods[] = {
    {"orbit_newton", py_orbit_newton, METH_VARARGS,
     PyDoc_STR("A creep-model cycle by Newton shooting at fixed v (ws_orbit_newton).")},
    {"slip_lyapunov", py_slip_lyapunov, METH_VARARGS,
     PyDoc_STR("The Coulomb model's spectrum while slipping (ws_slip_lyapunov).")},
    {"cross_lyapunov", py_cross_lyapunov, METH_VARARGS,
     PyDoc_STR("The Coulomb model's spectrum crossing Sigma (ws_cross_lyapunov).")},
    {"stick_lyapunov", py_stick_lyapunov, METH_VARARGS,
     PyDoc_STR("The Coulomb model's spectrum over stick-to-stick episodes (ws_stick_lyapunov).")},
    {"fold_march", py_fold_march, METH_VARARGS,
     PyDoc_STR("The fold or grazing cycles marched over a chart's parameter (ws_orbit_fold_march).")},
    {"orbit_branch", py_orbit_branch, METH_VARARGS,
     PyDoc_STR("The branch tree of a creep-model cycle continued in v (ws_orbit_branch).")},
    {"orbit_tests", py_orbit_tests, METH_VARARGS,
     PyDoc_STR("The four test functions of a shooting point (ws_orbit_tests).")},
    {"creep_flow", py_creep_flow, METH_VARARGS,
     "creep_flow(p, s0, T, model, rtol, atol, max_steps, variational) -> "
     "{sT, phi, dsdv, steps, status}; the flow map and its derivatives."},
    {"slip_variational", py_slip_variational, METH_VARARGS,
     "slip_variational(q, z1, t_max, u_stop, rtol, atol, max_steps) -> "
     "{z2, phi, elapsed, steps, status}; eq (6) with its variational equations."},
    {"grazing_curve", py_grazing_curve, METH_VARARGS,
     "grazing_curve(q, field, values, omega_guess) -> {omega, above}; see "
     "wheelset.grazing_curve."},
    {"coulomb_orbit", py_coulomb_orbit, METH_VARARGS,
     PyDoc_STR("A Coulomb periodic orbit from a state (ws_coulomb_orbit).")},
    {"coulomb_family", py_coulomb_family, METH_VARARGS,
     PyDoc_STR("The slip-roll cycles over omega (ws_coulomb_family).")},
    {"slip_roll_cycle", py_slip_roll_cycle, METH_VARARGS,
     "slip_roll_cycle(q, x0, y0, n_stick, horizon, rtol, atol, max_events, eps_dep, eps_arr)"
     " -> {events, n_stick, X, period, stick, status, sim_status}; see ws_slip_roll_cycle."},
    {"creep_section", py_creep_section, METH_VARARGS,
     "creep_section(p, s0, t_end, t_transient, model, rtol, atol, max_steps, max_points) -> "
     "{t, s, event_t, event_kind, event_s, steps, status, fail_t}; see "
     "wheelset.poincare_section."},
    {"hopf_curve", py_hopf_curve, METH_VARARGS,
     "hopf_curve(p, model, field, values, v0, omega0, q0_re, q0_im) -> {v, omega, l1, q, "
     "status}; see wheelset.hopf_curve."},
    {"hopf_bautin", py_hopf_bautin, METH_VARARGS,
     "hopf_bautin(p, model, field, a, b, start_a, start_b) -> {par, v, omega, l1, q, p}; "
     "see wheelset.hopf_curve."},
    {"creep_lyapunov", py_creep_lyapunov, METH_VARARGS,
     "creep_lyapunov(p, s0, model, t_transient, t_end, n_transient, n_average, rtol, atol, "
     "max_steps, history) -> {sums, running, status, fail_t, fail_s}."},
    {"linear_critical_speed", py_linear_critical_speed, METH_VARARGS,
     "linear_critical_speed(p, v_max, rtol) -> float; see wheelset.linear_critical_speed."},
    {"hopf_point", py_hopf_point, METH_VARARGS,
     "hopf_point(p, model, v0, omega0, q0_re, q0_im) -> {v, omega, l1, q, p, iterations, "
     "status}; see wheelset.hopf_point."},
    {"simulate_creep", py_simulate_creep, METH_VARARGS,
     "simulate_creep(p, s0, t_end, t_eval, model, rtol, atol, max_steps) -> "
     "{t, s, event_t, event_kind, event_s, steps, status, fail_t}; see "
     "wheelset.simulate_creep."},
    {"simulate_many", py_simulate_many, METH_VARARGS,
     "simulate_many(q, z0s, t_end, t_eval, rtol, atol, max_events, max_steps, layer, band, "
     "threads) -> {z, n_events, event_counts, final_mode, status}; see wheelset.simulate_many."},
    {"simulate", py_simulate, METH_VARARGS,
     "simulate(q, z0, t_end, t_eval, rtol, atol, max_events, max_steps, layer, band, max_samples) -> "
     "{t, z, mode, events, steps, status, fail_t, fail_z}; see wheelset.simulate."},
    {"check_wheelset", py_check_wheelset, METH_VARARGS,
     "check_wheelset(values) -> None or the name of the first parameter that is not "
     "finite and positive (values: the 11 fields of Wheelset)."},
    {"check_normalized", py_check_normalized, METH_VARARGS,
     "check_normalized(values) -> None or the name of the first invalid parameter "
     "(omega >= 0, others > 0; values: the 6 fields of Normalized)."},
    {"status_message", py_status_message, METH_VARARGS,
     "status_message(status) -> the core's sentence for a status code."},
    {NULL, NULL, 0, NULL}};
