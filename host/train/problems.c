#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "problem.h"

const problem_t *const problem_list[] = {&problem_mcar3d,
#ifdef DRL_HAVE_BALLPUSH
                                         &problem_ballpush,
#endif
#ifdef DRL_HAVE_DRIBBLING
                                         &problem_dribbling,
#endif
                                         NULL};

const problem_t *problem_find(const char *name)
{
    for (int i = 0; problem_list[i]; i++)
        if (!strcmp(problem_list[i]->name, name))
            return problem_list[i];
    return NULL;
}

const char *problem_configure(const problem_t *prob, train_config_t *cfg, const char *scheme,
                              const char *preset)
{
    memset(cfg, 0, sizeof *cfg);
    snprintf(cfg->problem, sizeof cfg->problem, "%s", prob->name);
    snprintf(cfg->scheme, sizeof cfg->scheme, "%s", scheme);
    snprintf(cfg->preset, sizeof cfg->preset, "%s", preset);
    cfg->seed = 1;
    cfg->coord = coord_defaults(COORD_INDEPENDENT);
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    cfg->jobs = ncpu > 0 ? (int)ncpu : 1;
    return prob->configure(cfg, scheme, preset);
}
