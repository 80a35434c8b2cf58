/*
 * radau.c -- steps of the 3-stage Radau IIA method (order 5, L-stable,
 * stiffly accurate) for small stiff systems, with the embedded error
 * estimate of Hairer & Wanner, "Solving ODEs II", sec. IV.8, and the
 * collocation polynomial as a (cubic) continuous extension.
 *
 * The stage equations are solved by simplified Newton iterations with one
 * Jacobian per step, transformed to the eigenbasis of A^-1 as in Hairer &
 * Wanner's RADAU5 (one real and one complex n x n LU a step), from the
 * previous step's collocation polynomial as the first guess.  The caller
 * owns the loop, as for the Dormand-Prince steps in rk.c.
 */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "ws_internal.h"

#define S6 2.44948974278317809820   /* sqrt(6) */

/* the nodes; the collocation matrix A (a_ij = int_0^c_i l_j) enters through
 * its inverse below */
static const double rc_[3] = {(4.0 - S6) / 10.0, (4.0 + S6) / 10.0, 1.0};
/* gamma0 = 1 / (the real eigenvalue of A^-1) and the weights e_i of the
 * error estimate (I - h gamma0 J)^-1 (gamma0 h f(y0) + sum e_i Z_i): zero
 * for solutions that are polynomials of degree <= 3 (sum e_i c_i = -gamma0,
 * sum e_i c_i^2 = sum e_i c_i^3 = 0); e_i = gamma0 (-(13 + 7 sqrt 6)/3,
 * (-13 + 7 sqrt 6)/3, -1/3). */
#define RE1 (-(13.0 + 7.0 * S6) / 3.0)
#define RE2 ((-13.0 + 7.0 * S6) / 3.0)
#define RE3 (-1.0 / 3.0)

/* LU with partial pivoting of an m x m matrix a (row-major, in place) and
 * its solve, one text for the two types Newton's iteration needs: real (the
 * real eigenvalue of A^-1) and complex (its complex pair). */
#define WS__LU_DEFINE(FACTOR, SOLVE, T, ABS)                                     \
    static int FACTOR(int m, T *a, int *piv)                                     \
    {                                                                            \
        for (int k = 0; k < m; k++) {                                            \
            int p = k;                                                           \
            double big = ABS(a[k * m + k]);                                      \
            for (int i = k + 1; i < m; i++)                                      \
                if (ABS(a[i * m + k]) > big) {                                   \
                    big = ABS(a[i * m + k]);                                     \
                    p = i;                                                       \
                }                                                                \
            if (!(big > 0.0) || !isfinite(big)) return WS_EDOMAIN;              \
            piv[k] = p;                                                          \
            if (p != k)                                                          \
                for (int j = 0; j < m; j++) {                                    \
                    const T tmp = a[k * m + j];                                  \
                    a[k * m + j] = a[p * m + j];                                 \
                    a[p * m + j] = tmp;                                          \
                }                                                                \
            const T inv = 1.0 / a[k * m + k];                                    \
            for (int i = k + 1; i < m; i++) {                                    \
                const T l = a[i * m + k] * inv;                                  \
                a[i * m + k] = l;                                                \
                if (l != 0.0)                                                    \
                    for (int j = k + 1; j < m; j++) a[i * m + j] -= l * a[k * m + j]; \
            }                                                                    \
        }                                                                        \
        return WS_OK;                                                            \
    }                                                                            \
    static void SOLVE(int m, const T *a, const int *piv, T *b)                   \
    {                                                                            \
        for (int k = 0; k < m; k++) {                                            \
            if (piv[k] != k) {                                                   \
                const T tmp = b[k];                                              \
                b[k] = b[piv[k]];                                                \
                b[piv[k]] = tmp;                                                 \
            }                                                                    \
            for (int i = k + 1; i < m; i++) b[i] -= a[i * m + k] * b[k];         \
        }                                                                        \
        for (int k = m - 1; k >= 0; k--) {                                       \
            T s = b[k];                                                          \
            for (int j = k + 1; j < m; j++) s -= a[k * m + j] * b[j];            \
            b[k] = s / a[k * m + k];                                             \
        }                                                                        \
    }

WS__LU_DEFINE(lu_factor, lu_solve, double, fabs)
WS__LU_DEFINE(lu_factor_c, lu_solve_c, double complex, cabs)

int ws__fd_jacobian(ws__rhs_fn f, void *ctx, int n, double t, const double *y,
                    const double *f0, double *J)
{
    double yp[WS_RADAU_NMAX], fp[WS_RADAU_NMAX];
    memcpy(yp, y, (size_t)n * sizeof(double));
    for (int j = 0; j < n; j++) {
        const double d = sqrt(DBL_EPSILON) * fmax(1e-5, fabs(y[j]));
        yp[j] = y[j] + d;
        if (f(t, yp, fp, ctx)) return WS_EDOMAIN;
        for (int i = 0; i < n; i++) J[i * n + j] = (fp[i] - f0[i]) / d;
        yp[j] = y[j];
    }
    return WS_OK;
}

/* the scaled RMS norm of v against the state sizes of y0 and y1 */
static double scaled_norm(int n, const double *v, const double *y0, const double *y1,
                          double rtol, double atol)
{
    double sum = 0.0;
    for (int i = 0; i < n; i++) {
        const double sc = atol + rtol * fmax(fabs(y0[i]), fabs(y1[i]));
        sum += (v[i] / sc) * (v[i] / sc);
    }
    const double r = sqrt(sum / n);
    return isfinite(r) ? r : INFINITY;
}

/* A^-1 = T diag(gamma, [[alpha, beta], [-beta, alpha]]) T^-1 (computed
 * once from A and written out; they set only how the Newton iterations are
 * preconditioned, not which equations they solve) */
static const double rai_[3][3] = {{3.2247448713915885, 1.1678400846904056, -0.25319726474218096},
                                   {-3.5678400846904053, 0.77525512860841106, 1.053197264742181},
                                   {5.5319726474218109, -7.5319726474218092, 5.0}};
static const double rgam_ = 3.637834252744486, ralp_ = 2.681082873627755,
                    rbet_ = 3.0504301992474168;
static const double rT_[3][3] = {{0.09443876248897555, -0.1412552950209542, 0.03002919410514818},
                                  {0.2502131229653348, 0.20412935229379953, -0.38294211275726214},
                                  {1.0, 1.0, 0.0}};
static const double rTi_[3][3] = {{4.178718591551895, 0.32768282076106964, 0.523376445499447},
                                   {-4.178718591551895, -0.32768282076106964, 0.4766235545005531},
                                   {0.5028726349458064, -2.571926949855601, 0.5960392048282258}};

int ws__radau_try(ws__rhs_fn f, void *ctx, int n, double t, const double *y,
                  const double *f0, const double *J, const ws__radau_step *prev, double h,
                  double rtol, double atol, ws__radau_step *st, double *err, size_t *nfev)
{
    enum { N = WS_RADAU_NMAX };
    double E1[N * N];
    double complex E2[N * N];
    int piv1[N], piv2[N];
    double Z[3][N], F[3][N], tmp[N];
    int i, j, r, c;
    st->n = n;
    st->t = t;
    st->h = h;
    memcpy(st->y0, y, (size_t)n * sizeof(double));
    /* the real and the complex shifted matrix, once a step (simplified Newton) */
    const double complex sh = (ralp_ - I * rbet_) / h;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            E1[i * n + j] = ((i == j) ? rgam_ / h : 0.0) - J[i * n + j];
            E2[i * n + j] = ((i == j) ? sh : 0.0) - J[i * n + j];
        }
    if (lu_factor(n, E1, piv1) || lu_factor_c(n, E2, piv2)) return WS_EDOMAIN;
    /* first guess: a neighbouring step's collocation polynomial (the previous
     * one, extrapolated, or the one being re-stepped inside) */
    for (c = 0; c < 3; c++) {
        if (prev && prev->n == n) {
            ws__radau_dense(prev, t + rc_[c] * h, tmp);
            for (i = 0; i < n; i++) Z[c][i] = tmp[i] - y[i];
        } else {
            for (i = 0; i < n; i++) Z[c][i] = 0.0;
        }
    }
    /* Newton on (h A)^-1 Z = F(y + Z), preconditioned in the eigenbasis of A^-1 */
    const double tol = fmax(10.0 * DBL_EPSILON / rtol, fmin(0.03, sqrt(rtol)));
    double prev_dn = 0.0;
    int converged = 0;
    for (int it = 0; it < 10; it++) {
        for (c = 0; c < 3; c++) {
            for (i = 0; i < n; i++) tmp[i] = y[i] + Z[c][i];
            if (f(t + rc_[c] * h, tmp, F[c], ctx)) return WS__ECONV;
        }
        *nfev += 3;
        double R[3][N], G[3][N];
        for (r = 0; r < 3; r++)
            for (i = 0; i < n; i++)
                R[r][i] = F[r][i] - (rai_[r][0] * Z[0][i] + rai_[r][1] * Z[1][i] +
                                     rai_[r][2] * Z[2][i]) / h;
        for (r = 0; r < 3; r++)
            for (i = 0; i < n; i++)
                G[r][i] = rTi_[r][0] * R[0][i] + rTi_[r][1] * R[1][i] + rTi_[r][2] * R[2][i];
        double complex V[N];
        for (i = 0; i < n; i++) V[i] = G[1][i] + I * G[2][i];
        lu_solve(n, E1, piv1, G[0]);
        lu_solve_c(n, E2, piv2, V);
        for (i = 0; i < n; i++) {
            G[1][i] = creal(V[i]);
            G[2][i] = cimag(V[i]);
        }
        double sum = 0.0;
        for (r = 0; r < 3; r++)
            for (i = 0; i < n; i++) {
                const double dz = rT_[r][0] * G[0][i] + rT_[r][1] * G[1][i] + rT_[r][2] * G[2][i];
                Z[r][i] += dz;
                const double sc = atol + rtol * fabs(y[i]);
                sum += (dz / sc) * (dz / sc);
            }
        const double dn = sqrt(sum / (3 * n));
        if (!isfinite(dn)) return WS__ECONV;
        if (it > 0) {
            const double theta = dn / prev_dn;
            if (theta >= 0.99) return WS__ECONV;
            if (theta / (1.0 - theta) * dn <= tol) {
                converged = 1;
                break;
            }
        } else if (dn <= 1e-2 * tol) {
            converged = 1;
            break;
        }
        prev_dn = dn;
    }
    if (!converged) return WS__ECONV;
    for (r = 0; r < 3; r++) memcpy(st->z[r], Z[r], (size_t)n * sizeof(double));
    for (i = 0; i < n; i++) st->y1[i] = y[i] + Z[2][i];
    /* the error estimate (I - h gamma0 J)^-1 (gamma0 h f(y0) + sum e_i Z_i),
     * gamma0 = 1/gamma, i.e. E1^-1 (f(y0) + sum (e_i / (gamma0 h)) Z_i) */
    double lin[N], ev[N];
    for (i = 0; i < n; i++)
        lin[i] = (RE1 * Z[0][i] + RE2 * Z[1][i] + RE3 * Z[2][i]) / h;
    for (i = 0; i < n; i++) ev[i] = f0[i] + lin[i];
    lu_solve(n, E1, piv1, ev);
    *err = scaled_norm(n, ev, y, st->y1, rtol, atol);
    if (*err > 1.0) {
        /* Hairer's second filtering: f at y0 + err instead of f(y0), which
         * removes the stiff components the first estimate overrates */
        double fe[N];
        for (i = 0; i < n; i++) tmp[i] = y[i] + ev[i];
        if (f(t, tmp, fe, ctx) == 0) {
            *nfev += 1;
            for (i = 0; i < n; i++) ev[i] = fe[i] + lin[i];
            lu_solve(n, E1, piv1, ev);
            *err = scaled_norm(n, ev, y, st->y1, rtol, atol);
        }
    }
    return WS_OK;
}

void ws__radau_dense(const ws__radau_step *st, double t, double *y)
{
    /* the collocation polynomial through (0, y0), (c_i, y0 + Z_i) */
    const double th = (t - st->t) / st->h;
    const double l1 = th * (th - rc_[1]) * (th - 1.0) / (rc_[0] * (rc_[0] - rc_[1]) * (rc_[0] - 1.0));
    const double l2 = th * (th - rc_[0]) * (th - 1.0) / (rc_[1] * (rc_[1] - rc_[0]) * (rc_[1] - 1.0));
    const double l3 = th * (th - rc_[0]) * (th - rc_[1]) / ((1.0 - rc_[0]) * (1.0 - rc_[1]));
    for (int i = 0; i < st->n; i++)
        y[i] = st->y0[i] + l1 * st->z[0][i] + l2 * st->z[1][i] + l3 * st->z[2][i];
}

double ws__radau_next_h(double h, double err)
{
    double fac = (err > 0.0) ? 0.9 * pow(err, -0.25) : 4.0;
    if (fac > 4.0) fac = 4.0;
    if (fac < 0.2) fac = 0.2;
    return h * fac;
}
