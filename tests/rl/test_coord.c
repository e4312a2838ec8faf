/* Coordination schemes (rl/coord.h): DRL-CA in both forms and DRL-Lenient.
 *  - the action probabilities and sigma, worked by hand;
 *  - a two-step CA example worked by hand (Dec and Inc), with sarsa_update;
 *  - the lenient temperature bookkeeping over two visits worked by hand, the skip and the apply
 *    branches under a fixed random stream (seed 42, first uniform 0.0839), the clip at 0;
 *  - the runner (exp_run) with each scheme on a tiny deterministic chain, against a plain
 *    double-precision reference written here from the definitions (the one-step lag of sigma,
 *    sigma0 at every episode start, the single trace step of a skipped lenient update while
 *    applied updates take the authors' double step, the order of the random draws). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../near.h"
#include "rl/coord.h"
#include "rl/experiment.h"
#include "rl/rbf.h"
#include "sim/rng.h"
#include "rl/sarsa.h"
#include "rl/scheme.h"
#include "rl/select.h"
#include "sim/status.h"

#define N RBF_BLOCK

static float PHI_S[N] __attribute__((aligned(64))) = {1.0f, 0.5f};
static float PHI_T[N] __attribute__((aligned(64))) = {0.25f, 1.0f};

static void test_probabilities_by_hand(void **state)
{
    (void)state;
    /* epsilon-greedy, eps 0.3, q = {0, -1, 0}: two greedy actions share 0.7, all get 0.1. */
    double q[3] = {0.0, -1.0, 0.0};
    assert_near(coord_prob_egreedy(q, 3, 0.3, 0), 0.45, 1e-15);
    assert_near(coord_prob_egreedy(q, 3, 0.3, 2), 0.45, 1e-15);
    assert_near(coord_prob_egreedy(q, 3, 0.3, 1), 0.1, 1e-15);
    /* softmax, tau 1, q = {0, ln 3}: 1/4 and 3/4; tau 2, q = {0, ln 9}: the same. */
    double q2[2] = {0.0, log(3.0)}, q3[2] = {0.0, log(9.0)};
    assert_near(coord_prob_softmax(q2, 2, 1.0, 1), 0.75, 1e-12);
    assert_near(coord_prob_softmax(q3, 2, 2.0, 0), 0.25, 1e-12);
    /* tau 0: greedy. */
    assert_near(coord_prob_softmax(q2, 2, 0.0, 1), 1.0, 0.0);
    /* sigma: p = {0.9, 0.25}; Dec 1 - 0.25, Inc 0.25 (+1e-6); with the uniform baseline
     * (2 and 4 actions) min(0.9 - 0.5, 0.25 - 0.25) = 0: Dec 1 (clipped), Inc 1e-6. */
    double p[2] = {0.9, 0.25};
    int n[2] = {2, 4};
    coord_params_t dec = coord_defaults(COORD_CA_DEC), inc = coord_defaults(COORD_CA_INC);
    assert_near(coord_ca_sigma(&dec, p, n, 2), 0.750001, 1e-15);
    assert_near(coord_ca_sigma(&inc, p, n, 2), 0.250001, 1e-15);
    dec.ca_uniform_baseline = inc.ca_uniform_baseline = 1;
    assert_near(coord_ca_sigma(&dec, p, n, 2), 1.0, 0.0);
    assert_near(coord_ca_sigma(&inc, p, n, 2), 1e-6, 1e-18);
    inc.ca_floor = 1e-3;
    assert_near(coord_ca_sigma(&inc, p, n, 2), 1e-3, 0.0);
    /* three agents: the minimum over all of them. */
    double p3[3] = {0.5, 0.2, 0.7};
    int n3[3] = {17, 17, 17};
    dec.ca_uniform_baseline = 0;
    assert_near(coord_ca_sigma(&dec, p3, n3, 3), 0.800001, 1e-15);
}

/* Two agents over phi(s) = [1, 0.5], phi(s') = [0.25, 1]; alpha 0.5, gamma 0.9, lambda 0.8,
 * accumulating traces. Agent 0 has 2 actions, agent 1 has 4.
 * Step 1: both take a = 0 in s, r = -1; all Q are 0, so delta = -1; sigma0 = 1:
 *   w_0 = [-0.5, -0.25] for both. The next actions (agent 0: a' = 1, agent 1: a' = 0) were
 *   chosen epsilon-greedily (eps 0.2) from Q(s', .) = 0, all tied: p = 1/2 and 1/4.
 *   Dec sigma = 1 - 1/4 + 1e-6 = 0.750001; Inc sigma = 0.250001.
 * Step 2: (s', a') -> r = -1, next s with a'' = 0; Q(s, 0) = -0.5 - 0.125 = -0.625.
 *   agent 0: Q(s', 1) = 0, delta = -1 + 0.9 * -0.625 = -1.5625; traces e_0 = 0.72 [1, 0.5],
 *            e_1 = [0.25, 1]; w_0 = [-0.5, -0.25] + 0.5 sigma delta e_0, w_1 = 0.5 sigma delta e_1.
 *   agent 1: Q(s', 0) = -0.125 - 0.25 = -0.375, delta = -1 - 0.5625 + 0.375 = -1.1875;
 *            e_0 = 0.72 [1, 0.5] + [0.25, 1] = [0.97, 1.36]. */
static void ca_two_steps(coord_kind_t kind, double sigma_expected)
{
    sarsa_params_t sp = {.alpha = 0.5, .gamma = 0.9, .lambda = 0.8};
    sarsa_t ag[2];
    assert_int_equal(sarsa_init(&ag[0], 2, N, &sp), RL_OK);
    assert_int_equal(sarsa_init(&ag[1], 4, N, &sp), RL_OK);
    coord_params_t cp = coord_defaults(kind);
    const float *look[1] = {PHI_T};
    double one[1] = {1.0}, ql[1][SARSA_MAX_ACTIONS];
    double sigma = cp.ca_sigma0;
    assert_near(sigma, 1.0, 0.0);
    double p[2], qs[2][SARSA_MAX_ACTIONS];
    int an[2] = {1, 0}, n[2] = {2, 4};
    for (int m = 0; m < 2; m++) {
        sarsa_values(&ag[m], PHI_T, 1.0, qs[m]);
        p[m] = coord_prob_egreedy(qs[m], n[m], 0.2, an[m]);
        sarsa_update(&ag[m], PHI_S, 1.0, 0, sigma * -1.0, 1, look, one, ql);
    }
    assert_near(p[0], 0.5, 1e-15);
    assert_near(p[1], 0.25, 1e-15);
    sigma = coord_ca_sigma(&cp, p, n, 2);
    assert_near(sigma, sigma_expected, 1e-15);
    for (int m = 0; m < 2; m++) {
        assert_near(ag[m].w[0], -0.5, 1e-7);
        assert_near(ag[m].w[1], -0.25, 1e-7);
    }
    const float *look2[1] = {PHI_S};
    double d0 = -1.0 + 0.9 * sarsa_value(&ag[0], PHI_S, 1.0, 0) - sarsa_value(&ag[0], PHI_T, 1.0, 1);
    double d1 = -1.0 + 0.9 * sarsa_value(&ag[1], PHI_S, 1.0, 0) - sarsa_value(&ag[1], PHI_T, 1.0, 0);
    assert_near(d0, -1.5625, 1e-7);
    assert_near(d1, -1.1875, 1e-7);
    sarsa_update(&ag[0], PHI_T, 1.0, 1, sigma * d0, 1, look2, one, ql);
    sarsa_update(&ag[1], PHI_T, 1.0, 0, sigma * d1, 1, look2, one, ql);
    double c0 = 0.5 * sigma_expected * -1.5625, c1 = 0.5 * sigma_expected * -1.1875;
    size_t st = ag[0].stride;
    assert_near(ag[0].w[0], -0.5 + c0 * 0.72, 1e-6);
    assert_near(ag[0].w[1], -0.25 + c0 * 0.36, 1e-6);
    assert_near(ag[0].w[st + 0], c0 * 0.25, 1e-6);
    assert_near(ag[0].w[st + 1], c0 * 1.0, 1e-6);
    assert_near(ag[1].w[0], -0.5 + c1 * 0.97, 1e-6);
    assert_near(ag[1].w[1], -0.25 + c1 * 1.36, 1e-6);
    for (int a = 1; a < 4; a++)
        assert_near(ag[1].w[a * st], 0.0, 0.0);
    sarsa_free(&ag[0]);
    sarsa_free(&ag[1]);
}

static void test_ca_dec_two_steps(void **state)
{
    (void)state;
    ca_two_steps(COORD_CA_DEC, 0.750001);
}

static void test_ca_inc_two_steps(void **state)
{
    (void)state;
    ca_two_steps(COORD_CA_INC, 0.250001);
}

/* Lenient, one agent with 2 actions, beta 0.75. Visit 1: phi(s) = [1, 0.5], a = 0, T = 1:
 *   Tbar = 1.5 / 1.5 = 1; T_0 = [1 - 0.25, 1 - 0.125] = [0.75, 0.875]; T_1 stays 1.
 * Visit 2: phi(s') = [0.25, 1], a = 0: Tbar = (0.1875 + 0.875) / 1.25 = 0.85;
 *   T_0 = [0.75 - 0.25 * 0.85 * 0.25, 0.875 - 0.25 * 0.85] = [0.696875, 0.6625].
 * Random stream: seed 42, whose first uniform is 0.0839 (checked from a copy). With k = 3 the
 * leniency at Tbar = 1 is 1 - e^-3 = 0.950 > 0.0839: delta < 0 is skipped. With k = 0.05 it is
 * 0.0488 < 0.0839: applied. delta > 0 is applied without a draw. */
static void lenient_fixture(coord_t *c, double k, double beta)
{
    coord_params_t p = coord_defaults(COORD_LENIENT);
    p.lenient_k = k;
    p.lenient_beta = beta;
    int n[1] = {2};
    assert_int_equal(coord_init(c, &p, 1, n, N), RL_OK);
    assert_int_equal((int)coord_bytes(c), 2 * N * 4);
}

static void test_lenient_temperatures_by_hand(void **state)
{
    (void)state;
    coord_t c;
    lenient_fixture(&c, 3.0, 0.75);
    rl_rng_t rng;
    rl_rng_seed(&rng, 42);
    double tbar;
    coord_lenient_visit(&c, 0, PHI_S, 0, 1.0, &rng, &tbar);
    assert_near(tbar, 1.0, 1e-12);
    assert_near(c.temp[0][0], 0.75, 1e-7);
    assert_near(c.temp[0][1], 0.875, 1e-7);
    assert_near(c.temp[0][2], 1.0, 0.0); /* phi 0 there: untouched */
    assert_near(c.temp[0][N + 0], 1.0, 0.0);
    assert_near(c.temp[0][N + 1], 1.0, 0.0);
    coord_lenient_visit(&c, 0, PHI_T, 0, 1.0, &rng, &tbar);
    assert_near(tbar, 0.85, 1e-7);
    assert_near(c.temp[0][0], 0.696875, 1e-7);
    assert_near(c.temp[0][1], 0.6625, 1e-7);
    coord_free(&c);

    /* beta 0: the full Tbar comes off; the clip at 0. Visit 1: T_0 = [0, 0.5]; visit 2 with
     * the same phi: Tbar = 0.25 / 1.5 = 1/6, T_0 = [max(0, -1/6), 0.5 - 1/12]. */
    lenient_fixture(&c, 3.0, 0.0);
    coord_lenient_visit(&c, 0, PHI_S, 0, 1.0, &rng, &tbar);
    assert_near(c.temp[0][0], 0.0, 1e-7);
    assert_near(c.temp[0][1], 0.5, 1e-7);
    coord_lenient_visit(&c, 0, PHI_S, 0, 1.0, &rng, &tbar);
    assert_near(tbar, 1.0 / 6.0, 1e-7);
    assert_near(c.temp[0][0], 0.0, 0.0);
    assert_near(c.temp[0][1], 0.5 - 1.0 / 12.0, 1e-7);
    coord_free(&c);
}

static void test_lenient_branches_fixed_stream(void **state)
{
    (void)state;
    rl_rng_t rng, copy;
    rl_rng_seed(&rng, 42);
    copy = rng;
    double u1 = rl_rng_uniform(&copy);
    assert_true(u1 > 0.0488 && u1 < 0.950); /* the stream the cases below rely on */
    coord_t c;
    double tbar;

    /* delta > 0: applied, no draw. */
    lenient_fixture(&c, 3.0, 0.75);
    assert_int_equal(coord_lenient_visit(&c, 0, PHI_S, 0, 0.5, &rng, &tbar), 1);
    rl_rng_t fresh;
    rl_rng_seed(&fresh, 42);
    assert_memory_equal(&rng, &fresh, sizeof rng);
    coord_free(&c);

    /* k = 3, delta < 0: leniency 0.950 > u1: skipped, one draw. */
    lenient_fixture(&c, 3.0, 0.75);
    assert_int_equal(coord_lenient_visit(&c, 0, PHI_S, 0, -0.5, &rng, &tbar), 0);
    assert_memory_equal(&rng, &copy, sizeof rng);
    assert_int_equal(c.skipped, 1);
    assert_int_equal(c.applied, 0);
    /* Next draw 0.379; leniency at Tbar = 0.85 is 1 - e^-2.55 = 0.922 > 0.379: skipped again;
     * delta = 0 counts as not positive. */
    assert_int_equal(coord_lenient_visit(&c, 0, PHI_T, 0, 0.0, &rng, &tbar), 0);
    assert_near(tbar, 0.85, 1e-7);
    coord_free(&c);

    /* k = 0.05, delta < 0: leniency 0.0488 < u1: applied. */
    rl_rng_seed(&rng, 42);
    lenient_fixture(&c, 0.05, 0.75);
    assert_int_equal(coord_lenient_visit(&c, 0, PHI_S, 0, -0.5, &rng, &tbar), 1);
    assert_int_equal(c.applied, 1);
    coord_free(&c);
}

/* ------------------------------------------------------------------ the runner */

/* A chain of three steps that alternates between x = 0 and x = 1. Agent 0 (2 actions) sets
 * component 0, agent 1 (3 actions) component 1. Rewards: agent 0 gets 0.4 for action 1 and -1
 * otherwise, agent 1 gets 0.2 for action 0 and -0.6 otherwise; the global reward is their sum. */
typedef struct {
    int t;
    double x;
} chain_t;

static void chain_reset(void *e, rl_rng_t *rng)
{
    (void)rng;
    chain_t *c = e;
    c->t = 0;
    c->x = 0.0;
}

static void chain_observe(const void *e, double *x) { *x = ((const chain_t *)e)->x; }

static double r0_of(double cmd) { return cmd == 1.0 ? 0.4 : -1.0; }
static double r1_of(double cmd) { return cmd == 0.0 ? 0.2 : -0.6; }

static void chain_step(void *e, const double *cmd, rl_rng_t *rng, env_step_t *out)
{
    (void)rng;
    chain_t *c = e;
    out->agent_reward[0] = r0_of(cmd[0]);
    out->agent_reward[1] = r1_of(cmd[1]);
    out->reward = out->agent_reward[0] + out->agent_reward[1];
    c->t++;
    c->x = 1.0 - c->x;
    out->terminal = c->t >= 3;
    out->goal = out->terminal;
}

static const env_ops_t CHAIN_OPS = {chain_reset, chain_observe, chain_step};

#define ALPHA 0.3
#define GAMMA 0.9
#define LAMBDA 0.7
#define EPS 0.4
#define EPISODES 4

/* The reference: SARSA(lambda) in double over phi(0) = [1, e^-2], phi(1) = [e^-2, 1],
 * Q = w . phi, accumulating traces of the raw features, the double trace step before the
 * weight step when twice is set, delta = r - Q(s, a) at the terminal step; the same random
 * draws in the same order as the runner: every agent's selection, then each agent's lenient
 * draw (only when delta <= 0) in agent order. */
typedef struct {
    double w[2][3][2], e[2][3][2], T[2][3][2];
} ref_t;

static double ref_q(const ref_t *r, int m, int a, const double *phi)
{
    return r->w[m][a][0] * phi[0] + r->w[m][a][1] * phi[1];
}

static void ref_trace_step(ref_t *r, int m, int n, int a, const double *phi)
{
    for (int b = 0; b < n; b++)
        for (int i = 0; i < 2; i++)
            r->e[m][b][i] = GAMMA * LAMBDA * r->e[m][b][i] + (b == a ? phi[i] : 0.0);
}

static void reference(coord_params_t cp, int twice, uint64_t seed, ref_t *r, long *skips)
{
    static const int n[2] = {2, 3};
    double g = exp(-2.0);
    double phis[2][2] = {{1.0, g}, {g, 1.0}};
    memset(r, 0, sizeof *r);
    for (int m = 0; m < 2; m++)
        for (int a = 0; a < 3; a++)
            r->T[m][a][0] = r->T[m][a][1] = 1.0;
    rl_rng_t rng;
    rl_rng_seed(&rng, seed);
    int ca = cp.kind == COORD_CA_DEC || cp.kind == COORD_CA_INC;
    *skips = 0;
    for (int ep = 0; ep < EPISODES; ep++) {
        memset(r->e, 0, sizeof r->e);
        int x = 0, a[2], an[2];
        double q[3];
        for (int m = 0; m < 2; m++) {
            for (int b = 0; b < n[m]; b++)
                q[b] = ref_q(r, m, b, phis[x]);
            a[m] = select_egreedy(q, n[m], EPS, &rng);
        }
        double sigma = ca ? cp.ca_sigma0 : 1.0;
        for (int t = 0; t < 3; t++) {
            double rew[2] = {r0_of(a[0]), r1_of(a[1])};
            int x1 = 1 - x, terminal = t == 2;
            double p[2];
            for (int m = 0; m < 2; m++) {
                for (int b = 0; b < n[m]; b++)
                    q[b] = ref_q(r, m, b, phis[x1]);
                an[m] = select_egreedy(q, n[m], EPS, &rng);
                /* The epsilon-greedy probability of the chosen action, from the definition. */
                int greedy = 1, ties = 0;
                double qmax = q[0];
                for (int b = 1; b < n[m]; b++)
                    qmax = q[b] > qmax ? q[b] : qmax;
                for (int b = 0; b < n[m]; b++)
                    ties += q[b] == qmax;
                greedy = q[an[m]] == qmax;
                p[m] = EPS / n[m] + (greedy ? (1.0 - EPS) / ties : 0.0);
            }
            double sigma_next = sigma;
            if (ca) {
                double mn = p[0] < p[1] ? p[0] : p[1];
                sigma_next = cp.kind == COORD_CA_DEC ? 1.0 - mn + 1e-6 : mn + 1e-6;
                sigma_next = sigma_next > 1.0 ? 1.0 : sigma_next;
            }
            for (int m = 0; m < 2; m++) {
                double boot = terminal ? 0.0 : GAMMA * ref_q(r, m, an[m], phis[x1]);
                double delta = rew[m] + boot - ref_q(r, m, a[m], phis[x]);
                const double *ph = phis[x];
                int apply = 1;
                if (cp.kind == COORD_LENIENT) {
                    double tb = (ph[0] * r->T[m][a[m]][0] + ph[1] * r->T[m][a[m]][1]) /
                                (ph[0] + ph[1]);
                    for (int i = 0; i < 2; i++) {
                        double v = r->T[m][a[m]][i] - (1.0 - cp.lenient_beta) * tb * ph[i];
                        r->T[m][a[m]][i] = v > 0.0 ? v : 0.0;
                    }
                    if (!(delta > 0.0))
                        apply = rl_rng_uniform(&rng) > 1.0 - exp(-cp.lenient_k * tb);
                }
                ref_trace_step(r, m, n[m], a[m], ph);
                if (!apply) {
                    (*skips)++;
                    continue;
                }
                if (twice)
                    ref_trace_step(r, m, n[m], a[m], ph);
                for (int b = 0; b < n[m]; b++)
                    for (int i = 0; i < 2; i++)
                        r->w[m][b][i] += ALPHA * sigma * delta * r->e[m][b][i];
            }
            sigma = sigma_next;
            x = x1;
            a[0] = an[0];
            a[1] = an[1];
        }
    }
}

static void run_against_reference(coord_params_t cp, int twice)
{
    rbf_grid_t grid;
    rbf_grid_init(&grid);
    assert_int_equal(rbf_grid_add_uniform(&grid, 2, 0.0, 1.0, 0.5), RL_OK);
    grid.normalised = 0;
    rl_agent_spec_t sp[2];
    memset(sp, 0, sizeof sp);
    for (int m = 0; m < 2; m++) {
        sp[m].nactions = m == 0 ? 2 : 3;
        sp[m].ncomp = 1;
        sp[m].comp[0] = m;
        sp[m].reward_index = m;
        for (int a = 0; a < sp[m].nactions; a++)
            sp[m].value[a][0] = a;
    }
    sarsa_params_t p = {.alpha = ALPHA, .gamma = GAMMA, .lambda = LAMBDA,
                        .double_trace = twice ? SARSA_DOUBLE_BEFORE : SARSA_DOUBLE_OFF};
    scheme_t s;
    assert_int_equal(scheme_init(&s, 2, sp, 2, rbf_padded(&grid), &p), RL_OK);
    assert_int_equal(scheme_set_coord(&s, &cp), RL_OK);
    exp_config_t cfg = {.episodes = EPISODES, .max_steps = 100, .explore = EXPLORE_EGREEDY,
                        .epsilon0 = EPS, .epsilon_decay = 1.0, .terminal_bootstrap = 0};
    chain_t chain;
    env_t env = {&CHAIN_OPS, &chain, 1, 2, 2};
    float *scratch = aligned_alloc(64, 3 * rbf_padded(&grid) * sizeof(float));
    exp_episode_t rec[EPISODES];
    rl_rng_t rng;
    rl_rng_seed(&rng, 7);
    assert_int_equal(exp_run(&cfg, &env, &grid, &s, &rng, scratch, rec), 3 * EPISODES);
    ref_t r;
    long skips;
    reference(cp, twice, 7, &r, &skips);
    for (int m = 0; m < 2; m++)
        for (int a = 0; a < sp[m].nactions; a++)
            for (int i = 0; i < 2; i++)
                assert_near(s.agent[m].learner.w[a * s.agent[m].learner.stride + i],
                            r.w[m][a][i], 1e-5);
    if (cp.kind == COORD_LENIENT) {
        assert_int_equal(s.coord.skipped, skips);
        /* Both branches were exercised. */
        assert_true(s.coord.skipped > 0);
        assert_true(s.coord.applied > 0);
        for (int m = 0; m < 2; m++)
            for (int a = 0; a < sp[m].nactions; a++)
                for (int i = 0; i < 2; i++)
                    assert_near(s.coord.temp[m][a * s.coord.stride + i], r.T[m][a][i], 1e-6);
    }
    free(scratch);
    scheme_free(&s);
}

static void test_runner_independent(void **state)
{
    (void)state;
    run_against_reference(coord_defaults(COORD_INDEPENDENT), 0);
    run_against_reference(coord_defaults(COORD_INDEPENDENT), 1);
}

static void test_runner_ca(void **state)
{
    (void)state;
    run_against_reference(coord_defaults(COORD_CA_DEC), 0);
    run_against_reference(coord_defaults(COORD_CA_INC), 1);
    coord_params_t p = coord_defaults(COORD_CA_DEC);
    p.ca_sigma0 = 0.0; /* the ball-pushing code's first update of an episode */
    run_against_reference(p, 1);
}

static void test_runner_lenient(void **state)
{
    (void)state;
    coord_params_t p = coord_defaults(COORD_LENIENT);
    p.lenient_k = 1.0;
    p.lenient_beta = 0.8;
    run_against_reference(p, 0);
    run_against_reference(p, 1); /* skipped steps take one trace step, applied ones two */
}

static void test_bad_parameters(void **state)
{
    (void)state;
    coord_params_t p = coord_defaults(COORD_LENIENT);
    p.lenient_beta = 1.5;
    assert_non_null(coord_check(&p));
    coord_t c;
    int n[1] = {2};
    assert_int_equal(coord_init(&c, &p, 1, n, N), RL_ERR_ARG);
    p = coord_defaults(COORD_LENIENT);
    p.lenient_k = 0.0;
    assert_non_null(coord_check(&p));
    p = coord_defaults(COORD_CA_DEC);
    p.ca_floor = -0.1;
    assert_non_null(coord_check(&p));
    assert_int_equal(coord_kind_parse("drl-ca-inc"), COORD_CA_INC);
    assert_int_equal(coord_kind_parse("drl-lenient"), COORD_LENIENT);
    assert_int_equal(coord_kind_parse("crl"), -1);
}

/* The sparse visit against the dense one on the same features (the inactive ones zero):
 * the same temperatures, Tbar and decisions over a random sequence. */
static void test_lenient_sparse_matches_dense(void **state)
{
    (void)state;
    rbf_grid_t g;
    rbf_grid_init(&g);
    rbf_grid_add_uniform(&g, 6, 0.0, 1.0, 0.5);
    rbf_grid_add_uniform(&g, 5, 0.0, 1.0, 0.5);
    assert_int_equal(rbf_grid_set_compact(&g, 1.4), RL_OK);
    size_t stride = rbf_padded(&g);
    coord_params_t p = coord_defaults(COORD_LENIENT);
    int n[1] = {3};
    coord_t cd, cs;
    assert_int_equal(coord_init(&cd, &p, 1, n, stride), RL_OK);
    assert_int_equal(coord_init(&cs, &p, 1, n, stride), RL_OK);
    float *phi = aligned_alloc(64, stride * sizeof(float));
    rl_rng_t rd, rs, pick;
    rl_rng_seed(&rd, 5);
    rl_rng_seed(&rs, 5);
    rl_rng_seed(&pick, 6);
    for (int step = 0; step < 200; step++) {
        double x[2] = {rl_rng_uniform(&pick), rl_rng_uniform(&pick)};
        int a = (int)(3 * rl_rng_uniform(&pick));
        double delta = rl_rng_uniform(&pick) - 0.7;
        rbf_features(&g, x, phi);
        rbf_active_t act;
        rbf_active(&g, x, &act);
        double td, ts;
        int ad = coord_lenient_visit(&cd, 0, phi, a, delta, &rd, &td);
        int as = coord_lenient_visit_sparse(&cs, 0, &act, a, delta, &rs, &ts);
        assert_int_equal(as, ad);
        assert_near(ts, td, 1e-5);
        for (size_t i = 0; i < 3 * stride; i++)
            assert_near(cs.temp[0][i], cd.temp[0][i], 1e-5);
    }
    free(phi);
    coord_free(&cd);
    coord_free(&cs);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_probabilities_by_hand),
    cmocka_unit_test(test_ca_dec_two_steps),
    cmocka_unit_test(test_ca_inc_two_steps),
    cmocka_unit_test(test_lenient_temperatures_by_hand),
    cmocka_unit_test(test_lenient_branches_fixed_stream),
    cmocka_unit_test(test_runner_independent),
    cmocka_unit_test(test_runner_ca),
    cmocka_unit_test(test_runner_lenient),
    cmocka_unit_test(test_bad_parameters),
    cmocka_unit_test(test_lenient_sparse_matches_dense))
