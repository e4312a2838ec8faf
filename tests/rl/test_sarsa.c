/* SARSA(lambda): a two-step example worked by hand for both trace kinds, the authors' double
 * trace step in both orders (a two-step example, and the update against the authors' formula), normalised trace features, and a long run against a plain double-precision
 * reference (which exercises the folding of the trace scale). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"
#include <stdlib.h>
#include <string.h>

#include "../near.h"
#include "rl/rbf.h"
#include "sim/rng.h"
#include "rl/sarsa.h"
#include "sim/status.h"

#define N RBF_BLOCK

/* Two states with two features each (the rest of the block is zero):
 * phi(s) = [1, 0.5], phi(s') = [0.25, 1]. alpha 0.5, gamma 0.9, lambda 0.8. */
static float PHI_S[N] __attribute__((aligned(64))) = {1.0f, 0.5f};
static float PHI_T[N] __attribute__((aligned(64))) = {0.25f, 1.0f};

static sarsa_t make(sarsa_trace_t kind, sarsa_double_t twice)
{
    sarsa_params_t p = {.alpha = 0.5, .gamma = 0.9, .lambda = 0.8, .trace = kind,
                        .double_trace = twice, .trace_normalised = 0};
    sarsa_t s;
    assert_int_equal(sarsa_init(&s, 2, N, &p), RL_OK);
    return s;
}

/* The update of the example's step 1: in s, a = 0, delta = -1, looking ahead to s' (its values
 * under the new weights into q[0]). */
static void step_one(sarsa_t *s, double q[1][SARSA_MAX_ACTIONS])
{
    const float *look[1] = {PHI_T};
    double scale[1] = {1.0};
    sarsa_update(s, PHI_S, 1.0, 0, -1.0, 1, look, scale, q);
}

/* The update of the example's step 2: in s', a = 0, the given delta, looking ahead to s. */
static void step_two(sarsa_t *s, double delta, double q[1][SARSA_MAX_ACTIONS])
{
    const float *look[1] = {PHI_S};
    double scale[1] = {1.0};
    sarsa_update(s, PHI_T, 1.0, 0, delta, 1, look, scale, q);
}

/* Step 1: in s take a = 0, r = -1, next s' with a' = 0; all values 0, so delta = -1.
 * Step 2: in s' take a = 0, r = -1, next s with a'' = 0:
 *   Q(s', 0) = -0.5*0.25 - 0.25*1 = -0.375, Q(s, 0) = -0.625,
 *   delta = -1 + 0.9*(-0.625) + 0.375 = -1.1875. */
static void two_steps(sarsa_t *s, double *delta2)
{
    double q[1][SARSA_MAX_ACTIONS];
    step_one(s, q);
    /* After step 1: w_0 = 0.5 * -1 * [1, 0.5] = [-0.5, -0.25]. */
    assert_near(s->w[0], -0.5, 1e-7);
    assert_near(s->w[1], -0.25, 1e-7);
    assert_near(q[0][0], -0.375, 1e-7); /* w_0 . phi(s') under the new weights */
    assert_near(q[0][1], 0.0, 0.0);
    double d = -1.0 + 0.9 * sarsa_value(s, PHI_S, 1.0, 0) - q[0][0];
    assert_near(d, -1.1875, 1e-7);
    step_two(s, d, q);
    *delta2 = d;
}

/* Both steps of the example with the given trace kind (no double step): then action 0's traces
 * must be [e0, e1] and its weights [w0, w1], hand-computed by the caller; action 1 was never
 * taken, so its weights stay 0. */
static void check_two_steps(sarsa_trace_t kind, double e0, double e1, double w0, double w1)
{
    sarsa_t s = make(kind, SARSA_DOUBLE_OFF);
    double d;
    two_steps(&s, &d);
    assert_near(sarsa_trace(&s, 0, 0), e0, 1e-6);
    assert_near(sarsa_trace(&s, 0, 1), e1, 1e-6);
    assert_near(s.w[0], w0, 1e-6);
    assert_near(s.w[1], w1, 1e-6);
    assert_near(s.w[N + 0], 0.0, 0.0);
    sarsa_free(&s);
}

static void test_accumulating_by_hand(void **state)
{
    (void)state;
    /* e_0 = 0.72*[1, 0.5] + [0.25, 1] = [0.97, 1.36];
     * w_0 = [-0.5, -0.25] + 0.5*(-1.1875)*[0.97, 1.36] = [-1.0759375, -1.0575]. */
    check_two_steps(SARSA_TRACE_ACCUMULATE, 0.97, 1.36, -1.0759375, -1.0575);
}

static void test_replacing_by_hand(void **state)
{
    (void)state;
    /* e_0 = max(0.72*[1, 0.5], [0.25, 1]) = [0.72, 1];
     * w_0 = [-0.5, -0.25] - 0.59375*[0.72, 1] = [-0.9275, -0.84375]. */
    check_two_steps(SARSA_TRACE_REPLACE, 0.72, 1.0, -0.9275, -0.84375);
}

/* The example's step 1 with the given trace kind and double-step order: then action 0's weights
 * must be [w0, w1] and its traces [e0, e1], hand-computed by the caller, and action 1's trace 0.
 * Returns the learner as the step left it (the look-ahead values Q(s', .) in q). */
static sarsa_t check_step_one(sarsa_trace_t kind, sarsa_double_t twice, double w0, double w1,
                              double e0, double e1, double q[1][SARSA_MAX_ACTIONS])
{
    sarsa_t s = make(kind, twice);
    step_one(&s, q);
    assert_near(s.w[0], w0, 1e-7);
    assert_near(s.w[1], w1, 1e-7);
    assert_near(sarsa_trace(&s, 0, 0), e0, 1e-6);
    assert_near(sarsa_trace(&s, 0, 1), e1, 1e-6);
    assert_near(sarsa_trace(&s, 1, 0), 0.0, 0.0);
    return s;
}

static void test_double_trace_after(void **state)
{
    (void)state;
    /* The later revision's order: after the weight step the trace step runs again, so after one
     * update e_0 = 0.72*[1, 0.5] + [1, 0.5] = [1.72, 0.86], the weights as with one step
     * (w_0 = 0.5*(-1)*[1, 0.5] = [-0.5, -0.25]). */
    double q[1][SARSA_MAX_ACTIONS];
    sarsa_t s =
        check_step_one(SARSA_TRACE_ACCUMULATE, SARSA_DOUBLE_AFTER, -0.5, -0.25, 1.72, 0.86, q);
    sarsa_free(&s);
}

static void test_double_trace_before_by_hand(void **state)
{
    (void)state;
    /* The authors' Table 2 order: both trace steps, then the weight step.
     * Step 1 (s, a = 0, delta = -1): e_0 = 0.72*(0.72*0 + phi) + phi = 1.72*[1, 0.5]
     *   = [1.72, 0.86]; w_0 = 0.5*(-1)*e_0 = [-0.86, -0.43].
     * Look-ahead Q(s', 0) = -0.86*0.25 - 0.43*1 = -0.645; Q(s, 0) = -0.86 - 0.215 = -1.075;
     * step 2 (s', a = 0, next s): delta = -1 + 0.9*(-1.075) + 0.645 = -1.3225;
     *   e_0 = 0.5184*[1.72, 0.86] + 1.72*[0.25, 1] = [1.321648, 2.165824];
     *   w_0 = [-0.86, -0.43] + 0.5*(-1.3225)*e_0 = [-1.733939748, -1.8621511]. */
    double q[1][SARSA_MAX_ACTIONS];
    sarsa_t s =
        check_step_one(SARSA_TRACE_ACCUMULATE, SARSA_DOUBLE_BEFORE, -0.86, -0.43, 1.72, 0.86, q);
    assert_near(q[0][0], -0.645, 1e-6);
    double d = -1.0 + 0.9 * sarsa_value(&s, PHI_S, 1.0, 0) - q[0][0];
    assert_near(d, -1.3225, 1e-6);
    step_two(&s, d, q);
    assert_near(sarsa_trace(&s, 0, 0), 1.321648, 1e-5);
    assert_near(sarsa_trace(&s, 0, 1), 2.165824, 1e-5);
    assert_near(s.w[0], -1.733939748, 1e-5);
    assert_near(s.w[1], -1.8621511, 1e-5);
    assert_near(s.w[N + 0], 0.0, 0.0);
    sarsa_free(&s);

    /* Replacing trace, one update: max(0.72*max(0, phi), phi) = phi = [1, 0.5], so
     * w_0 = -0.5*phi = [-0.5, -0.25]. */
    s = check_step_one(SARSA_TRACE_REPLACE, SARSA_DOUBLE_BEFORE, -0.5, -0.25, 1.0, 0.5, q);
    sarsa_free(&s);
}

static void test_double_trace_before_formula(void **state)
{
    (void)state;
    /* One update from given weights and traces against the authors' rule written out:
     * e' = (gl)^2 e + (1 + gl) phi for the taken action, (gl)^2 e for the others, and
     * w' = w + alpha delta e'. Random weights, traces and features over 40 features. */
    enum { NF = 40, A = 3 };
    sarsa_params_t p = {.alpha = 0.3, .gamma = 0.99, .lambda = 0.95,
                        .double_trace = SARSA_DOUBLE_BEFORE};
    sarsa_t s;
    assert_int_equal(sarsa_init(&s, A, 48, &p), RL_OK);
    float *phi = aligned_alloc(64, 48 * sizeof(float));
    memset(phi, 0, 48 * sizeof(float));
    double w0[A][NF], e0[A][NF];
    rl_rng_t rng;
    rl_rng_seed(&rng, 11);
    for (int b = 0; b < A; b++)
        for (int i = 0; i < NF; i++) {
            s.w[(size_t)b * 48 + i] = (float)(rl_rng_uniform(&rng) - 0.5);
            s.e[(size_t)b * 48 + i] = (float)rl_rng_uniform(&rng);
            w0[b][i] = s.w[(size_t)b * 48 + i];
            e0[b][i] = s.e[(size_t)b * 48 + i]; /* trace scale is 1 after init */
        }
    for (int i = 0; i < NF; i++)
        phi[i] = (float)rl_rng_uniform(&rng);
    double gl = 0.99 * 0.95, delta = -0.7;
    sarsa_update(&s, phi, 1.0, 1, delta, 0, NULL, NULL, NULL);
    for (int b = 0; b < A; b++)
        for (int i = 0; i < NF; i++) {
            double e = gl * gl * e0[b][i] + (b == 1 ? (1.0 + gl) * phi[i] : 0.0);
            double w = w0[b][i] + 0.3 * delta * e;
            assert_near(sarsa_trace(&s, b, i), e, 1e-5);
            assert_near(s.w[(size_t)b * 48 + i], w, 1e-5);
        }
    free(phi);
    sarsa_free(&s);
}

static void test_normalised_trace_features(void **state)
{
    (void)state;
    /* With q_scale 0.5 (sum of features 2) the normalised trace gets 0.5*phi. */
    sarsa_t s = make(SARSA_TRACE_ACCUMULATE, SARSA_DOUBLE_OFF);
    s.p.trace_normalised = 1;
    sarsa_update(&s, PHI_S, 0.5, 1, 2.0, 0, NULL, NULL, NULL);
    assert_near(sarsa_trace(&s, 1, 0), 0.5, 1e-7);
    assert_near(s.w[N + 1], 0.5 * 2.0 * 0.25, 1e-7);
    assert_near(sarsa_value(&s, PHI_S, 0.5, 1), 0.5 * (0.5 + 0.125), 1e-7);
    sarsa_free(&s);
}

/* A plain reference: dense double loops, no trace scale, no vectors. */
typedef struct {
    double w[3][64], e[3][64];
} ref_t;

static void ref_update(ref_t *r, const float *phi, int a, double delta, double alpha,
                       double gl, int nf)
{
    for (int b = 0; b < 3; b++)
        for (int i = 0; i < nf; i++) {
            r->e[b][i] = gl * r->e[b][i] + (b == a ? phi[i] : 0.0);
            r->w[b][i] += alpha * delta * r->e[b][i];
        }
}

static void test_long_run_matches_reference(void **state)
{
    (void)state;
    /* 3000 random updates with gamma*lambda = 0.5: the trace scale falls below its fold
     * threshold every ~80 steps, so folding is exercised many times. */
    enum { NF = 48 };
    sarsa_params_t p = {.alpha = 0.1, .gamma = 1.0, .lambda = 0.5};
    sarsa_t s;
    assert_int_equal(sarsa_init(&s, 3, NF, &p), RL_OK);
    ref_t *r = calloc(1, sizeof *r);
    float *phi = aligned_alloc(64, NF * sizeof(float));
    rl_rng_t rng;
    rl_rng_seed(&rng, 7);
    double qlook[1][SARSA_MAX_ACTIONS];
    for (int t = 0; t < 3000; t++) {
        for (int i = 0; i < NF; i++)
            phi[i] = (float)rl_rng_uniform(&rng);
        int a = (int)rl_rng_below(&rng, 3);
        double q = 0.0;
        for (int i = 0; i < NF; i++)
            q += r->w[a][i] * phi[i];
        double delta = (rl_rng_uniform(&rng) - 0.5) - 0.01 * q; /* keeps w bounded */
        const float *look[1] = {phi};
        double one = 1.0;
        sarsa_update(&s, phi, 1.0, a, delta, 1, look, &one, qlook);
        ref_update(r, phi, a, delta, 0.1, 0.5, NF);
        if (t % 500 == 499) {
            for (int b = 0; b < 3; b++) {
                double qr = 0.0;
                for (int i = 0; i < NF; i++)
                    qr += r->w[b][i] * phi[i];
                assert_near(qlook[0][b], qr, 1e-3 * (1.0 + fabs(qr)));
            }
        }
    }
    for (int b = 0; b < 3; b++)
        for (int i = 0; i < NF; i++) {
            assert_near(s.w[(size_t)b * NF + i], r->w[b][i], 1e-3 * (1.0 + fabs(r->w[b][i])));
            assert_near(sarsa_trace(&s, b, i), r->e[b][i], 1e-4 * (1.0 + fabs(r->e[b][i])));
        }
    free(phi);
    free(r);
    sarsa_free(&s);
}

static void test_reset_and_bad_init(void **state)
{
    (void)state;
    sarsa_t s = make(SARSA_TRACE_ACCUMULATE, SARSA_DOUBLE_OFF);
    sarsa_update(&s, PHI_S, 1.0, 0, 1.0, 0, NULL, NULL, NULL);
    sarsa_reset_traces(&s);
    assert_near(sarsa_trace(&s, 0, 0), 0.0, 0.0);
    sarsa_free(&s);
    sarsa_params_t p = {.alpha = 0.1};
    assert_int_equal(sarsa_init(&s, 2, 10, &p), RL_ERR_ARG); /* stride not a block multiple */
    assert_int_equal(sarsa_init(&s, 0, 16, &p), RL_ERR_ARG);
}

/* ---------------------------------------------------------------- sparse traces */

/* A 3-D compact grid (5 x 4 x 6 cores, R = 1.3) for the sparse-against-dense comparisons. */
static void small_compact_grid(rbf_grid_t *g)
{
    rbf_grid_init(g);
    rbf_grid_add_uniform(g, 5, 0.0, 1.0, 0.5);
    rbf_grid_add_uniform(g, 4, -1.0, 1.0, 0.5);
    rbf_grid_add_uniform(g, 6, 2.0, 7.0, 0.5);
    assert_int_equal(rbf_grid_set_compact(g, 1.3), RL_OK);
}

static void random_state(rl_rng_t *rng, double *x)
{
    x[0] = -0.1 + 1.2 * rl_rng_uniform(rng);
    x[1] = -1.0 + 2.0 * rl_rng_uniform(rng);
    x[2] = 2.0 + 5.0 * rl_rng_uniform(rng);
}

/* The same random transitions through a dense learner (the compact features as dense vectors,
 * zero outside the support) and a sparse one with no cut-off: weights and look-ahead values
 * agree after every step, for both trace kinds and every double-trace placement. */
static void sparse_matches_dense(sarsa_trace_t kind, sarsa_double_t twice, int normalised)
{
    rbf_grid_t g;
    small_compact_grid(&g);
    size_t stride = rbf_padded(&g);
    sarsa_params_t p = {.alpha = 0.3, .gamma = 0.95, .lambda = 0.9, .trace = kind,
                        .double_trace = twice, .trace_normalised = normalised};
    sarsa_t dense, sparse;
    assert_int_equal(sarsa_init(&dense, 3, stride, &p), RL_OK);
    p.sparse_traces = 1;
    p.trace_cutoff = 0.0;
    assert_int_equal(sarsa_init(&sparse, 3, stride, &p), RL_OK);
    float *phi = aligned_alloc(64, 3 * stride * sizeof(float));
    rbf_active_t act[3];
    rl_rng_t rng;
    rl_rng_seed(&rng, 11);
    for (int step = 0; step < 400; step++) {
        if (step % 50 == 0) {
            sarsa_reset_traces(&dense);
            sarsa_reset_traces(&sparse);
        }
        double x[3][3], scale[3];
        for (int k = 0; k < 3; k++) {
            random_state(&rng, x[k]);
            scale[k] = rbf_features(&g, x[k], phi + k * stride);
            rbf_active(&g, x[k], &act[k]);
        }
        int a = (int)(rl_rng_uniform(&rng) * 3);
        double delta = 2.0 * rl_rng_uniform(&rng) - 1.0;
        const float *look[2] = {phi + stride, phi + 2 * stride};
        const rbf_active_t *alook[2] = {&act[1], &act[2]};
        double qd[2][SARSA_MAX_ACTIONS], qs[2][SARSA_MAX_ACTIONS];
        sarsa_update(&dense, phi, scale[0], a, delta, 2, look, scale + 1, qd);
        sarsa_update_sparse(&sparse, &act[0], a, delta, 2, alook, qs);
        for (int k = 0; k < 2; k++)
            for (int b = 0; b < 3; b++)
                assert_near(qs[k][b], qd[k][b], 1e-4 * (1.0 + fabs(qd[k][b])));
        for (int b = 0; b < 3; b++)
            for (int i = 0; i < g.nfeatures; i++) {
                size_t at = (size_t)b * stride + (size_t)i;
                assert_near(sarsa_weight(&sparse, b, (size_t)i), dense.w[at],
                            1e-4 * (1.0 + fabs(dense.w[at])));
                assert_near(sarsa_trace(&sparse, b, (size_t)i), sarsa_trace(&dense, b, (size_t)i),
                            1e-4 * (1.0 + fabs(sarsa_trace(&dense, b, (size_t)i))));
            }
        double qv[SARSA_MAX_ACTIONS], qw[SARSA_MAX_ACTIONS];
        sarsa_values(&dense, phi, scale[0], qv);
        sarsa_values_sparse(&sparse, &act[0], qw);
        for (int b = 0; b < 3; b++) {
            assert_near(qw[b], qv[b], 1e-4 * (1.0 + fabs(qv[b])));
            /* one action's value: the same bits as in the all-actions pass */
            assert_true(sarsa_value_sparse(&sparse, &act[0], b) == qw[b]);
        }
    }
    free(phi);
    sarsa_free(&dense);
    sarsa_free(&sparse);
}

static void test_sparse_update_matches_dense(void **state)
{
    (void)state;
    for (int kind = 0; kind < 2; kind++)
        for (int twice = 0; twice < 3; twice++)
            sparse_matches_dense((sarsa_trace_t)kind, (sarsa_double_t)twice, twice == 1);
}

/* One feature visited once, then another every step (gamma lambda 0.8, cut-off 0.3): the
 * first one's trace is 0.8^k after k more steps, exactly, until the first fold, when the common
 * decay since the reset, 0.8^(k + 1) with its own step, falls below 1/256: k + 1 = 25 (0.8^24 =
 * 0.0047, 0.8^25 = 0.0038). There its trace, below 0.3, leaves the list; the other's trace
 * (about 5) stays, and the next fold is 25 steps later. */
static void test_sparse_cutoff_drops_old_traces(void **state)
{
    (void)state;
    rbf_grid_t g;
    rbf_grid_init(&g);
    rbf_grid_add_uniform(&g, 4, 0.0, 3.0, 0.5);
    assert_int_equal(rbf_grid_set_tiles(&g, 1, 1.0), RL_OK); /* one tile per core, value 1 */
    sarsa_params_t p = {.alpha = 0.1, .gamma = 1.0, .lambda = 0.8,
                        .trace = SARSA_TRACE_ACCUMULATE, .sparse_traces = 1, .trace_cutoff = 0.3};
    sarsa_t s;
    assert_int_equal(sarsa_init(&s, 1, rbf_padded(&g), &p), RL_OK);
    rbf_active_t a0, a3;
    double x0 = 0.2, x3 = 3.0;
    rbf_active(&g, &x0, &a0);
    rbf_active(&g, &x3, &a3);
    size_t i0 = (size_t)a0.idx[0], i3 = (size_t)a3.idx[0];
    double q[1][SARSA_MAX_ACTIONS];
    sarsa_update_sparse(&s, &a0, 0, 0.0, 0, NULL, q);
    double e3 = 0.0, w3 = 0.0, w0 = 0.0;
    for (int k = 1; k <= 30; k++) {
        sarsa_update_sparse(&s, &a3, 0, 1.0, 0, NULL, q);
        double e0 = k < 24 ? pow(0.8, k) : 0.0;
        e3 = 0.8 * e3 + 1.0;
        w0 += 0.1 * e0;
        w3 += 0.1 * e3;
        assert_near(sarsa_trace(&s, 0, i0), e0, 1e-12);
        assert_near(sarsa_trace(&s, 0, i3), e3, 1e-12);
        assert_int_equal(sarsa_trace_count(&s), k < 24 ? 2 : 1);
        /* The dropped weight keeps what it learned: 0.1 (0.8 + ... + 0.8^23). */
        assert_near(sarsa_weight(&s, 0, i0), w0, 1e-12);
        assert_near(sarsa_weight(&s, 0, i3), w3, 1e-12);
    }
    /* The float weights are current after a reset (not before: the steps since the fold at
     * k = 24 are pending), and the traces gone. */
    assert_true(fabs((double)s.w[i3] - w3) > 0.1);
    sarsa_reset_traces(&s);
    assert_int_equal(sarsa_trace_count(&s), 0);
    assert_near(sarsa_trace(&s, 0, i3), 0.0, 0.0);
    assert_near(s.w[i0], w0, 1e-6);
    assert_near(s.w[i3], w3, 1e-6);
    sarsa_free(&s);
}

/* A sparse learner loaded from float weights starts from them, whatever it learned before. */
static void test_sparse_load_weights(void **state)
{
    (void)state;
    rbf_grid_t g;
    rbf_grid_init(&g);
    rbf_grid_add_uniform(&g, 4, 0.0, 3.0, 0.5);
    assert_int_equal(rbf_grid_set_tiles(&g, 1, 1.0), RL_OK);
    sarsa_params_t p = {.alpha = 0.5, .gamma = 0.9, .lambda = 0.5, .sparse_traces = 1};
    sarsa_t s;
    assert_int_equal(sarsa_init(&s, 2, rbf_padded(&g), &p), RL_OK);
    rbf_active_t a1;
    double x1 = 1.0;
    rbf_active(&g, &x1, &a1);
    double q[1][SARSA_MAX_ACTIONS];
    sarsa_update_sparse(&s, &a1, 1, 2.0, 0, NULL, q); /* weight 1 of action 1: 0.5 * 2 * 1 */
    assert_near(sarsa_weight(&s, 1, (size_t)a1.idx[0]), 1.0, 1e-12);
    for (size_t i = 0; i < 2 * s.stride; i++)
        s.w[i] = (float)i;
    sarsa_load_weights(&s);
    assert_int_equal(sarsa_trace_count(&s), 0);
    for (int b = 0; b < 2; b++)
        for (size_t i = 0; i < 4; i++)
            assert_near(sarsa_weight(&s, b, i), (double)(b * s.stride + i), 0.0);
    double v[SARSA_MAX_ACTIONS];
    sarsa_values_sparse(&s, &a1, v);
    assert_near(v[1], a1.q_scale * (double)(s.stride + (size_t)a1.idx[0]), 1e-12);
    sarsa_free(&s);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_accumulating_by_hand),
    cmocka_unit_test(test_replacing_by_hand),
    cmocka_unit_test(test_double_trace_after),
    cmocka_unit_test(test_double_trace_before_by_hand),
    cmocka_unit_test(test_double_trace_before_formula),
    cmocka_unit_test(test_normalised_trace_features),
    cmocka_unit_test(test_long_run_matches_reference),
    cmocka_unit_test(test_reset_and_bad_init),
    cmocka_unit_test(test_sparse_update_matches_dense),
    cmocka_unit_test(test_sparse_cutoff_drops_old_traces),
    cmocka_unit_test(test_sparse_load_weights))
