#include "export/polgen.h"

#include <stdlib.h>
#include <string.h>

#include "rl/status.h"

#define DEG (3.14159265358979323846 / 180.0)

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

int polgen_make(qtab_t *q, const char *shape, uint64_t seed)
{
    memset(q, 0, sizeof *q);
    rbf_grid_t *g = &q->grid;
    rbf_grid_init(g);
    if (!strcmp(shape, "drl-ballpush") || !strcmp(shape, "crl-ballpush")) {
        int crl = shape[0] == 'c';
        strcpy(q->problem, "ballpush");
        strcpy(q->scheme, crl ? "crl15" : "drl");
        rbf_grid_add_uniform(g, 5, 0.0, 1.0, 0.5);
        rbf_grid_add_uniform(g, 5, -45 * DEG, 45 * DEG, 0.5);
        rbf_grid_add_uniform(g, 5, -45 * DEG, 45 * DEG, 0.5);
        rbf_grid_add_uniform(g, 5, -10 * DEG, 10 * DEG, 0.5);
        q->ncmd = 2;
        if (crl) {
            q->nagents = 1;
            agent(&q->agent[0], "joint", 15, 2);
            q->agent[0].comp[1] = 1;
            for (int a = 0; a < 15; a++) {
                q->agent[0].value[a][0] = 0.1 * (a / 3) / 4.0;
                q->agent[0].value[a][1] = (a % 3 - 1) * 2 * DEG;
            }
        } else {
            q->nagents = 2;
            agent(&q->agent[0], "v_l", 7, 1);
            for (int a = 0; a < 7; a++)
                q->agent[0].value[a][0] = 0.1 * a / 6.0;
            agent(&q->agent[1], "a_w", 3, 1);
            q->agent[1].comp[0] = 1;
            for (int a = 0; a < 3; a++)
                q->agent[1].value[a][0] = (a - 1) * 2 * DEG;
        }
    } else if (!strcmp(shape, "mcar-drl")) {
        strcpy(q->problem, "mcar3d");
        strcpy(q->scheme, "drl");
        rbf_grid_add_uniform(g, 9, -1.2, 0.6, 0.5);
        rbf_grid_add_uniform(g, 6, -0.07, 0.07, 0.5);
        rbf_grid_add_uniform(g, 9, -1.2, 0.6, 0.5);
        rbf_grid_add_uniform(g, 6, -0.07, 0.07, 0.5);
        q->ncmd = 2;
        q->nagents = 2;
        for (int i = 0; i < 2; i++) {
            agent(&q->agent[i], i ? "y" : "x", 3, 1);
            q->agent[i].comp[0] = i;
            for (int a = 0; a < 3; a++)
                q->agent[i].value[a][0] = a - 1;
        }
    } else if (!strcmp(shape, "tiny")) {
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
