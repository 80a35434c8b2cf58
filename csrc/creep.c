/*
 * creep.c -- the smooth creep models in physical units: Jacobian and a
 * stiff integrator.
 *
 * Realistic creep coefficients make eqs (1)-(4) stiff: the creep damping
 * rate 2 k / (m v) reaches thousands per second at low speed, and the tanh
 * model is stiffer still near zero creep.  The integrator is the linearly
 * implicit Euler method,
 *     (I - (h/n) J) (y_{i+1} - y_i) = (h/n) f(y_i),   i = 0 .. n-1,
 * with the analytic Jacobian J at the start of the step, for n = 1 .. 8,
 * extrapolated to order 8 by the Aitken-Neville scheme in h (Deuflhard's
 * SEULEX idea; Hairer & Wanner, Solving ODEs II, sec. IV.9).  The error
 * estimate is the difference of the two highest orders.  The linear systems
 * reduce to 2 x 2 ones (the Jacobian's block structure).  Samples between
 * steps come from a dense output built from the internal values.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ws_internal.h"

/* tanh(s)/s and (sech^2 s - tanh(s)/s) / s^2, both even, with series at 0. */
static void tanh_parts(double s, double *tc, double *d)
{
    const double a = fabs(s), s2 = s * s;
    if (a < 1e-3) {
        *tc = 1.0 - s2 / 3.0 + 2.0 * s2 * s2 / 15.0;
        *d = -2.0 / 3.0 + 8.0 * s2 / 15.0;
        return;
    }
    const double th = tanh(a);
    *tc = th / a;
    *d = ((1.0 - th * th) - *tc) / s2;
}

void ws_creep_jacobian(const ws_wheelset *p, ws_creep_model model, const double s[4],
                       double jac[16])
{
    const double dy = s[2], dpsi = s[3];
    const double vhr = p->v * p->h / p->r;
    const double u_x = p->b * dpsi + vhr * s[0];
    const double u_y = dy - p->v * s[1];
    /* dF/du: F_x = -C g_x u_x tanhc(g_x u), likewise F_y */
    double fxx, fxy, fyx, fyy;
    if (model == WS_CREEP_LINEAR) {
        fxx = -p->k_x / p->v;
        fyy = -p->k_y / p->v;
        fxy = fyx = 0.0;
    } else {
        const double u = ws__norm2(u_x, u_y);
        const double gx = p->k_x / (p->C * p->v), gy = p->k_y / (p->C * p->v);
        double tcx, dx, tcy, dyy;
        tanh_parts(gx * u, &tcx, &dx);
        tanh_parts(gy * u, &tcy, &dyy);
        fxx = -p->C * gx * (tcx + gx * gx * u_x * u_x * dx);
        fxy = -p->C * gx * gx * gx * u_x * u_y * dx;
        fyy = -p->C * gy * (tcy + gy * gy * u_y * u_y * dyy);
        fyx = -p->C * gy * gy * gy * u_x * u_y * dyy;
    }
    /* du/ds: u_x = b dpsi + (v h/r) y, u_y = dy - v psi */
    const double dux[4] = {vhr, 0.0, 0.0, p->b};
    const double duy[4] = {0.0, -p->v, 1.0, 0.0};
    memset(jac, 0, 16 * sizeof(double));
    jac[0 * 4 + 2] = 1.0;
    jac[1 * 4 + 3] = 1.0;
    for (int j = 0; j < 4; j++) {
        jac[2 * 4 + j] = 2.0 / p->m * (fyx * dux[j] + fyy * duy[j]);
        jac[3 * 4 + j] = 2.0 * p->b / p->J * (fxx * dux[j] + fxy * duy[j]);
    }
    jac[2 * 4 + 0] -= p->s_y / p->m;
    jac[3 * 4 + 1] -= p->s_psi / p->J;
}

/* ---- the linear systems (I - hs J) d = b ---------------------------------
 * J = [[0, I], [A, B]] in 2 x 2 blocks (ws_creep_jacobian), so with the
 * Schur complement S = I - hs B - hs^2 A:
 *     S d_23 = b_23 + hs A b_01,   d_01 = b_01 + hs d_23.                  */

typedef struct {
    double hs, a[4], s_inv[4];   /* A row-major; the inverse of S */
} ws__shifted;

static int shifted_init(ws__shifted *m, const double jac[16], double hs)
{
    m->hs = hs;
    m->a[0] = jac[8];
    m->a[1] = jac[9];
    m->a[2] = jac[12];
    m->a[3] = jac[13];
    const double s00 = 1.0 - hs * jac[10] - hs * hs * jac[8];
    const double s01 = -hs * jac[11] - hs * hs * jac[9];
    const double s10 = -hs * jac[14] - hs * hs * jac[12];
    const double s11 = 1.0 - hs * jac[15] - hs * hs * jac[13];
    const double det = s00 * s11 - s01 * s10;
    const double size = fabs(s00 * s11) + fabs(s01 * s10);
    if (!(fabs(det) > 1e-13 * size) || !isfinite(det)) return WS_EDOMAIN;
    m->s_inv[0] = s11 / det;
    m->s_inv[1] = -s01 / det;
    m->s_inv[2] = -s10 / det;
    m->s_inv[3] = s00 / det;
    return WS_OK;
}

static void shifted_solve(const ws__shifted *m, double b[4])
{
    const double w0 = b[2] + m->hs * (m->a[0] * b[0] + m->a[1] * b[1]);
    const double w1 = b[3] + m->hs * (m->a[2] * b[0] + m->a[3] * b[1]);
    b[2] = m->s_inv[0] * w0 + m->s_inv[1] * w1;
    b[3] = m->s_inv[2] * w0 + m->s_inv[3] * w1;
    b[0] += m->hs * b[2];
    b[1] += m->hs * b[3];
}

/* ---- the extrapolated linearly implicit Euler step -------------------- */

enum { WS_EXTRAP_K = 8 };
/* The accepted error is the estimate times this factor: the global error of
 * a growing solution (above the critical speed) runs at several times the
 * local tolerance, and the target is the tolerance itself. */
#define WS_CREEP_SAFETY 10.0

/* Internal values of one step: row j (n = j + 1 substeps) holds n + 1
 * states at t0 + i h / n, i = 0 .. n. */
typedef struct {
    double h;
    double y[WS_EXTRAP_K][WS_EXTRAP_K + 1][4];
} ws__stages;

/* Aitken-Neville extrapolation to h -> 0 of v[first..K-1] (row j computed
 * with n = j + 1 substeps; the error expands in powers of h / n), in place;
 * the result is returned in out. */
static void extrapolate(double v[WS_EXTRAP_K][4], int first, double out[4])
{
    for (int m = 1; first + m < WS_EXTRAP_K; m++)
        for (int j = WS_EXTRAP_K - 1; j >= first + m; j--) {
            const double r = (double)(j + 1) / (double)(j + 1 - m) - 1.0;
            for (int c = 0; c < 4; c++) v[j][c] += (v[j][c] - v[j - 1][c]) / r;
        }
    memcpy(out, v[WS_EXTRAP_K - 1], 4 * sizeof(double));
}

/* One step of size h from y, given f0 = f(y) and jac = J(y): *ynew, the
 * scaled error norm *err (the difference of the two highest orders) and the
 * internal values for the dense output. */
static int seulex_step(const ws__creep_coef *cf, const double y[4],
                       const double f0[4], const double jac[16], double h, double rtol,
                       double atol, ws__stages *st, double ynew[4], double *err)
{
    double v[WS_EXTRAP_K][4];
    st->h = h;
    for (int j = 0; j < WS_EXTRAP_K; j++) {
        const int n = j + 1;
        const double hs = h / n;
        ws__shifted m;
        if (shifted_init(&m, jac, hs) != WS_OK) return WS_EDOMAIN;
        double fj[4];
        memcpy(st->y[j][0], y, 4 * sizeof(double));
        memcpy(fj, f0, sizeof fj);
        for (int i = 0; i < n; i++) {
            if (i > 0) ws__creep_rhs(cf, st->y[j][i], fj);
            double d[4] = {hs * fj[0], hs * fj[1], hs * fj[2], hs * fj[3]};
            shifted_solve(&m, d);
            for (int c = 0; c < 4; c++) st->y[j][i + 1][c] = st->y[j][i][c] + d[c];
        }
        memcpy(v[j], st->y[j][n], 4 * sizeof(double));
    }
    /* the second-best value T[K][K-1], from rows 1 .. K-1 */
    double w[WS_EXTRAP_K][4], lower[4];
    memcpy(w, v, sizeof w);
    extrapolate(w, 1, lower);
    extrapolate(v, 0, ynew);
    double sum = 0.0;
    for (int c = 0; c < 4; c++) {
        const double sc = atol + rtol * fmax(fabs(y[c]), fabs(ynew[c]));
        const double e = (ynew[c] - lower[c]) / sc;
        sum += e * e;
    }
    *err = WS_CREEP_SAFETY * sqrt(sum / 4.0);
    if (!isfinite(*err) || !(isfinite(ynew[0]) && isfinite(ynew[1]) && isfinite(ynew[2]) &&
                            isfinite(ynew[3])))
        *err = INFINITY;
    return WS_OK;
}

/* ---- dense output (after Hairer & Ostermann's idea for SEULEX) ---------
 * The k-th derivative at the step's end, times h^k, from the backward
 * differences of each row's last k + 1 internal values, n^k nabla^k y_n,
 * extrapolated over the rows with n >= k + 1 (so the step's first value, in
 * which a stiff component may not yet be damped, never enters a difference):
 * error O(h^(K-k)) h^k.  The output polynomial in s = theta - 1,
 *     u = y1 + sum_{k=1}^{K-1} D_k s^k / k! + c s^K,  u(-1) = y0,
 * is then accurate to O(h^K) on the whole step, and stiff components enter
 * only through damped internal values. */
typedef struct {
    double t0, h, y0[4], y1[4], d[WS_EXTRAP_K][4], c[4];
} ws__dense;

static void dense_build(const ws__stages *st, double t0, const double y0[4],
                        const double y1[4], ws__dense *dn)
{
    dn->t0 = t0;
    dn->h = st->h;
    memcpy(dn->y0, y0, sizeof dn->y0);
    memcpy(dn->y1, y1, sizeof dn->y1);
    double fact = 1.0, sgn = 1.0, acc[4] = {0.0, 0.0, 0.0, 0.0};
    for (int k = 1; k < WS_EXTRAP_K; k++) {
        double v[WS_EXTRAP_K][4];
        for (int j = k; j < WS_EXTRAP_K; j++) {
            const int n = j + 1;
            double nk = 1.0, binom = 1.0;
            for (int i = 0; i < k; i++) nk *= n;
            for (int c = 0; c < 4; c++) v[j][c] = 0.0;
            for (int m = 0; m <= k; m++) {   /* nabla^k y_n */
                const double wgt = ((m & 1) ? -binom : binom) * nk;
                for (int c = 0; c < 4; c++) v[j][c] += wgt * st->y[j][n - m][c];
                binom = binom * (k - m) / (m + 1);
            }
        }
        extrapolate(v, k, dn->d[k]);
        fact *= k;
        sgn = -sgn;
        for (int c = 0; c < 4; c++) acc[c] += dn->d[k][c] * sgn / fact;
    }
    const double s_k = (WS_EXTRAP_K & 1) ? -1.0 : 1.0;   /* (-1)^K */
    /* stored times K!, for dense_eval's Horner scheme */
    for (int c = 0; c < 4; c++) dn->c[c] = s_k * (y0[c] - y1[c] - acc[c]) * fact * WS_EXTRAP_K;
}

static void dense_eval(const ws__dense *dn, double t, double out[4])
{
    const double s = (t - dn->t0) / dn->h - 1.0;
    for (int c = 0; c < 4; c++) {
        /* Horner: y1 + s (D1 + s/2 (D2 + ... + s/(K-1) (D_{K-1} + s/K c K!))) */
        double acc = dn->c[c];
        for (int k = WS_EXTRAP_K - 1; k >= 1; k--) acc = dn->d[k][c] + s * acc / (k + 1);
        out[c] = dn->y1[c] + s * acc;
    }
}

static int push_creep(ws_creep_trajectory *tr, double t, const double s[4])
{
    if (tr->n == tr->cap) {
        const size_t nc = tr->cap ? 2 * tr->cap : 256;
        double *nt = realloc(tr->t, nc * sizeof(double));
        if (nt == NULL) return WS_ENOMEM;
        tr->t = nt;
        double *ns = realloc(tr->s, 4 * nc * sizeof(double));
        if (ns == NULL) return WS_ENOMEM;
        tr->s = ns;
        tr->cap = nc;
    }
    tr->t[tr->n] = t;
    memcpy(tr->s + 4 * tr->n, s, 4 * sizeof(double));
    tr->n++;
    return WS_OK;
}

void ws_creep_trajectory_free(ws_creep_trajectory *tr)
{
    free(tr->t);
    free(tr->s);
    memset(tr, 0, sizeof *tr);
}

int ws_simulate_creep(const ws_wheelset *p, ws_creep_model model, const double s0[4],
                      double t_end, const double *t_eval, size_t n_eval, double rtol,
                      double atol, size_t max_steps, ws_creep_trajectory *tr)
{
    memset(tr, 0, sizeof *tr);
    if (ws_wheelset_check(p, NULL) != WS_OK) return tr->status = WS_EPARAM;
    if (!(isfinite(t_end) && t_end >= 0.0) || !(rtol > 0.0) || !(atol > 0.0) ||
        !(isfinite(s0[0]) && isfinite(s0[1]) && isfinite(s0[2]) && isfinite(s0[3])))
        return tr->status = WS_EARG;
    for (size_t i = 0; t_eval && i < n_eval; i++)
        if (!(t_eval[i] >= 0.0 && t_eval[i] <= t_end) || (i > 0 && t_eval[i] < t_eval[i - 1]))
            return tr->status = WS_EARG;
    double t = 0.0, y[4], f[4], jac[16];
    memcpy(y, s0, sizeof y);
    size_t next = 0;
    if (t_eval) {
        while (next < n_eval && t_eval[next] <= 0.0) {
            if (push_creep(tr, 0.0, y)) return tr->status = WS_ENOMEM;
            next++;
        }
    } else if (push_creep(tr, 0.0, y)) {
        return tr->status = WS_ENOMEM;
    }
    ws__creep_coef cf;
    ws__creep_coef_init(p, model, &cf);
    ws__creep_rhs(&cf, y, f);
    ws_creep_jacobian(p, model, y, jac);
    /* a first step from the fastest time scale of the Jacobian's rows */
    double rate = 0.0;
    for (int i = 0; i < 16; i++) rate = fmax(rate, fabs(jac[i]));
    double h = fmin(t_end, (rate > 0.0) ? 1.0 / rate : t_end);
    ws__stages st;
    while (t < t_end && (!t_eval || next < n_eval)) {
        double hh = fmin(h, t_end - t);
        int landed = hh >= t_end - t;
        if (!(hh > 16.0 * DBL_EPSILON * fmax(fabs(t), 1.0))) {
            if (t_end - t <= 16.0 * DBL_EPSILON * fmax(fabs(t), 1.0)) {
                hh = t_end - t;   /* the end at the rounding of t: take it */
                landed = 1;
            } else {
                tr->fail_t = t;
                return tr->status = WS_ESTEP;
            }
        }
        if (++tr->steps > max_steps) {
            tr->fail_t = t;
            return tr->status = WS_EMAXSTEPS;
        }
        double ynew[4], err;
        if (hh <= 0.0) {
            memcpy(ynew, y, sizeof ynew);
            err = 0.0;
        } else if (seulex_step(&cf, y, f, jac, hh, rtol, atol, &st, ynew, &err) != WS_OK) {
            err = INFINITY;
        }
        if (err > 1.0) {
            h = hh * (isfinite(err) ? fmax(0.1, 0.9 * pow(err, -1.0 / WS_EXTRAP_K)) : 0.1);
            continue;
        }
        const double t1 = landed ? t_end : t + hh;
        if (t_eval) {
            int built = 0;
            ws__dense dn;
            while (next < n_eval && t_eval[next] <= t1) {
                double s[4];
                if (t_eval[next] >= t1 || !(hh > 0.0)) {
                    memcpy(s, ynew, sizeof s);
                } else {
                    if (!built) dense_build(&st, t, y, ynew, &dn);
                    built = 1;
                    dense_eval(&dn, t_eval[next], s);
                }
                if (push_creep(tr, t_eval[next], s)) return tr->status = WS_ENOMEM;
                next++;
            }
        } else if (push_creep(tr, t1, ynew)) {
            return tr->status = WS_ENOMEM;
        }
        t = t1;
        memcpy(y, ynew, sizeof y);
        ws__creep_rhs(&cf, y, f);
        ws_creep_jacobian(p, model, y, jac);
        const double fac = (err > 0.0) ? 0.9 * pow(err, -1.0 / WS_EXTRAP_K) : 4.0;
        h = hh * fmin(4.0, fmax(0.1, fac));
    }
    return tr->status = WS_OK;
}
