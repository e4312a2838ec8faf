#define _XOPEN_SOURCE 700
#include "flash/link.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "fw/crc.h"

int link_open(link_t *l, const char *dev)
{
    memset(l, 0, sizeof *l);
    l->timeout_ms = 1000;
    l->retries = 2;
    proto_parser_init(&l->rx);
    l->fd = open(dev, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (l->fd < 0)
        return LINK_ERR_IO;
    struct termios t;
    if (tcgetattr(l->fd, &t) == 0) {
        t.c_iflag &= ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON |
                                 IXOFF);
        t.c_oflag &= ~(tcflag_t)OPOST;
        t.c_lflag &= ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
        t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB | CSTOPB);
        t.c_cflag |= CS8 | CLOCAL | CREAD;
        t.c_cc[VMIN] = 0;
        t.c_cc[VTIME] = 0;
        cfsetispeed(&t, B115200);
        cfsetospeed(&t, B115200);
        tcsetattr(l->fd, TCSANOW, &t);
    }
    return LINK_OK;
}

void link_close(link_t *l)
{
    if (l->fd >= 0)
        close(l->fd);
    l->fd = -1;
}

static uint32_t now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint32_t)(t.tv_sec * 1000 + t.tv_nsec / 1000000);
}

static int write_all(int fd, const uint8_t *b, size_t n)
{
    while (n) {
        ssize_t k = write(fd, b, n);
        if (k < 0) {
            if (errno == EAGAIN || errno == EINTR) {
                struct pollfd p = {.fd = fd, .events = POLLOUT};
                poll(&p, 1, 50);
                continue;
            }
            return LINK_ERR_IO;
        }
        b += k;
        n -= (size_t)k;
    }
    return LINK_OK;
}

int link_request(link_t *l, uint8_t type, const uint8_t *payload, uint8_t len, uint8_t *reply,
                 uint8_t *rlen)
{
    uint8_t f[PROTO_MAX_FRAME];
    for (int attempt = 0; attempt <= l->retries; attempt++) {
        uint8_t seq = ++l->seq;
        int n = proto_frame_encode(f, sizeof f, type, seq, payload, len);
        if (n < 0)
            return n;
        if (write_all(l->fd, f, (size_t)n))
            return LINK_ERR_IO;
        uint32_t t0 = now_ms();
        for (;;) {
            int left = l->timeout_ms - (int)(now_ms() - t0);
            if (left <= 0)
                break;
            struct pollfd p = {.fd = l->fd, .events = POLLIN};
            if (poll(&p, 1, left) <= 0)
                continue;
            uint8_t buf[256];
            ssize_t k = read(l->fd, buf, sizeof buf);
            if (k < 0 && errno != EAGAIN && errno != EINTR)
                return LINK_ERR_IO;
            for (ssize_t i = 0; i < k; i++) {
                if (proto_parser_feed(&l->rx, buf[i], now_ms()) != PROTO_EV_FRAME)
                    continue;
                if (l->rx.seq != seq)
                    continue; /* a late reply to an earlier attempt */
                if (l->rx.type != (type | PROTO_T_REPLY) && l->rx.type != PROTO_T_ERROR)
                    return LINK_ERR_REPLY;
                memcpy(reply, l->rx.payload, l->rx.len);
                *rlen = l->rx.len;
                return LINK_OK;
            }
        }
    }
    return LINK_ERR_TIMEOUT;
}

int link_info(link_t *l, proto_info_t *info)
{
    uint8_t r[PROTO_MAX_PAYLOAD], n;
    int st = link_request(l, PROTO_T_INFO, NULL, 0, r, &n);
    if (st)
        return st;
    return proto_info_unpack(r, n, info) ? LINK_ERR_REPLY : LINK_OK;
}

int link_mode(link_t *l, uint8_t mode)
{
    uint8_t r[PROTO_MAX_PAYLOAD], n;
    int st = link_request(l, PROTO_T_MODE, &mode, 1, r, &n);
    if (st)
        return st;
    return n >= 1 && r[0] == 0 ? LINK_OK : (n >= 1 ? (int8_t)r[0] : LINK_ERR_REPLY);
}

int link_state(link_t *l, const float *x, uint8_t n, proto_action_t *a)
{
    uint32_t bits[PROTO_MAX_STATE];
    if (n > PROTO_MAX_STATE)
        return PROTO_ERR_ARG;
    memcpy(bits, x, 4u * n);
    uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD], rn;
    int st = link_request(l, PROTO_T_STATE, b, proto_state_pack(b, bits, n), r, &rn);
    if (st)
        return st;
    return proto_action_unpack(r, rn, a) ? LINK_ERR_REPLY : LINK_OK;
}

int link_telemetry(link_t *l, proto_telemetry_t *t)
{
    uint8_t r[PROTO_MAX_PAYLOAD], n;
    int st = link_request(l, PROTO_T_TELEMETRY, NULL, 0, r, &n);
    if (st)
        return st;
    return proto_telemetry_unpack(r, n, t) ? LINK_ERR_REPLY : LINK_OK;
}

int link_upload(link_t *l, const uint8_t *pol, size_t len, const link_upload_opts_t *o,
                int *robot_status)
{
    uint8_t b[PROTO_MAX_PAYLOAD], r[PROTO_MAX_PAYLOAD], n;
    *robot_status = 0;
    uint32_t crc = crc32_update(CRC32_INIT, pol, len);
    proto_put_u32(b, (uint32_t)len);
    proto_put_u32(b + 4, crc);
    int st = link_request(l, PROTO_T_UP_BEGIN, b, 8, r, &n);
    if (st)
        return st;
    if (n < 1 || (int8_t)r[0] != 0) {
        *robot_status = n ? (int8_t)r[0] : LINK_ERR_REPLY;
        if (o->verbose && n >= 5)
            fprintf(stderr, "drl-flash: robot refused %zu bytes (slot capacity %u)\n", len,
                    (unsigned)proto_get_u32(r + 1));
        return *robot_status;
    }
    for (size_t off = 0; off < len;) {
        if (o->stop_after >= 0 && (long)off >= o->stop_after)
            return LINK_OK; /* test hook: the upload is cut here */
        uint8_t k = (uint8_t)(len - off < PROTO_MAX_CHUNK ? len - off : PROTO_MAX_CHUNK);
        proto_put_u32(b, (uint32_t)off);
        memcpy(b + 4, pol + off, k);
        if (o->corrupt_at >= (long)off && o->corrupt_at < (long)(off + k))
            b[4 + (o->corrupt_at - (long)off)] ^= 0x01;
        st = link_request(l, PROTO_T_UP_CHUNK, b, (uint8_t)(4 + k), r, &n);
        if (st)
            return st;
        if (n < 5)
            return LINK_ERR_REPLY;
        uint32_t next = proto_get_u32(r + 1);
        /* a retried chunk whose first copy arrived: the robot is already past it */
        if ((int8_t)r[0] != 0 && next != off + k) {
            *robot_status = (int8_t)r[0];
            return *robot_status;
        }
        off += k;
        if (o->verbose && (off % 2048 < PROTO_MAX_CHUNK || off == len)) {
            fprintf(stderr, "\rdrl-flash: %zu / %zu bytes", off, len);
            if (off == len)
                fputc('\n', stderr);
        }
    }
    st = link_request(l, PROTO_T_UP_COMMIT, NULL, 0, r, &n);
    if (st)
        return st;
    if (n < 1 || (int8_t)r[0] != 0) {
        *robot_status = n ? (int8_t)r[0] : LINK_ERR_REPLY;
        return *robot_status;
    }
    proto_info_t info;
    st = link_info(l, &info);
    if (st)
        return st;
    uint32_t file_crc = (uint32_t)pol[len - 4] | (uint32_t)pol[len - 3] << 8 |
                        (uint32_t)pol[len - 2] << 16 | (uint32_t)pol[len - 1] << 24;
    if (info.live_slot == 0xFF || info.pol_bytes != len || info.pol_crc != file_crc)
        return LINK_ERR_VERIFY;
    return LINK_OK;
}
