/* Messages carried in protocol frames (fw/proto.h): type codes and payload layouts, plus
 * packers and unpackers that both the robot and host programs use. All fields little-endian.
 * A reply has the request's type | PROTO_T_REPLY and the request's seq; every request gets
 * exactly one reply. The first byte of every reply is an int8 status: 0 ok, negative errors
 * (PROTO_ST_*; -1..-5 are qeval_status_t, -10..-13 proto_status_t, -20.. store_status_t).
 *
 *  type  request payload                         reply payload (after int8 status)
 *  0x01  INFO       -                            see proto_info_t (proto_info_unpack); firmware
 *                                                1.1 on appends u32 grid_crc (68 bytes)
 *  0x02  MODE       u8 mode (PROTO_MODE_*)       u8 mode
 *  0x03  STATE      u8 n, f32 x[n] (IEEE bits)   see proto_action_t (proto_action_unpack)
 *  0x04  WHEELS     i16 left, i16 right          -
 *  0x05  STOP       -                            -
 *  0x10  UP_BEGIN   u32 total_bytes, u32 crc32   u32 slot capacity in bytes
 *  0x11  UP_CHUNK   u32 offset, u8 data[1..128]  u32 next expected offset
 *  0x12  UP_COMMIT  -                            u8 live slot, u32 sequence number
 *  0x13  UP_ABORT   -                            -
 *  0x20  TELEMETRY  -                            see proto_telemetry_t
 *  0x7F  (reply only) ERROR: status, u8 offending type (unknown type or short payload)
 *
 * Modes: DIRECT (default after reset): wheels follow WHEELS frames and [=l,r]; STATE frames are
 * answered but do not move the robot. GREEDY: each STATE frame is evaluated on board and its
 * command drives the wheels. In both, the wheels stop if no STATE, WHEELS or [=l,r] arrives for
 * 300 ms (the watchdog); [=l,r] also switches back to DIRECT, as on a stock MiaBot.
 * Uploads: UP_BEGIN, then UP_CHUNK at consecutive offsets, then UP_COMMIT, which makes the
 * policy live only if all total_bytes arrived and the CRC-32 matches (then it survives a reset);
 * anything else leaves the previous policy live. */
#ifndef FW_PROTO_MSG_H
#define FW_PROTO_MSG_H

#include <stdint.h>

#include "fw/proto.h"

#define PROTO_T_REPLY 0x80u
#define PROTO_T_INFO 0x01u
#define PROTO_T_MODE 0x02u
#define PROTO_T_STATE 0x03u
#define PROTO_T_WHEELS 0x04u
#define PROTO_T_STOP 0x05u
#define PROTO_T_UP_BEGIN 0x10u
#define PROTO_T_UP_CHUNK 0x11u
#define PROTO_T_UP_COMMIT 0x12u
#define PROTO_T_UP_ABORT 0x13u
#define PROTO_T_TELEMETRY 0x20u
#define PROTO_T_ERROR 0x7Fu

#define PROTO_MODE_DIRECT 0u
#define PROTO_MODE_GREEDY 1u

#define PROTO_MAX_CHUNK 128u
#define PROTO_MAX_STATE 4u

#define PROTO_ST_OK 0
#define PROTO_ST_NO_POLICY (-30) /* STATE with no live policy */
#define PROTO_ST_BAD_MODE (-31)

#define PROTO_BOARD_HOST 1u
#define PROTO_BOARD_ATMEGA64 2u
#define PROTO_BOARD_SIMAVR 3u

typedef struct {
    int8_t status;
    uint8_t fw_major, fw_minor, board, mode;
    uint8_t live_slot; /* 0, 1, or 0xFF: no policy */
    uint32_t seq, pol_bytes, pol_crc, slot_capacity;
    char problem[17], scheme[17];
    uint8_t ndims, nagents, ncmd, flags;
    uint16_t nfeatures;
    uint8_t nactions[4];
    uint32_t grid_crc; /* qeval_signature() of the live policy (firmware 1.1 on) */
    uint8_t has_grid_crc; /* unpack: 1 if the reply carried grid_crc */
} proto_info_t;
#define PROTO_INFO_BYTES 68u
#define PROTO_INFO_BYTES_V10 64u /* firmware 1.0: no grid_crc */

typedef struct {
    int8_t status;
    uint8_t nagents;
    uint8_t action[4];
    uint8_t ncmd;
    int32_t cmd[4];        /* q16.16 SI */
    int16_t wheel[2];      /* left, right in MiaBot units, as sent to the wheels (greedy mode) */
    uint32_t cycles;       /* CPU cycles of the decision on the robot (0 where not measured) */
    uint16_t nfeat_used;   /* features that entered the sums */
} proto_action_t;
#define PROTO_ACTION_BYTES 34u

typedef struct {
    int8_t status;
    uint8_t mode;
    uint8_t wheels_stopped_by_watchdog;
    uint32_t uptime_ms;
    int16_t wheel[2];
    uint32_t decisions;
    uint32_t last_cycles;
    uint16_t watchdog_trips;
    uint16_t unknown; /* frames of unknown type, bad payloads, unknown bracket commands */
    proto_counters_t rx;
} proto_telemetry_t;
#define PROTO_TELEMETRY_BYTES 37u

/* Packers return payload bytes written (callers give PROTO_MAX_PAYLOAD bytes); unpackers
 * return PROTO_OK or PROTO_ERR_SHORT. */
uint8_t proto_info_pack(uint8_t *b, const proto_info_t *m);
int proto_info_unpack(const uint8_t *b, uint8_t len, proto_info_t *m);
uint8_t proto_action_pack(uint8_t *b, const proto_action_t *m);
int proto_action_unpack(const uint8_t *b, uint8_t len, proto_action_t *m);
uint8_t proto_telemetry_pack(uint8_t *b, const proto_telemetry_t *m);
int proto_telemetry_unpack(const uint8_t *b, uint8_t len, proto_telemetry_t *m);

/* STATE request from float32 bit patterns (n <= PROTO_MAX_STATE). */
uint8_t proto_state_pack(uint8_t *b, const uint32_t *bits, uint8_t n);
/* Decodes a STATE request; bits gets n values. PROTO_ERR_SHORT / PROTO_ERR_ARG on bad input. */
int proto_state_unpack(const uint8_t *b, uint8_t len, uint32_t *bits, uint8_t *n);

#endif
