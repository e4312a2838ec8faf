/* The command line of every libFuzzer harness here: --help, and libFuzzer's numeric flags held
 * to whole integers (libFuzzer itself reads "-max_total_time=abc" as 0: forever). Each harness
 * defines LLVMFuzzerInitialize as fuzz_flags(argc, argv, NAME, WHAT). */
#ifndef FUZZ_FLAGS_H
#define FUZZ_FLAGS_H

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void fuzz_usage(FILE *f, const char *name, const char *what)
{
    fprintf(f,
            "usage: %s [-FLAG=VALUE ...] [CORPUS_DIR ...]\n"
            "\n"
            "libFuzzer run of %s.\n"
            "Without -max_total_time or -runs it fuzzes until stopped. libFuzzer's flags take one\n"
            "dash; the ones used here (whole non-negative integers):\n"
            "  -max_total_time=S   stop after S seconds (0: no limit)\n"
            "  -runs=N             stop after N inputs (-1: no limit)\n"
            "  -max_len=N          longest input in bytes\n"
            "  -seed=N             random seed (0: from the clock)\n"
            "  -timeout=S          one input's time limit\n"
            "  -print_final_stats=0|1\n"
            "  -help=1             every libFuzzer flag\n"
            "  -h, --help          this text\n"
            "`make fuzz [FUZZ_TIME=S]` runs every harness with its corpus in build/fuzz/.\n",
            name, what);
}

static int fuzz_strict_int(const char *s, long lo)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    return *s && !isspace((unsigned char)*s) && !*end && errno != ERANGE && v >= lo;
}

static int fuzz_flags(int *argc, char ***argv, const char *name, const char *what)
{
    static const struct {
        const char *name;
        long lo;
    } numeric[] = {{"max_total_time", 0}, {"runs", -1}, {"max_len", 0}, {"seed", 0},
                   {"timeout", 0}, {"print_final_stats", 0}, {"jobs", 0}, {"workers", 0},
                   {"rss_limit_mb", 0}};
    for (int i = 1; i < *argc; i++) {
        const char *a = (*argv)[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fuzz_usage(stdout, name, what);
            exit(0);
        }
        if (!strncmp(a, "--", 2)) {
            fprintf(stderr, "%s: unknown option %s (libFuzzer flags take one dash, -name=value)\n",
                    name, a);
            fuzz_usage(stderr, name, what);
            exit(2);
        }
        if (a[0] != '-')
            continue;
        for (size_t k = 0; k < sizeof numeric / sizeof numeric[0]; k++) {
            size_t n = strlen(numeric[k].name);
            if (strncmp(a + 1, numeric[k].name, n) || a[1 + n] != '=')
                continue;
            if (!fuzz_strict_int(a + 2 + n, numeric[k].lo)) {
                fprintf(stderr, "%s: -%s=%s: wants a whole integer >= %ld\n", name,
                        numeric[k].name, a + 2 + n, numeric[k].lo);
                exit(2);
            }
        }
    }
    return 0;
}

#endif
