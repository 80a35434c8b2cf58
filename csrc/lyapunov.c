/* lyapunov.c -- Lyapunov spectra by Benettin's method: the tangent maps
 * over intervals (the smooth creep models' variational equations; the
 * Coulomb model's slipping phases, the saltation through a CROSS, the
 * stick-to-stick episodes) and a QR re-orthonormalisation after each
 * (docs/model.md section 7). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "wheelset.h"
#include "ws_internal.h"

/* QR of the 4 x 4 matrix a (row-major) by Householder reflections: q (row-
 * major, orthogonal) and the diagonal of r, signs chosen so that r's
 * diagonal is >= 0 (the basis keeps its orientation). */
void ws__qr(int n, const double *a, double *q, double *rdiag)
{
    double r[16], v[4];
    memcpy(r, a, (size_t)(n * n) * sizeof(double));
    for (int i = 0; i < n * n; i++) q[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
    for (int k = 0; k < n; k++) {
        double norm = 0.0;
        for (int i = k; i < n; i++) norm = hypot(norm, r[n * i + k]);
        if (norm == 0.0) continue;
        const double alpha = r[n * k + k] > 0.0 ? -norm : norm;
        for (int i = 0; i < n; i++) v[i] = (i < k) ? 0.0 : r[n * i + k];
        v[k] -= alpha;
        double vv = 0.0;
        for (int i = k; i < n; i++) vv += v[i] * v[i];
        if (vv == 0.0) continue;
        /* r <- (I - 2 v v^T / vv) r, q <- q (I - 2 v v^T / vv) */
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int i = k; i < n; i++) s += v[i] * r[n * i + j];
            s *= 2.0 / vv;
            for (int i = k; i < n; i++) r[n * i + j] -= s * v[i];
        }
        for (int i = 0; i < n; i++) {
            double s = 0.0;
            for (int l = k; l < n; l++) s += q[n * i + l] * v[l];
            s *= 2.0 / vv;
            for (int l = k; l < n; l++) q[n * i + l] -= s * v[l];
        }
    }
    for (int k = 0; k < n; k++) {
        rdiag[k] = r[n * k + k];
        if (rdiag[k] < 0.0) {   /* flip q's column k and r's row k */
            rdiag[k] = -rdiag[k];
            for (int i = 0; i < n; i++) q[n * i + k] = -q[n * i + k];
        }
    }
}

void ws__qr4(const double a[16], double q[16], double rdiag[4])
{
    ws__qr(4, a, q, rdiag);
}

int ws_creep_lyapunov(const ws_wheelset *p, ws_creep_model model, const double s0[4],
                      double t_transient, double t_end, size_t n_transient, size_t n_average,
                      double rtol, double atol, size_t max_steps, const ws_interrupt *intr,
                      double sums[4], double *running, double *fail_t, double fail_s[4])
{
    double s[4], Q[16], phi[16], A[16], Qn[16], d[4];
    memcpy(s, s0, sizeof s);
    for (int i = 0; i < 16; i++) Q[i] = (i % 5 == 0) ? 1.0 : 0.0;
    for (int i = 0; i < 4; i++) sums[i] = 0.0;
    *fail_t = NAN;
    if (model == WS_CREEP_COULOMB || n_average == 0 || !(t_end > t_transient) ||
        !(t_transient >= 0.0) || (t_transient > 0.0 && n_transient == 0))
        return WS_EARG;
    const size_t n = n_transient + n_average;
    double t = 0.0, t_avg = 0.0;
    for (size_t k = 0; k < n; k++) {
        const int averaging = k >= n_transient;
        const double dt = averaging ? (t_end - t_transient) / (double)n_average
                                    : t_transient / (double)n_transient;
        size_t steps = 0;
        double s1[4];
        const int st = ws_creep_flow(p, model, s, dt, rtol, atol, max_steps, intr, s1, phi, NULL,
                                     &steps);
        if (st != WS_OK) {   /* where the interval that failed began */
            *fail_t = t;
            memcpy(fail_s, s, 4 * sizeof(double));
            return st;
        }
        memcpy(s, s1, sizeof s);
        t += dt;
        /* A = phi Q, then A = Q' R */
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double acc = 0.0;
                for (int l = 0; l < 4; l++) acc += phi[4 * i + l] * Q[4 * l + j];
                A[4 * i + j] = acc;
            }
        ws__qr4(A, Qn, d);
        memcpy(Q, Qn, sizeof Q);
        if (averaging) {
            t_avg += dt;
            for (int i = 0; i < 4; i++) sums[i] += log(d[i]);   /* log 0 = -inf: rank lost */
            if (running) {
                double *row = running + 4 * (k - n_transient);
                for (int i = 0; i < 4; i++) row[i] = sums[i] / t_avg;
            }
        }
    }
    return WS_OK;
}

/* ---- the Coulomb model's spectrum (longtime.lyapunov_exponents) ---------- */

void ws_lyap_history_free(ws_lyap_history *h)
{
    free(h->times);
    free(h->running);
    h->times = h->running = NULL;
    h->count = h->cap = 0;
}

/* Benettin's accumulator: the basis Q (n x n), the sums of log R_ii over the
 * averaged intervals, their time, and the history. */
typedef struct {
    int n;
    double Q[16], sums[4], t;
    ws_lyap_history *h;
} qr_acc;

/* The basis' first vector along first (may be NULL: the identity). */
static void acc_init(qr_acc *acc, int n, const double *first, ws_lyap_history *h)
{
    memset(acc, 0, sizeof *acc);
    acc->n = n;
    acc->h = h;
    memset(h, 0, sizeof *h);
    h->n = n;
    double a[16];
    for (int i = 0; i < n * n; i++) a[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
    if (first) {
        double d[4];
        for (int i = 0; i < n; i++) a[n * i] = first[i];
        ws__qr(n, a, acc->Q, d);
    } else {
        memcpy(acc->Q, a, (size_t)(n * n) * sizeof(double));
    }
}

/* Q' R = phi Q; with average the logs of R's diagonal summed and a row of
 * the history (the averaging time and the running means). */
static int acc_push(qr_acc *acc, const double *phi, double dt, int average)
{
    const int n = acc->n;
    double A[16] = {0.0}, d[4];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int l = 0; l < n; l++) s += phi[n * i + l] * acc->Q[n * l + j];
            A[n * i + j] = s;
        }
    ws__qr(n, A, acc->Q, d);
    if (!average) return WS_OK;
    for (int i = 0; i < n; i++) acc->sums[i] += log(d[i]);   /* log 0 = -inf: rank lost */
    acc->t += dt;
    ws_lyap_history *h = acc->h;
    if (h->count == h->cap) {
        const size_t c = h->cap ? 2 * h->cap : 256;
        double *t = realloc(h->times, c * sizeof *t);
        if (t == NULL) return WS_ENOMEM;
        h->times = t;
        double *r = realloc(h->running, c * (size_t)n * sizeof *r);
        if (r == NULL) return WS_ENOMEM;
        h->running = r;
        h->cap = c;
    }
    h->times[h->count] = acc->t;
    for (int i = 0; i < n; i++) h->running[h->count * (size_t)n + (size_t)i] = acc->sums[i] / acc->t;
    h->count++;
    return WS_OK;
}

int ws_slip_lyapunov(const ws_normalized *q, const double z0[4], size_t n_int, double dt,
                     const ws_sim_options *opt, ws_lyap_history *h, size_t *fail_k,
                     double fail_z[4])
{
    qr_acc acc;
    acc_init(&acc, 4, NULL, h);
    *fail_k = 0;
    if (n_int == 0 || !(dt > 0.0)) return WS_EARG;
    double z[4];
    memcpy(z, z0, sizeof z);
    for (size_t k = 0; k < n_int; k++) {
        double z2[4], phi[16], elapsed = 0.0;
        size_t steps = 0;
        int st = ws_slip_variational(q, z, dt, 0.0, opt, z2, phi, &elapsed, &steps);
        if (st == WS_OK && !(elapsed == dt)) st = WS_EDOMAIN;   /* it reached Sigma */
        if (st != WS_OK) {
            *fail_k = k;
            memcpy(fail_z, z, sizeof z);
            return st;
        }
        memcpy(z, z2, sizeof z);
        if ((st = acc_push(&acc, phi, dt, 1)) != WS_OK) return st;
    }
    return WS_OK;
}

/* The tangent map through a CROSS from the state z2 just before it to z1
 * just after: the rolling coordinates carry over (their velocities agree on
 * Sigma), the crossing time moves by the radial creep perturbation over the
 * arrival rate, which shifts the departure along its own velocity. */
static void cross_saltation(const ws_normalized *q, const double z2[4], const double z1[4],
                            double S[16])
{
    double f2[4], f1[4];
    ws_slipping_rhs(q, z2, f2);
    ws_slipping_rhs(q, z1, f1);
    const double u = hypot(z2[0], z2[1]);
    const double u0 = z2[0] / u, u1 = z2[1] / u;
    const double udot = u0 * f2[0] + u1 * f2[1];   /* < 0: arriving */
    const double dtc[4] = {-u0 / udot, -u1 / udot, 0.0, 0.0};
    const double g[4] = {0.0 - f1[0], 0.0 - f1[1], f2[2] - f1[2], f2[3] - f1[3]};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            S[4 * i + j] = ((i >= 2 && i == j) ? 1.0 : 0.0) + g[i] * dtc[j];
}

int ws_cross_lyapunov(const ws_normalized *q, size_t m, const double *z_after,
                      const double *t_after, const double *t_before, size_t n_align,
                      const ws_sim_options *opt, ws_lyap_history *h, size_t *fail_k)
{
    qr_acc acc;
    *fail_k = 0;
    if (m < 2) {
        acc_init(&acc, 4, NULL, h);
        return WS_EARG;
    }
    double first[4];
    ws_slipping_rhs(q, z_after, first);   /* the basis' first vector along the flow */
    acc_init(&acc, 4, first, h);
    for (size_t k = 0; k + 1 < m; k++) {
        double z2[4], phi[16], S[16], SP[16], elapsed = 0.0;
        size_t steps = 0;
        int st = ws_slip_variational(q, z_after + 4 * k, t_before[k] - t_after[k], 0.0, opt, z2,
                                     phi, &elapsed, &steps);
        if (st != WS_OK) {
            *fail_k = k;
            return st;
        }
        cross_saltation(q, z2, z_after + 4 * (k + 1), S);
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0.0;
                for (int l = 0; l < 4; l++) s += S[4 * i + l] * phi[4 * l + j];
                SP[4 * i + j] = s;
            }
        if ((st = acc_push(&acc, SP, t_after[k + 1] - t_after[k], k >= n_align)) != WS_OK)
            return st;
    }
    return WS_OK;
}

int ws_stick_lyapunov(const ws_normalized *q, size_t m, const double *stick_t, double x0,
                      double y0, size_t n_align, size_t episodes, const ws_sim_options *opt,
                      ws_lyap_history *h)
{
    /* the first vector along the rolling flow (7), which the episodes map
     * onto itself (X f(B_k) = f(B_k+1)) */
    const double first[2] = {-q->omega / q->lam * y0, q->lam * q->omega * x0};
    qr_acc acc;
    acc_init(&acc, 2, first, h);
    if (m < 2 || episodes == 0) return WS_EARG;
    double bx = x0, by = y0;
    const size_t last = m - 1;
    for (size_t k = 0; k < last;) {
        /* episode groups end at the window's start */
        size_t nk = episodes < last - k ? episodes : last - k;
        const size_t lim = k < n_align ? n_align - k : last;
        if (lim < nk) nk = lim;
        const double horizon = 1.5 * (stick_t[k + nk] - stick_t[k]) + 1.0;
        ws_sim_options o = *opt;
        o.max_events = (4 * nk + 8) * (isfinite(q->delta) ? 8 : 1);
        ws_trajectory tr;
        ws_cycle cyc;
        int st = ws_slip_roll_cycle(q, bx, by, nk, horizon, &o, 1e-7, 1e-8, &tr, &cyc);
        ws_trajectory_free(&tr);
        if (st != WS_OK) return st;
        if (cyc.n_stick < nk) break;   /* drifted off the simulation's events: stop here */
        if ((st = acc_push(&acc, cyc.X, cyc.period, k >= n_align)) != WS_OK) return st;
        bx = cyc.stick_x;
        by = cyc.stick_y;
        k += nk;
    }
    return WS_OK;
}
