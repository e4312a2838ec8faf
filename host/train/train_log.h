/* LCM log output of drl-train: drl_episode_t on DRL_EPISODE and drl_run_t on DRL_RUN, written
 * with the eventlog API. Each record is stamped (event timestamp and utime) with the wall-clock
 * time it was produced: an episode when it ended, a run record when its run ended. Runs are
 * written in run order, so with several --jobs the stamps of consecutive runs overlap. */
#ifndef TRAIN_LOG_H
#define TRAIN_LOG_H

#include "problem.h"

typedef struct train_log train_log_t;

/* Opens path for writing: replacing it (append_after < 0), or adding to the end of a log that
 * holds append_after events (a resumed training). Returns NULL and sets errno on failure. */
train_log_t *train_log_open(const char *path, long append_after);

/* The named parameters every drl_run_t carries (and the configuration hash covers): fills up
 * to max names and values, returns how many there are. */
int train_log_params(const train_config_t *cfg, const char **names, double *values, int max);

/* The experiment id and configuration hash every later drl_run_t carries (copied). */
void train_log_set_identity(train_log_t *log, const char *experiment, const char *config_hash);

/* Writes one finished run: its episodes (with the paper index, stamped utime[e], us since
 * 1970) and its run record (stamped run_utime), then flushes, so a killed training keeps
 * every run written before. Returns 0 or -1 (errno). */
int train_log_write_run(train_log_t *log, const train_config_t *cfg, int run, uint64_t seed,
                        const exp_episode_t *rec, const double *index, const int64_t *utime,
                        int64_t run_utime, long env_steps, double wall_s,
                        double final_performance);

/* Closes the log; -1 with errno if anything written could not reach the file. */
int train_log_close(train_log_t *log);

#endif
