/* A flood of stop commands at the real AVR firmware in drl-avrsim, as drl-link once sent them
 * (one "[s]" per bad track, thousands a second): the robot must answer "[?]" (asked every
 * 100 ms) within 1 s after the flood, and the simulation must not stall on its own output. drl-avrsim's standard
 * output goes into a pipe this program does not read until the end (a reader that lags behind,
 * as a busy drl-field can): the firmware repeats "[=0,0]" on its wheel link for every stop, and
 * a line printed for each of them filled the pipe and blocked the simulation (deaf for as long
 * as the reader lagged). And the bytes the flood left queued in front of the 115200-baud UART
 * model (the pty's buffer, about 19 KB, and drl-avrsim's own 4 KB) took 2 s to reach the
 * firmware, every later frame waiting behind them.
 *
 *   flood_avrsim BIN_DIR FIRMWARE.elf WORK_DIR [STOPS [BOUND_S]]   exit 0 on success
 * BOUND_S (default 1) is the answer's bound: the sanitizer tree gives more. */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli/io.h"

static pid_t sim_pid = -1;

/* SIGTERM, SIGKILL if the simulator has not ended 1 s later, and wait for it either way. */
static void stop_sim(void)
{
    pid_t p = sim_pid;
    sim_pid = -1;
    io_reap_child(p, 1000);
}

static void on_signal(int sig)
{
    (void)sig;
    stop_sim();
    _exit(1);
}

/* Sends "[?]" every 100 ms (as drl-link sends a frame every decision) until the version reply
 * comes, up to timeout_s; the time of the reply in s after the first "[?]", or -1. */
static double ask(int fd, double timeout_s)
{
    char got[256];
    size_t n = 0;
    double t0 = io_now(), next = t0;
    while (io_now() - t0 < timeout_s) {
        if (io_now() >= next) {
            if (write(fd, "[?]", 3) < 0 && errno != EAGAIN)
                return -1;
            next += 0.1;
        }
        struct pollfd p = {.fd = fd, .events = POLLIN};
        if (poll(&p, 1, 10) <= 0)
            continue;
        ssize_t k = read(fd, got + n, sizeof got - 1 - n);
        if (k <= 0)
            continue;
        n += (size_t)k;
        got[n] = '\0';
        if (strstr(got, "<drl-fw"))
            return io_now() - t0;
        if (n > sizeof got / 2) { /* keep the tail */
            memmove(got, got + n - 16, 16);
            n = 16;
        }
    }
    return -1;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: flood_avrsim BIN_DIR FIRMWARE.elf WORK_DIR [STOPS]\n");
        return 2;
    }
    const char *bin = argv[1], *elf = argv[2], *work = argv[3];
    long stops = argc > 4 ? strtol(argv[4], NULL, 10) : 15000;
    double bound = argc > 5 ? strtod(argv[5], NULL) : 1.0;
    if (stops < 1 || !(bound > 0 && bound < 60)) {
        fprintf(stderr, "flood_avrsim: STOPS must be >= 1 and BOUND_S in (0, 60)\n");
        return 2;
    }
    mkdir(work, 0755);
    char sim[512], link[512], errf[512];
    snprintf(sim, sizeof sim, "%s/drl-avrsim", bin);
    snprintf(link, sizeof link, "%s/robot", work);
    snprintf(errf, sizeof errf, "%s/sim.err", work);
    unlink(link);
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);
    int out[2];
    if (pipe(out)) {
        perror("pipe");
        return 1;
    }
    sim_pid = fork();
    if (sim_pid == 0) {
        int e = open(errf, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(out[1], 1);
        dup2(e, 2);
        close(out[0]);
        execl(sim, sim, "--link", link, elf, (char *)NULL);
        perror(sim);
        _exit(127);
    }
    close(out[1]);
    int fd = -1;
    for (int i = 0; i < 600 && fd < 0; i++) { /* up to 30 s on a loaded machine */
        fd = open(link, O_RDWR | O_NOCTTY | O_NONBLOCK);
        if (fd < 0)
            io_sleep_us(50000);
    }
    int rc = 1;
    if (fd < 0) {
        fprintf(stderr, "FAIL: drl-avrsim made no link %s\n", link);
        goto done;
    }
    /* the line is raw already: drl-avrsim holds the pty's slave open with raw settings */
    double before = ask(fd, 10);
    if (before < 0) {
        fprintf(stderr, "FAIL: no answer to [?] before the flood\n");
        goto done;
    }
    /* the flood: as fast as the line takes it */
    double t0 = io_now();
    for (long i = 0; i < stops;) {
        ssize_t k = write(fd, "[s]", 3);
        if (k == 3)
            i++;
        else if (k < 0 && errno == EAGAIN)
            io_sleep_us(1000);
        else if (k < 0) {
            perror("flood write");
            goto done;
        }
        if (io_now() - t0 > 60) {
            fprintf(stderr, "FAIL: the line took only %ld stops in 60 s\n", i);
            goto done;
        }
    }
    double t1 = io_now();
    double after = ask(fd, 5 * bound);
    printf("%ld stops in %.2f s; [?] answered %.1f ms before, %.1f ms after the flood%s\n", stops,
           t1 - t0, before * 1e3, after * 1e3, after < 0 ? " (no answer)" : "");
    rc = after >= 0 && after <= bound ? 0 : 1;
    if (rc)
        fprintf(stderr, "FAIL: the robot answered %s after the flood (at most %g s)\n",
                after < 0 ? "nothing" : "too late", bound);
done:
    if (fd >= 0)
        close(fd);
    stop_sim();
    /* what the simulator printed: one wheel line per change, not one per stop */
    char buf[65536];
    size_t n = 0;
    ssize_t k;
    fcntl(out[0], F_SETFL, O_NONBLOCK);
    while (n < sizeof buf - 1 && (k = read(out[0], buf + n, sizeof buf - 1 - n)) > 0)
        n += (size_t)k;
    buf[n] = '\0';
    int wheel_lines = 0;
    for (char *p = buf; (p = strstr(p, "wheels ")); p++)
        wheel_lines++;
    printf("wheel lines printed: %d\n", wheel_lines);
    if (rc == 0 && wheel_lines > 3) {
        fprintf(stderr, "FAIL: %d wheel lines for a stopped robot's repeated stops\n", wheel_lines);
        rc = 1;
    }
    close(out[0]);
    return rc;
}
