/* closed_form.c -- the poster's closed-form results, eqs (7)-(14). */
#include <float.h>
#include <math.h>

#include "wheelset.h"
#include "ws_internal.h"

#define WS_PI 3.14159265358979323846

double ws_slip_function(const ws_normalized *q, double x, double y)
{
    const double ax = q->alpha_x * q->alpha_x - q->omega * q->omega;
    const double ay = q->alpha_y * q->alpha_y - q->omega * q->omega;
    const double ke = q->kappa * q->eta;
    if (fabs(y) > q->delta) {   /* with the flange's Q (section 9) */
        double P, Q;
        ws__pq(q, x, y, &P, &Q);
        const double eq = q->eta * Q;
        return P * P + eq * eq - ke * ke;
    }
    const double ey = q->eta * ay * y;
    const double ex = ax * x;
    return ex * ex + ey * ey - ke * ke;
}

/* c / |d|, with +inf (no FP exception raised) for d == 0. */
static double ratio_abs(double c, double d)
{
    const double ad = fabs(d);
    return ad == 0.0 ? (double)INFINITY : c / ad;
}

/* ---- the flange along a rolling orbit (docs/model.md section 9) ---------------
 * On the rolling orbit of level A (X = lam x = A cos th, y = A sin th) the
 * slip function (12) with the flange's Q is a function of y alone,
 *     S = p (A^2 - y^2) + eta^2 Qm(y)^2 - K^2,
 *     Qm(y) = (alpha_y^2 - omega^2) y + alpha_f^2 g(y) = -Q,
 * with p = (alpha_x^2 - omega^2)^2 / lam^2, K = kappa eta: a quadratic in y
 * on each of |y| <= delta and y > delta (and y < -delta, by symmetry). */
typedef struct {
    double p, e2, ay, af2, delta, K2;
} flange_orbit;

static flange_orbit make_flange_orbit(const ws_normalized *q, double omega)
{
    const double w2 = omega * omega;
    const double ax = q->alpha_x * q->alpha_x - w2;
    const flange_orbit o = {ax * ax / (q->lam * q->lam), q->eta * q->eta,
                            q->alpha_y * q->alpha_y - w2, q->alpha_f * q->alpha_f, q->delta,
                            q->kappa * q->eta * q->kappa * q->eta};
    return o;
}

/* eta^2 Qm(y)^2 - p y^2 for y >= 0 */
static double flange_h(const flange_orbit *o, double y)
{
    const double qm = o->ay * y + o->af2 * fmax(y - o->delta, 0.0);
    return o->e2 * qm * qm - o->p * y * y;
}

/* The largest S on the orbit of level A: p A^2 - K^2 plus the largest
 * flange_h on [0, A], which lies at 0, min(A, delta), A or the vertex of the
 * quadratic on [delta, A].  Non-decreasing in A. */
static double flange_orbit_max(const flange_orbit *o, double A)
{
    double m = fmax(0.0, flange_h(o, fmin(A, o->delta)));
    if (A > o->delta) {
        m = fmax(m, flange_h(o, A));
        const double b = o->ay + o->af2, c = o->af2 * o->delta;
        const double a2 = o->e2 * b * b - o->p;
        if (a2 < 0.0) {
            const double ys = o->e2 * b * c / a2;
            if (ys > o->delta && ys < A) m = fmax(m, flange_h(o, ys));
        }
    }
    return o->p * A * A + m - o->K2;
}

/* A_max with the flange, given the poster's A_max (eq 13) above delta and
 * A_1: the smallest level whose orbit reaches S = 0, by bisection to
 * adjacent doubles (flange_orbit_max is monotone); +inf if no orbit reaches
 * it.  At most A_1 (the orbit's point on y = 0 is the flange's too). */
static double flange_amplitude(const flange_orbit *o, double a_poster, double a_1)
{
    double lo = o->delta, hi;
    if (o->p > 0.0) {
        hi = sqrt(o->K2 / o->p);   /* A_1: S >= 0 at x = A_1 / lam, y = 0 */
    } else {
        hi = fmax(2.0 * o->delta, a_poster);
        while (isfinite(hi) && flange_orbit_max(o, hi) < 0.0) hi *= 2.0;
        if (!isfinite(hi)) return a_1;   /* no orbit reaches S = 0: A_1 (+inf here) */
    }
    for (int it = 0; it < 2200; it++) {
        const double mid = lo + 0.5 * (hi - lo);
        if (!(mid > lo && mid < hi)) break;
        if (flange_orbit_max(o, mid) >= 0.0) hi = mid; else lo = mid;
    }
    return fmin(hi, a_1);   /* hi's rounding against eq (13)'s */
}

void ws_amplitude_limits(const ws_normalized *q, double omega,
                         double *A_1, double *A_2, double *A_max)
{
    const double w2 = omega * omega;
    const double a1 = ratio_abs(q->kappa * q->eta * q->lam,
                                q->alpha_x * q->alpha_x - w2);
    const double a2 = ratio_abs(q->kappa, q->alpha_y * q->alpha_y - w2);
    *A_1 = a1;
    *A_2 = a2;
    /* fmin would hide a NaN in one of them; keep NaN visible. */
    *A_max = (isnan(a1) || isnan(a2)) ? (double)NAN : (a1 < a2 ? a1 : a2);
    /* with the flange: the largest orbit (8) inside the new rolling region,
     * the poster's while that lies within the clearance */
    if (*A_max > q->delta && q->alpha_f > 0.0 && isfinite(omega)) {
        const flange_orbit o = make_flange_orbit(q, omega);
        const double b = o.ay + o.af2;
        /* (where the orbit's slip function over- or underflows a double, the poster's) */
        const double top = isfinite(a1) ? a1 : q->delta;
        if (isfinite(o.p) && isfinite(o.K2) && o.K2 > 0.0 && isfinite(o.e2 * b * b * top * top)) {
            /* the root lies above delta; rounding at the edge of the range may not agree */
            const double a = flange_amplitude(&o, *A_max, a1);
            if (a > q->delta) *A_max = a;
        }
    }
}

static double sqrt_positive(double num, double den)
{
    if (den == 0.0) return NAN;
    const double r = num / den;
    return (isfinite(r) && r > 0.0) ? sqrt(r) : (double)NAN;
}

void ws_crossover_frequencies(const ws_normalized *q,
                              double *omega_I, double *omega_II)
{
    const double el = q->eta * q->lam;
    const double ax2 = q->alpha_x * q->alpha_x;
    const double ay2 = q->alpha_y * q->alpha_y;
    *omega_I = sqrt_positive(el * ay2 + ax2, el + 1.0);
    *omega_II = sqrt_positive(el * ay2 - ax2, el - 1.0);
}

int ws_regime(const ws_normalized *q)
{
    const double ax2 = q->alpha_x * q->alpha_x;
    const double ay2 = q->alpha_y * q->alpha_y;
    if (ax2 > q->eta * q->lam * ay2) return 1;
    if (ax2 > ay2) return 2;
    return 3;
}

double ws_udot_limit(const ws_normalized *q, double phi, double x, double y)
{
    double P, Q;
    ws__pq(q, x, y, &P, &Q);
    return ws__udot_cs(q, P, Q, cos(phi), sin(phi));
}

double ws_uphidot_limit(const ws_normalized *q, double phi, double x, double y)
{
    double P, Q;
    ws__pq(q, x, y, &P, &Q);
    return ws__uphidot_cs(P, Q, q->kappa * (q->eta - 1.0), cos(phi), sin(phi));
}

void ws_rolling_advance(const ws_normalized *q, double t, double *x, double *y)
{
    const double c = cos(q->omega * t), s = sin(q->omega * t);
    const double x0 = *x, y0 = *y;
    *x = x0 * c - (y0 / q->lam) * s;
    *y = y0 * c + q->lam * x0 * s;
}

void ws_rolling_matrix(const ws_normalized *q, double t, double m[4])
{
    const double c = cos(q->omega * t), s = sin(q->omega * t);
    m[0] = c;
    m[1] = -s / q->lam;
    m[2] = q->lam * s;
    m[3] = c;
}

double ws_rolling_level(const ws_normalized *q, double x, double y)
{
    return ws__norm2(q->lam * x, y);
}

void ws_slip_gradient(const ws_normalized *q, double x, double y, double *gx, double *gy)
{
    const double w2 = q->omega * q->omega;
    const double ax = q->alpha_x * q->alpha_x - w2;
    const double ay = q->alpha_y * q->alpha_y - w2;
    *gx = 2.0 * (ax * ax) * x;
    *gy = 2.0 * (q->eta * q->eta) * (ay * ay) * y;
    if (fabs(y) > q->delta) {   /* d(eta^2 Q^2)/dy with Q of section 9 (one-sided) */
        const double af2 = q->alpha_f * q->alpha_f;
        const double Qm = ay * y + af2 * ws__dead_band(y, q->delta);   /* -Q */
        *gy = 2.0 * (q->eta * q->eta) * Qm * (ay + af2);
    }
}

double ws_layer_width(const ws_normalized *q, double t_end, double rel)
{
    const double floor_rate = (t_end > 0.0) ? 1.0 / t_end : 1.0;
    const double rate = fmax(fmax(q->omega, q->alpha_x), fmax(q->alpha_y, floor_rate));
    return rel * q->kappa / rate;
}

/* ds/dy of the orbit's slip function s(y) of flange_orbit (odd in y); at
 * |y| = delta, where the slope jumps, the one of the side the orbit enters
 * (outward: |y| grows). */
static double flange_ds(const flange_orbit *o, double y, int outward)
{
    const double a = fabs(y);
    const double qm = o->ay * a + o->af2 * fmax(a - o->delta, 0.0);
    const int in_contact = a > o->delta || (a == o->delta && outward);
    const double dqm = o->ay + (in_contact ? o->af2 : 0.0);
    const double ds = 2.0 * (o->e2 * qm * dqm - o->p * a);   /* ds/d|y|, either sign */
    return y < 0.0 ? -ds : ds;   /* (not copysign: that would drop ds's own sign) */
}

/* The roots y >= 0 of the orbit's s(y) at level A (at most 3), from the
 * quadratic of each piece; returns how many. */
static int flange_roots(const flange_orbit *o, double A, double roots[3])
{
    int n = 0;
    const double r = o->e2 * o->ay * o->ay;
    const double top = fmin(A, o->delta);
    if (r != o->p) {   /* |y| <= delta: (r - p) y^2 = K^2 - p A^2 */
        const double y2 = (o->K2 - o->p * A * A) / (r - o->p);
        if (y2 >= 0.0 && sqrt(y2) <= top) roots[n++] = sqrt(y2);
    }
    if (A > o->delta) {   /* y > delta: a2 y^2 + a1 y + a0 = 0 */
        const double b = o->ay + o->af2, c = o->af2 * o->delta;
        const double a2 = o->e2 * b * b - o->p, a1 = -2.0 * o->e2 * b * c;
        const double a0 = o->e2 * c * c + o->p * A * A - o->K2;
        double cand[2];
        int nc = 0;
        if (a2 == 0.0) {
            if (a1 != 0.0) cand[nc++] = -a0 / a1;
        } else {
            const double disc = a1 * a1 - 4.0 * a2 * a0;
            if (disc >= 0.0) {
                const double qq = -0.5 * (a1 + copysign(sqrt(disc), a1));
                if (qq != 0.0) {
                    cand[nc++] = qq / a2;
                    cand[nc++] = a0 / qq;
                } else {
                    cand[nc++] = 0.0;
                }
            }
        }
        for (int i = 0; i < nc; i++)
            if (cand[i] >= o->delta && cand[i] <= A) roots[n++] = cand[i];
    }
    return n;
}

/* ws_rolling_exit on an orbit that reaches the flange (level A > delta):
 * the first upward crossing of S = 0 after th0, over the roots of s(y). */
static void flange_rolling_exit(const ws_normalized *q, double x0, double y0, double A,
                                double *t_exit, double *x_exit, double *y_exit)
{
    const flange_orbit o = make_flange_orbit(q, q->omega);
    const double X0 = q->lam * x0;
    const double S0 = ws_slip_function(q, x0, y0);
    /* dS/dth = s'(y) A cos th = s'(y) X */
    /* (|y| grows along the orbit where y dy/dth = y X > 0) */
    const double dS0 = flange_ds(&o, y0, y0 * X0 > 0.0) * X0 * q->omega;
    if (S0 > 0.0 || (S0 == 0.0 && dS0 > 0.0)) {
        *t_exit = 0.0;
        *x_exit = x0;
        *y_exit = y0;
        return;
    }
    if (flange_orbit_max(&o, A) <= 8.0 * DBL_EPSILON * o.K2 || q->omega == 0.0) return;
    double roots[3];
    const int n = flange_roots(&o, A, roots);
    const double th0 = atan2(y0, X0);
    double best = INFINITY;
    for (int i = 0; i < n; i++)
        for (int sg = -1; sg <= 1; sg += 2) {
            const double yr = sg * roots[i];
            const double th1 = asin(fmax(-1.0, fmin(1.0, yr / A)));
            const double ths[2] = {th1, WS_PI - th1};
            for (int k = 0; k < 2; k++) {
                const double ck = cos(ths[k]);
                if (!(flange_ds(&o, yr, yr * ck > 0.0) * ck > 0.0)) continue;   /* upward only */
                double d = fmod(ths[k] - th0, 2.0 * WS_PI);
                if (d < 0.0) d += 2.0 * WS_PI;
                if (d > 0.0 && d < best) best = d;
            }
        }
    if (!isfinite(best)) return;
    const double th = th0 + best;
    *t_exit = best / q->omega;
    *x_exit = A * cos(th) / q->lam;
    *y_exit = A * sin(th);
}

/*
 * In X = lam x the rolling flow (7) is a rotation of (X, y) at rate omega,
 * so with X = A cos th, y = A sin th the slip function (12) along the orbit is
 *   S(th) = A^2 (p cos^2 th + r sin^2 th) - K^2,
 *   p = (alpha_x^2 - omega^2)^2 / lam^2,  r = eta^2 (alpha_y^2 - omega^2)^2,
 *   K = kappa eta,
 * and its upward crossings solve cos 2th = c in closed form.
 */
void ws_rolling_exit(const ws_normalized *q, double x0, double y0,
                     double *t_exit, double *x_exit, double *y_exit)
{
    const double w2 = q->omega * q->omega;
    const double ax = q->alpha_x * q->alpha_x - w2;
    const double ay = q->alpha_y * q->alpha_y - w2;
    const double p = ax * ax / (q->lam * q->lam);
    const double r = q->eta * q->eta * ay * ay;
    const double K2 = q->kappa * q->eta * q->kappa * q->eta;
    const double X0 = q->lam * x0;
    const double A2 = X0 * X0 + y0 * y0;
    const double S0 = ws_slip_function(q, x0, y0);

    *t_exit = INFINITY;
    *x_exit = NAN;
    *y_exit = NAN;
    if (!(isfinite(x0) && isfinite(y0)) || ws_normalized_check(q, NULL) != WS_OK) {
        *t_exit = NAN;
        return;
    }
    if (A2 > q->delta * q->delta && q->alpha_f > 0.0) {   /* the orbit reaches the flange */
        flange_rolling_exit(q, x0, y0, sqrt(A2), t_exit, x_exit, y_exit);
        return;
    }
    /* Already outside, or on the ellipse and moving outwards. */
    const double dS0 = (r - p) * 2.0 * X0 * y0 * q->omega;
    if (S0 > 0.0 || (S0 == 0.0 && dS0 > 0.0)) {
        *t_exit = 0.0;
        *x_exit = x0;
        *y_exit = y0;
        return;
    }
    /* Never leaves: the whole orbit lies inside or on (12), or no motion.
     * A few ulps of slack so that A = A_max, itself rounded, counts as
     * touching (12) rather than crossing it. */
    if (A2 * (p > r ? p : r) <= K2 * (1.0 + 8.0 * DBL_EPSILON) || q->omega == 0.0)
        return;

    double c = (2.0 * K2 / A2 - (p + r)) / (p - r);
    if (c > 1.0) c = 1.0;
    if (c < -1.0) c = -1.0;
    const double beta = acos(c);
    /* Upward crossing: (r - p) sin 2th > 0. */
    const double th_e = 0.5 * ((r > p) ? beta : 2.0 * WS_PI - beta);
    const double th0 = atan2(y0, X0);
    double d = fmod(th_e - th0, WS_PI);
    if (d < 0.0) d += WS_PI;
    const double A = sqrt(A2);
    const double th = th0 + d;
    *t_exit = d / q->omega;
    *x_exit = A * cos(th) / q->lam;
    *y_exit = A * sin(th);
}
