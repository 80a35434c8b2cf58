/*
 * directions.c -- invariant (limit) directions on the rolling set Sigma.
 *
 * With P = -(alpha_x^2 - omega^2) x, Q = -(alpha_y^2 - omega^2) y,
 * a = kappa eta and b = kappa, a direction f = (cos phi, sin phi) is
 * invariant when (P, Q) = (mu I + diag(a, b)) f, where mu = udot*(phi)
 * (docs/model.md section 4).  So the invariant directions are the real roots of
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
 *
 * directions_simd.c solves the generic points of many at a time in SIMD
 * vectors with the same operations; directions.h holds what both share.
 */
#include <float.h>
#include <math.h>

#include "directions.h"

typedef ws__sigma_point sigma_point;
typedef ws__unit_dir unit_dir;

static double h_of(const sigma_point *pt, unit_dir f)
{
    return WS_UPHIDOT(pt->P, pt->Q, pt->k, f.c, f.s);
}


/* The angle of the unit vector (c, s) in [0, 2 pi), to about an ulp: the
 * octant by comparisons, then atan(z), z = min/max in [0, 1], as
 * atan(i/8) + atan(w) with w = (z - i/8) / (1 + z i/8), |w| <= 1/16.
 * (directions_simd.c does the same operations on vectors.) */
static inline double angle_of(double c, double s)
{
    const double ax = fabs(c), ay = fabs(s);
    const int swap = ay > ax;
    const double num = swap ? ax : ay, den = swap ? ay : ax;
    const double z = num / den;
    if (!(z <= 1.0)) return NAN;   /* not a direction: NaN or zero components */
    const int i = (int)(z * 8.0 + 0.5);
    const double ci = 0.125 * i;
    const double w = (num - ci * den) / (den + ci * num), w2 = w * w;
    double th = ws__atan_eighths[i] + WS_ATAN_SERIES(w, w2);
    th = swap ? WS_HALF_PI - th : th;
    th = (c < 0.0) ? WS_PI - th : th;
    th = (s < 0.0) ? WS_TWO_PI - th : th;
    return (th >= WS_TWO_PI) ? 0.0 : th + 0.0;   /* + 0.0: no -0 */
}


/* Newton steps on eq (10) in the angle, applied as rotations of (c, s);
 * each is kept only if it makes the residual smaller. */
static unit_dir polish(const sigma_point *pt, unit_dir f)
{
    double h = h_of(pt, f);
    for (int it = 0; it < 3 && h != 0.0; it++) {
        const double dh = WS_DUPHIDOT(pt->P, pt->Q, pt->k, f.c, f.s);
        const double d = -h / dh;
        if (!(fabs(d) < 0.5)) break;
        /* cos d, sin d; the series is exact in double below 1e-4 */
        const double cd = fabs(d) < 1e-4 ? 1.0 - 0.5 * d * d : cos(d);
        const double sd = fabs(d) < 1e-4 ? d - d * d * d / 6.0 : sin(d);
        const unit_dir g = {f.c * cd - f.s * sd, f.s * cd + f.c * sd};
        const double hg = h_of(pt, g);
        if (!(fabs(hg) < fabs(h))) break;
        f = g;
        h = hg;
    }
    return f;
}

/* The unit vector along (fx, fy), which is a unit vector up to rounding
 * at a converged root: one Newton step for 1/sqrt then suffices. */
static unit_dir unit(double fx, double fy)
{
    double n2 = fx * fx + fy * fy;
    if (!(n2 > 1e-300 && n2 < 1e300)) {
        /* tiny or huge components: rescale first, or the squares under- or
         * overflow (found by fuzzing) */
        const double m = WS_MAX(fabs(fx), fabs(fy));
        fx /= m;
        fy /= m;
        n2 = fx * fx + fy * fy;
    }
    const double inv = fabs(n2 - 1.0) < WS_NEAR1 ? WS_INV_NEAR1(n2) : 1.0 / sqrt(n2);
    const unit_dir f = {fx * inv, fy * inv};
    return f;
}

/*
 * Solve (A/s)^2 + (B/t)^2 = 1, i.e. the quartic g(s) = (s^2 - A^2) t^2 - B^2 s^2 = 0,
 * for s in [lo, hi], with t = s + K on an outer interval (middle == 0) and
 * t = K - s on the middle one.  On [lo, hi] the left side falls with s, so
 * g < 0 below the root and g > 0 above it.  Halley's method on g (one
 * division a step; s^2 - A^2 is formed as (s - A)(s + A) to keep its
 * relative accuracy next to the pole), from a first guess s, safeguarded by
 * bisection (geometric while lo > 0, so tiny roots keep their relative
 * accuracy).  The arguments are scaled to at most 1 by the caller.
 *
 * The roots come in pairs (the two outer ones, the two middle ones), which
 * are iterated side by side: two independent chains of dependent divisions
 * keep the CPU busy where one would leave it waiting.
 */
typedef struct {
    double a, b2, K, dt, lo, hi, s;
    int middle, done;
} root_lane;

static void lane_init(root_lane *L, double A, double B, double K, int middle, double lo,
                      double hi, double s)
{
    L->a = fabs(A);
    L->b2 = B * B;
    L->K = K;
    L->middle = middle;
    L->dt = middle ? -1.0 : 1.0;
    L->lo = lo;
    L->hi = hi;
    L->done = !(hi > lo);
    if (L->done) {
        L->s = lo;
        return;
    }
    /* the guess may sit on the bracket's end: next to a pole it is exact */
    if (!(s >= lo && s <= hi)) s = (lo > 0.0) ? sqrt(lo) * sqrt(hi) : 0.5 * (lo + hi);
    L->s = s;
}

/* One safeguarded Halley step; sets L->done when L->s is the root. */
static void lane_step(root_lane *L)
{
    const double s = L->s, a = L->a, b2 = L->b2, dt = L->dt;
    const double t = L->middle ? L->K - s : s + L->K;
    const double e = (s - a) * (s + a);
    const double et2 = e * t * t, bs2 = b2 * s * s;
    const double g = et2 - bs2;
    const double g1 = 2.0 * (s * t * t + dt * e * t - b2 * s);
    /* converged: g is at the level of its own rounding and that of s */
    if (fabs(g) <= 4.0 * DBL_EPSILON * (fabs(et2) + bs2 + fabs(g1) * s)) {
        L->done = 1;
        return;
    }
    if (g > 0.0) L->hi = s;
    else L->lo = s;
    const double g2 = 2.0 * (t * t + 4.0 * dt * s * t + e - b2);
    double sn = s - 2.0 * g * g1 / (2.0 * g1 * g1 - g * g2);
    const double lo = L->lo, hi = L->hi;
    L->done = fabs(sn - s) <= 4.0 * DBL_EPSILON * s ||
              /* a small step at a simple root (|g g2| << g1^2, far from the
               * double roots on the astroid): Halley's cubic convergence
               * leaves an error of the order of the step cubed, far below
               * rounding, so the check of g at sn is skipped */
              (fabs(sn - s) <= 1e-7 * s && fabs(g * g2) <= 1e-3 * g1 * g1 && sn > lo &&
               sn < hi);
    if (!L->done) {
        if (!(sn > lo && sn < hi)) sn = (lo > 0.0) ? sqrt(lo) * sqrt(hi) : 0.5 * (lo + hi);
        L->done = hi - lo <= 4.0 * DBL_EPSILON * hi;
    }
    L->s = sn;
}

static void solve_pair(root_lane *L0, root_lane *L1)
{
    for (int it = 0; it < 100 && !(L0->done && L1->done); it++) {
        if (!L0->done) lane_step(L0);
        if (!L1->done) lane_step(L1);
    }
}

/* Add a root to the list (keeping at most 4). */
static void push(unit_dir *dirs, int *n, unit_dir f)
{
    if (*n < 4) dirs[(*n)++] = f;
}

static void push_cs(unit_dir *dirs, int *n, double c, double s)
{
    const unit_dir f = {c, s};
    push(dirs, n, f);
}

/* The directions when P == 0 or Q == 0: eq (10) factorises. */
static int special_roots(const sigma_point *pt, unit_dir *dirs)
{
    int n = 0;
    if (pt->P == 0.0) {
        /* h = cos(phi) (Q + k sin(phi)) */
        push_cs(dirs, &n, 0.0, 1.0);
        push_cs(dirs, &n, 0.0, -1.0);
        if (pt->k != 0.0 && fabs(pt->Q) < fabs(pt->k)) {
            const double s = -pt->Q / pt->k, c = sqrt((1.0 - s) * (1.0 + s));
            push_cs(dirs, &n, c, s);
            push_cs(dirs, &n, -c, s);
        }
    } else {
        /* Q == 0: h = sin(phi) (k cos(phi) - P) */
        push_cs(dirs, &n, 1.0, 0.0);
        push_cs(dirs, &n, -1.0, 0.0);
        if (pt->k != 0.0 && fabs(pt->P) < fabs(pt->k)) {
            const double c = pt->P / pt->k, s = sqrt((1.0 - c) * (1.0 + c));
            push_cs(dirs, &n, c, s);
            push_cs(dirs, &n, c, -s);
        }
    }
    return n;
}

/*
 * One branch of the secular equation at the scaled point sc: near_is_a: the
 * pole nearest the root is -a (P's) rather than -b (Q's); sA, sB: signs
 * with which f_near = sA A / s and f_far = sB B / t.
 */
typedef struct {
    int near_is_a, middle;
    double sA, sB;
    root_lane lane;
} branch;

static void branch_init(branch *br, const sigma_point *sc, int near_is_a, int middle,
                        double sA, double sB, double lo, double hi, double s0)
{
    br->near_is_a = near_is_a;
    br->middle = middle;
    br->sA = sA;
    br->sB = sB;
    const double A = near_is_a ? sc->P : sc->Q, B = near_is_a ? sc->Q : sc->P;
    lane_init(&br->lane, A, B, fabs(sc->k), middle, lo, hi, s0);
}

/* The branch's solved root as a unit vector. */
static unit_dir branch_dir(const sigma_point *sc, const branch *br)
{
    const double K = fabs(sc->k), s = br->lane.s;
    const double A = br->near_is_a ? sc->P : sc->Q, B = br->near_is_a ? sc->Q : sc->P;
    const double t = br->middle ? K - s : s + K;
    const double fA = br->sA * A / s, fB = br->sB * B / t;
    unit_dir f = br->near_is_a ? unit(fA, fB) : unit(fB, fA);
    /* a Newton step in the angle only where the root is not yet exact */
    if (fabs(h_of(sc, f)) > 16.0 * DBL_EPSILON * (fabs(sc->P) + fabs(sc->Q) + K))
        f = polish(sc, f);
    return f;
}

ws__unit_dir ws__branch_dir(const ws__sigma_point *sc, int near_is_a, int middle, double sA,
                            double sB, double s)
{
    branch br;
    br.near_is_a = near_is_a;
    br.middle = middle;
    br.sA = sA;
    br.sB = sB;
    br.lane.s = s;
    return branch_dir(sc, &br);
}

/* First guess of a root next to a pole: (A/s)^2 + (B/t0)^2 = 1 with the
 * far offset t0 frozen; exact as s/t0 -> 0 and, for t0 = r + K, as K -> 0. */
static double pole_guess(double A, double B, double t0)
{
    const double bt = B / t0;
    /* |bt| >= 1 gives the floor anyway; not squaring it avoids an overflow
     * (and its flag) for a huge bt */
    const double d = fabs(bt) < 1.0 ? WS_POLE_D(bt) : 0.0;
    return fabs(A) / sqrt(WS_MAX(d, DBL_EPSILON));
}

/* The outer branch nearest the pole whose component is A (see the top). */
static void outer_branch(branch *br, const sigma_point *sc, int near_is_a, double sign)
{
    const double K = fabs(sc->k);
    const double A = near_is_a ? sc->P : sc->Q, B = near_is_a ? sc->Q : sc->P;
    const double r = sqrt(A * A + B * B);
    const double lo = WS_MAX(fabs(A), r - K), hi = r;
    /* t = s + K <= r + K gives a guess from below; a second pass with
     * t = s0 + K is exact as s/K -> 0, where s^2 may underflow */
    const double s0 = pole_guess(A, B, r + K);
    branch_init(br, sc, near_is_a, 0, sign, sign, lo, hi, pole_guess(A, B, s0 + K));
}

/* The point scaled by a power of 2 so that the quartic of lane_step
 * neither overflows nor underflows (directions do not depend on the scale). */
static sigma_point scaled(const sigma_point *pt)
{
    const double m = WS_MAX(WS_MAX(fabs(pt->P), fabs(pt->Q)), fabs(pt->k));
    if (m > 1e-60 && m < 1e60) return *pt;   /* s^4 stays in range as it is */
    int e;
    (void)frexp(m, &e);
    const double f = ldexp(1.0, e < -1020 ? 1020 : -e);
    sigma_point sc = {pt->P * f, pt->Q * f, pt->k * f};
    return sc;
}

/* The root of the right interval, mu > -min(a, b): the repelling one when
 * mu > 0.  Requires P != 0, Q != 0, k != 0. */
static unit_dir right_root(const sigma_point *sc)
{
    branch br, none;
    outer_branch(&br, sc, sc->k < 0.0, 1.0);   /* a < b: the right pole is -a */
    none.lane.done = 1;
    solve_pair(&br.lane, &none.lane);
    return branch_dir(sc, &br);
}

static int generic_roots(const sigma_point *pt, unit_dir *dirs)
{
    int n = 0;
    if (pt->k == 0.0) {
        /* eta = 1: f = +-(P, Q)/|(P, Q)| */
        const double r = hypot(pt->P, pt->Q);
        const unit_dir f = unit(pt->P / r, pt->Q / r), g = {-f.c, -f.s};
        push(dirs, &n, f);
        push(dirs, &n, g);
        return n;
    }
    const sigma_point sc = *pt;   /* scaled by the caller */
    const double K = fabs(sc.k);
    const int min_is_a = sc.k < 0.0;
    branch br[2];
    outer_branch(&br[0], &sc, min_is_a, 1.0);     /* right interval */
    outer_branch(&br[1], &sc, !min_is_a, -1.0);   /* left interval */
    solve_pair(&br[0].lane, &br[1].lane);
    push(dirs, &n, branch_dir(&sc, &br[0]));
    push(dirs, &n, branch_dir(&sc, &br[1]));
    /* middle interval: two roots exactly inside the astroid
     * u^(2/3) + w^(2/3) < 1, i.e. (u^2 + w^2 - 1)^3 + 27 u^2 w^2 < 0 */
    const double u = fabs(sc.P) / K, w = fabs(sc.Q) / K;
    if (u >= 1.0 || w >= 1.0) return n;
    double m;
    if (!(WS_ASTROID(u, w, m) < 0.0)) return n;
    const double Amin = min_is_a ? sc.P : sc.Q, Amax = min_is_a ? sc.Q : sc.P;
    /* the minimum of F lies K / (1 + rho^2) from the nearer pole,
     * rho = (|A_max| / |A_min|)^(1/3) */
    const double rho = cbrt(fabs(Amax) / fabs(Amin)), rho2 = rho * rho;
    const double smin = K / (1.0 + rho2), smax = K / (1.0 + 1.0 / rho2);
    branch_init(&br[0], &sc, min_is_a, 1, -1.0, 1.0, fabs(Amin), smin,
                pole_guess(Amin, Amax, K));
    branch_init(&br[1], &sc, !min_is_a, 1, 1.0, -1.0, fabs(Amax), smax,
                pole_guess(Amax, Amin, K));
    solve_pair(&br[0].lane, &br[1].lane);
    push(dirs, &n, branch_dir(&sc, &br[0]));
    push(dirs, &n, branch_dir(&sc, &br[1]));
    return n;
}

/* From the n unit vectors of the roots at pt: the angles, sorted, with
 * udot* and the derivative of uphidot* at each. */
static void finish_sorted(const ws_normalized *q, const sigma_point *pt, unit_dir *dirs,
                          double *phis, int n, ws_directions *out);

static void finish(const ws_normalized *q, const sigma_point *pt, unit_dir *dirs, int n,
                   ws_directions *out)
{
    double phis[4];
    for (int i = 0; i < n; i++) phis[i] = angle_of(dirs[i].c, dirs[i].s);
    finish_sorted(q, pt, dirs, phis, n, out);
}

/* One compare-exchange of the sorting network of finish_sorted, carrying
 * the unit vectors along (without branches: the order is data). */
#define WS_CE(i, j)                                                        \
    do {                                                                   \
        const int sw_ = ph[i] > ph[j];                                     \
        const double p_ = ph[i], c_ = cs[i], s_ = sn[i];                   \
        ph[i] = sw_ ? ph[j] : p_;                                          \
        cs[i] = sw_ ? cs[j] : c_;                                          \
        sn[i] = sw_ ? sn[j] : s_;                                          \
        ph[j] = sw_ ? p_ : ph[j];                                          \
        cs[j] = sw_ ? c_ : cs[j];                                          \
        sn[j] = sw_ ? s_ : sn[j];                                          \
    } while (0)

/* finish with the angles phis of the n <= 4 unit vectors dirs given: all of
 * *out is written.  The four entries are sorted by a network of five
 * compare-exchanges, the missing ones as +inf (they stay at the end). */
static void finish_sorted(const ws_normalized *q, const sigma_point *pt, unit_dir *dirs,
                          double *phis, int n, ws_directions *out)
{
    double ph[4], cs[4], sn[4];
    for (int i = 0; i < 4; i++) {
        ph[i] = i < n ? phis[i] : INFINITY;
        cs[i] = i < n ? dirs[i].c : 0.0;
        sn[i] = i < n ? dirs[i].s : 0.0;
    }
    WS_CE(0, 1);
    WS_CE(2, 3);
    WS_CE(0, 2);
    WS_CE(1, 3);
    WS_CE(1, 2);
    for (int i = 0; i < 4; i++) {
        const double ud = WS_UDOT(pt->P, pt->Q, q->kappa, q->eta, cs[i], sn[i]);
        const double dp = WS_DUPHIDOT(pt->P, pt->Q, pt->k, cs[i], sn[i]);
        out->phi[i] = i < n ? ph[i] : NAN;
        out->udot[i] = i < n ? ud : NAN;
        out->dphi[i] = i < n ? dp : NAN;
    }
    out->count = n;
}
#undef WS_CE

static void clear(ws_directions *out)
{
    for (int i = 0; i < 4; i++) {
        out->phi[i] = NAN;
        out->udot[i] = NAN;
        out->dphi[i] = NAN;
    }
    out->count = 0;
}

int ws_limit_directions(const ws_normalized *q, double x, double y,
                        ws_directions *out)
{
    const sigma_point pt = ws__make_point(q, x, y);
    unit_dir dirs[4];
    int n = 0;
    clear(out);
    if (ws_normalized_check(q, NULL) != WS_OK) return WS_EPARAM;
    if (!(isfinite(pt.P) && isfinite(pt.Q) && isfinite(pt.k))) return WS_EARG;
    if (pt.P == 0.0 && pt.Q == 0.0 && pt.k == 0.0) return WS_OK; /* all invariant */
    /* decided on the scaled point, where a tiny P or Q may have become 0 */
    const sigma_point sc = scaled(&pt);
    if (sc.P == 0.0 || sc.Q == 0.0) n = special_roots(&sc, dirs);
    else n = generic_roots(&sc, dirs);
    finish(q, &pt, dirs, n, out);
    return WS_OK;
}

double ws_repelling_direction(const ws_normalized *q, double x, double y)
{
    const sigma_point pt0 = ws__make_point(q, x, y);
    if (ws_normalized_check(q, NULL) != WS_OK) return NAN;
    if (!(isfinite(pt0.P) && isfinite(pt0.Q))) return NAN;
    if (!(ws_slip_function(q, x, y) >= 0.0)) return NAN;  /* inside (12) */
    const sigma_point pt = scaled(&pt0);
    unit_dir f;
    if (pt.P == 0.0 || pt.Q == 0.0) {
        /* the root with the largest udot*: the right interval's */
        unit_dir dirs[4];
        const int n = special_roots(&pt, dirs);
        double best_mu = -INFINITY;
        f = dirs[0];
        for (int i = 0; i < n; i++) {
            const double mu = WS_UDOT(pt0.P, pt0.Q, q->kappa, q->eta, dirs[i].c, dirs[i].s);
            if (mu > best_mu) {
                best_mu = mu;
                f = dirs[i];
            }
        }
    } else if (pt.k == 0.0) {
        f = unit(pt.P / hypot(pt.P, pt.Q), pt.Q / hypot(pt.P, pt.Q));
    } else {
        f = right_root(&pt);
    }
    return angle_of(f.c, f.s);
}
