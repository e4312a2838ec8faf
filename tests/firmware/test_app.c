/* The application on the host board, driven through a socket pair as the host link would:
 * upload over frames, STATE frames answered with the host evaluator's action, modes, bracket
 * commands, and the 300 ms wheel watchdog (on a hand-driven clock). */
#define _DEFAULT_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include <fcntl.h>
#include <cmocka.h>
#include "../test_main.h"

#include "board_host.h"
#include "export/polgen.h"
#include "export/polx.h"
#include "fw/app.h"
#include "fw/crc.h"
#include "sim/status.h"

static app_t app;
static int sock[2];
static proto_parser_t rx;
static uint8_t seqno;
static uint8_t *pol;
static size_t pol_len;
static qtab_t q;

static int setup(void **state)
{
    (void)state;
    assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, sock), 0);
    fcntl(sock[1], F_SETFL, O_NONBLOCK);
    board_host_uart_fds(sock[0], sock[0]);
    board_host_clock_manual(1);
    board_host_flash_reset();
    hal_init();
    app_init(&app);
    proto_parser_init(&rx);
    assert_int_equal(polgen_make(&q, "drl-ballpush", 5), RL_OK);
    polx_opts_t o;
    polx_default_opts(&o, &q);
    assert_int_equal(polx_build(&q, &o, &pol, &pol_len), RL_OK);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    free(pol);
    qtab_free(&q);
    close(sock[0]);
    close(sock[1]);
    return 0;
}

static void send_raw(const void *b, size_t n)
{
    assert_int_equal(write(sock[1], b, n), (ssize_t)n);
}

/* Sends a request frame, runs the app, returns the reply payload (asserts one arrives). */
static uint8_t request(uint8_t type, const uint8_t *payload, uint8_t len, uint8_t *reply)
{
    uint8_t f[PROTO_MAX_FRAME];
    uint8_t sq = ++seqno;
    int n = proto_frame_encode(f, sizeof f, type, sq, payload, len);
    assert_true(n > 0);
    send_raw(f, (size_t)n);
    for (int turn = 0; turn < 100; turn++) {
        app_poll(&app);
        uint8_t b;
        while (read(sock[1], &b, 1) == 1) {
            if (proto_parser_feed(&rx, b, hal_millis()) == PROTO_EV_FRAME) {
                assert_int_equal(rx.seq, sq);
                assert_true(rx.type == (type | PROTO_T_REPLY) || rx.type == PROTO_T_ERROR);
                memcpy(reply, rx.payload, rx.len);
                return rx.len;
            }
        }
    }
    fail_msg("no reply to type 0x%02x", type);
    return 0;
}

/* The board's INFO reply, unpacked (it must unpack). */
static proto_info_t board_info(void)
{
    uint8_t r[PROTO_MAX_PAYLOAD];
    proto_info_t info;
    uint8_t n = request(PROTO_T_INFO, NULL, 0, r);
    assert_int_equal(proto_info_unpack(r, n, &info), PROTO_OK);
    return info;
}

static uint32_t bits_of(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return b;
}

static void do_upload(const uint8_t *p, size_t len, uint32_t crc, int8_t expect_commit)
{
    uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD];
    proto_put_u32(b, (uint32_t)len);
    proto_put_u32(b + 4, crc);
    request(PROTO_T_UP_BEGIN, b, 8, r);
    assert_int_equal((int8_t)r[0], 0);
    for (size_t off = 0; off < len; off += PROTO_MAX_CHUNK) {
        uint8_t n = (uint8_t)(len - off < PROTO_MAX_CHUNK ? len - off : PROTO_MAX_CHUNK);
        proto_put_u32(b, (uint32_t)off);
        memcpy(b + 4, p + off, n);
        request(PROTO_T_UP_CHUNK, b, (uint8_t)(4 + n), r);
        assert_int_equal((int8_t)r[0], 0);
        assert_int_equal(proto_get_u32(r + 1), off + n);
    }
    request(PROTO_T_UP_COMMIT, NULL, 0, r);
    assert_int_equal((int8_t)r[0], expect_commit);
}

static void test_wheels_from_speeds(void **state)
{
    (void)state;
    /* 500 units per m/s, half wheel base 35 mm: wheels = round((v -+ 0.035 w) * 500). */
    int16_t l, r;
    app_wheels_from_vw((int32_t)(0.1 * 65536), 0, &l, &r); /* 100 mm/s straight */
    assert_int_equal(l, 50);
    assert_int_equal(r, 50);
    /* Turn in place at 10 deg/s: 0.035 * 0.17453 * 500 = 3.05 units per wheel. */
    app_wheels_from_vw(0, (int32_t)(0.17453293 * 65536), &l, &r);
    assert_int_equal(l, -3);
    assert_int_equal(r, 3);
    /* 4 deg/s: 1.22 units, which must not vanish. */
    app_wheels_from_vw(0, (int32_t)(0.06981317 * 65536), &l, &r);
    assert_int_equal(l, -1);
    assert_int_equal(r, 1);
    /* 60 mm/s turning right at 6 deg/s: 30 +- 1.83. */
    app_wheels_from_vw((int32_t)(0.06 * 65536), (int32_t)(-0.10471976 * 65536), &l, &r);
    assert_int_equal(l, 32);
    assert_int_equal(r, 28);
}

static void test_no_policy_then_upload(void **state)
{
    (void)state;
    uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD];
    proto_info_t info = board_info();
    assert_int_equal(info.live_slot, 0xFF);
    assert_int_equal(info.board, PROTO_BOARD_HOST);
    uint32_t x[4] = {bits_of(0.5f), 0, 0, 0};
    request(PROTO_T_STATE, b, proto_state_pack(b, x, 4), r);
    assert_int_equal((int8_t)r[0], PROTO_ST_NO_POLICY);
    do_upload(pol, pol_len, crc32_update(CRC32_INIT, pol, pol_len), 0);
    info = board_info();
    assert_int_equal(info.live_slot, 0);
    assert_int_equal(info.pol_bytes, pol_len);
    assert_string_equal(info.problem, "ballpush");
    assert_int_equal(info.nactions[0], 7);
    assert_int_equal(info.nactions[1], 3);
}

static void test_actions_match_host_evaluator(void **state)
{
    (void)state;
    qeval_policy_t p;
    assert_int_equal(qeval_open(&p, FW_ADDR_OF(pol), (uint32_t)pol_len), QEVAL_OK);
    float *s;
    long n = polx_random_states(&q, 300, 99, &s);
    static qeval_work_t w;
    for (long i = 0; i < n; i++) {
        uint32_t x[4];
        memcpy(x, s + 4 * i, 16);
        qeval_result_t ref;
        assert_int_equal(qeval_decide(&p, x, 4, &w, &ref), QEVAL_OK);
        uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD];
        uint8_t len = request(PROTO_T_STATE, b, proto_state_pack(b, x, 4), r);
        proto_action_t a;
        assert_int_equal(proto_action_unpack(r, len, &a), PROTO_OK);
        assert_int_equal(a.status, 0);
        assert_int_equal(a.action[0], ref.action[0]);
        assert_int_equal(a.action[1], ref.action[1]);
        assert_int_equal(a.cmd[0], ref.cmd[0]);
        assert_int_equal(a.cmd[1], ref.cmd[1]);
    }
    free(s);
}

static void test_modes_and_watchdog(void **state)
{
    (void)state;
    uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD];
    int16_t l, rr;
    /* direct mode: bracket command drives, watchdog stops after 300 ms */
    send_raw("[=300,-120]", 11);
    app_poll(&app);
    board_host_wheels(&l, &rr);
    assert_int_equal(l, 300);
    assert_int_equal(rr, -120);
    board_host_clock_advance(299);
    app_poll(&app);
    board_host_wheels(&l, &rr);
    assert_int_equal(l, 300);
    board_host_clock_advance(2);
    app_poll(&app);
    board_host_wheels(&l, &rr);
    assert_int_equal(l, 0);
    assert_int_equal(rr, 0);
    /* binary wheels */
    proto_put_u16(b, 100);
    proto_put_u16(b + 2, (uint16_t)-100);
    request(PROTO_T_WHEELS, b, 4, r);
    assert_int_equal((int8_t)r[0], 0);
    board_host_wheels(&l, &rr);
    assert_int_equal(rr, -100);
    send_raw("[s]", 3);
    app_poll(&app);
    board_host_wheels(&l, &rr);
    assert_int_equal(l, 0);
    /* greedy: a state that picks a forward speed moves the wheels; then silence stops them */
    b[0] = PROTO_MODE_GREEDY;
    request(PROTO_T_MODE, b, 1, r);
    assert_int_equal(r[1], PROTO_MODE_GREEDY);
    int moved = 0;
    float *s;
    long n = polx_random_states(&q, 50, 3, &s);
    for (long i = 0; i < n && !moved; i++) {
        uint32_t x[4];
        memcpy(x, s + 4 * i, 16);
        request(PROTO_T_STATE, b, proto_state_pack(b, x, 4), r);
        board_host_wheels(&l, &rr);
        moved = l != 0 || rr != 0;
    }
    free(s);
    assert_true(moved);
    board_host_clock_advance(301);
    app_poll(&app);
    board_host_wheels(&l, &rr);
    assert_int_equal(l, 0);
    assert_int_equal(rr, 0);
    proto_telemetry_t t;
    uint8_t len = request(PROTO_T_TELEMETRY, NULL, 0, r);
    assert_int_equal(proto_telemetry_unpack(r, len, &t), PROTO_OK);
    assert_int_equal(t.watchdog_trips, 2);
    assert_int_equal(t.wheels_stopped_by_watchdog, 1);
    assert_int_equal(t.mode, PROTO_MODE_GREEDY);
    /* [=l,r] takes the robot back to direct mode, as on a stock MiaBot */
    send_raw("[=5,5]", 6);
    app_poll(&app);
    assert_int_equal(app.mode, PROTO_MODE_DIRECT);
    send_raw("[s]", 3);
    app_poll(&app);
}

static void test_ascii_and_errors(void **state)
{
    (void)state;
    uint8_t r[PROTO_MAX_PAYLOAD];
    send_raw("[?]", 3);
    app_poll(&app);
    char txt[64] = {0};
    ssize_t k = read(sock[1], txt, sizeof txt - 1);
    assert_true(k > 0);
    assert_string_equal(txt, "<drl-fw 1.1 host>");
    send_raw("[t]", 3);
    app_poll(&app);
    memset(txt, 0, sizeof txt);
    k = read(sock[1], txt, sizeof txt - 1);
    assert_string_equal(txt, "<test#03>");
    uint8_t len = request(0x55, NULL, 0, r);
    assert_int_equal(len, 2);
    assert_int_equal((int8_t)r[0], PROTO_ERR_TYPE);
    assert_int_equal(r[1], 0x55);
    /* garbage and a bad CRC are counted in telemetry */
    send_raw("\x01\x02\x03", 3);
    uint8_t f[PROTO_MAX_FRAME];
    int n = proto_frame_encode(f, sizeof f, PROTO_T_INFO, 1, NULL, 0);
    f[n - 1] ^= 0xFF;
    send_raw(f, (size_t)n);
    proto_telemetry_t t;
    len = request(PROTO_T_TELEMETRY, NULL, 0, r);
    assert_int_equal(proto_telemetry_unpack(r, len, &t), PROTO_OK);
    assert_true(t.rx.garbage >= 3);
    assert_int_equal(t.rx.crc, 1);
}

static void test_corrupt_upload_keeps_policy(void **state)
{
    (void)state;
    uint8_t *bad = malloc(pol_len);
    memcpy(bad, pol, pol_len);
    bad[500] ^= 0x40;
    do_upload(bad, pol_len, crc32_update(CRC32_INIT, pol, pol_len), STORE_ERR_CRC);
    free(bad);
    proto_info_t info = board_info();
    assert_int_equal(info.live_slot, 0);
    assert_int_equal(info.seq, 1);
}

DRL_TEST_MAIN(setup, teardown,
    cmocka_unit_test(test_wheels_from_speeds),
    cmocka_unit_test(test_no_policy_then_upload),
    cmocka_unit_test(test_actions_match_host_evaluator),
    cmocka_unit_test(test_modes_and_watchdog),
    cmocka_unit_test(test_ascii_and_errors),
    cmocka_unit_test(test_corrupt_upload_keeps_policy))
