/* lyapunov.c -- Lyapunov spectra of the smooth creep models: Benettin's
 * method, the variational equations over intervals and a QR
 * re-orthonormalisation after each (docs/model.md section 7). */
#include <math.h>
#include <string.h>

#include "wheelset.h"
#include "ws_internal.h"

/* QR of the 4 x 4 matrix a (row-major) by Householder reflections: q (row-
 * major, orthogonal) and the diagonal of r, signs chosen so that r's
 * diagonal is >= 0 (the basis keeps its orientation). */
void ws__qr4(const double a[16], double q[16], double rdiag[4])
{
    double r[16], v[4];
    memcpy(r, a, sizeof r);
    for (int i = 0; i < 16; i++) q[i] = (i % 5 == 0) ? 1.0 : 0.0;
    for (int k = 0; k < 4; k++) {
        double norm = 0.0;
        for (int i = k; i < 4; i++) norm = hypot(norm, r[4 * i + k]);
        if (norm == 0.0) continue;
        const double alpha = r[4 * k + k] > 0.0 ? -norm : norm;
        for (int i = 0; i < 4; i++) v[i] = (i < k) ? 0.0 : r[4 * i + k];
        v[k] -= alpha;
        double vv = 0.0;
        for (int i = k; i < 4; i++) vv += v[i] * v[i];
        if (vv == 0.0) continue;
        /* r <- (I - 2 v v^T / vv) r, q <- q (I - 2 v v^T / vv) */
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int i = k; i < 4; i++) s += v[i] * r[4 * i + j];
            s *= 2.0 / vv;
            for (int i = k; i < 4; i++) r[4 * i + j] -= s * v[i];
        }
        for (int i = 0; i < 4; i++) {
            double s = 0.0;
            for (int l = k; l < 4; l++) s += q[4 * i + l] * v[l];
            s *= 2.0 / vv;
            for (int l = k; l < 4; l++) q[4 * i + l] -= s * v[l];
        }
    }
    for (int k = 0; k < 4; k++) {
        rdiag[k] = r[4 * k + k];
        if (rdiag[k] < 0.0) {   /* flip q's column k and r's row k */
            rdiag[k] = -rdiag[k];
            for (int i = 0; i < 4; i++) q[4 * i + k] = -q[4 * i + k];
        }
    }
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
