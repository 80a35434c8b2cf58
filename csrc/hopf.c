/*
 * hopf.c -- the Hopf point of the smooth creep models at the centred
 * equilibrium s = 0 and its first Lyapunov coefficient.
 *
 * The Hopf system: at the speed v the Jacobian A(v) = J(0; v) has the
 * eigenvalue i omega with the eigenvector q,
 *     (A(v) - i omega I) q = 0,   c^T q = 1   (c real, fixing scale and phase),
 * ten real equations in (Re q, Im q, omega, v), solved by Newton's method
 * from a guess (dA/dv by central differences of the analytic Jacobian).
 *
 * The first Lyapunov coefficient (Kuznetsov, Elements of Applied Bifurcation
 * Theory, eq. 3.20), with <q, q> = 1, A^T p = -i omega p, <p, q> = 1
 * (<a, b> = conj(a)^T b):
 *     l1 = Re( <p, C(q,q,conj q)> - 2 <p, B(q, A^-1 B(q, conj q))>
 *              + <p, B(conj q, (2 i omega - A)^-1 B(q, q))> ) / (2 omega).
 * The creep forces are odd in the creep velocity u, so B = 0 at s = 0 and
 * only the third derivative enters: with tanh(g r) / r = g - g^3 r^2 / 3 + ...
 * the cubic part of F_x = -(k_x / v) u_x tanhc(g_x |u|) is
 * (k_x g_x^2 / (3 v)) |u|^2 u_x, whose symmetric third derivative is
 *     D^3[a, b, c] = (2 k_x g_x^2 / (3 v)) ((a.b) c_x + (a.c) b_x + (b.c) a_x)
 * (bilinear dots, no conjugation), likewise F_y.  The linear model has
 * no cubic part: l1 = 0 there.  The flange acts only beyond |y| = delta > 0,
 * so it does not enter.
 *
 * Complex vectors are kept as real and imaginary parts; the complex linear
 * systems are solved in their real 2n x 2n form.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ws_internal.h"

enum { HOPF_N = 10 };

/* A(v) = J(0; v) of the model (the same for both: the tanh law is linear at u = 0). */
static void jacobian_at(const ws_wheelset *p, double v, double jac[16])
{
    ws_wheelset pv = *p;
    pv.v = v;
    const double s0[4] = {0.0, 0.0, 0.0, 0.0};
    ws_creep_jacobian(&pv, WS_CREEP_LINEAR, s0, jac);
}

/* Whether the linear model at speed v has an eigenvalue with a positive real
 * part: 1 where the Routh-Hurwitz conditions fail, 0 where they hold, -1
 * where the polynomial is not finite.  Eqs (1)-(2) with the linear law (4)
 * at s = 0 (the flange's dead band is closed there) give the characteristic
 * polynomial directly,
 *   det [J l^2 + c_psi l + s_psi,  2 b k_x h / r;  -2 k_y,  m l^2 + c_y l + s_y]
 *   = a0 l^4 + a1 l^3 + a2 l^2 + a3 l + a4,
 * c_psi = 2 b^2 k_x / v, c_y = 2 k_y / v: every coefficient a sum of positive
 * terms, exact to rounding even where the eigenvalues spread over ten
 * decades (at 0.01 m/s the creep damping is 1e9 times the slow pair's rate;
 * the coefficients of the Jacobian's polynomial lose the slow pair there). */
static int linear_unstable(const ws_wheelset *p, double v)
{
    const double cpsi = 2.0 * p->b * p->b * p->k_x / v, cy = 2.0 * p->k_y / v;
    const double a0 = p->J * p->m;
    const double a1 = p->J * cy + p->m * cpsi;
    const double a2 = p->J * p->s_y + cpsi * cy + p->m * p->s_psi;
    const double a3 = cpsi * p->s_y + cy * p->s_psi;
    const double a4 = p->s_psi * p->s_y + 4.0 * p->b * p->k_x * p->h * p->k_y / p->r;
    const double d2 = a1 * a2 - a0 * a3;
    const double d3 = a1 * a2 * a3 - a1 * a1 * a4 - a0 * a3 * a3;
    if (!(isfinite(a0) && isfinite(a1) && isfinite(a2) && isfinite(a3) && isfinite(a4) &&
          isfinite(d2) && isfinite(d3)))
        return -1;
    const int stable = a0 > 0.0 && a1 > 0.0 && a3 > 0.0 && a4 > 0.0 && d2 > 0.0 && d3 > 0.0;
    return !stable;
}

int ws_linear_critical_speed(const ws_wheelset *p, double v_max, double rtol, double *v_crit)
{
    *v_crit = NAN;
    if (ws_wheelset_check(p, NULL) != WS_OK) return WS_EPARAM;
    ws_wheelset lin;
    if (p->geom_n > 0) {   /* a geometry's linearisation at y = 0 is a cone's */
        ws__geom_linearised(p, &lin);
        p = &lin;
    }
    if (!(isfinite(v_max) && v_max > 0.01) || !(rtol > 0.0)) return WS_EARG;
    enum { GRID = 2001 };
    const double la = log10(0.01), lb = log10(v_max);
    double lo = 0.01;
    for (int i = 0; i < GRID; i++) {
        /* the grid of np.geomspace(0.01, v_max, 2001), its ends exact */
        const double v = (i == 0) ? 0.01 : (i == GRID - 1) ? v_max
                         : pow(10.0, la + (lb - la) * (double)i / (GRID - 1));
        const int u = linear_unstable(p, v);
        if (u < 0) return WS_EDOMAIN;
        if (!u) {
            lo = v;
            continue;
        }
        if (i == 0) {
            *v_crit = 0.01;
            return WS_OK;
        }
        double hi = v;
        for (int it = 0; it < 64 && hi - lo > rtol * hi; it++) {
            const double mid = 0.5 * (lo + hi);
            if (!(lo < mid && mid < hi)) break;   /* adjacent doubles */
            const int um = linear_unstable(p, mid);
            if (um < 0) return WS_EDOMAIN;
            if (um) hi = mid; else lo = mid;
        }
        *v_crit = 0.5 * (lo + hi);
        return WS_OK;
    }
    *v_crit = INFINITY;
    return WS_OK;
}

/* The symmetric third derivative of eqs (1)-(4) at s = 0 (tanh model) on
 * complex vectors a, b, c (real parts ar.., imaginary ai..): out (re, im). */
static void third_derivative(const ws_wheelset *p, const double ar[4], const double ai[4],
                             const double br[4], const double bi[4], const double cr[4],
                             const double ci[4], double outr[4], double outi[4])
{
    const double vhr = p->v * p->h / p->r;
    /* u = L s: u_x = b dpsi + vhr y, u_y = dy - v psi */
    const double ux[3][2] = {{p->b * ar[3] + vhr * ar[0], p->b * ai[3] + vhr * ai[0]},
                             {p->b * br[3] + vhr * br[0], p->b * bi[3] + vhr * bi[0]},
                             {p->b * cr[3] + vhr * cr[0], p->b * ci[3] + vhr * ci[0]}};
    const double uy[3][2] = {{ar[2] - p->v * ar[1], ai[2] - p->v * ai[1]},
                             {br[2] - p->v * br[1], bi[2] - p->v * bi[1]},
                             {cr[2] - p->v * cr[1], ci[2] - p->v * ci[1]}};
    /* complex products */
#define CMUL(x, y, o) do { (o)[0] = (x)[0] * (y)[0] - (x)[1] * (y)[1]; \
                           (o)[1] = (x)[0] * (y)[1] + (x)[1] * (y)[0]; } while (0)
    double dot[3][2], t[2];   /* a.b, a.c, b.c */
    const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (int k = 0; k < 3; k++) {
        const int i = pairs[k][0], j = pairs[k][1];
        CMUL(ux[i], ux[j], dot[k]);
        CMUL(uy[i], uy[j], t);
        dot[k][0] += t[0];
        dot[k][1] += t[1];
    }
    /* (a.b) c_? + (a.c) b_? + (b.c) a_? for ? = x, y */
    double sx[2] = {0.0, 0.0}, sy[2] = {0.0, 0.0};
    const int other[3] = {2, 1, 0};
    for (int k = 0; k < 3; k++) {
        CMUL(dot[k], ux[other[k]], t);
        sx[0] += t[0];
        sx[1] += t[1];
        CMUL(dot[k], uy[other[k]], t);
        sy[0] += t[0];
        sy[1] += t[1];
    }
#undef CMUL
    const double gx = p->k_x / (p->C * p->v), gy = p->k_y / (p->C * p->v);
    const double cx = 2.0 * p->k_x * gx * gx / (3.0 * p->v);
    const double cy = 2.0 * p->k_y * gy * gy / (3.0 * p->v);
    outr[0] = outr[1] = outi[0] = outi[1] = 0.0;
    outr[2] = 2.0 / p->m * cy * sy[0];
    outi[2] = 2.0 / p->m * cy * sy[1];
    outr[3] = 2.0 * p->b / p->J * cx * sx[0];
    outi[3] = 2.0 * p->b / p->J * cx * sx[1];
}

/* The Hopf system F(X) = 0 at X = (Re q, Im q, omega, v) with q[kc] = 1,
 * and its Jacobian dF/dX (row-major 10 x 10; dA/dv by central differences). */
static void hopf_system(const ws_wheelset *p, const double X[HOPF_N], int kc, double G[HOPF_N],
                        double M[HOPF_N * HOPF_N])
{
    const double v = X[9], w = X[8];
    double A[16], Ap[16], Am[16], Av[16];
    const double dv = 1e-6 * v;
    jacobian_at(p, v, A);
    jacobian_at(p, v + dv, Ap);
    jacobian_at(p, v - dv, Am);
    for (int i = 0; i < 16; i++) Av[i] = (Ap[i] - Am[i]) / (2.0 * dv);
    const double *qr = X, *qi = X + 4;
    memset(M, 0, HOPF_N * HOPF_N * sizeof *M);
    for (int i = 0; i < 4; i++) {
        double aqr = 0.0, aqi = 0.0, vqr = 0.0, vqi = 0.0;
        for (int j = 0; j < 4; j++) {
            aqr += A[4 * i + j] * qr[j];
            aqi += A[4 * i + j] * qi[j];
            vqr += Av[4 * i + j] * qr[j];
            vqi += Av[4 * i + j] * qi[j];
            M[i * HOPF_N + j] = A[4 * i + j];             /* d R1 / d qr */
            M[(4 + i) * HOPF_N + 4 + j] = A[4 * i + j];   /* d R2 / d qi */
        }
        G[i] = aqr + w * qi[i];           /* R1 = A qr + w qi */
        G[4 + i] = aqi - w * qr[i];       /* R2 = A qi - w qr */
        M[i * HOPF_N + 4 + i] = w;
        M[(4 + i) * HOPF_N + i] = -w;
        M[i * HOPF_N + 8] = qi[i];
        M[(4 + i) * HOPF_N + 8] = -qr[i];
        M[i * HOPF_N + 9] = vqr;
        M[(4 + i) * HOPF_N + 9] = vqi;
    }
    G[8] = qr[kc] - 1.0;
    G[9] = qi[kc];
    M[8 * HOPF_N + kc] = 1.0;
    M[9 * HOPF_N + 4 + kc] = 1.0;
}

/* X = (q / q[kc], omega, v) with kc the largest component of q; kc, or -1
 * if q is not finite or zero. */
static int hopf_unknowns(double v, double omega, const double qr[4], const double qi[4],
                         double X[HOPF_N])
{
    int kc = 0;
    for (int i = 0; i < 4; i++) {
        if (!(isfinite(qr[i]) && isfinite(qi[i]))) return -1;
        if (hypot(qr[i], qi[i]) > hypot(qr[kc], qi[kc])) kc = i;
    }
    const double nk = qr[kc] * qr[kc] + qi[kc] * qi[kc];
    if (!(nk > 0.0)) return -1;
    for (int i = 0; i < 4; i++) {   /* q / q[kc] */
        X[i] = (qr[i] * qr[kc] + qi[i] * qi[kc]) / nk;
        X[4 + i] = (qi[i] * qr[kc] - qr[i] * qi[kc]) / nk;
    }
    X[8] = omega;
    X[9] = v;
    return kc;
}

/* Polach's law agrees with the tanh law (3) of the coefficients lam1 k_i and
 * the friction force mu C up to third order in u (what the Hopf point and
 * its l1 see): its expansion F_i = -(k_i/v) u_i ((kA + kS)/2 - (pi^2/32) c3
 * (k_i u / (C v))^2 + O(u^3)), c3 = kA^3 + kS^3 / 3 (the friction's fall
 * with u enters at the fourth order), against the tanh law's -(k_i/v) u_i
 * (1 - (k_i u / (C v))^2 / 3): lam1 = (kA + kS)/2, mu = sqrt(32 lam1^3 /
 * (3 pi^2 c3)). */
static void polach_as_tanh(const ws_wheelset *p, const ws__polach *w, ws_wheelset *pe);

/* The wheelset whose linear model (4) is the model's linearisation at s = 0
 * (Polach's: polach_as_tanh; the others': p itself), in place. */
static void linearised(ws_creep_model model, ws_wheelset *p)
{
    ws__polach w;
    if (ws__polach_of(model, &w) == WS_OK) polach_as_tanh(p, &w, p);
}

void ws_creep_linearised(const ws_wheelset *p, ws_creep_model model, ws_wheelset *out)
{
    if (p->geom_n > 0) ws__geom_linearised(p, out);   /* a cone's, at y = 0 */
    else *out = *p;
    linearised(model, out);
}

static void polach_as_tanh(const ws_wheelset *p, const ws__polach *w, ws_wheelset *pe)
{
    const double lam1 = 0.5 * (w->kA + w->kS);
    const double c3 = w->kA * w->kA * w->kA + w->kS * w->kS * w->kS / 3.0;
    *pe = *p;
    pe->k_x *= lam1;
    pe->k_y *= lam1;
    pe->C *= sqrt(32.0 * lam1 * lam1 * lam1 / (3.0 * WS_PI * WS_PI * c3));
}

int ws_hopf_point(const ws_wheelset *p, ws_creep_model model, double v0, double omega0,
                  const double q0r[4], const double q0i[4], ws_hopf *out)
{
    memset(out, 0, sizeof *out);
    out->v = out->omega = out->l1 = NAN;
    if (ws_wheelset_check(p, NULL) != WS_OK) return WS_EPARAM;
    /* (a geometry table's pieces are linear: no third derivative for l1) */
    if (!(isfinite(v0) && v0 > 0.0) || !(isfinite(omega0) && omega0 > 0.0) ||
        model == WS_CREEP_COULOMB || p->geom_n > 0)
        return WS_EARG;
    ws__polach pw;
    if (ws__polach_of(model, &pw) == WS_OK) {
        ws_wheelset pe;
        polach_as_tanh(p, &pw, &pe);
        return ws_hopf_point(&pe, WS_CREEP_TANH, v0, omega0, q0r, q0i, out);
    }
    /* X = (qr, qi, omega, v), q scaled so that q[kc] = 1 (the guess's largest component) */
    double X[HOPF_N];
    const int kc = hopf_unknowns(v0, omega0, q0r, q0i, X);
    if (kc < 0) return WS_EARG;
    /* converged at a step below 1e-14, or two steps after one below 1e-9
     * (quadratic convergence: rounding then sets the last digits) */
    int converged = 0, small = 0;
    for (int it = 0; it < 50 && !converged; it++) {
        double G[HOPF_N], M[HOPF_N * HOPF_N];
        hopf_system(p, X, kc, G, M);
        for (int i = 0; i < HOPF_N; i++) G[i] = -G[i];
        if (ws__solve(HOPF_N, M, G) != WS_OK) return WS_EDOMAIN;
        for (int i = 0; i < HOPF_N; i++) {
            X[i] += G[i];
            if (!isfinite(X[i])) return WS_EDOMAIN;
        }
        double step = fmax(fabs(G[9]) / X[9], fabs(G[8]) / X[8]);
        for (int i = 0; i < 8; i++) step = fmax(step, fabs(G[i]));
        if (!(X[9] > 0.0) || !(X[8] > 0.0)) return WS_EDOMAIN;
        if (step <= 1e-9) small++;
        converged = step <= 1e-14 || small >= 3;
        out->iterations = it + 1;
    }
    if (!converged) return WS_EDOMAIN;
    const double v = X[9], w = X[8];
    ws_wheelset pv = *p;
    pv.v = v;
    /* q with <q, q> = 1 (and q[kc] real positive) */
    double qr[4], qi[4], nq = 0.0;
    for (int i = 0; i < 4; i++) nq += X[i] * X[i] + X[4 + i] * X[4 + i];
    nq = sqrt(nq);
    for (int i = 0; i < 4; i++) {
        qr[i] = X[i] / nq;
        qi[i] = X[4 + i] / nq;
    }
    /* p: A^T p = -i w p, <p, q> = 1, from the bordered system
     * [[A^T + i w I, q], [conj(q)^T, 0]] (p, s) = (0, 1) in real form; the
     * border q makes it regular, and s = 0 at the solution */
    double A[16];
    jacobian_at(p, v, A);
    enum { NB = 10 };
    double M[NB * NB], b[NB];
    memset(M, 0, sizeof M);
    memset(b, 0, sizeof b);
    /* unknowns (pr (4), pi (4), sr, si); rows: re (4), im (4), the border (2) */
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++) {
            M[i * NB + j] = A[4 * j + i];             /* (A^T pr) */
            M[(4 + i) * NB + 4 + j] = A[4 * j + i];   /* (A^T pi) */
        }
        M[i * NB + 4 + i] = -w;   /* re of i w p: -w pi */
        M[(4 + i) * NB + i] = w;  /* im of i w p: w pr */
        M[i * NB + 8] = qr[i];    /* + s q */
        M[i * NB + 9] = -qi[i];
        M[(4 + i) * NB + 8] = qi[i];
        M[(4 + i) * NB + 9] = qr[i];
        /* conj(q)^T p = sum (qr - i qi)(pr + i pi) */
        M[8 * NB + i] = qr[i];
        M[8 * NB + 4 + i] = qi[i];
        M[9 * NB + i] = -qi[i];
        M[9 * NB + 4 + i] = qr[i];
    }
    b[8] = 1.0;
    if (ws__solve(NB, M, b) != WS_OK) return WS_EDOMAIN;
    /* <p, q> = conj(p)^T q = 1: the system gave conj(q)^T p = 1, i.e. <q, p> = 1,
     * whose conjugate is <p, q> = 1 */
    const double *pr = b, *pim = b + 4;
    double l1 = 0.0;
    if (model == WS_CREEP_TANH) {
        double cr[4], ci[4];
        third_derivative(&pv, qr, qi, qr, qi, qr, (const double[4]){-qi[0], -qi[1], -qi[2], -qi[3]},
                         cr, ci);
        /* Re <p, C> = Re sum conj(p) C = sum (pr cr + pi ci) */
        double re = 0.0;
        for (int i = 0; i < 4; i++) re += pr[i] * cr[i] + pim[i] * ci[i];
        l1 = re / (2.0 * w);
    }
    out->v = v;
    out->omega = w;
    out->l1 = l1;
    memcpy(out->q_re, qr, sizeof qr);
    memcpy(out->q_im, qi, sizeof qi);
    memcpy(out->p_re, pr, 4 * sizeof(double));
    memcpy(out->p_im, pim, 4 * sizeof(double));
    return isfinite(l1) ? WS_OK : WS_EDOMAIN;
}

/* ---- the Hopf curve in a second parameter --------------------------------- */

/* From the Hopf point h at the parameters pv (pv[field] = a) to the one at
 * pv[field] = b: the tangent predictor dX/dpar = -(dF/dX)^-1 dF/dpar of the
 * Hopf system (dA/dpar by central differences), then Newton's method.  A
 * corrector that lands more than 5% from the predicted speed or frequency
 * has jumped to another branch: WS_EDOMAIN. */
static int hopf_predict_correct(const double pv[WS_NPHYS], ws_creep_model model, int field,
                                double a, const ws_hopf *h, double b, ws_hopf *out)
{
    double pa[WS_NPHYS], pb[WS_NPHYS], X[HOPF_N], G[HOPF_N], M[HOPF_N * HOPF_N];
    memcpy(pa, pv, sizeof pa);
    memcpy(pb, pv, sizeof pb);
    pa[field] = a;
    pb[field] = b;
    ws_wheelset p;
    ws_wheelset_load(&p, pa);
    linearised(model, &p);
    const int kc = hopf_unknowns(h->v, h->omega, h->q_re, h->q_im, X);
    if (kc < 0) return WS_EARG;
    hopf_system(&p, X, kc, G, M);
    /* dF/dpar = (dA/dpar Re q, dA/dpar Im q, 0, 0) */
    const double d = 1e-6 * (fabs(a) > 0.0 ? fabs(a) : 1.0);
    double Ap[16], Am[16];
    ws_wheelset pp = p, pm = p;
    double tmp[WS_NPHYS];
    memcpy(tmp, pa, sizeof tmp);
    tmp[field] = a + d;
    ws_wheelset_load(&pp, tmp);
    linearised(model, &pp);
    tmp[field] = a - d;
    ws_wheelset_load(&pm, tmp);
    linearised(model, &pm);
    jacobian_at(&pp, X[9], Ap);
    jacobian_at(&pm, X[9], Am);
    double r[HOPF_N] = {0.0};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            const double dA = (Ap[4 * i + j] - Am[4 * i + j]) / (2.0 * d);
            r[i] -= dA * X[j];
            r[4 + i] -= dA * X[4 + j];
        }
    if (ws__solve(HOPF_N, M, r) != WS_OK) return WS_EDOMAIN;
    double Y[HOPF_N];
    for (int i = 0; i < HOPF_N; i++) Y[i] = X[i] + (b - a) * r[i];
    ws_wheelset_load(&p, pb);
    if (!(Y[9] > 0.0) || !(Y[8] > 0.0)) return WS_EDOMAIN;
    const int st = ws_hopf_point(&p, model, Y[9], Y[8], Y, Y + 4, out);
    if (st != WS_OK) return st;
    if (!(fabs(out->v - Y[9]) <= 0.05 * Y[9] && fabs(out->omega - Y[8]) <= 0.05 * Y[8]))
        return WS_EDOMAIN;
    return WS_OK;
}

/* A march step (ws_cont_march) from the last Hopf point of the chain to the
 * parameter value x. */
typedef struct {
    const double *pv;
    ws_creep_model model;
    int field;
    ws_hopf *out;     /* ws_hopf_curve's: the points by their index */
    int *status;
} hopf_march;

static int hopf_march_step(void *ctx, int n_hist, const double *hx, const void *const *hist,
                           double x, void *out)
{
    const hopf_march *c = (const hopf_march *)ctx;
    (void)n_hist;
    return hopf_predict_correct(c->pv, c->model, c->field, hx[1], (const ws_hopf *)hist[1], x,
                                (ws_hopf *)out);
}

static void hopf_march_keep(void *ctx, size_t i, const void *state)
{
    hopf_march *c = (hopf_march *)ctx;
    c->out[i] = *(const ws_hopf *)state;
    c->status[i] = WS_OK;
}

/* The Hopf points of values[idx[0..m)] marched from (a, h), each step in 1,
 * 2, 4, ... 64 pieces until every piece's corrector converges; out and
 * status by index (the first value not reached gets its failure's status). */
static int hopf_march_run(const double pv[WS_NPHYS], ws_creep_model model, int field, double a,
                          const ws_hopf *h, const double *values, const size_t *idx, size_t m,
                          const ws_interrupt *intr, ws_hopf *out, int *status)
{
    hopf_march c = {pv, model, field, out, status};
    size_t got;
    int fail;
    const int st = ws_cont_march(values, idx, m, a, h, sizeof *h, 64, hopf_march_step,
                                 hopf_march_keep, &c, intr, &got, &fail);
    if (got < m) status[idx[got]] = fail;
    return st;
}

/* From (a, h) to target (hopf_march_run for one value). */
static int hopf_step(const double pv[WS_NPHYS], ws_creep_model model, int field, double a,
                     const ws_hopf *h, double target, ws_hopf *out)
{
    const size_t zero = 0;
    int status = WS_EDOMAIN;
    const int st = hopf_march_run(pv, model, field, a, h, &target, &zero, 1, NULL, out, &status);
    return st != WS_OK ? st : status;
}

static int hopf_field_ok(int field)
{
    return field >= 0 && field < WS_NPHYS && field != WS_P_V;
}

int ws_hopf_curve(const double p0[WS_NPHYS], ws_creep_model model, int field,
                  const double *values, size_t n, const ws_hopf *start,
                  const ws_interrupt *intr, ws_hopf *out, int *status)
{
    if (!hopf_field_ok(field) || model == WS_CREEP_COULOMB) return WS_EARG;
    for (size_t i = 0; i < n; i++) {
        memset(&out[i], 0, sizeof out[i]);
        out[i].v = out[i].omega = out[i].l1 = NAN;
        status[i] = WS_EDOMAIN;
    }
    /* through the values in their order, up to the first that is not finite */
    size_t m = 0;
    while (m < n && isfinite(values[m])) m++;
    if (m < n) status[m] = WS_EARG;
    size_t *idx = malloc((m + 1) * sizeof *idx);
    if (idx == NULL) return WS_ENOMEM;
    for (size_t i = 0; i < m; i++) idx[i] = i;
    const int st = hopf_march_run(p0, model, field, p0[field], start, values, idx, m, intr, out,
                                  status);
    free(idx);
    return st;
}

int ws_hopf_bautin(const double p0[WS_NPHYS], ws_creep_model model, int field, double a,
                   double b, const ws_hopf *ha, const ws_hopf *hb, double *par, ws_hopf *out)
{
    *par = NAN;
    memset(out, 0, sizeof *out);
    out->v = out->omega = out->l1 = NAN;
    if (!hopf_field_ok(field) || model == WS_CREEP_COULOMB || !isfinite(a) || !isfinite(b))
        return WS_EARG;
    double fa = ha->l1, fb = hb->l1;
    if (!(fa * fb <= 0.0)) return WS_EARG;
    ws_hopf ea = *ha, eb = *hb;
    for (int it = 0; it < 200; it++) {
        if (fa == 0.0 || fb == 0.0 || fabs(b - a) <= 4.0 * DBL_EPSILON * fmax(fabs(a), fabs(b)))
            break;
        double c = (a * fb - b * fa) / (fb - fa);
        if (!(c > fmin(a, b) && c < fmax(a, b))) c = 0.5 * (a + b);
        ws_hopf hc;
        /* predict from the nearer end */
        const int near_a = fabs(c - a) <= fabs(c - b);
        const int st = hopf_step(p0, model, field, near_a ? a : b, near_a ? &ea : &eb, c, &hc);
        if (st != WS_OK) return st;
        const double fc = hc.l1;
        if (fc * fb < 0.0) {   /* the root lies between b and c: a takes b's place */
            a = b;
            fa = fb;
            ea = eb;
        } else {
            fa *= 0.5;   /* Illinois: the end kept has its value halved */
        }
        b = c;
        fb = fc;
        eb = hc;
    }
    const int pick_b = fabs(fb) <= fabs(fa);
    *par = pick_b ? b : a;
    *out = pick_b ? eb : ea;
    return WS_OK;
}
