/*
 * rk.c -- Dormand-Prince 5(4) steps with error estimate and dense output.
 *
 * Coefficients of Dormand & Prince (1980); the continuous extension of
 * order 4 is that of Hairer, Norsett & Wanner, "Solving ODEs I", sec. II.6
 * (dopri5).  And the 8(5,3) pair of Hairer, Norsett & Wanner (sec. II.5,
 * code DOP853) with its continuous extension of order 7 (sec. II.6), whose
 * three extra stages are evaluated only for steps whose dense output is
 * used.  The caller owns the loop, so that it can stop a step at an event
 * located on the dense output.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "ws_internal.h"
#include "dop853_tab.h"

/* nodes and stage weights */
static const double c2 = 1.0 / 5.0, c3 = 3.0 / 10.0, c4 = 4.0 / 5.0, c5 = 8.0 / 9.0;
static const double a21 = 1.0 / 5.0;
static const double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
static const double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
static const double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0,
                    a53 = 64448.0 / 6561.0, a54 = -212.0 / 729.0;
static const double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                    a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
static const double a71 = 35.0 / 384.0, a73 = 500.0 / 1113.0, a74 = 125.0 / 192.0,
                    a75 = -2187.0 / 6784.0, a76 = 11.0 / 84.0;
/* error weights b - b* */
static const double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                    e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
/* dense output */
static const double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                    d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                    d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

int ws__dopri5_try(ws__rhs_fn f, void *ctx, int n, double t, const double *y,
                   const double *k1, double h, double rtol, double atol,
                   ws__rk_step *st, double *err)
{
    double tmp[WS_RK_NMAX] = {0};
    double (*k)[WS_RK_NMAX] = st->k;
    int i;
    st->n = n;
    st->order = 5;
    st->kf = 6;
    st->dense_ready = 1;
    st->t = t;
    st->h = h;
    memcpy(st->y0, y, (size_t)n * sizeof(double));
    memcpy(k[0], k1, (size_t)n * sizeof(double));
    for (i = 0; i < n; i++) tmp[i] = y[i] + h * a21 * k[0][i];
    if (f(t + c2 * h, tmp, k[1], ctx)) return WS_EDOMAIN;
    for (i = 0; i < n; i++) tmp[i] = y[i] + h * (a31 * k[0][i] + a32 * k[1][i]);
    if (f(t + c3 * h, tmp, k[2], ctx)) return WS_EDOMAIN;
    for (i = 0; i < n; i++)
        tmp[i] = y[i] + h * (a41 * k[0][i] + a42 * k[1][i] + a43 * k[2][i]);
    if (f(t + c4 * h, tmp, k[3], ctx)) return WS_EDOMAIN;
    for (i = 0; i < n; i++)
        tmp[i] = y[i] + h * (a51 * k[0][i] + a52 * k[1][i] + a53 * k[2][i] + a54 * k[3][i]);
    if (f(t + c5 * h, tmp, k[4], ctx)) return WS_EDOMAIN;
    for (i = 0; i < n; i++)
        tmp[i] = y[i] + h * (a61 * k[0][i] + a62 * k[1][i] + a63 * k[2][i] +
                             a64 * k[3][i] + a65 * k[4][i]);
    if (f(t + h, tmp, k[5], ctx)) return WS_EDOMAIN;
    for (i = 0; i < n; i++)
        st->y1[i] = y[i] + h * (a71 * k[0][i] + a73 * k[2][i] + a74 * k[3][i] +
                                a75 * k[4][i] + a76 * k[5][i]);
    if (f(t + h, st->y1, k[6], ctx)) return WS_EDOMAIN;
    double sum = 0.0;
    for (i = 0; i < n; i++) {
        const double ei = h * (e1 * k[0][i] + e3 * k[2][i] + e4 * k[3][i] +
                               e5 * k[4][i] + e6 * k[5][i] + e7 * k[6][i]);
        const double sc = atol + rtol * fmax(fabs(y[i]), fabs(st->y1[i]));
        sum += (ei / sc) * (ei / sc);
    }
    *err = sqrt(sum / n);
    if (!isfinite(*err)) *err = INFINITY;
    /* dense output coefficients */
    for (i = 0; i < n; i++) {
        const double dy = st->y1[i] - y[i];
        const double bspl = h * k[0][i] - dy;
        st->rc[0][i] = y[i];
        st->rc[1][i] = dy;
        st->rc[2][i] = bspl;
        st->rc[3][i] = dy - h * k[6][i] - bspl;
        st->rc[4][i] = h * (d1 * k[0][i] + d3 * k[2][i] + d4 * k[3][i] + d5 * k[4][i] +
                            d6 * k[5][i] + d7 * k[6][i]);
    }
    return WS_OK;
}

/* Stage s of the 8(5,3) pair: k[s] = f(t + c_s h, y + h sum_j a_sj k[j]). */
static int dp8_stage(ws__rhs_fn f, void *ctx, ws__rk_step *st, int s)
{
    double tmp[WS_RK_NMAX];
    const double *a = ws__dp8_a[s];
    for (int i = 0; i < st->n; i++) {
        double acc = 0.0;
        for (int j = 0; j < s; j++) acc += a[j] * st->k[j][i];
        tmp[i] = st->y0[i] + st->h * acc;
    }
    return f(st->t + ws__dp8_c[s] * st->h, tmp, st->k[s], ctx) ? WS_EDOMAIN : WS_OK;
}

int ws__dop853_try(ws__rhs_fn f, void *ctx, int n, double t, const double *y,
                   const double *k1, double h, double rtol, double atol,
                   ws__rk_step *st, double *err)
{
    st->n = n;
    st->order = 8;
    st->kf = WS__DP8_S;
    st->dense_ready = 0;
    st->t = t;
    st->h = h;
    memcpy(st->y0, y, (size_t)n * sizeof(double));
    memcpy(st->k[0], k1, (size_t)n * sizeof(double));
    for (int s = 1; s < WS__DP8_S; s++)
        if (dp8_stage(f, ctx, st, s)) return WS_EDOMAIN;
    /* the solution is the 13th row of a (stiffly placed at c = 1) */
    const double *b = ws__dp8_a[WS__DP8_S];
    for (int i = 0; i < n; i++) {
        double acc = 0.0;
        for (int j = 0; j < WS__DP8_S; j++) acc += b[j] * st->k[j][i];
        st->y1[i] = y[i] + h * acc;
    }
    if (f(t + h, st->y1, st->k[WS__DP8_S], ctx)) return WS_EDOMAIN;
    /* the error estimate of DOP853: the 5th-order estimate, damped where the
     * 3rd-order one is much larger (Hairer, Norsett & Wanner II.10) */
    double e5 = 0.0, e3 = 0.0;
    for (int i = 0; i < n; i++) {
        double a5 = 0.0, a3 = 0.0;
        for (int j = 0; j <= WS__DP8_S; j++) {
            a5 += ws__dp8_e5[j] * st->k[j][i];
            a3 += ws__dp8_e3[j] * st->k[j][i];
        }
        const double sc = atol + rtol * fmax(fabs(y[i]), fabs(st->y1[i]));
        e5 += (h * a5 / sc) * (h * a5 / sc);
        e3 += (h * a3 / sc) * (h * a3 / sc);
    }
    const double den = e5 + 0.01 * e3;
    *err = (den > 0.0) ? e5 / sqrt(den * n) : 0.0;
    if (!isfinite(*err)) *err = INFINITY;
    return WS_OK;
}

int ws__rk_prepare_dense(ws__rhs_fn f, void *ctx, ws__rk_step *st, size_t *nfev)
{
    if (st->dense_ready) return WS_OK;
    for (int s = WS__DP8_S + 1; s < WS__DP8_SX; s++)
        if (dp8_stage(f, ctx, st, s)) return WS_EDOMAIN;
    *nfev += WS__DP8_SX - WS__DP8_S - 1;
    const double h = st->h;
    for (int i = 0; i < st->n; i++) {
        const double dy = st->y1[i] - st->y0[i];
        st->rc[0][i] = dy;
        st->rc[1][i] = h * st->k[0][i] - dy;
        st->rc[2][i] = 2.0 * dy - h * (st->k[WS__DP8_S][i] + st->k[0][i]);
        for (int r = 0; r < 4; r++) {
            double acc = 0.0;
            for (int j = 0; j < WS__DP8_SX; j++) acc += ws__dp8_d[r][j] * st->k[j][i];
            st->rc[3 + r][i] = h * acc;
        }
    }
    st->dense_ready = 1;
    return WS_OK;
}

void ws__rk_dense(const ws__rk_step *st, double t, double *y)
{
    const double th = (t - st->t) / st->h, th1 = 1.0 - th;
    const double (*rc)[WS_RK_NMAX] = st->rc;
    int i;
    if (st->order == 5) {
        for (i = 0; i < st->n; i++)
            y[i] = rc[0][i] + th * (rc[1][i] + th1 * (rc[2][i] + th * (rc[3][i] + th1 * rc[4][i])));
    } else if (st->dense_ready) {
        for (i = 0; i < st->n; i++)
            y[i] = st->y0[i] +
                   th * (rc[0][i] +
                         th1 * (rc[1][i] +
                                th * (rc[2][i] +
                                      th1 * (rc[3][i] +
                                             th * (rc[4][i] + th1 * (rc[5][i] + th * rc[6][i]))))));
    } else {
        /* cubic Hermite: y0 + th dy + th th1 ((1 - 2 th) ... ) in the same
         * nested form as the order-5 output without its last term */
        for (i = 0; i < st->n; i++) {
            const double dy = st->y1[i] - st->y0[i];
            const double bspl = st->h * st->k[0][i] - dy;
            const double c3 = dy - st->h * st->k[st->kf][i] - bspl;
            y[i] = st->y0[i] + th * (dy + th1 * (bspl + th * c3));
        }
    }
}

double ws__rk_next_h(double h, double err, int order)
{
    /* standard controller: safety 0.9, growth limited to [0.2, 5] */
    double fac = (err > 0.0) ? 0.9 * pow(err, order == 8 ? -0.125 : -0.2) : 5.0;
    if (fac > 5.0) fac = 5.0;
    if (fac < 0.2) fac = 0.2;
    return h * fac;
}

double ws__rk_initial_h(ws__rhs_fn f, void *ctx, int n, double t, const double *y,
                        const double *dy, double rtol, double atol, double hmax)
{
    /* Hairer's heuristic (Solving ODEs I, II.4): h ~ 0.01 |y| / |y'|, then
     * corrected by the size of a second derivative estimate. */
    double d0 = 0.0, d1n = 0.0, tmp[WS_RK_NMAX] = {0}, dy1[WS_RK_NMAX] = {0};
    for (int i = 0; i < n; i++) {
        const double sc = atol + rtol * fabs(y[i]);
        d0 += (y[i] / sc) * (y[i] / sc);
        d1n += (dy[i] / sc) * (dy[i] / sc);
    }
    d0 = sqrt(d0 / n);
    d1n = sqrt(d1n / n);
    double h0 = (d0 < 1e-5 || d1n < 1e-5) ? 1e-6 : 0.01 * d0 / d1n;
    if (h0 > hmax) h0 = hmax;
    for (int i = 0; i < n; i++) tmp[i] = y[i] + h0 * dy[i];
    if (f(t + h0, tmp, dy1, ctx)) return h0 * 1e-3;
    double d2 = 0.0;
    for (int i = 0; i < n; i++) {
        const double sc = atol + rtol * fabs(y[i]);
        d2 += ((dy1[i] - dy[i]) / sc) * ((dy1[i] - dy[i]) / sc);
    }
    d2 = sqrt(d2 / n) / h0;
    const double dm = fmax(d1n, d2);
    const double h1 = (dm <= 1e-15) ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / dm, 0.2);
    double h = fmin(100.0 * h0, h1);
    if (h > hmax) h = hmax;
    return h;
}
