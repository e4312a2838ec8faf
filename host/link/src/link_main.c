/* drl-link: the camera tracker's poses to the robot's serial line (see link/link.h). */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/io.h"
#include "link/link.h"
#include "cli/cli.h"

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig) { (void)sig; stop_flag = 1; }

static void usage(FILE *f)
{
    fprintf(f,
"usage: drl-link --port DEV [--mode onboard|host] [--policy FILE] [options]\n"
"Turns drl.track_t poses (LCM channel DRL_TRACK) into the ball-pushing state\n"
"[rho, gamma, phi, v_w] (published as drl.state_t on DRL_STATE) and drives the robot over\n"
"its serial line; every command or stop is published as drl.cmd_t on DRL_CMD.\n"
"Robot:\n"
"  --port DEV           serial device (/dev/rfcomm0) or pseudo-terminal path (drl-robot-emu\n"
"                       --link PATH, drl-avrsim); reopened every 200 ms while it is gone\n"
"  --baud B             115200 (default), 57600, 38400, 19200, 9600, 230400\n"
"  --mode onboard       (default) send state frames; the robot's firmware evaluates its own\n"
"                       policy in GREEDY mode and drives the wheels\n"
"  --mode host          evaluate --policy here and send [=l,r] (a stock MiaBot)\n"
"  --policy FILE        .qtab (float) or .pol (fixed point) ball-pushing policy (host mode)\n"
"  --wheels bracket|frame  host mode: \"[=l,r]\" (default; a stock MiaBot, no checksum) or\n"
"                       CRC-16 WHEELS frames (this project's firmware: a corrupted command\n"
"                       is dropped, not driven)\n"
"  --units-per-mps U    MiaBot wheel units per m/s for [=l,r] (default 500, as public\n"
"                       drivers use; the manual's unit of 50 encoder pulses/s gives ~500)\n"
"  --wheel-max N        clamp of each wheel command (default 2000)\n"
"Timing and safety:\n"
"  --period S           decision period (default 0.2 s, the paper's; 0 = every frame)\n"
"  --stale S            stop the robot when no frame with robot and ball came for S\n"
"                       (default 0.1)\n"
"  --reply-timeout S    onboard: a STATE reply later than this is counted missing (0.1)\n"
"  --field-margin M     a pose further than M outside the field is out of range\n"
"                       (default 0.1, 0..10 m)\n"
"  --max-frame-age S    a track that arrives more than S later than the quickest accepted\n"
"                       one (receive time - capture time; plus 0.1 %% of the time since it)\n"
"                       is stale: stop (default 0.15, 0..60; 0 turns the check off)\n"
"  --allow-backwards    accept tracks whose frame number or capture time goes backwards\n"
"                       (default: such a track is rejected and the robot stopped)\n"
"LCM:\n"
"  --lcm URL            provider URL (default: LCM's default, e.g. udpm://239.255.76.67:7667?ttl=0)\n"
"  --track-channel C --state-channel C --cmd-channel C   (DRL_TRACK, DRL_STATE, DRL_CMD)\n"
"Other:\n"
"  --max-seconds S      exit after S seconds (default: run until SIGINT/SIGTERM)\n"
"  --quiet              no port events, no counters at exit\n"
"  -h, --help           this text\n"
"The robot is sent [s] when tracking is stale or out of range, when the port (re)opens, and\n"
"on exit (also on SIGINT/SIGTERM). Exit status: 0 ok, 1 run-time error, 2 usage error.\n");
}

int main(int argc, char **argv)
{
    io_init("drl-link");
    dlink_config_t cfg = dlink_default_config();
    const char *url = NULL;
    double max_s = 0.0;
    int quiet = 0;
    static const struct option opts[] = {
        {"help", no_argument, 0, 'h'},           {"quiet", no_argument, 0, 'q'},
        {"port", required_argument, 0, 'p'},     {"policy", required_argument, 0, 'P'},
        {"lcm", required_argument, 0, 'L'},      {"track-channel", required_argument, 0, 1},
        {"state-channel", required_argument, 0, 2}, {"cmd-channel", required_argument, 0, 3},
        {"mode", required_argument, 0, 'm'},     {"baud", required_argument, 0, 'b'},
        {"units-per-mps", required_argument, 0, 'u'}, {"wheel-max", required_argument, 0, 'w'},
        {"period", required_argument, 0, 'T'},   {"stale", required_argument, 0, 's'},
        {"reply-timeout", required_argument, 0, 'r'}, {"field-margin", required_argument, 0, 'f'},
        {"max-frame-age", required_argument, 0, 'a'}, {"allow-backwards", no_argument, 0, 'B'},
        {"max-seconds", required_argument, 0, 'x'}, {"wheels", required_argument, 0, 'W'},
        {0, 0, 0, 0}};
    static const char *const wheel_kinds[] = {"bracket", "frame", NULL};
    static const char *const modes[] = {"onboard", "host", NULL};
    const char *me = "drl-link";
    /* The last option given that only one mode uses (refused in the other, not ignored). */
    const char *host_only = NULL, *onboard_only = NULL;
    int opt, k;
    while ((opt = cli_getopt_fn(me, usage, argc, argv, opts, NULL)) != -1) {
        int bad = 0;
        if (opt == 'P')
            host_only = "--policy";
        else if (opt == 'W')
            host_only = "--wheels";
        else if (opt == 'r')
            onboard_only = "--reply-timeout";
        switch (opt) {
        case 'q': quiet = 1; break;
        case 'p': cfg.port = optarg; break;
        case 'P': cfg.policy_path = optarg; break;
        case 'L': url = optarg; break;
        case 1: cfg.track_channel = optarg; break;
        case 2: cfg.state_channel = optarg; break;
        case 3: cfg.cmd_channel = optarg; break;
        case 'm':
            k = cli_choice(me, "--mode", optarg, modes);
            bad = k < 0;
            cfg.mode = k == 1 ? DLINK_MODE_HOST : DLINK_MODE_ONBOARD;
            break;
        case 'b': bad = cli_int(me, "--baud", optarg, 9600, 230400, &cfg.baud); break;
        case 'u': bad = cli_double(me, "--units-per-mps", optarg, 1e-3, 1e6, &cfg.units_per_mps); break;
        case 'w': bad = cli_int(me, "--wheel-max", optarg, 1, 32767, &cfg.wheel_max); break;
        case 'T': bad = cli_double(me, "--period", optarg, 0, 60, &cfg.period_s); break;
        case 's': bad = cli_double(me, "--stale", optarg, 1e-3, 60, &cfg.stale_s); break;
        case 'r': bad = cli_double(me, "--reply-timeout", optarg, 1e-3, 60, &cfg.reply_timeout_s); break;
        case 'f': bad = cli_double(me, "--field-margin", optarg, 0, 10, &cfg.field_margin_m); break;
        case 'a': bad = cli_double(me, "--max-frame-age", optarg, 0, 60, &cfg.max_frame_age_s); break;
        case 'B': cfg.check_order = 0; break;
        case 'W':
            k = cli_choice(me, "--wheels", optarg, wheel_kinds);
            bad = k < 0;
            cfg.wheel_frames = k == 1;
            break;
        case 'x': bad = cli_double(me, "--max-seconds", optarg, 0, 1e9, &max_s); break;
        }
        if (bad)
            return 2;
    }
    if (optind < argc) {
        fprintf(stderr, "drl-link: unexpected argument \"%s\"\n", argv[optind]);
        usage(stderr);
        return 2;
    }
    if (!cfg.port) {
        fprintf(stderr, "drl-link: --port DEV is required; see --help\n");
        return 2;
    }
    if (cfg.mode == DLINK_MODE_ONBOARD && host_only) {
        fprintf(stderr, "drl-link: %s does not apply in --mode onboard (the robot evaluates "
                "its own flashed policy and drives its wheels); it is for --mode host\n",
                host_only);
        return 2;
    }
    if (cfg.mode == DLINK_MODE_HOST && onboard_only) {
        fprintf(stderr, "drl-link: %s does not apply in --mode host (no STATE replies are "
                "awaited); it is for --mode onboard\n", onboard_only);
        return 2;
    }
    cfg.verbose = !quiet;
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "drl-link: cannot create LCM on \"%s\" (udpm needs a multicast route, "
                        "e.g. inside a network namespace: see README.md, \"LCM multicast\")\n", url ? url : "(default)");
        return 1;
    }
    dlink_t *l;
    int st = dlink_create(&cfg, lcm, &l);
    if (st != DLINK_OK) {
        fprintf(stderr, "drl-link: not started (%s)\n", dlink_status_str(st));
        lcm_destroy(lcm);
        return st == DLINK_ERR_ARG ? 2 : 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal; /* no SA_RESTART: poll returns at once */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    double t0 = io_now();
    int rc = 0;
    while (!stop_flag) {
        if (dlink_poll(l, 10) != DLINK_OK) {
            if (stop_flag)
                break; /* the signal interrupted LCM's wait: not an error */
            fprintf(stderr, "drl-link: LCM error\n");
            rc = 1;
            break;
        }
        if (max_s > 0 && io_now() - t0 >= max_s)
            break;
    }
    dlink_shutdown(l);
    if (!quiet) {
        const dlink_counters_t *c = dlink_counters(l);
        fprintf(stderr,
                "drl-link: tracks %u (malformed %u, lost %u, out of range %u, backwards %u, "
                "ahead %u, stale %u, resync %u), decisions %u, "
                "stops %u, replies %u (missing %u, bad %u), serial opens %u errors %u "
                "tx dropped %u rx garbage %u\n",
                c->tracks, c->tracks_malformed, c->tracks_lost, c->tracks_range,
                c->tracks_backwards, c->tracks_ahead, c->tracks_stale, c->tracks_resync, c->decisions,
                c->stops, c->replies, c->replies_missing, c->replies_bad, c->serial_opens,
                c->serial_errors, c->serial_tx_dropped, c->serial_rx_garbage);
    }
    dlink_destroy(l);
    lcm_destroy(lcm);
    return rc;
}
