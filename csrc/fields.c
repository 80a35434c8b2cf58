/* fields.c -- the vector fields: eqs (6), (7) and (1)-(4). */
#include <math.h>

#include "wheelset.h"
#include "ws_internal.h"

void ws_slipping_rhs(const ws_normalized *q, const double z[4], double dz[4])
{
    const ws__slip_coef c = ws__make_slip_coef(q);
    ws__slip_field(&c, z, dz);
}

void ws_rolling_rhs(const ws_normalized *q, const double z[4], double dz[4])
{
    dz[0] = 0.0;
    dz[1] = 0.0;
    dz[2] = -(q->omega / q->lam) * z[3];
    dz[3] = q->lam * q->omega * z[2];
}

void ws_creep_forces(const ws_wheelset *p, ws_creep_model model,
                     double u_x, double u_y, double *F_x, double *F_y)
{
    if (model == WS_CREEP_LINEAR) {
        *F_x = -p->k_x * u_x / p->v;
        *F_y = -p->k_y * u_y / p->v;
        return;
    }
    const double u = ws__norm2(u_x, u_y);
    if (model == WS_CREEP_COULOMB) {
        *F_x = (u > 0.0) ? -p->C * u_x / u : (double)NAN;
        *F_y = (u > 0.0) ? -p->C * u_y / u : (double)NAN;
        return;
    }
    /* F = -C (u_i/u) tanh(k_i u/(C v)) = -(k_i/v) u_i tanhc(k_i u/(C v)). */
    const double gx = p->k_x / (p->C * p->v), gy = p->k_y / (p->C * p->v);
    *F_x = -p->C * gx * u_x * ws__tanhc(gx * u);
    *F_y = -p->C * gy * u_y * ws__tanhc(gy * u);
}

void ws_creep_rhs(const ws_wheelset *p, ws_creep_model model,
                  const double s[4], double ds[4])
{
    ws__creep_coef c;
    ws__creep_coef_init(p, model, &c);
    ws__creep_rhs(&c, s, ds);
}

void ws_to_normalized_state(const ws_wheelset *p, const double s[4], double z[4])
{
    const double y = s[0], psi = s[1], dy = s[2], dpsi = s[3];
    z[0] = p->b * dpsi + p->v * p->h / p->r * y;
    z[1] = dy - p->v * psi;
    z[2] = p->b * psi;
    z[3] = y;
}

void ws_to_physical_state(const ws_wheelset *p, const double z[4], double s[4])
{
    const double u_x = z[0], u_y = z[1], x = z[2], y = z[3];
    const double psi = x / p->b;
    s[0] = y;
    s[1] = psi;
    s[2] = u_y + p->v * psi;
    s[3] = (u_x - p->v * p->h / p->r * y) / p->b;
}
