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


/* ---- results ------------------------------------------------------------ */


static PyObject *copy_int8(const signed char *src, size_t n)
{
    npy_intp dims[1] = {(npy_intp)n};
    PyObject *arr = PyArray_SimpleNew(1, dims, NPY_INT8);
    if (arr == NULL) return NULL;
    if (n > 0) memcpy(PyArray_DATA((PyArrayObject *)arr), src, n);
    return arr;
}



static PyObject *state_tuple(const double z[4])
{
    return Py_BuildValue("(dddd)", z[0], z[1], z[2], z[3]);
}

/* A trajectory's arrays and counts: {t, <key> (n, 4), mode, events, steps,
 * nfev, status, fail_t, fail_z}; NULL with the exception set. */
static PyObject *trajectory_dict(PyObject *self, const ws_trajectory *tr, const char *key)
{
    PyObject *out = PyDict_New();
    if (out == NULL) return NULL;
    if (ws_py_put_item(out, "t", ws_py_copy_doubles(tr->t, tr->n, 0)) < 0 ||
        ws_py_put_item(out, key, ws_py_copy_doubles(tr->z, tr->n, 4)) < 0 ||
        ws_py_put_item(out, "mode", copy_int8(tr->mode, tr->n)) < 0 ||
        ws_py_put_item(out, "events", ws_py_events_array(self, tr, tr->ne)) < 0 ||
        ws_py_put_item(out, "steps", PyLong_FromSize_t(tr->steps)) < 0 ||
        ws_py_put_item(out, "nfev", PyLong_FromSize_t(tr->nfev)) < 0 ||
        ws_py_put_item(out, "status", PyLong_FromLong(tr->status)) < 0 ||
        ws_py_put_item(out, "fail_t", PyFloat_FromDouble(tr->fail_t)) < 0 ||
        ws_py_put_item(out, "fail_z", state_tuple(tr->fail_z)) < 0)
        Py_CLEAR(out);
    return out;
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
    if (ws_py_parse_vector(obj, v, n, fname) < 0) return NULL;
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
    if (ws_py_parse_vector(qobj, qv, WS_NNORM, "simulate: q") < 0 ||
        ws_py_parse_vector(z0obj, z0, 4, "simulate: z0") < 0)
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
    out = trajectory_dict(self, &tr, "z");
fail:
    Py_XDECREF(teval);
    ws_trajectory_free(&tr);
    return out;
}

/*
 * geom_simulate(p, s0, t_end, t_eval, rtol, atol, max_events, max_steps, layer, max_samples)
 * -> {t, s, mode, events, steps, nfev, status, fail_t, fail_z} (ws_geom_simulate; p a
 * wheelset with its geometry table)
 */
static PyObject *py_geom_simulate(PyObject *self, PyObject *args)
{
    PyObject *pobj = NULL, *s0obj = NULL, *tevalobj = NULL, *out = NULL;
    PyArrayObject *teval = NULL;
    double t_end, pv[WS_NPHYS], s0[4];
    unsigned long long max_events, max_steps, max_samples;
    ws_sim_options opt;
    ws_sim_options_default(&opt);
    opt.interrupt = ws_py_interrupt;
    ws_wheelset p;
    if (!PyArg_ParseTuple(args, "OOdOddKKdK:geom_simulate", &pobj, &s0obj, &t_end, &tevalobj,
                          &opt.rtol, &opt.atol, &max_events, &max_steps, &opt.layer,
                          &max_samples))
        return NULL;
    opt.max_events = (size_t)max_events;
    opt.max_steps = (size_t)max_steps;
    opt.max_samples = (size_t)max_samples;
    if (ws_py_get_wheelset(pobj, pv, &p, "geom_simulate") < 0 ||
        ws_py_parse_vector(s0obj, s0, 4, "geom_simulate: s0") < 0)
        return NULL;
    if (p.geom_n < 3) {
        PyErr_SetString(PyExc_ValueError, "geom_simulate: p must carry a geometry table");
        return NULL;
    }
    const double *tev;
    size_t nev;
    ws_trajectory tr;
    ws_trajectory_init(&tr);
    if (get_teval(tevalobj, &teval, &tev, &nev) < 0) goto fail;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_geom_simulate(&p, s0, t_end, tev, nev, &opt, &tr);
    Py_END_ALLOW_THREADS
    if (status == WS_EDOMAIN && tr.n == 0) {
        PyErr_SetString(PyExc_ValueError, "geom_simulate: s0: y is off the geometry table");
        goto fail;
    }
    if (ws_py_raise_status(status, "geom_simulate") < 0) goto fail;
    out = trajectory_dict(self, &tr, "s");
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
    if (ws_py_parse_vector(qobj, qv, WS_NNORM, "simulate_many: q") < 0) return NULL;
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
            if (ws_py_put_item(result, names[i], items[i]) < 0) {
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
    if (ws_py_parse_vector(qobj, qv, WS_NNORM, "slip_roll_cycle: q") < 0) return NULL;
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
    if (ws_py_put_item(out, "events", ws_py_events_array(self, &tr, tr.ne)) < 0 ||
        ws_py_put_cycle(out, &cyc) < 0 || ws_py_put_item(out, "status", PyLong_FromLong(status)) < 0 ||
        ws_py_put_item(out, "sim_status", PyLong_FromLong(tr.status)) < 0)
        Py_CLEAR(out);
fail:
    ws_trajectory_free(&tr);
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
    if (ws_py_parse_vector(qobj, qv, WS_NNORM, "grazing_curve: q") < 0) return NULL;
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
    if (ws_py_put_item(out, "omega", Py_NewRef(om)) < 0 || ws_py_put_item(out, "above", Py_NewRef(ab)) < 0)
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
    if (ws_py_put_item(out, "t", ws_py_copy_doubles(tr->t, tr->n, 0)) < 0 ||
        ws_py_put_item(out, "s", ws_py_copy_doubles(tr->s, tr->n, 4)) < 0 ||
        ws_py_put_item(out, "event_t", ws_py_copy_doubles(tr->et, tr->ne, 0)) < 0 ||
        ws_py_put_item(out, "event_kind", copy_int8(tr->ekind, tr->ne)) < 0 ||
        ws_py_put_item(out, "event_s", ws_py_copy_doubles(tr->es, tr->ne, 4)) < 0 ||
        ws_py_put_item(out, "steps", PyLong_FromSize_t(tr->steps)) < 0 ||
        ws_py_put_item(out, "status", PyLong_FromLong(tr->status)) < 0 ||
        ws_py_put_item(out, "fail_t", PyFloat_FromDouble(tr->fail_t)) < 0)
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
    ws_wheelset p;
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
    if (ws_py_get_smooth_model(code, &model, "simulate_creep") < 0 ||
        ws_py_get_wheelset(pobj, pv, &p, "simulate_creep") < 0 ||
        ws_py_parse_vector(s0obj, s0, 4, "simulate_creep: s0") < 0)
        return NULL;
    const double *tev;
    size_t nev;
    if (get_teval(tevalobj, &teval, &tev, &nev) < 0) goto fail;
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
    ws_wheelset p;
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
    if (ws_py_get_smooth_model(code, &model, "creep_section") < 0 ||
        ws_py_get_wheelset(pobj, pv, &p, "creep_section") < 0 ||
        ws_py_parse_vector(s0obj, s0, 4, "creep_section: s0") < 0)
        return NULL;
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
 * creep_basin(p, model, speeds, y_lo, y_hi, level, n_scan, t_end, tol, rtol, atol, max_steps)
 * -> {y_min, status} arrays over the speeds (1-D, one length); see ws_creep_basin and
 * wheelset.hunting_basin.  The speeds in one call, the GIL released around them all.
 */
static PyObject *py_creep_basin(PyObject *self, PyObject *args)
{
    (void)self;
    ws_wheelset p;
    PyObject *pobj = NULL, *o[4], *out = NULL;
    PyArrayObject *arr[4] = {NULL}, *ym = NULL, *sta = NULL;
    double pv[WS_NPHYS], t_end, tol, rtol, atol;
    int code;
    ws_creep_model model;
    unsigned long long max_steps, n_scan;
    if (!PyArg_ParseTuple(args, "OiOOOOKddddK:creep_basin", &pobj, &code, &o[0], &o[1], &o[2],
                          &o[3], &n_scan, &t_end, &tol, &rtol, &atol, &max_steps))
        return NULL;
    if (ws_py_get_smooth_model(code, &model, "creep_basin") < 0 ||
        ws_py_get_wheelset(pobj, pv, &p, "creep_basin") < 0)
        return NULL;
    for (int k = 0; k < 4; k++) {
        arr[k] = (PyArrayObject *)PyArray_FROM_OTF(o[k], NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
        if (arr[k] == NULL) goto done;
        if (PyArray_NDIM(arr[k]) != 1 || PyArray_SIZE(arr[k]) != PyArray_SIZE(arr[0])) {
            PyErr_SetString(PyExc_ValueError,
                            "creep_basin: speeds, y_lo, y_hi and level must be 1-D, one length");
            goto done;
        }
    }
    const npy_intp n = PyArray_SIZE(arr[0]);
    ym = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    sta = ym ? (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_INT32) : NULL;
    if (sta == NULL) goto done;
    const double *v = PyArray_DATA(arr[0]), *lo = PyArray_DATA(arr[1]), *hi = PyArray_DATA(arr[2]);
    const double *lv = PyArray_DATA(arr[3]);
    double *y = PyArray_DATA(ym);
    npy_int32 *st = PyArray_DATA(sta);
    int fatal = WS_OK;
    Py_BEGIN_ALLOW_THREADS
    for (npy_intp i = 0; i < n && fatal == WS_OK; i++) {
        ws_wheelset pi = p;
        pi.v = v[i];
        size_t steps;
        const int r = ws_creep_basin(&pi, model, lo[i], hi[i], (size_t)n_scan, t_end, lv[i], tol,
                                     rtol, atol, (size_t)max_steps, &ws_py_interrupt, &y[i],
                                     &steps);
        st[i] = r;
        if (r == WS_EINTR || r == WS_EARG || r == WS_EPARAM || r == WS_ENOMEM) fatal = r;
    }
    Py_END_ALLOW_THREADS
    if (fatal != WS_OK) {
        (void)ws_py_raise_status(fatal, "creep_basin");
        goto done;
    }
    out = Py_BuildValue("{s:O,s:O}", "y_min", (PyObject *)ym, "status", (PyObject *)sta);
done:
    for (int k = 0; k < 4; k++) Py_XDECREF(arr[k]);
    Py_XDECREF(ym);
    Py_XDECREF(sta);
    return out;
}

/*
 * creep_ramp(p, s0, decel, v_end, hold, model, rtol, atol, max_steps)
 * -> {t, s (the lateral maxima), event_t, event_kind, event_s, steps, status, fail_t,
 * s_end}; see ws_creep_ramp and wheelset.critical_speed.
 */
static PyObject *py_creep_ramp(PyObject *self, PyObject *args)
{
    (void)self;
    ws_wheelset p;
    PyObject *pobj = NULL, *s0obj = NULL, *out = NULL;
    double pv[WS_NPHYS], s0[4], decel, v_end, hold, rtol, atol, s_end[4];
    int code;
    ws_creep_model model;
    unsigned long long max_steps;
    ws_creep_trajectory tr;
    memset(&tr, 0, sizeof tr);
    if (!PyArg_ParseTuple(args, "OOdddiddK:creep_ramp", &pobj, &s0obj, &decel, &v_end, &hold,
                          &code, &rtol, &atol, &max_steps))
        return NULL;
    if (ws_py_get_smooth_model(code, &model, "creep_ramp") < 0 ||
        ws_py_get_wheelset(pobj, pv, &p, "creep_ramp") < 0 ||
        ws_py_parse_vector(s0obj, s0, 4, "creep_ramp: s0") < 0)
        return NULL;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_creep_ramp(&p, model, s0, decel, v_end, hold, rtol, atol, (size_t)max_steps,
                           &ws_py_interrupt, &tr, s_end);
    Py_END_ALLOW_THREADS
    if (status == WS_EINTR || status == WS_EARG || status == WS_EPARAM || status == WS_ENOMEM) {
        ws_creep_trajectory_free(&tr);
        (void)ws_py_raise_status(status, "creep_ramp");
        return NULL;
    }
    out = creep_result(&tr);   /* a failure of the integration is in its status */
    ws_creep_trajectory_free(&tr);
    if (out != NULL && ws_py_put_item(out, "s_end", ws_py_copy_doubles(s_end, 4, 0)) < 0)
        Py_CLEAR(out);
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
    ws_wheelset p;
    PyObject *pobj = NULL, *s0obj = NULL, *out = NULL;
    double pv[WS_NPHYS], s0[4], T, rtol, atol, y[4], m[16], d[4];
    int code, variational;
    ws_creep_model model;
    unsigned long long max_steps;
    if (!PyArg_ParseTuple(args, "OOdiddKi:creep_flow", &pobj, &s0obj, &T, &code, &rtol, &atol,
                          &max_steps, &variational))
        return NULL;
    if (ws_py_get_smooth_model(code, &model, "creep_flow") < 0 ||
        ws_py_get_wheelset(pobj, pv, &p, "creep_flow") < 0 ||
        ws_py_parse_vector(s0obj, s0, 4, "creep_flow: s0") < 0)
        return NULL;
    if (variational < 0 || variational > 2) {
        PyErr_SetString(PyExc_ValueError, "creep_flow: variational must be 0, 1 or 2");
        return NULL;
    }
    size_t steps = 0;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_creep_flow(&p, model, s0, T, rtol, atol, (size_t)max_steps, &ws_py_interrupt, y,
                           variational ? m : NULL, variational == 2 ? d : NULL, &steps);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "creep_flow") < 0) return NULL;
    if ((out = PyDict_New()) == NULL) return NULL;
    if (ws_py_put_item(out, "sT", ws_py_copy_doubles(y, 4, 0)) < 0 ||
        ws_py_put_item(out, "phi", variational ? ws_py_copy_doubles(m, 4, 4) : Py_NewRef(Py_None)) < 0 ||
        ws_py_put_item(out, "dsdv", variational == 2 ? ws_py_copy_doubles(d, 4, 0) : Py_NewRef(Py_None)) < 0 ||
        ws_py_put_item(out, "steps", PyLong_FromSize_t(steps)) < 0 ||
        ws_py_put_item(out, "status", PyLong_FromLong(status)) < 0)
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
    ws_wheelset p;
    PyObject *pobj = NULL, *s0obj = NULL, *out = NULL, *running = NULL;
    double pv[WS_NPHYS], s0[4], t_tr, t_end, rtol, atol, sums[4], fail_t, fail_s[4] = {0.0};
    int code, history;
    unsigned long long n_tr, n_avg, max_steps;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "OOiddKKddKp:creep_lyapunov", &pobj, &s0obj, &code, &t_tr,
                          &t_end, &n_tr, &n_avg, &rtol, &atol, &max_steps, &history))
        return NULL;
    if (ws_py_get_smooth_model(code, &model, "creep_lyapunov") < 0 ||
        ws_py_get_wheelset(pobj, pv, &p, "creep_lyapunov") < 0 ||
        ws_py_parse_vector(s0obj, s0, 4, "creep_lyapunov: s0") < 0)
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
    if (ws_py_put_item(out, "running", running ? running : Py_NewRef(Py_None)) < 0 ||
        ws_py_put_item(out, "sums", ws_py_copy_doubles(sums, 4, 0)) < 0 ||
        ws_py_put_item(out, "status", PyLong_FromLong(status)) < 0 ||
        ws_py_put_item(out, "fail_t", PyFloat_FromDouble(fail_t)) < 0 ||
        ws_py_put_item(out, "fail_s", ws_py_copy_doubles(fail_s, 4, 0)) < 0)
        Py_CLEAR(out);
    return out;
}

/*
 * creep_linearised(p, model) -> the (13,) parameters of the conical wheelset
 * whose linear model is the model's linearisation at s = 0 (ws_creep_linearised:
 * a geometry table's at y = 0, Polach's coefficients (kA + kS)/2 k).
 */
static PyObject *py_creep_linearised(PyObject *self, PyObject *args)
{
    (void)self;
    ws_wheelset p, pl;
    PyObject *pobj = NULL;
    double pv[WS_NPHYS];
    int code = WS_CREEP_LINEAR;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "Oi:creep_linearised", &pobj, &code)) return NULL;
    if (ws_py_get_wheelset(pobj, pv, &p, "creep_linearised") < 0 ||
        ws_py_get_smooth_model(code, &model, "creep_linearised") < 0)
        return NULL;
    ws_creep_linearised(&p, model, &pl);
    const double f[WS_NPHYS] = {pl.m, pl.J, pl.b, pl.r, pl.h, pl.s_y, pl.s_psi,
                                pl.C, pl.k_x, pl.k_y, pl.v, pl.delta, pl.k_f};
    PyObject *out = PyTuple_New(WS_NPHYS);
    if (out == NULL) return NULL;
    for (Py_ssize_t i = 0; i < WS_NPHYS; i++) {
        PyObject *x = PyFloat_FromDouble(f[i]);
        if (x == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        PyTuple_SET_ITEM(out, i, x);
    }
    return out;
}

/*
 * linear_critical_speed(p, v_max, rtol[, model]) -> float; see ws_linear_critical_speed,
 * of the model's linearisation (ws_creep_linearised; the linear model by default)
 * (ValueError naming p where the linear model's matrix is not finite).
 */
static PyObject *py_linear_critical_speed(PyObject *self, PyObject *args)
{
    (void)self;
    ws_wheelset p, pl;
    PyObject *pobj = NULL;
    double pv[WS_NPHYS], v_max, rtol, v_crit;
    int code = WS_CREEP_LINEAR;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "Odd|i:linear_critical_speed", &pobj, &v_max, &rtol, &code))
        return NULL;
    if (ws_py_get_wheelset(pobj, pv, &p, "linear_critical_speed") < 0 ||
        ws_py_get_smooth_model(code, &model, "linear_critical_speed") < 0)
        return NULL;
    int status;
    Py_BEGIN_ALLOW_THREADS
    ws_creep_linearised(&p, model, &pl);
    status = ws_linear_critical_speed(&pl, v_max, rtol, &v_crit);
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
    ws_wheelset p;
    PyObject *pobj = NULL, *qrobj = NULL, *qiobj = NULL, *out = NULL;
    double pv[WS_NPHYS], qr[4], qi[4], v0, w0;
    int code;
    ws_creep_model model;
    if (!PyArg_ParseTuple(args, "OiddOO:hopf_point", &pobj, &code, &v0, &w0, &qrobj, &qiobj))
        return NULL;
    if (ws_py_get_smooth_model(code, &model, "hopf_point") < 0 ||
        ws_py_get_wheelset(pobj, pv, &p, "hopf_point") < 0 ||
        ws_py_parse_vector(qrobj, qr, 4, "hopf_point: q0_re") < 0 ||
        ws_py_parse_vector(qiobj, qi, 4, "hopf_point: q0_im") < 0)
        return NULL;
    ws_hopf h;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_hopf_point(&p, model, v0, w0, qr, qi, &h);
    Py_END_ALLOW_THREADS
    if (ws_py_raise_status(status, "hopf_point") < 0) return NULL;
    if ((out = PyDict_New()) == NULL) return NULL;
    if (ws_py_put_item(out, "v", PyFloat_FromDouble(h.v)) < 0 ||
        ws_py_put_item(out, "omega", PyFloat_FromDouble(h.omega)) < 0 ||
        ws_py_put_item(out, "l1", PyFloat_FromDouble(h.l1)) < 0 ||
        ws_py_put_item(out, "q", copy_complex4(h.q_re, h.q_im)) < 0 ||
        ws_py_put_item(out, "p", copy_complex4(h.p_re, h.p_im)) < 0 ||
        ws_py_put_item(out, "iterations", PyLong_FromLong(h.iterations)) < 0 ||
        ws_py_put_item(out, "status", PyLong_FromLong(status)) < 0)
        Py_CLEAR(out);
    return out;
}

/* A dict {v, omega, l1, q, p} of one Hopf point (NULL on error). */
static PyObject *hopf_dict(const ws_hopf *h)
{
    PyObject *out = PyDict_New();
    if (out == NULL) return NULL;
    if (ws_py_put_item(out, "v", PyFloat_FromDouble(h->v)) < 0 ||
        ws_py_put_item(out, "omega", PyFloat_FromDouble(h->omega)) < 0 ||
        ws_py_put_item(out, "l1", PyFloat_FromDouble(h->l1)) < 0 ||
        ws_py_put_item(out, "q", copy_complex4(h->q_re, h->q_im)) < 0 ||
        ws_py_put_item(out, "p", copy_complex4(h->p_re, h->p_im)) < 0)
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
    if (ws_py_get_smooth_model(code, model, fname) < 0 ||
        ws_py_parse_vector(pobj, pv, WS_NPHYS, fname) < 0 ||
        ws_py_parse_vector(qrobj, qr, 4, fname) < 0 || ws_py_parse_vector(qiobj, qi, 4, fname) < 0)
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
    if (ws_py_put_item(out, "v", ws_py_copy_doubles(buf, n, 0)) < 0 ||
        ws_py_put_item(out, "omega", ws_py_copy_doubles(buf + n, n, 0)) < 0 ||
        ws_py_put_item(out, "l1", ws_py_copy_doubles(buf + 2 * n, n, 0)) < 0 ||
        ws_py_put_item(out, "q", q) < 0 ||
        ws_py_put_item(out, "status", copy_int8(st8, n)) < 0)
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
    if (ws_py_parse_vector(pobj, pv, WS_NPHYS, "hopf_bautin: p") < 0) return NULL;
    pv[field] = a;
    PyObject *pa = ws_py_copy_doubles(pv, WS_NPHYS, 0);
    if (pa == NULL) return NULL;
    int rc = hopf_start(pa, code, va, wa, qra, qia, "hopf_bautin", pv, &model, &ha);
    Py_DECREF(pa);
    if (rc < 0) return NULL;
    pv[field] = b;
    PyObject *pb = ws_py_copy_doubles(pv, WS_NPHYS, 0);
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
    if (out != NULL && ws_py_put_item(out, "par", PyFloat_FromDouble(par)) < 0) Py_CLEAR(out);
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
    if (ws_py_parse_vector(qobj, qv, WS_NNORM, "slip_variational: q") < 0 ||
        ws_py_parse_vector(z1obj, z1, 4, "slip_variational: z1") < 0)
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
    if (ws_py_put_item(out, "z2", ws_py_copy_doubles(zo, 4, 0)) < 0 ||
        ws_py_put_item(out, "phi", ws_py_copy_doubles(m, 4, 4)) < 0 ||
        ws_py_put_item(out, "elapsed", PyFloat_FromDouble(elapsed)) < 0 ||
        ws_py_put_item(out, "steps", PyLong_FromSize_t(steps)) < 0 ||
        ws_py_put_item(out, "status", PyLong_FromLong(status)) < 0)
        Py_CLEAR(out);
    return out;
}

/* ---- the continuation of periodic orbits (shooting.c) ------------------- */










/* ---- the Coulomb model's Lyapunov spectrum (lyapunov.c) ----------------- */







PyMethodDef ws_py_solver_methods[] = {
    {"creep_flow", py_creep_flow, METH_VARARGS,
     "creep_flow(p, s0, T, model, rtol, atol, max_steps, variational) -> "
     "{sT, phi, dsdv, steps, status}; the flow map and its derivatives."},
    {"slip_variational", py_slip_variational, METH_VARARGS,
     "slip_variational(q, z1, t_max, u_stop, rtol, atol, max_steps) -> "
     "{z2, phi, elapsed, steps, status}; eq (6) with its variational equations."},
    {"grazing_curve", py_grazing_curve, METH_VARARGS,
     "grazing_curve(q, field, values, omega_guess) -> {omega, above}; see "
     "wheelset.grazing_curve."},
    {"slip_roll_cycle", py_slip_roll_cycle, METH_VARARGS,
     "slip_roll_cycle(q, x0, y0, n_stick, horizon, rtol, atol, max_events, eps_dep, eps_arr)"
     " -> {events, n_stick, X, period, stick, status, sim_status}; see ws_slip_roll_cycle."},
    {"creep_basin", py_creep_basin, METH_VARARGS,
     "creep_basin(p, model, speeds, y_lo, y_hi, level, n_scan, t_end, tol, rtol, atol, "
     "max_steps) -> {y_min, status}; see wheelset.hunting_basin."},
    {"creep_ramp", py_creep_ramp, METH_VARARGS,
     "creep_ramp(p, s0, decel, v_end, hold, model, rtol, atol, max_steps) -> {t, s, event_t, "
     "event_kind, event_s, steps, status, fail_t, s_end}; see wheelset.critical_speed."},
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
    {"creep_linearised", py_creep_linearised, METH_VARARGS,
     "creep_linearised(p, model) -> (13,) the linearisation's conical parameters"},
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
    {"geom_simulate", py_geom_simulate, METH_VARARGS,
     PyDoc_STR("The Coulomb model on a geometry table (ws_geom_simulate).")},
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
