/* Float policy files: round trip, the reference evaluator, and every way a file can be bad
 * (refused with the right status, nothing half-loaded, an old file never clobbered). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <unistd.h>
#include <zlib.h>

#include "../near.h"
#include "rl/qtab.h"
#include "sim/rng.h"
#include "sim/status.h"

static char dir[64];
static char path[128];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/test_qtab.XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    snprintf(path, sizeof path, "%s/p.qtab", dir);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

/* A DRL-shaped scheme over a 3 x 2 grid with random weights. */
static void make_scheme(scheme_t *s, rbf_grid_t *g)
{
    rbf_grid_init(g);
    rbf_grid_add_uniform(g, 3, -1.0, 1.0, 0.5);
    rbf_grid_add_uniform(g, 2, 0.0, 2.0, 0.7);
    rl_agent_spec_t sp[2];
    memset(sp, 0, sizeof sp);
    snprintf(sp[0].name, sizeof sp[0].name, "x");
    sp[0].nactions = 3;
    sp[0].ncomp = 1;
    sp[0].comp[0] = 0;
    sp[0].reward_index = 0;
    for (int a = 0; a < 3; a++)
        sp[0].value[a][0] = a - 1.0;
    snprintf(sp[1].name, sizeof sp[1].name, "y");
    sp[1].nactions = 2;
    sp[1].ncomp = 1;
    sp[1].comp[0] = 1;
    sp[1].reward_index = -1;
    sp[1].value[1][0] = 0.25;
    sarsa_params_t p = {.alpha = 0.1, .gamma = 1, .lambda = 0};
    assert_int_equal(scheme_init(s, 2, sp, 2, rbf_padded(g), &p), RL_OK);
    rl_rng_t r;
    rl_rng_seed(&r, 1);
    for (int i = 0; i < 2; i++) {
        sarsa_t *l = &s->agent[i].learner;
        for (size_t k = 0; k < (size_t)l->nactions * l->stride; k++)
            l->w[k] = (k % l->stride) < (size_t)g->nfeatures ? (float)rl_rng_normal(&r) : 0.0f;
    }
}

static long file_size(const char *p)
{
    FILE *f = fopen(p, "rb");
    if (!f)
        return -1;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fclose(f);
    return n;
}

/* make_scheme's scheme, its grid, and the policy q made of them ("mcar3d", "drl"). */
typedef struct {
    scheme_t s;
    rbf_grid_t g;
    qtab_t q;
} policy_t;

/* A policy_t, saved to path. */
static void save_policy(policy_t *p)
{
    make_scheme(&p->s, &p->g);
    assert_int_equal(qtab_from_scheme(&p->q, "mcar3d", "drl", &p->g, &p->s), RL_OK);
    assert_int_equal(qtab_save(path, &p->q), RL_OK);
}

static void free_policy(policy_t *p)
{
    qtab_free(&p->q);
    scheme_free(&p->s);
}

static void test_round_trip_and_reference_values(void **state)
{
    (void)state;
    policy_t p;
    save_policy(&p);
    qtab_t back;
    /* Header 8+4+16+16+16, dims (4+3*16) + (4+2*16), agents (16+4+4+4+4+3*8) + (16+4+4+4+4+
     * 2*8), weights 4*(3*6 + 2*6), crc 4. */
    assert_int_equal(file_size(path), 60 + 52 + 36 + 56 + 48 + 120 + 4);
    assert_int_equal(qtab_load(path, &back), RL_OK);
    assert_string_equal(back.problem, "mcar3d");
    assert_string_equal(back.scheme, "drl");
    assert_int_equal(back.nagents, 2);
    assert_int_equal(back.grid.nfeatures, 6);
    assert_int_equal(back.agent[1].reward_index, -1);
    assert_near(back.agent[1].value[1][0], 0.25, 0.0);
    assert_memory_equal(back.w[0], p.q.w[0], 3 * 6 * sizeof(float));
    /* The double reference against the learner's own float evaluation. */
    float phi[RBF_BLOCK] __attribute__((aligned(64)));
    double x[2] = {0.3, 1.7}, ref[3], fl[3];
    double sc = rbf_features(&p.g, x, phi);
    qtab_values(&back, 0, x, ref);
    sarsa_values(&p.s.agent[0].learner, phi, sc, fl);
    for (int a = 0; a < 3; a++)
        assert_near(ref[a], fl[a], 1e-5);
    qtab_free(&back);
    free_policy(&p);
}

static void corrupt_byte(long off)
{
    FILE *f = fopen(path, "r+b");
    fseek(f, off, SEEK_SET);
    int c = fgetc(f);
    fseek(f, off, SEEK_SET);
    fputc(c ^ 0x10, f);
    fclose(f);
}

static void test_bad_files_are_refused(void **state)
{
    (void)state;
    policy_t p;
    save_policy(&p);
    qtab_t back;
    long n = file_size(path);

    corrupt_byte(n - 20); /* a weight */
    assert_int_equal(qtab_load(path, &back), RL_ERR_CHECKSUM);
    assert_null(back.w[0]);
    qtab_save(path, &p.q);
    corrupt_byte(0); /* the magic */
    assert_int_equal(qtab_load(path, &back), RL_ERR_FORMAT);
    qtab_save(path, &p.q);
    assert_int_equal(truncate(path, n - 30), 0);
    assert_int_equal(qtab_load(path, &back), RL_ERR_TRUNCATED);
    assert_int_equal(truncate(path, 20), 0);
    assert_int_equal(qtab_load(path, &back), RL_ERR_TRUNCATED);
    assert_int_equal(qtab_load("/nonexistent/p.qtab", &back), RL_ERR_IO);

    /* A save that cannot complete leaves the previous file as it was. */
    qtab_save(path, &p.q);
    char bad[160];
    snprintf(bad, sizeof bad, "%s/missing-dir/p.qtab", dir);
    assert_int_equal(qtab_save(bad, &p.q), RL_ERR_IO);
    assert_int_equal(qtab_load(path, &back), RL_OK);
    qtab_free(&back);
    free_policy(&p);
}

/* A compact or tile-coded policy is a version 2 file carrying its kind and parameters; it loads
 * as the same representation, and its double reference values agree with the learner's sparse
 * float evaluation. */
static void round_trip_compact(int tiles)
{
    policy_t p;
    make_scheme(&p.s, &p.g);
    rbf_grid_t g = p.g;
    assert_int_equal(tiles ? rbf_grid_set_tiles(&g, 3, 1.5) : rbf_grid_set_compact(&g, 1.2),
                     RL_OK);
    /* A tile grid has more weights than the scheme made for the dense one: a new scheme. */
    scheme_free(&p.s);
    rl_agent_spec_t sp[1];
    memset(sp, 0, sizeof sp);
    snprintf(sp[0].name, sizeof sp[0].name, "x");
    sp[0].nactions = 2;
    sp[0].ncomp = 1;
    sarsa_params_t sprm = {.alpha = 0.1, .gamma = 1, .lambda = 0};
    assert_int_equal(scheme_init(&p.s, 1, sp, 1, rbf_padded(&g), &sprm), RL_OK);
    sarsa_t *l = &p.s.agent[0].learner;
    for (size_t k = 0; k < 2 * l->stride; k++)
        l->w[k] = (k % l->stride) < (size_t)g.nfeatures ? (float)(k % 7) - 3.0f : 0.0f;
    assert_int_equal(qtab_from_scheme(&p.q, "mcar3d", "drl", &g, &p.s), RL_OK);
    assert_int_equal(qtab_save(path, &p.q), RL_OK);
    FILE *f = fopen(path, "rb");
    unsigned char head[12];
    assert_int_equal(fread(head, 1, 12, f), 12);
    fclose(f);
    assert_int_equal(head[8], 2); /* version 2 */
    qtab_t back;
    assert_int_equal(qtab_load(path, &back), RL_OK);
    assert_int_equal(back.grid.kind, tiles ? RBF_TILES : RBF_COMPACT);
    assert_int_equal(back.grid.nfeatures, g.nfeatures);
    if (tiles) {
        assert_int_equal(back.grid.ntilings, 3);
        assert_near(back.grid.tile_width, 1.5, 0.0);
    } else {
        assert_near(back.grid.support, 1.2, 0.0);
    }
    double xs[3][2] = {{0.3, 1.7}, {-1.0, 0.0}, {2.0, 5.0}};
    for (int t = 0; t < 3; t++) {
        rbf_active_t a;
        rbf_active(&back.grid, xs[t], &a);
        double ref[2], fl[2];
        qtab_values(&back, 0, xs[t], ref);
        sarsa_values_sparse(l, &a, fl);
        for (int b = 0; b < 2; b++)
            assert_near(ref[b], fl[b], 1e-5);
    }
    qtab_free(&back);
    free_policy(&p);
}

/* The saved file's bytes with the 16 bytes at off replaced by fill and the CRC made right
 * again: a file a careless writer (not qtab_save) could make. */
static int parse_with_name(long off, const char fill[16], qtab_t *back)
{
    long n = file_size(path);
    uint8_t *b = malloc((size_t)n);
    FILE *f = fopen(path, "rb");
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    memcpy(b + off, fill, 16);
    uint32_t crc = (uint32_t)crc32(0L, b, (uInt)(n - 4));
    for (int k = 0; k < 4; k++)
        b[n - 4 + k] = (uint8_t)(crc >> (8 * k));
    int st = qtab_parse(b, (size_t)n, back);
    free(b);
    return st;
}

/* A name field without its terminating zero byte (16 x 'A') is a format error, not a name cut
 * to 15 letters; a field with one is read as it is. */
static void test_unterminated_names_are_refused(void **state)
{
    (void)state;
    policy_t p;
    save_policy(&p);
    qtab_t back;
    char a16[16], a15[16] = {0};
    memset(a16, 'A', 16);
    memset(a15, 'A', 15);
    assert_int_equal(parse_with_name(12, a16, &back), RL_ERR_FORMAT);      /* problem */
    assert_null(back.w[0]);
    assert_int_equal(parse_with_name(28, a16, &back), RL_ERR_FORMAT);      /* scheme */
    /* The first agent's name: after the header (60) and the two dimensions (52 + 36). */
    assert_int_equal(parse_with_name(60 + 52 + 36, a16, &back), RL_ERR_FORMAT);
    assert_int_equal(parse_with_name(12, a15, &back), RL_OK);
    assert_string_equal(back.problem, "AAAAAAAAAAAAAAA");
    qtab_free(&back);
    free_policy(&p);
}

static void test_compact_kinds_round_trip(void **state)
{
    (void)state;
    round_trip_compact(0);
    round_trip_compact(1);
}

/* qtab_check_weights names the first weight that is not finite or beyond +-QTAB_MAX_WEIGHT. */
static void test_weight_check(void **state)
{
    (void)state;
    policy_t p;
    save_policy(&p);
    char why[200] = "";
    assert_int_equal(qtab_check_weights(&p.q, why, sizeof why), RL_OK);
    p.q.w[0][0] = (float)QTAB_MAX_WEIGHT; /* the bound itself is fine */
    p.q.w[0][1] = (float)-QTAB_MAX_WEIGHT;
    assert_int_equal(qtab_check_weights(&p.q, why, sizeof why), RL_OK);
    p.q.w[1][2 * 6 - 1] = 3e38f; /* agent 1, action 1, feature 5 */
    p.q.w[1][6 + 5] = 3e38f;
    assert_int_equal(qtab_check_weights(&p.q, why, sizeof why), RL_ERR_FORMAT);
    assert_string_equal(why, "agent 1 action 1 feature 5: weight 3e+38; wants a finite number "
                             "within +-1e+06");
    p.q.w[0][7] = NAN; /* agent 0, action 1, feature 1: comes first */
    assert_int_equal(qtab_check_weights(&p.q, why, sizeof why), RL_ERR_FORMAT);
    assert_string_equal(why, "agent 0 action 1 feature 1: weight nan; wants a finite number "
                             "within +-1e+06");
    p.q.w[0][7] = -INFINITY;
    assert_int_equal(qtab_check_weights(&p.q, why, sizeof why), RL_ERR_FORMAT);
    assert_string_equal(why, "agent 0 action 1 feature 1: weight -inf; wants a finite number "
                             "within +-1e+06");
    free_policy(&p);
}

DRL_TEST_MAIN(setup, teardown,
    cmocka_unit_test(test_round_trip_and_reference_values),
    cmocka_unit_test(test_bad_files_are_refused),
    cmocka_unit_test(test_compact_kinds_round_trip),
    cmocka_unit_test(test_unterminated_names_are_refused),
    cmocka_unit_test(test_weight_check))
