/* store: a policy goes live only after a complete upload with the right CRC; interrupted,
 * corrupt and power-cut uploads leave the previous policy; boot picks the newest good slot. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "../test_main.h"

#include "board_host.h"
#include "export/polgen.h"
#include "export/polx.h"
#include "fw/crc.h"
#include "fw/store.h"
#include "sim/status.h"

static uint8_t *pol_a, *pol_b;
static size_t len_a, len_b;

static void build(const char *shape, uint64_t seed, uint8_t **pol, size_t *len)
{
    qtab_t q;
    assert_int_equal(polgen_make(&q, shape, seed), RL_OK);
    polx_opts_t o;
    polx_default_opts(&o, &q);
    assert_int_equal(polx_build(&q, &o, pol, len), RL_OK);
    qtab_free(&q);
}

static int setup(void **state)
{
    (void)state;
    build("drl-ballpush", 1, &pol_a, &len_a);
    build("crl-ballpush", 2, &pol_b, &len_b);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    free(pol_a);
    free(pol_b);
    return 0;
}

/* Uploads in chunks of 128; stops after `stop_at` bytes if >= 0. */
static store_status_t upload(store_t *s, const uint8_t *pol, size_t len, uint32_t crc, long stop_at)
{
    store_status_t st = store_begin(s, (uint32_t)len, crc);
    if (st)
        return st;
    for (size_t off = 0; off < len; off += 128) {
        if (stop_at >= 0 && (long)off >= stop_at)
            return STORE_OK;
        uint16_t n = (uint16_t)(len - off < 128 ? len - off : 128);
        st = store_chunk(s, (uint32_t)off, pol + off, n);
        if (st)
            return st;
    }
    return store_commit(s);
}

static uint32_t crc_of(const uint8_t *p, size_t n) { return crc32_update(CRC32_INIT, p, n); }

/* A flash erased, then policy A uploaded: A live in *s. */
static void store_with_a(store_t *s)
{
    board_host_flash_reset();
    store_init(s);
    assert_int_equal(upload(s, pol_a, len_a, crc_of(pol_a, len_a), -1), STORE_OK);
}

/* The fixture of most cases: a store with policy A live (store_with_a). */
static int setup_store_a(void **state)
{
    store_t *s = malloc(sizeof *s);
    if (!s)
        return -1;
    store_with_a(s);
    *state = s;
    return 0;
}

static int teardown_store(void **state)
{
    free(*state);
    return 0;
}

static void test_empty_then_first_upload(void **state)
{
    (void)state;
    board_host_flash_reset();
    store_t s;
    assert_int_equal(store_init(&s), STORE_ERR_NONE);
    assert_null(store_policy(&s));
    assert_int_equal(upload(&s, pol_a, len_a, crc_of(pol_a, len_a), -1), STORE_OK);
    assert_non_null(store_policy(&s));
    uint32_t tail;
    memcpy(&tail, pol_a + len_a - 4, 4);
    assert_int_equal(store_policy(&s)->crc, tail);
    assert_int_equal(store_policy(&s)->nagents, 2);
    /* survives a reboot */
    store_t s2;
    assert_int_equal(store_init(&s2), STORE_OK);
    assert_int_equal(s2.live, s.live);
    assert_int_equal(s2.seq, 1);
}

static void test_second_upload_replaces_and_alternates(void **state)
{
    store_t *s = *state; /* policy A live */
    int8_t first = s->live;
    assert_int_equal(upload(s, pol_b, len_b, crc_of(pol_b, len_b), -1), STORE_OK);
    assert_int_not_equal(s->live, first);
    assert_int_equal(store_policy(s)->nagents, 1);
    assert_int_equal(upload(s, pol_a, len_a, crc_of(pol_a, len_a), -1), STORE_OK);
    assert_int_equal(s->live, first);
    store_t s2;
    assert_int_equal(store_init(&s2), STORE_OK);
    assert_int_equal(s2.seq, 3);
    assert_int_equal(store_policy(&s2)->nagents, 2);
}

static void test_interrupted_upload_keeps_old(void **state)
{
    store_t *s = *state; /* policy A live */
    /* the link drops half way; the robot resets */
    assert_int_equal(upload(s, pol_b, len_b, crc_of(pol_b, len_b), (long)len_b / 2), STORE_OK);
    assert_int_equal(store_policy(s)->nagents, 2); /* still the old one while uploading */
    store_t s2;
    assert_int_equal(store_init(&s2), STORE_OK);
    assert_int_equal(store_policy(&s2)->nagents, 2);
    assert_int_equal(s2.seq, 1);
    /* commit of a short upload is refused */
    assert_int_equal(store_begin(&s2, (uint32_t)len_b, crc_of(pol_b, len_b)), STORE_OK);
    assert_int_equal(store_chunk(&s2, 0, pol_b, 100), STORE_OK);
    assert_int_equal(store_commit(&s2), STORE_ERR_OFFSET);
    assert_int_equal(store_policy(&s2)->nagents, 2);
    /* chunks out of order are refused */
    assert_int_equal(store_begin(&s2, (uint32_t)len_b, crc_of(pol_b, len_b)), STORE_OK);
    assert_int_equal(store_chunk(&s2, 128, pol_b + 128, 100), STORE_ERR_OFFSET);
    assert_int_equal(store_chunk(&s2, 0, pol_b, 100), STORE_OK);
    assert_int_equal(store_chunk(&s2, 0, pol_b, 100), STORE_ERR_OFFSET);
    store_abort(&s2);
    assert_int_equal(store_chunk(&s2, 100, pol_b, 100), STORE_ERR_STATE);
    assert_int_equal(store_commit(&s2), STORE_ERR_STATE);
}

static void test_flipped_byte_keeps_old(void **state)
{
    store_t *s = *state; /* policy A live */
    uint8_t *bad = malloc(len_b);
    memcpy(bad, pol_b, len_b);
    bad[len_b / 3] ^= 0x01;
    /* announced CRC is that of the good file: the received bytes do not match */
    assert_int_equal(upload(s, bad, len_b, crc_of(pol_b, len_b), -1), STORE_ERR_CRC);
    assert_int_equal(store_policy(s)->nagents, 2);
    /* announced CRC matches the corrupt bytes: the policy's own CRC-32 catches it, and the
     * reply says so (not FORMAT) */
    assert_int_equal(upload(s, bad, len_b, crc_of(bad, len_b), -1), STORE_ERR_POL_CRC);
    assert_int_equal(store_policy(s)->nagents, 2);
    store_t s2;
    assert_int_equal(store_init(&s2), STORE_OK);
    assert_int_equal(store_policy(&s2)->nagents, 2);
    free(bad);
    /* too big for a slot */
    assert_int_equal(store_begin(s, store_capacity() + 1, 0), STORE_ERR_SIZE);
    assert_int_equal(store_begin(s, 0, 0), STORE_ERR_SIZE);
}

static void test_power_cut_during_writes(void **state)
{
    (void)state;
    /* Cut the power after every possible number of page writes of the second upload. */
    size_t pages = (len_b + 255) / 256 + 2;
    for (size_t cut = 0; cut <= pages; cut++) {
        store_t s;
        store_with_a(&s);
        board_host_flash_fail_after((int)cut);
        store_status_t st = upload(&s, pol_b, len_b, crc_of(pol_b, len_b), -1);
        board_host_flash_fail_after(-1);
        store_t s2;
        assert_int_equal(store_init(&s2), STORE_OK);
        if (st == STORE_OK)
            assert_int_equal(store_policy(&s2)->nagents, 1);
        else
            assert_int_equal(store_policy(&s2)->nagents, 2);
    }
}

static void test_corrupt_flash_falls_back(void **state)
{
    store_t *s = *state; /* policy A live */
    assert_int_equal(upload(s, pol_b, len_b, crc_of(pol_b, len_b), -1), STORE_OK);
    uint8_t *slot = board_host_flash_slot((uint8_t)s->live);
    slot[HAL_FLASH_PAGE_BYTES + 1000] ^= 0x80; /* a bit rots in the newest policy */
    store_t s2;
    assert_int_equal(store_init(&s2), STORE_OK);
    assert_int_not_equal(s2.live, s->live);
    assert_int_equal(store_policy(&s2)->nagents, 2);
    board_host_flash_slot((uint8_t)s2.live)[8] ^= 1; /* and the header of the other */
    assert_int_equal(store_init(&s2), STORE_ERR_NONE);
}

DRL_TEST_MAIN(setup, teardown,
    cmocka_unit_test(test_empty_then_first_upload),
    cmocka_unit_test_setup_teardown(test_second_upload_replaces_and_alternates,
                                    setup_store_a, teardown_store),
    cmocka_unit_test_setup_teardown(test_interrupted_upload_keeps_old,
                                    setup_store_a, teardown_store),
    cmocka_unit_test_setup_teardown(test_flipped_byte_keeps_old, setup_store_a, teardown_store),
    cmocka_unit_test(test_power_cut_during_writes),
    cmocka_unit_test_setup_teardown(test_corrupt_flash_falls_back, setup_store_a, teardown_store))
