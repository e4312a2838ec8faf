#define _POSIX_C_SOURCE 200809L
#include "link/link.h"

#include <limits.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/io.h"
#include "drl_cmd_t.h"
#include "drl_state_t.h"
#include "drl_track_t.h"
#include "fw/proto.h"
#include "fw/proto_msg.h"
#include "sim/ballpush_state.h"
#include "drl_channels.h"

/* The latency base: the smallest latency (receive time - capture time) of the accepted tracks
 * since the base was set, allowed to rise by this much per second since that track: a capture
 * clock that runs slow against the link's (two hosts' clocks while NTP slews one, up to 500
 * ppm) is followed; a latency that grows faster (a queue filling up, a stream falling behind)
 * is refused once it is max_frame_age_s above the base. A window of recent latencies instead
 * let a latency that grew by less than max_frame_age_s per window drift behind without end. */
#define DLINK_DRIFT_PPM 1000
/* A bad track while the robot is already stopped sends a stop again only this long after the
 * last one (the timer repeats it every stop_repeat_s anyway): a flood of bad tracks is not a
 * flood of stop frames on the serial line. */
#define DLINK_STOP_MIN_GAP_US 50000
/* After a refused track the robot resumes only on a good track this long after it: tracks
 * alternating good and bad (a stale stream interleaved with the live one, a tracker emitting
 * NaN every other frame) keep it stopped, instead of a stop and a resume (MODE and STATE
 * frames) for every pair of them on the serial line. */
#define DLINK_RESUME_CLEAN_US 50000
/* The stale stop is due this long before stale_s has passed since the last good track: poll()
 * counts in whole milliseconds and the wake-up comes a little late, so the stop is on the line
 * within stale_s. */
#define DLINK_STALE_GUARD_US 5000
/* A stream's beginning, for a re-synchronisation: its first frames (about 2 s at 30 fps), by
 * the tracker's count of processed frames or by the frame number. */
#define DLINK_RESYNC_FRAMES 64
/* More frames a second than any camera of a tracker gives (track_ahead's frame-number test). */
#define DLINK_MAX_FRAME_RATE 10000.0

struct dlink {
    dlink_config_t cfg;
    lcm_t *lcm;
    lcm_subscription_t *sub;
    dlink_policy_t policy;
    robot_client_t robot; /* the serial line and the protocol (host/robot) */
    dlink_counters_t cnt;
    int lcm_error;

    int stopped;
    int64_t last_stop_us;
    int64_t last_good_us; /* -1: never */
    int64_t last_bad_us;  /* the last refused or out-of-range track; -1: none */
    int64_t next_decision_us;
    double vw;
    int need_mode;
    int was_open, said_waiting;

    /* order and age of tracks: the reference (the last accepted track, or the first track of
     * a re-synchronised stream) and the latencies (receive time minus capture time; the
     * capture clock may have any origin) of the accepted tracks since the last new base */
    int have_ref;
    int base_tracks; /* tracks accepted since the last new base, the base's own included */
    int32_t ref_seq, ref_processed;
    int64_t ref_frame_utime;
    int64_t ref_us; /* when the reference arrived */
    int said_refusing;
    int64_t lat_min, lat_min_us; /* the latency base and when it was set */
    /* the last track ahead of the stream (track_ahead, ahead_track) while none has been
     * accepted since it: the next one that follows it becomes the new base */
    int have_cand;
    int32_t cand_seq;
    int64_t cand_frame_utime, cand_lat;

    int pending;          /* a STATE frame waits for its reply */
    uint8_t pending_seq;
    int64_t pending_us;
    int64_t pending_frame_utime;
    int32_t pending_frame_seq;
};

static int64_t clock_mono(void *ctx)
{
    (void)ctx;
    return io_now_us();
}

static int64_t clock_wall(void *ctx)
{
    (void)ctx;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static int64_t now_us(const dlink_t *l) { return l->cfg.clock(l->cfg.clock_ctx); }
static int64_t us(double s) { return (int64_t)llround(s * 1e6); }

dlink_config_t dlink_default_config(void)
{
    /* Fields not named are zero (no port, no image channel, no clock: the monotonic one). */
    return (dlink_config_t){
        .mode = DLINK_MODE_ONBOARD, .baud = 115200,
        .track_channel = DRL_CHANNEL_TRACK, .state_channel = DRL_CHANNEL_STATE,
        .cmd_channel = DRL_CHANNEL_CMD,
        .period_s = 0.2, .period_slack_s = 0.02, .stale_s = 0.1, .reply_timeout_s = 0.1,
        .stop_repeat_s = 0.25, .units_per_mps = 500.0, .wheel_max = 2000,
        .field_margin_m = 0.1, .max_frame_age_s = 0.15, .check_order = 1,
        .preset = ballpush_default_preset()};
}

const dlink_counters_t *dlink_counters(const dlink_t *l) { return &l->cnt; }
int dlink_stopped(const dlink_t *l) { return l->stopped; }
double dlink_vw(const dlink_t *l) { return l->vw; }

static void sync_counters(dlink_t *l)
{
    const robot_port_t *p = &l->robot.port;
    const proto_counters_t *rc = &l->robot.rx.cnt;
    l->cnt.serial_opens = p->opens;
    l->cnt.serial_errors = p->errors;
    l->cnt.serial_tx_dropped = p->tx_dropped;
    l->cnt.serial_rx_garbage = rc->garbage + rc->crc + rc->truncated;
}

static void publish_cmd(dlink_t *l, int64_t t, int stop, int reason, const int *action, double vl,
                        double aw, int16_t wl, int16_t wr, int64_t frame_utime, int32_t frame_seq)
{
    sync_counters(l);
    drl_cmd_t m;
    memset(&m, 0, sizeof m);
    m.utime = t;
    m.frame_utime = frame_utime;
    m.frame_seq = frame_seq;
    m.mode = (int8_t)(l->cfg.mode == DLINK_MODE_ONBOARD ? DRL_CMD_T_MODE_ONBOARD : DRL_CMD_T_MODE_HOST);
    m.stop = stop ? 1 : 0;
    m.reason = (int8_t)reason;
    m.action[0] = action ? action[0] : -1;
    m.action[1] = action && (l->cfg.mode == DLINK_MODE_HOST ? l->policy.nagents : 2) > 1 ? action[1] : -1;
    m.v_l = vl;
    m.a_w = aw;
    m.v_w = l->vw;
    m.wheel_left = wl;
    m.wheel_right = wr;
    m.tracks = (int32_t)l->cnt.tracks;
    m.tracks_malformed = (int32_t)l->cnt.tracks_malformed;
    m.tracks_lost = (int32_t)l->cnt.tracks_lost;
    m.tracks_range = (int32_t)l->cnt.tracks_range;
    m.decisions = (int32_t)l->cnt.decisions;
    m.stops = (int32_t)l->cnt.stops;
    m.replies_missing = (int32_t)l->cnt.replies_missing;
    m.replies_bad = (int32_t)l->cnt.replies_bad;
    m.serial_opens = (int32_t)l->cnt.serial_opens;
    m.serial_errors = (int32_t)l->cnt.serial_errors;
    m.serial_rx_garbage = (int32_t)l->cnt.serial_rx_garbage;
    drl_cmd_t_publish(l->lcm, l->cfg.cmd_channel, &m);
}

static void send_frame(dlink_t *l, uint8_t type, const uint8_t *payload, uint8_t len, int64_t t)
{
    robot_client_send(&l->robot, type, payload, len, NULL, t);
}

/* Sends "[s]"; a stop for a reason other than EXIT/RECONNECT holds the robot until a good
 * track comes. */
static void send_stop(dlink_t *l, int64_t t, int reason)
{
    robot_port_write(&l->robot.port, "[s]", 3, t);
    if (l->cfg.wheel_frames)
        send_frame(l, PROTO_T_STOP, NULL, 0, t); /* the same stop, CRC-protected */
    l->cnt.stops++;
    l->last_stop_us = t;
    if (!l->stopped || reason == DLINK_REASON_EXIT)
        publish_cmd(l, t, 1, reason, NULL, 0.0, 0.0, 0, 0, 0, 0);
    l->stopped = 1;
    l->pending = 0;
}


static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

/* 1 if a command is one the problem can give (a small tolerance for q16.16 rounding). */
static int cmd_in_range(const dlink_t *l, double vl, double aw)
{
    const ballpush_preset_t *p = &l->cfg.preset;
    const double eps = 1e-3;
    return isfinite(vl) && isfinite(aw) && vl >= p->vl_min - eps && vl <= p->vl_max + eps &&
           fabs(aw) <= p->aw_step * (p->aw_levels - 1) / 2.0 + eps;
}

static void integrate_vw(dlink_t *l, double aw)
{
    const ballpush_preset_t *p = &l->cfg.preset;
    l->vw = clampd(l->vw + aw, p->state_lo[BALLPUSH_VW], p->state_hi[BALLPUSH_VW]);
}

static int16_t wheel_units(const dlink_t *l, double mps)
{
    double u = round(mps * l->cfg.units_per_mps);
    return (int16_t)clampd(u, -l->cfg.wheel_max, l->cfg.wheel_max);
}

static void decide(dlink_t *l, const double *x, int64_t t, int64_t frame_utime, int32_t frame_seq)
{
    l->cnt.decisions++;
    if (l->cfg.mode == DLINK_MODE_ONBOARD) {
        if (l->need_mode) {
            uint8_t m = PROTO_MODE_GREEDY;
            send_frame(l, PROTO_T_MODE, &m, 1, t);
            l->need_mode = 0;
        }
        uint32_t bits[BALLPUSH_NSTATE];
        for (int d = 0; d < BALLPUSH_NSTATE; d++) {
            float f = (float)x[d];
            memcpy(&bits[d], &f, sizeof f);
        }
        uint8_t pl[PROTO_MAX_PAYLOAD];
        uint8_t n = proto_state_pack(pl, bits, BALLPUSH_NSTATE);
        if (l->pending)
            l->cnt.replies_missing++;
        send_frame(l, PROTO_T_STATE, pl, n, t);
        l->pending = 1;
        l->pending_seq = l->robot.seq;
        l->pending_us = t;
        l->pending_frame_utime = frame_utime;
        l->pending_frame_seq = frame_seq;
        return;
    }
    int action[DLINK_MAX_AGENTS] = {-1, -1, -1, -1};
    double cmd[BALLPUSH_NCMD];
    if (dlink_policy_decide(&l->policy, x, action, cmd) != DLINK_OK ||
        !cmd_in_range(l, cmd[BALLPUSH_CMD_VL], cmd[BALLPUSH_CMD_AW])) {
        l->cnt.replies_bad++;
        send_stop(l, t, DLINK_REASON_RANGE);
        return;
    }
    double vl = cmd[BALLPUSH_CMD_VL], aw = cmd[BALLPUSH_CMD_AW];
    integrate_vw(l, aw);
    double half = l->cfg.preset.wheelbase / 2.0;
    int16_t wl = wheel_units(l, vl - l->vw * half), wr = wheel_units(l, vl + l->vw * half);
    if (l->cfg.wheel_frames) {
        /* CRC-16 protected: a bit flipped on the way drops the frame instead of driving */
        uint8_t pl[4];
        proto_put_u16(pl, (uint16_t)wl);
        proto_put_u16(pl + 2, (uint16_t)wr);
        send_frame(l, PROTO_T_WHEELS, pl, 4, t);
    } else {
        char buf[32];
        int n = snprintf(buf, sizeof buf, "[=%d,%d]", wl, wr);
        robot_port_write(&l->robot.port, buf, (size_t)n, t);
    }
    publish_cmd(l, t, 0, DLINK_REASON_NONE, action, vl, aw, wl, wr, frame_utime, frame_seq);
}

static int track_in_range(const dlink_t *l, const drl_track_t *m)
{
    const ballpush_preset_t *p = &l->cfg.preset;
    double hx = p->field_length / 2.0 + l->cfg.field_margin_m;
    double hy = p->field_width / 2.0 + l->cfg.field_margin_m;
    const double v[5] = {m->robot_x, m->robot_y, m->robot_theta, m->ball_x, m->ball_y};
    for (int i = 0; i < 5; i++)
        if (!isfinite(v[i]))
            return 0;
    return fabs(m->robot_x) <= hx && fabs(m->robot_y) <= hy && fabs(m->ball_x) <= hx &&
           fabs(m->ball_y) <= hy && fabs(m->robot_theta) <= 12.6 /* 4 pi: any sane angle */;
}

/* a - b, saturated: a track's time stamps come from outside and may be anything. */
static int64_t sub_sat(int64_t a, int64_t b)
{
    int64_t d;
    if (__builtin_sub_overflow(a, b, &d))
        return b < 0 ? INT64_MAX : INT64_MIN;
    return d;
}

/* The reference becomes m, and the latency base m's latency alone: nothing of the old stream's
 * latencies is left (a window whose count was reset but not its slots once compared a restarted
 * tracker's latencies with the old stream's and refused it for ever). */
static void new_base(dlink_t *l, const drl_track_t *m, int64_t t)
{
    l->have_ref = 1;
    l->base_tracks = 1;
    l->have_cand = 0;
    l->ref_seq = m->frame_seq;
    l->ref_processed = m->frames_processed;
    l->ref_frame_utime = m->frame_utime;
    l->ref_us = t;
    l->lat_min = sub_sat(t, m->frame_utime);
    l->lat_min_us = t;
}

static void accept_track(dlink_t *l, const drl_track_t *m, int64_t t)
{
    if (l->base_tracks < INT_MAX)
        l->base_tracks++;
    l->ref_seq = m->frame_seq;
    l->ref_processed = m->frames_processed;
    l->ref_frame_utime = m->frame_utime;
    l->ref_us = t;
    l->said_refusing = 0;
}

/* The track's utime (the tracker's wall clock when it finished the frame) is within
 * max_frame_age_s of the link's wall clock (always true with the age check off). */
static int stamped_now(const dlink_t *l, const drl_track_t *m, int64_t *skew)
{
    *skew = sub_sat(l->cfg.wall_clock(l->cfg.wall_clock_ctx), m->utime);
    int64_t lim = us(l->cfg.max_frame_age_s);
    return l->cfg.max_frame_age_s <= 0 || (*skew <= lim && *skew >= -lim);
}

/* A track that moves forward from the reference by more than time allows: its latency (lat) is
 * below the latency base by more than max_frame_age_s (its capture time runs ahead of every
 * track's so far: a corrupt stamp, or a clock that stepped forward), or its frame number is
 * more than DLINK_RESYNC_FRAMES + DLINK_MAX_FRAME_RATE frames a second of capture time past
 * the reference's. Such a track, taken as the reference, would hold every later live track
 * "behind" it (or late against the base it set): ahead_track decides what it may do. */
/* The track's frame number is past from_seq by more than the capture time since
 * from_frame_utime allows (DLINK_RESYNC_FRAMES + DLINK_MAX_FRAME_RATE a second). */
static int seq_leaps(const drl_track_t *m, int32_t from_seq, int64_t from_frame_utime)
{
    double dt = (double)sub_sat(m->frame_utime, from_frame_utime) / 1e6;
    return (double)m->frame_seq - (double)from_seq > DLINK_RESYNC_FRAMES + DLINK_MAX_FRAME_RATE * dt;
}

static int track_ahead(const dlink_t *l, const drl_track_t *m, int64_t lat, int64_t base)
{
    if (l->cfg.max_frame_age_s <= 0)
        return 0;
    return sub_sat(base, lat) > us(l->cfg.max_frame_age_s) ||
           seq_leaps(m, l->ref_seq, l->ref_frame_utime);
}

/* A track ahead of the stream (track_ahead): stamped now (its utime within max_frame_age_s of
 * the link's wall clock), it is no older than anything accepted, so it drives (0), but it
 * does not become the reference or move the latency base: it is the candidate of a new
 * stream instead. One that follows the candidate before it in order and in time (frame
 * number and capture time forward by what time allows, latency within max_frame_age_s of
 * it), or comes after a base of one lone track, becomes the new base (a tracker's queue that
 * drained, a capture clock that stepped forward: counted in tracks_resync) and drives too.
 * Not stamped now, it is refused (4): a stream from the future never drives. */
static int ahead_track(dlink_t *l, const drl_track_t *m, int64_t t, int64_t lat)
{
    int64_t skew;
    l->cnt.tracks_ahead++;
    if (!stamped_now(l, m, &skew))
        return 4;
    int follows = l->have_cand && m->frame_seq > l->cand_seq &&
                  m->frame_utime > l->cand_frame_utime &&
                  llabs(sub_sat(lat, l->cand_lat)) <= us(l->cfg.max_frame_age_s) &&
                  !seq_leaps(m, l->cand_seq, l->cand_frame_utime);
    if (follows || l->base_tracks == 1) {
        new_base(l, m, t);
        l->cnt.tracks_resync++;
        return 0;
    }
    l->have_cand = 1;
    l->cand_seq = m->frame_seq;
    l->cand_frame_utime = m->frame_utime;
    l->cand_lat = lat;
    return 0;
}

/* 0 if the track is in order and fresh; 1 if its frame number or capture time does not move
 * forward from the reference's (3: and it re-synchronised to a restarted tracker, see below);
 * 4 if it moves forward by more than time allows (track_ahead) and is not stamped now
 * (ahead_track: stamped now, it drives without becoming the reference); 2 if it arrived more
 * than max_frame_age_s later than the latency base says (the quickest accepted track since the base was set, plus 0.1 % of the time
 * since it; latency = receive time - capture time: the capture clock may have any origin, and
 * its rate is taken to be the link's within 0.1 %).
 * A refused track never becomes the reference, so no number of stale tracks in a row lets one
 * of them drive. The one way to a new reference is an explicit re-synchronisation: a track
 * from a restarted tracker (frames_processed, counted since the tracker started, below the
 * reference's, or a frame number below it, either among a stream's first DLINK_RESYNC_FRAMES)
 * once the old stream has been silent for stale_s (it is gone; the robot is stopped by then),
 * and stamped now: its utime (the tracker's wall clock when it finished the frame) within
 * max_frame_age_s of the link's wall clock (unless the age check is off), which the beginning
 * of an old recording replayed (its messages as they were, old stamps) is not. That track is
 * refused too and becomes the reference and the whole latency base, so a restart costs one
 * track. */
static int track_order(dlink_t *l, const drl_track_t *m, int64_t t)
{
    if (!l->have_ref) {
        new_base(l, m, t);
        return 0;
    }
    int backwards = m->frame_seq <= l->ref_seq || m->frame_utime < l->ref_frame_utime;
    if (backwards) {
        if (!l->cfg.check_order) {
            new_base(l, m, t); /* --allow-backwards: any track starts a new base */
            return 0;
        }
        l->cnt.tracks_backwards++;
        int restarted = (m->frames_processed >= 1 && m->frames_processed <= DLINK_RESYNC_FRAMES &&
                         m->frames_processed < l->ref_processed) ||
                        (m->frame_seq >= 0 && m->frame_seq < DLINK_RESYNC_FRAMES &&
                         m->frame_seq < l->ref_seq);
        int64_t skew;
        int now = stamped_now(l, m, &skew);
        if (restarted && !now && l->cfg.verbose && !l->said_refusing)
            fprintf(stderr, "drl-link: frame %d looks like a restarted tracker's but was stamped "
                    "%.3f s %s the link's wall clock (a replay?): not re-synchronising\n",
                    (int)m->frame_seq, fabs((double)skew) / 1e6, skew > 0 ? "behind" : "ahead of");
        /* a base of one track that the next does not follow (the link's first track, or a
         * re-synchronisation's, stamped wrongly) is replaced by that next one if it is stamped
         * now, as a restart is */
        if (now && ((restarted && t - l->ref_us > us(l->cfg.stale_s)) || l->base_tracks == 1)) {
            new_base(l, m, t);
            l->cnt.tracks_resync++;
            return 3;
        }
        return 1;
    }
    int64_t lat = sub_sat(t, m->frame_utime);
    int64_t base;
    if (__builtin_add_overflow(l->lat_min, (t - l->lat_min_us) * DLINK_DRIFT_PPM / 1000000, &base))
        base = INT64_MAX;
    if (l->cfg.max_frame_age_s > 0 && sub_sat(lat, base) > us(l->cfg.max_frame_age_s)) {
        l->cnt.tracks_stale++;
        return 2;
    }
    if (track_ahead(l, m, lat, base))
        return ahead_track(l, m, t, lat);
    l->have_cand = 0;
    if (lat < base) {
        l->lat_min = lat;
        l->lat_min_us = t;
    }
    accept_track(l, m, t);
    return 0;
}

/* A refused track (order, age or range) stops the robot; one that comes while it is already
 * stopped sends the stop again only DLINK_STOP_MIN_GAP_US after the last. */
static void stop_for_track(dlink_t *l, int64_t t, int reason)
{
    if (!l->stopped || t - l->last_stop_us >= DLINK_STOP_MIN_GAP_US)
        send_stop(l, t, reason);
}

static void on_track(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    dlink_t *l = user;
    drl_track_t m;
    if (drl_track_t_decode(rbuf->data, 0, (int)rbuf->data_size, &m) < 0) {
        l->cnt.tracks_malformed++;
        return;
    }
    int64_t t = now_us(l);
    l->cnt.tracks++;
    drl_state_t st = {.utime = t, .frame_utime = m.frame_utime, .frame_seq = m.frame_seq,
                      .robot_x = m.robot_x, .robot_y = m.robot_y, .robot_theta = m.robot_theta,
                      .ball_x = m.ball_x, .ball_y = m.ball_y};
    int seen = m.robot_seen && m.ball_seen;
    int order = track_order(l, &m, t);
    if (order) {
        if (l->cfg.verbose && order == 3)
            fprintf(stderr, "drl-link: frame %d starts a new stream (a restarted tracker): "
                    "re-synchronised, the next track drives\n", (int)m.frame_seq);
        else if (l->cfg.verbose && !l->said_refusing)
            fprintf(stderr, "drl-link: frame %d refused (%s); the robot stays stopped until tracks "
                    "come in order and on time again (or from a restarted tracker)\n", (int)m.frame_seq,
                    order == 2   ? "arrived late for its capture time"
                    : order == 4 ? "number or capture time ahead of what the time since the last "
                                   "accepted one allows, and not stamped now"
                                 : "number or capture time behind the last accepted one's");
        l->said_refusing = 1;
        if (order != 3) /* a re-synchronisation holds nothing back: the next track drives */
            l->last_bad_us = t;
        stop_for_track(l, t, DLINK_REASON_STALE);
    } else if (!seen) {
        l->cnt.tracks_lost++;
    } else if (!track_in_range(l, &m)) {
        l->cnt.tracks_range++;
        l->last_bad_us = t;
        stop_for_track(l, t, DLINK_REASON_RANGE);
    } else {
        field_pose_t robot = {m.robot_x, m.robot_y, m.robot_theta};
        field_point_t ball = {m.ball_x, m.ball_y};
        field_point_t target = {l->cfg.preset.target_x, l->cfg.preset.target_y};
        ballpush_state_t s = ballpush_state_compute(&robot, &ball, &target);
        l->last_good_us = t;
        int held = l->last_bad_us >= 0 && t - l->last_bad_us < DLINK_RESUME_CLEAN_US;
        if (l->stopped && !held) {
            /* Resume: the stopped robot is not turning, and the firmware's own integrator is
             * reset by the MODE frame that goes before the next STATE. */
            l->stopped = 0;
            l->vw = 0.0;
            l->need_mode = 1;
            l->next_decision_us = t;
        }
        double x[BALLPUSH_NSTATE];
        ballpush_state_vector(s, l->vw, &l->cfg.preset, x);
        st.valid = 1;
        st.rho = s.rho;
        st.gamma = s.gamma;
        st.phi = s.phi;
        st.v_w = l->vw;
        memcpy(st.x, x, sizeof st.x);
        if (!l->stopped && t >= l->next_decision_us && robot_port_is_open(&l->robot.port)) {
            st.decision = 1;
            int64_t step = us(l->cfg.period_s - l->cfg.period_slack_s);
            l->next_decision_us = t + (step > 0 ? step : 0);
            decide(l, x, t, m.frame_utime, m.frame_seq);
        }
    }
    drl_state_t_publish(l->lcm, l->cfg.state_channel, &st);
}

static void on_frame(dlink_t *l, int64_t t)
{
    const proto_parser_t *rx = &l->robot.rx;
    if (rx->type == (PROTO_T_STATE | PROTO_T_REPLY)) {
        if (!l->pending || rx->seq != l->pending_seq)
            return; /* late reply to a frame already given up on */
        l->pending = 0;
        l->cnt.replies++;
        proto_action_t a;
        if (proto_action_unpack(rx->payload, rx->len, &a) != PROTO_OK || a.status != 0 ||
            a.ncmd < BALLPUSH_NCMD) {
            l->cnt.replies_bad++;
            send_stop(l, t, DLINK_REASON_FIRMWARE);
            return;
        }
        double vl = a.cmd[BALLPUSH_CMD_VL] / 65536.0, aw = a.cmd[BALLPUSH_CMD_AW] / 65536.0;
        if (!cmd_in_range(l, vl, aw)) {
            l->cnt.replies_bad++;
            send_stop(l, t, DLINK_REASON_RANGE);
            return;
        }
        if (l->stopped)
            return;
        integrate_vw(l, aw);
        int action[2] = {a.action[0], a.nagents > 1 ? a.action[1] : -1};
        publish_cmd(l, t, 0, DLINK_REASON_NONE, action, vl, aw, a.wheel[0], a.wheel[1],
                    l->pending_frame_utime, l->pending_frame_seq);
    } else if (rx->type == PROTO_T_ERROR) {
        l->cnt.replies_bad++;
    }
}

static void read_serial(dlink_t *l, int64_t t)
{
    while (robot_client_next_frame(&l->robot, t) == 1)
        on_frame(l, t);
}

static void port_events(dlink_t *l)
{
    const robot_port_t *port = &l->robot.port;
    int open_now = robot_port_is_open(port);
    if (l->cfg.verbose) {
        if (l->was_open && !open_now)
            fprintf(stderr, "drl-link: %s went away; reopening every %d ms\n", port->path,
                    (int)(port->reopen_us / 1000));
        else if (!l->was_open && open_now)
            fprintf(stderr, "drl-link: %s open%s\n", port->path, port->opens > 1 ? " again" : "");
        else if (!open_now && !l->said_waiting && port->opens == 0)
            fprintf(stderr, "drl-link: waiting for %s to appear\n", port->path);
    }
    if (!open_now && port->opens == 0)
        l->said_waiting = 1;
    l->was_open = open_now;
}

/* When the stale stop is due (last_good_us >= 0). */
static int64_t stale_due(const dlink_t *l)
{
    int64_t d = us(l->cfg.stale_s) - DLINK_STALE_GUARD_US;
    return l->last_good_us + (d > 0 ? d : 0);
}

static void timers(dlink_t *l, int64_t t)
{
    port_events(l);
    if (robot_port_service(&l->robot.port, t)) {
        /* A fresh connection: the robot's state is unknown, so hold it until tracking says go. */
        robot_client_reset(&l->robot);
        l->stopped = 0;
        send_stop(l, t, DLINK_REASON_RECONNECT);
        l->need_mode = 1;
        l->vw = 0.0;
    }
    if (!l->stopped && (l->last_good_us < 0 || t >= stale_due(l)))
        send_stop(l, t, DLINK_REASON_STALE);
    else if (l->stopped && t - l->last_stop_us >= us(l->cfg.stop_repeat_s))
        send_stop(l, t, DLINK_REASON_STALE);
    if (l->pending && t - l->pending_us > us(l->cfg.reply_timeout_s)) {
        l->pending = 0;
        l->cnt.replies_missing++;
    }
}

int dlink_create(const dlink_config_t *cfg, lcm_t *lcm, dlink_t **out)
{
    *out = NULL;
    if (!cfg || !lcm || !cfg->port || (cfg->mode != DLINK_MODE_ONBOARD && cfg->mode != DLINK_MODE_HOST) ||
        !(cfg->period_s >= 0) || !(cfg->stale_s > 0) || !(cfg->units_per_mps > 0) ||
        !(cfg->reply_timeout_s > 0) || !(cfg->stop_repeat_s > 0) || cfg->wheel_max <= 0 ||
        !(cfg->field_margin_m >= 0 && cfg->field_margin_m <= 10) ||
        !(cfg->max_frame_age_s >= 0 && cfg->max_frame_age_s <= 60) ||
        !cfg->track_channel || !cfg->state_channel || !cfg->cmd_channel) {
        fprintf(stderr, "drl-link: bad configuration (port, mode, a period/scale <= 0, field margin "
                        "outside [0, 10] m or frame age outside [0, 60] s)\n");
        return DLINK_ERR_ARG;
    }
    if (cfg->mode == DLINK_MODE_HOST && !cfg->policy_path) {
        fprintf(stderr, "drl-link: --mode host needs --policy FILE (.qtab or .pol)\n");
        return DLINK_ERR_ARG;
    }
    dlink_t *l = calloc(1, sizeof *l);
    if (!l)
        return DLINK_ERR_NOMEM;
    l->cfg = *cfg;
    if (!l->cfg.clock)
        l->cfg.clock = clock_mono;
    if (!l->cfg.wall_clock)
        l->cfg.wall_clock = clock_wall;
    l->lcm = lcm;
    l->last_good_us = -1;
    l->last_bad_us = -1;
    l->stopped = 1; /* no tracking yet */
    if (robot_client_init(&l->robot, cfg->port, cfg->baud) != ROBOT_OK) {
        fprintf(stderr, "drl-link: bad port path or baud rate %d\n", cfg->baud);
        free(l);
        return DLINK_ERR_ARG;
    }
    if (robot_port_check_path(cfg->port) != ROBOT_OK) {
        fprintf(stderr, "drl-link: --port %s: not a serial device or pseudo-terminal\n", cfg->port);
        free(l);
        return DLINK_ERR_ARG;
    }
    if (cfg->mode == DLINK_MODE_HOST && dlink_policy_load(&l->policy, cfg->policy_path) != DLINK_OK) {
        free(l);
        return DLINK_ERR_POLICY;
    }
    l->sub = lcm_subscribe(lcm, cfg->track_channel, on_track, l);
    if (!l->sub) {
        dlink_policy_free(&l->policy);
        free(l);
        return DLINK_ERR_LCM;
    }
    l->robot.port.next_try_us = now_us(l);
    timers(l, now_us(l));
    *out = l;
    return DLINK_OK;
}

int dlink_poll(dlink_t *l, int timeout_ms)
{
    int64_t t = now_us(l);
    if (timeout_ms > 0) {
        /* Wake for the stale deadline too, so a stop goes out on time with no input at all. */
        int64_t deadline = t + (int64_t)timeout_ms * 1000;
        if (!l->stopped && l->last_good_us >= 0 && stale_due(l) < deadline)
            deadline = stale_due(l);
        /* rounded down: a wake-up a little early only costs one more turn */
        int wait = (int)((deadline - t) / 1000);
        struct pollfd p[2] = {{.fd = lcm_get_fileno(l->lcm), .events = POLLIN},
                              {.fd = l->robot.port.fd, .events = POLLIN}};
        poll(p, l->robot.port.fd >= 0 ? 2 : 1, wait > 0 ? wait : 0);
        t = now_us(l);
    }
    timers(l, t);
    read_serial(l, t);
    for (int k = 0; k < 1000; k++) {
        int r = lcm_handle_timeout(l->lcm, 0);
        if (r < 0)
            return DLINK_ERR_LCM;
        if (r == 0)
            break;
    }
    t = now_us(l);
    read_serial(l, t);
    timers(l, t);
    port_events(l);
    sync_counters(l);
    return DLINK_OK;
}

void dlink_shutdown(dlink_t *l)
{
    int64_t t = now_us(l);
    send_stop(l, t, DLINK_REASON_EXIT);
    robot_port_drain(&l->robot.port);
}

void dlink_destroy(dlink_t *l)
{
    if (!l)
        return;
    if (l->sub)
        lcm_unsubscribe(l->lcm, l->sub);
    robot_port_close(&l->robot.port, 0);
    dlink_policy_free(&l->policy);
    free(l);
}
