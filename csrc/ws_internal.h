/* ws_internal.h -- helpers shared by the core's files; not part of the API. */
#ifndef WS_INTERNAL_H
#define WS_INTERNAL_H

#include <math.h>

#include "wheelset.h"

/* |(a, b)|: sqrt(a^2 + b^2) where that cannot overflow or underflow, else
 * hypot (which is exact but several times slower). */
static inline double ws__norm2(double a, double b)
{
    const double m = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    if (m > 1e-150 && m < 1e150) return sqrt(a * a + b * b);
    return hypot(a, b);
}

/* (P, Q) of MODEL.md section 4 at the rolling point (x, y). */
static inline void ws__pq(const ws_normalized *q, double x, double y,
                          double *P, double *Q)
{
    const double w2 = q->omega * q->omega;
    *P = -(q->alpha_x * q->alpha_x - w2) * x;
    *Q = -(q->alpha_y * q->alpha_y - w2) * y;
}

/* udot*, eq (11), for the direction (c, s) = (cos phi, sin phi). */
static inline double ws__udot_cs(const ws_normalized *q, double P, double Q,
                                 double c, double s)
{
    return P * c + Q * s - q->kappa * (q->eta * c * c + s * s);
}

/* uphidot*, eq (10), for the direction (c, s); k = kappa (eta - 1). */
static inline double ws__uphidot_cs(double P, double Q, double k, double c, double s)
{
    return Q * c - P * s + k * s * c;
}

/* Derivative of uphidot* in phi for the direction (c, s). */
static inline double ws__duphidot_cs(double P, double Q, double k, double c, double s)
{
    return -Q * s - P * c + k * (c * c - s * s);
}

/* ---- Runge-Kutta (rk.c) ---------------------------------------------- */

enum { WS_RK_NMAX = 4 };

/* A vector field: returns 0, or nonzero where it cannot be evaluated. */
typedef int (*ws__rhs_fn)(double t, const double *y, double *dy, void *ctx);

/* One Dormand-Prince step and its dense output. */
typedef struct {
    int n;
    double t, h;
    double y0[WS_RK_NMAX], y1[WS_RK_NMAX];
    double k[7][WS_RK_NMAX];    /* stages; k[6] is f(t + h, y1) (FSAL) */
    double rc[5][WS_RK_NMAX];   /* dense output coefficients */
} ws__rk_step;

/* Try a step of size h from (t, y) with k1 = f(t, y); *err is the scaled
 * error norm (accept when <= 1).  Returns WS_EDOMAIN if f failed. */
int ws__dopri5_try(ws__rhs_fn f, void *ctx, int n, double t, const double *y,
                   const double *k1, double h, double rtol, double atol,
                   ws__rk_step *st, double *err);
/* The dense output of step st at time t in [st->t, st->t + st->h]. */
void ws__dopri5_dense(const ws__rk_step *st, double t, double *y);
/* The next step size after an error norm err. */
double ws__rk_next_h(double h, double err);
/* A first step size for (t, y) with y' = dy. */
double ws__rk_initial_h(ws__rhs_fn f, void *ctx, int n, double t, const double *y,
                        const double *dy, double rtol, double atol, double hmax);

#endif /* WS_INTERNAL_H */
