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
    if (model == WS_CREEP_LINEAR) {   /* eq (4) as written */
        *F_x = -p->k_x * u_x / p->v;
        *F_y = -p->k_y * u_y / p->v;
        return;
    }
    ws__creep_coef c;
    ws__creep_coef_init(p, model, &c);
    ws__creep_forces(&c, u_x, u_y, F_x, F_y);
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

/* ---- the flange's switching surface |y| = delta (docs/model.md section 9) ---- */

int ws__flange_alarm(int side, double delta, double h, double y0, double d0, double y1,
                     double d1)
{
    if (ws__flange_gap(side, delta, y1) < 0.0) return 1;
    for (int i = 1; i < 8; i++) {
        const double th = i / 8.0, om = 1.0 - th;
        const double yy = (1.0 + 2.0 * th) * om * om * y0 + th * om * om * h * d0 +
                          th * th * (3.0 - 2.0 * th) * y1 - th * th * om * h * d1;
        if (ws__flange_gap(side, delta, yy) < 0.0) return 1;
    }
    return 0;
}

double ws__dense_locate(double t0, double h, ws__dense_fn ev, const void *src,
                        ws__level_fn g, const void *gctx, double g_end)
{
    double out[WS__DENSE_NMAX];
    double a = t0;
    ev(src, t0, out);
    double ga = fmax(g(gctx, out), 0.0);   /* on the level's side at t0 */
    for (int i = 1; i <= 16; i++) {
        double b = (i == 16) ? t0 + h : t0 + h * i / 16.0, gb;
        if (i == 16) {
            gb = g_end;
        } else {
            ev(src, b, out);
            gb = g(gctx, out);
        }
        if (!(gb < 0.0)) {
            a = b;
            ga = gb;
            continue;
        }
        /* Illinois on [a, b], g(a) >= 0 > g(b); bisection where the
         * secant point is not strictly inside */
        int last = 0;
        for (int it = 0; it < 200; it++) {
            double c = b - gb * (b - a) / (gb - ga);
            if (!(c > a && c < b)) c = 0.5 * (a + b);
            if (!(c > a && c < b)) break;
            ev(src, c, out);
            const double gc = g(gctx, out);
            if (gc < 0.0) {
                b = c;
                gb = gc;
                if (last == -1) ga *= 0.5;
                last = -1;
            } else {
                a = c;
                ga = gc;
                if (last == 1) gb *= 0.5;
                last = 1;
            }
        }
        return a;
    }
    return INFINITY;   /* a false alarm of the screen */
}

/* The gap to the flange's surface of component iy of a dense output. */
typedef struct {
    int side, iy;
    double delta;
} flange_level;

static double flange_gap_of(const void *ctx, const double *out)
{
    const flange_level *fl = (const flange_level *)ctx;
    return ws__flange_gap(fl->side, fl->delta, out[fl->iy]);
}

double ws__flange_locate(int side, double delta, double t0, double h, ws__dense_fn ev,
                         const void *src, int iy, double y_end)
{
    const flange_level fl = {side, iy, delta};
    return ws__dense_locate(t0, h, ev, src, flange_gap_of, &fl,
                            ws__flange_gap(side, delta, y_end));
}

int ws__flange_cross(int *side, double *y, double delta)
{
    const int from = *side;
    *side = from ? 0 : (*y > 0.0 ? 1 : -1);
    *y = (from ? from : *side) * delta;
    return from ? WS_EVENT_FLANGE_OFF : WS_EVENT_FLANGE_ON;
}
