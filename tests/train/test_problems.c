/* drl-train's ball-pushing problem against the paper's Table 3 and the authors' code: learning
 * parameters, action sets and the RBF grid (which live in host/train, not in the simulator). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include "../test_main.h"

#include "../near.h"
#include "problem.h"
#include "sim/ballpush_preset.h"

#define DEG (3.14159265358979323846 / 180.0)

static train_config_t configure(const char *scheme, const char *preset)
{
    train_config_t cfg;
    char err[256];
    if (problem_configure(problem_find("ballpush"), &cfg, scheme, preset, err, sizeof err))
        fail_msg("%s %s: %s", scheme, preset, err);
    return cfg;
}

static void test_ballpush_drl_paper(void **unused)
{
    train_config_t c = configure("drl", "paper");
    assert_near(c.sarsa.alpha, 0.3, 0);
    assert_near(c.sarsa.lambda, 0.9, 0);
    assert_near(c.sarsa.gamma, 0.99, 0);
    assert_near(c.exp.tau0, 1.0, 0);
    assert_near(c.exp.tau_dec, 10.0, 0);
    assert_int_equal(c.runs, 25);
    assert_int_equal(c.exp.episodes, 1000);
    assert_int_equal(c.nagents, 2);
    /* v_l: 7 speeds 0, 1/60, ..., 0.1 m/s; a_w: -2, 0, +2 deg/s per step. */
    assert_int_equal(c.agents[0].nactions, 7);
    for (int a = 0; a < 7; a++)
        assert_near(c.agents[0].value[a][0], 0.1 * a / 6, 1e-15);
    assert_int_equal(c.agents[1].nactions, 3);
    for (int a = 0; a < 3; a++)
        assert_near(c.agents[1].value[a][0], (a - 1) * 2 * DEG, 1e-15);
    /* 5 cores per dimension; gamma and phi at the authors' -45, -15, 0, 15, 45 deg. */
    assert_int_equal(c.grid.ndims, BALLPUSH_NSTATE);
    assert_int_equal(c.grid.nfeatures, 625);
    static const double ang[5] = {-45, -15, 0, 15, 45};
    for (int k = 0; k < 5; k++) {
        assert_near(c.grid.centre[BALLPUSH_RHO][k], 0.25 * k, 1e-15);
        assert_near(c.grid.centre[BALLPUSH_GAMMA][k], ang[k] * DEG, 1e-15);
        assert_near(c.grid.centre[BALLPUSH_PHI][k], ang[k] * DEG, 1e-15);
        assert_near(c.grid.centre[BALLPUSH_VW][k], (-10 + 5 * k) * DEG, 1e-15);
    }
    assert_near(c.grid.sigma[BALLPUSH_RHO][0], 0.125, 1e-15);
    assert_near(c.grid.sigma[BALLPUSH_GAMMA][2], 11.25 * DEG, 1e-15);
    assert_near(c.grid.sigma[BALLPUSH_VW][4], 2.5 * DEG, 1e-15);
}

static void test_ballpush_crl_paper(void **unused)
{
    train_config_t c = configure("crl", "paper");
    assert_near(c.sarsa.alpha, 0.5, 0);
    assert_near(c.exp.tau0, 2.0, 0);
    assert_near(c.exp.tau_dec, 7.0, 0);
    assert_int_equal(c.nagents, 1);
    /* 5 speeds x 3 turns, speed major. */
    assert_int_equal(c.agents[0].nactions, 15);
    assert_near(c.agents[0].value[4][0], 0.025, 1e-15);
    assert_near(c.agents[0].value[4][1], 0.0, 0);
    assert_near(c.agents[0].value[14][0], 0.1, 1e-15);
    assert_near(c.agents[0].value[14][1], 2 * DEG, 1e-15);
}

static void test_ballpush_authors(void **unused)
{
    /* The authors' code: 5 v_l actions for DRL too, capped at 60 mm/s. */
    train_config_t c = configure("drl", "authors");
    assert_int_equal(c.agents[0].nactions, 5);
    assert_near(c.agents[0].value[4][0], 0.06, 1e-15);
    assert_int_equal(c.grid.nfeatures, 625);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_ballpush_drl_paper),
    cmocka_unit_test(test_ballpush_crl_paper),
    cmocka_unit_test(test_ballpush_authors))
