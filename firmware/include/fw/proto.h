/* Serial protocol framing, shared by the robot firmware and host programs (library drl_proto).
 *
 * One byte stream carries two kinds of traffic:
 *   - MiaBot bracket commands, ASCII: "[=<l>,<r>]" wheel speeds, "[s]" stop, "[?]" version,
 *     "[t]" test. Anything between '[' and ']' (at most PROTO_MAX_ASCII bytes) is one command.
 *   - Binary frames:
 *       off  size  field
 *         0    1   PROTO_SOF1 0xA5
 *         1    1   PROTO_SOF2 0x5A
 *         2    1   len     payload bytes, 0..PROTO_MAX_PAYLOAD
 *         3    1   type    PROTO_T_* (fw/proto_msg.h); a reply has type | 0x80
 *         4    1   seq     chosen by the host, echoed in the reply
 *         5  len   payload little-endian fields (fw/proto_msg.h)
 *     5+len    2   crc     CRC-16/CCITT-FALSE (fw/crc.h) of bytes 2 .. 4+len, low byte first
 *     A frame is len + PROTO_OVERHEAD bytes; the largest is PROTO_MAX_FRAME.
 *
 * The receiver is a byte-at-a-time state machine with fixed buffers. Bytes outside a frame or
 * bracket command are dropped and counted (garbage); a len above PROTO_MAX_PAYLOAD (oversize),
 * a wrong CRC (crc), a bracket command longer than PROTO_MAX_ASCII (ascii_overflow), and a frame
 * or command that stops for more than PROTO_TIMEOUT_MS between bytes (truncated) are dropped
 * and counted, and the receiver goes back to hunting for 0xA5 or '[' with the next byte, so a frame that
 * follows garbage or a bad frame is still found (a garbage "A5 5A len" can swallow up to len + 4
 * following bytes; the host retries on a missing reply). */
#ifndef FW_PROTO_H
#define FW_PROTO_H

#include <stddef.h>
#include <stdint.h>

#define PROTO_SOF1 0xA5u
#define PROTO_SOF2 0x5Au
#define PROTO_MAX_PAYLOAD 160u
#define PROTO_OVERHEAD 7u
#define PROTO_MAX_FRAME (PROTO_MAX_PAYLOAD + PROTO_OVERHEAD)
#define PROTO_MAX_ASCII 24u
#define PROTO_TIMEOUT_MS 50u /* about 576 byte times at 115200 baud */

typedef enum {
    PROTO_OK = 0,
    PROTO_ERR_SPACE = -10, /* output buffer too small */
    PROTO_ERR_ARG = -11,   /* payload longer than PROTO_MAX_PAYLOAD, or bad argument */
    PROTO_ERR_SHORT = -12, /* a payload is shorter than its message needs */
    PROTO_ERR_TYPE = -13   /* unknown message type */
} proto_status_t;

typedef enum {
    PROTO_EV_NONE = 0,
    PROTO_EV_FRAME = 1, /* a good frame: type, seq, len, payload in the parser */
    PROTO_EV_ASCII = 2  /* a bracket command: ascii[0..ascii_len) without the brackets */
} proto_event_t;

typedef struct {
    uint16_t frames;         /* good frames */
    uint16_t ascii;          /* bracket commands */
    uint16_t garbage;        /* bytes dropped outside frames */
    uint16_t crc;            /* frames with a wrong CRC */
    uint16_t oversize;       /* frames whose len was above PROTO_MAX_PAYLOAD */
    uint16_t truncated;      /* frames or commands cut by a gap longer than PROTO_TIMEOUT_MS */
    uint16_t ascii_overflow; /* bracket commands longer than PROTO_MAX_ASCII */
} proto_counters_t;

typedef struct {
    uint8_t state;
    uint8_t len, type, seq;
    uint8_t pos;
    uint16_t crc;
    uint8_t crc_lo;
    uint8_t ascii_len;
    uint32_t last_ms;
    uint8_t payload[PROTO_MAX_PAYLOAD];
    char ascii[PROTO_MAX_ASCII + 1]; /* zero-terminated */
    proto_counters_t cnt;
} proto_parser_t;

void proto_parser_init(proto_parser_t *p);

/* Feeds one received byte; now_ms is any millisecond clock (only differences count).
 * Returns PROTO_EV_FRAME or PROTO_EV_ASCII when the byte completes one; the frame (type, seq,
 * len, payload) or command (ascii) stays valid until the next call. Never fails. */
proto_event_t proto_parser_feed(proto_parser_t *p, uint8_t byte, uint32_t now_ms);

/* Drops a frame or command that has been waiting more than PROTO_TIMEOUT_MS for its next byte
 * (counted as truncated). Call it when no byte arrives; feed() does the same check itself. */
void proto_parser_tick(proto_parser_t *p, uint32_t now_ms);

/* 1 while the parser is inside a frame or bracket command. */
int proto_parser_busy(const proto_parser_t *p);

/* Writes a frame into out (cap bytes). Returns its length (len + PROTO_OVERHEAD),
 * PROTO_ERR_ARG if len > PROTO_MAX_PAYLOAD, PROTO_ERR_SPACE if cap is too small. */
int proto_frame_encode(uint8_t *out, size_t cap, uint8_t type, uint8_t seq, const uint8_t *payload,
                       uint8_t len);

/* Little-endian field helpers for payloads. */
void proto_put_u16(uint8_t *b, uint16_t v);
void proto_put_u32(uint8_t *b, uint32_t v);
uint16_t proto_get_u16(const uint8_t *b);
uint32_t proto_get_u32(const uint8_t *b);

#endif
