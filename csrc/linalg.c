/*
 * linalg.c -- small dense linear algebra for the core (n <= WS__LA_NMAX):
 * Gaussian elimination, determinants, null vectors and the eigenvalues of a
 * real matrix.  The systems of the core are tiny (the Hopf system's 10
 * unknowns, the continuation's bordered 6 x 6 and 7 x 7 systems, 4 x 4
 * monodromy matrices), so plain row-major loops without blocking are the
 * fastest, and the results do not depend on a BLAS.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "ws_internal.h"

/* Gaussian elimination with partial pivoting of the n x n matrix a (row-
 * major, overwritten by U) and, where b is not NULL, the right-hand side;
 * *det (may be NULL) the determinant.  WS_EDOMAIN at a zero or non-finite
 * pivot (*det 0 there). */
static int eliminate(int n, double *a, double *b, double *det)
{
    double d = 1.0;
    for (int k = 0; k < n; k++) {
        int piv = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[piv * n + k])) piv = i;
        if (!(fabs(a[piv * n + k]) > 0.0) || !isfinite(a[piv * n + k])) {
            if (det) *det = 0.0;
            return WS_EDOMAIN;
        }
        if (piv != k) {
            for (int j = 0; j < n; j++) {
                const double t = a[k * n + j];
                a[k * n + j] = a[piv * n + j];
                a[piv * n + j] = t;
            }
            if (b) {
                const double t = b[k];
                b[k] = b[piv];
                b[piv] = t;
            }
            d = -d;
        }
        d *= a[k * n + k];
        for (int i = k + 1; i < n; i++) {
            const double f = a[i * n + k] / a[k * n + k];
            for (int j = k; j < n; j++) a[i * n + j] -= f * a[k * n + j];
            if (b) b[i] -= f * b[k];
        }
    }
    if (det) *det = d;
    return WS_OK;
}

int ws__solve(int n, double *a, double *b)
{
    if (eliminate(n, a, b, NULL) != WS_OK) return WS_EDOMAIN;
    for (int k = n - 1; k >= 0; k--) {
        double s = b[k];
        for (int j = k + 1; j < n; j++) s -= a[k * n + j] * b[j];
        b[k] = s / a[k * n + k];
    }
    return WS_OK;
}

double ws__det(int n, const double *a_in)
{
    double a[WS__LA_NMAX * WS__LA_NMAX], det;
    memcpy(a, a_in, (size_t)(n * n) * sizeof(double));
    (void)eliminate(n, a, NULL, &det);
    return det;
}

void ws__bordered(int n, const double *A, const double *row, double *M)
{
    memcpy(M, A, (size_t)((n - 1) * n) * sizeof(double));
    memcpy(M + (n - 1) * n, row, (size_t)n * sizeof(double));
}

int ws__null_vector(int m, int n, const double *a_in, double *x)
{
    /* elimination with complete pivoting to row echelon form; the column left
     * without a pivot is the free unknown, set to 1 */
    double a[WS__LA_NMAX * WS__LA_NMAX];
    int col[WS__LA_NMAX];
    if (m != n - 1 || n < 1 || n > WS__LA_NMAX) return WS_EARG;
    memcpy(a, a_in, (size_t)(m * n) * sizeof(double));
    for (int j = 0; j < n; j++) col[j] = j;
    for (int k = 0; k < m; k++) {
        int pi = k, pj = k;
        for (int i = k; i < m; i++)
            for (int j = k; j < n; j++)
                if (fabs(a[i * n + j]) > fabs(a[pi * n + pj])) pi = i, pj = j;
        if (!(fabs(a[pi * n + pj]) > 0.0) || !isfinite(a[pi * n + pj])) return WS_EDOMAIN;
        for (int j = 0; j < n; j++) {   /* rows k <-> pi */
            const double t = a[k * n + j];
            a[k * n + j] = a[pi * n + j];
            a[pi * n + j] = t;
        }
        for (int i = 0; i < m; i++) {   /* columns k <-> pj */
            const double t = a[i * n + k];
            a[i * n + k] = a[i * n + pj];
            a[i * n + pj] = t;
        }
        const int c = col[k];
        col[k] = col[pj];
        col[pj] = c;
        for (int i = k + 1; i < m; i++) {
            const double f = a[i * n + k] / a[k * n + k];
            for (int j = k; j < n; j++) a[i * n + j] -= f * a[k * n + j];
        }
    }
    double y[WS__LA_NMAX];
    y[n - 1] = 1.0;
    for (int k = m - 1; k >= 0; k--) {
        double s = -a[k * n + n - 1];
        for (int j = k + 1; j < m; j++) s -= a[k * n + j] * y[j];
        y[k] = s / a[k * n + k];
    }
    double norm = 0.0;
    for (int j = 0; j < n; j++) norm = hypot(norm, y[j]);
    for (int j = 0; j < n; j++) x[col[j]] = y[j] / norm;
    return WS_OK;
}

/* ---- eigenvalues: Householder reduction to Hessenberg form, then
 * Francis' implicitly double-shifted QR steps on the active block, with
 * deflation where a subdiagonal entry falls below the rounding of its
 * neighbours (Golub & Van Loan, Matrix Computations, sec. 7.4-7.5).  Only
 * the eigenvalues are wanted, so the reflections act on the active block
 * alone. */

#define H_(i, j) h[(i) * n + (j)]

/* The reflector I - 2 v v^T / (v^T v) that maps x (length len) onto a
 * multiple of e_1; v[0] returned in v, 0 if x is 0 already. */
static double house(int len, const double *x, double *v)
{
    double norm = 0.0;
    for (int i = 0; i < len; i++) norm = hypot(norm, x[i]);
    for (int i = 0; i < len; i++) v[i] = x[i];
    if (norm == 0.0) return 0.0;
    v[0] += copysign(norm, x[0]);
    double vv = 0.0;
    for (int i = 0; i < len; i++) vv += v[i] * v[i];
    return 2.0 / vv;
}

/* h <- P h P on rows/columns [r0, r0 + len) for the reflector (v, beta),
 * the row operation over columns [c0, c1], the column one over rows [c0, c1]. */
static void reflect(int n, double *h, int r0, int len, const double *v, double beta, int c0,
                    int c1)
{
    if (beta == 0.0) return;
    for (int j = c0; j <= c1; j++) {
        double s = 0.0;
        for (int i = 0; i < len; i++) s += v[i] * H_(r0 + i, j);
        s *= beta;
        for (int i = 0; i < len; i++) H_(r0 + i, j) -= s * v[i];
    }
    for (int i = c0; i <= c1; i++) {
        double s = 0.0;
        for (int k = 0; k < len; k++) s += H_(i, r0 + k) * v[k];
        s *= beta;
        for (int k = 0; k < len; k++) H_(i, r0 + k) -= s * v[k];
    }
}

/* The eigenvalues of the 2 x 2 block [[a, b], [c, d]]. */
static void eig2(double a, double b, double c, double d, double *wr, double *wi)
{
    const double mid = 0.5 * (a + d), p = 0.5 * (a - d), disc = p * p + b * c;
    if (disc >= 0.0) {
        const double big = mid + copysign(sqrt(disc), mid);
        wr[0] = big;
        wr[1] = big != 0.0 ? (a * d - b * c) / big : 0.0;
        wi[0] = wi[1] = 0.0;
    } else {
        wr[0] = wr[1] = mid;
        wi[0] = sqrt(-disc);
        wi[1] = -wi[0];
    }
}

int ws__eig(int n, const double *a, double *wr, double *wi)
{
    double h[WS__LA_NMAX * WS__LA_NMAX], x[3], v[WS__LA_NMAX];
    if (n < 1 || n > WS__LA_NMAX) return WS_EARG;
    memcpy(h, a, (size_t)(n * n) * sizeof(double));
    for (int i = 0; i < n * n; i++)
        if (!isfinite(h[i])) return WS_EDOMAIN;
    for (int k = 0; k + 2 < n; k++) {   /* Hessenberg form */
        double col[WS__LA_NMAX] = {0.0};
        for (int i = k + 1; i < n; i++) col[i - k - 1] = H_(i, k);
        const double beta = house(n - k - 1, col, v);
        reflect(n, h, k + 1, n - k - 1, v, beta, 0, n - 1);
        for (int i = k + 2; i < n; i++) H_(i, k) = 0.0;
    }
    int u = n - 1, its = 0;
    while (u >= 0) {
        int l = u;   /* the start of the unreduced block that ends at u */
        while (l > 0) {
            const double s = fabs(H_(l - 1, l - 1)) + fabs(H_(l, l));
            if (fabs(H_(l, l - 1)) <= DBL_EPSILON * s || H_(l, l - 1) == 0.0) {
                H_(l, l - 1) = 0.0;
                break;
            }
            l--;
        }
        if (l == u) {
            wr[u] = H_(u, u);
            wi[u] = 0.0;
            u--;
            its = 0;
            continue;
        }
        if (l == u - 1) {
            eig2(H_(u - 1, u - 1), H_(u - 1, u), H_(u, u - 1), H_(u, u), wr + u - 1, wi + u - 1);
            u -= 2;
            its = 0;
            continue;
        }
        if (++its > 100) return WS_EDOMAIN;
        /* the shifts: the eigenvalues of the trailing 2 x 2 block (their sum
         * s and product t), or after 10 and 20 steps without deflation an
         * exceptional pair from the size of the last subdiagonal entries */
        double s = H_(u - 1, u - 1) + H_(u, u);
        double t = H_(u - 1, u - 1) * H_(u, u) - H_(u - 1, u) * H_(u, u - 1);
        if (its % 10 == 0) {
            const double e = fabs(H_(u, u - 1)) + fabs(H_(u - 1, u - 2));
            s = 1.5 * e + H_(u, u);
            t = e * e;
        }
        x[0] = H_(l, l) * H_(l, l) + H_(l, l + 1) * H_(l + 1, l) - s * H_(l, l) + t;
        x[1] = H_(l + 1, l) * (H_(l, l) + H_(l + 1, l + 1) - s);
        x[2] = H_(l + 1, l) * H_(l + 2, l + 1);
        for (int k = l; k + 2 <= u; k++) {   /* chase the bulge down the block */
            const double beta = house(3, x, v);
            reflect(n, h, k, 3, v, beta, l, u);
            if (k > l) H_(k + 1, k - 1) = H_(k + 2, k - 1) = 0.0;
            x[0] = H_(k + 1, k);
            x[1] = H_(k + 2, k);
            if (k + 3 <= u) x[2] = H_(k + 3, k);
        }
        const double beta = house(2, x, v);
        reflect(n, h, u - 1, 2, v, beta, l, u);
        H_(u, u - 2) = 0.0;
    }
    return WS_OK;
}

#undef H_
