/* The host's client of the robot's serial protocol (fw/proto.h, fw/proto_msg.h), used by
 * drl-flash (upload, info, mode, bench), drl-link (STATE frames and stops in its own loop) and
 * the end-to-end tests. Over robot/port.h.
 *
 * Sequence numbers: a session starts at a random sequence number (getrandom, else the clock and
 * the pid), and a reply counts only if it has the request's sequence number AND its type (or is
 * an ERROR frame for that sequence). A reply an earlier session left on the line (a request that
 * timed out, a program killed while waiting) is skipped, never taken for this session's; the
 * port also flushes its input on open.
 *
 * Two ways to use it: blocking, one request at a time (robot_client_request and the helpers
 * below), or non-blocking (robot_client_send, then robot_client_next_frame in the caller's own
 * poll loop, as drl-link does). */
#ifndef ROBOT_CLIENT_H
#define ROBOT_CLIENT_H

#include <stddef.h>
#include <stdint.h>

#include "fw/proto.h"
#include "fw/proto_msg.h"
#include "robot/port.h"
#include "robot/status.h"

typedef struct {
    robot_port_t port;
    int timeout_ms; /* per attempt; default 1000 */
    int retries;    /* extra attempts for a request without a reply; default 2 */
    uint8_t seq;    /* last sequence number sent */
    proto_parser_t rx;
    uint8_t buf[512]; /* bytes read from the port, not yet parsed */
    uint16_t buf_pos, buf_len;
    uint32_t stale_replies; /* frames skipped: another sequence number or type */
} robot_client_t;

/* Sets up c for path and baud (not opened); the sequence starts at a random number.
 * ROBOT_OK or ROBOT_ERR_ARG. */
robot_status_t robot_client_init(robot_client_t *c, const char *path, int baud);

/* robot_client_init and robot_port_open: ROBOT_OK, ROBOT_ERR_ARG, ROBOT_ERR_IO, NOT_TTY. */
robot_status_t robot_client_open(robot_client_t *c, const char *path);
void robot_client_close(robot_client_t *c);

/* Resets the frame parser and drops unparsed bytes (after a reopen). */
void robot_client_reset(robot_client_t *c);

/* Non-blocking: sends a frame with the next sequence number (*seq gets it, may be NULL). What
 * the port could not take is dropped and counted there. ROBOT_OK or a port status. */
robot_status_t robot_client_send(robot_client_t *c, uint8_t type, const uint8_t *payload,
                                 uint8_t len, uint8_t *seq, int64_t now_us);

/* Non-blocking: parses waiting input; returns 1 when a whole frame is in c->rx (type, seq,
 * payload, len), 0 when no more input waits, or a port status (the port closed). */
int robot_client_next_frame(robot_client_t *c, int64_t now_us);

/* Blocking: sends a request and waits for its reply (see above); reply gets up to
 * PROTO_MAX_PAYLOAD bytes, *rlen their count. An ERROR frame counts as the reply (its status
 * is reply[0]). ROBOT_OK, ROBOT_ERR_TIMEOUT, ROBOT_ERR_IO. */
robot_status_t robot_client_request(robot_client_t *c, uint8_t type, const uint8_t *payload,
                                    uint8_t len, uint8_t *reply, uint8_t *rlen);

robot_status_t robot_client_info(robot_client_t *c, proto_info_t *info);
/* ROBOT_OK, a link status, or the robot's negative status (PROTO_ST_BAD_MODE). */
int robot_client_mode(robot_client_t *c, uint8_t mode);
/* STATE request with n float values; *a gets the decoded reply (a->status from the robot). */
robot_status_t robot_client_state(robot_client_t *c, const float *x, uint8_t n, proto_action_t *a);
robot_status_t robot_client_telemetry(robot_client_t *c, proto_telemetry_t *t);

typedef struct {
    long stop_after; /* test hook: stop sending after this many bytes, no commit (-1: off) */
    long corrupt_at; /* test hook: flip one bit of this byte as sent (-1: off) */
    int verbose;     /* progress on stderr */
} robot_upload_opts_t;

/* Uploads a .pol: BEGIN, chunks of PROTO_MAX_CHUNK, COMMIT, then INFO to check that the robot's
 * live policy has the file's size and CRC. Returns ROBOT_OK, a link status (ROBOT_ERR_*), or
 * ROBOT_ERR_ROBOT with *robot_status the robot's own negative status of the step that failed
 * (store_status_t: -24 the bytes arrived damaged, -25 format, -27 the policy's CRC, ...);
 * *step names that step ("begin", "chunk", "commit", "verify"). */
robot_status_t robot_client_upload(robot_client_t *c, const uint8_t *pol, size_t len,
                                   const robot_upload_opts_t *o, int *robot_status,
                                   const char **step);

#endif
