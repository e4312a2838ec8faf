/* drl-link's logic in process: LCM over memq://, a hand-driven clock, and pty pairs made here
 * standing in for the robot. Run one test: test_link -t NAME (CMocka's CMOCKA_TEST_ABORT aside,
 * the name filter is cmocka_set_test_filter). */
#define _XOPEN_SOURCE 700
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"

#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "drl_cmd_t.h"
#include "drl_state_t.h"
#include "drl_track_t.h"
#include "export/polgen.h"
#include "fw/proto.h"
#include "fw/proto_msg.h"
#include "link/link.h"
#include "pty.h"
#include "rl/qtab.h"
#include "sim/status.h"
#include "sim/ballpush.h"

/* ---- fixture ---- */

static int64_t fake_now;
static int64_t fake_clock(void *ctx) { (void)ctx; return fake_now; }

typedef struct {
    lcm_t *lcm;
    drl_state_t_subscription_t *state_sub; /* freed only by unsubscribing */
    drl_cmd_t_subscription_t *cmd_sub;
    dlink_t *link;
    int master, slave;
    char dir[64];
    char port[96];
    drl_state_t last_state;
    int nstates;
    drl_cmd_t last_cmd;
    int ncmds, nstops;
    uint8_t rx[65536]; /* bytes the "robot" received */
    size_t nrx;
    int32_t seq;
    int32_t bad_lo, bad_hi; /* frame numbers that must never give a valid state (empty: lo > hi) */
    int bad_valid;          /* valid states of those frames */
} fx_t;

/* The link's messages, decoded by their lcm-gen subscriptions (fixed-size types: a copy keeps
 * all of them). */
static void on_state(const lcm_recv_buf_t *rb, const char *ch, const drl_state_t *m, void *u)
{
    fx_t *f = u;
    f->last_state = *m;
    f->nstates++;
    if (m->valid && m->frame_seq >= f->bad_lo && m->frame_seq <= f->bad_hi)
        f->bad_valid++;
}

static void on_cmd(const lcm_recv_buf_t *rb, const char *ch, const drl_cmd_t *m, void *u)
{
    fx_t *f = u;
    f->last_cmd = *m;
    f->ncmds++;
    if (m->stop)
        f->nstops++;
}

/* A new pty whose slave is reachable at f->port (a symlink, as drl-robot-emu --link makes). */
static void robot_appear(fx_t *f)
{
    char name[128];
    f->master = pty_open_raw(name, sizeof name, &f->slave); /* the emulators' own helper */
    assert_true(f->master >= 0);
    unlink(f->port);
    assert_int_equal(symlink(name, f->port), 0);
}

static void robot_vanish(fx_t *f)
{
    close(f->master);
    close(f->slave);
    f->master = f->slave = -1;
    unlink(f->port);
}

static void drain(fx_t *f)
{
    if (f->master < 0)
        return;
    for (;;) {
        ssize_t k = read(f->master, f->rx + f->nrx, sizeof f->rx - f->nrx);
        if (k <= 0)
            break;
        f->nrx += (size_t)k;
    }
}

/* Advances the clock by ms in 1 ms turns of the link, reading what reaches the robot. */
static void run_ms(fx_t *f, int ms)
{
    for (int i = 0; i < ms; i++) {
        fake_now += 1000;
        assert_int_equal(dlink_poll(f->link, 0), DLINK_OK);
        drain(f);
    }
}

static void publish_track(fx_t *f, double rx, double ry, double rth, double bx, double by, int seen)
{
    drl_track_t m;
    memset(&m, 0, sizeof m);
    m.utime = fake_now;
    m.frame_utime = fake_now;
    m.frame_seq = f->seq++;
    m.robot_seen = seen;
    m.ball_seen = 1;
    m.robot_x = rx;
    m.robot_y = ry;
    m.robot_theta = rth;
    m.ball_x = bx;
    m.ball_y = by;
    assert_int_equal(drl_track_t_publish(f->lcm, "DRL_TRACK", &m), 0);
}

static void good_track(fx_t *f) { publish_track(f, 0.1, 0.05, 0.2, 0.55, 0.0, 1); }

static int count_str(const fx_t *f, size_t from, const char *s)
{
    int n = 0;
    size_t k = strlen(s);
    for (size_t i = from; i + k <= f->nrx; i++)
        if (!memcmp(f->rx + i, s, k))
            n++;
    return n;
}

/* ms milliseconds on, the robot is stopped, with exactly one stop command ("[s]") sent since
 * rx[from]. */
static void run_until_stopped_once(fx_t *f, size_t from, int ms)
{
    run_ms(f, ms);
    assert_true(dlink_stopped(f->link));
    assert_int_equal(count_str(f, from, "[s]"), 1);
}

/* Frames of one type in rx[from..); the payload of the last one goes to last (if not NULL). */
static int count_frames(const fx_t *f, size_t from, uint8_t type, uint8_t *last, uint8_t *last_seq)
{
    proto_parser_t p;
    proto_parser_init(&p);
    int n = 0;
    for (size_t i = from; i < f->nrx; i++)
        if (proto_parser_feed(&p, f->rx[i], 0) == PROTO_EV_FRAME && p.type == type) {
            n++;
            if (last)
                memcpy(last, p.payload, p.len);
            if (last_seq)
                *last_seq = p.seq;
        }
    return n;
}

static fx_t *fx_new_opts(int mode, const char *policy, int wheel_frames)
{
    fx_t *f = calloc(1, sizeof *f);
    f->bad_lo = 1;
    f->bad_hi = 0;
    snprintf(f->dir, sizeof f->dir, "/tmp/test_link.XXXXXX");
    assert_non_null(mkdtemp(f->dir));
    snprintf(f->port, sizeof f->port, "%s/robot", f->dir);
    robot_appear(f);
    f->lcm = lcm_create("memq://");
    assert_non_null(f->lcm);
    f->state_sub = drl_state_t_subscribe(f->lcm, "DRL_STATE", on_state, f);
    f->cmd_sub = drl_cmd_t_subscribe(f->lcm, "DRL_CMD", on_cmd, f);
    assert_non_null(f->state_sub);
    assert_non_null(f->cmd_sub);
    fake_now = 1000000;
    dlink_config_t c = dlink_default_config();
    c.port = f->port;
    c.mode = mode;
    c.policy_path = policy;
    c.clock = fake_clock;
    c.wall_clock = fake_clock; /* the tracker's stamps (utime) are fake_now when fresh */
    c.wheel_frames = wheel_frames;
    assert_int_equal(dlink_create(&c, f->lcm, &f->link), DLINK_OK);
    run_ms(f, 5);
    return f;
}

static fx_t *fx_new(int mode, const char *policy) { return fx_new_opts(mode, policy, 0); }

/* n good tracks at 30 fps: one, then 33 ms on, n times. */
static void good_tracks(fx_t *f, int n)
{
    for (int k = 0; k < n; k++) {
        good_track(f);
        run_ms(f, 33);
    }
}

/* The robot's reply to the STATE frame with sequence number seq: the action a. */
static void reply_action(fx_t *f, uint8_t seq, const proto_action_t *a)
{
    uint8_t pl[PROTO_MAX_PAYLOAD], fr[PROTO_MAX_FRAME];
    uint8_t n = proto_action_pack(pl, a);
    int len = proto_frame_encode(fr, sizeof fr, PROTO_T_STATE | PROTO_T_REPLY, seq, pl, n);
    assert_int_equal(write(f->master, fr, (size_t)len), len);
}

static void fx_free(fx_t *f)
{
    dlink_shutdown(f->link);
    drain(f);
    dlink_destroy(f->link);
    drl_state_t_unsubscribe(f->lcm, f->state_sub);
    drl_cmd_t_unsubscribe(f->lcm, f->cmd_sub);
    lcm_destroy(f->lcm);
    if (f->master >= 0) {
        close(f->master);
        close(f->slave);
    }
    unlink(f->port);
    rmdir(f->dir);
    free(f);
}

/* The fixture of most tests: a link in onboard mode, its robot connected (the test's state). */
static int setup_onboard(void **st)
{
    *st = fx_new(DLINK_MODE_ONBOARD, NULL);
    return 0;
}

static int teardown_fx(void **st)
{
    fx_free(*st);
    return 0;
}

/* A case run in that fixture. */
#define ONBOARD_CASE(test) cmocka_unit_test_setup_teardown(test, setup_onboard, teardown_fx)

/* ---- tests ---- */

/* The state the link computes from tracked poses is the simulator's, bit for bit. */
static void test_state_matches_ballpush(void **st)
{
    fx_t *f = *st;
    ballpush_t *bp;
    assert_int_equal(ballpush_create(NULL, &bp), RL_OK);
    const double poses[][5] = {{0.1, 0.05, 0.2, 0.55, 0.0},   {0.2, -0.3, -0.9, 0.55, 0.0},
                               {-0.4, 0.3, 1.2, 0.3, 0.1},    {0.6, 0.2, 3.0, 0.2, -0.2},
                               {-0.6, -0.4, -2.5, -0.1, 0.4}, {0.0, 0.0, 0.0, 0.7, 0.06}};
    for (size_t i = 0; i < sizeof poses / sizeof poses[0]; i++) {
        const double *q = poses[i];
        field_pose_t r = {q[0], q[1], q[2]};
        field_point_t b = {q[3], q[4]};
        assert_int_equal(ballpush_set_poses(bp, &r, &b), RL_OK);
        ballpush_get_poses(bp, &r, &b); /* as the simulator holds them (Box2D floats) */
        ballpush_state_t s = ballpush_true_state(bp);
        double x[BALLPUSH_NSTATE];
        ballpush_observe(bp, x); /* noise-free after set_poses, v_w = 0 */
        size_t from = f->nrx;
        int before = f->nstates;
        run_ms(f, 250); /* a new decision period */
        publish_track(f, r.x, r.y, r.theta, b.x, b.y, 1);
        run_ms(f, 1);
        assert_int_equal(f->nstates, before + 1);
        assert_true(f->last_state.valid);
        assert_true(f->last_state.decision);
        assert_true(f->last_state.rho == s.rho);
        assert_true(f->last_state.gamma == s.gamma);
        assert_true(f->last_state.phi == s.phi);
        for (int d = 0; d < BALLPUSH_NSTATE; d++)
            assert_true(f->last_state.x[d] == x[d]);
        /* and the STATE frame on the wire carries the same numbers as float32 */
        uint8_t pl[PROTO_MAX_PAYLOAD];
        assert_true(count_frames(f, from, PROTO_T_STATE, pl, NULL) >= 1);
        uint32_t bits[PROTO_MAX_STATE];
        uint8_t n;
        assert_int_equal(proto_state_unpack(pl, 1 + 4 * BALLPUSH_NSTATE, bits, &n), PROTO_OK);
        assert_int_equal(n, BALLPUSH_NSTATE);
        for (int d = 0; d < BALLPUSH_NSTATE; d++) {
            float v;
            memcpy(&v, &bits[d], sizeof v);
            assert_true(v == (float)x[d]);
        }
    }
    ballpush_destroy(bp);
}

/* Robot lost for 1 s: [s] at most stale_s (100 ms) after the last good track, and not much
 * before it (no more than the link's 5 ms guard for a late wake-up), nothing else sent
 * meanwhile, control resumes when it is back. */
static void test_stale_stops_and_resumes(void **st)
{
    fx_t *f = *st;
    good_tracks(f, 15);
    assert_false(dlink_stopped(f->link));
    assert_true(count_frames(f, 0, PROTO_T_STATE, NULL, NULL) >= 2);
    good_track(f);
    run_ms(f, 1);
    int64_t last_good = fake_now;
    size_t from = f->nrx;
    int64_t stop_at = -1;
    for (int k = 0; k < 1000; k++) { /* 1 s of frames without the robot */
        if (k % 33 == 0)
            publish_track(f, 0, 0, 0, 0.55, 0, 0);
        run_ms(f, 1);
        if (stop_at < 0 && count_str(f, from, "[s]") > 0)
            stop_at = fake_now;
    }
    assert_true(stop_at > 0);
    assert_true(stop_at <= last_good + 100000);
    assert_true(stop_at >= last_good + 95000);
    assert_true(dlink_stopped(f->link));
    assert_int_equal(count_frames(f, from, PROTO_T_STATE, NULL, NULL), 0);
    assert_true(f->last_cmd.stop);
    assert_int_equal(f->last_cmd.reason, DRL_CMD_T_REASON_STALE);
    assert_true(dlink_counters(f->link)->tracks_lost >= 30);
    /* back */
    from = f->nrx;
    good_track(f);
    run_ms(f, 2);
    assert_false(dlink_stopped(f->link));
    assert_int_equal(count_frames(f, from, PROTO_T_MODE, NULL, NULL), 1);
    assert_int_equal(count_frames(f, from, PROTO_T_STATE, NULL, NULL), 1);
}

/* A track with given frame number, capture time, tracker's count of processed frames and
 * tracker's stamp (robot and ball seen, on the field). */
static void publish_frame_u(fx_t *f, int32_t seq, int64_t frame_utime, int32_t processed,
                            int64_t utime)
{
    drl_track_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.frame_utime = frame_utime;
    m.frame_seq = seq;
    m.robot_seen = 1;
    m.ball_seen = 1;
    m.robot_x = 0.1;
    m.robot_y = 0.05;
    m.robot_theta = 0.2;
    m.ball_x = 0.55;
    m.frames_processed = processed;
    assert_int_equal(drl_track_t_publish(f->lcm, "DRL_TRACK", &m), 0);
}

static void publish_frame_n(fx_t *f, int32_t seq, int64_t frame_utime, int32_t processed)
{
    publish_frame_u(f, seq, frame_utime, processed, fake_now);
}

static void publish_frame(fx_t *f, int32_t seq, int64_t frame_utime)
{
    publish_frame_n(f, seq, frame_utime, 1000 + seq);
}

/* A replayed frame (its number and capture time behind the last accepted one's) stops the
 * robot at once; so do the frames after it that are in order among themselves but still behind
 * the last accepted one; the next frame past it resumes (50 ms after the last refused one). */
static void test_backwards_track_stops(void **st)
{
    fx_t *f = *st;
    /* a capture clock with another origin than the link's: only differences matter */
    const int64_t origin = -123456789;
    for (int i = 0; i < 5; i++) {
        publish_frame(f, 100 + i, fake_now + origin);
        run_ms(f, 10);
    }
    assert_false(dlink_stopped(f->link));
    size_t from = f->nrx;
    publish_frame(f, 50, fake_now + origin - 2000000); /* frame 50, two seconds old */
    run_until_stopped_once(f, from, 1);
    assert_int_equal(f->last_cmd.reason, DRL_CMD_T_REASON_STALE);
    assert_int_equal(dlink_counters(f->link)->tracks_backwards, 1);
    /* the same frame number again is not "forward" either */
    publish_frame(f, 50, fake_now + origin);
    run_ms(f, 1);
    assert_int_equal(dlink_counters(f->link)->tracks_backwards, 2);
    assert_true(dlink_stopped(f->link));
    publish_frame(f, 51, fake_now + origin); /* forward from 50, not from 104 */
    run_ms(f, 1);
    assert_int_equal(dlink_counters(f->link)->tracks_backwards, 3);
    assert_true(dlink_stopped(f->link));
    run_ms(f, 50); /* clean for 50 ms */
    publish_frame(f, 105, fake_now + origin);
    run_ms(f, 1);
    assert_false(dlink_stopped(f->link));
}

/* A live stream at 30 fps: n tracks from frame seq on, capture clock at fake_now + origin. */
static void live_stream(fx_t *f, int32_t *seq, int64_t origin, int n)
{
    for (int i = 0; i < n; i++) {
        publish_frame(f, (*seq)++, fake_now + origin);
        run_ms(f, 33);
    }
}

/* Streams that go back in time, 30 tracks each, after a live one: not one of their tracks
 * drives (no valid state, no STATE frame), however long they go on in order among
 * themselves. kind 0: capture times jump back 0.5 s (frame numbers go on); 1: the live stream's
 * earlier part replayed 10 s behind; 2: that replay interleaved with the live stream: the
 * robot stays stopped (a good track resumes only 50 ms after the last refused one) and the
 * stops on the line are one per 50 ms at most, not one per replayed track. */
static void replay_case(int kind)
{
    fx_t *f = fx_new(DLINK_MODE_ONBOARD, NULL);
    const int64_t origin = 777000000;
    int32_t seq = 5000;
    live_stream(f, &seq, origin, 20);
    assert_false(dlink_stopped(f->link));
    int32_t rseq = kind == 0 ? seq : seq - 300; /* 300 frames = 10 s at 30 fps */
    int64_t back = kind == 0 ? 500000 : 10000000;
    f->bad_lo = kind == 0 ? seq : rseq;
    f->bad_hi = kind == 0 ? seq + 29 : rseq + 29;
    size_t from = f->nrx;
    for (int i = 0; i < 30; i++) {
        if (kind == 2) {
            publish_frame(f, seq++, fake_now + origin);
            run_ms(f, 16);
            assert_int_equal(dlink_stopped(f->link), i > 0);
        }
        if (kind == 0)
            seq++;
        publish_frame(f, rseq++, fake_now + origin - back);
        run_ms(f, kind == 2 ? 17 : 33);
        assert_true(dlink_stopped(f->link));
    }
    assert_int_equal(f->bad_valid, 0);
    /* the jumped-back capture times pass the last accepted one's after 0.5 s: from then on
     * they are in order but 0.5 s late */
    const dlink_counters_t *c = dlink_counters(f->link);
    assert_int_equal(c->tracks_backwards + c->tracks_stale, 30);
    assert_int_equal(c->tracks_stale, kind == 0 ? 15 : 0);
    assert_int_equal(c->tracks_resync, 0);
    size_t first_stop = from;
    while (first_stop + 3 <= f->nrx && memcmp(f->rx + first_stop, "[s]", 3))
        first_stop++;
    assert_int_equal(count_frames(f, first_stop, PROTO_T_STATE, NULL, NULL), 0);
    /* 30 tracks 33 ms apart: about 1 s, a stop per 50 ms at most */
    assert_true(count_str(f, from, "[s]") <= 21);
    fx_free(f);
}

static void test_jump_back_never_drives(void **st) { (void)st; replay_case(0); }
static void test_replay_never_drives(void **st) { (void)st; replay_case(1); }
static void test_interleaved_replay_never_drives(void **st) { (void)st; replay_case(2); }

/* A restarted tracker (its count of processed frames and its frame numbers from the start, its
 * capture clock 2 s behind the old one's) after the old stream has been silent for 0.3 s: its
 * first track is refused and re-synchronises, every one after it drives; the latency base is
 * its own (a base mixed with the old stream's latencies refused the new stream from its third
 * track on). */
static void test_restart_costs_one_track(void **st)
{
    fx_t *f = *st;
    const int64_t origin = 5000000;
    int32_t seq = 40000;
    live_stream(f, &seq, origin, 25); /* the window's cursor away from slot 0 */
    run_ms(f, 300);
    assert_true(dlink_stopped(f->link));
    for (int i = 0; i < 30; i++) {
        int before = f->nstates;
        publish_frame_n(f, i, fake_now + origin - 2000000, i + 1);
        run_ms(f, 1);
        assert_int_equal(f->nstates, before + 1);
        if (i == 0) {
            assert_false(f->last_state.valid);
            assert_true(dlink_stopped(f->link));
        } else {
            assert_true(f->last_state.valid);
            assert_false(dlink_stopped(f->link));
        }
        run_ms(f, 32);
    }
    assert_int_equal(dlink_counters(f->link)->tracks_backwards, 1);
    assert_int_equal(dlink_counters(f->link)->tracks_stale, 0);
    assert_int_equal(dlink_counters(f->link)->tracks_resync, 1);
}

/* The beginning of an old recording replayed after the live stream fell silent: its counts
 * look like a restarted tracker's, but its stamps (utime) are 10 s old, as a replay keeps them:
 * no re-synchronisation, not one of its tracks drives. */
static void test_replayed_start_after_silence_never_drives(void **st)
{
    fx_t *f = *st;
    const int64_t origin = 5000000;
    int32_t seq = 40000;
    live_stream(f, &seq, origin, 25);
    run_ms(f, 300);
    assert_true(dlink_stopped(f->link));
    f->bad_lo = 0;
    f->bad_hi = 29;
    for (int i = 0; i < 30; i++) {
        publish_frame_u(f, i, fake_now + origin - 10000000, i + 1, fake_now - 10000000);
        run_ms(f, 33);
        assert_true(dlink_stopped(f->link));
    }
    assert_int_equal(f->bad_valid, 0);
    assert_int_equal(dlink_counters(f->link)->tracks_resync, 0);
    assert_int_equal(dlink_counters(f->link)->tracks_backwards, 30);
}

/* A track that looks like a restart while the old stream is still live (not silent for
 * stale_s) does not re-synchronise: the "restart" never drives (nor, while it interleaves, the
 * old stream: a good track resumes only 50 ms after the last refused one). */
static void test_restart_lookalike_while_live_refused(void **st)
{
    fx_t *f = *st;
    const int64_t origin = 5000000;
    int32_t seq = 40000;
    live_stream(f, &seq, origin, 10);
    f->bad_lo = 0;
    f->bad_hi = 9;
    for (int i = 0; i < 10; i++) {
        publish_frame_n(f, i, fake_now + origin - 2000000, i + 1);
        run_ms(f, 16);
        publish_frame(f, seq++, fake_now + origin);
        run_ms(f, 17);
        assert_true(dlink_stopped(f->link));
    }
    assert_int_equal(f->bad_valid, 0);
    assert_int_equal(dlink_counters(f->link)->tracks_resync, 0);
    assert_int_equal(dlink_counters(f->link)->tracks_backwards, 10);
}

/* n tracks at 30 fps from frame *seq on, captured at fake_now + origin: each one drives
 * (a valid state published at once, the robot not stopped). */
static void each_drives(fx_t *f, int32_t *seq, int64_t origin, int n)
{
    for (int i = 0; i < n; i++) {
        int before = f->nstates;
        publish_frame(f, (*seq)++, fake_now + origin);
        run_ms(f, 1);
        assert_int_equal(f->nstates, before + 1);
        assert_true(f->last_state.valid);
        assert_false(dlink_stopped(f->link));
        run_ms(f, 32);
    }
}

/* One track from ahead of the stream, by its capture time (1000 s on) or by its frame number
 * (10^9 frames on within 33 ms), stamped now: it is no older than anything accepted, so it
 * drives, but it does not become the reference or the latency base, so the live stream goes
 * on driving after it without a stop (taken as the reference it held every live track
 * "behind" it until a restart). */
static void ahead_case(int by_number)
{
    fx_t *f = fx_new(DLINK_MODE_ONBOARD, NULL);
    const int64_t origin = 42000000;
    int32_t seq = 700;
    live_stream(f, &seq, origin, 10);
    assert_false(dlink_stopped(f->link));
    int before = f->nstates;
    if (by_number)
        publish_frame(f, seq + 1000000000, fake_now + origin);
    else
        publish_frame(f, seq++, fake_now + origin + 1000000000);
    run_ms(f, 1);
    assert_int_equal(f->nstates, before + 1);
    assert_true(f->last_state.valid);
    assert_int_equal(dlink_counters(f->link)->tracks_ahead, 1);
    run_ms(f, 32);
    each_drives(f, &seq, origin, 10);
    const dlink_counters_t *c = dlink_counters(f->link);
    assert_int_equal(c->tracks_ahead, 1);
    assert_int_equal(c->tracks_backwards + c->tracks_stale + c->tracks_resync, 0);
    fx_free(f);
}

static void test_track_from_the_future_costs_nothing(void **st) { (void)st; ahead_case(0); }
static void test_frame_number_leap_costs_nothing(void **st) { (void)st; ahead_case(1); }

/* The tracker's capture clock steps 5 s forward (its stamps now), or its queue drains (the
 * latency drops by more than max_frame_age_s): every track drives; the second after the step
 * follows the first and becomes the new base. */
static void test_clock_step_forward_followed(void **st)
{
    fx_t *f = *st;
    int32_t seq = 900;
    live_stream(f, &seq, 0, 10);
    each_drives(f, &seq, 5000000, 10);
    const dlink_counters_t *c = dlink_counters(f->link);
    assert_int_equal(c->tracks_ahead, 2); /* the first, and the second, which re-based */
    assert_int_equal(c->tracks_resync, 1);
    assert_int_equal(c->tracks_backwards + c->tracks_stale, 0);
    /* a track of the old clock now is behind the new base: refused */
    publish_frame(f, seq++, fake_now);
    run_ms(f, 1);
    assert_true(dlink_stopped(f->link));
    assert_int_equal(c->tracks_backwards, 1);
}

/* Tracks ahead whose own stamps (utime) are not now (a corrupt or hostile stream, 1000 s on in
 * both clocks) never drive and never re-synchronise, however many come in order; the live
 * stream drives again after them. */
static void test_future_stream_never_drives(void **st)
{
    fx_t *f = *st;
    int32_t seq = 300;
    live_stream(f, &seq, 0, 10);
    f->bad_lo = 1000000;
    f->bad_hi = 1000000 + 29;
    for (int i = 0; i < 30; i++) {
        publish_frame_u(f, 1000000 + i, fake_now + 1000000000, 2000 + i, fake_now + 1000000000);
        run_ms(f, 33);
    }
    assert_int_equal(f->bad_valid, 0);
    assert_true(dlink_stopped(f->link));
    const dlink_counters_t *c = dlink_counters(f->link);
    assert_int_equal(c->tracks_ahead, 30);
    assert_int_equal(c->tracks_resync, 0);
    live_stream(f, &seq, 0, 5);
    assert_false(dlink_stopped(f->link));
    assert_true(f->last_state.valid);
}

/* The link's very first track stamped wrongly (its capture time 1000 s ahead): the live
 * stream's first track after it, behind it, replaces that lone base (refused, counted as a
 * re-synchronisation) and the rest drive; a wrong first track does not hold the link. */
static void test_misstamped_first_track_replaced(void **st)
{
    fx_t *f = *st;
    publish_frame(f, 10, fake_now + 1000000000);
    run_ms(f, 33);
    int32_t seq = 11;
    for (int i = 0; i < 8; i++) {
        publish_frame(f, seq++, fake_now);
        run_ms(f, 1);
        assert_int_equal(f->last_state.valid, i >= 1);
        run_ms(f, 32);
    }
    const dlink_counters_t *c = dlink_counters(f->link);
    assert_int_equal(c->tracks_resync, 1);
    assert_int_equal(c->tracks_backwards, 1);
}

/* A flood of bad tracks (NaN poses, 10 a millisecond for 200 ms) while the robot is stopped
 * sends one stop per 50 ms, not one per track: at most 200 / 50 + 1 on the line. */
static void test_stop_flood_rate_limited(void **st)
{
    fx_t *f = *st;
    good_tracks(f, 3);
    assert_false(dlink_stopped(f->link));
    size_t from = f->nrx;
    for (int ms = 0; ms < 200; ms++) {
        for (int k = 0; k < 10; k++)
            publish_track(f, NAN, 0.0, 0.0, 0.55, 0.0, 1);
        run_ms(f, 1);
    }
    assert_int_equal(dlink_counters(f->link)->tracks_range, 2000);
    int stops = count_str(f, from, "[s]");
    print_message("%d stops for 2000 bad tracks in 200 ms\n", stops);
    assert_true(stops >= 4 && stops <= 5);
}

/* Good and NaN tracks alternating, one each a millisecond for 200 ms (a tracker that emits NaN
 * every other frame): the robot stays stopped, and again one stop per 50 ms, not a stop and a
 * resume (MODE and STATE frames) per pair. */
static void test_alternating_flood_rate_limited(void **st)
{
    fx_t *f = *st;
    good_tracks(f, 3);
    assert_false(dlink_stopped(f->link));
    size_t from = f->nrx;
    for (int ms = 0; ms < 200; ms++) {
        publish_track(f, NAN, 0.0, 0.0, 0.55, 0.0, 1);
        good_track(f);
        run_ms(f, 1);
        assert_true(dlink_stopped(f->link));
    }
    int stops = count_str(f, from, "[s]");
    assert_true(stops >= 4 && stops <= 5);
    assert_int_equal(count_frames(f, from, PROTO_T_STATE, NULL, NULL), 0);
    assert_int_equal(count_frames(f, from, PROTO_T_MODE, NULL, NULL), 0);
    run_ms(f, 50); /* clean for 50 ms: the next good track drives */
    good_track(f);
    run_ms(f, 1);
    assert_false(dlink_stopped(f->link));
    assert_int_equal(count_frames(f, from, PROTO_T_STATE, NULL, NULL), 1);
}

/* A frame that arrives far later than its capture time says (against the quickest recent
 * ones) stops the robot; in-order frames with the usual latency drive. */
static void test_late_track_stops(void **st)
{
    fx_t *f = *st;
    int32_t seq = 0;
    int64_t cap = 5000000; /* capture clock of its own */
    for (int i = 0; i < 5; i++) {
        publish_frame(f, seq++, cap);
        cap += 10000;
        run_ms(f, 10);
    }
    assert_false(dlink_stopped(f->link));
    /* the capture clock advances 10 ms while the link's advances 90 ms: each frame arrives
     * 80 ms later (relative to its capture) than the one before. +80 ms: under the default
     * 0.15 s, still driven */
    run_ms(f, 80);
    publish_frame(f, seq++, cap);
    cap += 10000;
    run_ms(f, 1);
    assert_false(dlink_stopped(f->link));
    assert_int_equal(dlink_counters(f->link)->tracks_stale, 0);
    /* +160 ms: stale */
    run_ms(f, 89);
    size_t from = f->nrx;
    publish_frame(f, seq++, cap);
    run_until_stopped_once(f, from, 1);
    assert_int_equal(dlink_counters(f->link)->tracks_stale, 1);
}

/* A stream that falls behind step by step (each track 2 ms later for its capture time than the
 * one before: a queue filling up) is refused once it is 0.15 s behind its quickest track, not
 * followed for ever (a window of the last 64 latencies followed it: 2 ms x 63 < 0.15 s). */
static void test_latency_creep_refused(void **st)
{
    fx_t *f = *st;
    int32_t seq = 100;
    int64_t cap = 9000000;
    int first_refused = -1;
    for (int i = 0; i < 400 && first_refused < 0; i++) {
        publish_frame(f, seq++, cap);
        run_ms(f, 1);
        if (dlink_counters(f->link)->tracks_stale)
            first_refused = i;
        cap += 31000; /* the capture clock 31 ms on, the link's 33 */
        run_ms(f, 32);
    }
    /* track i arrives 2 i ms late, less 0.1 % of its 33 i ms: refused at the first i with
     * 1.967 i > 150, i = 77 */
    assert_int_equal(first_refused, 77);
    assert_true(dlink_stopped(f->link));
}

/* A capture clock 500 ppm slow against the link's (the most NTP slews a clock by), for 10 min
 * at 30 fps: 0.3 s behind in the end, and every track still drives. The clock goes 33 ms a
 * turn here (tracks come every 33 ms, so no deadline falls between). */
static void test_clock_drift_followed(void **st)
{
    fx_t *f = *st;
    int32_t seq = 100;
    double cap = 9000000;
    for (int i = 0; i < 10 * 60 * 30; i++) {
        publish_frame(f, seq++, (int64_t)cap);
        fake_now += 33000;
        assert_int_equal(dlink_poll(f->link, 0), DLINK_OK);
        drain(f);
        cap += 33000 * (1 - 500e-6);
    }
    assert_int_equal(dlink_counters(f->link)->tracks_stale, 0);
    assert_int_equal(dlink_counters(f->link)->tracks_backwards, 0);
    assert_false(dlink_stopped(f->link));
}

/* Time stamps at the ends of int64 (a corrupt or hostile track) are handled without overflow
 * (the sanitizer tree checks) and none of those behind the last accepted track drives. */
static void test_extreme_stamps(void **st)
{
    fx_t *f = *st;
    int32_t seq = 100;
    live_stream(f, &seq, 0, 5);
    f->bad_lo = 1000;
    f->bad_hi = 1003;
    publish_frame_u(f, 1000, INT64_MIN, 1, INT64_MIN); /* in order by number, capture far behind */
    run_ms(f, 60);
    publish_frame_u(f, 1001, INT64_MIN, 1, INT64_MAX);
    run_ms(f, 200);
    publish_frame_u(f, 1002, INT64_MIN + 1, 2, INT64_MIN);
    run_ms(f, 200);
    publish_frame_u(f, 3, INT64_MIN, 3, INT64_MAX); /* a "restart" stamped absurdly */
    run_ms(f, 5);
    assert_int_equal(f->bad_valid, 0);
    assert_int_equal(dlink_counters(f->link)->tracks_resync, 0);
    assert_true(dlink_stopped(f->link));
}

/* A value out of range stops the robot at once; finite values back in range resume, once the
 * tracks have been clean for 50 ms. */
static void test_out_of_range_stops(void **st)
{
    fx_t *f = *st;
    good_track(f);
    run_ms(f, 5);
    assert_false(dlink_stopped(f->link));
    size_t from = f->nrx;
    publish_track(f, NAN, 0.0, 0.0, 0.55, 0.0, 1);
    run_until_stopped_once(f, from, 1);
    assert_int_equal(f->last_cmd.reason, DRL_CMD_T_REASON_RANGE);
    /* a good track within 50 ms of the bad one does not resume yet; one after does */
    good_track(f);
    run_ms(f, 1);
    assert_true(dlink_stopped(f->link));
    run_ms(f, 49);
    good_track(f);
    run_ms(f, 1);
    assert_false(dlink_stopped(f->link));
    from = f->nrx;
    publish_track(f, 0.1, 0.0, 0.0, 3.0, 0.0, 1); /* ball 2 m off the field */
    run_until_stopped_once(f, from, 1);
    assert_int_equal(dlink_counters(f->link)->tracks_range, 2);
}

/* Garbage and truncated messages on DRL_TRACK are dropped and counted; the link goes on. */
static void test_malformed_dropped_and_counted(void **st)
{
    fx_t *f = *st;
    const char junk[] = "definitely not a drl.track_t";
    lcm_publish(f->lcm, "DRL_TRACK", junk, sizeof junk);
    lcm_publish(f->lcm, "DRL_TRACK", junk, 0);
    drl_track_t m;
    memset(&m, 0, sizeof m);
    uint8_t buf[512];
    int n = drl_track_t_encode(buf, 0, sizeof buf, &m);
    assert_true(n > 10);
    lcm_publish(f->lcm, "DRL_TRACK", buf, (unsigned)(n - 5)); /* truncated */
    buf[0] ^= 0xFF;                                           /* wrong fingerprint */
    lcm_publish(f->lcm, "DRL_TRACK", buf, (unsigned)n);
    run_ms(f, 2);
    assert_int_equal(dlink_counters(f->link)->tracks_malformed, 4);
    assert_int_equal(dlink_counters(f->link)->tracks, 0);
    good_track(f);
    run_ms(f, 2);
    assert_int_equal(dlink_counters(f->link)->tracks, 1);
    assert_false(dlink_stopped(f->link));
    dlink_shutdown(f->link); /* publishes the counters with its stop */
    lcm_handle_timeout(f->lcm, 0);
    assert_true(f->last_cmd.stop);
    assert_int_equal(f->last_cmd.tracks_malformed, 4);
}

/* The serial device goes away and comes back: the link notices, reopens, stops the robot on
 * the new connection and then drives it again. */
static void test_reconnect(void **st)
{
    fx_t *f = *st;
    assert_int_equal(dlink_counters(f->link)->serial_opens, 1);
    good_tracks(f, 5);
    robot_vanish(f);
    good_tracks(f, 20);
    assert_true(dlink_counters(f->link)->serial_errors >= 1);
    assert_int_equal(dlink_counters(f->link)->serial_opens, 1);
    f->nrx = 0;
    robot_appear(f);
    good_tracks(f, 15);
    assert_int_equal(dlink_counters(f->link)->serial_opens, 2);
    assert_true(count_str(f, 0, "[s]") >= 1);
    assert_int_equal(count_frames(f, 0, PROTO_T_MODE, NULL, NULL), 1);
    assert_true(count_frames(f, 0, PROTO_T_STATE, NULL, NULL) >= 1);
}

/* Onboard: the firmware's reply gives a_w, which the link integrates into v_w; an error reply
 * stops the robot. */
static void test_onboard_reply_integrates_vw(void **st)
{
    fx_t *f = *st;
    const ballpush_preset_t p = ballpush_default_preset();
    for (int k = 0; k < 3; k++) {
        size_t from = f->nrx;
        good_track(f);
        run_ms(f, 1);
        uint8_t seq = 0;
        assert_int_equal(count_frames(f, from, PROTO_T_STATE, NULL, &seq), 1);
        proto_action_t a;
        memset(&a, 0, sizeof a);
        a.nagents = 2;
        a.action[0] = 6;
        a.action[1] = 2;
        a.ncmd = 2;
        a.cmd[0] = (int32_t)lround(p.vl_max * 65536.0);
        a.cmd[1] = (int32_t)lround(p.aw_step * 65536.0);
        reply_action(f, seq, &a);
        run_ms(f, 2);
        good_tracks(f, 6); /* frames at 30 fps until the next period */
    }
    assert_true(fabs(dlink_vw(f->link) - 3 * p.aw_step) < 1e-4);
    assert_int_equal(f->last_cmd.action[0], 6);
    assert_true(fabs(f->last_cmd.v_l - p.vl_max) < 1e-4);
    /* the next state carries the integrated v_w */
    good_track(f);
    run_ms(f, 1);
    assert_true(f->last_state.decision);
    assert_true(fabs(f->last_state.x[BALLPUSH_VW] - 3 * p.aw_step) < 1e-4);
    /* error reply: no policy on the robot */
    uint8_t seq = 0;
    assert_true(count_frames(f, 0, PROTO_T_STATE, NULL, &seq) >= 1);
    proto_action_t a;
    memset(&a, 0, sizeof a);
    a.status = PROTO_ST_NO_POLICY;
    size_t from = f->nrx;
    reply_action(f, seq, &a);
    run_until_stopped_once(f, from, 2);
    assert_int_equal(f->last_cmd.reason, DRL_CMD_T_REASON_FIRMWARE);
    assert_int_equal(dlink_counters(f->link)->replies_bad, 1);
}

/* A synthetic ball-pushing policy for host mode, written to path (a mkstemp template). */
static void host_policy(char *path)
{
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    qtab_t q;
    assert_int_equal(polgen_make(&q, "drl-ballpush", 7), RL_OK);
    assert_int_equal(qtab_save(path, &q), RL_OK);
    qtab_free(&q);
}

/* Host mode: the policy runs here and [=l,r] goes out in MiaBot units. */
static void test_host_mode_wheel_command(void **st)
{
    (void)st;
    char path[] = "/tmp/test_link_pol.XXXXXX";
    host_policy(path);
    fx_t *f = fx_new(DLINK_MODE_HOST, path);
    const ballpush_preset_t p = ballpush_default_preset();
    for (int k = 0; k < 4; k++) {
        size_t from = f->nrx;
        good_track(f);
        run_ms(f, 1);
        assert_false(f->last_cmd.stop);
        int l = f->last_cmd.wheel_left, r = f->last_cmd.wheel_right;
        char want[32];
        snprintf(want, sizeof want, "[=%d,%d]", l, r);
        assert_int_equal(count_str(f, from, want), 1);
        double half = p.wheelbase / 2;
        assert_int_equal(l, (int)lround((f->last_cmd.v_l - f->last_cmd.v_w * half) * 500));
        assert_int_equal(r, (int)lround((f->last_cmd.v_l + f->last_cmd.v_w * half) * 500));
        assert_true(f->last_cmd.action[0] >= 0 && f->last_cmd.action[0] < 7);
        assert_true(f->last_cmd.action[1] >= 0 && f->last_cmd.action[1] < 3);
        run_ms(f, 200);
        (void)from;
    }
    fx_free(f);
    unlink(path);
}

/* Host mode with --wheels frame: the same wheel command as a CRC-16 WHEELS frame, and no
 * bracket command; a copy with one bit flipped is refused by the frame parser. */
static void test_host_mode_wheel_frames(void **st)
{
    (void)st;
    char path[] = "/tmp/test_link_pol.XXXXXX";
    host_policy(path);
    fx_t *f = fx_new_opts(DLINK_MODE_HOST, path, 1);
    size_t from = f->nrx;
    good_track(f);
    run_ms(f, 1);
    assert_false(f->last_cmd.stop);
    uint8_t pl[PROTO_MAX_PAYLOAD];
    assert_int_equal(count_frames(f, from, PROTO_T_WHEELS, pl, NULL), 1);
    assert_int_equal((int16_t)proto_get_u16(pl), f->last_cmd.wheel_left);
    assert_int_equal((int16_t)proto_get_u16(pl + 2), f->last_cmd.wheel_right);
    assert_int_equal(count_str(f, from, "[="), 0);
    /* flip one bit of the frame's payload: the parser drops it (CRC) */
    size_t i = from;
    while (i < f->nrx && f->rx[i] != PROTO_SOF1)
        i++;
    uint8_t copy[64] = {0};
    size_t n = f->nrx - i < sizeof copy ? f->nrx - i : sizeof copy;
    memcpy(copy, f->rx + i, n);
    assert_true(n >= 9);
    assert_int_equal(copy[3], PROTO_T_WHEELS); /* sof1 sof2 len type seq payload... */
    copy[5] ^= 0x02;
    proto_parser_t pp;
    proto_parser_init(&pp);
    int frames = 0;
    for (size_t k = 0; k < n; k++)
        frames += proto_parser_feed(&pp, copy[k], 0) == PROTO_EV_FRAME && pp.type == PROTO_T_WHEELS;
    assert_int_equal(frames, 0);
    fx_free(f);
    unlink(path);
}

DRL_TEST_MAIN(NULL, NULL,
    ONBOARD_CASE(test_state_matches_ballpush),
    ONBOARD_CASE(test_stale_stops_and_resumes),
    ONBOARD_CASE(test_out_of_range_stops),
    ONBOARD_CASE(test_backwards_track_stops),
    ONBOARD_CASE(test_late_track_stops),
    cmocka_unit_test(test_jump_back_never_drives),
    cmocka_unit_test(test_replay_never_drives),
    cmocka_unit_test(test_interleaved_replay_never_drives),
    ONBOARD_CASE(test_restart_costs_one_track),
    ONBOARD_CASE(test_restart_lookalike_while_live_refused),
    ONBOARD_CASE(test_replayed_start_after_silence_never_drives),
    cmocka_unit_test(test_track_from_the_future_costs_nothing),
    cmocka_unit_test(test_frame_number_leap_costs_nothing),
    ONBOARD_CASE(test_clock_step_forward_followed),
    ONBOARD_CASE(test_future_stream_never_drives),
    ONBOARD_CASE(test_misstamped_first_track_replaced),
    ONBOARD_CASE(test_stop_flood_rate_limited),
    ONBOARD_CASE(test_alternating_flood_rate_limited),
    ONBOARD_CASE(test_latency_creep_refused),
    ONBOARD_CASE(test_extreme_stamps),
    ONBOARD_CASE(test_clock_drift_followed),
    ONBOARD_CASE(test_malformed_dropped_and_counted),
    ONBOARD_CASE(test_reconnect),
    ONBOARD_CASE(test_onboard_reply_integrates_vw),
    cmocka_unit_test(test_host_mode_wheel_command),
    cmocka_unit_test(test_host_mode_wheel_frames))
