/* End to end: the real AVR firmware (simavr build) in drl-avrsim, a policy uploaded with
 * drl-flash over the pseudo-terminal, STATE frames in and actions out, each equal to the host
 * build of the fixed-point evaluator; a cut and a corrupt upload keep the old policy; the
 * watchdog stops the wheels when the states stop. Prints the cycles per decision.
 * With a fifth argument the first policy is a trained .qtab (e.g. a DRL-CA or DRL-Lenient
 * ball-pushing policy) instead of a synthetic one: the robot must then also report its scheme
 * name, and its greedy actions must agree with the float policy's on most states.
 *
 *   e2e_avrsim BIN_DIR FIRMWARE.elf WORK_DIR [NSTATES [POLICY.qtab]]   exit 0 on success */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli/io.h"
#include "export/polgen.h"
#include "export/polx.h"
#include "robot/client.h"
#include "fw/app.h"
#include "fw/qeval.h"
#include "sim/status.h"

static int failures;
#define CHECK(c, ...)                                                                              \
    do {                                                                                           \
        if (!(c)) {                                                                                \
            fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #c);                           \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

static pid_t sim_pid = -1;

static void sleep_ms(int ms)
{
    struct timespec t = {.tv_sec = ms / 1000, .tv_nsec = (long)(ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

/* SIGTERM, SIGKILL if the simulator has not ended 1 s later, and wait for it either way. */
static void stop_sim(void)
{
    if (sim_pid <= 0)
        return;
    kill(sim_pid, SIGTERM);
    int gone = 0;
    for (int i = 0; i < 50 && !gone; i++) {
        gone = waitpid(sim_pid, NULL, WNOHANG) == sim_pid;
        if (!gone)
            sleep_ms(20);
    }
    if (!gone) {
        kill(sim_pid, SIGKILL);
        waitpid(sim_pid, NULL, 0);
    }
    sim_pid = -1;
}

/* SIGINT/SIGTERM (a test runner's timeout): the simulator goes too. stop_sim makes only
 * async-signal-safe calls. */
static void on_signal(int sig)
{
    (void)sig;
    stop_sim();
    _exit(1);
}

/* Starts drl-avrsim with its stdout in log; waits for the "pty" line. */
static int start_sim(const char *bin, const char *elf, const char *log, char *pty, size_t cap)
{
    char exe[1024];
    snprintf(exe, sizeof exe, "%s/drl-avrsim", bin);
    sim_pid = fork();
    if (sim_pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        execl(exe, exe, elf, (char *)NULL);
        _exit(127);
    }
    for (int i = 0; i < 100; i++) {
        sleep_ms(50);
        FILE *f = fopen(log, "r");
        char line[256];
        while (f && fgets(line, sizeof line, f))
            if (sscanf(line, "pty %255s", pty) == 1 && strlen(pty) < cap) {
                fclose(f);
                return 0;
            }
        if (f)
            fclose(f);
    }
    return -1;
}

static int run(const char *bin, const char *pty, const char *pol, const char *extra1,
               const char *extra2)
{
    char exe[1024];
    snprintf(exe, sizeof exe, "%s/drl-flash", bin);
    pid_t p = fork();
    if (p == 0) {
        if (extra1)
            execl(exe, exe, "--port", pty, "--quiet", "--replace-problem", extra1, extra2, pol,
                  (char *)NULL);
        else
            execl(exe, exe, "--port", pty, "--quiet", "--replace-problem", pol, (char *)NULL);
        _exit(127);
    }
    int st;
    waitpid(p, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void make_policy(const char *shape, uint64_t seed, const char *path, qtab_t *q,
                        uint8_t **pol, size_t *len)
{
    if (!strncmp(shape, "file:", 5)) {
        if (qtab_load(shape + 5, q) != RL_OK) {
            fprintf(stderr, "e2e_avrsim: cannot load policy %s\n", shape + 5);
            exit(2);
        }
    } else if (polgen_make(q, shape, seed) != RL_OK) {
        exit(2);
    }
    polx_opts_t o;
    polx_default_opts(&o, q);
    if (polx_build(q, &o, pol, len) != RL_OK || polx_write_file(path, *pol, *len) != RL_OK)
        exit(2);
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: e2e_avrsim BIN_DIR FIRMWARE.elf WORK_DIR [NSTATES]\n");
        return 2;
    }
    const char *bin = argv[1], *elf = argv[2], *work = argv[3];
    long nstates = argc > 4 ? atol(argv[4]) : 200;
    char trained[1100] = "";
    if (argc > 5)
        snprintf(trained, sizeof trained, "file:%s", argv[5]);
    if (access(elf, R_OK) != 0) {
        fprintf(stderr, "e2e_avrsim: no firmware image %s (make firmware)\n", elf);
        return 2;
    }
    char log[1024], pol_a[1024], pol_b[1024], pty[256];
    snprintf(log, sizeof log, "%s/avrsim.log", work);
    snprintf(pol_a, sizeof pol_a, "%s/drl.pol", work);
    snprintf(pol_b, sizeof pol_b, "%s/crl.pol", work);
    qtab_t qa, qb;
    uint8_t *a, *b;
    size_t la, lb;
    make_policy(trained[0] ? trained : "drl-ballpush", 21, pol_a, &qa, &a, &la);
    make_policy("crl-ballpush", 22, pol_b, &qb, &b, &lb);
    atexit(stop_sim);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    if (start_sim(bin, elf, log, pty, sizeof pty) != 0) {
        fprintf(stderr, "e2e_avrsim: drl-avrsim did not start (see %s)\n", log);
        return 1;
    }
    printf("drl-avrsim on %s\n", pty);

    /* 1. upload with drl-flash, verify */
    CHECK(run(bin, pty, pol_a, NULL, NULL) == 0, "drl-flash upload of %s", pol_a);
    robot_client_t l;
    CHECK(robot_client_open(&l, pty) == ROBOT_OK, "open %s", pty);
    l.timeout_ms = 2000;
    proto_info_t info;
    CHECK(robot_client_info(&l, &info) == ROBOT_OK, "info");
    uint32_t crc_a;
    memcpy(&crc_a, a + la - 4, 4);
    CHECK(info.board == PROTO_BOARD_SIMAVR && info.pol_crc == crc_a && info.pol_bytes == la,
          "info board %u crc %08x bytes %u", info.board, (unsigned)info.pol_crc,
          (unsigned)info.pol_bytes);

    if (trained[0])
        CHECK(!strcmp(info.scheme, qa.scheme) && !strcmp(info.problem, qa.problem),
              "robot reports %s/%s, the policy file is %s/%s", info.problem, info.scheme,
              qa.problem, qa.scheme);

    /* 2. states in, actions out, equal to the host evaluator */
    qeval_policy_t p;
    CHECK(qeval_open(&p, FW_ADDR_OF(a), (uint32_t)la) == QEVAL_OK, "open host policy");
    float *s;
    long n = polx_random_states(&qa, nstates, 5, &s);
    static qeval_work_t w;
    long same = 0, float_same = 0;
    unsigned long long cyc_sum = 0, cyc_max = 0;
    for (long i = 0; i < n; i++) {
        uint32_t bits[4];
        memcpy(bits, s + 4 * i, 16);
        qeval_result_t ref;
        qeval_status_t hs = qeval_decide(&p, bits, 4, &w, &ref);
        proto_action_t act;
        int st = robot_client_state(&l, s + 4 * i, 4, &act);
        CHECK(st == ROBOT_OK, "state %ld: link %d", i, st);
        if (st)
            break;
        CHECK(act.status == hs, "state %ld: robot status %d host %d", i, act.status, hs);
        int ok = act.action[0] == ref.action[0] && act.action[1] == ref.action[1] &&
                 act.cmd[0] == ref.cmd[0] && act.cmd[1] == ref.cmd[1] &&
                 act.nfeat_used == w.nfeat_used;
        CHECK(ok, "state %ld: robot %u %u host %u %u", i, act.action[0], act.action[1],
              ref.action[0], ref.action[1]);
        same += ok;
        if (trained[0] && st == ROBOT_OK) {
            /* the float policy's greedy actions at the same state */
            double x[4], q[RL_MAX_ACTIONS];
            int agree = 1;
            for (int d = 0; d < 4; d++)
                x[d] = s[4 * i + d];
            for (int m = 0; m < qa.nagents; m++) {
                qtab_values(&qa, m, x, q);
                int best = 0;
                for (int k = 1; k < qa.agent[m].nactions; k++)
                    best = q[k] > q[best] ? k : best;
                agree &= act.action[m] == best;
            }
            float_same += agree;
        }
        cyc_sum += act.cycles;
        if (act.cycles > cyc_max)
            cyc_max = act.cycles;
    }
    free(s);
    printf("states %ld, robot == host evaluator for %ld; cycles per decision mean %.0f max %llu "
           "(%.2f ms at 14.7456 MHz)\n",
           n, same, n ? (double)cyc_sum / (double)n : 0.0, cyc_max,
           n ? (double)cyc_sum / (double)n / 14745.6 : 0.0);
    if (trained[0]) {
        printf("trained policy %s/%s: robot == float greedy policy on %ld of %ld states\n",
               qa.problem, qa.scheme, float_same, n);
        CHECK(n > 0 && float_same >= 0.9 * (double)n, "float agreement %ld of %ld", float_same, n);
    }

    /* 3. a cut upload and a corrupt upload leave the old policy live */
    robot_client_close(&l);
    CHECK(run(bin, pty, pol_b, "--stop-after", "6000") == 0, "cut upload");
    CHECK(run(bin, pty, pol_b, "--corrupt-at", "9000") != 0, "corrupt upload must fail");
    CHECK(robot_client_open(&l, pty) == ROBOT_OK, "reopen");
    l.timeout_ms = 2000;
    CHECK(robot_client_info(&l, &info) == ROBOT_OK && info.pol_crc == crc_a && info.seq == 1,
          "old policy still live after cut/corrupt uploads: crc %08x seq %u",
          (unsigned)info.pol_crc, (unsigned)info.seq);
    float x[4] = {0.5f, 0.1f, 0.0f, 0.0f};
    proto_action_t act;
    CHECK(robot_client_state(&l, x, 4, &act) == ROBOT_OK && act.status == 0, "still answers states");

    /* 4. greedy mode drives the wheels; silence stops them within 300 ms */
    CHECK(robot_client_mode(&l, PROTO_MODE_GREEDY) == ROBOT_OK, "greedy mode");
    int moved = 0;
    double w_state = 0;
    for (int i = 0; i < 40 && !moved; i++) {
        float xs[4] = {0.1f + 0.02f * (float)i, 0.3f, -0.2f, 0.05f};
        if (robot_client_state(&l, xs, 4, &act) == ROBOT_OK)
            moved = act.wheel[0] != 0 || act.wheel[1] != 0;
        w_state = io_now();
    }
    CHECK(moved, "greedy decisions should move the wheels");
    /* The firmware's clock is simulated time, paced to the wall clock (slower on a busy
     * machine): poll until the wheels stop (5 s of wall time at most) and check in simulated
     * milliseconds that it took the watchdog's 300 ms from the last state, not less. The
     * telemetry's uptime is later than that state by up to the wall time between the two
     * replies (a busy host's delay), which is allowed for. */
    proto_telemetry_t t;
    CHECK(robot_client_telemetry(&l, &t) == ROBOT_OK, "telemetry");
    uint32_t t_moving = t.uptime_ms;
    const unsigned gap_ms = (unsigned)((io_now() - w_state) * 1e3 + 1);
    CHECK(t.wheel[0] != 0 || t.wheel[1] != 0, "wheels still turning right after the last state");
    for (int i = 0; i < 100; i++) {
        sleep_ms(50);
        if (robot_client_telemetry(&l, &t) == ROBOT_OK && t.wheel[0] == 0 && t.wheel[1] == 0)
            break;
    }
    CHECK(t.wheel[0] == 0 && t.wheel[1] == 0 && t.wheels_stopped_by_watchdog == 1 &&
              t.watchdog_trips >= 1 && t.uptime_ms - t_moving + gap_ms >= APP_WATCHDOG_MS - 10,
          "watchdog: wheels %d %d stopped %u trips %u after %u ms (+ up to %u ms)", t.wheel[0],
          t.wheel[1], t.wheels_stopped_by_watchdog, t.watchdog_trips,
          (unsigned)(t.uptime_ms - t_moving), gap_ms);
    printf("telemetry: decisions %u, rx frames %u crc errors %u garbage %u\n",
           (unsigned)t.decisions, t.rx.frames, t.rx.crc, t.rx.garbage);
    robot_client_close(&l);
    stop_sim();
    /* the simulator printed the wheel commands, the last one a stop */
    FILE *f = fopen(log, "r");
    char line[256], last[256] = "";
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "wheels ", 7))
            snprintf(last, sizeof last, "%s", line);
    if (f)
        fclose(f);
    CHECK(!strncmp(last, "wheels 0 0", 10), "last wheel command in the log: %s", last);

    free(a);
    free(b);
    qtab_free(&qa);
    qtab_free(&qb);
    printf("%s\n", failures ? "E2E FAILED" : "E2E OK");
    return failures ? 1 : 0;
}
