/* The host's policy check (robot/policy_check.h): a scheme name that contradicts the file's
 * agents is refused even with its CRC fixed, and the scheme is part of the signature. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"

#include <stdlib.h>
#include <string.h>

#include "export/polgen.h"
#include "export/polx.h"
#include "fw/crc.h"
#include "fw/pol_format.h"
#include "rl/qtab.h"
#include "robot/policy_check.h"
#include "sim/status.h"

static uint8_t *export_shape(const char *shape, size_t *len)
{
    qtab_t q;
    assert_int_equal(polgen_make(&q, shape, 3), RL_OK);
    polx_opts_t o;
    polx_default_opts(&o, &q);
    uint8_t *pol = NULL;
    assert_int_equal(polx_build(&q, &o, &pol, len), RL_OK);
    qtab_free(&q);
    return pol;
}

/* The file's scheme field set to name, and its CRC-32 made right again. */
static void relabel(uint8_t *pol, size_t len, const char *name)
{
    memset(pol + POL_OFF_SCHEME, 0, 16);
    memcpy(pol + POL_OFF_SCHEME, name, strlen(name));
    uint32_t crc = crc32_update(CRC32_INIT, pol, len - 4);
    for (int i = 0; i < 4; i++)
        pol[len - 4 + i] = (uint8_t)(crc >> (8 * i));
}

static void test_relabelled_drl_refused(void **st)
{
    (void)st;
    size_t len;
    uint8_t *pol = export_shape("drl-ballpush", &len);
    char msg[256];
    robot_signature_t sig;
    assert_int_equal(robot_policy_check(pol, len, NULL, &sig, msg, sizeof msg), QEVAL_OK);
    assert_int_equal(sig.nagents, 2);
    relabel(pol, len, "crl15");
    assert_int_not_equal(robot_policy_check(pol, len, NULL, &sig, msg, sizeof msg), QEVAL_OK);
    assert_non_null(strstr(msg, "scheme: the scheme name \"crl15\" says centralised"));
    assert_non_null(strstr(msg, "has 2 agents"));
    free(pol);
}

static void test_relabelled_crl_refused(void **st)
{
    (void)st;
    size_t len;
    uint8_t *pol = export_shape("crl-ballpush", &len);
    char msg[256];
    assert_int_equal(robot_policy_check(pol, len, NULL, NULL, msg, sizeof msg), QEVAL_OK);
    relabel(pol, len, "drl");
    assert_int_not_equal(robot_policy_check(pol, len, NULL, NULL, msg, sizeof msg), QEVAL_OK);
    assert_non_null(strstr(msg, "says decentralised"));
    free(pol);
}

/* Another DRL scheme's name is consistent, but it is another signature; the same file's
 * signature equals itself. */
static void test_scheme_in_signature(void **st)
{
    (void)st;
    size_t len;
    uint8_t *pol = export_shape("drl-ballpush", &len);
    char msg[256];
    robot_signature_t a, b;
    assert_int_equal(robot_policy_check(pol, len, NULL, &a, msg, sizeof msg), QEVAL_OK);
    assert_true(robot_signature_equal(&a, &a));
    relabel(pol, len, "drl-lenient");
    assert_int_equal(robot_policy_check(pol, len, NULL, &b, msg, sizeof msg), QEVAL_OK);
    assert_false(robot_signature_equal(&a, &b));
    assert_int_equal(a.grid_crc, b.grid_crc); /* only the name differs */
    free(pol);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_relabelled_drl_refused),
    cmocka_unit_test(test_relabelled_crl_refused),
    cmocka_unit_test(test_scheme_in_signature))
