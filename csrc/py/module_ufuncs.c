/*
 * module_ufuncs.c -- the core's pointwise functions as NumPy generalized
 * ufuncs, so NumPy supplies broadcasting, casting (any dtype it can turn
 * into float64, strided, Fortran-ordered, byte-swapped), out= and the
 * release of the GIL around the loops.  The parameters travel as a core
 * dimension: (8) for the normalised set (Table 2 and the flange), (13) for the physical
 * one, in the order of wheelset.h; each loop gathers them into a plain
 * array for the core's loaders.
 *
 * These ufuncs are private: the Python layer (wheelset/_args.py) checks and
 * names the arguments before calling them.
 */
#include <pthread.h>

#include "binding.h"

/* ---- loops ------------------------------------------------------------ */


/* ---- threads: a loop's outer dimension split between POSIX threads ------
 * limit_directions and repelling_direction take a thread count as their
 * last input (an int64 scalar, the same for every point); the wrapped loop
 * runs on chunks of the outer dimension, each computed as in one call, so
 * the numbers do not depend on the count.  NumPy has released the GIL
 * around the loop; the threads run pure C. */

/* below this many points one thread; one more thread per half of it */
#define WS_PY_PARALLEL_MIN ((npy_intp)1 << 15)
enum { SPLIT_MAX_ARGS = 8, SPLIT_MAX_STEPS = 16, SPLIT_MAX_THREADS = 64 };

typedef struct {
    PyUFuncGenericFunction loop;   /* the loop without the count */
    void *data;
    int nin, nout;                 /* its operands: the count is input nin */
    int n_core_steps;              /* the core dimensions' strides after the outer ones */
} split_spec;

typedef struct {
    const split_spec *s;
    char *args[SPLIT_MAX_ARGS];
    npy_intp n;
    const npy_intp *steps;
} split_chunk;

static void *split_run(void *arg)
{
    split_chunk *c = (split_chunk *)arg;
    const npy_intp dim[1] = {c->n};
    c->s->loop(c->args, dim, c->steps, c->s->data);
    return NULL;
}

static void loop_split(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    const split_spec *s = (const split_spec *)data;
    const int nargs = s->nin + s->nout;   /* without the count */
    const npy_intp n = dim[0];
    npy_int64 want;
    memcpy(&want, args[s->nin], sizeof want);
    char *a[SPLIT_MAX_ARGS];
    npy_intp st[SPLIT_MAX_STEPS];
    for (int k = 0, j = 0; k <= nargs; k++) {
        if (k == s->nin) continue;
        a[j] = args[k];
        st[j++] = steps[k];
    }
    for (int k = 0; k < s->n_core_steps; k++) st[nargs + k] = steps[nargs + 1 + k];
    npy_intp t = 1;
    if (want > 1 && n >= WS_PY_PARALLEL_MIN) {
        t = want < SPLIT_MAX_THREADS ? (npy_intp)want : SPLIT_MAX_THREADS;
        const npy_intp by_size = 2 * n / WS_PY_PARALLEL_MIN;
        if (by_size < t) t = by_size > 1 ? by_size : 1;
    }
    split_chunk chunk[SPLIT_MAX_THREADS];
    pthread_t tid[SPLIT_MAX_THREADS];
    int started[SPLIT_MAX_THREADS] = {0};
    for (npy_intp c = 0; c < t; c++) {
        const npy_intp lo = n * c / t, hi = n * (c + 1) / t;
        chunk[c].s = s;
        chunk[c].n = hi - lo;
        chunk[c].steps = st;
        for (int k = 0; k < nargs; k++) chunk[c].args[k] = a[k] + lo * st[k];
    }
    /* the calling thread takes the first chunk; a thread that cannot start
     * leaves its chunk to the caller */
    for (npy_intp c = 1; c < t; c++)
        started[c] = pthread_create(&tid[c], NULL, split_run, &chunk[c]) == 0;
    split_run(&chunk[0]);
    for (npy_intp c = 1; c < t; c++) {
        if (started[c])
            pthread_join(tid[c], NULL);
        else
            split_run(&chunk[c]);
    }
}

/* the core dimensions in the signatures below are these */
_Static_assert(WS_NNORM == 8 && WS_NPHYS == 13, "the ufunc signatures name (8) and (13)");

/* (8),()->(),(),()  amplitude limits (13) */
static void loop_amplitude_limits(char **args, npy_intp const *dim,
                                  npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double a1, a2, am;
        load_q(&q, args[0] + i * steps[0], sq);
        ws_amplitude_limits(&q, get_d(args[1] + i * steps[1]), &a1, &a2, &am);
        put_d(args[2] + i * steps[2], a1);
        put_d(args[3] + i * steps[3], a2);
        put_d(args[4] + i * steps[4], am);
    }
}

/* (8)->(),()  crossover frequencies (14) */
static void loop_crossover(char **args, npy_intp const *dim,
                           npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[3];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double w1, w2;
        load_q(&q, args[0] + i * steps[0], sq);
        ws_crossover_frequencies(&q, &w1, &w2);
        put_d(args[1] + i * steps[1], w1);
        put_d(args[2] + i * steps[2], w2);
    }
}

/* (8)->()  regime of Figure 4, int8 */
static void loop_regime(char **args, npy_intp const *dim,
                        npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[2];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        load_q(&q, args[0] + i * steps[0], sq);
        *(npy_int8 *)(args[1] + i * steps[1]) = (npy_int8)ws_regime(&q);
    }
}

/* (8),(),()->()  a function of a point (x, y), chosen by data: the slip
 * function (12), the rolling level, the repelling direction */
typedef struct {
    double (*f)(const ws_normalized *, double, double);
} point_fn;

static void loop_point(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    const point_fn *fn = (const point_fn *)data;
    const npy_intp n = dim[0], sq = steps[4];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        load_q(&q, args[0] + i * steps[0], sq);
        put_d(args[3] + i * steps[3],
              fn->f(&q, get_d(args[1] + i * steps[1]), get_d(args[2] + i * steps[2])));
    }
}

/* (8),(),(),()->()  a limit on Sigma, eq (10) or (11), chosen by data */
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
        load_q(&q, args[0] + i * steps[0], sq);
        put_d(args[4] + i * steps[4],
              fn->f(&q, get_d(args[1] + i * steps[1]),
                    get_d(args[2] + i * steps[2]),
                    get_d(args[3] + i * steps[3])));
    }
}

/* (8),(),()->(),(),()  rolling exit time and point */
static void loop_rolling_exit(char **args, npy_intp const *dim,
                              npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[6];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double t, xe, ye;
        load_q(&q, args[0] + i * steps[0], sq);
        ws_rolling_exit(&q, get_d(args[1] + i * steps[1]),
                        get_d(args[2] + i * steps[2]), &t, &xe, &ye);
        put_d(args[3] + i * steps[3], t);
        put_d(args[4] + i * steps[4], xe);
        put_d(args[5] + i * steps[5], ye);
    }
}

/* (8),(),()->(4),(4),(4),()  invariant directions on Sigma */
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
            load_q(&q, args[0] + i * steps[0], sq);
            (void)ws_limit_directions(&q, get_d(args[1] + i * steps[1]),
                                      get_d(args[2] + i * steps[2]), &d);
            put_directions(args, steps, i, &d);
        }
        return;
    }
    /* one parameter set for the whole loop: WS_DIR_CHUNK points at a time
     * (ws_limit_directions_many: the same numbers, vectorised) */
    load_q(&q, args[0], sq);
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


/* (8),(4)->(4)  a normalised vector field, eq (6) or (7), chosen by data */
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
        load_q(&q, args[0] + i * steps[0], sq);
        get_vec4(args[1] + i * steps[1], sz, z);
        fn->f(&q, z, dz);
        put_vec4(args[2] + i * steps[2], so, dz);
    }
}

/* (13),(4)->(4)  a physical map of the state: creep_rhs or to_normalized */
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

static void to_physical_adapter(const ws_wheelset *p, ws_creep_model model,
                                const double z[4], double s[4])
{
    (void)model;
    ws_to_physical_state(p, z, s);
}

static void loop_phys_field(char **args, npy_intp const *dim,
                            npy_intp const *steps, void *data)
{
    const phys_field_fn *fn = (const phys_field_fn *)data;
    const npy_intp n = dim[0], sp = steps[3], ss = steps[4], so = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        double s[4], ds[4];
        load_p(&p, args[0] + i * steps[0], sp);
        get_vec4(args[1] + i * steps[1], ss, s);
        fn->f(&p, fn->model, s, ds);
        put_vec4(args[2] + i * steps[2], so, ds);
    }
}

/* The creep model of point i from an int64 operand; -1 unless a smooth one
 * (or, with coulomb, any). */
static int model_at(const char *arg, npy_intp stride, npy_intp i, int coulomb)
{
    npy_int64 m;
    memcpy(&m, arg + i * stride, sizeof m);
    if (m >= 0 && m < WS_NCREEP && (m != WS_CREEP_COULOMB || coulomb)) return (int)m;
    return -1;
}

/* (13),(4),()->(4)  eqs (1)-(4) of the creep model given per point */
static void loop_creep_rhs(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sp = steps[4], ss = steps[5], so = steps[6];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        double s[4], ds[4] = {NAN, NAN, NAN, NAN};
        const int m = model_at(args[2], steps[2], i, 0);
        load_p(&p, args[0] + i * steps[0], sp);
        get_vec4(args[1] + i * steps[1], ss, s);
        if (m >= 0) ws_creep_rhs(&p, (ws_creep_model)m, s, ds);
        put_vec4(args[3] + i * steps[3], so, ds);
    }
}

/* (13),(4),()->(4,4)  the Jacobian of the creep model given per point */
static void loop_creep_jacobian(char **args, npy_intp const *dim,
                                npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sp = steps[4], ss = steps[5], so0 = steps[6], so1 = steps[7];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        double s[4], jac[16];
        const int m = model_at(args[2], steps[2], i, 0);
        load_p(&p, args[0] + i * steps[0], sp);
        get_vec4(args[1] + i * steps[1], ss, s);
        if (m >= 0)
            ws_creep_jacobian(&p, (ws_creep_model)m, s, jac);
        else
            for (int k = 0; k < 16; k++) jac[k] = NAN;
        char *o = args[3] + i * steps[3];
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) put_d(o + r * so0 + c * so1, jac[4 * r + c]);
    }
}

/* (13),(),(),()->(),()  the creep forces of the model given per point */
static void loop_creep_forces(char **args, npy_intp const *dim,
                              npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sp = steps[6];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        double fx = NAN, fy = NAN;
        const int m = model_at(args[3], steps[3], i, 1);
        load_p(&p, args[0] + i * steps[0], sp);
        if (m >= 0)
            ws_creep_forces(&p, (ws_creep_model)m, get_d(args[1] + i * steps[1]),
                            get_d(args[2] + i * steps[2]), &fx, &fy);
        put_d(args[4] + i * steps[4], fx);
        put_d(args[5] + i * steps[5], fy);
    }
}

/* (13)->(8)  Table 2 normalisation; NaN for invalid parameters */
static void loop_normalize(char **args, npy_intp const *dim,
                           npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sp = steps[2], so = steps[3];
    for (npy_intp i = 0; i < n; i++) {
        ws_wheelset p;
        ws_normalized q;
        load_p(&p, args[0] + i * steps[0], sp);
        char *o = args[1] + i * steps[1];
        if (ws_normalize(&p, &q) != WS_OK) {
            for (int k = 0; k < WS_NNORM; k++) put_d(o + k * so, NAN);
            continue;
        }
        const double v[WS_NNORM] = {q.omega, q.lam, q.eta, q.alpha_x,
                                    q.alpha_y, q.kappa, q.delta, q.alpha_f};
        for (int k = 0; k < WS_NNORM; k++) put_d(o + k * so, v[k]);
    }
}


/* (8),(),()->(),()  gradient of the slip function (12) */
static void loop_slip_gradient(char **args, npy_intp const *dim,
                               npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double gx, gy;
        load_q(&q, args[0] + i * steps[0], sq);
        ws_slip_gradient(&q, get_d(args[1] + i * steps[1]), get_d(args[2] + i * steps[2]),
                         &gx, &gy);
        put_d(args[3] + i * steps[3], gx);
        put_d(args[4] + i * steps[4], gy);
    }
}

/* (8),()->(2,2)  the rolling flow's matrix over time t */
static void loop_rolling_matrix(char **args, npy_intp const *dim,
                                npy_intp const *steps, void *data)
{
    (void)data;
    const npy_intp n = dim[0], sq = steps[3], so0 = steps[4], so1 = steps[5];
    for (npy_intp i = 0; i < n; i++) {
        ws_normalized q;
        double m[4];
        load_q(&q, args[0] + i * steps[0], sq);
        ws_rolling_matrix(&q, get_d(args[1] + i * steps[1]), m);
        char *o = args[2] + i * steps[2];
        for (int r = 0; r < 2; r++)
            for (int c = 0; c < 2; c++) put_d(o + r * so0 + c * so1, m[2 * r + c]);
    }
}

/* ---- ufunc table ------------------------------------------------------- */

/* Read-only after module load: the function pointers each ufunc carries. */
static point_fn slip_fn = {ws_slip_function};
static point_fn level_fn = {ws_rolling_level};
static point_fn repelling_fn = {ws_repelling_direction};
static limit_fn udot_fn = {ws_udot_limit};
static limit_fn uphidot_fn = {ws_uphidot_limit};
static norm_field_fn slipping_fn = {ws_slipping_rhs};
static norm_field_fn rolling_fn = {ws_rolling_rhs};
static phys_field_fn to_norm_fn = {to_normalized_adapter, WS_CREEP_LINEAR};
static phys_field_fn to_phys_fn = {to_physical_adapter, WS_CREEP_LINEAR};
static split_spec split_directions = {loop_limit_directions, NULL, 3, 4, 4};
static split_spec split_repelling = {loop_point, &repelling_fn, 3, 1, 1};

#define D NPY_DOUBLE
static char types_d2[] = {D, D};
static char types_d3[] = {D, D, D};
static char types_d4[] = {D, D, D, D};
static char types_d5[] = {D, D, D, D, D};
static char types_d6[] = {D, D, D, D, D, D};
static char types_regime[] = {D, NPY_INT8};
static char types_directions[] = {D, D, D, NPY_INT64, D, D, D, NPY_INTP};
static char types_repelling[] = {D, D, D, NPY_INT64, D};
static char types_creep_field[] = {D, D, NPY_INT64, D};
static char types_creep_forces[] = {D, D, D, NPY_INT64, D, D};
#undef D


enum { N_UFUNCS = 20 };
static ws_py_ufunc_spec specs[N_UFUNCS] = {
    {"slip_function", {loop_point}, {&slip_fn}, types_d4, 3, 1,
     "(8),(),()->()", "slip_function(q, x, y): eq (12), left minus right."},
    {"amplitude_limits", {loop_amplitude_limits}, {NULL}, types_d5, 2, 3,
     "(8),()->(),(),()", "amplitude_limits(q, omega) -> A_1, A_2, A_max: eq (13)."},
    {"crossover_frequencies", {loop_crossover}, {NULL}, types_d3, 1, 2,
     "(8)->(),()", "crossover_frequencies(q) -> omega_I, omega_II: eq (14)."},
    {"regime", {loop_regime}, {NULL}, types_regime, 1, 1,
     "(8)->()", "regime(q) -> 1, 2 or 3: the panel of Figure 4."},
    {"udot_limit", {loop_limit}, {&udot_fn}, types_d5, 4, 1,
     "(8),(),(),()->()", "udot_limit(q, phi, x, y): eq (11)."},
    {"uphidot_limit", {loop_limit}, {&uphidot_fn}, types_d5, 4, 1,
     "(8),(),(),()->()", "uphidot_limit(q, phi, x, y): eq (10)."},
    {"rolling_exit", {loop_rolling_exit}, {NULL}, types_d6, 3, 3,
     "(8),(),()->(),(),()", "rolling_exit(q, x, y) -> t, x_exit, y_exit."},
    {"limit_directions", {loop_split}, {&split_directions}, types_directions, 4, 4,
     "(8),(),(),()->(4),(4),(4),()",
     "limit_directions(q, x, y, threads) -> phi, udot, dphi, count: roots of eq (10)."},
    {"repelling_direction", {loop_split}, {&split_repelling}, types_repelling, 4, 1,
     "(8),(),(),()->()", "repelling_direction(q, x, y, threads): NaN inside (12)."},
    {"slipping_rhs", {loop_norm_field}, {&slipping_fn}, types_d3, 2, 1,
     "(8),(4)->(4)", "slipping_rhs(q, z): eq (6)."},
    {"rolling_rhs", {loop_norm_field}, {&rolling_fn}, types_d3, 2, 1,
     "(8),(4)->(4)", "rolling_rhs(q, z): eq (7)."},
    {"creep_rhs", {loop_creep_rhs}, {NULL}, types_creep_field, 3, 1,
     "(13),(4),()->(4)", "creep_rhs(p, s, model): eqs (1), (2) with (3) or (4); NaN for "
     "another model."},
    {"to_normalized_state", {loop_phys_field}, {&to_norm_fn}, types_d3, 2, 1,
     "(13),(4)->(4)", "to_normalized_state(p, s): eq (2) and Table 2."},
    {"creep_jacobian", {loop_creep_jacobian}, {NULL}, types_creep_field, 3, 1,
     "(13),(4),()->(4,4)", "creep_jacobian(p, s, model): d(ds/dt)/ds of eqs (1)-(4); NaN for "
     "another model."},
    {"creep_forces", {loop_creep_forces}, {NULL}, types_creep_forces, 4, 2,
     "(13),(),(),()->(),()", "creep_forces(p, u_x, u_y, model) -> F_x, F_y: eq (3), (4) or "
     "(5)."},
    {"normalize", {loop_normalize}, {NULL}, types_d2, 1, 1,
     "(13)->(8)", "normalize(p): Table 2; NaN for invalid parameters."},
    {"to_physical_state", {loop_phys_field}, {&to_phys_fn}, types_d3, 2, 1,
     "(13),(4)->(4)", "to_physical_state(p, z): the inverse of eq (2) and Table 2."},
    {"rolling_level", {loop_point}, {&level_fn}, types_d4, 3, 1,
     "(8),(),()->()", "rolling_level(q, x, y): sqrt(lam^2 x^2 + y^2), conserved by (7)."},
    {"slip_gradient", {loop_slip_gradient}, {NULL}, types_d5, 3, 2,
     "(8),(),()->(),()", "slip_gradient(q, x, y) -> dS/dx, dS/dy of eq (12)."},
    {"rolling_matrix", {loop_rolling_matrix}, {NULL}, types_d3, 2, 1,
     "(8),()->(2,2)", "rolling_matrix(q, t): d(x, y)(t) / d(x, y)(0) of eq (7)."},
};

int ws_py_add_ufunc(PyObject *module, ws_py_ufunc_spec *s)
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

int ws_py_add_ufuncs(PyObject *module)
{
    for (int i = 0; i < N_UFUNCS; i++) {
        if (ws_py_add_ufunc(module, &specs[i]) < 0) return -1;
    }
    return 0;
}
