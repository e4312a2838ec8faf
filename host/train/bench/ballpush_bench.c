/* ballpush_bench [--steps N] [--seed N]: simulated control steps per second on one core, with random
 * actions from drl-train's DRL action sets (7 v_l levels x 3 a_w levels), noise on, episodes reset as
 * they end, as a training run uses the simulator. Prints one line of figures, with a hash of the
 * observations at episode ends so that builds can be compared for bit-identical runs. */
#include <getopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "cli/io.h"
#include "cli/cli.h"
#include "problem.h"
#include "sim/ballpush.h"
#include "sim/rng.h"

static const char USAGE[] =
    "usage: ballpush_bench [--steps N] [--seed N]   (or: ballpush_bench [STEPS [SEED]])\n"
    "\n"
    "Simulated ball-pushing control steps per second on one core: random DRL actions,\n"
    "noise on, episodes reset as they end. Prints one line of figures and a hash of\n"
    "the observations at episode ends (equal hashes: bit-identical simulations).\n"
    "\n"
    "  --steps N    control steps to simulate, 1..1000000000 (default 200000)\n"
    "  --seed N     random seed, 0..2^64-1 (default 1)\n"
    "  -h, --help   this text\n";

int main(int argc, char **argv)
{
    long steps = 200000;
    uint64_t seed = 1;
    static const struct option longopts[] = {{"help", no_argument, NULL, 'h'},
                                             {"steps", required_argument, NULL, 's'},
                                             {"seed", required_argument, NULL, 'r'},
                                             {NULL, 0, NULL, 0}};
    int c;
    while ((c = cli_getopt("ballpush_bench", USAGE, argc, argv, longopts, NULL)) != -1) {
        if (c == 's') {
            if (cli_long("ballpush_bench", "--steps", optarg, 1, 1000000000L, &steps))
                return 2;
        } else if (c == 'r') {
            if (cli_u64("ballpush_bench", "--seed", optarg, &seed))
                return 2;
        }
    }
    /* The older positional form: STEPS [SEED]. */
    if (optind < argc && cli_long("ballpush_bench", "STEPS", argv[optind++], 1, 1000000000L, &steps))
        return 2;
    if (optind < argc && cli_u64("ballpush_bench", "SEED", argv[optind++], &seed))
        return 2;
    if (optind < argc) {
        fprintf(stderr, "ballpush_bench: unexpected argument '%s'\n", argv[optind]);
        fputs(USAGE, stderr);
        return 2;
    }
    ballpush_t *bp;
    if (ballpush_create(NULL, &bp) != 0) {
        fprintf(stderr, "ballpush_bench: cannot create the simulator\n");
        return 1;
    }
    const ballpush_preset_t *p = ballpush_preset(bp);
    env_t env = ballpush_env(bp);
    train_config_t cfg;
    char err[256];
    if (problem_configure(problem_find("ballpush"), &cfg, "drl", "paper", err, sizeof err)) {
        fprintf(stderr, "ballpush_bench: %s\n", err);
        ballpush_destroy(bp);
        return 1;
    }
    const rl_agent_spec_t *vl = &cfg.agents[0], *aw = &cfg.agents[1];
    rl_rng_t rng;
    rl_rng_seed(&rng, seed);

    long episodes = 0, goals = 0;
    uint64_t hash = 14695981039346656037ull; /* FNV-1a */
    double t0 = io_now();
    env.ops->reset(env.self, &rng);
    for (long k = 0; k < steps; k++) {
        double cmd[BALLPUSH_NCMD];
        cmd[BALLPUSH_CMD_VL] = vl->value[rl_rng_below(&rng, (uint32_t)vl->nactions)][0];
        cmd[BALLPUSH_CMD_AW] = aw->value[rl_rng_below(&rng, (uint32_t)aw->nactions)][0];
        env_step_t st;
        double x[BALLPUSH_NSTATE];
        env.ops->step(env.self, cmd, &rng, &st);
        env.ops->observe(env.self, x);
        if (st.terminal) {
            episodes++;
            goals += st.goal;
            const unsigned char *b = (const unsigned char *)x;
            for (size_t i = 0; i < sizeof x; i++)
                hash = (hash ^ b[i]) * 1099511628211ull;
            env.ops->reset(env.self, &rng);
        }
    }
    double secs = io_now() - t0;
    printf("ballpush-sim: %.0f control steps/s per core (%ld steps, %d physics sub-steps each, "
           "%.3f s; %ld episodes ended, %ld random-action goals, hash %016llx)\n",
           steps / secs, steps, p->substeps, secs, episodes, goals, (unsigned long long)hash);
    ballpush_destroy(bp);
    return 0;
}
