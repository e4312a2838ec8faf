#include "rl/scheme.h"

#include <string.h>

#include "sim/status.h"

int scheme_init(scheme_t *s, int nagents, const rl_agent_spec_t *specs, int ncmd, size_t stride,
                const sarsa_params_t *p)
{
    memset(s, 0, sizeof *s);
    if (nagents < 1 || nagents > RL_MAX_AGENTS || ncmd < 1 || ncmd > ENV_MAX_CMD)
        return RL_ERR_ARG;
    int claimed[ENV_MAX_CMD] = {0};
    for (int i = 0; i < nagents; i++) {
        const rl_agent_spec_t *sp = &specs[i];
        if (sp->nactions < 1 || sp->nactions > RL_MAX_ACTIONS || sp->ncomp < 1 ||
            sp->ncomp > ncmd || sp->reward_index >= ENV_MAX_REWARDS)
            return RL_ERR_ARG;
        for (int j = 0; j < sp->ncomp; j++) {
            int c = sp->comp[j];
            if (c < 0 || c >= ncmd || claimed[c]++)
                return RL_ERR_ARG;
        }
    }
    s->nagents = nagents;
    s->ncmd = ncmd;
    for (int i = 0; i < nagents; i++) {
        s->agent[i].spec = specs[i];
        int st = sarsa_init(&s->agent[i].learner, specs[i].nactions, stride, p);
        if (st) {
            scheme_free(s);
            return st;
        }
    }
    return RL_OK;
}

void scheme_free(scheme_t *s)
{
    for (int i = 0; i < RL_MAX_AGENTS; i++)
        sarsa_free(&s->agent[i].learner);
    coord_free(&s->coord);
    memset(&s->coord, 0, sizeof s->coord);
    s->nagents = 0;
}

long scheme_q_cells(const scheme_t *s, int nfeatures)
{
    long cells = 0;
    for (int i = 0; i < s->nagents; i++)
        cells += (long)s->agent[i].spec.nactions * nfeatures;
    return cells;
}

void scheme_command(const scheme_t *s, const int *actions, double *cmd)
{
    for (int c = 0; c < s->ncmd; c++)
        cmd[c] = 0.0;
    for (int i = 0; i < s->nagents; i++) {
        const rl_agent_spec_t *sp = &s->agent[i].spec;
        for (int j = 0; j < sp->ncomp; j++)
            cmd[sp->comp[j]] = sp->value[actions[i]][j];
    }
}

int scheme_set_coord(scheme_t *s, const coord_params_t *p)
{
    int nactions[RL_MAX_AGENTS];
    for (int i = 0; i < s->nagents; i++)
        nactions[i] = s->agent[i].learner.nactions;
    coord_free(&s->coord);
    int st = coord_init(&s->coord, p, s->nagents, nactions, s->agent[0].learner.stride);
    if (st) {
        coord_free(&s->coord);
        memset(&s->coord, 0, sizeof s->coord);
    }
    return st;
}
