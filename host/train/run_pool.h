/* The deterministic run pool of drl-train: cfg->runs independent training runs of one problem
 * and scheme on a number of worker threads. Run k is seeded from (cfg->seed, k) and saves its
 * final policy as POLICY_DIR/<scheme>-runKK.qtab; the caller takes the results in run order
 * (run_pool_wait), so what it writes is the same for any number of threads. */
#ifndef TRAIN_RUN_POOL_H
#define TRAIN_RUN_POOL_H

#include <stdint.h>

#include "problem.h"

/* What one run leaves (arrays of cfg->exp.episodes). */
typedef struct {
    exp_episode_t *rec;
    double *index;     /* the problem's paper index per episode */
    int64_t *utime;    /* wall-clock end of each episode, us since 1970 (the log stamps) */
    int64_t run_utime; /* wall-clock end of the run */
    long env_steps;
    double wall_s, cpu_s;
    uint64_t seed;     /* the run's own seed, rl_rng_derive(cfg->seed, k) */
    int failed;        /* 1: it ran, but its policy could not be made or saved */
    char diverged[160]; /* "" or why its weights are unusable (qtab_check_weights): the run
                         * diverged; the policy is saved all the same, drl-eval refuses it */
} run_result_t;

/* Progress over all runs: runs finished, episodes finished, and the mean joint return and
 * goal rate of the latest (at most RUN_POOL_WINDOW) episodes of any run. */
#define RUN_POOL_WINDOW 50
typedef struct {
    int runs_done;
    long episodes_done;
    long recent;          /* episodes in the window (0 before the first) */
    double recent_return; /* their mean joint return */
    double recent_goals;  /* their fraction that reached the goal */
} run_pool_progress_t;

typedef struct run_pool run_pool_t;

/* Allocates the results and starts the workers (jobs >= 1; more than cfg->runs are not used).
 * prob and cfg must outlive the pool. Returns RL_OK, RL_ERR_NOMEM or RL_ERR_ARG (a thread could
 * not be started). */
int run_pool_start(run_pool_t **out, const problem_t *prob, const train_config_t *cfg,
                   const char *policy_dir, int jobs);

/* The same in two steps, for a resumed training: create allocates the results (no thread
 * yet); the caller fills the slots of the runs it already has (run_pool_slot, runs below
 * first_run), then run_pool_run starts the workers on runs first_run.. (those below count as
 * done). Returns as run_pool_start; run_pool_free frees a pool in either state. */
int run_pool_create(run_pool_t **out, const problem_t *prob, const train_config_t *cfg,
                    const char *policy_dir, int jobs);
run_result_t *run_pool_slot(run_pool_t *pool, int run);
/* Before run_pool_run: train only the runs below n (drl-train --stop-after). */
void run_pool_limit(run_pool_t *pool, int n);
int run_pool_run(run_pool_t *pool, int first_run);

/* Waits up to timeout_ms for run `run` to finish: its result, or NULL if it has not yet. */
const run_result_t *run_pool_wait(run_pool_t *pool, int run, int timeout_ms);

/* A result (after run_pool_wait returned it, or after run_pool_join). */
const run_result_t *run_pool_result(const run_pool_t *pool, int run);

void run_pool_progress(run_pool_t *pool, run_pool_progress_t *out);

/* Waits for every worker to end. */
void run_pool_join(run_pool_t *pool);

/* Joins if needed and frees everything (NULL is fine). */
void run_pool_free(run_pool_t *pool);

#endif
