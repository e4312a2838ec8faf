#include "fw/proto.h"

#include <string.h>

#include "fw/crc.h"

enum { S_HUNT, S_SOF2, S_LEN, S_TYPE, S_SEQ, S_PAYLOAD, S_CRC0, S_CRC1, S_ASCII };

void proto_parser_init(proto_parser_t *p)
{
    memset(p, 0, sizeof *p);
    p->state = S_HUNT;
}

int proto_parser_busy(const proto_parser_t *p)
{
    return p->state != S_HUNT;
}

static void count(uint16_t *c)
{
    if (*c != 0xFFFFu) /* saturate rather than wrap: a counter that reads 0 again would lie */
        (*c)++;
}

void proto_parser_tick(proto_parser_t *p, uint32_t now_ms)
{
    if (p->state != S_HUNT && (uint32_t)(now_ms - p->last_ms) > PROTO_TIMEOUT_MS) {
        count(&p->cnt.truncated);
        p->state = S_HUNT;
    }
}

/* What a byte means while hunting: the start of a frame, of a bracket command, or garbage. */
static void hunt(proto_parser_t *p, uint8_t b)
{
    if (b == PROTO_SOF1) {
        p->state = S_SOF2;
    } else if (b == '[') {
        p->state = S_ASCII;
        p->ascii_len = 0;
    } else {
        p->state = S_HUNT;
        /* line ends and spaces between bracket commands are normal, not garbage */
        if (b != '\r' && b != '\n' && b != ' ')
            count(&p->cnt.garbage);
    }
}

proto_event_t proto_parser_feed(proto_parser_t *p, uint8_t b, uint32_t now_ms)
{
    proto_parser_tick(p, now_ms);
    p->last_ms = now_ms;
    switch (p->state) {
    case S_HUNT:
        hunt(p, b);
        return PROTO_EV_NONE;
    case S_SOF2:
        if (b == PROTO_SOF2) {
            p->state = S_LEN;
        } else {
            count(&p->cnt.garbage); /* the 0xA5 before was garbage */
            hunt(p, b);
        }
        return PROTO_EV_NONE;
    case S_LEN:
        if (b > PROTO_MAX_PAYLOAD) {
            count(&p->cnt.oversize);
            p->state = S_HUNT;
            return PROTO_EV_NONE;
        }
        p->len = b;
        p->crc = crc16_byte(CRC16_INIT, b);
        p->state = S_TYPE;
        return PROTO_EV_NONE;
    case S_TYPE:
        p->type = b;
        p->crc = crc16_byte(p->crc, b);
        p->state = S_SEQ;
        return PROTO_EV_NONE;
    case S_SEQ:
        p->seq = b;
        p->crc = crc16_byte(p->crc, b);
        p->pos = 0;
        p->state = p->len ? S_PAYLOAD : S_CRC0;
        return PROTO_EV_NONE;
    case S_PAYLOAD:
        p->payload[p->pos++] = b; /* pos < len <= PROTO_MAX_PAYLOAD */
        p->crc = crc16_byte(p->crc, b);
        if (p->pos == p->len)
            p->state = S_CRC0;
        return PROTO_EV_NONE;
    case S_CRC0:
        p->crc_lo = b;
        p->state = S_CRC1;
        return PROTO_EV_NONE;
    case S_CRC1:
        p->state = S_HUNT;
        if ((uint16_t)(p->crc_lo | (uint16_t)b << 8) != p->crc) {
            count(&p->cnt.crc);
            return PROTO_EV_NONE;
        }
        count(&p->cnt.frames);
        return PROTO_EV_FRAME;
    case S_ASCII:
        if (b == ']') {
            p->ascii[p->ascii_len] = '\0';
            p->state = S_HUNT;
            count(&p->cnt.ascii);
            return PROTO_EV_ASCII;
        }
        if (b == '[' || b == PROTO_SOF1 || p->ascii_len >= PROTO_MAX_ASCII) {
            /* a command never holds these: the old one was cut, start over with this byte */
            count(&p->cnt.ascii_overflow);
            hunt(p, b);
            return PROTO_EV_NONE;
        }
        p->ascii[p->ascii_len++] = (char)b;
        return PROTO_EV_NONE;
    default:
        p->state = S_HUNT;
        return PROTO_EV_NONE;
    }
}

int proto_frame_encode(uint8_t *out, size_t cap, uint8_t type, uint8_t seq, const uint8_t *payload,
                       uint8_t len)
{
    if (len > PROTO_MAX_PAYLOAD)
        return PROTO_ERR_ARG;
    if (cap < (size_t)len + PROTO_OVERHEAD)
        return PROTO_ERR_SPACE;
    out[0] = PROTO_SOF1;
    out[1] = PROTO_SOF2;
    out[2] = len;
    out[3] = type;
    out[4] = seq;
    if (len)
        memcpy(out + 5, payload, len);
    uint16_t crc = crc16_update(CRC16_INIT, out + 2, (size_t)len + 3u);
    out[5 + len] = (uint8_t)crc;
    out[6 + len] = (uint8_t)(crc >> 8);
    return (int)len + (int)PROTO_OVERHEAD;
}

void proto_put_u16(uint8_t *b, uint16_t v)
{
    b[0] = (uint8_t)v;
    b[1] = (uint8_t)(v >> 8);
}

void proto_put_u32(uint8_t *b, uint32_t v)
{
    b[0] = (uint8_t)v;
    b[1] = (uint8_t)(v >> 8);
    b[2] = (uint8_t)(v >> 16);
    b[3] = (uint8_t)(v >> 24);
}

uint16_t proto_get_u16(const uint8_t *b)
{
    return (uint16_t)(b[0] | (uint16_t)b[1] << 8);
}

uint32_t proto_get_u32(const uint8_t *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}
