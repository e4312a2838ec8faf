#define _DEFAULT_SOURCE /* getentropy */
#include "robot/client.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "fw/crc.h"
#include "fw/store.h"

static uint8_t random_seq(void)
{
    uint8_t b = 0;
    if (getentropy(&b, 1) == 0)
        return b;
    int64_t t = robot_now_us();
    return (uint8_t)(t ^ (t >> 8) ^ (t >> 16) ^ getpid());
}

robot_status_t robot_client_init(robot_client_t *c, const char *path, int baud)
{
    memset(c, 0, sizeof *c);
    c->timeout_ms = 1000;
    c->retries = 2;
    c->seq = random_seq();
    proto_parser_init(&c->rx);
    return robot_port_init(&c->port, path, baud);
}

robot_status_t robot_client_open(robot_client_t *c, const char *path)
{
    robot_status_t st = robot_client_init(c, path, 115200);
    return st ? st : robot_port_open(&c->port);
}

void robot_client_close(robot_client_t *c) { robot_port_close(&c->port, robot_now_us()); }

void robot_client_reset(robot_client_t *c)
{
    proto_parser_init(&c->rx);
    c->buf_pos = c->buf_len = 0;
}

robot_status_t robot_client_send(robot_client_t *c, uint8_t type, const uint8_t *payload,
                                 uint8_t len, uint8_t *seq, int64_t now_us)
{
    uint8_t f[PROTO_MAX_FRAME];
    int n = proto_frame_encode(f, sizeof f, type, ++c->seq, payload, len);
    if (n < 0)
        return ROBOT_ERR_ARG;
    if (seq)
        *seq = c->seq;
    return robot_port_write(&c->port, f, (size_t)n, now_us);
}

int robot_client_next_frame(robot_client_t *c, int64_t now_us)
{
    uint32_t ms = (uint32_t)(now_us / 1000);
    for (;;) {
        while (c->buf_pos < c->buf_len) {
            uint8_t b = c->buf[c->buf_pos++];
            if (proto_parser_feed(&c->rx, b, ms) == PROTO_EV_FRAME)
                return 1;
        }
        int k = robot_port_read(&c->port, c->buf, sizeof c->buf, now_us);
        if (k <= 0) {
            proto_parser_tick(&c->rx, ms);
            return k;
        }
        c->buf_pos = 0;
        c->buf_len = (uint16_t)k;
    }
}

robot_status_t robot_client_request(robot_client_t *c, uint8_t type, const uint8_t *payload,
                                    uint8_t len, uint8_t *reply, uint8_t *rlen)
{
    uint8_t f[PROTO_MAX_FRAME];
    for (int attempt = 0; attempt <= c->retries; attempt++) {
        uint8_t seq = ++c->seq;
        int n = proto_frame_encode(f, sizeof f, type, seq, payload, len);
        if (n < 0)
            return ROBOT_ERR_ARG;
        robot_status_t st = robot_port_write_all(&c->port, f, (size_t)n, c->timeout_ms + 1000);
        if (st)
            return st == ROBOT_ERR_TIMEOUT ? ROBOT_ERR_IO : st;
        int64_t end = robot_now_us() + (int64_t)c->timeout_ms * 1000;
        for (;;) {
            int64_t now = robot_now_us();
            int r = robot_client_next_frame(c, now);
            if (r < 0)
                return ROBOT_ERR_IO;
            if (r == 1) {
                int ours = c->rx.seq == seq &&
                           (c->rx.type == (type | PROTO_T_REPLY) || c->rx.type == PROTO_T_ERROR);
                if (!ours) {
                    c->stale_replies++; /* another session's, or a late one to an earlier try */
                    continue;
                }
                memcpy(reply, c->rx.payload, c->rx.len);
                *rlen = c->rx.len;
                return ROBOT_OK;
            }
            int64_t left = end - now;
            if (left <= 0)
                break;
            robot_port_wait(&c->port, (int)((left + 999) / 1000));
        }
    }
    return ROBOT_ERR_TIMEOUT;
}

/* A request's status, or else whether its reply unpacked (a proto_*_unpack result). */
static robot_status_t unpacked(robot_status_t request, int unpack_rc)
{
    return request ? request : unpack_rc ? ROBOT_ERR_REPLY : ROBOT_OK;
}

robot_status_t robot_client_info(robot_client_t *c, proto_info_t *info)
{
    uint8_t r[PROTO_MAX_PAYLOAD], n = 0;
    robot_status_t st = robot_client_request(c, PROTO_T_INFO, NULL, 0, r, &n);
    return unpacked(st, st ? 0 : proto_info_unpack(r, n, info));
}

int robot_client_mode(robot_client_t *c, uint8_t mode)
{
    uint8_t r[PROTO_MAX_PAYLOAD], n;
    robot_status_t st = robot_client_request(c, PROTO_T_MODE, &mode, 1, r, &n);
    if (st)
        return st;
    return n >= 1 && r[0] == 0 ? ROBOT_OK : (n >= 1 ? (int8_t)r[0] : ROBOT_ERR_REPLY);
}

robot_status_t robot_client_state(robot_client_t *c, const float *x, uint8_t n, proto_action_t *a)
{
    uint32_t bits[PROTO_MAX_STATE];
    if (n > PROTO_MAX_STATE)
        return ROBOT_ERR_ARG;
    memcpy(bits, x, 4u * n);
    uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD], rn;
    robot_status_t st = robot_client_request(c, PROTO_T_STATE, b, proto_state_pack(b, bits, n), r, &rn);
    return unpacked(st, st ? 0 : proto_action_unpack(r, rn, a));
}

robot_status_t robot_client_telemetry(robot_client_t *c, proto_telemetry_t *t)
{
    uint8_t r[PROTO_MAX_PAYLOAD], n = 0;
    robot_status_t st = robot_client_request(c, PROTO_T_TELEMETRY, NULL, 0, r, &n);
    return unpacked(st, st ? 0 : proto_telemetry_unpack(r, n, t));
}

static robot_status_t refused(int *robot_status, const uint8_t *r, uint8_t n)
{
    *robot_status = n ? (int8_t)r[0] : 0;
    return n ? ROBOT_ERR_ROBOT : ROBOT_ERR_REPLY;
}

robot_status_t robot_client_upload(robot_client_t *c, const uint8_t *pol, size_t len,
                                   const robot_upload_opts_t *o, int *robot_status,
                                   const char **step)
{
    uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD], n;
    *robot_status = 0;
    *step = "begin";
    if (len < 8 || len > UINT32_MAX)
        return ROBOT_ERR_ARG;
    uint32_t crc = crc32_update(CRC32_INIT, pol, len);
    proto_put_u32(b, (uint32_t)len);
    proto_put_u32(b + 4, crc);
    robot_status_t st = robot_client_request(c, PROTO_T_UP_BEGIN, b, 8, r, &n);
    if (st)
        return st;
    if (n < 1 || (int8_t)r[0] != 0) {
        if (o->verbose && n >= 5)
            fprintf(stderr, "drl-flash: robot refused %zu bytes (slot capacity %u)\n", len,
                    (unsigned)proto_get_u32(r + 1));
        return refused(robot_status, r, n);
    }
    *step = "chunk";
    /* test hook: the upload is cut after stop_after bytes (a chunk shortened to end there), and
     * never committed, even when stop_after reaches the end of the file */
    size_t end = o->stop_after >= 0 && (unsigned long)o->stop_after < len ? (size_t)o->stop_after : len;
    for (size_t off = 0; off < end;) {
        uint8_t k = (uint8_t)(end - off < PROTO_MAX_CHUNK ? end - off : PROTO_MAX_CHUNK);
        proto_put_u32(b, (uint32_t)off);
        memcpy(b + 4, pol + off, k);
        if (o->corrupt_at >= (long)off && o->corrupt_at < (long)(off + k))
            b[4 + (o->corrupt_at - (long)off)] ^= 0x01;
        st = robot_client_request(c, PROTO_T_UP_CHUNK, b, (uint8_t)(4 + k), r, &n);
        if (st)
            return st;
        if (n < 5)
            return refused(robot_status, r, n);
        uint32_t next = proto_get_u32(r + 1);
        /* a retried chunk whose first copy arrived: the robot is already past it */
        if ((int8_t)r[0] != 0 && next != off + k)
            return refused(robot_status, r, n);
        off += k;
        if (o->verbose && (off % 2048 < PROTO_MAX_CHUNK || off == end)) {
            fprintf(stderr, "\rdrl-flash: %zu / %zu bytes", off, len);
            if (off == end)
                fputc('\n', stderr);
        }
    }
    if (o->stop_after >= 0)
        return ROBOT_OK;
    *step = "commit";
    /* The robot checks the whole policy in flash before it answers (0.15 s on the ATmega64,
     * longer in a simulator on a busy host): give the commit more time than a chunk. */
    int t = c->timeout_ms;
    if (c->timeout_ms < 5000)
        c->timeout_ms = 5000;
    st = robot_client_request(c, PROTO_T_UP_COMMIT, NULL, 0, r, &n);
    c->timeout_ms = t;
    if (st)
        return st;
    /* "no upload begun" can be the answer to a retried commit whose first try went through
     * (its reply came too late): the verify step below decides whether the robot runs the file. */
    int retried_ok = n >= 1 && (int8_t)r[0] == STORE_ERR_STATE;
    if ((n < 1 || (int8_t)r[0] != 0) && !retried_ok)
        return refused(robot_status, r, n);
    *step = "verify";
    proto_info_t info;
    st = robot_client_info(c, &info);
    if (st)
        return st;
    uint32_t file_crc = (uint32_t)pol[len - 4] | (uint32_t)pol[len - 3] << 8 |
                        (uint32_t)pol[len - 2] << 16 | (uint32_t)pol[len - 1] << 24;
    if (info.live_slot == 0xFF || info.pol_bytes != len || info.pol_crc != file_crc)
        return ROBOT_ERR_VERIFY;
    return ROBOT_OK;
}
