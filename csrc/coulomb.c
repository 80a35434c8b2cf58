/*
 * coulomb.c -- the event-driven simulator of the Coulomb model.
 *
 * Three phases (docs/model.md section 6):
 *   FULL   slipping, eq (6) in z = (u_x, u_y, x, y): Dormand-Prince 5(4)
 *          steps (8(5,3) above the band at rtol <= WS_DP8_RTOL), and Radau
 *          IIA steps (radau.c) in the stiff band next to Sigma (below); all
 *          are eq (6) itself, the band only changes the integrator;
 *   LAYER  slipping next to Sigma (u below the layer width): the creep angle
 *          phi is slaved to the invariant direction it travels along (a root
 *          of eq (10), tracked by Newton's method) and the regular reduced
 *          system in (u, x, y) is integrated,
 *              u' = udot*(phi) + u cos(phi) sin(phi) (omega/lam - lam omega),
 *              x' = u cos(phi) - (omega/lam) y,  y' = u sin(phi) + lam omega x,
 *          so that arriving at u = 0 is an ordinary sign change;
 *   ROLL   pure rolling, the exact solution of (7) up to the exact time its
 *          ellipse (8) meets (12).
 * Transitions: FULL -> LAYER when u falls to the layer width; LAYER -> FULL
 * when u grows past twice the width; LAYER -> ROLL (STICK) or LAYER -> LAYER
 * leaving along the repelling direction (CROSS) when u reaches 0 inside or
 * outside (12); ROLL -> LAYER (SLIP) at the exit point, leaving along
 * f_r = (P/(kappa eta), Q/kappa).
 *
 * The slaving error in phi is O(u), so the error it brings into the arrival
 * time is O(width^2): with the default width 1e-6 it is far below the
 * integrator's tolerance.
 *
 * The band: above the layer the angle still relaxes onto its invariant
 * direction at the rate |h'(phi)| / u (h = uphidot*), which holds an explicit
 * method to steps of the size u/kappa; with Dormand-Prince throughout
 * (band = 0, the method of 0.1) about 70% of all steps lay between 1e-6 and
 * 1e-2 of the velocity scale, most in departures.  In the band (from the
 * layer width to WS_BAND_TOP of the velocity scale, and wherever the
 * Dormand-Prince steps are held by stability) the L-stable Radau IIA steps
 * are limited by accuracy only.  The band holds no event of the model: its
 * phases end at step ends (u below the layer, or above twice the top), and
 * samples and the probe's level inside a step are landed on by a step from
 * the step's start.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ws_internal.h"

#define WS_TWO_PI 6.28318530717958647692
#define WS_ROLL_SAMPLES 1000000.0
/* The band next to Sigma in which Radau steps are taken: from the layer
 * width to WS_BAND_TOP of the velocity scale (measured best between 0.02
 * and 0.05), and above it wherever h |lambda| of the Dormand-Prince steps
 * exceeds WS_TO_BAND (their stability bound on the negative real axis is
 * about 3.3); back to Dormand-Prince above twice the top once h |lambda| of
 * the Radau steps is below WS_TO_DOPRI. */
#define WS_BAND_TOP 0.05
#define WS_TO_BAND 2.5
#define WS_TO_DOPRI 1.0
/* Above the band, at tolerances at or below WS_DP8_RTOL, slip phases take
 * the 8(5,3) pair instead of the 5(4) one; its stability bound on the
 * negative real axis is about 6, so it hands over to the band where
 * h |lambda| exceeds WS_TO_BAND8. */
#define WS_DP8_RTOL 1e-9
#define WS_TO_BAND8 5.0
/* the most u may change by (as a factor) within one Radau step */
#define WS_BAND_RATIO 4.0
/* the Radau error estimate is of order 3 for a method of order 5, so its
 * tolerance is rtol^WS_BAND_EXP (Hairer & Wanner's RADAU5 uses
 * 0.1 rtol^(2/3); that was measured to cost 1e-9 in event times here) */
#define WS_BAND_EXP 0.9

void ws_sim_options_default(ws_sim_options *opt)
{
    opt->rtol = 1e-10;
    opt->atol = 1e-12;
    opt->max_events = 100000;
    opt->max_steps = 10000000;
    opt->layer = 1e-6;
    opt->max_samples = 10000000;
    opt->band = 1;
    opt->section = 0;
    opt->section_from = 0.0;
    opt->interrupt.poll = NULL;
    opt->interrupt.ctx = NULL;
}

void ws_trajectory_init(ws_trajectory *tr)
{
    memset(tr, 0, sizeof *tr);
    tr->final_mode = -1;
}

void ws_trajectory_free(ws_trajectory *tr)
{
    free(tr->t);
    free(tr->z);
    free(tr->mode);
    free(tr->et);
    free(tr->ex);
    free(tr->ey);
    free(tr->ephi);
    free(tr->ekind);
    ws_trajectory_init(tr);
}

/* ---- growing the output ------------------------------------------------ */

static int grow(void **p, size_t newcap, size_t elem)
{
    void *np = realloc(*p, newcap * elem);
    if (np == NULL) return WS_ENOMEM;
    *p = np;
    return WS_OK;
}

/* A sample that cannot be kept is where the run stopped: its time and state. */
static int sample_lost(ws_trajectory *tr, double t, const double z[4], int status)
{
    tr->fail_t = t;
    memcpy(tr->fail_z, z, 4 * sizeof(double));
    tr->fail_set = 1;
    return status;
}

int ws__push_sample(ws_trajectory *tr, double t, const double z[4], int mode)
{
    if (tr->n >= tr->max_n) return sample_lost(tr, t, z, WS_EMAXSAMPLES);
    if (tr->n == tr->cap) {
        const size_t nc = tr->cap ? 2 * tr->cap : 256;
        if (grow((void **)&tr->t, nc, sizeof(double)) ||
            grow((void **)&tr->z, 4 * nc, sizeof(double)) ||
            grow((void **)&tr->mode, nc, sizeof(signed char)))
            return sample_lost(tr, t, z, WS_ENOMEM);
        tr->cap = nc;
    }
    tr->t[tr->n] = t;
    memcpy(tr->z + 4 * tr->n, z, 4 * sizeof(double));
    tr->mode[tr->n] = (signed char)mode;
    tr->n++;
    return WS_OK;
}

/* WS_EMAXEVENTS when the trajectory holds max_events events already: one
 * phase can add several (a slip phase crossing the flange's surface many
 * times, a rolling phase's flange events and the SLIP after them). */
int ws__push_event(ws_trajectory *tr, size_t max_events, double t, int kind, double x,
                      double y, double phi)
{
    if (tr->ne >= max_events) return WS_EMAXEVENTS;
    if (tr->ne == tr->ecap) {
        const size_t nc = tr->ecap ? 2 * tr->ecap : 64;
        if (grow((void **)&tr->et, nc, sizeof(double)) ||
            grow((void **)&tr->ex, nc, sizeof(double)) ||
            grow((void **)&tr->ey, nc, sizeof(double)) ||
            grow((void **)&tr->ephi, nc, sizeof(double)) ||
            grow((void **)&tr->ekind, nc, sizeof(signed char)))
            return WS_ENOMEM;
        tr->ecap = nc;
    }
    tr->et[tr->ne] = t;
    tr->ekind[tr->ne] = (signed char)kind;
    tr->ex[tr->ne] = x;
    tr->ey[tr->ne] = y;
    tr->ephi[tr->ne] = (phi < 0.0) ? phi + WS_TWO_PI : phi;
    tr->ne++;
    return WS_OK;
}

/* ---- vector fields of the phases --------------------------------------- */

static int full_rhs(double t, const double *z, double *dz, void *ctx)
{
    (void)t;
    ws__slip_field((const ws__slip_coef *)ctx, z, dz);
    return !(isfinite(dz[0]) && isfinite(dz[1]) && isfinite(dz[2]) && isfinite(dz[3]));
}

typedef struct {
    const ws_normalized *q;
    double phi;   /* the slaved angle at the last accepted point: Newton's start */
    int side;     /* the flange's side of the field (ws__flange_side) */
} layer_ctx;

/* The invariant direction next to phi0 at (x, y): Newton on eq (10), with
 * the flange's Q of the given side. */
static int slaved_angle(const ws_normalized *q, int side, double x, double y, double phi0,
                        double *phi)
{
    double P, Q;
    ws__pq_side(q, side, x, y, &P, &Q);
    const double k = q->kappa * (q->eta - 1.0);
    const double scale = fabs(P) + fabs(Q) + fabs(k);
    double p = phi0;
    for (int it = 0; it < 30; it++) {
        const double c = cos(p), s = sin(p);
        const double h = ws__uphidot_cs(P, Q, k, c, s);
        const double dh = ws__duphidot_cs(P, Q, k, c, s);
        if (fabs(h) <= 4.0 * DBL_EPSILON * scale) break;
        if (dh == 0.0 || !isfinite(dh)) return WS_EDOMAIN;
        double d = -h / dh;
        if (d > 0.3) d = 0.3;
        if (d < -0.3) d = -0.3;
        p += d;
        if (fabs(d) <= 1e-15) break;
        if (it == 29) return WS_EDOMAIN;
    }
    *phi = p;
    return WS_OK;
}

/*
 * The creep angle on the slow manifold next to Sigma, to first order in u:
 * with h(phi) = uphidot*(phi) and R(phi) = lam omega cos^2 + (omega/lam) sin^2,
 * the angular equation u dphi/dt = h(phi) - u R(phi) gives
 *     phi = phi_s + u (d phi_s / dt + R(phi_s)) / h'(phi_s) + O(u^2),
 * where phi_s is the invariant direction (h(phi_s) = 0), whose rate follows
 * from differentiating h(phi_s) = 0 along (dx/dt, dy/dt).  So the slaving
 * error in du/dt is O(u^2), not O(u).
 */
static int layer_angle(const layer_ctx *lc, const double *v, double *phi_star, double *phi)
{
    const ws_normalized *q = lc->q;
    const double u = v[0], x = v[1], y = v[2];
    if (slaved_angle(q, lc->side, x, y, lc->phi, phi_star)) return WS_EDOMAIN;
    double P, Q;
    ws__pq_side(q, lc->side, x, y, &P, &Q);
    const double k = q->kappa * (q->eta - 1.0);
    const double c = cos(*phi_star), s = sin(*phi_star);
    const double dh = ws__duphidot_cs(P, Q, k, c, s);
    const double w2 = q->omega * q->omega;
    const double Ax = q->alpha_x * q->alpha_x - w2;
    /* -dQ/dy, with the flange's slope on its side */
    const double Ay = q->alpha_y * q->alpha_y - w2 + (lc->side ? q->alpha_f * q->alpha_f : 0.0);
    const double wl = q->omega / q->lam, lw = q->lam * q->omega;
    const double xd = u * c - wl * y, yd = u * s + lw * x;
    const double dphi_dt = -(Ax * s * xd - Ay * c * yd) / dh;
    const double R = lw * c * c + wl * s * s;
    *phi = *phi_star + u * (dphi_dt + R) / dh;
    return isfinite(*phi) ? WS_OK : WS_EDOMAIN;
}

static int layer_rhs(double t, const double *v, double *dv, void *ctx)
{
    (void)t;
    const layer_ctx *lc = (const layer_ctx *)ctx;
    const ws_normalized *q = lc->q;
    double phi_star, phi;
    if (layer_angle(lc, v, &phi_star, &phi)) return 1;
    double P, Q;
    ws__pq_side(q, lc->side, v[1], v[2], &P, &Q);
    const double c = cos(phi), s = sin(phi);
    const double wl = q->omega / q->lam, lw = q->lam * q->omega;
    dv[0] = ws__udot_cs(q, P, Q, c, s) + v[0] * c * s * (wl - lw);
    dv[1] = v[0] * c - wl * v[2];
    dv[2] = v[0] * s + lw * v[1];
    return !(isfinite(dv[0]) && isfinite(dv[1]) && isfinite(dv[2]));
}

/* z of the layer state v = (u, x, y) with the slaved angle. */
static void layer_to_z(const layer_ctx *lc, const double *v, double z[4])
{
    double phi_star, phi = lc->phi;
    if (layer_angle(lc, v, &phi_star, &phi)) phi = lc->phi;
    z[0] = v[0] * cos(phi);
    z[1] = v[0] * sin(phi);
    z[2] = v[1];
    z[3] = v[2];
}

/* ---- the simulation ---------------------------------------------------- */

typedef enum { PH_FULL, PH_LAYER, PH_ROLL, PH_DONE, PH_BAND } phase;

typedef struct {
    const ws_normalized *q;
    const ws_sim_options *opt;
    ws_trajectory *tr;
    const double *t_eval;
    size_t n_eval, next_eval;   /* t_eval[next_eval] is the next to emit */
    double t_end;
    double width;               /* the layer width in u */
    int banded;                 /* Radau steps where the field is stiff */
    double band_top;            /* Radau steps below this u (and above the width) */
    double band_rtol, band_atol;   /* the tolerances of the Radau error estimate */
    ws__probe *probe;           /* departures' level crossings, or NULL */
    int flange;                 /* a finite clearance: steps stop on |y| = delta */
    int side;                   /* the flange's side of the trajectory now */
    int section;                /* samples only on the section (opt->section) */
    double sec_from;            /* ... from this time on */
    double g_prev;              /* y' at the end of the last stretch emitted */
} sim;

/* Emit the samples of a stretch [ta, tb] whose state at time t is given by
 * eval(t): the t_eval points in (ta, tb], or without t_eval the end point. */
typedef void (*eval_fn)(const void *src, double t, double z[4]);

/* y' of eq (6) (eq 7 on Sigma, where u_y = 0): the section's function. */
static double lateral_rate(const void *ctx, const double *z)
{
    const ws_normalized *q = (const ws_normalized *)ctx;
    return z[1] + q->lam * q->omega * z[2];
}

/* The section in a stretch: a passage of y' from > 0 to <= 0 between the
 * last stretch's end and tb, located on eval (checked at 16 points). */
static int emit_section(sim *S, eval_fn eval, const void *src, double ta, double tb, int mode)
{
    double z[4];
    eval(src, tb, z);
    const double ga = S->g_prev, gb = lateral_rate(S->q, z);
    S->g_prev = gb;
    if (!(ga > 0.0 && gb <= 0.0) || tb < S->sec_from) return WS_OK;
    double tc = tb;
    if (gb < 0.0) {
        tc = ws__dense_locate(ta, tb - ta, eval, src, lateral_rate, S->q, gb);
        if (!isfinite(tc)) tc = tb;
        eval(src, tc, z);
    }
    return tc < S->sec_from ? WS_OK : ws__push_sample(S->tr, tc, z, mode);
}

/* The section in a rolling stretch from (t, x, y) to tb: the maxima of
 * y = A cos(omega s - theta) (eq 7), s = t' - t, in (t, tb]. */
static int roll_section(sim *S, double t, double x, double y, double tb)
{
    const ws_normalized *q = S->q;
    const double amp = hypot(y, q->lam * x), w = q->omega;
    if (amp > 0.0 && w > 0.0) {
        const double theta = atan2(q->lam * x, y);   /* in (-pi, pi] */
        double k = (theta > 0.0) ? 0.0 : 1.0;
        if (S->sec_from > t)   /* the first maximum not before sec_from */
            k = fmax(k, floor(((S->sec_from - t) * w - theta) / WS_TWO_PI));
        for (;; k += 1.0) {
            const double tk = t + (theta + WS_TWO_PI * k) / w;
            if (!(tk <= tb)) break;
            if (tk < S->sec_from || !(tk > t)) continue;
            double xk = x, yk = y;
            ws_rolling_advance(q, tk - t, &xk, &yk);
            const double z[4] = {0.0, 0.0, xk, yk};
            const int e = ws__push_sample(S->tr, tk, z, WS_MODE_ROLL);
            if (e) return e;
        }
    }
    double xb = x, yb = y;
    ws_rolling_advance(q, tb - t, &xb, &yb);
    S->g_prev = q->lam * q->omega * xb;
    return WS_OK;
}

static int emit(sim *S, eval_fn eval, const void *src, double ta, double tb, int mode)
{
    double z[4];
    if (S->section) return emit_section(S, eval, src, ta, tb, mode);
    if (S->t_eval) {
        while (S->next_eval < S->n_eval && S->t_eval[S->next_eval] <= tb) {
            const double te = S->t_eval[S->next_eval];
            if (te > ta || (te == ta && S->tr->n == 0)) {
                eval(src, te, z);
                const int e = ws__push_sample(S->tr, te, z, mode);
                if (e) return e;
            }
            S->next_eval++;
        }
        return WS_OK;
    }
    eval(src, tb, z);
    return ws__push_sample(S->tr, tb, z, mode);
}

typedef struct { const ws__rk_step *st; } full_src;
static void eval_full(const void *src, double t, double z[4])
{
    ws__rk_dense(((const full_src *)src)->st, t, z);
}

typedef struct { const ws__rk_step *st; const layer_ctx *lc; } layer_src;
static void eval_layer(const void *src, double t, double z[4])
{
    const layer_src *ls = (const layer_src *)src;
    double v[3];
    ws__rk_dense(ls->st, t, v);
    layer_to_z(ls->lc, v, z);
}

/* the layer's dense output with u held at 0 from below (a departure that did
 * not take hold, run_ode_phase) */
static void eval_layer_on_sigma(const void *src, double t, double z[4])
{
    const layer_src *ls = (const layer_src *)src;
    double v[3];
    ws__rk_dense(ls->st, t, v);
    if (!(v[0] > 0.0)) v[0] = 0.0;
    layer_to_z(ls->lc, v, z);
}

typedef struct { const ws_normalized *q; double t0, x0, y0; } roll_src;
static void eval_roll(const void *src, double t, double z[4])
{
    const roll_src *rs = (const roll_src *)src;
    double x = rs->x0, y = rs->y0;
    ws_rolling_advance(rs->q, t - rs->t0, &x, &y);
    z[0] = 0.0;
    z[1] = 0.0;
    z[2] = x;
    z[3] = y;
}

/* A straight stretch z(t) = z0 + (t - t0) dz: the last O(u) of an arrival. */
typedef struct { double t0, z0[4], dz[4]; } lin_src;
static void eval_lin(const void *src, double t, double z[4])
{
    const lin_src *ls = (const lin_src *)src;
    for (int i = 0; i < 4; i++) z[i] = ls->z0[i] + (t - ls->t0) * ls->dz[i];
}

/* What a level is measured on, in the dense output of a step: u of the FULL
 * state z or of the LAYER state (u, x, y). */
enum { GAP_FULL = 0, GAP_LAYER = 1 };

/* The level function on the dense output of a step: u - level. */
static double level_gap(const ws__rk_step *st, int kind, double t, double level)
{
    double y[WS_RK_NMAX];
    ws__rk_dense(st, t, y);
    return (kind == GAP_LAYER ? y[0] : ws__norm2(y[0], y[1])) - level;
}

/* A root of level_gap in [ta, tb], where it changes sign (Illinois). */
static double locate(const ws__rk_step *st, int kind, double level, double ta,
                     double ga, double tb, double gb)
{
    int side = 0;
    for (int it = 0; it < 200; it++) {
        double tm = (ga * tb - gb * ta) / (ga - gb);
        /* the secant point rounds onto an end when the root lies within an
         * ulp or so of it in a long bracket (an arrival at the start of a
         * long layer step): bisect then, never stop with the far end */
        if (!(tm > ta && tm < tb)) tm = ta + 0.5 * (tb - ta);
        if (!(tm > ta && tm < tb)) break;
        const double gm = level_gap(st, kind, tm, level);
        if (gm == 0.0) return tm;
        ws__illinois(tm, gm, &ta, &ga, &tb, &gb, &side);
        if (tb - ta <= 4.0 * DBL_EPSILON * fmax(fabs(ta), fabs(tb))) break;
    }
    /* the end at or past the crossing */
    return (gb <= 0.0) == (level_gap(st, kind, tb, level) <= 0.0) ? tb : ta;
}

/* The first time in the step at which u crosses `level` in direction
 * `down` (checking the end and three interior points of the dense output),
 * or a value > the step end if none. */
static double first_crossing(const ws__rk_step *st, int kind, double level, int down)
{
    const double ts[4] = {st->t + 0.25 * st->h, st->t + 0.5 * st->h, st->t + 0.75 * st->h,
                          st->t + st->h};
    double ta = st->t, ga = level_gap(st, kind, ta, level);
    for (int i = 0; i < 4; i++) {
        const double g = level_gap(st, kind, ts[i], level);
        const int crossed = down ? (ga > 0.0 && g <= 0.0) : (ga < 0.0 && g >= 0.0);
        if (crossed) return locate(st, kind, level, ta, ga, ts[i], g);
        ta = ts[i];
        ga = g;
    }
    return INFINITY;
}

/* Arm the probe at a departure from Sigma (after event `event`, or -1). */
static void probe_arm(sim *S, long event)
{
    if (S->probe) {
        S->probe->armed = 1;
        S->probe->armed_event = event;
    }
}

/* The first time in [st->t, tb] at which u passes the probe's level upwards
 * in an armed departure: record the state there (on the dense output). */
static void probe_step(sim *S, const ws__rk_step *st, int kind, eval_fn ev,
                       const void *src, double tb)
{
    ws__probe *P = S->probe;
    if (!P || !P->armed) return;
    const double tp = first_crossing(st, kind, P->level, 0);
    if (!(tp <= tb)) return;
    if (P->n < P->cap) {
        P->t[P->n] = tp;
        ev(src, tp, P->z + 4 * P->n);
        P->event[P->n] = P->armed_event;
        P->n++;
    }
    P->armed = 0;
}

static void rk_dense_fn(const void *src, double t, double *out)
{
    ws__rk_dense((const ws__rk_step *)src, t, out);
}

/* A step ended on the flange's surface at t (x, y, creep angle phi): the
 * event, and the side the trajectory goes on with; y is set on the surface. */
static int flange_event(sim *S, double t, double x, double *y, double phi)
{
    if (S->tr->ne >= S->opt->max_events) return WS_EMAXEVENTS;   /* the side unchanged */
    const int kind = ws__flange_cross(&S->side, y, S->q->delta);
    return ws__push_event(S->tr, S->opt->max_events, t, kind, x, *y, phi);
}

/* The run stops with status at (t, z); with z NULL, where a lost sample
 * said (push_sample), else at t with the state of a sample kept at t (zeros
 * where there is none). */
static int fail(sim *S, int status, double t, const double z[4])
{
    ws_trajectory *tr = S->tr;
    tr->status = status;
    if (z) {
        tr->fail_t = t;
        memcpy(tr->fail_z, z, 4 * sizeof(double));
    } else if (!tr->fail_set) {
        tr->fail_t = t;
        if (tr->n > 0 && tr->t[tr->n - 1] == t)
            memcpy(tr->fail_z, tr->z + 4 * (tr->n - 1), 4 * sizeof(double));
    }
    return status;
}

/* fail() on Sigma at (x, y): the creep velocity is 0 there */
static int fail_on_sigma(sim *S, int status, double t, double x, double y)
{
    const double z[4] = {0.0, 0.0, x, y};
    return fail(S, status, t, z);
}

/* Advance one phase of the ODE kind (FULL or LAYER) from time *t, state y
 * (4 or 3 components).  Returns the status; *next and y tell what follows. */
typedef struct {
    phase next;
    double t;
    double y[WS_RK_NMAX];   /* the state at the phase's end */
    int event;              /* 0, or the WS_EVENT_* that ends the phase */
    double h;               /* the step size to go on with (PH_BAND, PH_FULL) */
} phase_end;

/* The stiff eigenvalue of eq (6) at z, in modulus: the friction term's
 * Jacobian -(kappa/u) diag(eta, 1) (I - e e^T), e = (c, s), has the
 * eigenvalues 0 and -(kappa/u) (eta s^2 + c^2). */
static double friction_rate(const ws_normalized *q, const double *z)
{
    const double u = ws__norm2(z[0], z[1]);
    const double c = z[0] / u, s = z[1] / u;
    return q->kappa * (q->eta * s * s + c * c) / u;
}

/* Whether the events and samples of an accepted slip step need its dense
 * output (always true for Dormand-Prince 5(4), whose dense output comes with
 * the step): a t_eval sample or an armed probe in it, or u coming near the
 * layer's entry level on the cubic Hermite screen (at the ends and three
 * interior points, u below 4 entry levels or a quarter of its smaller end). */
static int step_needs_dense(const sim *S, const ws__rk_step *st, double level, double tb)
{
    if (st->dense_ready || S->section) return 1;
    if (S->t_eval && S->next_eval < S->n_eval && S->t_eval[S->next_eval] <= tb) return 1;
    if (S->probe && S->probe->armed) return 1;
    const double ue = fmin(ws__norm2(st->y0[0], st->y0[1]), ws__norm2(st->y1[0], st->y1[1]));
    const double u_floor = fmax(4.0 * level, 0.25 * ue);
    if (ue < u_floor) return 1;
    for (int i = 1; i < 4; i++) {
        double z[WS_RK_NMAX];
        ws__rk_dense(st, st->t + 0.25 * i * st->h, z);
        if (ws__norm2(z[0], z[1]) < u_floor) return 1;
    }
    return 0;
}

static double departure_direction(const ws_normalized *q, double x, double y);

/* A slipping step of run_ode_phase ended on the flange's surface |y| = delta
 * at t: the event, the other side's field (for the phase's coefficients sc
 * and the layer's lc), and the field's value k1 there. */
static int cross_surface(sim *S, int is_layer, layer_ctx *lc, ws__slip_coef *sc,
                         ws__rhs_fn f, void *ctx, double t, double *y, int iy, double *k1)
{
    const double phi = is_layer ? lc->phi : atan2(y[1], y[0]);
    const int fe = flange_event(S, t, y[iy - 1], &y[iy], phi);
    if (fe) {
        double zf[4];
        if (is_layer) layer_to_z(lc, y, zf); else memcpy(zf, y, sizeof zf);
        return fail(S, fe, t, fe == WS_ENOMEM ? NULL : zf);
    }
    sc->side = S->side;
    if (is_layer) lc->side = S->side;
    if (f(t, y, k1, ctx)) {
        double zf[4];
        if (is_layer) layer_to_z(lc, y, zf); else memcpy(zf, y, sizeof zf);
        return fail(S, WS_EDOMAIN, t, zf);
    }
    return WS_OK;
}

/* the lowest level of u, relative to the layer's width, that a slip phase
 * integrates down to before it counts as on Sigma (see the main loop) */
#define WS_SNAP 1e-2

static int run_ode_phase(sim *S, int is_layer, double t, const double *y0,
                         layer_ctx *lc, double enter_level, int departing,
                         double h0, phase_end *pe)
{
    const ws_sim_options *opt = S->opt;
    const int n = is_layer ? 3 : 4;
    ws__rhs_fn f = is_layer ? layer_rhs : full_rhs;
    /* the slipping field's constants once for the phase (full_rhs) */
    ws__slip_coef sc = ws__make_slip_coef(S->q);
    sc.side = S->side;
    if (is_layer) lc->side = S->side;
    void *ctx = is_layer ? (void *)lc : (void *)&sc;
    double y[WS_RK_NMAX], k1[WS_RK_NMAX], err;
    /* a step taken again to end on the flange's surface at t_pend, and the
     * step size to go on with after it */
    int pending = 0;
    double t_pend = 0.0, h_after = 0.0;
    const int iy = is_layer ? 2 : 3;   /* the lateral position y in the state */
    ws__rk_step st;
    double zf[4];
    memcpy(y, y0, (size_t)n * sizeof(double));
    if (f(t, y, k1, ctx)) {
        if (is_layer) layer_to_z(lc, y, zf); else memcpy(zf, y, sizeof zf);
        return fail(S, WS_EDOMAIN, t, zf);
    }
    double h = (h0 > 0.0) ? h0
                          : ws__rk_initial_h(f, ctx, n, t, y, k1, opt->rtol, opt->atol, S->t_end - t);
    /* hand over to the Radau band where the step is held by stability */
    const int band_ok = !is_layer && S->banded && ws__norm2(y[0], y[1]) >= S->width;
    /* the 8(5,3) pair above the band at tight tolerances */
    const int order = (band_ok && opt->rtol <= WS_DP8_RTOL) ? 8 : 5;
    const double to_band = (order == 8) ? WS_TO_BAND8 : WS_TO_BAND;
    int seen_positive = !departing;   /* u > 0 seen at a step end in this phase */
    for (;;) {
        if (t >= S->t_end) {
            pe->next = PH_DONE;
            pe->t = t;
            memcpy(pe->y, y, (size_t)n * sizeof(double));
            pe->event = 0;
            return WS_OK;
        }
        if (pending) h = t_pend - t;
        if (pending && !(h > 16.0 * DBL_EPSILON * fmax(fabs(t), 1.0))) {
            /* the surface within rounding of t (a start a few ulps from it):
             * crossed here, without a step */
            pending = 0;
            const int rc_side = cross_surface(S, is_layer, lc, &sc, f, ctx, t, y, iy, k1);
            if (rc_side != WS_OK) return rc_side;
            h = h_after;
            continue;
        }
        if (h > S->t_end - t) h = S->t_end - t;
        /* a step to t_end is taken however short (t_end a few ulps after an
         * event, or a tiny t_end); only a step shrunk by the error control
         * below the rounding of t is an underflow */
        if (h < S->t_end - t && !(h > 16.0 * DBL_EPSILON * fmax(fabs(t), 1.0))) {
            if (is_layer) layer_to_z(lc, y, zf); else memcpy(zf, y, sizeof zf);
            return fail(S, WS_ESTEP, t, zf);
        }
        if (++S->tr->steps > opt->max_steps) {
            if (is_layer) layer_to_z(lc, y, zf); else memcpy(zf, y, sizeof zf);
            return fail(S, WS_EMAXSTEPS, t, zf);
        }
        if (ws__interrupted(&opt->interrupt, S->tr->steps, 255)) {
            if (is_layer) layer_to_z(lc, y, zf); else memcpy(zf, y, sizeof zf);
            return fail(S, WS_EINTR, t, zf);
        }
        const int rc = (order == 8)
                           ? ws__dop853_try(f, ctx, n, t, y, k1, h, opt->rtol, opt->atol, &st, &err)
                           : ws__dopri5_try(f, ctx, n, t, y, k1, h, opt->rtol, opt->atol, &st, &err);
        S->tr->nfev += (order == 8) ? 12 : 6;
        if (rc != WS_OK || err > 1.0) {
            h = (rc != WS_OK) ? 0.25 * h : ws__rk_next_h(h, err, st.order);
            pending = 0;
            continue;
        }
        /* A step whose creep velocity turns by more than 90 degrees close to
         * Sigma may have passed through it between the samples: retry it
         * shorter, so that the approach to u = 0 is resolved. */
        if (!is_layer && y[0] * st.y1[0] + y[1] * st.y1[1] < 0.0 &&
            fmin(ws__norm2(y[0], y[1]), ws__norm2(st.y1[0], st.y1[1])) < 1e3 * S->width) {
            h *= 0.25;
            pending = 0;
            continue;
        }
        /* the dense output where it is used (3 evaluations for the 8(5,3)
         * pair); a step whose extra stages cannot be evaluated is retried */
        /* a step that may leave the flange's side needs its dense output too */
        const int alarm = S->flange && !pending &&
                          ws__flange_alarm(S->side, S->q->delta, h, y[iy], k1[iy], st.y1[iy],
                                           st.k[st.kf][iy]);
        if ((alarm || step_needs_dense(S, &st, enter_level, t + h)) &&
            ws__rk_prepare_dense(f, ctx, &st, &S->tr->nfev) != WS_OK) {
            h *= 0.5;
            pending = 0;
            continue;
        }
        const double t_flange = alarm ? ws__flange_locate(S->side, S->q->delta, t, h, rk_dense_fn,
                                                          &st, iy, st.y1[iy])
                                      : INFINITY;
        /* accepted: look for the events of the phase inside the step */
        double te = INFINITY, level = 0.0;
        int kind = 0;
        if (!is_layer) {
            /* a step left without its dense output has no crossing */
            if (st.dense_ready) te = first_crossing(&st, 0, enter_level, 1);
            level = enter_level;
        } else {
            const double t_exit = first_crossing(&st, 1, 2.0 * S->width, 0);
            const double t_zero = seen_positive ? first_crossing(&st, 1, 0.0, 1) : INFINITY;
            if (t_zero <= t_exit) {
                te = t_zero;
                kind = -1;   /* reached Sigma: STICK or CROSS, decided below */
            } else {
                te = t_exit;
                level = 2.0 * S->width;
            }
        }
        /* the flange's surface before the phase's events: the step again,
         * ending on the surface */
        if (t_flange <= t + h && t_flange < te) {
            pending = 1;
            t_pend = t_flange;
            h_after = ws__rk_next_h(h, err, st.order);
            continue;
        }
        const layer_src ls = {&st, lc};
        const full_src fs = {&st};
        const void *src = is_layer ? (const void *)&ls : (const void *)&fs;
        eval_fn ev = is_layer ? eval_layer : eval_full;
        /* A departure from a point of (12) starts with udot = 0 (mu_r = 0 on
         * the ellipse); where the rolling orbit only just leaves (12) (it
         * grazes it) u need not grow at all.  u is held at 0 then (|u| cannot
         * be negative): the phase goes on from the step's end with u = 0 along
         * the repelling direction there, and ends on Sigma (a STICK, below)
         * once the point is inside (12) again. */
        if (is_layer && departing && !seen_positive && !(st.y1[0] > 0.0) && te > t + h &&
            !pending) {
            const double tb = (h >= S->t_end - t) ? S->t_end : t + h;
            memcpy(y, st.y1, (size_t)n * sizeof(double));
            y[0] = 0.0;
            /* the samples of the step: its (x, y) with u held at 0, still slipping */
            const layer_src lz = {&st, lc};
            int e = emit(S, eval_layer_on_sigma, &lz, t, tb, WS_MODE_SLIP);
            if (e) return fail(S, e, tb, NULL);
            probe_step(S, &st, is_layer, ev, src, tb);
            t = tb;
            if (t < S->t_end && ws_slip_function(S->q, y[1], y[2]) < 0.0) {
                memcpy(pe->y, y, (size_t)n * sizeof(double));
                pe->t = t;
                pe->next = PH_ROLL;
                pe->event = -1;
                return WS_OK;
            }
            lc->phi = departure_direction(S->q, y[1], y[2]);
            if (f(t, y, k1, ctx)) {
                layer_to_z(lc, y, zf);
                return fail(S, WS_EDOMAIN, t, zf);
            }
            h = ws__rk_next_h(h, err, st.order);
            continue;
        }
        probe_step(S, &st, is_layer, ev, src, te <= t + h ? te : t + h);
        if (te <= t + h) {
            pending = 0;
            int e = emit(S, ev, src, t, te, WS_MODE_SLIP);
            if (e) return fail(S, e, te, NULL);
            ws__rk_dense(&st, te, pe->y);
            if (is_layer && kind == -1) pe->y[0] = 0.0;
            if (is_layer && kind != -1) pe->y[0] = level;
            pe->t = te;
            pe->next = is_layer ? (kind == -1 ? PH_ROLL : PH_FULL) : PH_LAYER;
            pe->event = kind;
            if (is_layer) {
                double phi;
                if (slaved_angle(lc->q, lc->side, pe->y[1], pe->y[2], lc->phi, &phi) == WS_OK)
                    lc->phi = phi;
            }
            return WS_OK;
        }
        /* the step that reaches t_end ends at t_end exactly: t + (t_end - t)
         * need not round to t_end (found by fuzzing) */
        const double tb = pending ? t_pend : (h >= S->t_end - t) ? S->t_end : t + h;
        int e = emit(S, ev, src, t, tb, WS_MODE_SLIP);
        if (e) return fail(S, e, tb, NULL);
        t = tb;
        memcpy(y, st.y1, (size_t)n * sizeof(double));
        memcpy(k1, st.k[st.kf], (size_t)n * sizeof(double));
        if (pending) {   /* on the flange's surface: the other side's field from here */
            pending = 0;
            const int rc_side = cross_surface(S, is_layer, lc, &sc, f, ctx, t, y, iy, k1);
            if (rc_side != WS_OK) return rc_side;
            h = fmax(h_after, ws__rk_next_h(h, err, st.order));
            if (is_layer) {
                double phi_s;
                if (slaved_angle(lc->q, lc->side, y[1], y[2], lc->phi, &phi_s) == WS_OK)
                    lc->phi = phi_s;
                if (y[0] > 0.0) seen_positive = 1;
            }
            continue;
        }
        if (is_layer) {
            double phi;
            if (slaved_angle(lc->q, lc->side, y[1], y[2], lc->phi, &phi) == WS_OK) lc->phi = phi;
            if (y[0] > 0.0) seen_positive = 1;
        }
        h = ws__rk_next_h(h, err, st.order);
        if (band_ok && t < S->t_end && ws__norm2(y[0], y[1]) >= S->width &&
            (ws__norm2(y[0], y[1]) < S->band_top || h * friction_rate(S->q, y) > to_band)) {
            pe->next = PH_BAND;
            pe->t = t;
            memcpy(pe->y, y, 4 * sizeof(double));
            pe->event = 0;
            pe->h = h;
            return WS_OK;
        }
    }
}

/* ---- the stiff band next to Sigma --------------------------------------- */

/* The Jacobian of eq (6) at z (u > 0), row-major; the friction term's
 * d(u/|u|)/du = (I - u u^T / |u|^2) / |u| is what makes it stiff near Sigma. */
static int slip_jacobian(const ws__slip_coef *cf, const double *z, double jac[16])
{
    const double r = ws__norm2(z[0], z[1]);
    if (!(r > 0.0) || !isfinite(r)) return 1;
    const double c = z[0] / r, s = z[1] / r, k = cf->k, ek = cf->ek;
    const double wl = cf->wl, lw = cf->lw;
    const double j[16] = {
        -ek * s * s / r, wl + ek * c * s / r, cf->ax, 0.0,
        -lw + k * c * s / r, -k * c * c / r, 0.0, cf->ay,
        1.0, 0.0, 0.0, -wl,
        0.0, 1.0, lw, 0.0};
    memcpy(jac, j, sizeof j);
    /* the flange's slope, one-sided: that of the field's side */
    if (ws__side_at(cf->side, z[3], cf->delta)) jac[7] -= cf->af2;
    return 0;
}

/* One accepted Radau step of the band, with what is needed to step again
 * from its start to a time inside it. */
typedef struct {
    sim *S;
    const ws__radau_step *st;
    void *ctx;
    const double *f0, *J;   /* the field and its Jacobian at the step's start */
} band_src;

/* A Radau step from the start of bs's step to time t_b (<= its end). */
static int band_restep(const band_src *bs, double tb, double z[4])
{
    const ws__radau_step *st = bs->st;
    /* the step's end (a step landed on a sample ends at it to rounding) */
    if (tb >= st->t + st->h || st->t + st->h - tb <= 4.0 * DBL_EPSILON * fabs(tb)) {
        memcpy(z, st->y1, 4 * sizeof(double));
        return WS_OK;
    }
    ws__radau_step tr;
    double err;
    bs->S->tr->steps++;
    if (tb > st->t &&
        ws__radau_try(full_rhs, bs->ctx, 4, st->t, st->y0, bs->f0, bs->J, st, tb - st->t,
                      bs->S->band_rtol, bs->S->band_atol, &tr, &err, &bs->S->tr->nfev) == WS_OK) {
        memcpy(z, tr.y1, 4 * sizeof(double));
        return WS_OK;
    }
    ws__radau_dense(st, tb, z);   /* cubic; only if the shorter step fails */
    return WS__ECONV;
}

static void eval_band(const void *src, double t, double z[4])
{
    (void)band_restep((const band_src *)src, t, z);
}

/* The first time in the step at which u crosses `level` upwards on the
 * collocation polynomial (four points checked), then made exact by Newton's
 * method on the length of a step from the step's start; or INFINITY. */
static double band_crossing(const band_src *bs, double level, double z[4])
{
    const ws__radau_step *st = bs->st;
    double v[WS_RADAU_NMAX];
    double ta = st->t, ga = ws__norm2(st->y0[0], st->y0[1]) - level;
    for (int k = 1; k <= 4; k++) {
        const double tb = st->t + 0.25 * k * st->h;
        ws__radau_dense(st, tb, v);
        const double gb = (k == 4 ? ws__norm2(st->y1[0], st->y1[1]) : ws__norm2(v[0], v[1])) - level;
        if (ga < 0.0 && gb >= 0.0) {
            double tm = ta + (tb - ta) * ga / (ga - gb);
            for (int it = 0; it < 8; it++) {
                double d[4];
                (void)band_restep(bs, tm, z);
                const double u = ws__norm2(z[0], z[1]);
                if (full_rhs(tm, z, d, bs->ctx) || !(u > 0.0)) break;
                const double udot = (z[0] * d[0] + z[1] * d[1]) / u;
                if (!(udot > 0.0)) break;
                const double dt = (level - u) / udot;
                tm += dt;
                if (!(tm > st->t && tm <= st->t + st->h)) {
                    tm = fmin(fmax(tm, st->t), st->t + st->h);
                    break;
                }
                if (fabs(dt) <= 4.0 * DBL_EPSILON * fabs(tm)) break;
            }
            (void)band_restep(bs, tm, z);   /* the state at the final tm */
            return tm;
        }
        ta = tb;
        ga = gb;
    }
    return INFINITY;
}

static void radau_dense_fn(const void *src, double t, double *out)
{
    ws__radau_dense((const ws__radau_step *)src, t, out);
}

/* Whether a Radau step may leave the flange's side: y at its end or on the
 * collocation polynomial at 7 interior points past the surface. */
static int band_leaves_side(const sim *S, const ws__radau_step *st)
{
    if (ws__flange_gap(S->side, S->q->delta, st->y1[3]) < 0.0) return 1;
    for (int i = 1; i < 8; i++) {
        double v[WS_RADAU_NMAX];
        ws__radau_dense(st, st->t + st->h * i / 8.0, v);
        if (ws__flange_gap(S->side, S->q->delta, v[3]) < 0.0) return 1;
    }
    return 0;
}

/* Slipping in the band next to Sigma from (t, z), starting with step h0
 * (0: estimate one), by Radau IIA steps (L-stable: the angular time scale
 * u/kappa, which holds an explicit method to steps of that size, does not
 * limit them), until u at a step's end is below down_level (next PH_LAYER,
 * as the FULL phase ends there) or above twice the band's top with the
 * field no longer stiff at the step size (next PH_FULL), or t reaches t_end.  The band
 * holds no event of the model, so phases change at step ends; the samples
 * of t_eval and the probe's level are landed on by steps from a step's
 * start. */
static int run_band_phase(sim *S, double t, const double z0[4], double down_level,
                          double h0, phase_end *pe)
{
    const ws_sim_options *opt = S->opt;
    const int n = 4;
    ws__slip_coef sc = ws__make_slip_coef(S->q);
    sc.side = S->side;
    void *ctx = (void *)&sc;
    double z[4], f0[4], J[16], err;
    memcpy(z, z0, sizeof z);
    ws__radau_step st, prev;
    int have_prev = 0;
    /* a step taken again to end on the flange's surface (as in run_ode_phase) */
    int pending = 0;
    double t_pend = 0.0, h_after = 0.0;
    if (full_rhs(t, z, f0, ctx) || slip_jacobian(&sc, z, J)) return fail(S, WS_EDOMAIN, t, z0);
    double h = (h0 > 0.0) ? h0
                          : ws__rk_initial_h(full_rhs, ctx, n, t, z, f0, opt->rtol, opt->atol,
                                             S->t_end - t);
    for (;;) {
        if (t >= S->t_end) {
            pe->next = PH_DONE;
            pe->t = t;
            memcpy(pe->y, z, sizeof z);
            pe->event = 0;
            return WS_OK;
        }
        if (pending) h = t_pend - t;
        if (pending && !(h > 16.0 * DBL_EPSILON * fabs(t) && h > 0.0)) {
            /* the surface within rounding of t: crossed here, without a step */
            pending = 0;
            const int fe = flange_event(S, t, z[2], &z[3], atan2(z[1], z[0]));
            if (fe) return fail(S, fe, t, fe == WS_ENOMEM ? NULL : z);
            sc.side = S->side;
            have_prev = 0;
            if (full_rhs(t, z, f0, ctx) || slip_jacobian(&sc, z, J)) return fail(S, WS_EDOMAIN, t, z);
            h = h_after;
            continue;
        }
        if (h > S->t_end - t) h = S->t_end - t;
        /* a step that would pass a t_eval sample ends on it (unless that is
         * within a hundredth of the step): a sample inside a step would cost
         * a second Radau step from its start */
        double t_land = INFINITY;
        const double h_proposed = pending ? h_after : h;
        if (S->t_eval && S->next_eval < S->n_eval) {
            const double ts = S->t_eval[S->next_eval];
            if (ts > t + 0.01 * h && ts < t + h) {
                h = ts - t;
                t_land = ts;
                pending = 0;
            }
        }
        /* relative to t alone: the ratio rule below may ask for steps far
         * below 1e-16 at t ~ 0 when t_end itself is that short */
        if (h < S->t_end - t && !(h > 16.0 * DBL_EPSILON * fabs(t) && h > 0.0))
            return fail(S, WS_ESTEP, t, z);
        if (++S->tr->steps > opt->max_steps) return fail(S, WS_EMAXSTEPS, t, z);
        if (ws__interrupted(&opt->interrupt, S->tr->steps, 255)) return fail(S, WS_EINTR, t, z);
        const int rc = ws__radau_try(full_rhs, ctx, n, t, z, f0, J, have_prev ? &prev : NULL, h,
                                     S->band_rtol, S->band_atol, &st, &err, &S->tr->nfev);
        if (rc != WS_OK || err > 1.0) {
            h = (rc != WS_OK) ? 0.5 * h : ws__radau_next_h(h, err);
            pending = 0;
            continue;
        }
        /* the error estimate is filtered through the Jacobian at the step's
         * start; where u, and with it the stiffness kappa/u, changes by a
         * large factor within the step it can no longer be trusted */
        {
            const double ratio = ws__norm2(st.y1[0], st.y1[1]) / ws__norm2(z[0], z[1]);
            if (!(ratio <= WS_BAND_RATIO && ratio >= 1.0 / WS_BAND_RATIO)) {
                h *= 0.5;
                pending = 0;
                continue;
            }
        }
        /* the flange's surface, on the collocation polynomial: the step
         * again, ending there */
        if (S->flange && !pending && band_leaves_side(S, &st)) {
            const double tf = ws__flange_locate(S->side, S->q->delta, t, h, radau_dense_fn, &st,
                                                3, st.y1[3]);
            if (tf <= t + h) {
                pending = 1;
                t_pend = tf;
                h_after = ws__radau_next_h(h, err);
                continue;
            }
        }
        const band_src bs = {S, &st, ctx, f0, J};
        const double tb = pending ? t_pend
                          : (h >= S->t_end - t) ? S->t_end : (h == t_land - t) ? t_land : t + h;
        if (S->probe && S->probe->armed && S->probe->n < S->probe->cap) {
            ws__probe *P = S->probe;
            double zp[4];
            const double tp = band_crossing(&bs, P->level, zp);
            if (tp <= tb) {
                P->t[P->n] = tp;
                memcpy(P->z + 4 * P->n, zp, sizeof zp);
                P->event[P->n] = P->armed_event;
                P->n++;
                P->armed = 0;
            }
        }
        int e = emit(S, eval_band, &bs, t, tb, WS_MODE_SLIP);
        if (e) return fail(S, e, tb, NULL);
        t = tb;
        memcpy(z, st.y1, sizeof z);
        prev = st;
        have_prev = 1;
        const double u = ws__norm2(z[0], z[1]);
        /* after a step cut short for a sample or the flange, the step proposed before */
        h = (tb == t_land || pending) ? fmax(ws__radau_next_h(h, err), h_proposed)
                                      : ws__radau_next_h(h, err);
        if (pending) {   /* on the flange's surface: the other side's field from here */
            pending = 0;
            const int fe = flange_event(S, t, z[2], &z[3], atan2(z[1], z[0]));
            if (fe) return fail(S, fe, t, fe == WS_ENOMEM ? NULL : z);
            sc.side = S->side;
        }
        if (t < S->t_end && (u < down_level || (u > 2.0 * S->band_top &&
                                                h * friction_rate(S->q, z) < WS_TO_DOPRI))) {
            memcpy(pe->y, z, sizeof z);
            pe->t = t;
            pe->next = (u < down_level) ? PH_LAYER : PH_FULL;
            pe->event = 0;
            pe->h = h;
            return WS_OK;
        }
        if (full_rhs(t, z, f0, ctx) || slip_jacobian(&sc, z, J)) return fail(S, WS_EDOMAIN, t, z);
    }
}

/* Slipping (the FULL phase of the main loop) from (t, z): eq (6) in z by
 * Dormand-Prince steps above the band's top and below the layer width, by
 * Radau steps in the band between them (and where Dormand-Prince is held by
 * stability), until u falls to enter_level
 * (next PH_LAYER) or t reaches t_end. */
static int run_slip_phase(sim *S, double t, const double *y0, layer_ctx *lc,
                          double enter_level, int stiff, phase_end *pe)
{
    double z[4], h = 0.0;
    memcpy(z, y0, sizeof z);
    for (;;) {
        const double u = ws__norm2(z[0], z[1]);
        int rc;
        if (S->banded && (stiff || (u < S->band_top)) && u >= S->width) {
            rc = run_band_phase(S, t, z, fmax(enter_level, S->width), h, pe);
            if (rc != WS_OK || pe->next == PH_DONE) return rc;
            if (pe->next == PH_LAYER && ws__norm2(pe->y[0], pe->y[1]) <= enter_level) return rc;
            stiff = 0;
        } else {
            rc = run_ode_phase(S, 0, t, z, lc, enter_level, 0, h, pe);
            if (rc != WS_OK || pe->next != PH_BAND) return rc;
            stiff = 1;
        }
        t = pe->t;
        h = pe->h;
        memcpy(z, pe->y, sizeof z);
    }
}

/* The invariant direction nearest to phi at (x, y) (on arrival), and
 * whether it is stable for the angle. */
static double nearest_direction(const ws_normalized *q, double x, double y, double phi,
                                int *stable)
{
    ws_directions d;
    (void)ws_limit_directions(q, x, y, &d);
    double best = phi, dist = INFINITY;
    *stable = 0;
    for (int i = 0; i < d.count; i++) {
        double a = fabs(fmod(d.phi[i] - phi, WS_TWO_PI));
        if (a > 0.5 * WS_TWO_PI) a = WS_TWO_PI - a;
        if (a < dist) {
            dist = a;
            best = d.phi[i];
            *stable = d.dphi[i] < 0.0;
        }
    }
    return best;
}

/* The departing direction at a point on or outside (12): the repelling one;
 * on the ellipse itself f_r = (P/(kappa eta), Q/kappa), docs/model.md section 4. */
static double departure_direction(const ws_normalized *q, double x, double y)
{
    const double phi = ws_repelling_direction(q, x, y);
    if (isfinite(phi)) return phi;
    double P, Q;
    ws__pq(q, x, y, &P, &Q);
    return atan2(Q / q->kappa, P / (q->kappa * q->eta));
}

/* The flange's events of a rolling phase from (t0, x0, y0) up to (not
 * including) tb: where the orbit (8) of level A = |(lam x, y)| > delta
 * passes y = +-delta, in closed form (y = A sin th, th advancing at omega);
 * their creep angle is NaN (u = 0). */
static int roll_flange_events(sim *S, double t0, double x0, double y0, double tb)
{
    const ws_normalized *q = S->q;
    const double X0 = q->lam * x0, A = ws__norm2(X0, y0);
    if (!(A > q->delta) || !(q->omega > 0.0)) return WS_OK;
    const double ta = asin(q->delta / A), th0 = atan2(y0, X0);
    /* the four points of a revolution, by their angle after th0 */
    double d[4];
    const double th[4] = {ta, 0.5 * WS_TWO_PI - ta, 0.5 * WS_TWO_PI + ta, WS_TWO_PI - ta};
    for (int k = 0; k < 4; k++) {
        d[k] = fmod(th[k] - th0, WS_TWO_PI);
        if (d[k] < 0.0) d[k] += WS_TWO_PI;
    }
    if (fabs(y0) == q->delta) {
        /* a start on the surface: the point of the four nearest th0 is the
         * start itself (its angle differs from th0 by rounding only), met
         * again a whole revolution later */
        int k0 = 0;
        for (int k = 1; k < 4; k++)
            if (fmin(d[k], WS_TWO_PI - d[k]) < fmin(d[k0], WS_TWO_PI - d[k0])) k0 = k;
        d[k0] = 0.0;
    }
    for (int i = 1; i < 4; i++)   /* ascending */
        for (int j = i; j > 0 && d[j] < d[j - 1]; j--) {
            const double tmp = d[j];
            d[j] = d[j - 1];
            d[j - 1] = tmp;
        }
    const double period = WS_TWO_PI / q->omega;
    for (double rev = 0.0;; rev += 1.0) {
        for (int k = 0; k < 4; k++) {
            if (d[k] == 0.0 && rev == 0.0) continue;   /* the start on the surface */
            const double te = t0 + d[k] / q->omega + rev * period;
            if (!(te < tb)) return WS_OK;
            double x = x0, y = y0;
            ws_rolling_advance(q, te - t0, &x, &y);
            const int fe = flange_event(S, te, x, &y, (double)NAN);
            if (fe) return fe;
        }
    }
}

int ws_simulate(const ws_normalized *q, const double z0[4], double t_end,
                const double *t_eval, size_t n_eval, const ws_sim_options *opt,
                ws_trajectory *tr)
{
    return ws__simulate_probed(q, z0, t_end, t_eval, n_eval, opt, tr, NULL);
}

int ws__simulate_probed(const ws_normalized *q, const double z0[4], double t_end,
                        const double *t_eval, size_t n_eval, const ws_sim_options *opt,
                        ws_trajectory *tr, ws__probe *probe)
{
    ws_trajectory_init(tr);
    tr->max_n = t_eval ? SIZE_MAX : opt->max_samples;   /* with t_eval: n_eval at most */
    if (ws_normalized_check(q, NULL) != WS_OK) return tr->status = WS_EPARAM;
    if (!(isfinite(t_end) && t_end >= 0.0) || !(opt->rtol > 0.0) || !(opt->atol > 0.0) ||
        !(opt->layer > 0.0) || !(isfinite(z0[0]) && isfinite(z0[1]) && isfinite(z0[2]) &&
                                 isfinite(z0[3])) ||
        (opt->section && (t_eval || !(opt->section_from >= 0.0 && opt->section_from <= t_end))))
        return tr->status = WS_EARG;
    if (t_eval) {
        /* the samples must be finite, ascending and within [0, t_end] */
        for (size_t i = 0; i < n_eval; i++) {
            if (!(t_eval[i] >= 0.0 && t_eval[i] <= t_end) || (i > 0 && t_eval[i] < t_eval[i - 1]))
                return tr->status = WS_EARG;
        }
    }
    sim S = {q,   opt, tr,  t_eval, t_eval ? n_eval : 0, 0, t_end, 0.0, opt->band != 0, 0.0,
             0.0, 0.0, probe, isfinite(q->delta), 0, opt->section != 0, opt->section_from,
             z0[1] + q->lam * q->omega * z0[2]};
    /* the layer's velocity scale kappa / rate; the rate is at least 1/t_end
     * so that degenerate parameters (all frequencies ~ 0) keep it sane */
    S.width = ws_layer_width(q, t_end, opt->layer);
    S.band_rtol = pow(opt->rtol, WS_BAND_EXP);
    S.band_atol = S.band_rtol * (opt->atol / opt->rtol);
    S.band_top = ws_layer_width(q, t_end, WS_BAND_TOP);

    double t = 0.0, x = z0[2], y = z0[3];
    const double u0 = ws__norm2(z0[0], z0[1]);
    /* the flange's side; on the surface, the one dy/dt points into */
    S.side = ws__flange_start_side(y, z0[1] + q->lam * q->omega * x, q->delta);
    phase ph;
    layer_ctx lc = {q, 0.0, S.side};
    double yv[WS_RK_NMAX] = {0};
    int departing = 0, departed_layer = 0;
    double enter_level = S.width;
    /* a start within WS_SNAP of the layer's width of Sigma starts on it (the
     * error is O(u0) in the velocity; integrating eq (6) from there would
     * need steps below the rounding of t, the angle turning at kappa/u0) */
    if (u0 > WS_SNAP * S.width) {
        ph = PH_FULL;
        memcpy(yv, z0, 4 * sizeof(double));
        if (enter_level > 0.5 * u0) enter_level = 0.5 * u0;
    } else if (ws_slip_function(q, x, y) < 0.0) {
        ph = PH_ROLL;
    } else {
        ph = PH_LAYER;
        lc.phi = departure_direction(q, x, y);
        yv[0] = 0.0; yv[1] = x; yv[2] = y;
        departing = 1;
        probe_arm(&S, -1);
    }
    {
        double zs[4] = {z0[0], z0[1], z0[2], z0[3]};
        const int m = (ph == PH_ROLL) ? WS_MODE_ROLL : WS_MODE_SLIP;
        if (S.section) {
            /* a start on the section is not a passage */
        } else if (!t_eval) {
            const int e = ws__push_sample(tr, 0.0, zs, m);
            if (e) return fail(&S, e, 0.0, zs);
        } else {
            while (S.next_eval < S.n_eval && S.t_eval[S.next_eval] <= 0.0) {
                const int e = ws__push_sample(tr, S.t_eval[S.next_eval], zs, m);
                if (e) return fail(&S, e, 0.0, zs);
                S.next_eval++;
            }
        }
    }

    size_t phases = 0;
    while (ph != PH_DONE) {
        if (ws__interrupted(&opt->interrupt, ++phases, 63)) {
            double zf[4] = {0.0, 0.0, x, y};
            if (ph == PH_FULL) memcpy(zf, yv, sizeof zf);
            return fail(&S, WS_EINTR, t, zf);
        }
        if (tr->ne >= opt->max_events) {
            double zf[4] = {0.0, 0.0, x, y};
            if (ph == PH_FULL) memcpy(zf, yv, sizeof zf);
            return fail(&S, WS_EMAXEVENTS, t, zf);
        }
        if (ph == PH_ROLL) {
            double te, xe, ye;
            ws_rolling_exit(q, x, y, &te, &xe, &ye);
            const double tb = (t + te < t_end) ? t + te : t_end;
            roll_src rs = {q, t, x, y};
            if (S.section) {
                const int e = roll_section(&S, t, x, y, tb);
                if (e) return fail(&S, e, t, NULL);
            } else if (S.t_eval) {
                int e = emit(&S, eval_roll, &rs, t, tb, WS_MODE_ROLL);
                if (e) return fail(&S, e, t, NULL);
            } else {
                /* exact samples every 1/32 of a period, but at most
                 * WS_ROLL_SAMPLES per phase (evenly spread beyond that), so
                 * that a long rolling phase cannot exhaust memory */
                const double period = (q->omega > 0.0) ? WS_TWO_PI / q->omega : INFINITY;
                double count = floor((tb - t) / (period / 32.0));
                if (!(count >= 0.0)) count = 0.0;
                if (count > WS_ROLL_SAMPLES) count = WS_ROLL_SAMPLES;
                const size_t m = (size_t)count;
                for (size_t k = 1; k < m; k++) {
                    const double ts = t + (tb - t) * ((double)k / (double)m);
                    double z[4];
                    eval_roll(&rs, ts, z);
                    const int e = ws__push_sample(tr, ts, z, WS_MODE_ROLL);
                    if (e) return fail(&S, e, ts, z);
                }
                double z[4];
                eval_roll(&rs, tb, z);
                const int e = ws__push_sample(tr, tb, z, WS_MODE_ROLL);
                if (e) return fail(&S, e, tb, z);
            }
            if (S.flange) {
                const int e = roll_flange_events(&S, t, x, y, tb);
                if (e) return fail_on_sigma(&S, e, t, x, y);   /* where the phase began */
            }
            if (tb >= t_end) {
                tr->final_mode = WS_MODE_ROLL;
                break;
            }
            t = tb;
            x = xe;
            y = ye;
            lc.phi = departure_direction(q, x, y);
            const int pe = ws__push_event(tr, opt->max_events, t, WS_EVENT_SLIP, x, y, lc.phi);
            if (pe) return fail_on_sigma(&S, pe, t, x, y);
            yv[0] = 0.0; yv[1] = x; yv[2] = y;
            departing = 1;
            probe_arm(&S, (long)tr->ne - 1);
            ph = PH_LAYER;
            continue;
        }
        phase_end pe;
        int rc;
        const double enter_level_now = enter_level;
        if (ph == PH_FULL) {
            rc = run_slip_phase(&S, t, yv, &lc, enter_level, departed_layer, &pe);
            departed_layer = 0;
        } else {
            rc = run_ode_phase(&S, 1, t, yv, &lc, 0.0, departing, 0.0, &pe);
        }
        if (rc != WS_OK) return rc;
        enter_level = S.width;
        t = pe.t;
        if (pe.next == PH_DONE) {
            tr->final_mode = WS_MODE_SLIP;
            break;
        }
        if (ph == PH_FULL) {
            /* Into the layer, slaving phi to the direction it arrives along,
             * once it has relaxed onto an angle-stable one.  Near the birth
             * of two directions (the astroid) it may not have: then go on
             * with eq (6) to a lower level, and below 1e-3 of the width
             * extrapolate to u = 0 along the current angle (error O(u^2)). */
            const double u = ws__norm2(pe.y[0], pe.y[1]);
            const double phi = atan2(pe.y[1], pe.y[0]);
            x = pe.y[2];
            y = pe.y[3];
            int stable = 0;
            const double phi_s = nearest_direction(q, x, y, phi, &stable);
            double gap = fabs(fmod(phi_s - phi, WS_TWO_PI));
            if (gap > 0.5 * WS_TWO_PI) gap = WS_TWO_PI - gap;
            if (stable && gap <= 1e-3) {
                lc.phi = phi_s;
                yv[0] = u; yv[1] = x; yv[2] = y;
                departing = 0;
                ph = PH_LAYER;
                continue;
            }
            /* extrapolate to u = 0 where du/dt is constant to 1e-6 over the
             * stretch, or u is below 1e-3 of the width (error O(u^2)), and
             * the stretch ends before t_end; else integrate to a lower level */
            double dz[4], zm[4], dzm[4];
            ws_slipping_rhs(q, pe.y, dz);
            const double udot = (pe.y[0] * dz[0] + pe.y[1] * dz[1]) / u;
            const double dt = (udot < 0.0) ? -u / udot : INFINITY;
            int straight = 0;
            if (isfinite(dt) && t + dt <= t_end) {
                for (int i = 0; i < 4; i++) zm[i] = pe.y[i] + 0.5 * dt * dz[i];
                ws_slipping_rhs(q, zm, dzm);
                const double um = ws__norm2(zm[0], zm[1]);
                const double udot_m = (zm[0] * dzm[0] + zm[1] * dzm[1]) / um;
                straight = (um > 0.0 && fabs(udot_m - udot) <= 1e-6 * fabs(udot)) ||
                           u <= 1e-3 * S.width;
            }
            if (!straight) {
                /* Far below the layer's width (WS_SNAP of it) the creep
                 * velocity is taken as 0 here: explicit steps there resolve an
                 * angle turning at kappa/u (they can chatter at u ~ 1e-11 for
                 * millions of steps); the error is O(u) in the velocity. */
                if (enter_level_now <= WS_SNAP * S.width) {
                    lc.phi = phi;
                    pe.next = PH_ROLL;   /* decided as for the layer's arrival below */
                    goto reached_sigma;
                }
                enter_level = fmax(enter_level_now / 8.0, WS_SNAP * S.width);
                memcpy(yv, pe.y, 4 * sizeof(double));
                continue;
            }
            const lin_src ls = {t, {pe.y[0], pe.y[1], pe.y[2], pe.y[3]},
                                {dz[0], dz[1], dz[2], dz[3]}};
            x += dt * dz[2];
            y += dt * dz[3];
            const int e = emit(&S, eval_lin, &ls, t, t + dt, WS_MODE_SLIP);
            if (e) return fail(&S, e, t, NULL);
            t += dt;
            lc.phi = phi;
            pe.next = PH_ROLL;   /* decided as for the layer's arrival below */
            goto reached_sigma;
        }
        x = pe.y[1];
        y = pe.y[2];
        if (pe.next == PH_FULL) {
            double z[4];
            layer_to_z(&lc, pe.y, z);
            memcpy(yv, z, sizeof z);
            ph = PH_FULL;
            departed_layer = 1;   /* the band's Radau steps from here */
            continue;
        }
    reached_sigma:
        /* a flange crossing in the last O(u) straight stretch */
        if (S.flange && ws__flange_side(y, q->delta) != S.side) {
            double ys = y;
            const int fe = flange_event(&S, t, x, &ys, lc.phi);
            if (fe) return fail_on_sigma(&S, fe, t, x, y);
        }
        /* u reached 0: STICK inside (12), CROSS outside */
        if (ws_slip_function(q, x, y) < 0.0) {
            const int pe = ws__push_event(tr, opt->max_events, t, WS_EVENT_STICK, x, y, lc.phi);
            if (pe) return fail_on_sigma(&S, pe, t, x, y);
            ph = PH_ROLL;
        } else {
            const int pe = ws__push_event(tr, opt->max_events, t, WS_EVENT_CROSS, x, y, lc.phi);
            if (pe) return fail_on_sigma(&S, pe, t, x, y);
            lc.phi = departure_direction(q, x, y);
            yv[0] = 0.0; yv[1] = x; yv[2] = y;
            departing = 1;
            probe_arm(&S, (long)tr->ne - 1);
            ph = PH_LAYER;
        }
    }
    /* always end at t_end */
    if (!t_eval && !S.section && tr->n > 0 && tr->t[tr->n - 1] < t_end) {
        double z[4];
        memcpy(z, tr->z + 4 * (tr->n - 1), sizeof z);
        /* only reachable when a phase ended exactly at t_end without a sample */
        const int e = ws__push_sample(tr, t_end, z, tr->mode[tr->n - 1]);
        if (e) return fail(&S, e, t_end, z);
    }
    tr->status = WS_OK;
    return WS_OK;
}

/* ---- the variational equations of a slip phase ------------------------ */

/* Eq (6) with its variational equations dPhi/dt = J Phi: y[0..3] the state,
 * y[4 + 4 k + i] = Phi[i][k] (by columns); ctx the field's constants, with
 * the flange's side. */
static int slip_var_rhs(double t, const double *y, double *dy, void *ctx)
{
    (void)t;
    const ws__slip_coef *cf = (const ws__slip_coef *)ctx;
    ws__slip_field(cf, y, dy);
    double jac[16];
    if (!isfinite(dy[0]) || !isfinite(dy[1]) || slip_jacobian(cf, y, jac)) return 1;
    for (int col = 0; col < 4; col++) {
        const double *x = y + 4 + 4 * col;
        for (int i = 0; i < 4; i++)
            dy[4 + 4 * col + i] = jac[4 * i] * x[0] + jac[4 * i + 1] * x[1] +
                                  jac[4 * i + 2] * x[2] + jac[4 * i + 3] * x[3];
    }
    return 0;
}

int ws_slip_variational(const ws_normalized *q, const double z1[4], double t_max,
                        double u_stop, const ws_sim_options *opt, double z2[4], double phi[16],
                        double *elapsed, size_t *steps)
{
    *elapsed = 0.0;
    *steps = 0;
    if (ws_normalized_check(q, NULL) != WS_OK) return WS_EPARAM;
    if (!(isfinite(z1[0]) && isfinite(z1[1]) && isfinite(z1[2]) && isfinite(z1[3])) ||
        !(t_max > 0.0) || !isfinite(t_max) || !(u_stop >= 0.0) ||
        !(ws__norm2(z1[0], z1[1]) > u_stop))
        return WS_EARG;
    enum { N = 20 };
    double y[N] = {0.0}, k1[N], err;
    memcpy(y, z1, 4 * sizeof(double));
    for (int i = 0; i < 4; i++) y[4 + 4 * i + i] = 1.0;
    /* one side of the flange's dead band at a time, the steps stopping on
     * |y| = delta (as in the simulator): the one-sided Jacobians, and no
     * saltation (the field is continuous) */
    ws__slip_coef cf = ws__make_slip_coef(q);
    const int flange = isfinite(q->delta);
    cf.side = ws__flange_start_side(z1[3], z1[1] + q->lam * q->omega * z1[2], q->delta);
    int pending = 0;
    double t_pend = 0.0, h_after = 0.0;
    double t = 0.0;
    int status = WS_OK;
    if (slip_var_rhs(t, y, k1, &cf)) {
        status = WS_EDOMAIN;
    } else {
        double h = ws__rk_initial_h(slip_var_rhs, &cf, N, t, y, k1, opt->rtol, opt->atol,
                                    t_max);
        ws__rk_step st;
        while (t < t_max) {
            if (pending) h = t_pend - t;
            if (h > t_max - t) h = t_max - t;
            if (h < t_max - t && !(h > 16.0 * DBL_EPSILON * fmax(fabs(t), 1.0))) {
                status = WS_ESTEP;
                break;
            }
            if (++*steps > opt->max_steps) {
                status = WS_EMAXSTEPS;
                break;
            }
            if (ws__interrupted(&opt->interrupt, *steps, 255)) {
                status = WS_EINTR;
                break;
            }
            const int rc = ws__dopri5_try(slip_var_rhs, &cf, N, t, y, k1, h, opt->rtol,
                                          opt->atol, &st, &err);
            if (rc != WS_OK || err > 1.0) {
                h = (rc != WS_OK) ? 0.25 * h : ws__rk_next_h(h, err, st.order);
                pending = 0;
                continue;
            }
            if (flange && !pending &&
                ws__flange_alarm(cf.side, q->delta, h, y[3], k1[3], st.y1[3], st.k[st.kf][3])) {
                const double tf = ws__flange_locate(cf.side, q->delta, t, h, rk_dense_fn, &st, 3,
                                                    st.y1[3]);
                if (tf <= t + h) {
                    pending = 1;
                    t_pend = tf;
                    h_after = ws__rk_next_h(h, err, st.order);
                    continue;
                }
            }
            t = pending ? t_pend : (h >= t_max - t) ? t_max : t + h;
            memcpy(y, st.y1, sizeof y);
            memcpy(k1, st.k[st.kf], sizeof k1);
            if (pending) {   /* on the surface: the other side's field */
                (void)ws__flange_cross(&cf.side, &y[3], q->delta);
                pending = 0;
                if (slip_var_rhs(t, y, k1, &cf)) {
                    status = WS_EDOMAIN;
                    break;
                }
                h = fmax(h_after, ws__rk_next_h(h, err, st.order));
                if (ws__norm2(y[0], y[1]) <= u_stop) break;
                continue;
            }
            if (ws__norm2(y[0], y[1]) <= u_stop) break;
            h = ws__rk_next_h(h, err, st.order);
        }
    }
    *elapsed = t;
    memcpy(z2, y, 4 * sizeof(double));
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 4; k++) phi[4 * i + k] = y[4 + 4 * k + i];
    return status;
}
