/* qeval: the Gaussian table, float32 conversion, and the fixed-point Q values and greedy
 * actions against the double-precision reference qtab_values, on synthetic policies. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>
#include "../test_main.h"

#include "export/polgen.h"
#include "export/polx.h"
#include "fw/crc.h"
#include "fw/qeval.h"
#include "sim/status.h"

#include "../../firmware/qeval/internal.h"
#include "../../firmware/qeval/mac.h"

static void test_table_matches_libm(void **state)
{
    (void)state;
    for (uint16_t i = 0; i < QEVAL_TABLE_LEN; i++) {
        double z = i / 64.0;
        double v = fmin(65535.0, nearbyint(65536.0 * exp(-0.5 * z * z)));
        assert_int_equal(qeval_table_entry(i), (uint16_t)v);
        /* falling, and by little enough for the 16-bit interpolation in gauss.h */
        if (i + 1u < QEVAL_TABLE_LEN) {
            assert_true(qeval_table_entry(i) >= qeval_table_entry((uint16_t)(i + 1u)));
            assert_true(qeval_table_entry(i) - qeval_table_entry((uint16_t)(i + 1u)) <=
                        (int)QEVAL_TABLE_MAX_STEP);
        }
    }
}

static void test_gauss_error(void **state)
{
    (void)state;
    double worst = 0;
    for (uint32_t z = 0; z < (QEVAL_ZMAX << 12) + 100; z++) {
        double zz = z / 4096.0;
        double ref = 65536.0 * exp(-0.5 * zz * zz);
        double e = fabs(qeval_gauss_uq16(z) - fmin(ref, 65535.0));
        worst = fmax(worst, e);
    }
    printf("gauss: worst error %.2f LSB of uq0.16\n", worst);
    assert_true(worst <= 3.5);
}

static uint32_t bits_of(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return b;
}

static void test_fix_from_f32(void **state)
{
    (void)state;
    int32_t x;
    const float vals[] = {0.0f, 1.0f, -1.0f, 0.3f, -0.7853982f, 1e-30f, 123.456f, -5e-4f, 1e9f};
    const int8_t shifts[] = {0, 14, 20, -3, 5};
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++)
        for (size_t k = 0; k < sizeof shifts; k++) {
            assert_int_equal(qeval_fix_from_f32(bits_of(vals[i]), shifts[k], &x), QEVAL_OK);
            double ref = nearbyint(ldexp((double)vals[i], shifts[k]));
            if (ref > POL_X_LIMIT)
                ref = POL_X_LIMIT;
            if (ref < -POL_X_LIMIT)
                ref = -POL_X_LIMIT;
            assert_true(fabs(x - ref) <= 1.0); /* half-way cases may round either way */
        }
    assert_int_equal(qeval_fix_from_f32(bits_of(NAN), 3, &x), QEVAL_ERR_ARG);
    assert_int_equal(qeval_fix_from_f32(bits_of(INFINITY), 3, &x), QEVAL_ERR_ARG);
}

typedef struct {
    qtab_t q;
    uint8_t *pol;
    size_t len;
} fixture_t;

static void make(fixture_t *f, const char *shape, uint16_t gmin)
{
    assert_int_equal(polgen_make(&f->q, shape, 42), RL_OK);
    polx_opts_t o;
    polx_default_opts(&o, &f->q);
    o.gmin = gmin;
    assert_int_equal(polx_build(&f->q, &o, &f->pol, &f->len), RL_OK);
}

static void unmake(fixture_t *f)
{
    free(f->pol);
    qtab_free(&f->q);
}

/* The documented bound: |Q_fix - Q_ref| <= ABS + REL * max|w| (LSB). */
static void check_bound(const char *shape, long nstates)
{
    fixture_t f;
    make(&f, shape, 0);
    float *s;
    long n = polx_random_states(&f.q, nstates, 7, &s);
    polx_report_t r;
    assert_int_equal(polx_compare(&f.q, f.pol, f.len, s, n, &r), RL_OK);
    free(s);
    long ok = r.states - r.nofeature;
    printf("%s: %ld states, max err %.3f LSB (%.2e of max|w|), mean %.3f LSB, agreement %.3f %%\n",
           shape, r.states, r.max_err_lsb, r.max_err_rel, r.mean_err_lsb,
           100.0 * r.agree_all / (double)ok);
    assert_int_equal(r.nofeature, 0);
    assert_true(r.max_err_lsb <= QEVAL_BOUND_ABS_LSB + QEVAL_BOUND_REL * 32767.0);
    assert_true(r.max_err_rel <= QEVAL_BOUND_REL + QEVAL_BOUND_ABS_LSB / 16384.0);
    unmake(&f);
}

static void test_bound_drl_ballpush(void **state) { (void)state; check_bound("drl-ballpush", 5000); }
static void test_bound_crl_ballpush(void **state) { (void)state; check_bound("crl-ballpush", 5000); }
static void test_bound_tiny(void **state) { (void)state; check_bound("tiny", 20000); }
static void test_bound_mcar(void **state) { (void)state; check_bound("mcar-drl", 300); }

static void agreement(const char *shape, uint16_t gmin, double min_pct)
{
    fixture_t f;
    make(&f, shape, gmin);
    float *s;
    long n = polx_random_states(&f.q, 20000, 11, &s);
    polx_report_t r;
    assert_int_equal(polx_compare(&f.q, f.pol, f.len, s, n, &r), RL_OK);
    free(s);
    double pct = 100.0 * r.agree_all / (double)(r.states - r.nofeature);
    printf("%s gmin %u: greedy agreement %.3f %% on %ld random states\n", shape, gmin, pct,
           r.states);
    assert_true(pct >= min_pct);
    unmake(&f);
}

static void test_agreement_drl(void **state) { (void)state; agreement("drl-ballpush", 0, 99.9); }
static void test_agreement_crl(void **state) { (void)state; agreement("crl-ballpush", 0, 99.9); }

/* The fixture of the decision tests: a policy built (make) and opened, its work area and
 * result. The setups differ in the policy; one teardown frees them all. */
typedef struct {
    fixture_t f;
    qeval_policy_t p;
    qeval_work_t w;
    qeval_result_t r;
} opened_t;

static int open_fixture(void **state, opened_t *o)
{
    assert_int_equal(qeval_open(&o->p, FW_ADDR_OF(o->f.pol), (uint32_t)o->f.len), QEVAL_OK);
    *state = o;
    return 0;
}

/* the synthetic DRL ball-pushing policy, gmin 0 */
static int setup_drl(void **state)
{
    opened_t *o = calloc(1, sizeof *o);
    assert_non_null(o);
    make(&o->f, "drl-ballpush", 0);
    return open_fixture(state, o);
}

/* the same shape with every weight -3: every action ties */
static int setup_drl_ties(void **state)
{
    opened_t *o = calloc(1, sizeof *o);
    assert_non_null(o);
    fixture_t *f = &o->f;
    assert_int_equal(polgen_make(&f->q, "drl-ballpush", 1), RL_OK);
    for (int i = 0; i < f->q.nagents; i++)
        for (int k = 0; k < f->q.grid.nfeatures * f->q.agent[i].nactions; k++)
            f->q.w[i][k] = -3.0f;
    polx_opts_t opt;
    polx_default_opts(&opt, &f->q);
    assert_int_equal(polx_build(&f->q, &opt, &f->pol, &f->len), RL_OK);
    return open_fixture(state, o);
}

/* the tiny policy, built but not opened (the test opens it, damaged or not) */
static int setup_tiny(void **state)
{
    opened_t *o = calloc(1, sizeof *o);
    assert_non_null(o);
    make(&o->f, "tiny", 0);
    *state = o;
    return 0;
}

static int teardown_policy(void **state)
{
    opened_t *o = *state;
    unmake(&o->f);
    free(o);
    return 0;
}

/* Equal weights everywhere: every action ties, the lowest index wins. */
static void test_ties_lowest_index(void **state)
{
    opened_t *o = *state;
    uint32_t x[4] = {bits_of(0.4f), bits_of(0.1f), bits_of(-0.2f), bits_of(0.0f)};
    assert_int_equal(qeval_decide(&o->p, x, 4, &o->w, &o->r), QEVAL_OK);
    assert_int_equal(o->r.action[0], 0);
    assert_int_equal(o->r.action[1], 0);
    /* the command: v_l of action 0 (0 m/s), a_w of action 0 (-2 deg/s^2 in q16.16) */
    assert_int_equal(o->r.cmd[0], 0);
    assert_int_equal(o->r.cmd[1], (int32_t)nearbyint(-2 * 3.14159265358979 / 180 * 65536));
}

static void test_command_combination(void **state)
{
    opened_t *o = *state;
    const qtab_t *q = &o->f.q;
    uint32_t x[4] = {bits_of(0.5f), bits_of(0.2f), bits_of(0.3f), bits_of(0.05f)};
    assert_int_equal(qeval_decide(&o->p, x, 4, &o->w, &o->r), QEVAL_OK);
    assert_int_equal(o->r.cmd[0], (int32_t)nearbyint(q->agent[0].value[o->r.action[0]][0] * 65536));
    assert_int_equal(o->r.cmd[1], (int32_t)nearbyint(q->agent[1].value[o->r.action[1]][0] * 65536));
    assert_int_equal(qeval_decide(&o->p, x, 3, &o->w, &o->r), QEVAL_ERR_ARG);
}

/* A state far outside every core has no features: a named error, not a division by zero. */
static void test_far_state(void **state)
{
    opened_t *o = *state;
    uint32_t x[4] = {bits_of(50.0f), bits_of(0.0f), bits_of(0.0f), bits_of(0.0f)};
    assert_int_equal(qeval_decide(&o->p, x, 4, &o->w, &o->r), QEVAL_ERR_NOFEATURE);
    x[0] = bits_of(-1e30f);
    assert_int_equal(qeval_decide(&o->p, x, 4, &o->w, &o->r), QEVAL_ERR_NOFEATURE);
}

static void test_open_rejects_corruption(void **state)
{
    opened_t *o = *state;
    fixture_t *f = &o->f;
    qeval_policy_t *p = &o->p;
    for (size_t i = 0; i < f->len; i += 7) {
        f->pol[i] ^= 0x10;
        assert_int_not_equal(qeval_open(p, FW_ADDR_OF(f->pol), (uint32_t)f->len), QEVAL_OK);
        f->pol[i] ^= 0x10;
    }
    assert_int_equal(qeval_open(p, FW_ADDR_OF(f->pol), (uint32_t)f->len), QEVAL_OK);
    assert_int_equal(qeval_open(p, FW_ADDR_OF(f->pol), (uint32_t)f->len - 1), QEVAL_ERR_FORMAT);
    /* a header that claims more dimensions than allowed, with a CRC that matches */
    f->pol[POL_OFF_NDIMS] = 5;
    uint32_t crc = crc32_update(CRC32_INIT, f->pol, f->len - 4);
    memcpy(f->pol + f->len - 4, &crc, 4);
    assert_int_equal(qeval_open(p, FW_ADDR_OF(f->pol), (uint32_t)f->len), QEVAL_ERR_LIMIT);
}

/* A grid whose narrowest core is subnormal or infinite (a file the reader accepts) is refused by
 * the exporter, not converted: log2(8192 / sigma) is +-inf there (a fuzzer found it; UBSan's
 * float-cast-overflow in the sanitizer tree). */
static void test_export_refuses_degenerate_widths(void **state)
{
    (void)state;
    const double widths[] = {4.9e-324, 1e-310, INFINITY, 1e300};
    for (size_t i = 0; i < sizeof widths / sizeof widths[0]; i++) {
        fixture_t f;
        make(&f, "tiny", 0);
        free(f.pol);
        f.q.grid.sigma[0][1] = widths[i];
        polx_opts_t o;
        polx_default_opts(&o, &f.q);
        assert_int_not_equal(polx_build(&f.q, &o, &f.pol, &f.len), RL_OK);
        assert_null(f.pol);
        qtab_free(&f.q);
    }
}

/* A centre at or beyond +-POL_X_LIMIT (CRC made right) is refused: the evaluator's x - c with x
 * saturated at the limit would overflow int32 (a fuzzer found it: 1191187797 - -2^30). One just
 * inside is accepted and evaluates. */
static void test_open_rejects_centre_out_of_range(void **state)
{
    (void)state;
    fixture_t f;
    make(&f, "tiny", 0);
    qeval_policy_t p;
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(f.pol), (uint32_t)f.len), QEVAL_OK);
    const size_t c0 = POL_HEADER_BYTES + POL_DIM_HEAD_BYTES; /* dimension 0, centre 0 */
    const int32_t cases[] = {(int32_t)POL_X_LIMIT, -(int32_t)POL_X_LIMIT, 1191187797,
                             INT32_MIN, (int32_t)POL_X_LIMIT - 1};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        memcpy(f.pol + c0, &cases[i], 4);
        uint32_t crc = crc32_update(CRC32_INIT, f.pol, f.len - 4);
        memcpy(f.pol + f.len - 4, &crc, 4);
        const int inside = cases[i] == (int32_t)POL_X_LIMIT - 1;
        assert_int_equal(qeval_open(&p, FW_ADDR_OF(f.pol), (uint32_t)f.len),
                         inside ? QEVAL_OK : QEVAL_ERR_FORMAT);
    }
    /* the one inside, evaluated at the most negative state (x - c = -2^31 + 1: fits) */
    static qeval_work_t w;
    qeval_result_t r;
    uint32_t x[2] = {bits_of(-1e30f), bits_of(0.0f)};
    const qeval_status_t st = qeval_decide(&p, x, 2, &w, &r);
    assert_true(st == QEVAL_OK || st == QEVAL_ERR_NOFEATURE);
    unmake(&f);
}

/* gmin trades accuracy for speed: the higher the threshold, the fewer features enter a decision
 * and the larger the worst error; at gmin 0 (every feature the format resolves) the robot agrees
 * with the float policy on every random state. Printed for reading, checked as properties. */
static void test_gmin_tradeoff(void **state)
{
    (void)state;
    const uint16_t gmins[] = {0, 4, 16, 64, 256};
    double prev_used = 1e9, prev_err = -1;
    for (size_t k = 0; k < sizeof gmins / sizeof gmins[0]; k++) {
        fixture_t f;
        make(&f, "drl-ballpush", gmins[k]);
        qeval_policy_t p;
        assert_int_equal(qeval_open(&p, FW_ADDR_OF(f.pol), (uint32_t)f.len), QEVAL_OK);
        float *s;
        long n = polx_random_states(&f.q, 2000, 3, &s);
        qeval_work_t w;
        double used = 0;
        for (long i = 0; i < n; i++) {
            uint32_t b[4];
            memcpy(b, s + 4 * i, 16);
            int32_t xf[4];
            qeval_state_from_f32(&p, b, 4, xf);
            if (qeval_eval(&p, xf, &w) == QEVAL_OK)
                used += w.nfeat_used;
        }
        polx_report_t r;
        polx_compare(&f.q, f.pol, f.len, s, n, &r);
        const double agree = 100.0 * r.agree_all / (double)(r.states - r.nofeature);
        printf("gmin %4u: %.1f features per state, agreement %.3f %%, max err %.1f LSB\n", gmins[k],
               used / n, agree, r.max_err_lsb);
        assert_true(used / n < prev_used);
        assert_true(r.max_err_lsb >= prev_err);
        if (gmins[k] == 0)
            assert_true(agree == 100.0);
        prev_used = used / n;
        prev_err = r.max_err_lsb;
        free(s);
        unmake(&f);
    }
}

/* The certified fast path: on every state its greedy actions are qeval_eval's, its den is
 * qeval_eval's, and an action it drops (num = INT32_MIN) is never the greedy one; when an agent
 * needed the second stage, the actions it kept have qeval_eval's sums bit for bit. A version 1
 * file (no spread tables) still opens and is certified with the agent's whole weight range. */
static void check_fast(const char *shape, uint16_t gmin, int as_v1)
{
    fixture_t f;
    make(&f, shape, gmin);
    if (as_v1) { /* drop the spread tables: rebuild the file as version 1 */
        qeval_policy_t p2;
        assert_int_equal(qeval_open(&p2, FW_ADDR_OF(f.pol), (uint32_t)f.len), QEVAL_OK);
        assert_true(p2.agent[0].spread != 0);
        f.pol[POL_OFF_VERSION] = POL_VERSION_NOSPREAD;
        uint32_t crc = crc32_update(CRC32_INIT, f.pol, f.len - 4);
        memcpy(f.pol + f.len - 4, &crc, 4); /* little-endian host */
    }
    qeval_policy_t p;
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(f.pol), (uint32_t)f.len), QEVAL_OK);
    assert_int_equal(p.agent[0].spread == 0, as_v1);
    float *s;
    long n = polx_random_states(&f.q, 4000, 11, &s);
    static qeval_work_t we, wf;
    long fallback = 0, feat = 0, dropped = 0, certified = 0;
    for (long i = 0; i < n; i++) {
        uint32_t b[POL_MAX_DIMS];
        int32_t xf[POL_MAX_DIMS];
        memcpy(b, s + (size_t)i * p.ndims, 4u * p.ndims);
        assert_int_equal(qeval_state_from_f32(&p, b, p.ndims, xf), QEVAL_OK);
        qeval_status_t se = qeval_eval(&p, xf, &we), sf = qeval_eval_fast(&p, xf, &wf);
        assert_int_equal(se, sf);
        if (se)
            continue;
        qeval_result_t re, rf;
        qeval_greedy(&p, &we, &re);
        qeval_greedy(&p, &wf, &rf);
        assert_memory_equal(re.action, rf.action, sizeof re.action);
        assert_int_equal(we.den, wf.den);
        for (uint8_t ag = 0; ag < p.nagents; ag++) {
            const qeval_agent_t *a = &p.agent[ag];
            int second_stage = 0;
            /* an action certified by the first stage is the exact pass's greedy one */
            if (wf.best[ag] != 0xFF) {
                assert_int_equal(wf.best[ag], re.action[ag]);
                certified++;
            }
            assert_int_equal(we.best[ag], 0xFF);
            for (uint8_t k = 0; k < a->nactions; k++)
                if (wf.num[a->first + k] == INT32_MIN) {
                    assert_int_not_equal(k, re.action[ag]);
                    second_stage = 1;
                    dropped++;
                }
            for (uint8_t k = 0; second_stage && k < a->nactions; k++)
                if (wf.num[a->first + k] != INT32_MIN)
                    assert_int_equal(wf.num[a->first + k], we.num[a->first + k]);
        }
        fallback += wf.fallback;
        feat += wf.nfeat_used;
    }
    printf("%s gmin %u%s: fast path %.1f features per state, second stage %.2f %% (%.2f actions "
           "dropped per state), %.2f agents a state certified by the first stage\n", shape, gmin,
           as_v1 ? " v1" : "", (double)feat / n, 100.0 * fallback / n, (double)dropped / n,
           (double)certified / n);
    free(s);
    unmake(&f);
}

static void test_fast_same_actions(void **state)
{
    (void)state;
    check_fast("drl-ballpush", 0, 0);
    check_fast("crl-ballpush", 0, 0);
    check_fast("drl-ballpush", 16, 0);
    check_fast("drl-ballpush", 0, 1);
    check_fast("tiny", 0, 0);
    check_fast("mcar-drl", 0, 0);
}

/* ---------------------------------------------------------------- compact policies */

/* A synthetic policy of one shape made compact with support r: evenly spaced centres over the
 * same range (the widths kept, as drl-train --features compact does), then polx_build. */
static void make_compact(fixture_t *f, const char *shape, double r)
{
    assert_int_equal(polgen_make(&f->q, shape, 42), RL_OK);
    rbf_grid_t *g = &f->q.grid, u;
    rbf_grid_init(&u);
    u.normalised = g->normalised;
    for (int d = 0; d < g->ndims; d++) {
        int n = g->ncores[d];
        double c[RBF_MAX_CORES];
        for (int k = 0; k < n; k++)
            c[k] = g->centre[d][0] + k * (g->centre[d][n - 1] - g->centre[d][0]) / (n - 1);
        assert_int_equal(rbf_grid_add_explicit(&u, n, c, g->sigma[d]), RL_OK);
    }
    assert_int_equal(rbf_grid_set_compact(&u, r), RL_OK);
    *g = u;
    polx_opts_t o;
    polx_default_opts(&o, &f->q);
    assert_int_equal(polx_build(&f->q, &o, &f->pol, &f->len), RL_OK);
}

/* States for the compact tests: random ones in the box around the grid (some outside it,
 * where both sides hold the state to the grid's range), and ones placed per dimension exactly
 * on a centre, a hair inside and outside a support's edge, half-way between two centres,
 * exactly on either end of the grid, and half a spacing beyond either end (held to it). */
static long compact_states(const qtab_t *q, long nrand, float **out)
{
    const rbf_grid_t *g = &q->grid;
    int nd = g->ndims;
    float *rs;
    long nr = polx_random_states(q, nrand, 5, &rs);
    long total = nr * 2;
    float *s = malloc((size_t)total * (size_t)nd * sizeof(float));
    assert_non_null(s);
    memcpy(s, rs, (size_t)nr * (size_t)nd * sizeof(float));
    uint64_t seed = 99;
    for (long i = nr; i < total; i++)
        for (int d = 0; d < nd; d++) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            int n = g->ncores[d], k = (int)((seed >> 33) % (uint64_t)n), how = (int)((seed >> 20) % 9);
            double h = (g->centre[d][n - 1] - g->centre[d][0]) / (n - 1);
            double e[5] = {0, g->support * h * (1 - 1e-6), -g->support * h * (1 - 1e-6),
                           g->support * h * (1 + 1e-6), 0.5 * h};
            double lo = g->centre[d][0], hi = g->centre[d][n - 1];
            double edge[4] = {lo, hi, lo - 0.5 * h, hi + 0.5 * h};
            s[i * nd + d] = (float)(how < 5 ? g->centre[d][k] + e[how] : edge[how - 5]);
        }
    free(rs);
    *out = s;
    return total;
}

/* The firmware's compact evaluation against the host's double-precision one (qtab_values on
 * the RBF_COMPACT grid): the Q values within the documented bound, the fast path's actions
 * the exact pass's, and the firmware's active cores per dimension those of the host's active
 * cells, up to cores whose host activation is below 8 / 65536 (at the support's edge the
 * fixed-point activation, two table look-ups of 3.5 LSB error each, may round to 0). At most ceil(2R) cores per dimension
 * whatever the grid's size.
 * The refusal property of a decision certified by that bound: with E = QEVAL_BOUND_ABS_LSB +
 * QEVAL_BOUND_REL max|w| per Q value (LSB), an agent whose fixed-point best action leads every
 * other by more than 2 E is decided, and then its action must be the host's double-precision
 * argmax; the others are refused (counted and printed: the bound is wide, so this is a check
 * of the bound's consequence, not a certified decision the firmware makes). */
static void check_compact(const char *shape, double r, double min_agree)
{
    fixture_t f;
    make_compact(&f, shape, r);
    qeval_policy_t p;
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(f.pol), (uint32_t)f.len), QEVAL_OK);
    assert_int_equal(p.kind, POL_KIND_COMPACT);
    assert_int_equal(p.kback, (int)ceil(r) - 1);
    float *s;
    long n = compact_states(&f.q, 3000, &s);
    polx_report_t rep;
    assert_int_equal(polx_compare(&f.q, f.pol, f.len, s, n, &rep), RL_OK);
    long ok = rep.states - rep.nofeature;
    double agree = 100.0 * rep.agree_all / (double)ok;
    printf("compact %s R %.1f: %ld states, max err %.3f LSB (%.2e of max|w|), agreement %.3f %%, "
           "fast path %.1f feature reads, %ld differing\n", shape, r, rep.states, rep.max_err_lsb,
           rep.max_err_rel, agree, rep.fast_features, rep.fast_mismatch);
    assert_int_equal(rep.nofeature, 0);
    assert_int_equal(rep.fast_mismatch, 0);
    assert_true(rep.max_err_rel <= QEVAL_BOUND_REL + QEVAL_BOUND_ABS_LSB / 16384.0);
    assert_true(agree >= min_agree);
    long agent_agree = 0;
    for (int ag = 0; ag < f.q.nagents; ag++)
        agent_agree += rep.agree[ag];
    assert_int_equal(rep.differing, (long)f.q.nagents * ok - agent_agree);
    assert_true(rep.differing_weights <= rep.differing);

    const rbf_grid_t *g = &f.q.grid;
    int nd = g->ndims, per = (int)ceil(2 * r);
    long refused = 0, decisions = 0;
    static qeval_work_t w;
    for (long i = 0; i < n; i++) {
        uint32_t b[POL_MAX_DIMS];
        int32_t xf[POL_MAX_DIMS];
        double x[POL_MAX_DIMS];
        memcpy(b, s + (size_t)i * nd, 4u * nd);
        for (int d = 0; d < nd; d++)
            x[d] = s[(size_t)i * nd + d];
        assert_int_equal(qeval_state_from_f32(&p, b, (uint8_t)nd, xf), QEVAL_OK);
        assert_int_equal(qeval_eval(&p, xf, &w), QEVAL_OK);
        static int idx[RBF_MAX_ACTIVE];
        static double val[RBF_MAX_ACTIVE];
        double qs;
        int na = rbf_active_exact(g, x, idx, val, &qs);
        for (int ag = 0; ag < f.q.nagents; ag++) {
            int nact = p.agent[ag].nactions;
            double ref[RL_MAX_ACTIONS], maxw = 0, scale = ldexp(1.0, p.agent[ag].wfrac);
            int32_t q8[POL_MAX_ACTIONS];
            qtab_values(&f.q, ag, x, ref);
            qeval_values_q8(&p, &w, (uint8_t)ag, q8);
            for (long k = 0; k < (long)g->nfeatures * nact; k++)
                maxw = fmax(maxw, fabs((double)(int16_t)FW_RD16(p.agent[ag].w + 2u * (fw_addr_t)k)));
            double e2 = 2.0 * (QEVAL_BOUND_ABS_LSB + QEVAL_BOUND_REL * maxw);
            int best = 0, host = 0, decided = 1;
            for (int a = 1; a < nact; a++) {
                best = q8[a] > q8[best] ? a : best;
                host = ref[a] > ref[host] ? a : host;
            }
            for (int a = 0; a < nact; a++)
                if (a != best && (q8[best] - q8[a]) / 256.0 <= e2)
                    decided = 0;
            if (decided && best != host) {
                printf("state %ld agent %d: decided %d (lead over the bound), host %d: Q %.3f vs "
                       "%.3f LSB\n", i, ag, best, host, ref[best] * scale, ref[host] * scale);
                fail();
            }
            refused += !decided;
            decisions++;
        }
        /* per dimension: the cores of the host's active cells */
        for (int d = 0; d < nd; d++) {
            int stride = 1;
            for (int e = d + 1; e < nd; e++)
                stride *= g->ncores[e];
            double host[RBF_MAX_CORES] = {0};
            for (int j = 0; j < na; j++) {
                int k = idx[j] / stride % g->ncores[d];
                host[k] = 1;
            }
            int nfw = w.n[d];
            assert_true(nfw >= 1 && nfw <= per);
            uint8_t fw_has[RBF_MAX_CORES] = {0};
            for (int j = 0; j < nfw; j++)
                fw_has[w.idx[d][j]] = 1;
            for (int k = 0; k < g->ncores[d]; k++) {
                if (fw_has[k] == (host[k] != 0))
                    continue;
                /* a disagreement only where the host's 1-D activation is tiny */
                double xc = x[d] < g->centre[d][0] ? g->centre[d][0]
                          : x[d] > g->centre[d][g->ncores[d] - 1] ? g->centre[d][g->ncores[d] - 1]
                                                                  : x[d];
                double hh = (g->centre[d][g->ncores[d] - 1] - g->centre[d][0]) /
                            (g->ncores[d] - 1);
                double z = (xc - g->centre[d][k]) / g->sigma[d][k], zr = r * hh / g->sigma[d][k];
                double v = exp(-0.5 * z * z) - exp(-0.5 * zr * zr);
                if (!(fabs(v) < 8.0 / 65536)) {
                    printf("state %ld dim %d core %d: firmware %d host %d (activation %g)\n", i, d,
                           k, fw_has[k], host[k] != 0, v);
                    fail();
                }
            }
        }
    }
    printf("compact %s R %.1f: %ld of %ld agent decisions within the bound of the runner-up "
           "(refused), none decided wrong\n", shape, r, refused, decisions);
    free(s);
    unmake(&f);
}

/* drl-export's account of the differing decisions (polx_report_t.differing_weights): with
 * weights that are exact multiples of their LSB the rounding changes nothing, so no decision
 * can be the weights' alone, however many the activation arithmetic flips (on these states
 * the R 2.2 mountain-car policy has a few). */
static void check_compact_exact_weights(const char *shape, double r)
{
    fixture_t f;
    make_compact(&f, shape, r);
    size_t nf = (size_t)f.q.grid.nfeatures;
    for (int i = 0; i < f.q.nagents; i++) {
        size_t nw = nf * (size_t)f.q.agent[i].nactions;
        double maxw = 0;
        for (size_t k = 0; k < nw; k++)
            maxw = fmax(maxw, fabs((double)f.q.w[i][k]));
        double scale = ldexp(1.0, (int)floor(log2(32767.0 / maxw)));
        for (size_t k = 0; k < nw; k++)
            f.q.w[i][k] = (float)(nearbyint(f.q.w[i][k] * scale) / scale);
    }
    free(f.pol);
    polx_opts_t o;
    polx_default_opts(&o, &f.q);
    assert_int_equal(polx_build(&f.q, &o, &f.pol, &f.len), RL_OK);
    float *s;
    long n = compact_states(&f.q, 3000, &s);
    polx_report_t rep;
    assert_int_equal(polx_compare(&f.q, f.pol, f.len, s, n, &rep), RL_OK);
    printf("compact %s R %.1f, weights exact in 16 bits: %ld agent decisions differ, %ld of them "
           "the weights'\n", shape, r, rep.differing, rep.differing_weights);
    assert_int_equal(rep.differing_weights, 0);
    free(s);
    unmake(&f);
}

static void test_compact_against_host(void **state)
{
    (void)state;
    check_compact_exact_weights("crl-ballpush", 1.0);
    check_compact_exact_weights("mcar-drl", 2.2);
    check_compact("drl-ballpush", 1.0, 99.9);
    check_compact("crl-ballpush", 1.0, 99.9);
    check_compact("drl-ballpush", 1.5, 99.9);
    check_compact("mcar-drl", 1.0, 99.9);
    check_compact("mcar-drl", 2.2, 99.9);
}

static int ent_cmp(const void *a, const void *b)
{
    const qeval_ent_t *x = a, *y = b;
    return x->f != y->f ? (x->f < y->f ? -1 : 1) : (x->phi > y->phi) - (x->phi < y->phi);
}

/* qeval_compact_list (the fast path's grid pass for compact policies of four dimensions)
 * against qeval_grid(p, w, 0) on the same cores: the same features with the same phi and the
 * same den (the order may differ), at gmin 0 and 16 / 65536; with the split at
 * QEVAL_FAST_PHI0, the same front and back as qeval_grid's; with split 0, every feature in
 * front. */
static void check_compact_list(const char *shape, double r, uint16_t gmin)
{
    fixture_t f;
    make_compact(&f, shape, r);
    if (gmin) {
        free(f.pol);
        polx_opts_t o;
        polx_default_opts(&o, &f.q);
        o.gmin = gmin;
        assert_int_equal(polx_build(&f.q, &o, &f.pol, &f.len), RL_OK);
    }
    qeval_policy_t p;
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(f.pol), (uint32_t)f.len), QEVAL_OK);
    assert_int_equal(p.ndims, 4);
    float *s;
    long n = compact_states(&f.q, 2000, &s), listed = 0;
    static qeval_work_t a, b;
    for (long i = 0; i < n; i++) {
        uint32_t bits[POL_MAX_DIMS];
        int32_t xf[POL_MAX_DIMS];
        memcpy(bits, s + (size_t)i * 4, 16);
        assert_int_equal(qeval_state_from_f32(&p, bits, 4, xf), QEVAL_OK);
        assert_int_equal(qeval_cores(&p, xf, &a), QEVAL_OK);
        b = a;
        memset(b.num, 0x5A, sizeof b.num);
        assert_int_equal(qeval_grid(&p, &a, 0), 0);
        if (qeval_compact_list(&b, p.dim, p.gmin ? p.gmin : 1, QEVAL_FAST_PHI0))
            continue; /* a shape it leaves to qeval_grid */
        listed++;
        assert_int_equal(b.den, a.den);
        assert_int_equal(b.nfront, a.nfront);
        assert_int_equal(b.nback, a.nback);
        qeval_ent_t sa[QEVAL_BATCH], sb[QEVAL_BATCH];
        memcpy(sa, a.ent, a.nfront * sizeof a.ent[0]);
        memcpy(sb, b.ent, b.nfront * sizeof b.ent[0]);
        qsort(sa, a.nfront, sizeof sa[0], ent_cmp);
        qsort(sb, b.nfront, sizeof sb[0], ent_cmp);
        assert_memory_equal(sa, sb, a.nfront * sizeof sa[0]);
        memcpy(sa, a.ent + QEVAL_BATCH - a.nback, a.nback * sizeof a.ent[0]);
        memcpy(sb, b.ent + QEVAL_BATCH - b.nback, b.nback * sizeof b.ent[0]);
        qsort(sa, a.nback, sizeof sa[0], ent_cmp);
        qsort(sb, b.nback, sizeof sb[0], ent_cmp);
        assert_memory_equal(sa, sb, a.nback * sizeof sa[0]);
        b = a; /* the cores again, then split 0 */
        assert_int_equal(qeval_cores(&p, xf, &b), QEVAL_OK);
        assert_int_equal(qeval_compact_list(&b, p.dim, p.gmin ? p.gmin : 1, 0), 0);
        assert_int_equal(b.den, a.den);
        assert_int_equal(b.nfront, a.nfront + a.nback);
        assert_int_equal(b.nback, 0);
        assert_int_equal(b.nfeat_used, 0);
        qeval_ent_t all[QEVAL_BATCH];
        memcpy(all, a.ent, a.nfront * sizeof a.ent[0]);
        memcpy(all + a.nfront, a.ent + QEVAL_BATCH - a.nback, a.nback * sizeof a.ent[0]);
        qsort(all, b.nfront, sizeof all[0], ent_cmp);
        qsort(b.ent, b.nfront, sizeof b.ent[0], ent_cmp);
        assert_memory_equal(all, b.ent, b.nfront * sizeof all[0]);
    }
    printf("compact list %s R %.1f gmin %u: %ld of %ld states listed, as qeval_grid\n", shape, r,
           gmin, listed, n);
    assert_true(listed == n); /* at R <= 1.5 every state's shape is one it takes */
    free(s);
    unmake(&f);
}

static void test_compact_list_as_grid(void **state)
{
    (void)state;
    check_compact_list("drl-ballpush", 1.0, 0);
    check_compact_list("crl-ballpush", 1.0, 0);
    check_compact_list("drl-ballpush", 1.5, 0);
    check_compact_list("drl-ballpush", 1.0, 16);
}

/* A compact file names its kind and version 3 together: either alone is a format error, and
 * tile coding is not exported. */
static void test_compact_format(void **state)
{
    (void)state;
    fixture_t f;
    make_compact(&f, "tiny", 1.0);
    qeval_policy_t p;
    assert_int_equal(FW_RD16(FW_ADDR_OF(f.pol) + POL_OFF_VERSION), POL_VERSION_COMPACT);
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(f.pol), (uint32_t)f.len), QEVAL_OK);
    /* tiny: 4 and 3 cores over [-1, 1] and [0, 2]: the spacings' index factors */
    for (int d = 0; d < 2; d++) {
        double hx = (f.q.grid.centre[d][f.q.grid.ncores[d] - 1] - f.q.grid.centre[d][0]) /
                    (f.q.grid.ncores[d] - 1) * ldexp(1.0, p.dim[d].xshift);
        assert_int_equal(FW_RD16(p.dim[d].centre - 2), (int)floor(16777216.0 / hx));
    }
    uint8_t *b = f.pol;
    b[POL_OFF_KIND] = POL_KIND_GAUSS;
    uint32_t crc = crc32_update(CRC32_INIT, b, f.len - 4);
    memcpy(b + f.len - 4, &crc, 4);
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(b), (uint32_t)f.len), QEVAL_ERR_FORMAT);
    b[POL_OFF_KIND] = POL_KIND_COMPACT;
    b[POL_OFF_VERSION] = POL_VERSION;
    crc = crc32_update(CRC32_INIT, b, f.len - 4);
    memcpy(b + f.len - 4, &crc, 4);
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(b), (uint32_t)f.len), QEVAL_ERR_FORMAT);
    unmake(&f);

    qtab_t q;
    assert_int_equal(polgen_make(&q, "tiny", 3), RL_OK);
    assert_int_equal(rbf_grid_set_tiles(&q.grid, 4, 2.0), RL_OK);
    polx_opts_t o;
    polx_default_opts(&o, &q);
    uint8_t *pol;
    size_t len;
    assert_int_equal(polx_build(&q, &o, &pol, &len), RL_ERR_ARG);
    qtab_free(&q);
}


/* Writes text to a temporary file; its name in path (a char[32] template). */
static void states_file(char *path, const char *text)
{
    strcpy(path, "/tmp/drl-test-states-XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs(text, f);
    fclose(f);
}

/* The state files drl-export --states and drl-flash --bench-states read: a first line of
 * column names, comments and blank lines are skipped; blanks and commas both separate. */
static void test_read_states_file(void **state)
{
    (void)state;
    char path[32], why[200];
    states_file(path, "rho gamma phi v_w\n0.5 0.1 -0.2 0.05\n# comment\n1, 2,3 ,4\n\n"
                      "  # indented comment\n-1e-3\t2.5 0 1\r\n");
    float *s = NULL;
    assert_int_equal(polx_read_states(path, 4, &s, why, sizeof why), 3);
    const float want[12] = {0.5f, 0.1f, -0.2f, 0.05f, 1, 2, 3, 4, -1e-3f, 2.5f, 0, 1};
    for (int i = 0; i < 12; i++)
        assert_true(s[i] == want[i]);
    free(s);
    /* The same file for a 5-D policy: line 2 is the first with 4 numbers. */
    assert_int_equal(polx_read_states(path, 5, &s, why, sizeof why), -1);
    assert_string_equal(why, "line 2: 4 numbers; the policy's states have 5");
    assert_null(s);
    assert_int_equal(polx_read_states(path, 17, &s, why, sizeof why), -1);
    assert_int_equal(polx_read_states("/tmp", 4, &s, why, sizeof why), -1);
    assert_string_equal(why, "Is a directory");
    assert_null(s);
    unlink(path);
}

/* Every line that is not a state is refused with its number: nan, inf, 1e400, a half number,
 * a word among numbers, a count other than the policy's, column names after the first line. */
static void test_read_states_strict(void **state)
{
    (void)state;
    static const struct {
        const char *text, *why;
    } cases[] = {
        {"0 0 0 0\nnan 0 0 0\n", "line 2: nan is not a finite number in float's range"},
        {"0 0 0 inf\n", "line 1: inf is not a finite number in float's range"},
        {"0 0 0 -Infinity\n", "line 1: -Infinity is not a finite number in float's range"},
        {"#\n0 1e400 0 0\n", "line 2: 1e400 is not a finite number in float's range"},
        {"0 1e39 0 0\n", "line 1: 1e39 is not a finite number in float's range"},
        {"0 0 0 0x\n", "line 1: '0x' is not a number"},
        {"0 0 0 1.5abc\n", "line 1: '1.5abc' is not a number"},
        {"\n\n0 0 0 0 0\n", "line 3: 5 numbers; the policy's states have 4"},
        {"0 0 0\n", "line 1: 3 numbers; the policy's states have 4"},
        {"0 0 rho 0\n", "line 1: a word among the numbers"},
        {"0 0 0 0\nrho gamma phi v\n", "line 2: column names after the first line"},
        {"# only a comment\n\n", "no states in it (one state a line, 4 numbers)"},
        {"", "no states in it (one state a line, 4 numbers)"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[32], why[200] = "";
        states_file(path, cases[i].text);
        float *s = (float *)&why; /* must come back NULL */
        assert_int_equal(polx_read_states(path, 4, &s, why, sizeof why), -1);
        assert_null(s);
        assert_string_equal(why, cases[i].why);
        unlink(path);
    }
    /* 1e-320 underflows to 0 (not an error); 3.4e38 is within float's range. */
    char path[32], why[200];
    states_file(path, "1e-320 3.4e38 -0 +2\n");
    float *s;
    assert_int_equal(polx_read_states(path, 4, &s, why, sizeof why), 1);
    assert_true(s[0] == 0.0f && s[1] == 3.4e38f && s[3] == 2.0f);
    free(s);
    unlink(path);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_read_states_file),
    cmocka_unit_test(test_read_states_strict),
    cmocka_unit_test(test_open_rejects_centre_out_of_range),
    cmocka_unit_test(test_export_refuses_degenerate_widths),
    cmocka_unit_test(test_table_matches_libm),
    cmocka_unit_test(test_gauss_error),
    cmocka_unit_test(test_fix_from_f32),
    cmocka_unit_test(test_bound_drl_ballpush),
    cmocka_unit_test(test_bound_crl_ballpush),
    cmocka_unit_test(test_bound_tiny),
    cmocka_unit_test(test_bound_mcar),
    cmocka_unit_test(test_agreement_drl),
    cmocka_unit_test(test_agreement_crl),
    cmocka_unit_test_setup_teardown(test_ties_lowest_index, setup_drl_ties, teardown_policy),
    cmocka_unit_test_setup_teardown(test_command_combination, setup_drl, teardown_policy),
    cmocka_unit_test_setup_teardown(test_far_state, setup_drl, teardown_policy),
    cmocka_unit_test_setup_teardown(test_open_rejects_corruption, setup_tiny, teardown_policy),
    cmocka_unit_test(test_gmin_tradeoff),
    cmocka_unit_test(test_fast_same_actions),
    cmocka_unit_test(test_compact_against_host),
    cmocka_unit_test(test_compact_list_as_grid),
    cmocka_unit_test(test_compact_format))
