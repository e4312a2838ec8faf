/* drl-robot-emu: the robot firmware on the host. Creates a pseudo-terminal, prints its name
 * ("pty /dev/pts/N"), and runs the same application as the robot: bracket commands, binary
 * frames, policy uploads into an emulated flash (optionally a file), wheel commands printed. */
#define _XOPEN_SOURCE 700
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "board_host.h"
#include "fw/app.h"
#include "fw/hal.h"

static volatile sig_atomic_t stop;
static void on_signal(int sig) { (void)sig; stop = 1; }
static app_t app;

int main(int argc, char **argv)
{
    const char *flash = NULL, *link = NULL;
    int quiet = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--flash") && i + 1 < argc)
            flash = argv[++i];
        else if (!strcmp(argv[i], "--link") && i + 1 < argc)
            link = argv[++i];
        else if (!strcmp(argv[i], "--quiet"))
            quiet = 1;
        else {
            fprintf(stderr, "usage: drl-robot-emu [--flash FILE] [--link PATH] [--quiet]\n");
            return 2;
        }
    }
    hal_init();
    if (flash && board_host_flash_file(flash) != 0) {
        fprintf(stderr, "drl-robot-emu: cannot use flash file %s\n", flash);
        return 1;
    }
    char name[128];
    if (board_host_uart_pty(name, sizeof name) != 0) {
        perror("drl-robot-emu: pty");
        return 1;
    }
    if (link) {
        unlink(link);
        if (symlink(name, link) != 0)
            perror("drl-robot-emu: symlink");
    }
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
    if (link)
        unlink(link);
    return 0;
}
