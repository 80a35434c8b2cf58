/*
 * directions.h -- what the direction solver (directions.c) and its SIMD twin
 * (directions_simd.c) share; private to the core.
 *
 * The formulas are type-generic macros: their operands may be doubles or
 * GCC vectors of doubles (the vector code passes its vectors and splats
 * nothing: GCC broadcasts the scalar constants), so both files do the same
 * operations in the same order and the vector lanes agree with the scalar
 * code to the bit.  (Inline functions would not do: functions taking
 * 32-byte vectors by value change the ABI where AVX is not enabled.)
 */
#ifndef WS_DIRECTIONS_H
#define WS_DIRECTIONS_H

#include <math.h>

#include "ws_internal.h"

#define WS_PI 3.14159265358979323846
#define WS_HALF_PI 1.57079632679489661923
#define WS_TWO_PI 6.28318530717958647692

/* max without fmax's NaN rules, which keep GCC from inlining it */
#define WS_MAX(a, b) ((a) > (b) ? (a) : (b))

/* ---- the astroid (eqs (10), (11): WS_UPHIDOT ... in ws_internal.h) ------ */

/* With u = |P| / K, w = |Q| / K (K = |k|) below 1: negative exactly inside
 * the astroid u^(2/3) + w^(2/3) < 1, where the middle interval of the
 * secular equation has its two roots: (u^2 + w^2 - 1)^3 + 27 u^2 w^2. */
#define WS_ASTROID(u, w, m) \
    ((m) = (u) * (u) + (w) * (w) - 1.0, (m) * (m) * (m) + 27.0 * (u) * (u) * (w) * (w))

/* ---- unit vectors and their angles -------------------------------------- */

/* 1 / |f| for a unit vector up to rounding, |n2 - 1| < 1e-6 (n2 = |f|^2):
 * one Newton step for 1/sqrt from 1 suffices. */
#define WS_NEAR1 1e-6
#define WS_INV_NEAR1(n2) (1.5 - 0.5 * (n2))

/* First guess of a root next to a pole: (A/s)^2 + (B/t0)^2 = 1 with the
 * far offset t0 frozen gives s = |A| / sqrt(d), d = (1 - bt)(1 + bt), bt =
 * B / t0, floored at DBL_EPSILON (|bt| >= 1 gives the floor; not squaring
 * it avoids an overflow for a huge bt). */
#define WS_POLE_D(bt) ((1.0 - (bt)) * (1.0 + (bt)))

/* atan(i / 8), i = 0 .. 8, correctly rounded (from a 60-digit series). */
static const double ws__atan_eighths[9] = {
    0.0, 0.12435499454676144, 0.24497866312686414, 0.35877067027057225,
    0.4636476090008061, 0.5585993153435624, 0.6435011087932844, 0.7188299996216245,
    0.7853981633974483};

/* atan(w) for |w| <= 1/16 by its Taylor series to w^13 (the next term is
 * below 4e-18 |w|). */
#define WS_ATAN_SERIES(w, w2)                                                  \
    ((w) + (w) * (w2) * (-1.0 / 3.0 + (w2) * (1.0 / 5.0 + (w2) * (-1.0 / 7.0 +  \
     (w2) * (1.0 / 9.0 + (w2) * (-1.0 / 11.0 + (w2) * (1.0 / 13.0)))))))

/* ---- points and branches -------------------------------------------------- */

typedef struct {
    double P, Q;   /* (P, Q) of docs/model.md section 4 */
    double k;      /* a - b = kappa (eta - 1), the coefficient in eq (10) */
} ws__sigma_point;

/* A direction as its unit vector (c, s) = (cos phi, sin phi): kept so, not
 * as an angle, until the end, which saves the trigonometry. */
typedef struct {
    double c, s;
} ws__unit_dir;

static inline ws__sigma_point ws__make_point(const ws_normalized *q, double x, double y)
{
    ws__sigma_point pt;
    ws__pq(q, x, y, &pt.P, &pt.Q);
    pt.k = q->kappa * (q->eta - 1.0);
    return pt;
}

/* The unit vector of the root s of one branch of the secular equation at
 * the point sc (see directions.c): near_is_a: the pole nearest the root is
 * -a (P's); middle: the middle interval; f_near = sA A / s, f_far = sB B / t.
 * With unit()'s rescaling and the angle polish: what a vector lane hands
 * back to the scalar code. */
ws__unit_dir ws__branch_dir(const ws__sigma_point *sc, int near_is_a, int middle, double sA,
                            double sB, double s);

#endif /* WS_DIRECTIONS_H */
