/* proto: CRCs, frame round trips, and a parser that survives garbage, truncation, bad CRC,
 * oversize frames and long bracket commands, counting each. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "../test_main.h"

#include "fw/crc.h"
#include "fw/proto.h"
#include "fw/proto_msg.h"

static void test_crc_check_values(void **state)
{
    (void)state;
    assert_int_equal(crc32_update(CRC32_INIT, "123456789", 9), 0xCBF43926u);
    assert_int_equal(crc16_update(CRC16_INIT, "123456789", 9), 0x29B1u);
    /* incremental equals one-shot */
    uint32_t c = crc32_update(CRC32_INIT, "1234", 4);
    assert_int_equal(crc32_update(c, "56789", 5), 0xCBF43926u);
}

/* What the parser has delivered: feed() counts the events and keeps the last of each kind. */
typedef struct {
    int frames, ascii;
    uint8_t last_type, last_seq, last_len;
    uint8_t last_payload[PROTO_MAX_PAYLOAD];
    char last_ascii[PROTO_MAX_ASCII + 1];
} seen_t;

/* The fixture of the parser tests: a parser just initialised, what it has delivered so far
 * (feed), and room for a frame. */
typedef struct {
    proto_parser_t p;
    seen_t s;
    uint8_t f[PROTO_MAX_FRAME];
} rx_t;

static int setup_rx(void **state)
{
    rx_t *x = calloc(1, sizeof *x);
    if (!x)
        return -1;
    proto_parser_init(&x->p);
    *state = x;
    return 0;
}

static int teardown_rx(void **state)
{
    free(*state);
    return 0;
}

static uint32_t now;

static void feed(rx_t *x, const uint8_t *b, size_t n)
{
    proto_parser_t *p = &x->p;
    seen_t *s = &x->s;
    for (size_t i = 0; i < n; i++) {
        proto_event_t ev = proto_parser_feed(p, b[i], now++);
        if (ev == PROTO_EV_FRAME) {
            s->frames++;
            s->last_type = p->type;
            s->last_seq = p->seq;
            s->last_len = p->len;
            memcpy(s->last_payload, p->payload, p->len);
        } else if (ev == PROTO_EV_ASCII) {
            s->ascii++;
            strcpy(s->last_ascii, p->ascii);
        }
    }
}

static int frame(uint8_t *out, uint8_t type, uint8_t seq, uint8_t len)
{
    uint8_t pl[PROTO_MAX_PAYLOAD];
    for (int i = 0; i < len; i++)
        pl[i] = (uint8_t)(i * 7 + seq);
    return proto_frame_encode(out, PROTO_MAX_FRAME, type, seq, pl, len);
}

static void test_round_trip_all_lengths(void **state)
{
    rx_t *x = *state;
    for (int len = 0; len <= (int)PROTO_MAX_PAYLOAD; len++) {
        int n = frame(x->f, 0x03, (uint8_t)len, (uint8_t)len);
        assert_int_equal(n, len + (int)PROTO_OVERHEAD);
        feed(x, x->f, (size_t)n);
        assert_int_equal(x->s.frames, len + 1);
        assert_int_equal(x->s.last_len, len);
        assert_int_equal(x->s.last_seq, len);
        for (int i = 0; i < len; i++)
            assert_int_equal(x->s.last_payload[i], (uint8_t)(i * 7 + len));
    }
    assert_int_equal(x->p.cnt.frames, PROTO_MAX_PAYLOAD + 1);
    assert_int_equal(x->p.cnt.garbage + x->p.cnt.crc + x->p.cnt.oversize + x->p.cnt.truncated, 0);
    assert_int_equal(proto_frame_encode(x->f, PROTO_MAX_FRAME, 1, 1, x->f, PROTO_MAX_PAYLOAD + 1),
                     PROTO_ERR_ARG);
    assert_int_equal(proto_frame_encode(x->f, 10, 1, 1, x->f, 4), PROTO_ERR_SPACE);
}

static void test_garbage_between_frames(void **state)
{
    rx_t *x = *state;
    const uint8_t junk[] = {0x00, 0x13, 0xA5, 0x00, 0xFF, 0x5A, 0x42, 'x', 0xA5, 0xA5};
    feed(x, junk, sizeof junk);
    int n = frame(x->f, 0x01, 9, 5);
    feed(x, x->f, (size_t)n);
    assert_int_equal(x->s.frames, 1);
    assert_int_equal(x->s.last_seq, 9);
    assert_true(x->p.cnt.garbage >= 6);
}

static void test_bad_crc_dropped_and_counted(void **state)
{
    rx_t *x = *state;
    int n = frame(x->f, 0x03, 1, 20);
    for (int m = 0; m < 2; m++)
        for (int i = 2; i < n; i++) { /* flip one bit anywhere after the sync bytes */
            uint8_t mask = m ? 0x20 : 0x04;
            x->f[i] ^= mask;
            feed(x, x->f, (size_t)n);
            x->f[i] ^= mask;
            now += 100; /* a frame whose length byte grew waits for bytes: let it time out */
            proto_parser_tick(&x->p, now);
        }
    assert_int_equal(x->s.frames, 0);
    assert_true(x->p.cnt.crc + x->p.cnt.truncated + x->p.cnt.oversize >= 2 * (n - 2));
    assert_true(x->p.cnt.crc >= 1 && x->p.cnt.truncated >= 1);
    feed(x, x->f, (size_t)n);
    assert_int_equal(x->s.frames, 1);
}

static void test_oversize_dropped(void **state)
{
    rx_t *x = *state;
    uint8_t big[] = {PROTO_SOF1, PROTO_SOF2, PROTO_MAX_PAYLOAD + 1, 3, 4, 5, 6, 7};
    feed(x, big, sizeof big);
    assert_int_equal(x->p.cnt.oversize, 1);
    assert_false(proto_parser_busy(&x->p));
    int n = frame(x->f, 0x02, 3, 1);
    feed(x, x->f, (size_t)n);
    assert_int_equal(x->s.frames, 1);
}

static void test_truncated_frame_times_out(void **state)
{
    rx_t *x = *state;
    int n = frame(x->f, 0x03, 1, 40);
    feed(x, x->f, (size_t)n / 2);
    assert_true(proto_parser_busy(&x->p));
    now += PROTO_TIMEOUT_MS + 1;
    proto_parser_tick(&x->p, now);
    assert_false(proto_parser_busy(&x->p));
    assert_int_equal(x->p.cnt.truncated, 1);
    feed(x, x->f, (size_t)n);
    assert_int_equal(x->s.frames, 1);
    /* the same without tick: the next byte after the gap does the check */
    feed(x, x->f, (size_t)n / 2);
    now += PROTO_TIMEOUT_MS + 1;
    feed(x, x->f, (size_t)n);
    assert_int_equal(x->s.frames, 2);
    assert_int_equal(x->p.cnt.truncated, 2);
}

static void test_bracket_commands(void **state)
{
    rx_t *x = *state;
    const char *cmds = "[=100,-200]\r\n[s][?] [t]";
    feed(x, (const uint8_t *)cmds, strlen(cmds));
    assert_int_equal(x->s.ascii, 4);
    assert_string_equal(x->s.last_ascii, "t");
    const char *lng = "[=1111111111111111111111111111111,2][s]";
    feed(x, (const uint8_t *)lng, strlen(lng));
    assert_int_equal(x->p.cnt.ascii_overflow, 1);
    assert_int_equal(x->s.ascii, 5);
    assert_string_equal(x->s.last_ascii, "s");
    /* a frame right after a cut command is still found */
    const char *cut = "[=10,";
    feed(x, (const uint8_t *)cut, strlen(cut));
    int n = frame(x->f, 0x05, 8, 0);
    feed(x, x->f, (size_t)n);
    assert_int_equal(x->s.frames, 1);
    assert_int_equal(x->p.cnt.ascii_overflow, 2);
}

/* Random bytes, then a good frame: never stuck, and the counters stay consistent. */
static void test_random_noise(void **state)
{
    rx_t *x = *state;
    uint32_t r = 12345;
    int good = 0;
    for (int round = 0; round < 2000; round++) {
        uint8_t junk[64];
        for (size_t i = 0; i < sizeof junk; i++) {
            r = r * 1103515245u + 12345u;
            junk[i] = (uint8_t)(r >> 16);
        }
        feed(x, junk, sizeof junk);
        now += PROTO_TIMEOUT_MS + 1;
        int before = x->s.frames;
        int n = frame(x->f, 0x03, (uint8_t)round, (uint8_t)(round % 50));
        feed(x, x->f, (size_t)n);
        good += x->s.frames > before;
    }
    assert_int_equal(good, 2000);
}

static void test_messages_round_trip(void **state)
{
    (void)state;
    uint8_t b[PROTO_MAX_PAYLOAD];
    proto_action_t a = {.status = -5, .nagents = 2, .action = {6, 2}, .ncmd = 2,
                        .cmd = {-65536, 123456}, .wheel = {-100, 250}, .cycles = 9999,
                        .nfeat_used = 81};
    proto_action_t a2;
    assert_int_equal(proto_action_pack(b, &a), PROTO_ACTION_BYTES);
    assert_int_equal(proto_action_unpack(b, PROTO_ACTION_BYTES, &a2), PROTO_OK);
    assert_memory_equal(&a, &a2, sizeof a);
    assert_int_equal(proto_action_unpack(b, 10, &a2), PROTO_OK); /* error reply: status only */
    proto_info_t i = {.status = 0, .fw_major = 1, .board = 3, .live_slot = 1, .seq = 7,
                      .pol_bytes = 12904, .pol_crc = 0xDEADBEEF, .problem = "ballpush",
                      .scheme = "drl", .ndims = 4, .nagents = 2, .nfeatures = 625,
                      .nactions = {7, 3}, .grid_crc = 0x12345678, .has_grid_crc = 1};
    proto_info_t i2;
    assert_int_equal(proto_info_pack(b, &i), PROTO_INFO_BYTES);
    assert_int_equal(proto_info_unpack(b, PROTO_INFO_BYTES, &i2), PROTO_OK);
    assert_memory_equal(&i, &i2, sizeof i);
    /* a firmware 1.0 reply (64 bytes) has no grid CRC, and says so */
    assert_int_equal(proto_info_unpack(b, PROTO_INFO_BYTES_V10, &i2), PROTO_OK);
    assert_int_equal(i2.has_grid_crc, 0);
    assert_int_equal(i2.grid_crc, 0);
    assert_int_equal(i2.nfeatures, 625);
    proto_telemetry_t t = {.mode = 1, .uptime_ms = 5, .decisions = 3, .rx = {.crc = 4}};
    proto_telemetry_t t2;
    assert_int_equal(proto_telemetry_pack(b, &t), PROTO_TELEMETRY_BYTES);
    assert_int_equal(proto_telemetry_unpack(b, PROTO_TELEMETRY_BYTES, &t2), PROTO_OK);
    assert_memory_equal(&t, &t2, sizeof t);
    uint32_t bits[4] = {1, 2, 3, 0x3F800000u}, bits2[4];
    uint8_t n;
    uint8_t len = proto_state_pack(b, bits, 4);
    assert_int_equal(len, 17);
    assert_int_equal(proto_state_unpack(b, len, bits2, &n), PROTO_OK);
    assert_int_equal(n, 4);
    assert_memory_equal(bits, bits2, sizeof bits);
    assert_int_equal(proto_state_unpack(b, 9, bits2, &n), PROTO_ERR_SHORT);
    b[0] = 9;
    assert_int_equal(proto_state_unpack(b, len, bits2, &n), PROTO_ERR_ARG);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_crc_check_values),
    cmocka_unit_test_setup_teardown(test_round_trip_all_lengths, setup_rx, teardown_rx),
    cmocka_unit_test_setup_teardown(test_garbage_between_frames, setup_rx, teardown_rx),
    cmocka_unit_test_setup_teardown(test_bad_crc_dropped_and_counted, setup_rx, teardown_rx),
    cmocka_unit_test_setup_teardown(test_oversize_dropped, setup_rx, teardown_rx),
    cmocka_unit_test_setup_teardown(test_truncated_frame_times_out, setup_rx, teardown_rx),
    cmocka_unit_test_setup_teardown(test_bracket_commands, setup_rx, teardown_rx),
    cmocka_unit_test_setup_teardown(test_random_noise, setup_rx, teardown_rx),
    cmocka_unit_test(test_messages_round_trip))
