/*
 * directions_simd.c -- the invariant directions of many points, four at a
 * time in SIMD vectors.
 *
 * The iterations of directions.c on four points side by side in vectors
 * (GCC's vector extensions; AVX2 where the CPU has it).  Every lane does
 * exactly the scalar code's operations in the scalar code's order (the
 * formulas shared through directions.h), so the results are bit for bit
 * those of ws_limit_directions; points off the generic path (P or Q zero,
 * eta = 1, magnitudes that need rescaling, a root that needs the angle
 * polish) are handed to the scalar code.
 */
#include <fenv.h>
#include <float.h>
#include <math.h>

#include "directions.h"

typedef ws__sigma_point sigma_point;
typedef ws__unit_dir unit_dir;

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
    const v4d d = VSEL(VABS(bt) < VSPLAT(1.0), WS_POLE_D(bt), VSPLAT(0.0));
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
    const v4d T = {ws__atan_eighths[idx[0]], ws__atan_eighths[idx[1]],
                   ws__atan_eighths[idx[2]], ws__atan_eighths[idx[3]]};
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
    const v4l near1 = VABS(n2 - VSPLAT(1.0)) < VSPLAT(WS_NEAR1);
    v4d inv = WS_INV_NEAR1(n2);
    if (!vall(&near1)) {
        v4d root;
        vsqrt(&root, &n2);
        inv = VSEL(near1, inv, VSPLAT(1.0) / root);
    }
    *c = fx * inv;
    *sn = fy * inv;
    const v4d h = WS_UPHIDOT(*P, *Q, VSPLAT(k), *c, *sn);
    *redo = scale | (VABS(h) > VSPLAT(16.0 * DBL_EPSILON) * (VABS(*P) + VABS(*Q) + VSPLAT(K)));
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
                const unit_dir f = ws__branch_dir(&w->pt[idx[l]], near_is_a, middle,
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
    v4d m;
    const v4l in = use & ~((u >= VSPLAT(1.0)) | (v >= VSPLAT(1.0))) &
                   (WS_ASTROID(u, v, m) < VSPLAT(0.0));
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
        /* eq (11) and the derivative of eq (10) */
        const v4l have = n > (v4l){0} + r;
        ud[r] = VSEL(have, WS_UDOT(P, Q, kap, eta, cs[r], sn[r]), VSPLAT(NAN));
        dp[r] = VSEL(have, WS_DUPHIDOT(P, Q, k, cs[r], sn[r]), VSPLAT(NAN));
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
/* WS_NO_CLONES: one build for the ThreadSanitizer run, whose runtime does
 * not survive the clones' ifunc resolver */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(WS_NO_CLONES)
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
        const sigma_point pt = ws__make_point(q, x[i], y[i]);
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

