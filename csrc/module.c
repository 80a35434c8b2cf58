/*
 * module.c -- the CPython binding of the wheelset core: wheelset._core.
 *
 * The only file that knows Python and NumPy.  Pointwise functions are
 * exposed as NumPy generalized ufuncs, so NumPy supplies broadcasting,
 * casting (any dtype it can turn into float64, strided, Fortran-ordered,
 * byte-swapped), out= and the release of the GIL around the loops.  The
 * parameters travel as a core dimension: (6) for the normalised set
 * (Table 2), (11) for the physical one, in the order of wheelset.h.
 *
 * These ufuncs are private: the Python layer (wheelset/_args.py) checks and
 * names the arguments before calling them.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_23_API_VERSION
#include <numpy/arrayobject.h>
#include <numpy/ufuncobject.h>

#include <string.h>

#include "wheelset.h"

/* ---- strided element access ------------------------------------------ */

static inline double get_d(const char *p)
{
    double v;
    memcpy(&v, p, sizeof v);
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

/* ---- loops ------------------------------------------------------------ */

/* (6),(),()->()  slip function (12) */
static void loop_slip_function(char **args, npy_intp const *dim,
                               npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[4];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        put_d(args[3] + i * steps[3],
              ws_slip_function(&q, get_d(args[1] + i * steps[1]),
                               get_d(args[2] + i * steps[2])));
    }
}

/* (6),()->(),(),()  amplitude limits (13) */
static void loop_amplitude_limits(char **args, npy_intp const *dim,
                                  npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double a1, a2, am;
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        ws_amplitude_limits(&q, get_d(args[1] + i * steps[1]), &a1, &a2, &am);
        put_d(args[2] + i * steps[2], a1);
        put_d(args[3] + i * steps[3], a2);
        put_d(args[4] + i * steps[4], am);
    }
}

/* (6)->(),()  crossover frequencies (14) */
static void loop_crossover(char **args, npy_intp const *dim,
                           npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[3];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double w1, w2;
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        ws_crossover_frequencies(&q, &w1, &w2);
        put_d(args[1] + i * steps[1], w1);
        put_d(args[2] + i * steps[2], w2);
    }
}

/* (6)->()  regime of Figure 4, int8 */
static void loop_regime(char **args, npy_intp const *dim,
                        npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[2];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        *(npy_int8 *)(args[1] + i * steps[1]) = (npy_int8)ws_regime(&q);
    }
}

/* (6),(),(),()->()  a limit on Sigma, eq (10) or (11), chosen by data */
typedef struct {
    double (*f)(const ws_normalized *, double, double, double);
} limit_fn;

static void loop_limit(char **args, npy_intp const *dim,
                       npy_intp const *steps, void *data)
{
    const limit_fn *fn = (const limit_fn *)data;
    const npy_intp n = dim[0], sq = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        put_d(args[4] + i * steps[4],
              fn->f(&q, get_d(args[1] + i * steps[1]),
                    get_d(args[2] + i * steps[2]),
                    get_d(args[3] + i * steps[3])));
    }
}

/* (6),(),()->(),(),()  rolling exit time and point */
static void loop_rolling_exit(char **args, npy_intp const *dim,
                              npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[6];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double t, xe, ye;
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        ws_rolling_exit(&q, get_d(args[1] + i * steps[1]),
                        get_d(args[2] + i * steps[2]), &t, &xe, &ye);
        put_d(args[3] + i * steps[3], t);
        put_d(args[4] + i * steps[4], xe);
        put_d(args[5] + i * steps[5], ye);
    }
}

/* (6),(),()->(4),(4),(4),()  invariant directions on Sigma */
static void put_directions(char **args, npy_intp const *steps, npy_intp i,
                           const ws_directions *d)
{
    for (int k = 0; k < 4; k++) {
        put_d(args[3] + i * steps[3] + k * steps[8], d->phi[k]);
        put_d(args[4] + i * steps[4] + k * steps[9], d->udot[k]);
        put_d(args[5] + i * steps[5] + k * steps[10], d->dphi[k]);
    }
    const npy_intp count = d->count;
    memcpy(args[6] + i * steps[6], &count, sizeof count);
}

static void loop_limit_directions(char **args, npy_intp const *dim,
                                  npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[7];
    ws_normalized q;
    if (steps[0] != 0) {
        for (npy_intp i = 0; i < n; i++) {
            ws_directions d;
            ws_normalized_load(&q, args[0] + i * steps[0], sq);
            (void)ws_limit_directions(&q, get_d(args[1] + i * steps[1]),
                                      get_d(args[2] + i * steps[2]), &d);
            put_directions(args, steps, i, &d);
        }
        return;
    }
    /* one parameter set for the whole loop: WS_DIR_CHUNK points at a time
     * (ws_limit_directions_many: the same numbers, vectorised) */
    ws_normalized_load(&q, args[0], sq);
    double x[WS_DIR_CHUNK], y[WS_DIR_CHUNK];
    ws_directions d[WS_DIR_CHUNK];
    for (npy_intp i0 = 0; i0 < n; i0 += WS_DIR_CHUNK) {
        const npy_intp m = n - i0 < WS_DIR_CHUNK ? n - i0 : WS_DIR_CHUNK;
        for (npy_intp j = 0; j < m; j++) {
            x[j] = get_d(args[1] + (i0 + j) * steps[1]);
            y[j] = get_d(args[2] + (i0 + j) * steps[2]);
        }
        ws_limit_directions_many(&q, (size_t)m, x, y, d);
        for (npy_intp j = 0; j < m; j++) put_directions(args, steps, i0 + j, &d[j]);
    }
}

/* (6),(),()->()  repelling direction */
static void loop_repelling(char **args, npy_intp const *dim,
                           npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[4];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        put_d(args[3] + i * steps[3],
              ws_repelling_direction(&q, get_d(args[1] + i * steps[1]),
                                     get_d(args[2] + i * steps[2])));
    }
}

/* (6),(4)->(4)  a normalised vector field, eq (6) or (7), chosen by data */
typedef struct {
    void (*f)(const ws_normalized *, const double[4], double[4]);
} norm_field_fn;

static void loop_norm_field(char **args, npy_intp const *dim,
                            npy_intp const *steps, void *data)
{
    const norm_field_fn *fn = (const norm_field_fn *)data;
    const npy_intp n = dim[0], sq = steps[3], sz = steps[4], so = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double z[4], dz[4];
        ws_normalized_load(&q, args[0] + i * steps[0], sq);
        get_vec4(args[1] + i * steps[1], sz, z);
        fn->f(&q, z, dz);
        put_vec4(args[2] + i * steps[2], so, dz);
    }
}

/* (11),(4)->(4)  a physical map of the state: creep_rhs or to_normalized */
typedef struct {
    void (*f)(const ws_wheelset *, ws_creep_model, const double[4], double[4]);
    ws_creep_model model;
} phys_field_fn;

static void to_normalized_adapter(const ws_wheelset *p, ws_creep_model model,
                                  const double s[4], double z[4])
{
    (void)model;
    ws_to_normalized_state(p, s, z);
}

static void loop_phys_field(char **args, npy_intp const *dim,
                            npy_intp const *steps, void *data)
{
    const phys_field_fn *fn = (const phys_field_fn *)data;
    const npy_intp n = dim[0], sp = steps[3], ss = steps[4], so = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        double s[4], ds[4];
        ws_wheelset_load(&p, args[0] + i * steps[0], sp);
        get_vec4(args[1] + i * steps[1], ss, s);
        fn->f(&p, fn->model, s, ds);
        put_vec4(args[2] + i * steps[2], so, ds);
    }
}

/* (11),(4)->(4,4)  the Jacobian of a creep model, chosen by data */
typedef struct { ws_creep_model model; } jac_fn;

static void loop_creep_jacobian(char **args, npy_intp const *dim,
                                npy_intp const *steps, void *data)
{
    const jac_fn *fn = (const jac_fn *)data;
    const npy_intp n = dim[0], sp = steps[3], ss = steps[4], so0 = steps[5], so1 = steps[6];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        double s[4], jac[16];
        ws_wheelset_load(&p, args[0] + i * steps[0], sp);
        get_vec4(args[1] + i * steps[1], ss, s);
        ws_creep_jacobian(&p, fn->model, s, jac);
        char *o = args[2] + i * steps[2];
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) put_d(o + r * so0 + c * so1, jac[4 * r + c]);
    }
}

/* (11),(),()->(),()  creep forces of a model, chosen by data */
static void loop_creep_forces(char **args, npy_intp const *dim,
                              npy_intp const *steps, void *data)
{
    const jac_fn *fn = (const jac_fn *)data;
    const npy_intp n = dim[0], sp = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        double fx, fy;
        ws_wheelset_load(&p, args[0] + i * steps[0], sp);
        ws_creep_forces(&p, fn->model, get_d(args[1] + i * steps[1]),
                        get_d(args[2] + i * steps[2]), &fx, &fy);
        put_d(args[3] + i * steps[3], fx);
        put_d(args[4] + i * steps[4], fy);
    }
}

/* (11)->(6)  Table 2 normalisation; NaN for invalid parameters */
static void loop_normalize(char **args, npy_intp const *dim,
                           npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sp = steps[2], so = steps[3];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        ws_normalized q;
        ws_wheelset_load(&p, args[0] + i * steps[0], sp);
        char *o = args[1] + i * steps[1];
        if (ws_normalize(&p, &q) != WS_OK) {
            for (int k = 0; k < WS_NNORM; k++) put_d(o + k * so, NAN);
            continue;
        }
        const double v[WS_NNORM] = {q.omega, q.lam, q.eta,
                                    q.alpha_x, q.alpha_y, q.kappa};
        for (int k = 0; k < WS_NNORM; k++) put_d(o + k * so, v[k]);
    }
}

/* ---- ufunc table ------------------------------------------------------- */

/* Read-only after module load: the function pointers each ufunc carries. */
static limit_fn udot_fn = {ws_udot_limit};
static limit_fn uphidot_fn = {ws_uphidot_limit};
static norm_field_fn slipping_fn = {ws_slipping_rhs};
static norm_field_fn rolling_fn = {ws_rolling_rhs};
static phys_field_fn creep_linear_fn = {ws_creep_rhs, WS_CREEP_LINEAR};
static phys_field_fn creep_tanh_fn = {ws_creep_rhs, WS_CREEP_TANH};
static phys_field_fn to_norm_fn = {to_normalized_adapter, WS_CREEP_LINEAR};
static jac_fn jac_linear_fn = {WS_CREEP_LINEAR};
static jac_fn jac_tanh_fn = {WS_CREEP_TANH};
static jac_fn coulomb_fn = {WS_CREEP_COULOMB};

#define D NPY_DOUBLE
static char types_d2[] = {D, D};
static char types_d3[] = {D, D, D};
static char types_d4[] = {D, D, D, D};
static char types_d5[] = {D, D, D, D, D};
static char types_d6[] = {D, D, D, D, D, D};
static char types_regime[] = {D, NPY_INT8};
static char types_directions[] = {D, D, D, D, D, D, NPY_INTP};
#undef D

/* PyUFunc keeps the loop, data and types arrays it is given, so each ufunc's
 * arrays live here, in static storage that is never written. */
typedef struct {
    const char *name;
    PyUFuncGenericFunction loop[1];
    void *data[1];
    char *types;
    int nin, nout;
    const char *signature;
    const char *doc;
} ufunc_spec;

enum { N_UFUNCS = 20 };
static ufunc_spec specs[N_UFUNCS] = {
    {"slip_function", {loop_slip_function}, {NULL}, types_d4, 3, 1,
     "(6),(),()->()", "slip_function(q, x, y): eq (12), left minus right."},
    {"amplitude_limits", {loop_amplitude_limits}, {NULL}, types_d5, 2, 3,
     "(6),()->(),(),()", "amplitude_limits(q, omega) -> A_1, A_2, A_max: eq (13)."},
    {"crossover_frequencies", {loop_crossover}, {NULL}, types_d3, 1, 2,
     "(6)->(),()", "crossover_frequencies(q) -> omega_I, omega_II: eq (14)."},
    {"regime", {loop_regime}, {NULL}, types_regime, 1, 1,
     "(6)->()", "regime(q) -> 1, 2 or 3: the panel of Figure 4."},
    {"udot_limit", {loop_limit}, {&udot_fn}, types_d5, 4, 1,
     "(6),(),(),()->()", "udot_limit(q, phi, x, y): eq (11)."},
    {"uphidot_limit", {loop_limit}, {&uphidot_fn}, types_d5, 4, 1,
     "(6),(),(),()->()", "uphidot_limit(q, phi, x, y): eq (10)."},
    {"rolling_exit", {loop_rolling_exit}, {NULL}, types_d6, 3, 3,
     "(6),(),()->(),(),()", "rolling_exit(q, x, y) -> t, x_exit, y_exit."},
    {"limit_directions", {loop_limit_directions}, {NULL}, types_directions, 3, 4,
     "(6),(),()->(4),(4),(4),()",
     "limit_directions(q, x, y) -> phi, udot, dphi, count: roots of eq (10)."},
    {"repelling_direction", {loop_repelling}, {NULL}, types_d4, 3, 1,
     "(6),(),()->()", "repelling_direction(q, x, y): NaN inside (12)."},
    {"slipping_rhs", {loop_norm_field}, {&slipping_fn}, types_d3, 2, 1,
     "(6),(4)->(4)", "slipping_rhs(q, z): eq (6)."},
    {"rolling_rhs", {loop_norm_field}, {&rolling_fn}, types_d3, 2, 1,
     "(6),(4)->(4)", "rolling_rhs(q, z): eq (7)."},
    {"creep_rhs_linear", {loop_phys_field}, {&creep_linear_fn}, types_d3, 2, 1,
     "(11),(4)->(4)", "creep_rhs_linear(p, s): eqs (1), (2), (4)."},
    {"creep_rhs_tanh", {loop_phys_field}, {&creep_tanh_fn}, types_d3, 2, 1,
     "(11),(4)->(4)", "creep_rhs_tanh(p, s): eqs (1), (2), (3)."},
    {"to_normalized_state", {loop_phys_field}, {&to_norm_fn}, types_d3, 2, 1,
     "(11),(4)->(4)", "to_normalized_state(p, s): eq (2) and Table 2."},
    {"creep_jacobian_linear", {loop_creep_jacobian}, {&jac_linear_fn}, types_d3, 2, 1,
     "(11),(4)->(4,4)", "creep_jacobian_linear(p, s): d(ds/dt)/ds of eqs (1), (2), (4)."},
    {"creep_jacobian_tanh", {loop_creep_jacobian}, {&jac_tanh_fn}, types_d3, 2, 1,
     "(11),(4)->(4,4)", "creep_jacobian_tanh(p, s): d(ds/dt)/ds of eqs (1), (2), (3)."},
    {"creep_forces_linear", {loop_creep_forces}, {&jac_linear_fn}, types_d5, 3, 2,
     "(11),(),()->(),()", "creep_forces_linear(p, u_x, u_y) -> F_x, F_y: eq (4)."},
    {"creep_forces_tanh", {loop_creep_forces}, {&jac_tanh_fn}, types_d5, 3, 2,
     "(11),(),()->(),()", "creep_forces_tanh(p, u_x, u_y) -> F_x, F_y: eq (3)."},
    {"creep_forces_coulomb", {loop_creep_forces}, {&coulomb_fn}, types_d5, 3, 2,
     "(11),(),()->(),()", "creep_forces_coulomb(p, u_x, u_y) -> F_x, F_y: eq (5)."},
    {"normalize", {loop_normalize}, {NULL}, types_d2, 1, 1,
     "(11)->(6)", "normalize(p): Table 2; NaN for invalid parameters."},
};

static int add_ufunc(PyObject *module, ufunc_spec *s)
{
    PyObject *uf = PyUFunc_FromFuncAndDataAndSignature(
        s->loop, s->data, s->types, 1, s->nin, s->nout, PyUFunc_None,
        s->name, s->doc, 0, s->signature);
    if (uf == NULL) return -1;
    /* PyModule_AddObjectRef leaves the reference with us either way. */
    int rc = PyModule_AddObjectRef(module, s->name, uf);
    Py_DECREF(uf);
    return rc;
}

/* ---- plain functions --------------------------------------------------- */

static const char *const phys_names[WS_NPHYS] = {
    "m", "J", "b", "r", "h", "s_y", "s_psi", "C", "k_x", "k_y", "v"};
static const char *const norm_names[WS_NNORM] = {
    "omega", "lam", "eta", "alpha_x", "alpha_y", "kappa"};

/* Parse exactly `n` floats from a tuple of arguments. */
static int parse_doubles(PyObject *args, double *out, Py_ssize_t n,
                         const char *fname)
{
    if (!PyTuple_Check(args) || PyTuple_GET_SIZE(args) != n) {
        PyErr_Format(PyExc_TypeError, "%s() takes %zd float arguments",
                     fname, n);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(PyTuple_GET_ITEM(args, i));
        if (out[i] == -1.0 && PyErr_Occurred()) return -1;
    }
    return 0;
}

static PyObject *py_check_wheelset(PyObject *self, PyObject *args)
{
    (void)self;
    double v[WS_NPHYS];
    if (parse_doubles(args, v, WS_NPHYS, "check_wheelset") < 0) return NULL;
    ws_wheelset p;
    ws_wheelset_load(&p, (const char *)v, (ptrdiff_t)sizeof(double));
    int bad = -1;
    if (ws_wheelset_check(&p, &bad) == WS_OK) Py_RETURN_NONE;
    return PyUnicode_FromString(phys_names[bad]);
}

static PyObject *py_check_normalized(PyObject *self, PyObject *args)
{
    (void)self;
    double v[WS_NNORM];
    if (parse_doubles(args, v, WS_NNORM, "check_normalized") < 0) return NULL;
    ws_normalized q;
    ws_normalized_load(&q, (const char *)v, (ptrdiff_t)sizeof(double));
    int bad = -1;
    if (ws_normalized_check(&q, &bad) == WS_OK) Py_RETURN_NONE;
    return PyUnicode_FromString(norm_names[bad]);
}

/* Parse a sequence of exactly n floats (a parameter vector or a state). */
static int parse_vector(PyObject *obj, double *out, Py_ssize_t n, const char *what)
{
    PyObject *tup = PySequence_Tuple(obj);
    if (tup == NULL) return -1;
    const int bad = parse_doubles(tup, out, n, what);
    Py_DECREF(tup);
    return bad;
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

/* The one table from core status to Python exception, for the statuses that
 * are errors of the call itself (the numerical failures of a simulation are
 * returned to the Python layer, which raises SimulationError with context). */
static int raise_status(int status, const char *fname)
{
    switch (status) {
    case WS_EPARAM:
        PyErr_Format(PyExc_ValueError, "%s: invalid parameters", fname);
        return -1;
    case WS_EARG:
        PyErr_Format(PyExc_ValueError, "%s: invalid arguments", fname);
        return -1;
    case WS_ENOMEM:
        PyErr_NoMemory();
        return -1;
    default:
        return 0;
    }
}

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

/*
 * simulate(q, z0, t_end, t_eval, rtol, atol, max_events, max_steps, layer)
 * -> (t, z, mode, ev_t, ev_kind, ev_x, ev_y, ev_phi, steps, status, fail_t, fail_z)
 * q: 6 floats (tuple); z0: 4 floats; t_eval: None or a 1-D float array
 * (checked ascending in [0, t_end] by the caller).
 */
static PyObject *py_simulate(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj = NULL, *z0obj = NULL, *tevalobj = NULL;
    PyArrayObject *teval = NULL;
    PyObject *out = NULL, *t = NULL, *z = NULL, *mode = NULL;
    PyObject *et = NULL, *ek = NULL, *ex = NULL, *ey = NULL, *ephi = NULL;
    double t_end, qv[WS_NNORM], z0[4];
    unsigned long long max_events, max_steps;
    ws_sim_options opt;
    ws_trajectory tr;
    ws_trajectory_init(&tr);
    ws_sim_options_default(&opt);
    if (!PyArg_ParseTuple(args, "OOdOddKKd", &qobj, &z0obj, &t_end, &tevalobj, &opt.rtol,
                          &opt.atol, &max_events, &max_steps, &opt.layer))
        return NULL;
    opt.max_events = (size_t)max_events;
    opt.max_steps = (size_t)max_steps;
    if (parse_vector(qobj, qv, WS_NNORM, "simulate: q") < 0 ||
        parse_vector(z0obj, z0, 4, "simulate: z0") < 0)
        return NULL;
    const double *tev;
    size_t nev;
    if (get_teval(tevalobj, &teval, &tev, &nev) < 0) goto fail;
    ws_normalized q;
    ws_normalized_load(&q, (const char *)qv, (ptrdiff_t)sizeof(double));
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_simulate(&q, z0, t_end, tev, nev, &opt, &tr);
    Py_END_ALLOW_THREADS
    if (raise_status(status, "simulate") < 0) goto fail;
    if (!(t = copy_doubles(tr.t, tr.n, 0)) || !(z = copy_doubles(tr.z, tr.n, 4)) ||
        !(mode = copy_int8(tr.mode, tr.n)) || !(et = copy_doubles(tr.et, tr.ne, 0)) ||
        !(ek = copy_int8(tr.ekind, tr.ne)) || !(ex = copy_doubles(tr.ex, tr.ne, 0)) ||
        !(ey = copy_doubles(tr.ey, tr.ne, 0)) || !(ephi = copy_doubles(tr.ephi, tr.ne, 0)))
        goto fail;
    /* "N" steals the references: clear ours so fail: does not drop them again */
    out = Py_BuildValue("NNNNNNNNKid(dddd)", t, z, mode, et, ek, ex, ey, ephi,
                        (unsigned long long)tr.steps, tr.status, tr.fail_t, tr.fail_z[0],
                        tr.fail_z[1], tr.fail_z[2], tr.fail_z[3]);
    t = z = mode = et = ek = ex = ey = ephi = NULL;
fail:
    Py_XDECREF(teval);
    Py_XDECREF(t);
    Py_XDECREF(z);
    Py_XDECREF(mode);
    Py_XDECREF(et);
    Py_XDECREF(ek);
    Py_XDECREF(ex);
    Py_XDECREF(ey);
    Py_XDECREF(ephi);
    ws_trajectory_free(&tr);
    return out;
}

/*
 * simulate_many(q, z0s, t_end, t_eval, rtol, atol, max_events, max_steps, layer,
 *               threads) -> (z, n_events, event_counts, final_mode, status)
 * z0s: (N, 4) floats; t_eval: 1-D floats (checked by the caller).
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
    if (!PyArg_ParseTuple(args, "OOdOddKKdi", &qobj, &z0obj, &t_end, &tevalobj, &opt.rtol,
                          &opt.atol, &max_events, &max_steps, &opt.layer, &threads))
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
    npy_intp dz[3] = {n, ne, 4}, d1[1] = {n}, d3[2] = {n, 3};
    z = (PyArrayObject *)PyArray_SimpleNew(3, dz, NPY_DOUBLE);
    nev = (PyArrayObject *)PyArray_SimpleNew(1, d1, NPY_LONGLONG);
    counts = (PyArrayObject *)PyArray_SimpleNew(2, d3, NPY_LONGLONG);
    fmode = (PyArrayObject *)PyArray_SimpleNew(1, d1, NPY_INT8);
    status = (PyArrayObject *)PyArray_SimpleNew(1, d1, NPY_INT);
    if (!z || !nev || !counts || !fmode || !status) goto fail;
    ws_normalized q;
    ws_normalized_load(&q, (const char *)qv, (ptrdiff_t)sizeof(double));
    int rc;
    Py_BEGIN_ALLOW_THREADS
    rc = ws_simulate_many(&q, (size_t)n, (const double *)PyArray_DATA(z0s), t_end,
                          (const double *)PyArray_DATA(teval), (size_t)ne, &opt, threads,
                          (double *)PyArray_DATA(z), (long long *)PyArray_DATA(nev),
                          (long long *)PyArray_DATA(counts), (signed char *)PyArray_DATA(fmode),
                          (int *)PyArray_DATA(status));
    Py_END_ALLOW_THREADS
    if (raise_status(rc, "simulate_many") < 0) goto fail;
    result = Py_BuildValue("NNNNN", z, nev, counts, fmode, status);
    z = nev = counts = fmode = status = NULL;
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
 * simulate_creep(p, s0, t_end, t_eval, model, rtol, atol, max_steps)
 * -> (t, s, steps, status, fail_t); p: 11 floats, s0: 4 floats, model: 0 linear, 1 tanh.
 */
static PyObject *py_simulate_creep(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL, *s0obj = NULL, *tevalobj = NULL, *out = NULL, *t = NULL, *sa = NULL;
    PyArrayObject *teval = NULL;
    double pv[WS_NPHYS], s0[4], t_end, rtol, atol;
    int model;
    unsigned long long max_steps;
    ws_creep_trajectory tr;
    memset(&tr, 0, sizeof tr);
    if (!PyArg_ParseTuple(args, "OOdOiddK", &pobj, &s0obj, &t_end, &tevalobj, &model, &rtol,
                          &atol, &max_steps))
        return NULL;
    if (parse_vector(pobj, pv, WS_NPHYS, "simulate_creep: p") < 0 ||
        parse_vector(s0obj, s0, 4, "simulate_creep: s0") < 0)
        return NULL;
    const double *tev;
    size_t nev;
    if (get_teval(tevalobj, &teval, &tev, &nev) < 0) goto fail;
    ws_wheelset p;
    ws_wheelset_load(&p, (const char *)pv, (ptrdiff_t)sizeof(double));
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_simulate_creep(&p, model ? WS_CREEP_TANH : WS_CREEP_LINEAR, s0, t_end, tev,
                               nev, rtol, atol, (size_t)max_steps, &tr);
    Py_END_ALLOW_THREADS
    if (raise_status(status, "simulate_creep") < 0) goto fail;
    if (!(t = copy_doubles(tr.t, tr.n, 0)) || !(sa = copy_doubles(tr.s, tr.n, 4))) goto fail;
    out = Py_BuildValue("NNKid", t, sa, (unsigned long long)tr.steps, tr.status, tr.fail_t);
    t = sa = NULL;
fail:
    Py_XDECREF(teval);
    Py_XDECREF(t);
    Py_XDECREF(sa);
    ws_creep_trajectory_free(&tr);
    return out;
}

/*
 * creep_flow(p, s0, T, model, rtol, atol, max_steps, variational)
 * -> (sT, phi, dsdv, steps, status): variational 0: phi = dsdv = None;
 * 1: phi (4, 4) only; 2: phi and dsdv (4,).
 */
static PyObject *py_creep_flow(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *pobj = NULL, *s0obj = NULL, *sT = NULL, *phi = NULL, *dv = NULL;
    double pv[WS_NPHYS], s0[4], T, rtol, atol, y[4], m[16], d[4];
    int model, variational;
    unsigned long long max_steps;
    if (!PyArg_ParseTuple(args, "OOdiddKi", &pobj, &s0obj, &T, &model, &rtol, &atol,
                          &max_steps, &variational))
        return NULL;
    if (parse_vector(pobj, pv, WS_NPHYS, "creep_flow: p") < 0 ||
        parse_vector(s0obj, s0, 4, "creep_flow: s0") < 0)
        return NULL;
    if (variational < 0 || variational > 2) {
        PyErr_SetString(PyExc_ValueError, "creep_flow: variational must be 0, 1 or 2");
        return NULL;
    }
    ws_wheelset p;
    ws_wheelset_load(&p, (const char *)pv, (ptrdiff_t)sizeof(double));
    size_t steps = 0;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_creep_flow(&p, model ? WS_CREEP_TANH : WS_CREEP_LINEAR, s0, T, rtol, atol,
                           (size_t)max_steps, y, variational ? m : NULL,
                           variational == 2 ? d : NULL, &steps);
    Py_END_ALLOW_THREADS
    if (raise_status(status, "creep_flow") < 0) return NULL;
    if (!(sT = copy_doubles(y, 4, 0))) return NULL;
    if (variational) {
        if (!(phi = copy_doubles(m, 4, 4))) goto fail;
    } else {
        Py_INCREF(Py_None);
        phi = Py_None;
    }
    if (variational == 2) {
        if (!(dv = copy_doubles(d, 4, 0))) goto fail;
    } else {
        Py_INCREF(Py_None);
        dv = Py_None;
    }
    return Py_BuildValue("NNNKi", sT, phi, dv, (unsigned long long)steps, status);
fail:
    Py_XDECREF(sT);
    Py_XDECREF(phi);
    Py_XDECREF(dv);
    return NULL;
}

/*
 * slip_variational(q, z1, t_max, u_stop, rtol, atol, max_steps)
 * -> (z2, phi (4, 4), elapsed, steps, status); see ws_slip_variational.
 */
static PyObject *py_slip_variational(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *qobj = NULL, *z1obj = NULL, *z2 = NULL, *phi = NULL;
    double qv[WS_NNORM], z1[4], t_max, u_stop, zo[4], m[16], elapsed;
    unsigned long long max_steps;
    ws_sim_options opt;
    ws_sim_options_default(&opt);
    if (!PyArg_ParseTuple(args, "OOddddK", &qobj, &z1obj, &t_max, &u_stop, &opt.rtol, &opt.atol,
                          &max_steps))
        return NULL;
    opt.max_steps = (size_t)max_steps;
    if (parse_vector(qobj, qv, WS_NNORM, "slip_variational: q") < 0 ||
        parse_vector(z1obj, z1, 4, "slip_variational: z1") < 0)
        return NULL;
    ws_normalized q;
    ws_normalized_load(&q, (const char *)qv, (ptrdiff_t)sizeof(double));
    size_t steps = 0;
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ws_slip_variational(&q, z1, t_max, u_stop, &opt, zo, m, &elapsed, &steps);
    Py_END_ALLOW_THREADS
    if (raise_status(status, "slip_variational") < 0) return NULL;
    if (!(z2 = copy_doubles(zo, 4, 0))) return NULL;
    if (!(phi = copy_doubles(m, 4, 4))) {
        Py_DECREF(z2);
        return NULL;
    }
    return Py_BuildValue("NNdKi", z2, phi, elapsed, (unsigned long long)steps, status);
}

static PyMethodDef core_methods[] = {
    {"creep_flow", py_creep_flow, METH_VARARGS,
     "creep_flow(p, s0, T, model, rtol, atol, max_steps, variational) -> "
     "(sT, phi, dsdv, steps, status); the flow map and its derivatives (wheelset.orbits)."},
    {"slip_variational", py_slip_variational, METH_VARARGS,
     "slip_variational(q, z1, t_max, u_stop, rtol, atol, max_steps) -> "
     "(z2, phi, elapsed, steps, status); eq (6) with its variational equations."},
    {"simulate_creep", py_simulate_creep, METH_VARARGS,
     "simulate_creep(p, s0, t_end, t_eval, model, rtol, atol, max_steps) -> "
     "(t, s, steps, status, fail_t); see wheelset.simulate_creep."},
    {"simulate_many", py_simulate_many, METH_VARARGS,
     "simulate_many(q, z0s, t_end, t_eval, rtol, atol, max_events, max_steps, layer, "
     "threads) -> (z, n_events, event_counts, final_mode, status); see wheelset.simulate_many."},
    {"simulate", py_simulate, METH_VARARGS,
     "simulate(q, z0, t_end, t_eval, rtol, atol, max_events, max_steps, layer) -> tuple; "
     "see wheelset.simulate."},
    {"check_wheelset", py_check_wheelset, METH_VARARGS,
     "check_wheelset(m, J, b, r, h, s_y, s_psi, C, k_x, k_y, v) -> None or "
     "the name of the first parameter that is not finite and positive."},
    {"check_normalized", py_check_normalized, METH_VARARGS,
     "check_normalized(omega, lam, eta, alpha_x, alpha_y, kappa) -> None or "
     "the name of the first invalid parameter (omega >= 0, others > 0)."},
    {NULL, NULL, 0, NULL}};

/* ---- module ------------------------------------------------------------ */

static int core_exec(PyObject *module)
{
    if (_import_array() < 0) return -1;
    if (_import_umath() < 0) return -1;
    for (int i = 0; i < N_UFUNCS; i++) {
        if (add_ufunc(module, &specs[i]) < 0) return -1;
    }
    if (PyModule_AddIntConstant(module, "NPHYS", WS_NPHYS) < 0) return -1;
    if (PyModule_AddIntConstant(module, "NNORM", WS_NNORM) < 0) return -1;
    if (PyModule_AddIntConstant(module, "OK", WS_OK) < 0) return -1;
    if (PyModule_AddIntConstant(module, "EDOMAIN", WS_EDOMAIN) < 0) return -1;
    if (PyModule_AddIntConstant(module, "ESTEP", WS_ESTEP) < 0) return -1;
    if (PyModule_AddIntConstant(module, "EMAXSTEPS", WS_EMAXSTEPS) < 0) return -1;
    if (PyModule_AddIntConstant(module, "EMAXEVENTS", WS_EMAXEVENTS) < 0) return -1;
    return 0;
}

static PyModuleDef_Slot core_slots[] = {
    {Py_mod_exec, (void *)core_exec},
#ifdef Py_mod_multiple_interpreters
    {Py_mod_multiple_interpreters, Py_MOD_MULTIPLE_INTERPRETERS_NOT_SUPPORTED},
#endif
#ifdef Py_mod_gil
    {Py_mod_gil, Py_MOD_GIL_NOT_USED},
#endif
    {0, NULL}};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "wheelset._core",
    .m_doc = "C core of wheelset: closed forms, vector fields and solvers.",
    .m_size = 0,
    .m_methods = core_methods,
    .m_slots = core_slots,
};

PyMODINIT_FUNC PyInit__core(void) { return PyModuleDef_Init(&core_module); }
