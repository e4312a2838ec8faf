/* RBF grid: centres and widths, and feature values against hand computation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"

#include <stdlib.h>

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

/* The compact kernel from its definition, per core: the Gaussian minus its value at R
 * spacings, zero from there on (the support decided in grid units, u = (x - c_0) / h). */
static double compact_ref(double x, double c0, int k, double sigma, double r, double h)
{
    double u = (x - c0) / h;
    if (!(k > u - r && k < u + r))
        return 0.0;
    double z = (x - (c0 + k * h)) / sigma, zr = r * h / sigma;
    double v = exp(-0.5 * z * z) - exp(-0.5 * zr * zr);
    return v > 0.0 ? v : 0.0;
}

static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* A 4-D grid like the mountain car's (9, 6, 9, 6 cores) in small units. */
static void mcar_like_grid(rbf_grid_t *g)
{
    rbf_grid_init(g);
    rbf_grid_add_uniform(g, 9, -1.2, 0.6, 0.5);
    rbf_grid_add_uniform(g, 6, -0.07, 0.07, 0.5);
    rbf_grid_add_uniform(g, 9, -1.2, 0.6, 0.5);
    rbf_grid_add_uniform(g, 6, -0.07, 0.07, 0.5);
}

/* A state: uniform in the range, or on an edge, a core, half-way between cores or beyond the
 * range, per dimension. */
static double pick_coord(const rbf_grid_t *g, int d, unsigned *seed)
{
    int n = g->ncores[d];
    double lo = g->centre[d][0], hi = g->centre[d][n - 1], h = (hi - lo) / (n - 1);
    int kind = rand_r(seed) % 6, k = rand_r(seed) % n;
    double u = rand_r(seed) / (double)RAND_MAX;
    switch (kind) {
    case 0: return lo;
    case 1: return hi;
    case 2: return g->centre[d][k];
    case 3: return lo + (k + 0.5) * h;
    case 4: return u < 0.5 ? lo - u * h : hi + u * h;
    default: return lo + u * (hi - lo);
    }
}

/* For every cell of the grid the reference feature, product over dimensions; Q of random
 * weights over all cells (the weights outside the support zeroed) against Q over the listed
 * active cells, which must be exactly the cells with a nonzero feature. */
static void check_active_against_dense(rbf_grid_t *g, double r)
{
    assert_int_equal(rbf_grid_set_compact(g, r), RL_OK);
    int nf = g->nfeatures;
    static double w[6000], ref[6000];
    unsigned seed = 7;
    for (int i = 0; i < nf; i++)
        w[i] = rand_r(&seed) / (double)RAND_MAX - 0.5;
    for (int trial = 0; trial < 300; trial++) {
        double x[RBF_MAX_DIMS];
        for (int d = 0; d < g->ndims; d++)
            x[d] = pick_coord(g, d, &seed);
        double total = 0.0, q_dense = 0.0;
        int nsupport = 0;
        for (int idx = 0; idx < nf; idx++) {
            int rem = idx;
            double phi = 1.0;
            for (int d = g->ndims - 1; d >= 0; d--) {
                int k = rem % g->ncores[d];
                rem /= g->ncores[d];
                int n = g->ncores[d];
                double h = (g->centre[d][n - 1] - g->centre[d][0]) / (n - 1);
                double xc = clampd(x[d], g->centre[d][0], g->centre[d][n - 1]);
                phi *= compact_ref(xc, g->centre[d][0], k, g->sigma[d][k], r, h);
            }
            ref[idx] = phi;
            total += phi;
            nsupport += phi > 0.0;
            q_dense += (phi > 0.0 ? w[idx] : 0.0) * phi;
        }
        rbf_active_t a;
        rbf_active(g, x, &a);
        assert_int_equal(a.n, nsupport);
        assert_true(a.n <= g->max_active);
        double q_active = 0.0;
        for (int j = 0; j < a.n; j++) {
            assert_true(j == 0 || a.idx[j] > a.idx[j - 1]);
            assert_true(ref[a.idx[j]] > 0.0);
            assert_near(a.val[j], ref[a.idx[j]], 1e-7);
            q_active += w[a.idx[j]] * a.val[j];
        }
        assert_near(a.q_scale, 1.0 / total, 1e-9 / total);
        assert_near(q_active * a.q_scale, q_dense / total, 1e-6);
        /* The dense vector of the compact kind is the same set scattered. */
        static float phi[6016];
        assert_near(rbf_features(g, x, phi), a.q_scale, 0.0);
        for (int idx = 0; idx < nf; idx++)
            assert_near(phi[idx], ref[idx], 1e-7);
    }
}

static void test_compact_active_cells_against_dense(void **state)
{
    (void)state;
    rbf_grid_t g;
    mcar_like_grid(&g);
    check_active_against_dense(&g, 1.0);
    mcar_like_grid(&g);
    check_active_against_dense(&g, 1.5);
    rbf_grid_t g3;
    rbf_grid_init(&g3);
    rbf_grid_add_uniform(&g3, 5, 0.0, 1.0, 0.5);
    rbf_grid_add_uniform(&g3, 7, -2.0, 2.0, 0.3);
    rbf_grid_add_uniform(&g3, 3, 10.0, 11.0, 0.8);
    check_active_against_dense(&g3, 2.2);
}

static void test_compact_by_hand(void **state)
{
    (void)state;
    /* Cores 0, 1, 2 (h = 1, sigma 0.5), R = 1: at x = 0.25 cores 0 and 1 are active with
     * e^-0.125 - e^-2 and e^-1.125 - e^-2; core 2 at distance 1.75 is not. At x = 1 only core
     * 1 (cores 0 and 2 sit on the support's edge, value 0). */
    rbf_grid_t g;
    rbf_grid_init(&g);
    rbf_grid_add_uniform(&g, 3, 0.0, 2.0, 0.5);
    assert_int_equal(rbf_grid_set_compact(&g, 1.0), RL_OK);
    assert_int_equal(g.max_active, 2);
    rbf_active_t a;
    double x = 0.25;
    rbf_active(&g, &x, &a);
    assert_int_equal(a.n, 2);
    assert_int_equal(a.idx[0], 0);
    assert_int_equal(a.idx[1], 1);
    double v0 = exp(-0.125) - exp(-2.0), v1 = exp(-1.125) - exp(-2.0);
    assert_near(a.val[0], v0, 1e-7);
    assert_near(a.val[1], v1, 1e-7);
    assert_near(a.q_scale, 1.0 / (v0 + v1), 1e-12);
    x = 1.0;
    rbf_active(&g, &x, &a);
    assert_int_equal(a.n, 1);
    assert_int_equal(a.idx[0], 1);
    x = 5.0; /* beyond the range: evaluated at 2 */
    rbf_active(&g, &x, &a);
    assert_int_equal(a.n, 1);
    assert_int_equal(a.idx[0], 2);
}

static void test_tiles_by_hand(void **state)
{
    (void)state;
    /* Dim 0: 3 cores on [0, 2] (h = 1); dim 1: 2 cores on [0, 1]. 4 tilings of width 1:
     * ntiles = floor(2 / 1 + 3/4) + 1 = 3 and floor(1 + 3/4) + 1 = 2, 6 tiles per tiling.
     * Offsets (t (2d + 1) mod 4) / 4: dim 0 0, .25, .5, .75; dim 1 0, .75, .5, .25.
     * x = (0.6, 0.3): tiling 0 tile (0, 0) -> 0; tiling 1 (floor .85, floor 1.05) = (0, 1) ->
     * 6 + 1 = 7; tiling 2 (floor 1.1, floor .8) = (1, 0) -> 12 + 2 = 14; tiling 3
     * (floor 1.35, floor .55) = (1, 0) -> 18 + 2 = 20. */
    rbf_grid_t g;
    rbf_grid_init(&g);
    rbf_grid_add_uniform(&g, 3, 0.0, 2.0, 0.5);
    rbf_grid_add_uniform(&g, 2, 0.0, 1.0, 0.5);
    assert_int_equal(rbf_grid_set_tiles(&g, 4, 1.0), RL_OK);
    assert_int_equal(g.ntiles[0], 3);
    assert_int_equal(g.ntiles[1], 2);
    assert_int_equal(g.nfeatures, 24);
    rbf_active_t a;
    double x[2] = {0.6, 0.3};
    rbf_active(&g, x, &a);
    assert_int_equal(a.n, 4);
    int want[4] = {0, 7, 14, 20};
    for (int t = 0; t < 4; t++) {
        assert_int_equal(a.idx[t], want[t]);
        assert_near(a.val[t], 1.0, 0.0);
    }
    assert_near(a.q_scale, 0.25, 0.0);
    /* The far corner (2, 1): tiling 0 (2, 1) -> 5; tiling 3 (floor 2.75, floor 1.25) -> 23. */
    double y[2] = {2.0, 1.0};
    rbf_active(&g, y, &a);
    assert_int_equal(a.idx[0], 5);
    assert_int_equal(a.idx[3], 23);
    float phi[32];
    assert_near(rbf_features(&g, y, phi), 0.25, 0.0);
    int ones = 0;
    for (int i = 0; i < 32; i++)
        ones += phi[i] == 1.0f;
    assert_int_equal(ones, 4);
    assert_true(phi[5] == 1.0f && phi[23] == 1.0f);
}

static void test_compact_kinds_refuse_bad_grids(void **state)
{
    (void)state;
    rbf_grid_t g;
    rbf_grid_init(&g);
    double c[5] = {-45, -15, 0, 15, 45}, s[5] = {15, 7.5, 7.5, 7.5, 15};
    rbf_grid_add_explicit(&g, 5, c, s);
    assert_int_equal(rbf_grid_set_compact(&g, 1.0), RL_ERR_ARG); /* not evenly spaced */
    assert_int_equal(rbf_grid_set_tiles(&g, 8, 2.0), RL_ERR_ARG);
    mcar_like_grid(&g);
    assert_int_equal(rbf_grid_set_compact(&g, 0.5), RL_ERR_ARG);
    assert_int_equal(rbf_grid_set_compact(&g, 8.5), RL_ERR_ARG);
    assert_int_equal(rbf_grid_set_compact(&g, 3.0), RL_ERR_LIMIT); /* 6^4 > RBF_MAX_ACTIVE */
    assert_int_equal(rbf_grid_set_tiles(&g, 0, 2.0), RL_ERR_ARG);
    assert_int_equal(rbf_grid_set_tiles(&g, RBF_MAX_TILINGS + 1, 2.0), RL_ERR_ARG);
    assert_int_equal(rbf_grid_set_tiles(&g, 8, 0.0), RL_ERR_ARG);
    assert_int_equal(rbf_grid_set_tiles(&g, 8, 2.0), RL_OK);
    assert_int_equal(rbf_grid_set_compact(&g, 1.0), RL_ERR_ARG); /* already tiles */
    assert_int_equal(rbf_grid_add_uniform(&g, 3, 0, 1, 0.5), RL_ERR_ARG);
    assert_int_equal(rbf_kind_parse("tiles"), RBF_TILES);
    assert_int_equal(rbf_kind_parse("hat"), -1);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_uniform_centres_as_the_authors),
    cmocka_unit_test(test_bad_grids_are_refused),
    cmocka_unit_test(test_features_by_hand),
    cmocka_unit_test(test_explicit_centres_and_widths),
    cmocka_unit_test(test_compact_active_cells_against_dense),
    cmocka_unit_test(test_compact_by_hand),
    cmocka_unit_test(test_tiles_by_hand),
    cmocka_unit_test(test_compact_kinds_refuse_bad_grids))
