/* The experiment runner on the 3-D mountain car: same seed, same episodes; learning happens;
 * the authors' give-up guard scores what it cuts as the worst case; the authors' ball-pushing
 * conventions (zeroed first update, their softmax schedule). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"
#include <stdlib.h>
#include <string.h>

#include "../near.h"
#include "rl/experiment.h"
#include "sim/status.h"
#include "sim/mcar3d.h"

typedef struct {
    rbf_grid_t grid;
    scheme_t s;
    mcar3d_t car;
    env_t env;
    float *scratch;
    exp_config_t cfg;
} fixture_t;

static void fixture(fixture_t *f)
{
    memset(f, 0, sizeof *f);
    sarsa_fast_float_mode(); /* as drl-train's workers: subnormals would make this 17x slower */
    mcar3d_params_t p = mcar3d_params_paper();
    mcar3d_init(&f->car, &p);
    f->env = mcar3d_env(&f->car);
    rbf_grid_init(&f->grid);
    rbf_grid_add_uniform(&f->grid, 9, -1.2, 0.6, 0.5);
    rbf_grid_add_uniform(&f->grid, 6, -0.07, 0.07, 0.5);
    rbf_grid_add_uniform(&f->grid, 9, -1.2, 0.6, 0.5);
    rbf_grid_add_uniform(&f->grid, 6, -0.07, 0.07, 0.5);
    rl_agent_spec_t sp[2];
    memset(sp, 0, sizeof sp);
    for (int i = 0; i < 2; i++) {
        sp[i].nactions = 3;
        sp[i].ncomp = 1;
        sp[i].comp[0] = i;
        sp[i].reward_index = i;
        sp[i].value[1][0] = -1;
        sp[i].value[2][0] = 1;
    }
    sarsa_params_t sa = {.alpha = 0.2, .gamma = 0.99, .lambda = 0.95, .double_trace = SARSA_DOUBLE_BEFORE};
    assert_int_equal(scheme_init(&f->s, 2, sp, 2, rbf_padded(&f->grid), &sa), RL_OK);
    f->scratch = aligned_alloc(64, 3 * rbf_padded(&f->grid) * sizeof(float));
    f->cfg = (exp_config_t){.episodes = 20, .max_steps = 5000, .explore = EXPLORE_EGREEDY,
                            .epsilon0 = 0.06, .epsilon_decay = 0.99, .terminal_bootstrap = 1};
}

static void release(fixture_t *f)
{
    scheme_free(&f->s);
    free(f->scratch);
}

static long run(uint64_t seed, exp_episode_t *rec, int episodes, long giveup)
{
    fixture_t f;
    fixture(&f);
    f.cfg.episodes = episodes;
    f.cfg.giveup_total_steps = giveup;
    rl_rng_t rng;
    rl_rng_seed(&rng, seed);
    long steps = exp_run(&f.cfg, &f.env, &f.grid, &f.s, &rng, f.scratch, rec);
    release(&f);
    return steps;
}

static void test_same_seed_same_episodes(void **state)
{
    (void)state;
    exp_episode_t a[20], b[20], c[20];
    memset(a, 0, sizeof a);
    memset(b, 0, sizeof b);
    memset(c, 0, sizeof c);
    long sa = run(5, a, 20, 0), sb = run(5, b, 20, 0), sc = run(6, c, 20, 0);
    assert_true(sa == sb);
    assert_memory_equal(a, b, sizeof a);
    assert_true(sa != sc || memcmp(a, c, sizeof a) != 0);
}

static void test_learning_shortens_episodes(void **state)
{
    (void)state;
    exp_episode_t r[20];
    run(1, r, 20, 0);
    double late = 0;
    for (int e = 15; e < 20; e++)
        late += r[e].steps / 5.0;
    /* The first episode is a random walk of thousands of steps; after 15 episodes the car
     * reaches the goal in well under half of that. */
    assert_true(r[0].steps > 1000);
    assert_true(late < 0.5 * r[0].steps);
    /* Returns as the rewards define them: global -(steps - 1) at the goal, each agent's
     * return is no lower than the global one. */
    for (int e = 0; e < 20; e++) {
        if (r[e].goal)
            assert_near(r[e].global_return, -(r[e].steps - 1), 0.0);
        assert_true(r[e].agent_return[0] >= r[e].global_return);
        assert_true(r[e].agent_return[1] >= r[e].global_return);
        assert_near(r[e].explore, 0.06 * pow(0.99, e), 1e-12);
    }
}

static void test_giveup_guard(void **state)
{
    (void)state;
    exp_episode_t r[6];
    long steps = run(1, r, 6, 100);
    /* Episode 0 runs to its end (guard checked before each episode); every later one is cut
     * after one step and scored -max_steps. */
    assert_false(r[0].gave_up);
    for (int e = 1; e < 6; e++) {
        assert_true(r[e].gave_up);
        assert_int_equal(r[e].steps, 5000);
        assert_near(r[e].global_return, -5000.0, 0.0);
        assert_near(r[e].agent_return[1], -5000.0, 0.0);
    }
    assert_true(steps == r[0].steps + 5);
}

static int all_weights_zero(const scheme_t *s)
{
    for (int i = 0; i < s->nagents; i++) {
        const sarsa_t *l = &s->agent[i].learner;
        for (size_t k = 0; k < (size_t)l->nactions * l->stride; k++)
            if (l->w[k] != 0.0f)
                return 0;
    }
    return 1;
}

/* `episodes` episodes of at most `max_steps` steps from seed 3 in the fixture's configuration
 * but for what set(cfg, on) changes. Returns whether the weights are all still zero. */
static int short_run(void (*set)(exp_config_t *, int), int on, int max_steps, exp_episode_t *rec,
                     int episodes)
{
    fixture_t f;
    fixture(&f);
    f.cfg.max_steps = max_steps;
    f.cfg.episodes = episodes;
    set(&f.cfg, on);
    rl_rng_t rng;
    rl_rng_seed(&rng, 3);
    exp_run(&f.cfg, &f.env, &f.grid, &f.s, &rng, f.scratch, rec);
    int zero = all_weights_zero(&f.s);
    release(&f);
    return zero;
}

static void set_zero_first_update(exp_config_t *cfg, int on)
{
    cfg->zero_first_update = on;
}

static void test_zero_first_update(void **state)
{
    (void)state;
    /* One-step episodes: the only update of each is its first. With the authors' zeroed first
     * update the weights never move; without it the -1 rewards move them at once. */
    for (int zero = 0; zero <= 1; zero++) {
        exp_episode_t rec[3];
        int unmoved = short_run(set_zero_first_update, zero, 1, rec, 3);
        if (zero)
            assert_true(unmoved);
        else
            assert_false(unmoved);
    }
}

/* Softmax from tau0 = 2 with dec 1, on the authors' schedule or (authors = 0) the paper's. */
static void set_tau_schedule(exp_config_t *cfg, int authors)
{
    cfg->explore = EXPLORE_SOFTMAX;
    cfg->tau0 = 2.0;
    cfg->tau_dec = 1.0;
    cfg->tau_schedule = authors ? TAU_SCHEDULE_AUTHORS : TAU_SCHEDULE_PAPER;
}

static void test_authors_tau_schedule(void **state)
{
    (void)state;
    /* tau_e = tau0 * exp(ln(0.05) * dec * e / E): with dec 1 it falls to 5 % of tau0 by e = E;
     * the paper's form tau0 * exp(-dec * e / E) to exp(-1) = 36.8 %. */
    for (int kind = 0; kind <= 1; kind++) {
        exp_episode_t rec[4];
        short_run(set_tau_schedule, kind, 2, rec, 4);
        for (int e = 0; e < 4; e++)
            assert_near(rec[e].explore, kind ? 2.0 * pow(0.05, e / 4.0) : 2.0 * exp(-e / 4.0),
                        1e-12);
    }
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_same_seed_same_episodes),
    cmocka_unit_test(test_learning_shortens_episodes),
    cmocka_unit_test(test_giveup_guard),
    cmocka_unit_test(test_zero_first_update),
    cmocka_unit_test(test_authors_tau_schedule))
