/* Host side of the robot's serial protocol (fw/proto.h, fw/proto_msg.h): open a serial device
 * (Bluetooth rfcomm, USB serial, or the pseudo-terminal of drl-robot-emu / drl-avrsim), send
 * requests and wait for their replies, upload a policy. Blocking, one request at a time. */
#ifndef FLASH_LINK_H
#define FLASH_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "fw/proto.h"
#include "fw/proto_msg.h"

typedef enum {
    LINK_OK = 0,
    LINK_ERR_IO = -50,      /* open, read or write failed (errno says why) */
    LINK_ERR_TIMEOUT = -51, /* no reply within timeout_ms after all retries */
    LINK_ERR_REPLY = -52,   /* a reply that is not what was asked for */
    LINK_ERR_VERIFY = -53   /* the robot's policy after an upload is not the one sent */
} link_status_t;

typedef struct {
    int fd;
    int timeout_ms;  /* per attempt; default 1000 */
    int retries;     /* extra attempts for a request without a reply; default 2 */
    uint8_t seq;
    proto_parser_t rx;
} link_t;

/* Opens dev raw at 115200 8N1. LINK_OK or LINK_ERR_IO. */
int link_open(link_t *l, const char *dev);
void link_close(link_t *l);

/* Sends a request; waits for the reply with the same seq (other bytes are skipped).
 * reply gets up to PROTO_MAX_PAYLOAD bytes, *rlen their count. An ERROR frame counts as the
 * reply (its status is reply[0]). */
int link_request(link_t *l, uint8_t type, const uint8_t *payload, uint8_t len, uint8_t *reply,
                 uint8_t *rlen);

int link_info(link_t *l, proto_info_t *info);
int link_mode(link_t *l, uint8_t mode);
/* STATE request with n float values; *a gets the decoded reply (a->status from the robot). */
int link_state(link_t *l, const float *x, uint8_t n, proto_action_t *a);
int link_telemetry(link_t *l, proto_telemetry_t *t);

typedef struct {
    long stop_after;   /* test hook: stop sending after this many bytes, no commit (-1: off) */
    long corrupt_at;   /* test hook: flip one bit of this byte as sent (-1: off) */
    int verbose;
} link_upload_opts_t;

/* Uploads a .pol: BEGIN, chunks of PROTO_MAX_CHUNK, COMMIT, then INFO to check the robot's live
 * policy has the file's size and CRC. Returns LINK_OK, a link error, or the robot's negative
 * status (store_status_t) of the step that failed; *robot_status gets that status too. */
int link_upload(link_t *l, const uint8_t *pol, size_t len, const link_upload_opts_t *o,
                int *robot_status);

#endif
