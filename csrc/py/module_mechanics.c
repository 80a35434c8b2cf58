/*
 * module_mechanics.c -- the contact mechanics (mechanics.c) as NumPy ufuncs:
 * NumPy broadcasts the operands, casts them to float64 (the grid sizes to
 * int64) and releases the GIL around the loops.  Private: wheelset/mechanics.py
 * checks and names the arguments first.  A point the core refuses is NaN.
 */
#include "binding.h"

#define ARG(k) (*(const double *)(args[k] + i * steps[k]))
#define OUT(k) (*(double *)(args[k] + i * steps[k]))

/* (m) -> (K, E) */
static void loop_ellip(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    (void)data;
    for (npy_intp i = 0; i < dim[0]; i++) {
        double K, E;
        (void)ws_ellip_ke(ARG(0), &K, &E);
        OUT(1) = K;
        OUT(2) = E;
    }
}

/* (N, A, B, E*) -> (a, b, p0, approach) */
static void loop_hertz(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    (void)data;
    for (npy_intp i = 0; i < dim[0]; i++) {
        ws_hertz_contact h;
        (void)ws_hertz(ARG(0), ARG(1), ARG(2), ARG(3), &h);
        OUT(4) = h.a;
        OUT(5) = h.b;
        OUT(6) = h.p0;
        OUT(7) = h.approach;
    }
}

/* (a/b, nu) -> (C11, C22, C23, C33) */
static void loop_kalker(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    (void)data;
    for (npy_intp i = 0; i < dim[0]; i++) {
        double c[4];
        (void)ws_kalker_coefficients(ARG(0), ARG(1), c);
        OUT(2) = c[0];
        OUT(3) = c[1];
        OUT(4) = c[2];
        OUT(5) = c[3];
    }
}

/* (a, b, N, mu, G, nu, xi, eta, phi, nx, ny) -> (F_x, F_y, M_z) */
static void loop_fastsim(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    (void)data;
    for (npy_intp i = 0; i < dim[0]; i++) {
        npy_int64 nx, ny;
        memcpy(&nx, args[9] + i * steps[9], sizeof nx);
        memcpy(&ny, args[10] + i * steps[10], sizeof ny);
        double F[3] = {NAN, NAN, NAN};
        if (nx > 0 && ny > 0)
            (void)ws_fastsim(ARG(0), ARG(1), ARG(2), ARG(3), ARG(4), ARG(5), ARG(6), ARG(7),
                             ARG(8), (size_t)nx, (size_t)ny, F);
        OUT(11) = F[0];
        OUT(12) = F[1];
        OUT(13) = F[2];
    }
}

/* (N, a, b, G, nu, xi, eta, speed, mu0, A, B, kA, kS) -> (F_x, F_y) */
static void loop_polach(char **args, npy_intp const *dim, npy_intp const *steps, void *data)
{
    (void)data;
    for (npy_intp i = 0; i < dim[0]; i++) {
        const double law[5] = {ARG(8), ARG(9), ARG(10), ARG(11), ARG(12)};
        double F[2];
        (void)ws_polach(ARG(0), ARG(1), ARG(2), ARG(3), ARG(4), ARG(5), ARG(6), ARG(7), law, F);
        OUT(13) = F[0];
        OUT(14) = F[1];
    }
}

#undef ARG
#undef OUT

#define TD NPY_DOUBLE
#define TI NPY_INT64
static char types_ellip[] = {TD, TD, TD};
static char types_hertz[] = {TD, TD, TD, TD, TD, TD, TD, TD};
static char types_kalker[] = {TD, TD, TD, TD, TD, TD};
static char types_fastsim[] = {TD, TD, TD, TD, TD, TD, TD, TD, TD, TI, TI, TD, TD, TD};
static char types_polach[] = {TD, TD, TD, TD, TD, TD, TD, TD, TD, TD, TD, TD, TD, TD, TD};
#undef TD
#undef TI

enum { N_MECH = 5 };
static ws_py_ufunc_spec mech_specs[N_MECH] = {
    {"ellip_ke", {loop_ellip}, {NULL}, types_ellip, 1, 2, NULL,
     "ellip_ke(m) -> K, E: the complete elliptic integrals of the parameter m (ws_ellip_ke)."},
    {"hertz", {loop_hertz}, {NULL}, types_hertz, 4, 4, NULL,
     "hertz(N, A, B, E_star) -> a, b, p0, approach: Hertz's ellipse (ws_hertz)."},
    {"kalker", {loop_kalker}, {NULL}, types_kalker, 2, 4, NULL,
     "kalker(a_over_b, nu) -> C11, C22, C23, C33: Kalker's table (ws_kalker_coefficients)."},
    {"fastsim", {loop_fastsim}, {NULL}, types_fastsim, 11, 3, NULL,
     "fastsim(a, b, N, mu, G, nu, xi, eta, phi, nx, ny) -> F_x, F_y, M_z (ws_fastsim)."},
    {"polach", {loop_polach}, {NULL}, types_polach, 13, 2, NULL,
     "polach(N, a, b, G, nu, xi, eta, speed, mu0, A, B, kA, kS) -> F_x, F_y (ws_polach)."},
};

int ws_py_add_mechanics_ufuncs(PyObject *module)
{
    for (int i = 0; i < N_MECH; i++)
        if (ws_py_add_ufunc(module, &mech_specs[i]) < 0) return -1;
    return 0;
}
