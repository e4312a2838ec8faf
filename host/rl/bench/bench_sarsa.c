/* bench-sarsa: the dense SARSA(lambda) update (the training hot loop) against the memory
 * bound of the same data streams on this machine.
 *
 * For a weight table of A actions x 2928 features (the mountain-car grid), it times
 *   update:  sarsa_update with two look-ahead dot products (what each training step does)
 *   values:  sarsa_values (the first step of an episode only)
 *   bound:   a plain triad w += c * e over the same arrays, the least work that reads every
 *            weight and trace and writes every weight (the update's unavoidable traffic)
 * and prints ns per call, GB/s of weight+trace traffic and GFLOP/s. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/io.h"
#include "cli/cli.h"
#include "rl/rbf.h"
#include "sim/rng.h"
#include "rl/sarsa.h"

typedef float v8f __attribute__((vector_size(32)));

static void triad(float *restrict w, const float *restrict e, float c, size_t n)
{
    v8f *wv = (v8f *)w;
    const v8f *ev = (const v8f *)e;
    for (size_t i = 0; i < n / 8; i++)
        wv[i] += ev[i] * c;
}

static const char USAGE[] =
    "usage: bench-sarsa [--reps N]   (or: bench-sarsa [REPS])\n"
    "\n"
    "Times the dense SARSA(lambda) update (3, 5 and 9 actions x 2928 features)\n"
    "against a plain triad over the same arrays (the memory bound) and prints ns per\n"
    "call, GB/s and GFLOP/s.\n"
    "\n"
    "  --reps N     timed calls per kernel, 10..100000000 (default 20000)\n"
    "  -h, --help   this text\n";

int main(int argc, char **argv)
{
    int reps = 20000;
    static const struct option longopts[] = {{"help", no_argument, NULL, 'h'},
                                             {"reps", required_argument, NULL, 'r'},
                                             {NULL, 0, NULL, 0}};
    int c;
    while ((c = cli_getopt("bench-sarsa", USAGE, argc, argv, longopts, NULL)) != -1) {
        if (c == 'r') {
            if (cli_int("bench-sarsa", "--reps", optarg, 10, 100000000, &reps))
                return 2;
        }
    }
    if (optind < argc && cli_int("bench-sarsa", "REPS", argv[optind++], 10, 100000000, &reps))
        return 2;
    if (optind < argc) {
        fprintf(stderr, "bench-sarsa: unexpected argument '%s'\n", argv[optind]);
        fputs(USAGE, stderr);
        return 2;
    }
    const size_t F = 2928; /* 9 x 6 x 9 x 6 = 2916 features, padded to 16 */
    const int shapes[] = {3, 5, 9};
    sarsa_fast_float_mode();
    printf("%-8s %8s %10s %10s %10s %9s %9s %7s\n", "actions", "KiB", "update ns", "values ns",
           "bound ns", "upd GB/s", "upd GF/s", "of bound");
    for (size_t k = 0; k < sizeof shapes / sizeof shapes[0]; k++) {
        int A = shapes[k];
        sarsa_params_t p = {.alpha = 0.2, .gamma = 0.99, .lambda = 0.95, .double_trace = SARSA_DOUBLE_BEFORE};
        sarsa_t s;
        if (sarsa_init(&s, A, F, &p) != 0)
            return 1;
        float *phi[3];
        rl_rng_t r;
        rl_rng_seed(&r, 1);
        for (int j = 0; j < 3; j++) {
            phi[j] = aligned_alloc(64, F * sizeof(float));
            for (size_t i = 0; i < F; i++)
                phi[j][i] = (float)rl_rng_uniform(&r);
        }
        for (size_t i = 0; i < (size_t)A * F; i++)
            s.e[i] = (float)rl_rng_uniform(&r);
        const float *look[2] = {phi[1], phi[2]};
        double ls[2] = {1e-3, 1e-3}, q[2][SARSA_MAX_ACTIONS], qv[SARSA_MAX_ACTIONS];
        double sink = 0;
        for (int i = 0; i < reps / 10; i++) /* warm the caches */
            sarsa_update(&s, phi[0], 1e-3, i % A, 1e-3, 2, look, ls, q);
        double t0 = io_now();
        for (int i = 0; i < reps; i++) {
            sarsa_update(&s, phi[0], 1e-3, i % A, (i & 1) ? 1e-3 : -1e-3, 2, look, ls, q);
            sink += q[1][0];
        }
        double t_upd = (io_now() - t0) / reps;
        t0 = io_now();
        for (int i = 0; i < reps; i++) {
            sarsa_values(&s, phi[i % 3], 1e-3, qv);
            sink += qv[0];
        }
        double t_val = (io_now() - t0) / reps;
        t0 = io_now();
        for (int i = 0; i < reps; i++)
            triad(s.w, s.e, (i & 1) ? 1e-7f : -1e-7f, (size_t)A * F);
        double t_tri = (io_now() - t0) / reps;
        double bytes = 3.0 * A * F * sizeof(float); /* read w, read e, write w */
        double flops = A * F * (2.0 + 4.0);          /* w += c e; two dot products */
        printf("%-8d %8.0f %10.0f %10.0f %10.0f %9.1f %9.1f %6.0f%%\n", A,
               2.0 * A * F * sizeof(float) / 1024, t_upd * 1e9, t_val * 1e9, t_tri * 1e9,
               bytes / t_upd * 1e-9, flops / t_upd * 1e-9, 100.0 * t_tri / t_upd);
        if (sink == 12345.0)
            puts("");
        for (int j = 0; j < 3; j++)
            free(phi[j]);
        sarsa_free(&s);
    }
    return 0;
}
