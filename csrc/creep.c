/*
 * creep.c -- the smooth creep models in physical units: Jacobian and a
 * stiff integrator.
 *
 * Realistic creep coefficients make eqs (1)-(4) stiff: the creep damping
 * rate 2 k / (m v) reaches thousands per second at low speed, and the tanh
 * model is stiffer still near zero creep.  The integrator is the linearly
 * implicit Euler method,
 *     (I - (h/n) J) (y_{i+1} - y_i) = (h/n) f(y_i),   i = 0 .. n-1,
 * with the analytic Jacobian J at the start of the step, for n = 1 .. 6,
 * extrapolated to order 6 by the Aitken-Neville scheme in h (Deuflhard's
 * SEULEX idea; Hairer & Wanner, Solving ODEs II, sec. IV.9).  The error
 * estimate is the difference of the two highest orders.  Steps land exactly
 * on the sample times, so no interpolation is needed.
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

/* ---- a 4 x 4 LU with partial pivoting -------------------------------- */

static int lu4(double a[16], int piv[4])
{
    for (int k = 0; k < 4; k++) {
        int pk = k;
        for (int i = k + 1; i < 4; i++)
            if (fabs(a[i * 4 + k]) > fabs(a[pk * 4 + k])) pk = i;
        piv[k] = pk;
        if (a[pk * 4 + k] == 0.0 || !isfinite(a[pk * 4 + k])) return WS_EDOMAIN;
        if (pk != k)
            for (int j = 0; j < 4; j++) {
                const double t = a[k * 4 + j];
                a[k * 4 + j] = a[pk * 4 + j];
                a[pk * 4 + j] = t;
            }
        for (int i = k + 1; i < 4; i++) {
            const double f = a[i * 4 + k] / a[k * 4 + k];
            a[i * 4 + k] = f;
            for (int j = k + 1; j < 4; j++) a[i * 4 + j] -= f * a[k * 4 + j];
        }
    }
    return WS_OK;
}

/* lu4 swaps whole rows (LAPACK style), so all swaps come before L. */
static void lu4_solve(const double a[16], const int piv[4], double b[4])
{
    for (int k = 0; k < 4; k++) {
        const int pk = piv[k];
        if (pk != k) {
            const double t = b[k];
            b[k] = b[pk];
            b[pk] = t;
        }
    }
    for (int k = 0; k < 4; k++)
        for (int i = k + 1; i < 4; i++) b[i] -= a[i * 4 + k] * b[k];
    for (int k = 3; k >= 0; k--) {
        for (int j = k + 1; j < 4; j++) b[k] -= a[k * 4 + j] * b[j];
        b[k] /= a[k * 4 + k];
    }
}

/* ---- the extrapolated linearly implicit Euler step -------------------- */

enum { WS_EXTRAP_K = 6 };
static const int seq[WS_EXTRAP_K] = {1, 2, 3, 4, 5, 6};

/* One step of size h from y: *ynew and the scaled error norm *err. */
static int seulex_step(const ws_wheelset *p, ws_creep_model model, const double y[4],
                       double h, double rtol, double atol, double ynew[4], double *err)
{
    double jac[16], f0[4], T[WS_EXTRAP_K][WS_EXTRAP_K][4];
    ws_creep_jacobian(p, model, y, jac);
    ws_creep_rhs(p, model, y, f0);
    for (int j = 0; j < WS_EXTRAP_K; j++) {
        const int n = seq[j];
        const double hs = h / n;
        double m[16];
        int piv[4];
        for (int i = 0; i < 16; i++) m[i] = -hs * jac[i];
        for (int i = 0; i < 4; i++) m[i * 4 + i] += 1.0;
        if (lu4(m, piv) != WS_OK) return WS_EDOMAIN;
        double yj[4], fj[4];
        memcpy(yj, y, sizeof yj);
        memcpy(fj, f0, sizeof fj);
        for (int i = 0; i < n; i++) {
            if (i > 0) ws_creep_rhs(p, model, yj, fj);
            double d[4] = {hs * fj[0], hs * fj[1], hs * fj[2], hs * fj[3]};
            lu4_solve(m, piv, d);
            for (int c = 0; c < 4; c++) yj[c] += d[c];
        }
        memcpy(T[j][0], yj, sizeof yj);
        for (int k = 1; k <= j; k++) {
            const double r = (double)seq[j] / (double)seq[j - k] - 1.0;
            for (int c = 0; c < 4; c++)
                T[j][k][c] = T[j][k - 1][c] + (T[j][k - 1][c] - T[j - 1][k - 1][c]) / r;
        }
    }
    const int K = WS_EXTRAP_K - 1;
    double sum = 0.0;
    for (int c = 0; c < 4; c++) {
        ynew[c] = T[K][K][c];
        const double sc = atol + rtol * fmax(fabs(y[c]), fabs(ynew[c]));
        const double e = (T[K][K][c] - T[K][K - 1][c]) / sc;
        sum += e * e;
    }
    /* Accept below a tenth of the tolerance: the global error of a growing
     * solution (above the critical speed) runs at up to ~40 times the
     * local tolerance, and the target is the tolerance itself. */
    *err = 10.0 * sqrt(sum / 4.0);
    if (!isfinite(*err) || !(isfinite(ynew[0]) && isfinite(ynew[1]) && isfinite(ynew[2]) &&
                            isfinite(ynew[3])))
        *err = INFINITY;
    return WS_OK;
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
    double t = 0.0, y[4];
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
    /* a first step from the fastest time scale of the Jacobian's rows */
    double jac[16], rate = 0.0;
    ws_creep_jacobian(p, model, y, jac);
    for (int i = 0; i < 16; i++) rate = fmax(rate, fabs(jac[i]));
    double h = fmin(t_end, (rate > 0.0) ? 1.0 / rate : t_end);
    while (t < t_end && (!t_eval || next < n_eval)) {
        const double target = t_eval ? t_eval[next] : t_end;
        double hh = fmin(h, target - t);
        int landed = hh >= target - t;
        if (!(hh > 16.0 * DBL_EPSILON * fmax(fabs(t), 1.0))) {
            if (target - t <= 16.0 * DBL_EPSILON * fmax(fabs(t), 1.0)) {
                hh = target - t;   /* a sample at the rounding of t: take it */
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
        } else if (seulex_step(p, model, y, hh, rtol, atol, ynew, &err) != WS_OK) {
            err = INFINITY;
        }
        if (err > 1.0) {
            h = hh * (isfinite(err) ? fmax(0.1, 0.9 * pow(err, -1.0 / WS_EXTRAP_K)) : 0.1);
            continue;
        }
        t = landed ? target : t + hh;
        memcpy(y, ynew, sizeof y);
        if (t_eval) {
            while (next < n_eval && t_eval[next] <= t) {
                if (push_creep(tr, t_eval[next], y)) return tr->status = WS_ENOMEM;
                next++;
            }
        } else if (push_creep(tr, t, y)) {
            return tr->status = WS_ENOMEM;
        }
        const double fac = (err > 0.0) ? 0.9 * pow(err, -1.0 / WS_EXTRAP_K) : 4.0;
        /* a step shortened to land on a sample does not shrink the next one */
        h = fmax(h, hh) * fmin(4.0, fmax(0.1, fac));
    }
    return tr->status = WS_OK;
}
