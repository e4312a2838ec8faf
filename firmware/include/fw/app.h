/* The robot application, the same on every board: bytes from the host link go through the
 * protocol parser (fw/proto.h); frames and bracket commands are answered; STATE frames are
 * evaluated with the live policy (fw/qeval.h, fw/store.h); the wheels stop when no command
 * arrives for APP_WATCHDOG_MS. Boards call app_init once and app_poll forever. */
#ifndef FW_APP_H
#define FW_APP_H

#include <stdint.h>

#include "fw/proto_msg.h"
#include "fw/store.h"

#define FW_VERSION_MAJOR 1u
#define FW_VERSION_MINOR 1u /* 1.1: INFO carries the policy's grid_crc */
#define APP_WATCHDOG_MS 300u
#define APP_UNITS_PER_MPS 500   /* MiaBot wheel units per m/s, as public drivers use */
#define APP_HALF_BASE_MM 35     /* half the wheel base (70 mm) */

typedef struct {
    proto_parser_t rx;
    store_t store;
    qeval_work_t work;
    uint8_t mode;
    int16_t wheel[2];
    int32_t w_int;           /* integrated angular speed, q16.16 rad/s (POL_DRIVE_VA) */
    uint32_t last_cmd_ms;
    uint8_t stopped_by_watchdog;
    uint16_t watchdog_trips;
    uint16_t unknown;
    uint32_t decisions;
    uint32_t last_cycles;
    uint8_t tx[PROTO_MAX_FRAME];
    uint8_t reply[PROTO_MAX_PAYLOAD];
} app_t;

void app_init(app_t *a);

/* Handles every byte waiting on the link, then the watchdog. Never blocks on input. */
void app_poll(app_t *a);

/* Wheel speeds for command v (m/s), w (rad/s), both q16.16, clamped to +-HAL_WHEEL_MAX.
 * Scaling and overflow: inputs clamped to +-2^22 (64 m/s, 64 rad/s) first, so every product
 * stays below 2^31. */
void app_wheels_from_vw(int32_t v_q16, int32_t w_q16, int16_t *left, int16_t *right);

#endif
