#include "fw/proto_msg.h"

#include <string.h>

/* The start of a reply's unpack: m (size bytes) zeroed, then the status byte read. A refusal
 * (status != 0) may come without the rest, a success must have body bytes. Returns 1 when
 * the body follows, else what the unpack returns (PROTO_OK for a short refusal). */
static int unpack_reply_head(const uint8_t *b, uint8_t len, uint8_t body, void *m, size_t size,
                             int8_t *status)
{
    memset(m, 0, size);
    if (len < 1)
        return PROTO_ERR_SHORT;
    *status = (int8_t)b[0];
    if (len < body)
        return *status ? PROTO_OK : PROTO_ERR_SHORT;
    return 1;
}

uint8_t proto_info_pack(uint8_t *b, const proto_info_t *m)
{
    memset(b, 0, PROTO_INFO_BYTES);
    b[0] = (uint8_t)m->status;
    b[1] = m->fw_major;
    b[2] = m->fw_minor;
    b[3] = m->board;
    b[4] = m->mode;
    b[5] = m->live_slot;
    b[6] = m->ndims;
    b[7] = m->nagents;
    proto_put_u32(b + 8, m->seq);
    proto_put_u32(b + 12, m->pol_bytes);
    proto_put_u32(b + 16, m->pol_crc);
    proto_put_u32(b + 20, m->slot_capacity);
    memcpy(b + 24, m->problem, 16);
    memcpy(b + 40, m->scheme, 16);
    b[56] = m->ncmd;
    b[57] = m->flags;
    proto_put_u16(b + 58, m->nfeatures);
    memcpy(b + 60, m->nactions, 4);
    proto_put_u32(b + 64, m->grid_crc);
    return PROTO_INFO_BYTES;
}

int proto_info_unpack(const uint8_t *b, uint8_t len, proto_info_t *m)
{
    int rc = unpack_reply_head(b, len, PROTO_INFO_BYTES_V10, m, sizeof *m, &m->status);
    if (rc != 1)
        return rc;
    m->fw_major = b[1];
    m->fw_minor = b[2];
    m->board = b[3];
    m->mode = b[4];
    m->live_slot = b[5];
    m->ndims = b[6];
    m->nagents = b[7];
    m->seq = proto_get_u32(b + 8);
    m->pol_bytes = proto_get_u32(b + 12);
    m->pol_crc = proto_get_u32(b + 16);
    m->slot_capacity = proto_get_u32(b + 20);
    memcpy(m->problem, b + 24, 16);
    memcpy(m->scheme, b + 40, 16);
    m->ncmd = b[56];
    m->flags = b[57];
    m->nfeatures = proto_get_u16(b + 58);
    memcpy(m->nactions, b + 60, 4);
    if (len >= PROTO_INFO_BYTES) {
        m->grid_crc = proto_get_u32(b + 64);
        m->has_grid_crc = 1;
    }
    return PROTO_OK;
}

uint8_t proto_action_pack(uint8_t *b, const proto_action_t *m)
{
    b[0] = (uint8_t)m->status;
    b[1] = m->nagents;
    memcpy(b + 2, m->action, 4);
    b[6] = m->ncmd;
    b[7] = 0;
    for (uint8_t j = 0; j < 4; j++)
        proto_put_u32(b + 8 + 4 * j, (uint32_t)m->cmd[j]);
    proto_put_u16(b + 24, (uint16_t)m->wheel[0]);
    proto_put_u16(b + 26, (uint16_t)m->wheel[1]);
    proto_put_u32(b + 28, m->cycles);
    proto_put_u16(b + 32, m->nfeat_used);
    return PROTO_ACTION_BYTES;
}

int proto_action_unpack(const uint8_t *b, uint8_t len, proto_action_t *m)
{
    int rc = unpack_reply_head(b, len, PROTO_ACTION_BYTES, m, sizeof *m, &m->status);
    if (rc != 1)
        return rc;
    m->nagents = b[1];
    memcpy(m->action, b + 2, 4);
    m->ncmd = b[6];
    for (uint8_t j = 0; j < 4; j++)
        m->cmd[j] = (int32_t)proto_get_u32(b + 8 + 4 * j);
    m->wheel[0] = (int16_t)proto_get_u16(b + 24);
    m->wheel[1] = (int16_t)proto_get_u16(b + 26);
    m->cycles = proto_get_u32(b + 28);
    m->nfeat_used = proto_get_u16(b + 32);
    return PROTO_OK;
}

uint8_t proto_telemetry_pack(uint8_t *b, const proto_telemetry_t *m)
{
    b[0] = (uint8_t)m->status;
    b[1] = m->mode;
    b[2] = m->wheels_stopped_by_watchdog;
    proto_put_u32(b + 3, m->uptime_ms);
    proto_put_u16(b + 7, (uint16_t)m->wheel[0]);
    proto_put_u16(b + 9, (uint16_t)m->wheel[1]);
    proto_put_u32(b + 11, m->decisions);
    proto_put_u32(b + 15, m->last_cycles);
    proto_put_u16(b + 19, m->watchdog_trips);
    proto_put_u16(b + 21, m->unknown);
    proto_put_u16(b + 23, m->rx.frames);
    proto_put_u16(b + 25, m->rx.ascii);
    proto_put_u16(b + 27, m->rx.garbage);
    proto_put_u16(b + 29, m->rx.crc);
    proto_put_u16(b + 31, m->rx.oversize);
    proto_put_u16(b + 33, m->rx.truncated);
    proto_put_u16(b + 35, m->rx.ascii_overflow);
    return PROTO_TELEMETRY_BYTES;
}

int proto_telemetry_unpack(const uint8_t *b, uint8_t len, proto_telemetry_t *m)
{
    memset(m, 0, sizeof *m);
    if (len < PROTO_TELEMETRY_BYTES)
        return PROTO_ERR_SHORT;
    m->status = (int8_t)b[0];
    m->mode = b[1];
    m->wheels_stopped_by_watchdog = b[2];
    m->uptime_ms = proto_get_u32(b + 3);
    m->wheel[0] = (int16_t)proto_get_u16(b + 7);
    m->wheel[1] = (int16_t)proto_get_u16(b + 9);
    m->decisions = proto_get_u32(b + 11);
    m->last_cycles = proto_get_u32(b + 15);
    m->watchdog_trips = proto_get_u16(b + 19);
    m->unknown = proto_get_u16(b + 21);
    m->rx.frames = proto_get_u16(b + 23);
    m->rx.ascii = proto_get_u16(b + 25);
    m->rx.garbage = proto_get_u16(b + 27);
    m->rx.crc = proto_get_u16(b + 29);
    m->rx.oversize = proto_get_u16(b + 31);
    m->rx.truncated = proto_get_u16(b + 33);
    m->rx.ascii_overflow = proto_get_u16(b + 35);
    return PROTO_OK;
}

uint8_t proto_state_pack(uint8_t *b, const uint32_t *bits, uint8_t n)
{
    if (n > PROTO_MAX_STATE)
        n = PROTO_MAX_STATE;
    b[0] = n;
    for (uint8_t i = 0; i < n; i++)
        proto_put_u32(b + 1 + 4 * i, bits[i]);
    return (uint8_t)(1 + 4 * n);
}

int proto_state_unpack(const uint8_t *b, uint8_t len, uint32_t *bits, uint8_t *n)
{
    *n = 0;
    if (len < 1)
        return PROTO_ERR_SHORT;
    if (b[0] > PROTO_MAX_STATE)
        return PROTO_ERR_ARG;
    if (len < 1u + 4u * b[0])
        return PROTO_ERR_SHORT;
    *n = b[0];
    for (uint8_t i = 0; i < *n; i++)
        bits[i] = proto_get_u32(b + 1 + 4 * i);
    return PROTO_OK;
}
