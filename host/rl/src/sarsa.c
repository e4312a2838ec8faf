#include "rl/sarsa.h"

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include <assert.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rl/rbf.h"
#include "sim/status.h"

/* The hot loops run over 8-float vectors (GCC/Clang vector extensions): each lane sums its own
 * partial products, and the lanes are added in a fixed order at the end, so the result does not
 * depend on the instruction set the compiler picks (SSE splits each vector in two, AVX2 uses one
 * register, both give the same bits). Feature vectors are padded to RBF_BLOCK = 16 floats and
 * aligned to 64 bytes, so every loop is whole vectors with no remainder. */
typedef float v8f __attribute__((vector_size(32), aligned(32)));

static inline double hsum(v8f a, v8f b)
{
    v8f s = a + b;
    double t = 0.0;
    for (int i = 0; i < 8; i++)
        t += (double)s[i];
    return t;
}

void sarsa_fast_float_mode(void)
{
#if defined(__SSE__)
    _mm_setcsr(_mm_getcsr() | 0x8040u); /* FTZ (bit 15) and DAZ (bit 6) */
#endif
}

int sarsa_init(sarsa_t *s, int nactions, size_t stride, const sarsa_params_t *p)
{
    memset(s, 0, sizeof *s);
    if (nactions < 1 || stride == 0 || stride % RBF_BLOCK != 0 || !(p->trace_cutoff >= 0) ||
        (size_t)nactions * stride > (size_t)INT_MAX)
        return RL_ERR_ARG;
    size_t nw = (size_t)nactions * stride, bytes = nw * sizeof(float);
    s->w = aligned_alloc(64, bytes);
    if (p->sparse_traces) {
        /* Every weight can be in the list at most once, so its capacity is the weight count. */
        s->tr_idx = malloc(nw * sizeof *s->tr_idx);
        s->wt = calloc(2 * nw + 4 * 8, sizeof *s->wt); /* + the tail pair_sums reads */
    } else {
        s->e = aligned_alloc(64, bytes);
    }
    if (!s->w || (p->sparse_traces ? !s->tr_idx || !s->wt : !s->e)) {
        sarsa_free(s);
        return RL_ERR_NOMEM;
    }
    memset(s->w, 0, bytes);
    if (s->e)
        memset(s->e, 0, bytes);
    s->nactions = nactions;
    s->stride = stride;
    s->p = *p;
    s->trace_scale = 1.0;
    return RL_OK;
}

void sarsa_free(sarsa_t *s)
{
    free(s->w);
    free(s->e);
    free(s->tr_idx);
    free(s->wt);
    s->w = s->e = NULL;
    s->tr_idx = NULL;
    s->wt = NULL;
}

static void sparse_fold(sarsa_t *s, double below);

void sarsa_reset_traces(sarsa_t *s)
{
    if (s->p.sparse_traces) {
        sparse_fold(s, INFINITY);
        return;
    }
    s->trace_scale = 1.0;
    memset(s->e, 0, (size_t)s->nactions * s->stride * sizeof(float));
}

static double dot(const float *w, const float *phi, size_t n)
{
    const v8f *wv = (const v8f *)w, *pv = (const v8f *)phi;
    v8f a0 = {0}, a1 = {0};
    for (size_t i = 0; i < n / 8; i += 2) {
        a0 += wv[i] * pv[i];
        a1 += wv[i + 1] * pv[i + 1];
    }
    return hsum(a0, a1);
}

double sarsa_value(const sarsa_t *s, const float *phi, double q_scale, int a)
{
    return q_scale * dot(s->w + (size_t)a * s->stride, phi, s->stride);
}

void sarsa_values(const sarsa_t *s, const float *phi, double q_scale, double *q)
{
    for (int a = 0; a < s->nactions; a++)
        q[a] = sarsa_value(s, phi, q_scale, a);
}

typedef int v8i __attribute__((vector_size(32), aligned(32)));

/* Lane-wise maximum through a compare mask (C has no vector ?:). */
static inline v8f vmax(v8f a, v8f b)
{
    v8i m = a > b;
    return (v8f)(((v8i)a & m) | ((v8i)b & ~m));
}

/* A sparse learner's cell of weight i of action a: all actions of one feature side by side
 * (wt and the trace list use cells; w stays action-major). */
static inline size_t cell(const sarsa_t *s, int a, size_t i)
{
    return i * (size_t)s->nactions + (size_t)a;
}

/* Below this the trace scale is folded back into the traces, long before float underflow of
 * scale * trace (traces stay below about 1/TRACE_RESCALE_AT times the features). */
#define TRACE_RESCALE_AT 1e-24

double sarsa_trace(const sarsa_t *s, int a, size_t i)
{
    if (s->p.sparse_traces)
        return s->trace_scale * s->wt[2 * cell(s, a, i) + 1];
    return s->trace_scale * (double)s->e[(size_t)a * s->stride + i];
}

static void fold_trace_scale(sarsa_t *s)
{
    v8f *ev = (v8f *)s->e;
    float k = (float)s->trace_scale;
    size_t n = (size_t)s->nactions * s->stride / 8;
    for (size_t i = 0; i < n; i++)
        ev[i] *= k;
    s->trace_scale = 1.0;
}

/* Vectors [i0, i1) of one action's row. Every row: w += c * e (the common decay is in the
 * trace scale) and the updated weights' dot products with the look-ahead features, added to
 * acc[0..1]. The taken action's row also gets g1 * phi added to (or replacing, `accumulate`
 * 0) its traces before the weight step, and g2 * phi after it when `second` (the later
 * authors' order of the double trace step); other rows' traces are only read. The flags and
 * nlook are constants at each call of update_span_as (always inlined), so each combination is
 * its own loop with no tests inside; the arithmetic is the same in every one. */
static inline __attribute__((always_inline)) void
update_span_as(float *restrict w, float *restrict e, const float *restrict phi, const int taken,
               const int accumulate, const int second, const int nlook, float g1, float g2,
               float c, const float *const *look, v8f *acc, size_t i0, size_t i1)
{
    v8f *wv = (v8f *)w, *ev = (v8f *)e;
    const v8f *pv = (const v8f *)phi;
    const v8f *l0 = nlook > 0 ? (const v8f *)look[0] : NULL;
    const v8f *l1 = nlook > 1 ? (const v8f *)look[1] : NULL;
    v8f a0 = acc[0], a1 = acc[1];
    for (size_t i = i0; i < i1; i++) {
        v8f ei = ev[i];
        if (taken)
            ei = accumulate ? ei + pv[i] * g1 : vmax(ei, pv[i] * g1);
        v8f wi = wv[i] + ei * c;
        wv[i] = wi;
        if (taken) {
            if (second)
                ei = accumulate ? ei + pv[i] * g2 : vmax(ei, pv[i] * g2);
            ev[i] = ei;
        }
        if (nlook > 0)
            a0 += wi * l0[i];
        if (nlook > 1)
            a1 += wi * l1[i];
    }
    acc[0] = a0;
    acc[1] = a1;
}

/* One loop per row kind and look-ahead count (nlook is 0..2). */
#define UPDATE_SPAN_LOOKS(taken, accumulate, second)                                           \
    switch (nlook) {                                                                           \
    case 0: update_span_as(w, e, phi, taken, accumulate, second, 0, g1, g2, c, look, acc, i0,  \
                           i1); break;                                                         \
    case 1: update_span_as(w, e, phi, taken, accumulate, second, 1, g1, g2, c, look, acc, i0,  \
                           i1); break;                                                         \
    default: update_span_as(w, e, phi, taken, accumulate, second, 2, g1, g2, c, look, acc, i0, \
                            i1); break;                                                        \
    }

static void update_span(float *restrict w, float *restrict e, const float *restrict phi,
                        int taken, float g1, float g2, sarsa_trace_t kind, float c, int nlook,
                        const float *const *look, v8f *acc, size_t i0, size_t i1)
{
    int accumulate = kind == SARSA_TRACE_ACCUMULATE, second = g2 != 0.0f;
    if (!taken)
        UPDATE_SPAN_LOOKS(0, 0, 0)
    else if (accumulate && second)
        UPDATE_SPAN_LOOKS(1, 1, 1)
    else if (accumulate)
        UPDATE_SPAN_LOOKS(1, 1, 0)
    else if (second)
        UPDATE_SPAN_LOOKS(1, 0, 1)
    else
        UPDATE_SPAN_LOOKS(1, 0, 0)
}
#undef UPDATE_SPAN_LOOKS

/* Features are walked in chunks, all actions per chunk: the chunk of phi and of the look-ahead
 * vectors (3 KiB) stays in L1 while every action's weights and traces stream past it, instead
 * of being fetched again from L2 for each action.
 * Each lane still sums in feature order, so the result is the same as row by row. */
#define UPDATE_CHUNK 256 /* floats */

void sarsa_update(sarsa_t *s, const float *phi, double q_scale, int a, double delta, int nlook,
                  const float *const *look, const double *look_scale,
                  double (*q_look)[SARSA_MAX_ACTIONS])
{
    const sarsa_params_t *p = &s->p;
    assert(!p->sparse_traces);
    double gl = p->gamma * p->lambda;
    int memoryless = gl == 0.0; /* lambda or gamma 0: the trace is only this step's g */
    if (memoryless) {
        memset(s->e, 0, (size_t)s->nactions * s->stride * sizeof(float));
        s->trace_scale = 1.0;
    } else if (s->trace_scale * (p->double_trace ? gl * gl : gl) < TRACE_RESCALE_AT) {
        fold_trace_scale(s);
    }
    double g = p->trace_normalised ? q_scale : 1.0;
    /* The trace decays, then gets g; the authors' second step decays and adds g again (with
     * no memory the second step changes nothing). In stored units (true trace = scale * e)
     * the first step adds g / scale1 and the second g / scale2. */
    int twice = p->double_trace != SARSA_DOUBLE_OFF && !memoryless;
    double scale1 = memoryless ? 1.0 : s->trace_scale * gl;
    double scale2 = twice ? scale1 * gl : 0.0;
    double g1 = g / scale1, g2 = twice ? g / scale2 : 0.0;
    float c, gb, ga;
    if (twice && p->double_trace == SARSA_DOUBLE_BEFORE) {
        /* Both steps before the weight step, fused into one: e <- gl^2 e + (1 + gl) g for an
         * accumulating trace; for a replacing one max(max(e, g1 phi), g2 phi) = max(e, g2 phi)
         * since phi >= 0 and g2 > g1. The weights move along the trace at scale2. */
        gb = (float)(p->trace == SARSA_TRACE_ACCUMULATE ? g1 + g2 : g2);
        ga = 0.0f;
        c = (float)(p->alpha * delta * scale2);
    } else {
        gb = (float)g1;
        ga = (float)g2;
        c = (float)(p->alpha * delta * scale1);
    }
    v8f acc[SARSA_MAX_ACTIONS][2];
    memset(acc, 0, (size_t)s->nactions * sizeof acc[0]);
    size_t nvec = s->stride / 8;
    for (size_t i0 = 0; i0 < nvec; i0 += UPDATE_CHUNK / 8) {
        size_t i1 = i0 + UPDATE_CHUNK / 8 < nvec ? i0 + UPDATE_CHUNK / 8 : nvec;
        for (int b = 0; b < s->nactions; b++) {
            size_t off = (size_t)b * s->stride;
            update_span(s->w + off, s->e + off, phi, b == a, gb, ga, p->trace, c, nlook, look,
                        acc[b], i0, i1);
        }
    }
    v8f z = {0};
    for (int k = 0; k < nlook; k++)
        for (int b = 0; b < s->nactions; b++)
            q_look[k][b] = look_scale[k] * hsum(acc[b][k], z);
    s->trace_scale = twice ? scale2 : scale1;
}

/* ---------------------------------------------------------------- sparse traces */

int sarsa_trace_count(const sarsa_t *s)
{
    return s->p.sparse_traces ? s->tr_n : 0;
}

/* Sparse learners keep each weight as a pair (u, t): w = u + t D, with t its trace in units
 * of the common decay trace_scale since the last fold (true trace = trace_scale * t) and D the
 * sum of alpha delta trace_scale over the weight steps since then. A weight step is then
 * D += alpha delta trace_scale, touching no weight; giving a trace Delta more (in t units)
 * takes Delta D from u, so w is unchanged by it. The trace list holds the weights with t != 0;
 * it is walked only at a fold. */
double sarsa_weight(const sarsa_t *s, int a, size_t i)
{
    if (!s->p.sparse_traces)
        return (double)s->w[(size_t)a * s->stride + i];
    const double *p = s->wt + 2 * cell(s, a, i);
    return p[0] + p[1] * s->dsum;
}

void sarsa_load_weights(sarsa_t *s)
{
    if (!s->p.sparse_traces) {
        sarsa_reset_traces(s);
        return;
    }
    s->tr_n = 0;
    s->trace_scale = 1.0;
    s->dsum = 0.0;
    for (int a = 0; a < s->nactions; a++)
        for (size_t i = 0; i < s->stride; i++) {
            double *p = s->wt + 2 * cell(s, a, i);
            p[0] = (double)s->w[(size_t)a * s->stride + i];
            p[1] = 0.0;
        }
}

/* Each action's sum runs over the features in list order; the actions' sums advance together
 * (up to VALUES_BLOCK at a time), so the additions of different actions overlap instead of
 * waiting on one chain. */
#define VALUES_BLOCK 16
typedef double v4d __attribute__((vector_size(32), aligned(8)));

/* sum (u + t D) v = sum u v + D sum t v: the (u, t) pairs of actions a0.. of one feature are
 * one contiguous run, multiplied by v into one run of sums, nv vectors of 4 (the run's tail
 * past the block's actions is read, wt is padded for it, and its sums are not used). nv is a
 * constant at each call, so the sums stay in registers. */
static inline __attribute__((always_inline)) void pair_sums(const sarsa_t *s, int a0,
                                                             const rbf_active_t *phi,
                                                             const int nv, double *out)
{
    v4d acc[8] = {{0}};
    const double *wt = s->wt + 2 * (size_t)a0;
    size_t row = 2 * (size_t)s->nactions;
    for (int j = 0; j < phi->n; j++) {
        const double *p = wt + (size_t)phi->idx[j] * row;
        double v = (double)phi->val[j];
#pragma GCC unroll 8
        for (int k = 0; k < nv; k++)
            acc[k] += *(const v4d *)(p + 4 * k) * v; /* v4d is aligned(8): a plain load */
    }
#pragma GCC unroll 8
    for (int k = 0; k < nv; k++)
        memcpy(out + 4 * k, &acc[k], sizeof acc[k]);
}

void sarsa_values_sparse(const sarsa_t *s, const rbf_active_t *phi, double *q)
{
    for (int a0 = 0; a0 < s->nactions; a0 += VALUES_BLOCK) {
        int na = s->nactions - a0 < VALUES_BLOCK ? s->nactions - a0 : VALUES_BLOCK;
        double sum[VALUES_BLOCK] = {0};
        if (s->p.sparse_traces) {
            double ut[2 * VALUES_BLOCK];
            switch ((2 * na + 3) / 4) {
            case 1: pair_sums(s, a0, phi, 1, ut); break;
            case 2: pair_sums(s, a0, phi, 2, ut); break;
            case 3: pair_sums(s, a0, phi, 3, ut); break;
            case 4: pair_sums(s, a0, phi, 4, ut); break;
            case 5: pair_sums(s, a0, phi, 5, ut); break;
            case 6: pair_sums(s, a0, phi, 6, ut); break;
            case 7: pair_sums(s, a0, phi, 7, ut); break;
            default: pair_sums(s, a0, phi, 8, ut); break;
            }
            for (int b = 0; b < na; b++)
                sum[b] = ut[2 * b] + ut[2 * b + 1] * s->dsum;
        } else {
            const float *w = s->w + (size_t)a0 * s->stride;
            for (int j = 0; j < phi->n; j++) {
                const float *wj = w + phi->idx[j];
                double v = (double)phi->val[j];
                for (int b = 0; b < na; b++)
                    sum[b] += (double)wj[(size_t)b * s->stride] * v;
            }
        }
        for (int b = 0; b < na; b++)
            q[a0 + b] = phi->q_scale * sum[b];
    }
}

double sarsa_value_sparse(const sarsa_t *s, const rbf_active_t *phi, int a)
{
    if (!s->p.sparse_traces) {
        const float *w = s->w + (size_t)a * s->stride;
        double sum = 0.0;
        for (int j = 0; j < phi->n; j++)
            sum += (double)w[phi->idx[j]] * (double)phi->val[j];
        return phi->q_scale * sum;
    }
    double ut[4];
    pair_sums(s, a, phi, 1, ut); /* the same sums, in the same order, as in a block */
    return phi->q_scale * (ut[0] + ut[1] * s->dsum);
}

/* The pending weight steps go into u (and the float copy w), the common decay into the traces
 * (trace_scale 1, D 0 afterwards); traces now below `below` (and exact zeros) leave the list,
 * which keeps its order otherwise. INFINITY: every trace leaves (the episode's end). */
static void sparse_fold(sarsa_t *s, double below)
{
    int n = 0;
    double d = s->dsum, k = s->trace_scale;
    for (int j = 0; j < s->tr_n; j++) {
        int i = s->tr_idx[j];
        double *p = s->wt + 2 * (size_t)i;
        p[0] += p[1] * d;
        s->w[(size_t)(i % s->nactions) * s->stride + (size_t)(i / s->nactions)] = (float)p[0];
        double t = p[1] * k;
        if (!(t > 0.0) || t < below) {
            p[1] = 0.0;
            continue;
        }
        p[1] = t;
        s->tr_idx[n++] = i;
    }
    s->tr_n = n;
    s->trace_scale = 1.0;
    s->dsum = 0.0;
}

/* The common decay is folded in when it falls below this: often enough that u and t D stay
 * within a few hundred times the weights (no precision lost in double), rarely enough that
 * the fold's walk over the list costs little per step. */
#define SPARSE_FOLD_AT (1.0 / 256.0)

static void sparse_decay(sarsa_t *s, double k, double below)
{
    s->trace_scale *= k;
    if (s->trace_scale < SPARSE_FOLD_AT)
        sparse_fold(s, below);
}

/* The taken action's active weights get gain * val added to their trace (accumulating) or
 * their trace raised to it (replacing); a weight not yet in the list joins it at the end. */
static void sparse_add(sarsa_t *s, const rbf_active_t *phi, int a, double gain)
{
    int replace = s->p.trace == SARSA_TRACE_REPLACE;
    double unit = gain / s->trace_scale, d = s->dsum;
    for (int j = 0; j < phi->n; j++) {
        int i = (int)cell(s, a, (size_t)phi->idx[j]);
        double *p = s->wt + 2 * (size_t)i;
        double v = unit * (double)phi->val[j];
        double add = replace ? (v > p[1] ? v - p[1] : 0.0) : v;
        if (!(add > 0.0))
            continue;
        if (p[1] == 0.0) /* not in the list (its members' traces are > 0) */
            s->tr_idx[s->tr_n++] = i;
        p[1] += add;
        p[0] -= add * d;
    }
}

void sarsa_update_sparse(sarsa_t *s, const rbf_active_t *phi, int a, double delta, int nlook,
                         const rbf_active_t *const *look, double (*q_look)[SARSA_MAX_ACTIONS])
{
    const sarsa_params_t *p = &s->p;
    assert(p->sparse_traces);
    double gl = p->gamma * p->lambda;
    int memoryless = gl == 0.0;
    double g = p->trace_normalised ? phi->q_scale : 1.0;
    double below = p->trace_cutoff * g;
    int twice = p->double_trace != SARSA_DOUBLE_OFF && !memoryless;
    /* The same trace steps as sarsa_update's. */
    if (memoryless) {
        sparse_fold(s, INFINITY);
        sparse_add(s, phi, a, g);
    } else if (twice && p->double_trace == SARSA_DOUBLE_BEFORE) {
        sparse_decay(s, gl * gl, below);
        sparse_add(s, phi, a, p->trace == SARSA_TRACE_ACCUMULATE ? (1.0 + gl) * g : g);
    } else {
        sparse_decay(s, gl, below);
        sparse_add(s, phi, a, g);
    }
    s->dsum += p->alpha * delta * s->trace_scale;
    if (twice && p->double_trace == SARSA_DOUBLE_AFTER) {
        sparse_decay(s, gl, below);
        sparse_add(s, phi, a, g);
    }
    for (int k = 0; k < nlook; k++)
        sarsa_values_sparse(s, look[k], q_look[k]);
}
