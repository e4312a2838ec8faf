#include "export/polgen.h"

#include <stdlib.h>
#include <string.h>

#include "problem.h"
#include "sim/status.h"

static uint64_t next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static void agent(rl_agent_spec_t *a, const char *name, int nactions, int ncomp)
{
    memset(a, 0, sizeof *a);
    strncpy(a->name, name, sizeof a->name - 1);
    a->nactions = nactions;
    a->ncomp = ncomp;
    a->reward_index = -1;
}

/* Copies the grid and the agents drl-train configures for problem/scheme (paper preset). */
static int from_problem(qtab_t *q, const char *problem, const char *scheme, const char *name)
{
    train_config_t cfg;
    if (problem_configure(problem_find(problem), &cfg, scheme, "paper", NULL, 0) != RL_OK)
        return RL_ERR_ARG;
    strncpy(q->problem, problem, sizeof q->problem - 1);
    strncpy(q->scheme, name, sizeof q->scheme - 1);
    q->grid = cfg.grid;
    q->ncmd = cfg.ncmd;
    q->nagents = cfg.nagents;
    for (int i = 0; i < cfg.nagents; i++)
        q->agent[i] = cfg.agents[i];
    return RL_OK;
}

int polgen_make(qtab_t *q, const char *shape, uint64_t seed)
{
    memset(q, 0, sizeof *q);
    rbf_grid_t *g = &q->grid;
    int st = RL_OK;
    if (!strcmp(shape, "drl-ballpush")) {
        st = from_problem(q, "ballpush", "drl", "drl");
    } else if (!strcmp(shape, "crl-ballpush")) {
        st = from_problem(q, "ballpush", "crl", "crl15");
    } else if (!strcmp(shape, "mcar-drl")) {
        st = from_problem(q, "mcar3d", "drl", "drl");
    } else if (!strcmp(shape, "tiny")) {
        rbf_grid_init(g);
        strcpy(q->problem, "tiny");
        strcpy(q->scheme, "crl4");
        rbf_grid_add_uniform(g, 4, -1.0, 1.0, 0.7);
        rbf_grid_add_uniform(g, 3, 0.0, 5.0, 0.5);
        g->normalised = 0;
        q->ncmd = 1;
        q->nagents = 1;
        agent(&q->agent[0], "u", 4, 1);
        for (int a = 0; a < 4; a++)
            q->agent[0].value[a][0] = a * 0.25 - 0.5;
    } else {
        return RL_ERR_ARG;
    }
    if (st != RL_OK)
        return st;
    for (int i = 0; i < q->nagents; i++) {
        size_t n = (size_t)g->nfeatures * (size_t)q->agent[i].nactions;
        q->w[i] = malloc(n * sizeof(float));
        if (!q->w[i]) {
            qtab_free(q);
            return RL_ERR_NOMEM;
        }
        for (size_t k = 0; k < n; k++)
            q->w[i][k] = (float)(-10.0 * (double)(next(&seed) >> 11) * 0x1.0p-53);
    }
    return RL_OK;
}
