/* drl-link: the camera tracker's poses to the robot's serial line (see link/link.h). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "link/link.h"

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
"  --units-per-mps U    MiaBot wheel units per m/s for [=l,r] (default 500, as public\n"
"                       drivers use; the manual's unit of 50 encoder pulses/s gives ~500)\n"
"  --wheel-max N        clamp of each wheel command (default 2000)\n"
"Timing and safety:\n"
"  --period S           decision period (default 0.2 s, the paper's; 0 = every frame)\n"
"  --stale S            stop the robot when no frame with robot and ball came for S\n"
"                       (default 0.1)\n"
"  --reply-timeout S    onboard: a STATE reply later than this is counted missing (0.1)\n"
"  --field-margin M     a pose further than M outside the field is out of range (0.1)\n"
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

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end)
        return -1;
    *out = v;
    return 0;
}

int main(int argc, char **argv)
{
    dlink_config_t cfg = dlink_default_config();
    const char *url = NULL;
    double max_s = 0.0;
    int quiet = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        double d;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--quiet")) {
            quiet = 1;
            continue;
        }
        if (!v) {
            fprintf(stderr, "drl-link: %s needs a value (or is unknown); see --help\n", a);
            return 2;
        }
        i++;
        if (!strcmp(a, "--port"))
            cfg.port = v;
        else if (!strcmp(a, "--policy"))
            cfg.policy_path = v;
        else if (!strcmp(a, "--lcm"))
            url = v;
        else if (!strcmp(a, "--track-channel"))
            cfg.track_channel = v;
        else if (!strcmp(a, "--state-channel"))
            cfg.state_channel = v;
        else if (!strcmp(a, "--cmd-channel"))
            cfg.cmd_channel = v;
        else if (!strcmp(a, "--mode")) {
            if (!strcmp(v, "onboard"))
                cfg.mode = DLINK_MODE_ONBOARD;
            else if (!strcmp(v, "host"))
                cfg.mode = DLINK_MODE_HOST;
            else {
                fprintf(stderr, "drl-link: --mode must be onboard or host, not \"%s\"\n", v);
                return 2;
            }
        } else if (parse_double(v, &d) != 0) {
            fprintf(stderr, "drl-link: %s: \"%s\" is not a number (or %s is unknown)\n", a, v, a);
            return 2;
        } else if (!strcmp(a, "--baud"))
            cfg.baud = (int)d;
        else if (!strcmp(a, "--units-per-mps"))
            cfg.units_per_mps = d;
        else if (!strcmp(a, "--wheel-max"))
            cfg.wheel_max = (int)d;
        else if (!strcmp(a, "--period"))
            cfg.period_s = d;
        else if (!strcmp(a, "--stale"))
            cfg.stale_s = d;
        else if (!strcmp(a, "--reply-timeout"))
            cfg.reply_timeout_s = d;
        else if (!strcmp(a, "--field-margin"))
            cfg.field_margin_m = d;
        else if (!strcmp(a, "--max-seconds"))
            max_s = d;
        else {
            fprintf(stderr, "drl-link: unknown option %s; see --help\n", a);
            return 2;
        }
    }
    if (!cfg.port) {
        fprintf(stderr, "drl-link: --port DEV is required; see --help\n");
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
        lcm_destroy(lcm);
        return st == DLINK_ERR_ARG ? 2 : 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal; /* no SA_RESTART: poll returns at once */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = 0;
    while (!stop_flag) {
        if (dlink_poll(l, 10) != DLINK_OK) {
            if (stop_flag)
                break; /* the signal interrupted LCM's wait: not an error */
            fprintf(stderr, "drl-link: LCM error\n");
            rc = 1;
            break;
        }
        if (max_s > 0) {
            clock_gettime(CLOCK_MONOTONIC, &t1);
            if ((double)(t1.tv_sec - t0.tv_sec) + (t1.tv_nsec - t0.tv_nsec) * 1e-9 >= max_s)
                break;
        }
    }
    dlink_shutdown(l);
    if (!quiet) {
        const dlink_counters_t *c = dlink_counters(l);
        fprintf(stderr,
                "drl-link: tracks %u (malformed %u, lost %u, out of range %u), decisions %u, "
                "stops %u, replies %u (missing %u, bad %u), serial opens %u errors %u "
                "tx dropped %u rx garbage %u\n",
                c->tracks, c->tracks_malformed, c->tracks_lost, c->tracks_range, c->decisions,
                c->stops, c->replies, c->replies_missing, c->replies_bad, c->serial_opens,
                c->serial_errors, c->serial_tx_dropped, c->serial_rx_garbage);
    }
    dlink_destroy(l);
    lcm_destroy(lcm);
    return rc;
}
