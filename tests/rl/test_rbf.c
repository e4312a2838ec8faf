/* RBF grid: centres and widths, and feature values against hand computation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"

#include "../near.h"
#include "rl/rbf.h"
#include "sim/status.h"

static void test_uniform_centres_as_the_authors(void **state)
{
    (void)state;
    rbf_grid_t g;
    rbf_grid_init(&g);
    /* Mountain-car positions: 9 centres over [-1.2, 0.6], spacing 0.225, sigma 0.1125. */
    assert_int_equal(rbf_grid_add_uniform(&g, 9, -1.2, 0.6, 0.5), RL_OK);
    assert_near(g.centre[0][0], -1.2, 1e-15);
    assert_near(g.centre[0][4], -0.3, 1e-15);
    assert_near(g.centre[0][8], 0.6, 0.0);
    assert_near(g.sigma[0][3], 0.1125, 1e-15);
    /* Speeds: 6 over [-0.07, 0.07], sigma 0.014. */
    assert_int_equal(rbf_grid_add_uniform(&g, 6, -0.07, 0.07, 0.5), RL_OK);
    assert_near(g.centre[1][1], -0.042, 1e-15);
    assert_near(g.sigma[1][0], 0.014, 1e-15);
    rbf_grid_add_uniform(&g, 9, -1.2, 0.6, 0.5);
    rbf_grid_add_uniform(&g, 6, -0.07, 0.07, 0.5);
    assert_int_equal(g.nfeatures, 2916);
    assert_int_equal(rbf_padded(&g), 2928);
}

static void test_bad_grids_are_refused(void **state)
{
    (void)state;
    rbf_grid_t g;
    rbf_grid_init(&g);
    assert_int_equal(rbf_grid_add_uniform(&g, 1, 0, 1, 0.5), RL_ERR_ARG);
    assert_int_equal(rbf_grid_add_uniform(&g, 3, 1, 0, 0.5), RL_ERR_ARG);
    assert_int_equal(rbf_grid_add_uniform(&g, RBF_MAX_CORES + 1, 0, 1, 0.5), RL_ERR_LIMIT);
    double c[3] = {0, 2, 1}, s[3] = {1, 1, 1};
    assert_int_equal(rbf_grid_add_explicit(&g, 3, c, s), RL_ERR_ARG);
    for (int d = 0; d < RBF_MAX_DIMS; d++)
        assert_int_equal(rbf_grid_add_uniform(&g, 2, 0, 1, 0.5), RL_OK);
    assert_int_equal(rbf_grid_add_uniform(&g, 2, 0, 1, 0.5), RL_ERR_LIMIT);
}

static void test_features_by_hand(void **state)
{
    (void)state;
    /* Dim 0: centres 0, 1, 2 with sigma 0.5; dim 1: centres 0, 1 with sigma 0.5.
     * At x = (1, 0): g0 = [e^-2, 1, e^-2], g1 = [1, e^-2]; feature (k0, k1) = g0[k0] g1[k1]
     * at index 2 k0 + k1. */
    rbf_grid_t g;
    rbf_grid_init(&g);
    rbf_grid_add_uniform(&g, 3, 0.0, 2.0, 0.5);
    rbf_grid_add_uniform(&g, 2, 0.0, 1.0, 0.5);
    float phi[RBF_BLOCK];
    double x[2] = {1.0, 0.0};
    double scale = rbf_features(&g, x, phi);
    double e2 = exp(-2.0), e4 = exp(-4.0);
    double want[6] = {e2, e4, 1.0, e2, e2, e4};
    for (int i = 0; i < 6; i++)
        assert_near(phi[i], want[i], 1e-7);
    for (int i = 6; i < RBF_BLOCK; i++)
        assert_true(phi[i] == 0.0f);
    assert_near(scale, 1.0 / ((1 + 2 * e2) * (1 + e2)), 1e-12);
    g.normalised = 0;
    assert_near(rbf_features(&g, x, phi), 1.0, 0.0);
}

static void test_explicit_centres_and_widths(void **state)
{
    (void)state;
    /* Non-uniform centres (as the ball-pushing angles), one sigma per core. */
    rbf_grid_t g;
    rbf_grid_init(&g);
    double c[5] = {-45, -15, 0, 15, 45}, s[5] = {15, 7.5, 7.5, 7.5, 15};
    assert_int_equal(rbf_grid_add_explicit(&g, 5, c, s), RL_OK);
    float phi[RBF_BLOCK];
    double x = 7.5;
    rbf_features(&g, &x, phi);
    double want[5] = {exp(-0.5 * pow(52.5 / 15, 2)), exp(-0.5 * 9), exp(-0.5), exp(-0.5),
                      exp(-0.5 * pow(37.5 / 15, 2))};
    for (int i = 0; i < 5; i++)
        assert_near(phi[i], want[i], 1e-7);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_uniform_centres_as_the_authors),
    cmocka_unit_test(test_bad_grids_are_refused),
    cmocka_unit_test(test_features_by_hand),
    cmocka_unit_test(test_explicit_centres_and_widths))
