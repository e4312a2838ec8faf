/* The interface every simulator offers to the learners: reset with a generator, step with a
 * command vector, a global reward plus one reward per decentralised agent, and a terminal flag.
 * host/rl knows only this interface, never a particular problem; the simulators under sim/
 * implement it without knowing any learner. */
#ifndef SIM_ENV_H
#define SIM_ENV_H

#include "sim/rng.h"

#define ENV_MAX_STATE 8
#define ENV_MAX_CMD 4
#define ENV_MAX_REWARDS 4

typedef struct {
    double reward;                   /* the global (joint) reward */
    double agent_reward[ENV_MAX_REWARDS]; /* the reward of each DRL agent's sub-task */
    int terminal;                    /* 1: the episode ends after this step */
    int goal;                        /* 1: it ended in the goal (success) */
} env_step_t;

typedef struct env_ops {
    /* Starts an episode; may draw from rng (start noise). */
    void (*reset)(void *env, rl_rng_t *rng);
    /* Observation in state units (the learners' RBF input), ENV_MAX_STATE values at most. */
    void (*observe)(const void *env, double *x);
    /* Applies command cmd (ncmd values) for one control step. */
    void (*step)(void *env, const double *cmd, rl_rng_t *rng, env_step_t *out);
} env_ops_t;

/* Defines `static const env_ops_t NAME_env_ops` for a simulator whose own functions are
 * NAME_reset(TYPE *, rl_rng_t *), NAME_observe(const TYPE *, double *) and
 * NAME_step(TYPE *, const double *, rl_rng_t *, env_step_t *): the adapters from the void*
 * signatures above, written once. */
#define ENV_OPS_DEFINE(name, type)                                                          \
    static void name##_env_reset(void *self, rl_rng_t *rng) { name##_reset((type *)self, rng); } \
    static void name##_env_observe(const void *self, double *x)                             \
    {                                                                                       \
        name##_observe((const type *)self, x);                                              \
    }                                                                                       \
    static void name##_env_step(void *self, const double *cmd, rl_rng_t *rng, env_step_t *out) \
    {                                                                                       \
        name##_step((type *)self, cmd, rng, out);                                           \
    }                                                                                       \
    static const env_ops_t name##_env_ops = {name##_env_reset, name##_env_observe, name##_env_step}

typedef struct {
    const env_ops_t *ops;
    void *self;
    int nstate;   /* observation length */
    int ncmd;     /* command vector length */
    int nrewards; /* agent rewards provided per step */
} env_t;

#endif
