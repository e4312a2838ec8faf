/* ballpush_bench [steps] [seed]: simulated control steps per second on one core, with random
 * actions from the DRL action sets (7 v_l levels x 3 a_w levels), noise on, episodes reset as
 * they end, as a training run uses the simulator. Prints one line of figures, with a hash of the
 * observations at episode ends so that builds can be compared for bit-identical runs. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "rl/rng.h"
#include "sim/ballpush.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    long steps = argc > 1 ? atol(argv[1]) : 200000;
    unsigned long long seed = argc > 2 ? strtoull(argv[2], NULL, 0) : 1;
    if (steps < 1) {
        fprintf(stderr, "usage: ballpush_bench [steps >= 1] [seed]\n");
        return 2;
    }
    ballpush_t *bp;
    if (ballpush_create(NULL, &bp) != 0) {
        fprintf(stderr, "ballpush_bench: cannot create the simulator\n");
        return 1;
    }
    const ballpush_preset_t *p = ballpush_preset(bp);
    env_t env = ballpush_env(bp);
    rl_rng_t rng;
    rl_rng_seed(&rng, seed);

    long episodes = 0, goals = 0;
    uint64_t hash = 14695981039346656037ull; /* FNV-1a */
    double t0 = now();
    env.ops->reset(env.self, &rng);
    for (long k = 0; k < steps; k++) {
        double cmd[BALLPUSH_NCMD];
        cmd[BALLPUSH_CMD_VL] =
            ballpush_preset_vl_level(p, p->drl.vl_levels,
                                     (int)rl_rng_below(&rng, (uint32_t)p->drl.vl_levels));
        cmd[BALLPUSH_CMD_AW] =
            ballpush_preset_aw_level(p, (int)rl_rng_below(&rng, (uint32_t)p->aw_levels));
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
    double secs = now() - t0;
    printf("ballpush-sim: %.0f control steps/s per core (%ld steps, %d physics sub-steps each, "
           "%.3f s; %ld episodes ended, %ld random-action goals, hash %016llx)\n",
           steps / secs, steps, p->substeps, secs, episodes, goals, (unsigned long long)hash);
    ballpush_destroy(bp);
    return 0;
}
