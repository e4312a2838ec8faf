/* drl-robot-emu: the robot firmware on the host. Creates a pseudo-terminal, prints its name
 * ("pty /dev/pts/N"), and runs the same application as the robot: bracket commands, binary
 * frames, policy uploads into an emulated flash (optionally a file), wheel commands printed. */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/io.h"
#include "board_host.h"
#include "pty.h"
#include "fw/app.h"
#include "fw/hal.h"

static volatile sig_atomic_t stop;
static void on_signal(int sig) { (void)sig; stop = 1; }
static app_t app;

static void usage(FILE *f)
{
    fprintf(f, "usage: drl-robot-emu [--flash FILE] [--link PATH] [--quiet]\n"
               "The robot firmware on this host, on a new pseudo-terminal (\"pty /dev/pts/N\").\n"
               "  --flash FILE  keep the policy slots in FILE across runs\n"
               "  --link PATH   also make PATH a symbolic link to the pty\n"
               "  --quiet       do not print wheel commands\n"
               "  -h, --help    this text\n");
}

int main(int argc, char **argv)
{
    io_init("drl-robot-emu");
    const char *flash = NULL, *link = NULL;
    int quiet = 0;
    static const struct option opts[] = {{"help", no_argument, 0, 'h'},
                                         {"flash", required_argument, 0, 'f'},
                                         {"link", required_argument, 0, 'l'},
                                         {"quiet", no_argument, 0, 'q'},
                                         {0, 0, 0, 0}};
    int c;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'h': usage(stdout); return 0;
        case 'f': flash = optarg; break;
        case 'l': link = optarg; break;
        case 'q': quiet = 1; break;
        default: usage(stderr); return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "drl-robot-emu: unexpected argument \"%s\"\n", argv[optind]);
        usage(stderr);
        return 2;
    }
    hal_init();
    if (flash && board_host_flash_file(flash) != 0) {
        struct stat st;
        const unsigned long want = 2ul * BOARD_HOST_SLOT_BYTES;
        if (stat(flash, &st) == 0 && S_ISDIR(st.st_mode))
            fprintf(stderr, "drl-robot-emu: --flash %s is a folder, not a flash file\n", flash);
        else if (stat(flash, &st) == 0 && S_ISREG(st.st_mode) && (unsigned long)st.st_size != want)
            fprintf(stderr, "drl-robot-emu: --flash %s is %lld bytes, not a flash file of this "
                    "emulator (%lu bytes: two policy slots; give a path that does not exist yet "
                    "and it is made)\n", flash, (long long)st.st_size, want);
        else
            fprintf(stderr, "drl-robot-emu: cannot use flash file %s: %s\n", flash,
                    strerror(errno));
        return 1;
    }
    char name[128];
    if (board_host_uart_pty(name, sizeof name) != 0) {
        perror("drl-robot-emu: pty");
        return 1;
    }
    if (pty_link("drl-robot-emu", name, link) != 0)
        return 1;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    board_host_print_wheels(!quiet);
    app_init(&app);
    printf("pty %s\n", name);
    const qeval_policy_t *p = store_policy(&app.store);
    printf("policy %s\n", p ? "live" : "none");
    fflush(stdout);
    while (!stop)
        app_poll(&app);
    pty_unlink(name, link);
    return 0;
}
