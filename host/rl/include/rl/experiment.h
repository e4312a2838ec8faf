/* One training run: episodes of a scheme against an environment, with per-episode records.
 * Knows nothing of a particular problem or of LCM; drl-train wires both in. */
#ifndef RL_EXPERIMENT_H
#define RL_EXPERIMENT_H

#include "sim/env.h"
#include "rl/rbf.h"
#include "rl/scheme.h"

typedef enum { EXPLORE_EGREEDY = 0, EXPLORE_SOFTMAX = 1 } explore_kind_t;

/* Softmax temperature schedule: the paper's text, tau0 exp(-dec e / E), or the authors' code,
 * tau0 exp(ln(0.05) dec e / E) (about 3x steeper). */
typedef enum { TAU_SCHEDULE_PAPER = 0, TAU_SCHEDULE_AUTHORS = 1 } tau_schedule_t;

typedef struct {
    int episodes;              /* episodes per run */
    int max_steps;             /* step cap per episode */
    long giveup_total_steps;   /* 0: off. Once a run's total steps exceed this, later episodes
                                  stop after one step and count as max_steps steps of reward -1
                                  (the authors' guard for runs that do not converge) */
    explore_kind_t explore;
    double epsilon0, epsilon_decay; /* epsilon-greedy: epsilon0 * decay^episode */
    double tau0, tau_dec;           /* softmax: tau0 * exp(-dec * episode / episodes) */
    tau_schedule_t tau_schedule;    /* which of the two forms above (default: the paper's) */
    int zero_first_update;     /* 1 (the authors' ball-pushing code): the first update of every
                                  episode is made with delta 0, so it only builds the trace */
    int terminal_bootstrap;    /* 1 (authors): delta at the goal still adds gamma Q(s',a');
                                  0 (textbook): delta = r - Q(s,a) at a terminal step */
} exp_config_t;

typedef struct {
    int steps;
    double global_return;
    double agent_return[RL_MAX_AGENTS];
    int goal;
    int gave_up;
    double explore;            /* epsilon or tau in force */
} exp_episode_t;

/* Runs cfg->episodes episodes, learning as it goes; records[e] receives episode e.
 * scratch holds 3 * rbf_padded(grid) floats, 64-byte aligned. Returns total env steps. */
long exp_run(const exp_config_t *cfg, env_t *env, const rbf_grid_t *grid, scheme_t *s,
             rl_rng_t *rng, float *scratch, exp_episode_t *records);

/* Called after each finished episode of exp_run_cb with its index and record (for progress
 * and timestamps; it must not touch the learner). */
typedef void (*exp_episode_cb_t)(void *ctx, int episode, const exp_episode_t *rec);

/* exp_run, calling cb (if not NULL) after every episode; the learning is the same. */
long exp_run_cb(const exp_config_t *cfg, env_t *env, const rbf_grid_t *grid, scheme_t *s,
                rl_rng_t *rng, float *scratch, exp_episode_t *records, exp_episode_cb_t cb,
                void *ctx);

/* Called once after the reset (step 0, cmd and out NULL) and after every step k = 1, 2, ...
 * of a greedy episode, for logging trajectories; may be NULL. */
typedef void (*exp_step_cb_t)(void *ctx, int step, const double *cmd, const env_step_t *out);

/* Runs one greedy episode (no learning, no exploration; ties at random); returns its record. */
exp_episode_t exp_greedy_episode(const exp_config_t *cfg, env_t *env, const rbf_grid_t *grid,
                                 const scheme_t *s, rl_rng_t *rng, float *scratch,
                                 exp_step_cb_t cb, void *ctx);

#endif
