/* drl-polgen: writes a synthetic float policy (.qtab) of a given shape with seeded random
 * weights, for benchmarks and tests while no trained policy exists.
 *   drl-polgen SHAPE SEED OUT.qtab     SHAPE: drl-ballpush (625 features, agents of 7 and 3
 *   actions), crl-ballpush (625 x 15), mcar-drl (2916 features, 2 x 3), tiny (2 dims). */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/io.h"
#include "export/polgen.h"
#include "sim/status.h"
#include "cli/cli.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: drl-polgen SHAPE SEED OUT.qtab\n"
               "Writes a synthetic float policy with seeded random weights (tests, benchmarks).\n"
               "  SHAPE  drl-ballpush (625 features, agents of 7 and 3 actions), crl-ballpush\n"
               "         (625 x 15), mcar-drl (2916 features, 2 x 3), tiny (2 dims)\n"
               "  SEED   0..9223372036854775807\n"
               "  -h, --help  this text\n");
}

int main(int argc, char **argv)
{
    io_init("drl-polgen");
    static const struct option opts[] = {{"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    static const char *const shapes[] = {"drl-ballpush", "crl-ballpush", "mcar-drl", "tiny", NULL};
    int c;
    /* "+": options only before SHAPE, so a negative SEED reaches the range check ("SEED -1:
     * out of range") instead of getopt's "invalid option -- '1'". */
    opterr = 0;
    while ((c = getopt_long(argc, argv, "+h", opts, NULL)) != -1) {
        if (c == 'h') {
            usage(stdout);
            return 0;
        }
        cli_bad_option("drl-polgen", c, argv);
        usage(stderr);
        return 2;
    }
    if (argc - optind != 3) {
        usage(stderr);
        return 2;
    }
    const char *shape = argv[optind], *out = argv[optind + 2];
    long seed;
    if (cli_choice("drl-polgen", "SHAPE", shape, shapes) < 0 ||
        cli_long("drl-polgen", "SEED", argv[optind + 1], 0, 0x7FFFFFFFFFFFFFFFL, &seed))
        return 2;
    qtab_t q;
    int st = polgen_make(&q, shape, (uint64_t)seed);
    if (st) {
        fprintf(stderr, "drl-polgen: %s: %s\n", shape, rl_status_str(st));
        return 2;
    }
    st = qtab_save(out, &q);
    int e = errno; /* qtab_save's, for an I/O error */
    qtab_free(&q);
    if (st) {
        fprintf(stderr, "drl-polgen: %s: %s\n", out,
                st == RL_ERR_IO && e ? strerror(e) : rl_status_str(st));
        return 1;
    }
    return 0;
}
