/* Experiment identity for drl-train: the experiment folder, the configuration hash and the JSON
 * manifest (manifest.json) that says what was run, with what, and what came out.
 *
 * An experiment is one drl-train invocation. Its configuration hash covers everything that
 * changes what is learned (problem, scheme, preset, episodes, every learning and exploration
 * parameter, the features, the problem's own options) and leaves out what only names or
 * schedules the work (seed, run count, --jobs, paths): runs of two experiments with the same
 * hash may be pooled, keyed by (hash, seed, run). */
#ifndef TRAIN_MANIFEST_H
#define TRAIN_MANIFEST_H

#include <stddef.h>
#include <stdint.h>

#include "problem.h"

#define MANIFEST_NAME "manifest.json"
#define MANIFEST_FORMAT "drl-experiment/1"
#define MANIFEST_MAX_OPTS 64

/* The options as given on the command line (after the problem/scheme/preset pass), so that a
 * problem's own options, which train_config_t keeps opaque, enter the hash as given. */
typedef struct {
    int n;
    const char *name[MANIFEST_MAX_OPTS];
    const char *value[MANIFEST_MAX_OPTS];
} manifest_opts_t;

void manifest_note_option(manifest_opts_t *o, const char *name, const char *value);

/* The canonical configuration text ("key=value" lines, fixed order) and its 64-bit FNV-1a hash
 * as 16 hex digits. Returns the text's length (written truncated to n if longer). */
size_t manifest_config_text(const train_config_t *cfg, const manifest_opts_t *o, char *buf,
                            size_t n);
void manifest_config_hash(const train_config_t *cfg, const manifest_opts_t *o, char hash[17]);

/* The experiment's id, "PROBLEM-SCHEME-HASH8-sSEED-nRUNS": what was run, not when. */
void manifest_experiment_id(const train_config_t *cfg, const char *hash, char *id, size_t n);

/* Prepares the experiment folder dir: creates it, or refuses it (returns -1, message in err)
 * when it holds anything and overwrite is 0, or when another drl-train holds its lock (see
 * train_resume.h; the lock is taken here, before the folder is looked at, and kept until
 * exit). With overwrite, removes what an experiment
 * writes there (manifest.json, train.lcmlog, the .qtab files in policies/) and nothing else. */
int manifest_prepare_dir(const char *dir, int overwrite, char *err, size_t nerr);

typedef struct manifest manifest_t;

/* Starts a manifest at path (written at once, status "running"). log and policy_dir are where
 * the experiment writes; paths inside the manifest's folder are stored relative to it. */
manifest_t *manifest_begin(const char *path, const train_config_t *cfg,
                           const manifest_opts_t *o, int argc, char **argv, const char *log,
                           const char *policy_dir, int jobs);

/* For a resumed training, right after manifest_begin: takes from the old manifest's text
 * (read before manifest_begin replaced the file) its runs 0..n-1 and its start time, adds the
 * time of this resume to "resumed_utc", and rewrites the manifest. Returns 0 or -1 (errno). */
int manifest_adopt_runs(manifest_t *m, const char *old_text, int n);

/* Sets "status" ("interrupted" when a signal ends the training) and rewrites the manifest. */
int manifest_set_status(manifest_t *m, const char *status);

const char *manifest_id(const manifest_t *m);
const char *manifest_hash(const manifest_t *m);

/* Records one finished run and rewrites the manifest (atomically: a temporary file renamed),
 * so a killed training leaves a manifest listing exactly the runs it finished. */
int manifest_add_run(manifest_t *m, int run, uint64_t seed, double final_index,
                     double final_joint, long env_steps, double wall_s, const char *policy,
                     int policy_saved, const char *diverged);

/* manifest_add_run for drl-train's loop: the joint-goal final from the episode records, and
 * the policy file name drl-train saves (POLICY_DIR/SCHEME-runNN.qtab). */
int manifest_record_run(manifest_t *m, const train_config_t *cfg, int run, uint64_t seed,
                        const exp_episode_t *rec, double final_index, long env_steps,
                        double wall_s, const char *policy_dir, int policy_saved,
                        const char *diverged);

/* A run record's "diverged" is true when its policy's weights are not finite or beyond
 * qtab.h's limit (diverged: that reason, from qtab_check_weights; NULL or "" for none), with
 * "diverged_why" naming the first such weight; the summary counts them (diverged_runs), over
 * the runs kept from an interrupted training too. */

/* How many run records say diverged; their run numbers, comma-separated, into list (may be
 * NULL; cut at n). */
int manifest_diverged_runs(const manifest_t *m, char *list, size_t n);

/* Final summary; status "complete" (or "failed" if some run could not save its policy). */
int manifest_finish(manifest_t *m, double final_index, double final_joint, int ttt_index,
                    int ttt_joint, long q_cells, long env_steps, double wall_s, double cpu_s,
                    int failed);

void manifest_free(manifest_t *m);

/* For drl-eval: the policy files a manifest lists (finished runs whose policy was saved), in
 * run order, resolved against the manifest's folder. arg is a manifest file or an experiment
 * folder. Returns the count (>= 1) and a malloc'd array of malloc'd strings in *out, or -1
 * with a message in err. *complete says whether the experiment finished. */
int manifest_read_policies(const char *arg, char ***out, int *complete, char *err, size_t nerr);
/* Frees what manifest_read_policies returned (n strings and the array; NULL is fine). */
void manifest_free_policies(char **list, int n);

/* drl-eval's result as JSON (path: the --summary file's name with .json for its extension):
 * problem, scheme, policy file (NULL for the random baseline), the candidates it chose among
 * (the policies given or listed) and how many of them were left out as diverged runs, goals
 * out of episodes, the percentage, its standard error and its 95 % Wilson interval. Returns 0
 * or -1 (errno). */
int eval_summary_json(const char *summary_path, const char *problem, const char *scheme,
                      const char *policy, int goals, int episodes, int select_episodes,
                      int candidates, int left_out, uint64_t seed);

#endif
