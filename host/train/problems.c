#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "problem.h"
#include "train_features.h"

const problem_t *const problem_list[] = {&problem_mcar3d, &problem_ballpush, &problem_dribbling,
                                         NULL};

const problem_t *problem_find(const char *name)
{
    for (int i = 0; problem_list[i]; i++)
        if (!strcmp(problem_list[i]->name, name))
            return problem_list[i];
    return NULL;
}

void problem_sarsa_softmax(train_config_t *cfg, double alpha, double lambda, double gamma,
                           sarsa_trace_t trace, double tau0, double tau_dec)
{
    cfg->sarsa.alpha = alpha;
    cfg->sarsa.lambda = lambda;
    cfg->sarsa.gamma = gamma;
    cfg->sarsa.trace = trace;
    cfg->sarsa.double_trace = SARSA_DOUBLE_OFF;
    cfg->sarsa.trace_normalised = 0;
    cfg->exp.explore = EXPLORE_SOFTMAX;
    cfg->exp.tau0 = tau0;
    cfg->exp.tau_dec = tau_dec;
    cfg->exp.tau_schedule = TAU_SCHEDULE_PAPER;
    cfg->exp.epsilon0 = 0.0;
    cfg->exp.epsilon_decay = 1.0;
    cfg->exp.terminal_bootstrap = 0;
}

int problem_fail(char *msg, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (msg && n)
        vsnprintf(msg, n, fmt, ap);
    va_end(ap);
    return RL_ERR_ARG;
}

void problem_agent_1d(rl_agent_spec_t *sp, const char *name, int nactions, int comp,
                      int reward_index)
{
    memset(sp, 0, sizeof *sp);
    snprintf(sp->name, sizeof sp->name, "%s", name);
    sp->nactions = nactions;
    sp->ncomp = 1;
    sp->comp[0] = comp;
    sp->reward_index = reward_index;
}

int problem_pose5(const field_pose_t *robot, const field_point_t *ball, double *pose5)
{
    pose5[0] = robot->x;
    pose5[1] = robot->y;
    pose5[2] = robot->theta;
    pose5[3] = ball->x;
    pose5[4] = ball->y;
    return 0;
}

int problem_on_off(const char *name, const char *value, int *out, char *msg, size_t n)
{
    if (strcmp(value, "on") && strcmp(value, "off"))
        return problem_fail(msg, n, "--%s wants on or off", name);
    *out = strcmp(value, "on") == 0;
    return RL_OK;
}

int problem_noise_option(int *noise, const char *name, const char *value, char *msg, size_t n)
{
    return strcmp(name, "noise") ? RL_ERR_UNKNOWN : problem_on_off(name, value, noise, msg, n);
}

int problem_configure(const problem_t *prob, train_config_t *cfg, const char *scheme,
                      const char *preset, char *msg, size_t n)
{
    if (!prob)
        return problem_fail(msg, n, "no such problem");
    memset(cfg, 0, sizeof *cfg);
    snprintf(cfg->problem, sizeof cfg->problem, "%s", prob->name);
    snprintf(cfg->scheme, sizeof cfg->scheme, "%s", scheme);
    snprintf(cfg->preset, sizeof cfg->preset, "%s", preset);
    cfg->seed = 1;
    cfg->coord = coord_defaults(COORD_INDEPENDENT);
    train_features_defaults(cfg);
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    cfg->jobs = ncpu > 0 ? (int)ncpu : 1;
    return prob->configure(cfg, scheme, preset, msg, n);
}
