/* ws_internal.h -- helpers shared by the core's files; not part of the API. */
#ifndef WS_INTERNAL_H
#define WS_INTERNAL_H

#include "wheelset.h"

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

#endif /* WS_INTERNAL_H */
