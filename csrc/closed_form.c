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
