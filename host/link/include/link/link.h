/* drl-link's logic: from drl.track_t (channel DRL_TRACK) to the robot's serial line, with the
 * safety rules of a robot that must not drive blind. The program (link_main.c) is a thin loop
 * over this; the tests drive it over memq:// with a hand-driven clock and a pty pair.
 *
 * Per track message:
 *   - decoded by hand, so a message that fails to decode is dropped and counted
 *     (tracks_malformed), never fatal;
 *   - it is good when robot and ball are seen and every value is finite and on the field
 *     (within field_margin_m of it); a track with a non-finite or off-field value is out of
 *     range: the robot is stopped at once (reason RANGE);
 *   - the state [rho, gamma, phi, v_w] comes from sim/ballpush_state.h exactly as in the
 *     simulator: ballpush_state_compute() of the tracked poses and the preset's target, then
 *     ballpush_state_vector() with v_w = the link's own integrated commanded angular speed,
 *     v_w(k) = clip(v_w(k-1) + a_w(k), state_lo[3], state_hi[3]); published on DRL_STATE;
 *   - at most one decision per period_s (the paper's 0.2 s control period; 0: every good
 *     track), taken on the first good track once the period has elapsed (less period_slack_s,
 *     so a 30 fps tracker gives one decision every 6 frames).
 * Decisions:
 *   onboard: a STATE frame (fw/proto_msg.h) with x as float32; the firmware (GREEDY mode, set by
 *     a MODE frame after every (re)open and resume) evaluates its policy, drives the wheels and
 *     replies with the action; the link takes a_w from the reply to integrate v_w and publishes
 *     DRL_CMD. A reply with an error status or an out-of-range command stops the robot
 *     (reason FIRMWARE / RANGE); a reply missing after reply_timeout_s is counted.
 *   host: the policy (link/policy.h) is evaluated here and "[=l,r]" sent, with
 *     l, r = round((v_l -+ v_w * wheelbase / 2) * units_per_mps) clamped to +-wheel_max, the
 *     MiaBot's wheel units (default 500 per m/s, the scale public MiaBot drivers use). A
 *     bracket command has no checksum (a flipped bit can turn [=100,100] into [=100,102] and
 *     it runs): with wheel_frames the same command goes as a CRC-16 WHEELS frame instead (this
 *     firmware in DIRECT mode; a stock MiaBot knows only brackets), and stops go as a STOP
 *     frame too.
 * Safety: "[s]" is sent once the last good track is stale_s old (5 ms early, so that it is on
 *   the line within stale_s; reason STALE), at once
 *   on an out-of-range value, on every (re)open of the serial port, and by dlink_shutdown();
 *   while stopped it is repeated every stop_repeat_s and no decision is taken. The first good
 *   track after a stop (50 ms after the last bad track, if one caused it) resumes control from
 *   v_w = 0 (the stopped robot is not turning).
 * Order and age: a track whose frame number or capture time is behind the last accepted
 *   track's (a replayed, reordered or jumped-back frame) is refused and the robot stopped
 *   (reason STALE, counted in tracks_backwards), as is a track that arrived more than
 *   max_frame_age_s later than the quickest accepted one since the latency base was set did
 *   (latency = receive time - frame_utime; the base may rise by 0.1 % of the time since that
 *   track, for clock drift; the capture clock may have any origin: a camera's wall time, a
 *   video's, drl-field's; counted in tracks_stale). A refused track never becomes the
 *   reference, so a stream behind the last accepted track never drives, however many of its
 *   tracks come in order. The one way back is an explicit re-synchronisation (tracks_resync):
 *   a track of a restarted tracker (frames_processed or frame_seq among a stream's first 64 and
 *   below the reference's, its utime within max_frame_age_s of the link's wall clock when the
 *   age check is on: a replayed recording keeps its old stamps) after the old stream has been
 *   silent for stale_s; it is refused and becomes the reference and the whole latency base,
 *   so a restart costs one track.
 *   A track that moves forward by more than time allows (its capture time more than
 *   max_frame_age_s ahead of what the latency base gives, or its frame number more than 64 +
 *   10 000 a second of capture time past the reference's: a corrupt stamp, a queue that
 *   drained, a clock stepped forward; counted in tracks_ahead) drives if it is stamped now,
 *   but does not become the reference or move the latency base, so a single corrupt stamp
 *   costs nothing; the next one that follows it in order and in time becomes the new base
 *   (tracks_resync). Not stamped now it is refused: a stream from the future never drives.
 *   A base of one track (the link's first, or a re-synchronisation's) that the next track
 *   stamped now does not follow is replaced by it, so a wrongly stamped first track does not
 *   hold the link.
 *   While the robot is stopped, a refused track re-sends the stop at most every 50 ms, and a
 *   good track resumes only 50 ms after the last refused or out-of-range one (tracks
 *   alternating good and bad keep the robot stopped, with a stop per 50 ms on the line).
 * Serial port and protocol: robot/client.h (host/robot); a hang-up closes the port and it is
 *   reopened every 200 ms until the device is back; its input is flushed on every open.
 * Time: every deadline uses the injected clock (microseconds, monotonic); utime fields of the
 *   published messages are that clock too. */
#ifndef LINK_LINK_H
#define LINK_LINK_H

#include <stdint.h>

#include <lcm/lcm.h>

#include "link/policy.h"
#include "robot/client.h"
#include "sim/ballpush_preset.h"

typedef enum { DLINK_MODE_ONBOARD = 1, DLINK_MODE_HOST = 2 } dlink_mode_t;

/* Stop reasons, as drl.cmd_t.REASON_*. */
enum {
    DLINK_REASON_NONE = 0,
    DLINK_REASON_STALE = 1,
    DLINK_REASON_RANGE = 2,
    DLINK_REASON_FIRMWARE = 3,
    DLINK_REASON_EXIT = 4,
    DLINK_REASON_RECONNECT = 5
};

/* Monotonic clock in microseconds. */
typedef int64_t (*dlink_clock_fn)(void *ctx);

typedef struct {
    int mode;                  /* DLINK_MODE_*; default ONBOARD */
    const char *port;          /* serial device or pty path; required */
    int baud;                  /* 115200 */
    const char *policy_path;   /* .qtab or .pol; required for HOST, ignored for ONBOARD */
    const char *track_channel; /* DRL_CHANNEL_TRACK (drl_channels.h) */
    const char *state_channel; /* DRL_CHANNEL_STATE */
    const char *cmd_channel;   /* DRL_CHANNEL_CMD */
    double period_s;           /* 0.2: decision period (0: every good track) */
    double period_slack_s;     /* 0.02 */
    double stale_s;            /* 0.1 */
    double reply_timeout_s;    /* 0.1 */
    double stop_repeat_s;      /* 0.25 */
    double units_per_mps;      /* 500 MiaBot wheel units per m/s (host mode) */
    int wheel_max;             /* 2000 */
    double field_margin_m;     /* 0.1, in [0, 10] */
    double max_frame_age_s;    /* 0.15, in [0, 60] (0: no age check) */
    int check_order;           /* 1: reject tracks whose frame_seq / frame_utime go backwards */
    int wheel_frames;          /* host mode: 1 = WHEELS frames (CRC-16), 0 = "[=l,r]" (default) */
    int verbose;               /* 1: port events (waiting, gone, reopened) on stderr; default 0 */
    dlink_clock_fn clock;      /* NULL: CLOCK_MONOTONIC */
    void *clock_ctx;
    dlink_clock_fn wall_clock; /* NULL: CLOCK_REALTIME (drl-track's utime is gettimeofday) */
    void *wall_clock_ctx;
    ballpush_preset_t preset;  /* the ball-pushing numbers (target, ranges, wheelbase) */
} dlink_config_t;

typedef struct {
    uint32_t tracks, tracks_malformed, tracks_lost, tracks_range, tracks_backwards, tracks_stale;
    uint32_t tracks_ahead;  /* refused as ahead of what the time since the last allows */
    uint32_t tracks_resync; /* re-synchronisations to a restarted tracker's stream */
    uint32_t decisions, stops, replies, replies_missing, replies_bad;
    uint32_t serial_opens, serial_errors, serial_tx_dropped, serial_rx_garbage;
} dlink_counters_t;

typedef struct dlink dlink_t;

dlink_config_t dlink_default_config(void);

/* Creates the link on lcm (caller-owned; must outlive the link): subscribes track_channel,
 * loads the policy (HOST), tries to open the port (a port that is not there yet is retried).
 * Returns DLINK_OK, DLINK_ERR_ARG (bad config, message on stderr), DLINK_ERR_POLICY,
 * DLINK_ERR_LCM or DLINK_ERR_NOMEM; *out is NULL on failure. */
int dlink_create(const dlink_config_t *cfg, lcm_t *lcm, dlink_t **out);

/* One turn: waits up to timeout_ms (0: not at all) for LCM or serial input or the next
 * deadline, then handles every waiting LCM message and serial byte and the timers.
 * Returns DLINK_OK, or DLINK_ERR_LCM if LCM reported an error. */
int dlink_poll(dlink_t *l, int timeout_ms);

/* Sends "[s]" (reason EXIT) and leaves the link stopped; call before dlink_destroy. */
void dlink_shutdown(dlink_t *l);

void dlink_destroy(dlink_t *l);

const dlink_counters_t *dlink_counters(const dlink_t *l);

/* 1 while the robot is held stopped (no tracking yet, stale, out of range). */
int dlink_stopped(const dlink_t *l);

/* The link's integrated commanded angular speed v_w (rad/s). */
double dlink_vw(const dlink_t *l);

#endif
