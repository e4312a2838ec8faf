#include "train_log.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drl_episode_t.h"
#include "drl_run_t.h"
#include "event_out.h"
#include "drl_channels.h"

struct train_log {
    event_out_t out;
    char experiment[128];
    char config_hash[32];
};

void train_log_set_identity(train_log_t *log, const char *experiment, const char *config_hash)
{
    snprintf(log->experiment, sizeof log->experiment, "%s", experiment ? experiment : "");
    snprintf(log->config_hash, sizeof log->config_hash, "%s", config_hash ? config_hash : "");
}

train_log_t *train_log_open(const char *path, long append_after)
{
    train_log_t *log = calloc(1, sizeof *log);
    if (!log)
        return NULL;
    if (event_out_open_mode(&log->out, path, append_after) != 0) {
        int saved = errno;
        free(log);
        errno = saved;
        return NULL;
    }
    return log;
}

static int enc_episode(void *b, int off, int max, const void *m)
{
    return drl_episode_t_encode(b, off, max, m);
}
static int enc_run(void *b, int off, int max, const void *m)
{
    return drl_run_t_encode(b, off, max, m);
}

int train_log_params(const train_config_t *cfg, const char **names_out, double *values_out,
                     int max)
{
    static const char *const names[] = {"alpha", "lambda", "gamma", "epsilon0", "epsilon_decay", "tau0",
                           "tau_dec", "max_steps", "giveup_total_steps", "double_trace",
                           "trace_normalised", "replacing_trace", "terminal_bootstrap",
                           "rbf_normalised", "threshold", "final_window", "tau_schedule",
                           "zero_first_update"};
    double values[] = {cfg->sarsa.alpha,
                       cfg->sarsa.lambda,
                       cfg->sarsa.gamma,
                       cfg->exp.epsilon0,
                       cfg->exp.epsilon_decay,
                       cfg->exp.tau0,
                       cfg->exp.tau_dec,
                       cfg->exp.max_steps,
                       (double)cfg->exp.giveup_total_steps,
                       cfg->sarsa.double_trace,
                       cfg->sarsa.trace_normalised,
                       cfg->sarsa.trace == SARSA_TRACE_REPLACE,
                       cfg->exp.terminal_bootstrap,
                       cfg->grid.normalised,
                       cfg->threshold,
                       cfg->final_window,
                       cfg->exp.tau_schedule,
                       cfg->exp.zero_first_update};
    int n = (int)(sizeof values / sizeof values[0]);
    for (int i = 0; i < n && i < max; i++) {
        names_out[i] = names[i];
        values_out[i] = values[i];
    }
    /* The compact representations' parameters follow; a dense run's record is as it was. */
    const train_features_t *f = &cfg->features;
    if (f->kind != RBF_GAUSS) {
        static const char *const fnames[] = {"features", "support", "tilings", "tile_width",
                                              "trace_cutoff"};
        double fvalues[] = {f->kind, f->kind == RBF_COMPACT ? f->support : 0.0,
                            f->kind == RBF_TILES ? f->tilings : 0.0,
                            f->kind == RBF_TILES ? f->tile_width : 0.0, f->trace_cutoff};
        for (int i = 0; i < 5; i++, n++)
            if (n < max) {
                names_out[n] = fnames[i];
                values_out[n] = fvalues[i];
            }
    }
    /* And the reward DRL agents learn from, when it is not the problem's own. */
    if (cfg->reward_kind) {
        if (n < max) {
            names_out[n] = "reward";
            values_out[n] = cfg->reward_kind;
        }
        n++;
    }
    return n;
}

int train_log_write_run(train_log_t *log, const train_config_t *cfg, int run, uint64_t seed,
                        const exp_episode_t *rec, const double *index, const int64_t *utime,
                        int64_t run_utime, long env_steps, double wall_s,
                        double final_performance)
{
    for (int e = 0; e < cfg->exp.episodes; e++) {
        drl_episode_t m;
        memset(&m, 0, sizeof m);
        m.utime = utime[e];
        m.problem = (char *)cfg->problem;
        m.scheme = (char *)cfg->scheme;
        m.run = run;
        m.episode = e;
        m.steps = rec[e].steps;
        m.global_return = rec[e].global_return;
        m.nagents = (int8_t)cfg->nagents;
        double ar[RL_MAX_AGENTS];
        for (int i = 0; i < cfg->nagents; i++)
            ar[i] = rec[e].agent_return[i];
        m.agent_return = ar;
        m.paper_index = index[e];
        m.goal = (int8_t)rec[e].goal;
        m.explore = rec[e].explore;
        m.gave_up = (int8_t)rec[e].gave_up;
        if (event_out_write(&log->out, DRL_CHANNEL_EPISODE, m.utime, drl_episode_t_encoded_size(&m), enc_episode,
                        &m))
            return -1;
    }

    drl_run_t r;
    memset(&r, 0, sizeof r);
    const char *names[TRAIN_MAX_PARAMS];
    double values[TRAIN_MAX_PARAMS];
    int nparams = train_log_params(cfg, names, values, TRAIN_MAX_PARAMS);
    r.utime = run_utime;
    r.problem = (char *)cfg->problem;
    r.scheme = (char *)cfg->scheme;
    r.preset = (char *)cfg->preset;
    r.run = run;
    r.runs = cfg->runs;
    r.episodes = cfg->exp.episodes;
    r.seed = (int64_t)seed;
    r.nparams = (int16_t)(nparams < TRAIN_MAX_PARAMS ? nparams : TRAIN_MAX_PARAMS);
    r.param_names = (char **)names;
    r.param_values = values;
    r.ndims = (int8_t)cfg->grid.ndims;
    char *dims[RBF_MAX_DIMS];
    int16_t cores[RBF_MAX_DIMS];
    for (int d = 0; d < cfg->grid.ndims; d++) {
        dims[d] = (char *)cfg->dim_names[d];
        cores[d] = (int16_t)cfg->grid.ncores[d];
    }
    r.dim_names = dims;
    r.cores = cores;
    r.nagents = (int8_t)cfg->nagents;
    int16_t nact[RL_MAX_AGENTS];
    long cells = 0;
    for (int i = 0; i < cfg->nagents; i++) {
        nact[i] = (int16_t)cfg->agents[i].nactions;
        cells += (long)cfg->agents[i].nactions * cfg->grid.nfeatures;
    }
    r.nactions = nact;
    r.q_cells = (int32_t)cells;
    r.env_steps = env_steps;
    r.wall_s = wall_s;
    r.final_performance = final_performance;
    r.experiment = log->experiment;
    r.config_hash = log->config_hash;
    r.base_seed = (int64_t)cfg->seed;
    if (event_out_write(&log->out, DRL_CHANNEL_RUN, r.utime, drl_run_t_encoded_size(&r), enc_run, &r))
        return -1;
    return event_out_flush(&log->out);
}

int train_log_close(train_log_t *log)
{
    if (!log)
        return 0;
    const int rc = event_out_close(&log->out);
    const int e = errno;
    free(log);
    errno = e;
    return rc;
}
