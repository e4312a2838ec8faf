#include "rl/sarsa.h"

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include <assert.h>
#include <limits.h>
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
        s->tr_val = malloc(nw * sizeof *s->tr_val);
        s->tr_pos = malloc(nw * sizeof *s->tr_pos);
    } else {
        s->e = aligned_alloc(64, bytes);
    }
    if (!s->w || (p->sparse_traces ? !s->tr_idx || !s->tr_val || !s->tr_pos : !s->e)) {
        sarsa_free(s);
        return RL_ERR_NOMEM;
    }
    memset(s->w, 0, bytes);
    if (s->e)
        memset(s->e, 0, bytes);
    for (size_t i = 0; p->sparse_traces && i < nw; i++)
        s->tr_pos[i] = -1;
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
    free(s->tr_val);
    free(s->tr_pos);
    s->w = s->e = NULL;
    s->tr_idx = s->tr_pos = NULL;
    s->tr_val = NULL;
}

void sarsa_reset_traces(sarsa_t *s)
{
    s->trace_scale = 1.0;
    if (s->p.sparse_traces) {
        for (int j = 0; j < s->tr_n; j++)
            s->tr_pos[s->tr_idx[j]] = -1;
        s->tr_n = 0;
        return;
    }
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

/* Below this the trace scale is folded back into the traces, long before float underflow of
 * scale * trace (traces stay below about 1/TRACE_RESCALE_AT times the features). */
#define TRACE_RESCALE_AT 1e-24

double sarsa_trace(const sarsa_t *s, int a, size_t i)
{
    if (s->p.sparse_traces) {
        int j = s->tr_pos[(size_t)a * s->stride + i];
        return j < 0 ? 0.0 : (double)s->tr_val[j];
    }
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
 * acc[0..1]. The taken action's row also gets g1 * phi added to (or replacing) its traces before
 * the weight step, and g2 * phi after it (the later authors' order of the double trace step;
 * g2 = 0: none); other rows' traces are only read. `taken` is loop-invariant, so the compiler
 * splits the loop in two. */
static void update_span(float *restrict w, float *restrict e, const float *restrict phi,
                        int taken, float g1, float g2, sarsa_trace_t kind, float c, int nlook,
                        const float *const *look, v8f *acc, size_t i0, size_t i1)
{
    v8f *wv = (v8f *)w, *ev = (v8f *)e;
    const v8f *pv = (const v8f *)phi;
    const v8f *l0 = nlook > 0 ? (const v8f *)look[0] : NULL;
    const v8f *l1 = nlook > 1 ? (const v8f *)look[1] : NULL;
    v8f a0 = acc[0], a1 = acc[1];
    for (size_t i = i0; i < i1; i++) {
        v8f ei = ev[i];
        if (taken)
            ei = kind == SARSA_TRACE_ACCUMULATE ? ei + pv[i] * g1 : vmax(ei, pv[i] * g1);
        v8f wi = wv[i] + ei * c;
        wv[i] = wi;
        if (taken) {
            if (g2 != 0.0f)
                ei = kind == SARSA_TRACE_ACCUMULATE ? ei + pv[i] * g2 : vmax(ei, pv[i] * g2);
            ev[i] = ei;
        }
        if (l0)
            a0 += wi * l0[i];
        if (l1)
            a1 += wi * l1[i];
    }
    acc[0] = a0;
    acc[1] = a1;
}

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

void sarsa_values_sparse(const sarsa_t *s, const rbf_active_t *phi, double *q)
{
    for (int a = 0; a < s->nactions; a++) {
        const float *w = s->w + (size_t)a * s->stride;
        double sum = 0.0;
        for (int j = 0; j < phi->n; j++)
            sum += (double)w[phi->idx[j]] * (double)phi->val[j];
        q[a] = phi->q_scale * sum;
    }
}

/* Every trace times k; the ones that fall below `below` (and exact zeros) leave the list,
 * which stays in its order otherwise (so sums over it are reproducible). */
static void trace_decay(sarsa_t *s, double k, float below)
{
    int n = 0;
    for (int j = 0; j < s->tr_n; j++) {
        int i = s->tr_idx[j];
        float v = (float)(k * (double)s->tr_val[j]);
        if (!(v > 0.0f) || v < below) {
            s->tr_pos[i] = -1;
            continue;
        }
        s->tr_idx[n] = i;
        s->tr_val[n] = v;
        s->tr_pos[i] = n++;
    }
    s->tr_n = n;
}

/* The taken action's active weights get gain * val added to their trace (accumulating) or
 * their trace raised to it (replacing); a weight not yet in the list joins it at the end. */
static void trace_add(sarsa_t *s, const rbf_active_t *phi, int a, double gain)
{
    int replace = s->p.trace == SARSA_TRACE_REPLACE;
    size_t base = (size_t)a * s->stride;
    for (int j = 0; j < phi->n; j++) {
        int i = (int)(base + (size_t)phi->idx[j]);
        float v = (float)(gain * (double)phi->val[j]);
        int at = s->tr_pos[i];
        if (at < 0) {
            at = s->tr_n++;
            s->tr_idx[at] = i;
            s->tr_val[at] = 0.0f;
            s->tr_pos[i] = at;
        }
        float *t = &s->tr_val[at];
        *t = replace ? (v > *t ? v : *t) : *t + v;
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
    float below = (float)(p->trace_cutoff * g);
    int twice = p->double_trace != SARSA_DOUBLE_OFF && !memoryless;
    /* The same trace steps as sarsa_update's, in true units (no common scale: the decay pass
     * over the list is needed anyway to drop what falls below the cut-off). */
    if (twice && p->double_trace == SARSA_DOUBLE_BEFORE) {
        trace_decay(s, gl * gl, below);
        trace_add(s, phi, a, p->trace == SARSA_TRACE_ACCUMULATE ? (1.0 + gl) * g : g);
    } else {
        trace_decay(s, gl, below);
        trace_add(s, phi, a, g);
    }
    float c = (float)(p->alpha * delta);
    for (int j = 0; j < s->tr_n; j++)
        s->w[s->tr_idx[j]] += c * s->tr_val[j];
    if (twice && p->double_trace == SARSA_DOUBLE_AFTER) {
        trace_decay(s, gl, below);
        trace_add(s, phi, a, g);
    }
    for (int k = 0; k < nlook; k++)
        sarsa_values_sparse(s, look[k], q_look[k]);
}
