/*
 * directions.c -- invariant (limit) directions on the rolling set Sigma.
 *
 * With P = -(alpha_x^2 - omega^2) x, Q = -(alpha_y^2 - omega^2) y,
 * a = kappa eta and b = kappa, a direction f = (cos phi, sin phi) is
 * invariant when (P, Q) = (mu I + diag(a, b)) f, where mu = udot*(phi)
 * (MODEL.md section 4).  So the invariant directions are the real roots of
 * the secular equation
 *
 *     F(mu) = P^2/(mu + a)^2 + Q^2/(mu + b)^2 = 1,
 *
 * with f = (P/(mu + a), Q/(mu + b)).  F is convex on each interval between
 * its poles -a and -b: it falls from +inf to 0 on the right interval and
 * rises from 0 to +inf on the left one (one root each), and on the middle
 * interval it has the minimum ((|P|^(2/3) + |Q|^(2/3)) / |a - b|^(2/3))^3,
 * so two more roots exist exactly inside the astroid
 * |P|^(2/3) + |Q|^(2/3) < |a - b|^(2/3).
 *
 * Each root is found in the offset s > 0 from its nearest pole, so that the
 * direction P/(mu + a), Q/(mu + b) keeps full relative accuracy even when
 * the root sits next to a pole (P or Q tiny); P = 0, Q = 0 and a = b are
 * solved in closed form.  The angle is then polished by a Newton step on
 * eq (10) itself.
 */
#include <float.h>
#include <math.h>

#include "wheelset.h"

#define WS_PI 3.14159265358979323846
#define WS_TWO_PI 6.28318530717958647692

typedef struct {
    double P, Q;   /* (P, Q) of MODEL.md section 4 */
    double k;      /* a - b = kappa (eta - 1), the coefficient in eq (10) */
} sigma_point;

static sigma_point make_point(const ws_normalized *q, double x, double y)
{
    const double w2 = q->omega * q->omega;
    sigma_point pt;
    pt.P = -(q->alpha_x * q->alpha_x - w2) * x;
    pt.Q = -(q->alpha_y * q->alpha_y - w2) * y;
    pt.k = q->kappa * (q->eta - 1.0);
    return pt;
}

/* uphidot*, eq (10), and its derivative in phi, from (P, Q, k). */
static double h_of(const sigma_point *pt, double phi)
{
    const double c = cos(phi), s = sin(phi);
    return pt->Q * c - pt->P * s + pt->k * s * c;
}

static double dh_of(const sigma_point *pt, double phi)
{
    const double c = cos(phi), s = sin(phi);
    return -pt->Q * s - pt->P * c + pt->k * (c * c - s * s);
}

static double wrap_angle(double phi)
{
    double w = fmod(phi, WS_TWO_PI);
    if (w < 0.0) w += WS_TWO_PI;
    if (w >= WS_TWO_PI) w = 0.0;
    return w;
}

/* One Newton step on eq (10), kept only if it makes the residual smaller. */
static double polish(const sigma_point *pt, double phi)
{
    for (int it = 0; it < 2; it++) {
        const double h = h_of(pt, phi);
        const double dh = dh_of(pt, phi);
        if (h == 0.0 || dh == 0.0 || !isfinite(dh)) break;
        const double cand = phi - h / dh;
        if (!(fabs(h_of(pt, cand)) < fabs(h))) break;
        phi = cand;
    }
    return phi;
}

/*
 * Solve (A/s)^2 + (B/t(s))^2 = 1 for s in [lo, hi], where t = s + K on an
 * outer interval (middle == 0) and t = K - s on the middle one.  The left
 * side falls with s on [lo, hi]; it is >= 1 at lo and <= 1 at hi.  Newton on
 * G^(-1/2) - 1 (nearly linear in s near a pole), safeguarded by bisection
 * (geometric while lo > 0, so tiny roots keep their relative accuracy).
 */
static double branch_root(double A, double B, double K, int middle,
                          double lo, double hi)
{
    if (!(hi > lo)) return lo;
    /* sqrt(lo) sqrt(hi): lo * hi may underflow */
    double s = (lo > 0.0) ? sqrt(lo) * sqrt(hi) : 0.5 * (lo + hi);
    for (int it = 0; it < 200; it++) {
        const double t = middle ? K - s : s + K;
        const double ra = A / s, rb = B / t;
        const double G = ra * ra + rb * rb;
        const double dG = -2.0 * ra * ra / s + (middle ? 2.0 : -2.0) * rb * rb / t;
        const double ph = 1.0 / sqrt(G) - 1.0;
        if (ph < 0.0) lo = s;
        else if (ph > 0.0) hi = s;
        else return s;
        /* Newton on ph = G^(-1/2) - 1: ph/ph' = -2 G (1 - G^(1/2)) / G',
         * written without G^(3/2), which underflows for tiny G. */
        double sn = (dG != 0.0) ? s + 2.0 * G * (1.0 - sqrt(G)) / dG : lo;
        if (!(sn > lo && sn < hi)) sn = (lo > 0.0) ? sqrt(lo) * sqrt(hi) : 0.5 * (lo + hi);
        if (fabs(sn - s) <= 2.0 * DBL_EPSILON * s || hi - lo <= 4.0 * DBL_EPSILON * hi)
            return sn;
        s = sn;
    }
    return s;
}

/* Add a root to the list (keeping at most 4). */
static void push(double *phis, int *n, double phi)
{
    if (*n < 4) phis[(*n)++] = wrap_angle(phi);
}

/* The directions when P == 0 or Q == 0: eq (10) factorises. */
static int special_roots(const sigma_point *pt, double *phis)
{
    int n = 0;
    if (pt->P == 0.0) {
        /* h = cos(phi) (Q + k sin(phi)) */
        push(phis, &n, 0.5 * WS_PI);
        push(phis, &n, 1.5 * WS_PI);
        if (pt->k != 0.0 && fabs(pt->Q) < fabs(pt->k)) {
            const double a = asin(-pt->Q / pt->k);
            push(phis, &n, a);
            push(phis, &n, WS_PI - a);
        }
    } else {
        /* Q == 0: h = sin(phi) (k cos(phi) - P) */
        push(phis, &n, 0.0);
        push(phis, &n, WS_PI);
        if (pt->k != 0.0 && fabs(pt->P) < fabs(pt->k)) {
            const double a = acos(pt->P / pt->k);
            push(phis, &n, a);
            push(phis, &n, -a);
        }
    }
    return n;
}

/*
 * The root of one branch as an angle.  near_is_a: the pole nearest the root
 * is -a (P's) rather than -b (Q's).  sA, sB: signs with which
 * f_near = sA A / s and f_far = sB B / t.
 */
static double branch_angle(const sigma_point *pt, int near_is_a, int middle,
                           double sA, double sB, double K, double lo, double hi)
{
    const double A = near_is_a ? pt->P : pt->Q;
    const double B = near_is_a ? pt->Q : pt->P;
    const double s = branch_root(A, B, K, middle, lo, hi);
    const double t = middle ? K - s : s + K;
    const double fA = sA * A / s, fB = sB * B / t;
    const double fx = near_is_a ? fA : fB, fy = near_is_a ? fB : fA;
    return polish(pt, atan2(fy, fx));
}

/* Bracket of the outer root nearest pole with component A: see file top. */
static void outer_bracket(double A, double B, double K, double *lo, double *hi)
{
    const double r = hypot(A, B);
    *lo = fmax(fabs(A), r - K);
    *hi = r;
}

/* The root of the right interval, mu > -min(a, b): the repelling one when
 * mu > 0.  Requires P != 0, Q != 0. */
static double right_root(const sigma_point *pt)
{
    const double K = fabs(pt->k);
    const int near_is_a = pt->k < 0.0;   /* a < b: the right pole is -a */
    double lo, hi;
    outer_bracket(near_is_a ? pt->P : pt->Q, near_is_a ? pt->Q : pt->P, K, &lo, &hi);
    return branch_angle(pt, near_is_a, 0, 1.0, 1.0, K, lo, hi);
}

static int generic_roots(const sigma_point *pt, double *phis)
{
    int n = 0;
    const double K = fabs(pt->k);
    if (K == 0.0) {
        /* eta = 1: f = +-(P, Q)/|(P, Q)| */
        const double phi = atan2(pt->Q, pt->P);
        push(phis, &n, phi);
        push(phis, &n, phi + WS_PI);
        return n;
    }
    const int min_is_a = pt->k < 0.0;
    double lo, hi;
    /* right interval: nearest pole is the larger one, -min(a, b) */
    push(phis, &n, right_root(pt));
    /* left interval: nearest pole is -max(a, b) */
    {
        const double A = min_is_a ? pt->Q : pt->P, B = min_is_a ? pt->P : pt->Q;
        outer_bracket(A, B, K, &lo, &hi);
        push(phis, &n, branch_angle(pt, !min_is_a, 0, -1.0, -1.0, K, lo, hi));
    }
    /* middle interval: two roots inside the astroid */
    /* (|P|/K)^(2/3) as a square of a cube root: P^2 would underflow */
    const double rp = cbrt(fabs(pt->P) / K), rq = cbrt(fabs(pt->Q) / K);
    const double cp = rp * rp, cq = rq * rq;
    const double S = cp + cq;
    if (S < 1.0) {
        /* minimum of F at offset s* = K c_near / S from each pole */
        const double Amin = min_is_a ? pt->P : pt->Q;
        const double cmin = min_is_a ? cp : cq, cmax = min_is_a ? cq : cp;
        const double smin = K * cmin / S, smax = K * cmax / S;
        const double Amax = min_is_a ? pt->Q : pt->P;
        push(phis, &n, branch_angle(pt, min_is_a, 1, -1.0, 1.0, K, fabs(Amin), smin));
        push(phis, &n, branch_angle(pt, !min_is_a, 1, 1.0, -1.0, K, fabs(Amax), smax));
    }
    return n;
}

static void sort4(double *v, int n)
{
    for (int i = 1; i < n; i++) {
        const double key = v[i];
        int j = i - 1;
        while (j >= 0 && v[j] > key) {
            v[j + 1] = v[j];
            j--;
        }
        v[j + 1] = key;
    }
}

int ws_limit_directions(const ws_normalized *q, double x, double y,
                        ws_directions *out)
{
    const sigma_point pt = make_point(q, x, y);
    double phis[4];
    int n = 0;
    for (int i = 0; i < 4; i++) {
        out->phi[i] = NAN;
        out->udot[i] = NAN;
        out->dphi[i] = NAN;
    }
    out->count = 0;
    if (!(isfinite(pt.P) && isfinite(pt.Q) && isfinite(pt.k))) return WS_EARG;
    if (pt.P == 0.0 && pt.Q == 0.0 && pt.k == 0.0) return WS_OK; /* all invariant */
    if (pt.P == 0.0 || pt.Q == 0.0) n = special_roots(&pt, phis);
    else n = generic_roots(&pt, phis);
    sort4(phis, n);
    for (int i = 0; i < n; i++) {
        out->phi[i] = phis[i];
        out->udot[i] = ws_udot_limit(q, phis[i], x, y);
        out->dphi[i] = dh_of(&pt, phis[i]);
    }
    out->count = n;
    return WS_OK;
}

double ws_repelling_direction(const ws_normalized *q, double x, double y)
{
    const sigma_point pt = make_point(q, x, y);
    if (!(isfinite(pt.P) && isfinite(pt.Q))) return NAN;
    if (!(ws_slip_function(q, x, y) >= 0.0)) return NAN;  /* inside (12) */
    if (pt.P == 0.0 || pt.Q == 0.0) {
        /* the root with the largest udot*: the right interval's */
        double phis[4];
        const int n = special_roots(&pt, phis);
        double best = NAN, best_mu = -INFINITY;
        for (int i = 0; i < n; i++) {
            const double mu = ws_udot_limit(q, phis[i], x, y);
            if (mu > best_mu) {
                best_mu = mu;
                best = phis[i];
            }
        }
        return best;
    }
    if (pt.k == 0.0) return wrap_angle(atan2(pt.Q, pt.P));
    return wrap_angle(right_root(&pt));
}
