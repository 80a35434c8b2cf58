/* params.c -- loading, checking and normalising the parameters (Table 2). */
#include <math.h>
#include <string.h>

#include "wheelset.h"

static double load_double(const char *data, ptrdiff_t stride, int i)
{
    double v;
    /* memcpy: the strided data need not be aligned for double. */
    memcpy(&v, data + (ptrdiff_t)i * stride, sizeof v);
    return v;
}

void ws_wheelset_load(ws_wheelset *p, const char *data, ptrdiff_t stride)
{
    p->m = load_double(data, stride, WS_P_M);
    p->J = load_double(data, stride, WS_P_J);
    p->b = load_double(data, stride, WS_P_B);
    p->r = load_double(data, stride, WS_P_R);
    p->h = load_double(data, stride, WS_P_H);
    p->s_y = load_double(data, stride, WS_P_SY);
    p->s_psi = load_double(data, stride, WS_P_SPSI);
    p->C = load_double(data, stride, WS_P_C);
    p->k_x = load_double(data, stride, WS_P_KX);
    p->k_y = load_double(data, stride, WS_P_KY);
    p->v = load_double(data, stride, WS_P_V);
}

void ws_normalized_load(ws_normalized *q, const char *data, ptrdiff_t stride)
{
    q->omega = load_double(data, stride, WS_Q_OMEGA);
    q->lam = load_double(data, stride, WS_Q_LAM);
    q->eta = load_double(data, stride, WS_Q_ETA);
    q->alpha_x = load_double(data, stride, WS_Q_AX);
    q->alpha_y = load_double(data, stride, WS_Q_AY);
    q->kappa = load_double(data, stride, WS_Q_KAPPA);
}

static int positive(double v) { return isfinite(v) && v > 0.0; }

int ws_wheelset_check(const ws_wheelset *p, int *bad_field)
{
    const double f[WS_NPHYS] = {p->m, p->J, p->b, p->r, p->h, p->s_y,
                                p->s_psi, p->C, p->k_x, p->k_y, p->v};
    for (int i = 0; i < WS_NPHYS; i++) {
        if (!positive(f[i])) {
            if (bad_field) *bad_field = i;
            return WS_EPARAM;
        }
    }
    return WS_OK;
}

int ws_normalized_check(const ws_normalized *q, int *bad_field)
{
    const double f[WS_NNORM] = {q->omega, q->lam, q->eta,
                                q->alpha_x, q->alpha_y, q->kappa};
    for (int i = 0; i < WS_NNORM; i++) {
        int ok = (i == WS_Q_OMEGA) ? (isfinite(f[i]) && f[i] >= 0.0)
                                   : positive(f[i]);
        if (!ok) {
            if (bad_field) *bad_field = i;
            return WS_EPARAM;
        }
    }
    return WS_OK;
}

int ws_normalize(const ws_wheelset *p, ws_normalized *q)
{
    if (ws_wheelset_check(p, NULL) != WS_OK) return WS_EPARAM;
    q->omega = p->v * sqrt(p->h / (p->b * p->r));
    q->lam = sqrt(p->r / (p->h * p->b));
    q->eta = p->m * p->b * p->b / p->J;
    q->alpha_x = sqrt(p->s_psi / p->J);
    q->alpha_y = sqrt(p->s_y / p->m);
    q->kappa = 2.0 * p->C / p->m;
    return WS_OK;
}
