/* Learning schemes: a set of SARSA(lambda) agents over one RBF grid of the joint state.
 *
 * CRL is one agent whose actions are a joint action list (each action sets every command
 * component). DRL is one agent per action dimension: each agent's actions set only its own
 * command components, each learns from its own reward (or the global one) and keeps its own Q
 * over the joint state. The command sent to the environment is assembled from all agents. */
#ifndef RL_SCHEME_H
#define RL_SCHEME_H

#include "rl/coord.h"
#include "sim/env.h"
#include "rl/rbf.h"
#include "rl/sarsa.h"

#define RL_MAX_AGENTS 4
#define RL_MAX_ACTIONS SARSA_MAX_ACTIONS

/* What an agent controls; shared by schemes and policy files. */
typedef struct {
    char name[16];                 /* e.g. "x", "y", "v_l", "a_w", "joint" */
    int nactions;
    int ncomp;                     /* command components this agent sets */
    int comp[ENV_MAX_CMD];         /* which components, in command order */
    double value[RL_MAX_ACTIONS][ENV_MAX_CMD]; /* value[a][j] goes to component comp[j] */
    int reward_index;              /* -1: the global reward, else env agent_reward[index] */
} rl_agent_spec_t;

typedef struct {
    rl_agent_spec_t spec;
    sarsa_t learner;
} scheme_agent_t;

typedef struct {
    int nagents;
    int ncmd;
    scheme_agent_t agent[RL_MAX_AGENTS];
    coord_t coord; /* how the agents' updates are coordinated (rl/coord.h); after scheme_init:
                      COORD_INDEPENDENT, nothing allocated */
} scheme_t;

_Static_assert(RL_MAX_AGENTS == COORD_MAX_AGENTS, "coord.h and scheme.h agree on the agents");

/* Sets up nagents agents with the same learning parameters over features of length stride.
 * Returns RL_OK, RL_ERR_ARG (bad spec: components out of range or claimed twice) or
 * RL_ERR_NOMEM. On failure nothing stays allocated. */
int scheme_init(scheme_t *s, int nagents, const rl_agent_spec_t *specs, int ncmd, size_t stride,
                const sarsa_params_t *p);
void scheme_free(scheme_t *s);

/* Makes the scheme's agents learn under coordination p (DRL-CA, DRL-Lenient; see rl/coord.h),
 * allocating what it needs once. Returns RL_OK, RL_ERR_ARG or RL_ERR_NOMEM (the scheme stays
 * independent then). */
int scheme_set_coord(scheme_t *s, const coord_params_t *p);

/* Memory cells of all Q functions: sum over agents of nactions * nfeatures. */
long scheme_q_cells(const scheme_t *s, int nfeatures);

/* Writes the command of the joint action (one action index per agent) into cmd (ncmd values;
 * components no agent sets are 0). */
void scheme_command(const scheme_t *s, const int *actions, double *cmd);

#endif
