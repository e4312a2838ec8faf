/* drl-field: the simulated field of the hardware-in-the-loop run. A Box2D ball-pushing world
 * (sim/ballpush.h) whose robot is driven by the wheel commands the firmware prints
 * ("wheels L R ..." lines from drl-robot-emu or drl-avrsim on stdout, read here from --wheels),
 * seen by the synthetic overhead camera (sim/camera.h): every frame is published as
 * drl.image_t (DRL_IMAGE) and its ground truth as drl.sim_pose_t (DRL_SIM_POSE).
 *
 * Time: real time. The firmware (its 300 ms watchdog, 50 ms frame timeouts, the emulator's
 * monotonic clock), drl-track and drl-link (100 ms staleness) all run on the wall clock and
 * have no way to follow a simulated one, so lockstep would mean changing all of them; instead
 * the field advances one camera period (1/fps of simulated time) per 1/fps of wall time and
 * reports late frames. Physics sub-steps stay at <= 10 ms.
 *
 * Protocol: for each start pose (start_poses.h) and trial, the robot is put at the pose and
 * kept out of the camera's view for --hide-s (so the link sees it lost, stops it and forgets
 * its v_w, as when an operator puts the robot down), then shown, and the trial runs until a
 * goal, the ball or robot leaving the field, or --trial-s of simulated time. One CSV line per
 * trial goes to --results. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "cli/cli.h"
#include "cli/io.h"
#include "drl_image_t.h"
#include "drl_sim_pose_t.h"
#include "field_jpeg.h"
#include "link/policy.h"
#include "sim/rng.h"
#include "sim/status.h"
#include "sim/ballpush.h"
#include "sim/camera.h"
#include "start_poses.h"
#include "drl_channels.h"

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig) { (void)sig; stop_flag = 1; }

typedef struct {
    const char *url, *image_channel, *pose_channel, *wheels_path, *results_path, *tag;
    const char *policy_path;
    double units_per_mps, trial_s, hide_s, fps, max_wall_s;
    int trials, jpeg_q, noise, quiet;
    uint64_t seed;
    int poses[HIL_NPOSES], nposes;
} opts_t;

static void usage(FILE *f)
{
    fprintf(f,
"usage: drl-field [options]\n"
"Simulated ball-pushing field for the hardware-in-the-loop run: Box2D world driven by the\n"
"firmware's wheel commands, rendered by the synthetic camera, in real time.\n"
"  --lcm URL            LCM provider (default: LCM's default URL)\n"
"  --image-channel C    drl.image_t channel (DRL_IMAGE)\n"
"  --pose-channel C     drl.sim_pose_t channel (DRL_SIM_POSE)\n"
"  --wheels FILE        where the firmware's \"wheels L R\" lines come from (default -: stdin)\n"
"  --units-per-mps U    MiaBot wheel units per m/s (default 500, as the firmware uses)\n"
"  --poses LIST         start poses, e.g. 0-6 (default) or 0,3,5 (see host/hil/start_poses.h)\n"
"  --trials N           trials per start pose (default 10)\n"
"  --trial-s S          simulated seconds before a trial counts as failed (default 60)\n"
"  --hide-s S           robot out of view between trials (default 0.5)\n"
"  --fps F              camera frames per simulated second (default 30)\n"
"  --jpeg Q             JPEG quality of the frames (default 90; 0: raw BGR)\n"
"  --no-noise           no actuation noise (default: the preset's)\n"
"  --seed S             seed of the actuation noise and camera noise (default 1)\n"
"  --tag NAME           run label in drl.sim_pose_t and the results (default run)\n"
"  --results FILE.csv   one line per trial: tag,trial,pose,outcome,goal,goal_y,t_s,steps\n"
"  --max-wall-s S       give up after S wall seconds (default 0: no limit)\n"
"  --policy FILE        no camera, no firmware: run the same trials with this .qtab/.pol\n"
"                       evaluated in process on the simulator's own noisy observation, at\n"
"                       the preset's 0.2 s control period, as fast as possible (the\n"
"                       simulator-only baseline of the same start poses); --lcm, the\n"
"                       channels, --wheels, --units-per-mps, --fps, --jpeg, --hide-s and\n"
"                       --max-wall-s do not apply to it and are refused\n"
"  --quiet              no per-trial lines on stderr\n"
"  -h, --help           this text\n");
}

/* "0-6", "0,3,5", "1-2,5": every pose in 0..HIL_NPOSES-1, a range ascending, at most
 * HIL_NPOSES poses in all; digits only (no sign, no blanks). */
static int parse_poses(const char *s, opts_t *o)
{
    o->nposes = 0;
    while (*s) {
        char *end;
        if (*s < '0' || *s > '9')
            return -1;
        long a = strtol(s, &end, 10), b = a;
        if (*end == '-') {
            s = end + 1;
            if (*s < '0' || *s > '9')
                return -1;
            b = strtol(s, &end, 10);
        }
        if (a < 0 || b >= HIL_NPOSES || b < a)
            return -1;
        for (long i = a; i <= b; i++) {
            if (o->nposes >= HIL_NPOSES)
                return -1;
            o->poses[o->nposes++] = (int)i;
        }
        s = end;
        if (*s == ',' && s[1])
            s++;
        else if (*s)
            return -1;
    }
    return o->nposes > 0 ? 0 : -1;
}

static int parse_args(int argc, char **argv, opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->image_channel = DRL_CHANNEL_IMAGE;
    o->pose_channel = DRL_CHANNEL_SIM_POSE;
    o->wheels_path = "-";
    o->tag = "run";
    o->units_per_mps = 500.0;
    o->trial_s = 60.0;
    o->hide_s = 0.5;
    o->fps = 30.0;
    o->trials = 10;
    o->jpeg_q = 90;
    o->noise = 1;
    o->seed = 1;
    parse_poses("0-6", o);
    static const struct option opts[] = {
        {"help", no_argument, 0, 'h'},           {"no-noise", no_argument, 0, 'N'},
        {"quiet", no_argument, 0, 'q'},          {"lcm", required_argument, 0, 'L'},
        {"image-channel", required_argument, 0, 'I'}, {"pose-channel", required_argument, 0, 'C'},
        {"wheels", required_argument, 0, 'W'},   {"results", required_argument, 0, 'R'},
        {"tag", required_argument, 0, 'g'},      {"policy", required_argument, 0, 'P'},
        {"units-per-mps", required_argument, 0, 'u'}, {"trial-s", required_argument, 0, 't'},
        {"hide-s", required_argument, 0, 'H'},   {"fps", required_argument, 0, 'f'},
        {"max-wall-s", required_argument, 0, 'x'}, {"trials", required_argument, 0, 'n'},
        {"jpeg", required_argument, 0, 'j'},     {"seed", required_argument, 0, 's'},
        {"poses", required_argument, 0, 'p'},    {0, 0, 0, 0}};
    const char *me = "drl-field";
    /* The last option given that only the camera-and-firmware run uses (refused with
     * --policy, not ignored). */
    const char *live_only = NULL;
    int c, index;
    while ((c = cli_getopt_fn(me, usage, argc, argv, opts, &index)) != -1) {
        int bad = 0;
        if (strchr("LICWuHfxj", c))
            live_only = opts[index].name;
        switch (c) {
        case 'N': o->noise = 0; break;
        case 'q': o->quiet = 1; break;
        case 'L': o->url = optarg; break;
        case 'I': o->image_channel = optarg; break;
        case 'C': o->pose_channel = optarg; break;
        case 'W': o->wheels_path = optarg; break;
        case 'R': o->results_path = optarg; break;
        case 'g': o->tag = optarg; break;
        case 'P': o->policy_path = optarg; break;
        case 'u': bad = cli_double(me, "--units-per-mps", optarg, 1e-3, 1e6, &o->units_per_mps); break;
        case 't': bad = cli_double(me, "--trial-s", optarg, 1e-3, 86400, &o->trial_s); break;
        case 'H': bad = cli_double(me, "--hide-s", optarg, 0, 3600, &o->hide_s); break;
        case 'f': bad = cli_double(me, "--fps", optarg, 5, 200, &o->fps); break;
        case 'x': bad = cli_double(me, "--max-wall-s", optarg, 0, 1e9, &o->max_wall_s); break;
        case 'n': bad = cli_int(me, "--trials", optarg, 1, 1000000, &o->trials); break;
        case 'j': bad = cli_int(me, "--jpeg", optarg, 0, 100, &o->jpeg_q); break;
        case 's': bad = cli_u64(me, "--seed", optarg, &o->seed); break;
        case 'p':
            if (parse_poses(optarg, o) != 0) {
                fprintf(stderr, "drl-field: --poses \"%s\": not a list of poses 0..%d "
                        "(e.g. 0-6 or 0,3,5; a range ascending, at most %d poses)\n",
                        optarg, HIL_NPOSES - 1, HIL_NPOSES);
                bad = 1;
            }
            break;
        }
        if (bad)
            return -1;
    }
    if (optind < argc) {
        fprintf(stderr, "drl-field: unexpected argument \"%s\"; see --help\n", argv[optind]);
        return -1;
    }
    if (o->policy_path && live_only) {
        fprintf(stderr, "drl-field: --%s does not apply with --policy (no camera, no firmware, "
                "no LCM: the trials run in process as fast as possible)\n", live_only);
        return -1;
    }
    const char *ins[] = {o->policy_path, strcmp(o->wheels_path, "-") ? o->wheels_path : NULL};
    for (int k = 0; k < 2 && o->results_path; k++)
        if (ins[k] && (!strcmp(ins[k], o->results_path) || io_same_file(ins[k], o->results_path))) {
            fprintf(stderr, "drl-field: --results %s is the input %s %s; refusing to overwrite it\n",
                    o->results_path, k ? "--wheels" : "--policy", ins[k]);
            return -1;
        }
    return 0;
}

/* ---- the firmware's wheel lines ---- */

typedef struct {
    int fd;
    char buf[4096];
    size_t len;
    int16_t left, right;
    long lines;
} wheels_in_t;

static void wheels_poll(wheels_in_t *w)
{
    if (w->fd < 0)
        return;
    for (;;) {
        ssize_t k = read(w->fd, w->buf + w->len, sizeof w->buf - 1 - w->len);
        if (k <= 0) {
            if (k == 0) { /* the firmware ended: its wheels are dead */
                close(w->fd);
                w->fd = -1;
                w->left = w->right = 0;
            }
            return;
        }
        w->len += (size_t)k;
        w->buf[w->len] = '\0';
        char *line = w->buf, *nl;
        while ((nl = strchr(line, '\n'))) {
            *nl = '\0';
            int l, r;
            if (sscanf(line, "wheels %d %d", &l, &r) == 2) {
                w->left = (int16_t)l;
                w->right = (int16_t)r;
                w->lines++;
            }
            line = nl + 1;
        }
        w->len = strlen(line);
        memmove(w->buf, line, w->len);
        if (w->len >= sizeof w->buf - 1)
            w->len = 0; /* a line that long is not ours */
    }
}

/* ---- the loop ---- */

typedef struct {
    opts_t o;
    lcm_t *lcm;
    ballpush_t *bp;
    camera_t *cam;
    uint8_t *img;
    size_t stride;
    wheels_in_t wheels;
    uint64_t frame;
    double t0;
    long late;
} field_t;

/* Renders, publishes the frame and its truth, then waits for the frame's wall time. */
static void emit(field_t *f, int robot_present, int trial, int pose, int phase, double t_trial)
{
    field_pose_t r;
    field_point_t b;
    ballpush_get_poses(f->bp, &r, &b);
    camera_scene_t sc = {.robot = r, .ball = b, .robot_present = robot_present, .ball_present = 1};
    const camera_config_t *cc = camera_config(f->cam);
    camera_render(f->cam, &sc, f->frame, f->img, f->stride);
    int64_t utime = (int64_t)llround((double)f->frame * 1e6 / f->o.fps);
    drl_image_t im;
    memset(&im, 0, sizeof im);
    im.utime = utime;
    im.seq = (int32_t)f->frame;
    im.width = (int16_t)cc->width;
    im.height = (int16_t)cc->height;
    const uint8_t *jp;
    size_t jlen;
    if (f->o.jpeg_q > 0 &&
        field_jpeg_encode(f->img, cc->width, cc->height, f->stride, f->o.jpeg_q, &jp, &jlen) == 0) {
        im.pixelformat = DRL_IMAGE_T_FORMAT_JPEG;
        im.row_stride = 0;
        im.size = (int32_t)jlen;
        im.data = (uint8_t *)jp;
    } else {
        im.pixelformat = DRL_IMAGE_T_FORMAT_BGR8;
        im.row_stride = (int32_t)f->stride;
        im.size = (int32_t)(f->stride * (size_t)cc->height);
        im.data = f->img;
    }
    drl_image_t_publish(f->lcm, f->o.image_channel, &im);
    drl_sim_pose_t sp = {.utime = utime, .frame_seq = (int32_t)f->frame, .tag = (char *)f->o.tag,
                         .trial = trial, .start_pose = pose, .phase = (int8_t)phase,
                         .t_trial = t_trial, .robot_x = r.x, .robot_y = r.y,
                         .robot_theta = r.theta, .ball_x = b.x, .ball_y = b.y,
                         .wheel_cmd = {f->wheels.left, f->wheels.right}};
    ballpush_wheel_speeds(f->bp, &sp.wheel_speed[0], &sp.wheel_speed[1]);
    drl_sim_pose_t_publish(f->lcm, f->o.pose_channel, &sp);
    lcm_handle_timeout(f->lcm, 0); /* nothing is subscribed; keeps the provider's queue empty */
    f->frame++;
    double due = f->t0 + (double)f->frame / f->o.fps, now = io_now();
    if (now > due + 0.5 / f->o.fps)
        f->late++;
    while (!stop_flag && (now = io_now()) < due) {
        double d = due - now;
        struct timespec ts = {(time_t)d, (long)((d - floor(d)) * 1e9)};
        nanosleep(&ts, NULL);
    }
    wheels_poll(&f->wheels);
}

static int wall_over(const field_t *f)
{
    return f->o.max_wall_s > 0 && io_now() - f->t0 > f->o.max_wall_s;
}

static const char *outcome_name(int terminal, int goal)
{
    return goal ? "goal" : terminal ? "out" : "timeout";
}

/* The same protocol without camera, tracker, link and firmware: the policy acts on the
 * simulator's observation every control period. */
static int run_direct(const opts_t *o)
{
    struct sigaction sa; /* first: a signal at any time ends the run with its message */
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    dlink_policy_t pol;
    if (dlink_policy_load(&pol, o->policy_path) != 0)
        return 1;
    ballpush_preset_t p = ballpush_default_preset();
    p.noise = o->noise;
    int max_steps = (int)ceil(o->trial_s / p.control_period);
    p.max_steps = max_steps + 10;
    ballpush_t *bp;
    if (ballpush_create(&p, &bp) != RL_OK) {
        fprintf(stderr, "drl-field: cannot create the simulator\n");
        dlink_policy_free(&pol);
        return 1;
    }
    /* The results appear whole at the end (a temporary file renamed over the path), so an
     * interrupted or failed run leaves an existing file as it was. */
    io_atomic_t resf;
    FILE *res = NULL;
    if (o->results_path) {
        if (io_atomic_open(&resf, o->results_path) != 0) {
            fprintf(stderr, "drl-field: cannot write %s: %s\n", o->results_path, strerror(errno));
            ballpush_destroy(bp);
            dlink_policy_free(&pol);
            return 1;
        }
        res = resf.f;
        fprintf(res, "tag,trial,pose,outcome,goal,goal_y,t_s,steps\n");
    }
    int ntrials = 0, ngoals = 0;
    for (int pi = 0; pi < o->nposes && !stop_flag; pi++) {
        for (int k = 0; k < o->trials && !stop_flag; k++) {
            int pose = o->poses[pi], trial = pi * o->trials + k;
            field_pose_t r;
            field_point_t b;
            hil_start_pose(&p, pose, &r, &b);
            ballpush_set_poses(bp, &r, &b);
            rl_rng_t rng;
            rl_rng_seed(&rng, rl_rng_derive(o->seed, (uint64_t)trial));
            env_step_t out;
            memset(&out, 0, sizeof out);
            int n = 0;
            while (!out.terminal && n < max_steps) {
                double x[BALLPUSH_NSTATE], cmd[BALLPUSH_NCMD];
                int act[DLINK_MAX_AGENTS];
                ballpush_observe(bp, x);
                if (dlink_policy_decide(&pol, x, act, cmd) != 0)
                    cmd[0] = cmd[1] = 0.0;
                ballpush_step(bp, cmd, &rng, &out);
                n++;
            }
            ntrials++;
            ngoals += out.goal;
            if (res)
                fprintf(res, "%s,%d,%d,%s,%d,%.4f,%.3f,%d\n", o->tag, trial, pose,
                        outcome_name(out.terminal, out.goal), out.goal,
                        out.goal ? ballpush_last_goal_y(bp) : 0.0, n * p.control_period, n);
        }
    }
    int rc = 0;
    if (stop_flag) {
        fprintf(stderr, "drl-field: %s (simulator only, %s): interrupted after %d trials "
                "(%d goals)%s\n", o->tag, o->policy_path, ntrials, ngoals,
                res ? "; no results written" : "");
        if (res)
            io_atomic_abort(&resf);
        rc = 1;
    } else {
        if (!o->quiet)
            fprintf(stderr, "drl-field: %s (simulator only, %s): %d/%d goals\n", o->tag,
                    o->policy_path, ngoals, ntrials);
        if (res && io_atomic_commit(&resf) != 0) {
            fprintf(stderr, "drl-field: writing %s failed: %s\n", o->results_path, strerror(errno));
            rc = 1;
        }
    }
    ballpush_destroy(bp);
    dlink_policy_free(&pol);
    return rc;
}

int main(int argc, char **argv)
{
    io_init("drl-field");
    field_t f;
    memset(&f, 0, sizeof f);
    if (parse_args(argc, argv, &f.o) != 0)
        return 2;
    const opts_t *o = &f.o;
    if (o->policy_path)
        return run_direct(o);
    f.wheels.fd = strcmp(o->wheels_path, "-") ? open(o->wheels_path, O_RDONLY | O_NONBLOCK) : 0;
    if (f.wheels.fd < 0) {
        fprintf(stderr, "drl-field: cannot open %s: %s\n", o->wheels_path, strerror(errno));
        return 1;
    }
    fcntl(f.wheels.fd, F_SETFL, fcntl(f.wheels.fd, F_GETFL) | O_NONBLOCK);
    ballpush_preset_t p = ballpush_default_preset();
    p.control_period = 1.0 / o->fps;
    p.substeps = (int)ceil(p.control_period / 0.01 - 1e-9);
    p.max_steps = (int)ceil(o->trial_s * o->fps) + 10; /* the trial limit below ends it first */
    p.noise = o->noise;
    if (ballpush_create(&p, &f.bp) != RL_OK) {
        fprintf(stderr, "drl-field: cannot create the simulator\n");
        return 1;
    }
    camera_config_t cc = camera_default_config();
    cc.seed = o->seed;
    if (camera_create(&cc, &f.cam) != CAMERA_OK) {
        fprintf(stderr, "drl-field: cannot create the camera\n");
        return 1;
    }
    f.stride = (size_t)cc.width * 3;
    f.img = malloc(f.stride * (size_t)cc.height);
    f.lcm = lcm_create(o->url);
    if (!f.img || !f.lcm) {
        fprintf(stderr, "drl-field: cannot create LCM on \"%s\"\n", o->url ? o->url : "(default)");
        return 1;
    }
    FILE *res = NULL;
    if (o->results_path) {
        res = fopen(o->results_path, "w");
        if (!res) {
            fprintf(stderr, "drl-field: cannot write %s: %s\n", o->results_path, strerror(errno));
            return 1;
        }
        fprintf(res, "tag,trial,pose,outcome,goal,goal_y,t_s,steps\n");
        fflush(res);
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    const int hide_frames = (int)ceil(o->hide_s * o->fps);
    const int max_frames = (int)ceil(o->trial_s * o->fps);
    int ntrials = 0, ngoals = 0;
    f.t0 = io_now();
    for (int pi = 0; pi < o->nposes && !stop_flag && !wall_over(&f); pi++) {
        for (int k = 0; k < o->trials && !stop_flag && !wall_over(&f); k++) {
            int pose = o->poses[pi], trial = pi * o->trials + k;
            field_pose_t r;
            field_point_t b;
            hil_start_pose(&p, pose, &r, &b);
            if (ballpush_set_poses(f.bp, &r, &b) != RL_OK) {
                fprintf(stderr, "drl-field: start pose %d is not valid\n", pose);
                return 1;
            }
            rl_rng_t rng;
            rl_rng_seed(&rng, rl_rng_derive(o->seed, (uint64_t)trial));
            for (int h = 0; h < hide_frames && !stop_flag; h++)
                emit(&f, 0, trial, pose, DRL_SIM_POSE_T_PHASE_HIDDEN, 0.0);
            f.wheels.left = f.wheels.right = 0; /* what the firmware said while hidden is past */
            wheels_poll(&f.wheels);
            int phase = DRL_SIM_POSE_T_PHASE_RUNNING, n = 0;
            emit(&f, 1, trial, pose, phase, 0.0);
            while (phase == DRL_SIM_POSE_T_PHASE_RUNNING && !stop_flag) {
                env_step_t out;
                ballpush_step_wheels(f.bp, f.wheels.left / o->units_per_mps,
                                     f.wheels.right / o->units_per_mps, &rng, &out);
                n++;
                if (out.terminal)
                    phase = out.goal ? DRL_SIM_POSE_T_PHASE_GOAL : DRL_SIM_POSE_T_PHASE_OUT;
                else if (n >= max_frames)
                    phase = DRL_SIM_POSE_T_PHASE_TIMEOUT;
                emit(&f, 1, trial, pose, phase, n / o->fps);
            }
            if (stop_flag)
                break;
            int goal = phase == DRL_SIM_POSE_T_PHASE_GOAL;
            const char *name = goal ? "goal" : phase == DRL_SIM_POSE_T_PHASE_OUT ? "out" : "timeout";
            ntrials++;
            ngoals += goal;
            if (res) {
                fprintf(res, "%s,%d,%d,%s,%d,%.4f,%.3f,%d\n", o->tag, trial, pose, name, goal,
                        goal ? ballpush_last_goal_y(f.bp) : 0.0, n / o->fps, n);
                fflush(res);
            }
            if (!o->quiet)
                fprintf(stderr, "drl-field: %s trial %d pose %d: %s after %.1f s (%d/%d goals)\n",
                        o->tag, trial, pose, name, n / o->fps, ngoals, ntrials);
        }
    }
    /* Leave the robot out of view so the link stops it. */
    for (int h = 0; h < 3; h++)
        emit(&f, 0, -1, -1, DRL_SIM_POSE_T_PHASE_HIDDEN, 0.0);
    if (!o->quiet) {
        /* late: frames published more than half a period after their place in the wall-clock
         * schedule; once the field has fallen behind it stays behind, so the pace says more */
        double sim_s = (double)f.frame / o->fps, wall_s = io_now() - f.t0;
        fprintf(stderr, "drl-field: %s: %d/%d goals, %lu frames (%ld late), %ld wheel lines, "
                "%.2f s simulated in %.2f s of wall time (%.2f of real time)%s\n",
                o->tag, ngoals, ntrials, (unsigned long)f.frame, f.late, f.wheels.lines, sim_s,
                wall_s, wall_s > 0 ? sim_s / wall_s : 0.0,
                stop_flag ? " (interrupted)" : wall_over(&f) ? " (wall-time limit)" : "");
    }
    int rc = stop_flag ? 1 : 0;
    if (res && io_close(res) != 0) {
        fprintf(stderr, "drl-field: writing %s failed: %s\n", o->results_path, strerror(errno));
        rc = 1;
    }
    lcm_destroy(f.lcm);
    camera_destroy(f.cam);
    ballpush_destroy(f.bp);
    free(f.img);
    return rc;
}
