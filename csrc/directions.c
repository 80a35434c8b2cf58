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
#include <fenv.h>
#include <float.h>
#include <math.h>

#include "wheelset.h"
#include "ws_internal.h"

#define WS_TWO_PI 6.28318530717958647692

/* max without fmax's NaN rules, which keep GCC from inlining it */
#define WS_MAX(a, b) ((a) > (b) ? (a) : (b))

typedef struct {
    double P, Q;   /* (P, Q) of MODEL.md section 4 */
    double k;      /* a - b = kappa (eta - 1), the coefficient in eq (10) */
} sigma_point;

/* A direction as its unit vector (c, s) = (cos phi, sin phi): kept so, not
 * as an angle, until the end, which saves the trigonometry. */
typedef struct {
    double c, s;
} unit_dir;

static sigma_point make_point(const ws_normalized *q, double x, double y)
{
    sigma_point pt;
    ws__pq(q, x, y, &pt.P, &pt.Q);
    pt.k = q->kappa * (q->eta - 1.0);
    return pt;
}

static double h_of(const sigma_point *pt, unit_dir f)
{
    return ws__uphidot_cs(pt->P, pt->Q, pt->k, f.c, f.s);
}

/* atan(i / 8), i = 0 .. 8, correctly rounded (from a 60-digit series). */
static const double atan_eighths[9] = {
    0.0, 0.12435499454676144, 0.24497866312686414, 0.35877067027057225,
    0.4636476090008061, 0.5585993153435624, 0.6435011087932844, 0.7188299996216245,
    0.7853981633974483};

#define WS_PI 3.14159265358979323846
#define WS_HALF_PI 1.57079632679489661923

/* atan(w) for |w| <= 1/16 by its Taylor series to w^13 (the next term is
 * below 4e-18 |w|). */
#define WS_ATAN_SERIES(w, w2)                                                  \
    ((w) + (w) * (w2) * (-1.0 / 3.0 + (w2) * (1.0 / 5.0 + (w2) * (-1.0 / 7.0 +  \
     (w2) * (1.0 / 9.0 + (w2) * (-1.0 / 11.0 + (w2) * (1.0 / 13.0)))))))

/* The angle of the unit vector (c, s) in [0, 2 pi), to about an ulp: the
 * octant by comparisons, then atan(z), z = min/max in [0, 1], as
 * atan(i/8) + atan(w) with w = (z - i/8) / (1 + z i/8), |w| <= 1/16.
 * (ws_limit_directions_block does the same operations on vectors.) */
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
    double th = atan_eighths[i] + WS_ATAN_SERIES(w, w2);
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
        const double dh = ws__duphidot_cs(pt->P, pt->Q, pt->k, f.c, f.s);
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
    const double inv = fabs(n2 - 1.0) < 1e-6 ? 1.5 - 0.5 * n2 : 1.0 / sqrt(n2);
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

/* First guess of a root next to a pole: (A/s)^2 + (B/t0)^2 = 1 with the
 * far offset t0 frozen; exact as s/t0 -> 0 and, for t0 = r + K, as K -> 0. */
static double pole_guess(double A, double B, double t0)
{
    const double bt = B / t0;
    /* |bt| >= 1 gives the floor anyway; not squaring it avoids an overflow
     * (and its flag) for a huge bt */
    const double d = fabs(bt) < 1.0 ? (1.0 - bt) * (1.0 + bt) : 0.0;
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
    const double m = u * u + w * w - 1.0;
    if (!(m * m * m + 27.0 * u * u * w * w < 0.0)) return n;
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
        const double ud = ws__udot_cs(q, pt->P, pt->Q, cs[i], sn[i]);
        const double dp = ws__duphidot_cs(pt->P, pt->Q, pt->k, cs[i], sn[i]);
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
    const sigma_point pt = make_point(q, x, y);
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

/* ---- four points at a time --------------------------------------------
 * The same iterations as above, on four points side by side in vectors
 * (GCC's vector extensions; AVX2 where the CPU has it).  Every lane does
 * exactly the scalar code's operations in the scalar code's order, so the
 * results are bit for bit those of ws_limit_directions; points off the
 * generic path (P or Q zero, eta = 1, magnitudes that need rescaling, a
 * root that needs the angle polish) are handed to the scalar code. */

#define WS_W 4   /* lanes */
/* The kernel's parts are inlined into the one function that target_clones
 * compiles for each instruction set (called, they would be compiled for
 * the default one only). */
#if defined(__GNUC__)
#define WS_KERNEL static inline __attribute__((always_inline))
#else
#define WS_KERNEL static inline
#endif
typedef double v4d __attribute__((vector_size(8 * WS_W)));
typedef long long v4l __attribute__((vector_size(8 * WS_W)));
typedef int v4i __attribute__((vector_size(4 * WS_W)));
_Static_assert(WS_W == 4, "the kernel spells out its four lanes");

/* Element-wise helpers, as macros: functions taking 32-byte vectors by
 * value draw GCC's ABI note where AVX is not enabled. */
#define VSPLAT(a) ((v4d){0.0} + (a))
#define VSEL(m, a, b) ((v4d)(((v4l)(a) & (m)) | ((v4l)(b) & ~(m))))
#define VABS(a) ((v4d)((v4l)(a) & ((v4l){0} + 0x7fffffffffffffffLL)))
#define VMAX(a, b) VSEL((a) > (b), (a), (b))   /* WS_MAX */
/* whether no lane of the mask is set */
static inline int vnone(const v4l *m)
{
    long long r = 0;
    for (int i = 0; i < WS_W; i++) r |= (*m)[i];
    return r == 0;
}

/* whether every lane of the mask is set */
static inline int vall(const v4l *m)
{
    long long r = -1;
    for (int i = 0; i < WS_W; i++) r &= (*m)[i];
    return r != 0;
}

static inline void vsqrt(v4d *r, const v4d *a)
{
    for (int i = 0; i < WS_W; i++) (*r)[i] = sqrt((*a)[i]);
}

/* (lo > 0) ? sqrt(lo) sqrt(hi) : (lo + hi) / 2, the bisection of lane_step */
static inline void vbisect(v4d *r, const v4d *lo, const v4d *hi)
{
    v4d a, b;
    vsqrt(&a, lo);
    vsqrt(&b, hi);
    *r = VSEL(*lo > VSPLAT(0.0), a * b, VSPLAT(0.5) * (*lo + *hi));
}

typedef struct {
    v4d a, b2, lo, hi, s;
    v4l done;
} root_lane4;

static inline void lane4_init(root_lane4 *L, const v4d *A, const v4d *B, const v4d *lo,
                              const v4d *hi, const v4d *s, const v4l *skip)
{
    L->a = VABS(*A);
    L->b2 = *B * *B;
    L->lo = *lo;
    L->hi = *hi;
    const v4l empty = ~(*hi > *lo);
    L->done = empty | *skip;
    const v4l out = ~((*s >= *lo) & (*s <= *hi));
    v4d mid = *s;
    if (!vnone(&out)) vbisect(&mid, lo, hi);
    L->s = VSEL(empty, *lo, VSEL(out, mid, *s));
}

/* lane_step on the lanes not yet done */
static inline void lane4_step(root_lane4 *L, double K, int middle)
{
    const v4l active = ~L->done;
    const v4d s = L->s, a = L->a, b2 = L->b2, dt = VSPLAT(middle ? -1.0 : 1.0);
    const v4d t = middle ? VSPLAT(K) - s : s + VSPLAT(K);
    const v4d e = (s - a) * (s + a);
    const v4d et2 = e * t * t, bs2 = b2 * s * s;
    const v4d g = et2 - bs2;
    const v4d g1 = VSPLAT(2.0) * (s * t * t + dt * e * t - b2 * s);
    const v4l conv = VABS(g) <= VSPLAT(4.0 * DBL_EPSILON) * (VABS(et2) + bs2 + VABS(g1) * s);
    const v4l act = active & ~conv;
    const v4l up = g > VSPLAT(0.0);
    const v4d hi = VSEL(act & up, s, L->hi), lo = VSEL(act & ~up, s, L->lo);
    const v4d g2 = VSPLAT(2.0) * (t * t + VSPLAT(4.0) * dt * s * t + e - b2);
    const v4d sn = s - VSPLAT(2.0) * g * g1 / (VSPLAT(2.0) * g1 * g1 - g * g2);
    const v4d step = VABS(sn - s);
    const v4l inside = (sn > lo) & (sn < hi);
    const v4l done_a = (step <= VSPLAT(4.0 * DBL_EPSILON) * s) |
                       ((step <= VSPLAT(1e-7) * s) &
                        (VABS(g * g2) <= VSPLAT(1e-3) * g1 * g1) & inside);
    /* the bisection only where some lane needs it: it costs two roots */
    v4d sb = sn;
    const v4l need = act & ~done_a & ~inside;
    if (!vnone(&need)) {
        v4d mid;
        vbisect(&mid, &lo, &hi);
        sb = VSEL(inside, sn, mid);
    }
    const v4l done_b = hi - lo <= VSPLAT(4.0 * DBL_EPSILON) * hi;
    L->hi = hi;
    L->lo = lo;
    L->s = VSEL(act, VSEL(done_a, sn, sb), s);
    L->done = L->done | (active & conv) | (act & (done_a | done_b));
}

static inline void solve_pair4(root_lane4 *L0, root_lane4 *L1, double K, int middle)
{
    for (int it = 0; it < 100; it++) {
        const v4l both = L0->done & L1->done;
        if (vall(&both)) break;
        if (!vall(&L0->done)) lane4_step(L0, K, middle);
        if (!vall(&L1->done)) lane4_step(L1, K, middle);
    }
}

/* pole_guess on vectors */
static inline void vpole_guess(v4d *r, const v4d *A, const v4d *B, const v4d *t0)
{
    const v4d bt = *B / *t0;
    const v4d d = VSEL(VABS(bt) < VSPLAT(1.0), (VSPLAT(1.0) - bt) * (VSPLAT(1.0) + bt),
                       VSPLAT(0.0));
    const v4d m = VMAX(d, VSPLAT(DBL_EPSILON));
    v4d root;
    vsqrt(&root, &m);
    *r = VABS(*A) / root;
}

/* angle_of on four unit vectors, the same operations lane by lane */
static inline void vangle(v4d *out, const v4d *c, const v4d *s)
{
    const v4d ax = VABS(*c), ay = VABS(*s);
    const v4l swap = ay > ax;
    const v4d num = VSEL(swap, ax, ay), den = VSEL(swap, ay, ax);
    const v4d z = num / den;
    const v4l bad = ~(z <= VSPLAT(1.0));
    /* the table index (int)(z 8 + 0.5) by a vector conversion (bad lanes:
     * 0, so that no NaN is converted), the table entries gathered into a
     * vector built in registers (lane stores into a vector in memory would
     * stall the vector load that follows) */
    const v4i idx = __builtin_convertvector(VSEL(bad, VSPLAT(0.0), z * VSPLAT(8.0) + VSPLAT(0.5)),
                                            v4i);
    const v4d ci = __builtin_convertvector(idx, v4d) * VSPLAT(0.125);
    const v4d T = {atan_eighths[idx[0]], atan_eighths[idx[1]], atan_eighths[idx[2]],
                   atan_eighths[idx[3]]};
    const v4d w = (num - ci * den) / (den + ci * num), w2 = w * w;
    v4d th = T + WS_ATAN_SERIES(w, w2);
    th = VSEL(swap, VSPLAT(WS_HALF_PI) - th, th);
    th = VSEL(*c < VSPLAT(0.0), VSPLAT(WS_PI) - th, th);
    th = VSEL(*s < VSPLAT(0.0), VSPLAT(WS_TWO_PI) - th, th);
    th = VSEL(th >= VSPLAT(WS_TWO_PI), VSPLAT(0.0), th + VSPLAT(0.0));
    *out = VSEL(bad, VSPLAT(NAN), th);
}

/* branch_dir on four lanes: the unit vectors (c, s); lanes that need
 * unit()'s rescaling or the angle polish are flagged in *redo. */
static inline void vbranch_dir(v4d *c, v4d *sn, v4l *redo, const v4d *P, const v4d *Q,
                               double k, int near_is_a, int middle, double sA, double sB,
                               const v4d *s)
{
    const double K = fabs(k);
    const v4d A = near_is_a ? *P : *Q, B = near_is_a ? *Q : *P;
    const v4d t = middle ? VSPLAT(K) - *s : *s + VSPLAT(K);
    const v4d fA = VSPLAT(sA) * A / *s, fB = VSPLAT(sB) * B / t;
    const v4d fx = near_is_a ? fA : fB, fy = near_is_a ? fB : fA;
    const v4d n2 = fx * fx + fy * fy;
    const v4l scale = ~((n2 > VSPLAT(1e-300)) & (n2 < VSPLAT(1e300)));
    /* unit()'s 1/sqrt only where some lane is not a unit vector already */
    const v4l near1 = VABS(n2 - VSPLAT(1.0)) < VSPLAT(1e-6);
    v4d inv = VSPLAT(1.5) - VSPLAT(0.5) * n2;
    if (!vall(&near1)) {
        v4d root;
        vsqrt(&root, &n2);
        inv = VSEL(near1, inv, VSPLAT(1.0) / root);
    }
    *c = fx * inv;
    *sn = fy * inv;
    const v4d h = *Q * *c - *P * *sn + VSPLAT(k) * *sn * *c;
    *redo = scale | (VABS(h) > VSPLAT(16.0 * DBL_EPSILON) * (VABS(*P) + VABS(*Q) + VSPLAT(K)));
}

/* branch_dir for lane i of a solved vector branch */
static unit_dir branch4_dir(const sigma_point *sc, int near_is_a, int middle, double sA,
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

/* Working storage of one chunk of points (ws_limit_directions_many): the
 * roots of point i = 4 j + l in lane l of the vectors of block j, slot r
 * (0, 1: the outer roots; 2, 3: the middle ones), as unit vectors (c, s)
 * and angles. */
typedef struct {
    sigma_point pt[WS_DIR_CHUNK];
    v4d c[WS_DIR_CHUNK / WS_W][4], s[WS_DIR_CHUNK / WS_W][4], ph[WS_DIR_CHUNK / WS_W][4];
    int n[WS_DIR_CHUNK];                     /* roots found */
    int generic[WS_DIR_CHUNK];               /* on the vector path */
    int mid[WS_DIR_CHUNK], n_mid;            /* points with middle roots */
} dir_chunk;

/* The solved branch b (0, 1: outer; 2, 3: middle) of the lanes idx[l] with
 * use[l] set, from the vector root s: unit vectors and angles (the scalar
 * branch_dir where a lane needs the rescaling or the angle polish).  The
 * outer branches of block j are stored as whole vectors, the middle ones
 * lane by lane into their points' blocks. */
WS_KERNEL void store_branch(dir_chunk *w, int j, const int idx[WS_W], const v4l *use,
                            const v4d *P, const v4d *Q, double k, int near_is_a, int b,
                            const v4d *s)
{
    static const double signs[4][2] = {{1.0, 1.0}, {-1.0, -1.0}, {-1.0, 1.0}, {1.0, -1.0}};
    const int middle = b >= 2;
    v4d c, sn, phi;
    v4l redo;
    vbranch_dir(&c, &sn, &redo, P, Q, k, near_is_a, middle, signs[b][0], signs[b][1], s);
    const v4l fix = redo & *use;
    if (!vnone(&fix)) {
        double cf[WS_W], sf[WS_W];
        for (int l = 0; l < WS_W; l++) {
            cf[l] = c[l];
            sf[l] = sn[l];
            if (fix[l]) {
                const unit_dir f = branch4_dir(&w->pt[idx[l]], near_is_a, middle,
                                               signs[b][0], signs[b][1], (*s)[l]);
                cf[l] = f.c;
                sf[l] = f.s;
            }
        }
        c = (v4d){cf[0], cf[1], cf[2], cf[3]};
        sn = (v4d){sf[0], sf[1], sf[2], sf[3]};
    }
    vangle(&phi, &c, &sn);
    if (!middle) {
        w->c[j][b] = c;
        w->s[j][b] = sn;
        w->ph[j][b] = phi;
        return;
    }
    for (int l = 0; l < WS_W; l++) {
        if (!(*use)[l]) continue;
        const int i = idx[l], jb = i / WS_W, lb = i % WS_W;
        w->c[jb][b][lb] = c[l];
        w->s[jb][b][lb] = sn[l];
        w->ph[jb][b][lb] = phi[l];
        w->n[i] += 2 * (b == 3);
    }
}

/* The outer roots of the four points from i0 on (all on the vector path
 * or not, as w->generic says); points with middle roots join w->mid. */
WS_KERNEL void outer_block(dir_chunk *w, int i0, double k)
{
    const double K = fabs(k);
    const int min_is_a = k < 0.0;
    int idx[WS_W];
    v4d P, Q;
    v4l use;
    {
        double Pl[WS_W], Ql[WS_W];
        long long ul[WS_W];
        for (int l = 0; l < WS_W; l++) {
            const int i = i0 + l, g = w->generic[i];
            idx[l] = i;
            /* lanes off the vector path compute on a harmless stand-in */
            Pl[l] = g ? w->pt[i].P : 1.0;
            Ql[l] = g ? w->pt[i].Q : 1.0;
            ul[l] = g ? -1 : 0;
        }
        P = (v4d){Pl[0], Pl[1], Pl[2], Pl[3]};
        Q = (v4d){Ql[0], Ql[1], Ql[2], Ql[3]};
        use = (v4l){ul[0], ul[1], ul[2], ul[3]};
    }
    const v4l skip = ~use;
    /* the outer roots: right (near pole -a when a < b) and left */
    root_lane4 L[2];
    for (int b = 0; b < 2; b++) {
        const int near_is_a = b == 0 ? min_is_a : !min_is_a;
        const v4d A = near_is_a ? P : Q, B = near_is_a ? Q : P;
        const v4d r2 = A * A + B * B;
        v4d r, s0, s1;
        vsqrt(&r, &r2);
        const v4d lo = VMAX(VABS(A), r - VSPLAT(K)), hi = r;
        const v4d t0 = r + VSPLAT(K);
        vpole_guess(&s0, &A, &B, &t0);
        const v4d t1 = s0 + VSPLAT(K);
        vpole_guess(&s1, &A, &B, &t1);
        lane4_init(&L[b], &A, &B, &lo, &hi, &s1, &skip);
    }
    solve_pair4(&L[0], &L[1], K, 0);
    const int j = i0 / WS_W;
    for (int b = 0; b < 2; b++)
        store_branch(w, j, idx, &use, &P, &Q, k, b == 0 ? min_is_a : !min_is_a, b, &L[b].s);
    /* the middle slots empty until middle_block fills them (finish_block) */
    for (int r = 2; r < 4; r++) {
        w->c[j][r] = VSPLAT(0.0);
        w->s[j][r] = VSPLAT(0.0);
        w->ph[j][r] = VSPLAT(INFINITY);
    }
    /* middle roots exactly inside the astroid (the test of generic_roots) */
    const v4d u = VABS(P) / VSPLAT(K), v = VABS(Q) / VSPLAT(K);
    const v4d m = u * u + v * v - VSPLAT(1.0);
    const v4l in = use & ~((u >= VSPLAT(1.0)) | (v >= VSPLAT(1.0))) &
                   (m * m * m + VSPLAT(27.0) * u * u * v * v < VSPLAT(0.0));
    for (int l = 0; l < WS_W; l++) {
        w->n[idx[l]] = use[l] ? 2 : 0;
        if (in[l]) w->mid[w->n_mid++] = idx[l];
    }
}

/* The middle roots of the points w->mid[j0 .. j0 + 3] (fewer at the end:
 * the missing lanes repeat the last point and are not stored). */
WS_KERNEL void middle_block(dir_chunk *w, int j0, double k)
{
    const double K = fabs(k);
    const int min_is_a = k < 0.0;
    int idx[WS_W];
    v4d P, Q, rho;
    v4l use;
    {
        double Pl[WS_W], Ql[WS_W], rl[WS_W];
        long long ul[WS_W];
        for (int l = 0; l < WS_W; l++) {
            const int j = j0 + l < w->n_mid ? j0 + l : w->n_mid - 1;
            const int i = w->mid[j];
            idx[l] = i;
            ul[l] = j0 + l < w->n_mid ? -1 : 0;
            Pl[l] = w->pt[i].P;
            Ql[l] = w->pt[i].Q;
            /* the minimum of F lies K / (1 + rho^2) from the nearer pole,
             * rho = (|A_max| / |A_min|)^(1/3) (generic_roots) */
            const double Amin = min_is_a ? Pl[l] : Ql[l], Amax = min_is_a ? Ql[l] : Pl[l];
            rl[l] = cbrt(fabs(Amax) / fabs(Amin));
        }
        P = (v4d){Pl[0], Pl[1], Pl[2], Pl[3]};
        Q = (v4d){Ql[0], Ql[1], Ql[2], Ql[3]};
        rho = (v4d){rl[0], rl[1], rl[2], rl[3]};
        use = (v4l){ul[0], ul[1], ul[2], ul[3]};
    }
    const v4d Amin = min_is_a ? P : Q, Amax = min_is_a ? Q : P;
    const v4d rho2 = rho * rho, vK = VSPLAT(K), one = VSPLAT(1.0);
    const v4d lo0 = VABS(Amin), hi0 = vK / (one + rho2);
    const v4d lo1 = VABS(Amax), hi1 = vK / (one + one / rho2);
    v4d g0, g1;
    vpole_guess(&g0, &Amin, &Amax, &vK);
    vpole_guess(&g1, &Amax, &Amin, &vK);
    const v4l none = {0};
    root_lane4 L[2];
    lane4_init(&L[0], &Amin, &Amax, &lo0, &hi0, &g0, &none);
    lane4_init(&L[1], &Amax, &Amin, &lo1, &hi1, &g1, &none);
    solve_pair4(&L[0], &L[1], K, 1);
    store_branch(w, 0, idx, &use, &P, &Q, k, min_is_a, 2, &L[0].s);
    store_branch(w, 0, idx, &use, &P, &Q, k, !min_is_a, 3, &L[1].s);
}

/* finish_sorted on the four points of block j, lane by lane the same
 * operations; only the points on the vector path are written. */
WS_KERNEL void finish_block(const ws_normalized *q, dir_chunk *w, int j, ws_directions *out)
{
    v4d ph[4], cs[4], sn[4];
    const v4l n = {w->n[4 * j], w->n[4 * j + 1], w->n[4 * j + 2], w->n[4 * j + 3]};
    for (int r = 0; r < 4; r++) {
        /* slots beyond n: +inf (the outer slots of points off the path) */
        const v4l have = n > (v4l){0} + r;
        ph[r] = VSEL(have, w->ph[j][r], VSPLAT(INFINITY));
        cs[r] = VSEL(have, w->c[j][r], VSPLAT(0.0));
        sn[r] = VSEL(have, w->s[j][r], VSPLAT(0.0));
    }
#define WS_VCE(a, b)                                                       \
    do {                                                                   \
        const v4l sw_ = ph[a] > ph[b];                                     \
        const v4d p_ = ph[a], c_ = cs[a], s_ = sn[a];                      \
        ph[a] = VSEL(sw_, ph[b], p_);                                      \
        cs[a] = VSEL(sw_, cs[b], c_);                                      \
        sn[a] = VSEL(sw_, sn[b], s_);                                      \
        ph[b] = VSEL(sw_, p_, ph[b]);                                      \
        cs[b] = VSEL(sw_, c_, cs[b]);                                      \
        sn[b] = VSEL(sw_, s_, sn[b]);                                      \
    } while (0)
    WS_VCE(0, 1);
    WS_VCE(2, 3);
    WS_VCE(0, 2);
    WS_VCE(1, 3);
    WS_VCE(1, 2);
#undef WS_VCE
    const sigma_point *pt = &w->pt[4 * j];
    const v4d P = {pt[0].P, pt[1].P, pt[2].P, pt[3].P}, Q = {pt[0].Q, pt[1].Q, pt[2].Q, pt[3].Q};
    const v4d k = VSPLAT(pt[0].k), kap = VSPLAT(q->kappa), eta = VSPLAT(q->eta);
    v4d ud[4], dp[4];
    for (int r = 0; r < 4; r++) {
        /* ws__udot_cs and ws__duphidot_cs */
        const v4l have = n > (v4l){0} + r;
        ud[r] = VSEL(have, P * cs[r] + Q * sn[r] - kap * (eta * cs[r] * cs[r] + sn[r] * sn[r]),
                     VSPLAT(NAN));
        dp[r] = VSEL(have, -Q * sn[r] - P * cs[r] + k * (cs[r] * cs[r] - sn[r] * sn[r]),
                     VSPLAT(NAN));
        ph[r] = VSEL(have, ph[r], VSPLAT(NAN));
    }
    for (int l = 0; l < WS_W; l++) {
        const int i = 4 * j + l;
        if (!w->generic[i]) continue;
        for (int r = 0; r < 4; r++) {
            out[i].phi[r] = ph[r][l];
            out[i].udot[r] = ud[r][l];
            out[i].dphi[r] = dp[r][l];
        }
        out[i].count = w->n[i];
    }
}

/* n <= WS_DIR_CHUNK points */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx2", "default")))
#endif
static void directions_chunk(const ws_normalized *q, size_t n, const double *x,
                             const double *y, ws_directions *out)
{
    dir_chunk w;
    const int m = (int)n;
    const int q_ok = ws_normalized_check(q, NULL) == WS_OK;
    const int nv = m - m % WS_W;   /* points on the vector path: whole blocks */
    int any_generic = 0;
    w.n_mid = 0;
    for (int i = 0; i < m; i++) {
        const sigma_point pt = make_point(q, x[i], y[i]);
        /* the generic path of ws_limit_directions without rescaling; the
         * finiteness first, so that no comparison meets a NaN (it would
         * raise the invalid flag, which the scalar code does not) */
        int g = i < nv && q_ok && isfinite(pt.P) && isfinite(pt.Q) && isfinite(pt.k);
        if (g) {
            const double mx = WS_MAX(WS_MAX(fabs(pt.P), fabs(pt.Q)), fabs(pt.k));
            g = mx > 1e-60 && mx < 1e60 && pt.P != 0.0 && pt.Q != 0.0 && pt.k != 0.0;
        }
        w.pt[i] = pt;
        w.generic[i] = g;
        w.n[i] = 0;
        any_generic |= g;
    }
    if (any_generic) {
        /* The lanes compute both sides of every select, and finished or
         * unused lanes go on computing: the floating-point flags they raise
         * (0/0, say) are not the scalar code's.  The flags the vector part
         * raised are cleared (the caller's stay); the scalar calls below
         * raise their own. */
        const int flags_before = fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
        const double k = q->kappa * (q->eta - 1.0);
        for (int i0 = 0; i0 < nv; i0 += WS_W) {
            const int g = w.generic[i0] | w.generic[i0 + 1] | w.generic[i0 + 2] |
                          w.generic[i0 + 3];
            if (g) outer_block(&w, i0, k);
        }
        for (int j0 = 0; j0 < w.n_mid; j0 += WS_W) middle_block(&w, j0, k);
        for (int i0 = 0; i0 < nv; i0 += WS_W)
            if (w.n[i0] | w.n[i0 + 1] | w.n[i0 + 2] | w.n[i0 + 3]) finish_block(q, &w, i0 / WS_W, out);
        /* inexact and underflow the scalar code raises too; keep them */
        const int raised =
            fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW) & ~flags_before;
        if (raised) (void)feclearexcept(raised);
    }
    for (int i = 0; i < m; i++)
        if (!w.generic[i]) (void)ws_limit_directions(q, x[i], y[i], &out[i]);
}

void ws_limit_directions_many(const ws_normalized *q, size_t n, const double *x,
                              const double *y, ws_directions *out)
{
    for (size_t i = 0; i < n; i += WS_DIR_CHUNK) {
        const size_t m = n - i < WS_DIR_CHUNK ? n - i : WS_DIR_CHUNK;
        directions_chunk(q, m, x + i, y + i, out + i);
    }
}

double ws_repelling_direction(const ws_normalized *q, double x, double y)
{
    const sigma_point pt0 = make_point(q, x, y);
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
            const double mu = ws__udot_cs(q, pt0.P, pt0.Q, dirs[i].c, dirs[i].s);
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
