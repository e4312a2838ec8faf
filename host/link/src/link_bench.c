/* drl-link-bench: latency from a frame's publication to the command bytes on the serial line,
 * with drl-link (and, for --source image, drl-track) as separate processes over LCM.
 *
 *   drl-link-bench --bin DIR [--source track|image] [--mode onboard|host] [--frames N]
 *                  [--rate HZ] [--lcm URL] [--config TRACK.yml]
 *
 * Makes a pty pair (this program is the robot), starts DIR/drl-link --period 0 on its slave,
 * publishes drl.track_t (or drl.image_t frames rendered by the synthetic camera, for drl-track)
 * at --rate, and times each publication until the bytes of the resulting command (a STATE
 * frame onboard, "[=l,r]" in host mode) have been read from the master. Prints the median,
 * 99th percentile and maximum in microseconds. Needs a working LCM URL: udpm inside a private
 * network namespace (tools/bench.d/50-link.sh makes one). */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <getopt.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "drl_cmd_t.h"
#include "drl_image_t.h"
#include "drl_track_t.h"
#include "export/polgen.h"
#include "pty.h"
#include "cli/cli.h"
#include "cli/io.h"
#include "fw/proto.h"
#include "fw/proto_msg.h"
#include "rl/qtab.h"
#include "sim/camera.h"
#include "drl_channels.h"

static pid_t spawn(char *const argv[])
{
    pid_t p = fork();
    if (p == 0) {
        int dn = open("/dev/null", O_WRONLY);
        dup2(dn, 1);
        execv(argv[0], argv);
        perror(argv[0]);
        _exit(127);
    }
    return p;
}

/* The children (drl-link, drl-track): ended on every way out, a signal included. Only
  * async-signal-safe calls in io_reap_child, so the handler may run it. */
static volatile pid_t children[2] = {-1, -1};

static void reap_children(void)
{
    for (int i = 0; i < 2; i++) {
        pid_t p = children[i];
        children[i] = -1;
        io_reap_child(p, 1000);
    }
}

static void on_signal(int sig)
{
    (void)sig;
    reap_children();
    _exit(1);
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return x < y ? -1 : x > y;
}

/* Reads the master until one command has arrived or the deadline passes. Returns 1 if one did. */
static int wait_command(int master, int host_mode, proto_parser_t *pp, int64_t deadline)
{
    static char ascii[64];
    static size_t alen;
    for (;;) {
        int64_t now = io_now_us();
        if (now >= deadline)
            return 0;
        struct pollfd p = {.fd = master, .events = POLLIN};
        if (poll(&p, 1, (int)((deadline - now) / 1000) + 1) <= 0)
            continue;
        uint8_t buf[512];
        ssize_t k = read(master, buf, sizeof buf);
        for (ssize_t i = 0; i < k; i++) {
            if (host_mode) {
                if (buf[i] == '[')
                    alen = 0;
                if (alen < sizeof ascii - 1)
                    ascii[alen++] = (char)buf[i];
                if (buf[i] == ']' && alen > 2 && ascii[1] == '=')
                    return 1;
            } else if (proto_parser_feed(pp, buf[i], (uint32_t)(now / 1000)) == PROTO_EV_FRAME &&
                       pp->type == PROTO_T_STATE) {
                return 1;
            }
        }
    }
}

static void publish_good(lcm_t *lcm, int32_t seq, double rx)
{
    drl_track_t m;
    memset(&m, 0, sizeof m);
    m.frame_seq = seq;
    m.frames_processed = seq + 1;
    m.robot_seen = m.ball_seen = 1;
    m.robot_x = rx;
    m.robot_y = 0.02;
    m.robot_theta = 0.1;
    m.ball_x = 0.55;
    m.utime = m.frame_utime = io_now_us();
    drl_track_t_publish(lcm, DRL_CHANNEL_TRACK, &m);
}

/* The stale stop's latency over n trials: min, median, max in microseconds on stdout. */
static int stale_trials(lcm_t *lcm, int master, int n, double rate)
{
    int64_t *lat = calloc((size_t)n, sizeof *lat);
    int32_t seq = 0;
    int64_t period = (int64_t)(1e6 / rate);
    for (int k = 0; k < n; k++) {
        int64_t last = 0;
        for (int i = 0; i < (int)(0.4 * rate) + 1; i++) {
            publish_good(lcm, seq++, 0.1 + 0.001 * (i % 50));
            last = io_now_us();
            io_sleep_us(period);
            uint8_t junk[4096];
            while (read(master, junk, sizeof junk) > 0) /* commands of the good tracks */
                ;
        }
        /* then nothing: read until "[s]" */
        int64_t got = 0;
        char win[3] = {0};
        while (!got && io_now_us() - last < 2000000) {
            struct pollfd p = {.fd = master, .events = POLLIN};
            if (poll(&p, 1, 50) <= 0)
                continue;
            uint8_t buf[512];
            ssize_t r = read(master, buf, sizeof buf);
            for (ssize_t i = 0; i < r && !got; i++) {
                win[0] = win[1];
                win[1] = win[2];
                win[2] = (char)buf[i];
                if (!memcmp(win, "[s]", 3))
                    got = io_now_us();
            }
        }
        if (!got) {
            fprintf(stderr, "drl-link-bench: trial %d: no stop within 2 s\n", k);
            free(lat);
            return 1;
        }
        lat[k] = got - last;
        io_sleep_us(300000);
    }
    qsort(lat, (size_t)n, sizeof *lat, cmp_i64);
    printf("stale_stop trials=%d min_us=%lld median_us=%lld max_us=%lld\n", n, (long long)lat[0],
           (long long)lat[n / 2], (long long)lat[n - 1]);
    free(lat);
    return 0;
}

static int64_t answered_us; /* when the last drl.cmd_t with stop 0 came */
static void on_cmd(const lcm_recv_buf_t *rb, const char *ch, const drl_cmd_t *m, void *u)
{
    (void)rb; (void)ch; (void)u;
    if (!m->stop)
        answered_us = io_now_us();
}

static void handle_for(lcm_t *lcm, int64_t us)
{
    int64_t end = io_now_us() + us;
    while (io_now_us() < end)
        lcm_handle_timeout(lcm, 1);
}

static int flood_answer(lcm_t *lcm, int n, double rate, double flood_rate);

/* The robot's answer time after a flood of n bad tracks. */
static int flood(lcm_t *lcm, int n, double rate, double flood_rate)
{
    drl_cmd_t_subscription_t *sub = drl_cmd_t_subscribe(lcm, DRL_CHANNEL_CMD, on_cmd, NULL);
    int rc = flood_answer(lcm, n, rate, flood_rate);
    drl_cmd_t_unsubscribe(lcm, sub);
    return rc;
}

/* flood's run, with its subscription to the link's commands made. */
static int flood_answer(lcm_t *lcm, int n, double rate, double flood_rate)
{
    int64_t period = (int64_t)(1e6 / rate);
    int32_t seq = 0;
    for (int i = 0; i < (int)rate; i++) { /* 1 s of good tracks: the robot answers */
        publish_good(lcm, seq++, 0.1);
        handle_for(lcm, period);
    }
    if (!answered_us) {
        fprintf(stderr, "drl-link-bench: the robot did not answer before the flood\n");
        return 1;
    }
    int64_t t0 = io_now_us();
    for (int i = 0; i < n; i++) {
        while (io_now_us() < t0 + (int64_t)(i * 1e6 / flood_rate))
            ;
        drl_track_t m;
        memset(&m, 0, sizeof m);
        m.frame_seq = seq++;
        m.frames_processed = seq;
        m.robot_seen = m.ball_seen = 1;
        m.robot_x = NAN;
        m.ball_x = 0.55;
        m.utime = m.frame_utime = io_now_us();
        drl_track_t_publish(lcm, DRL_CHANNEL_TRACK, &m);
        if (i % 64 == 0)
            lcm_handle_timeout(lcm, 0);
    }
    int64_t t1 = io_now_us();
    answered_us = 0;
    int64_t got = 0;
    while (!got && io_now_us() - t1 < 20000000) {
        publish_good(lcm, seq++, 0.1);
        int64_t end = io_now_us() + period;
        while (!got && io_now_us() < end) {
            lcm_handle_timeout(lcm, 1);
            got = answered_us;
        }
    }
    printf("flood tracks=%d rate_hz=%.0f answer_ms=%s%.1f\n", n, n / ((t1 - t0) / 1e6),
           got ? "" : ">", (got ? got - t1 : io_now_us() - t1) / 1000.0);
    return got ? 0 : 1;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: drl-link-bench --bin DIR [--source track|image --config TRACK.yml]\n"
               "                      [--mode onboard|host] [--frames N] [--rate HZ] [--lcm URL]\n"
               "       drl-link-bench --bin DIR --stale-trials N [--rate HZ] [--lcm URL]\n"
               "       drl-link-bench --bin DIR --flood N --robot PATH [--rate HZ] [--lcm URL]\n"
               "Latency from a frame's publication to the command bytes on the serial line, with\n"
               "DIR/drl-link (and drl-track for --source image) as separate processes.\n"
               "  --frames N   10..1000000 (default 500)    --rate HZ   0.1..10000 (default 30)\n"
               "  --stale-trials N  1..1000: the stale stop's latency over N trials\n"
               "  --flood N    1..10000000 NaN tracks, then the time until the robot at --robot\n"
               "               answers again; --flood-rate HZ (default 6500) paces the flood\n"
               "  -h, --help   this text\n");
}

#define PROG "drl-link-bench"

int main(int argc, char **argv)
{
    const char *bin = NULL, *source = "track", *mode = "onboard", *url = "udpm://239.255.76.67:7667?ttl=0";
    const char *config = NULL;
    int frames = 500, trials = 0, nflood = 0;
    const char *robot = NULL;
    double rate = 30.0, flood_rate = 6500.0;
    static const struct option opts[] = {
        {"help", no_argument, 0, 'h'},          {"bin", required_argument, 0, 'b'},
        {"source", required_argument, 0, 's'},  {"mode", required_argument, 0, 'm'},
        {"frames", required_argument, 0, 'n'},  {"rate", required_argument, 0, 'r'},
        {"lcm", required_argument, 0, 'l'},     {"config", required_argument, 0, 'c'},
        {"stale-trials", required_argument, 0, 'T'}, {"flood", required_argument, 0, 'F'},
        {"robot", required_argument, 0, 'R'},   {"flood-rate", required_argument, 0, 'f'},
        {0, 0, 0, 0}};
    static const char *const sources[] = {"track", "image", NULL};
    static const char *const modes[] = {"onboard", "host", NULL};
    int c;
    while ((c = cli_getopt_fn(PROG, usage, argc, argv, opts, NULL)) != -1) {
        int bad = 0;
        switch (c) {
        case 'b': bin = optarg; break;
        case 's': bad = cli_choice(PROG, "--source", optarg, sources) < 0; source = optarg; break;
        case 'm': bad = cli_choice(PROG, "--mode", optarg, modes) < 0; mode = optarg; break;
        case 'n': bad = cli_int(PROG, "--frames", optarg, 10, 1000000, &frames); break;
        case 'r': bad = cli_double(PROG, "--rate", optarg, 0.1, 10000, &rate); break;
        case 'l': url = optarg; break;
        case 'c': config = optarg; break;
        case 'T': bad = cli_int(PROG, "--stale-trials", optarg, 1, 1000, &trials); break;
        case 'F': bad = cli_int(PROG, "--flood", optarg, 1, 10000000, &nflood); break;
        case 'R': robot = optarg; break;
        case 'f': bad = cli_double(PROG, "--flood-rate", optarg, 1, 1e6, &flood_rate); break;
        }
        if (bad)
            return 2;
    }
    int image = !strcmp(source, "image"), host_mode = !strcmp(mode, "host");
    if (!bin || optind < argc || (image && !config) || (nflood > 0) != (robot != NULL) ||
        (trials && nflood)) {
        fprintf(stderr, "drl-link-bench: need --bin DIR (and --config with --source image, "
                        "--robot with --flood and only with it; --stale-trials or --flood, not both)\n");
        usage(stderr);
        return 2;
    }
    signal(SIGPIPE, SIG_IGN);
    char dir[] = "/tmp/drl-link-bench.XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    char port[128], pol[128];
    snprintf(port, sizeof port, "%s/robot", dir);
    snprintf(pol, sizeof pol, "%s/p.qtab", dir);
    char pts[128];
    int slave; /* held open, as drl-robot-emu does, so the line keeps its raw settings */
    int master = pty_open_raw(pts, sizeof pts, &slave);
    if (master < 0 || symlink(pts, port)) {
        perror("drl-link-bench: pty");
        return 1;
    }
    if (host_mode) {
        qtab_t q;
        if (polgen_make(&q, "drl-ballpush", 5) != 0 || qtab_save(pol, &q) != 0)
            return 1;
        qtab_free(&q);
    }
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "drl-link-bench: cannot create LCM on %s\n", url);
        return 1;
    }
    char link_exe[512], track_exe[512];
    snprintf(link_exe, sizeof link_exe, "%s/drl-link", bin);
    snprintf(track_exe, sizeof track_exe, "%s/drl-track", bin);
    char *largv[] = {link_exe, "--port", port, "--mode", (char *)mode, "--lcm", (char *)url,
                     "--period", "0", "--quiet", host_mode ? "--policy" : NULL, pol, NULL};
    char *sargv[] = {link_exe, "--port", robot ? (char *)robot : port, "--mode", "onboard",
                     "--lcm", (char *)url, "--quiet", NULL};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    atexit(reap_children);
    children[0] = spawn(trials || nflood ? sargv : largv);
    if (trials || nflood) {
        io_sleep_us(700000); /* subscribers up */
        int rc = trials ? stale_trials(lcm, master, trials, rate) : flood(lcm, nflood, rate, flood_rate);
        reap_children();
        unlink(port);
        rmdir(dir);
        lcm_destroy(lcm);
        return rc;
    }
    if (image) {
        char *targv[] = {track_exe, "--config", (char *)config, "--lcm-in", (char *)url, "--quiet", NULL};
        children[1] = spawn(targv);
    }
    io_sleep_us(700000); /* subscribers up */

    camera_t *cam = NULL;
    uint8_t *img = NULL;
    camera_config_t cc = camera_default_config();
    if (image) {
        if (camera_create(&cc, &cam) != CAMERA_OK || !(img = malloc((size_t)cc.width * 3 * cc.height)))
            return 1;
    }
    int64_t *lat = calloc((size_t)frames, sizeof *lat);
    int nlat = 0, missed = 0, warm = 5;
    proto_parser_t pp;
    proto_parser_init(&pp);
    int64_t period = (int64_t)(1e6 / rate), next = io_now_us();
    for (int k = 0; k < frames + warm; k++) {
        while (io_now_us() < next)
            io_sleep_us(200);
        next += period;
        /* the robot creeps towards the ball, so every frame differs */
        double rx = 0.1 + 0.0005 * (k % 100), ry = 0.02, th = 0.1;
        int64_t t0;
        if (image) {
            camera_scene_t sc = {.robot = {rx, ry, th}, .ball = {0.55, 0.0}, .robot_present = 1,
                                 .ball_present = 1};
            camera_render(cam, &sc, (uint64_t)k, img, (size_t)cc.width * 3);
            drl_image_t m = {.utime = k * 33333, .seq = k, .width = (int16_t)cc.width,
                             .height = (int16_t)cc.height, .row_stride = cc.width * 3,
                             .pixelformat = DRL_IMAGE_T_FORMAT_BGR8,
                             .size = cc.width * 3 * cc.height, .data = img};
            t0 = io_now_us();
            drl_image_t_publish(lcm, DRL_CHANNEL_IMAGE, &m);
        } else {
            drl_track_t m;
            memset(&m, 0, sizeof m);
            m.frame_seq = k;
            m.robot_seen = m.ball_seen = 1;
            m.robot_x = rx;
            m.robot_y = ry;
            m.robot_theta = th;
            m.ball_x = 0.55;
            t0 = io_now_us();
            m.utime = m.frame_utime = t0;
            drl_track_t_publish(lcm, DRL_CHANNEL_TRACK, &m);
        }
        int got = wait_command(master, host_mode, &pp, t0 + 200000);
        if (k < warm)
            continue;
        if (got)
            lat[nlat++] = io_now_us() - t0;
        else
            missed++;
    }
    reap_children();
    unlink(port);
    unlink(pol);
    rmdir(dir);
    if (nlat < frames / 2) {
        fprintf(stderr, "drl-link-bench: only %d of %d frames gave a command (is LCM up?)\n", nlat, frames);
        return 1;
    }
    qsort(lat, (size_t)nlat, sizeof *lat, cmp_i64);
    int64_t med = lat[nlat / 2], p99 = lat[(int)floor(0.99 * (nlat - 1))], mx = lat[nlat - 1];
    printf("link_latency source=%s mode=%s frames=%d missed=%d median_us=%lld p99_us=%lld max_us=%lld\n",
           source, mode, nlat, missed, (long long)med, (long long)p99, (long long)mx);
    free(lat);
    free(img);
    camera_destroy(cam);
    lcm_destroy(lcm);
    close(master);
    return 0;
}
