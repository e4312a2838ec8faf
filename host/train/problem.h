/* What drl-train needs from a problem: its schemes with the preset's defaults, options of its
 * own, an environment per worker thread, and the paper's performance index. One file per
 * problem (problem_mcar3d.c, problem_ballpush.c) implements this; drl-train knows no other. */
#ifndef TRAIN_PROBLEM_H
#define TRAIN_PROBLEM_H

#include <stddef.h>
#include <stdint.h>

#include "rl/coord.h"
#include "sim/env.h"
#include "sim/field.h"
#include "rl/experiment.h"
#include "rl/rbf.h"
#include "rl/scheme.h"
#include "sim/status.h"

#define TRAIN_MAX_PARAMS 32

/* The feature representation asked for (train_features.h; applied to grid once all options
 * are read). */
typedef struct {
    rbf_kind_t kind;
    double support;      /* RBF_COMPACT: support radius in grid spacings */
    int tilings;         /* RBF_TILES */
    double tile_width;   /* RBF_TILES: in grid spacings */
    double trace_cutoff; /* compact kinds: sparse traces below this are dropped */
    int given;           /* which parameters the command line set (train_features.c) */
} train_features_t;

typedef struct {
    char problem[16];
    char scheme[16];
    char preset[16];
    int runs;
    int jobs;
    uint64_t seed;
    rbf_grid_t grid;
    const char *dim_names[RBF_MAX_DIMS];
    int nagents;
    int ncmd;
    rl_agent_spec_t agents[RL_MAX_AGENTS];
    sarsa_params_t sarsa;
    coord_params_t coord; /* DRL-CA / DRL-Lenient; COORD_INDEPENDENT for drl and CRL */
    exp_config_t exp;
    double threshold;     /* time-to-threshold level of the paper index */
    int final_window;     /* final performance: mean over the last final_window episodes */
    double authors_window; /* > 0: also report the authors' final window, episodes
                              ceil(authors_window * E)..E (mcar3d: 0.7, episodes 210-300) */
    const char *index_name; /* what the paper index is, for reports */
    int report_joint;     /* 1: also report the joint-goal (global) return, scored alike for
                             every scheme (mcar3d, where the paper's DRL index differs) */
    void *problem_params; /* the problem's own settings (owned by the problem) */
    train_features_t features; /* RBF_GAUSS unless --features says otherwise */
    int reward_kind; /* what DRL agents learn from: 0 the problem's own rewards (the paper's),
                        1 the joint-goal reward (shared), 2 shaped (mcar3d --reward) */
} train_config_t;

typedef struct problem {
    const char *name;
    const char *schemes;  /* "drl|crl5|crl9", for --help */
    const char *presets;  /* "paper|textbook" */
    /* Fills cfg with the preset's defaults for a scheme. Returns RL_OK, or RL_ERR_ARG with the
     * reason in msg (n bytes). */
    int (*configure)(train_config_t *cfg, const char *scheme, const char *preset, char *msg,
                     size_t n);
    /* Applies a problem-specific option --name value. Returns RL_OK, RL_ERR_ARG (a bad value;
     * the reason in msg) or RL_ERR_UNKNOWN (the problem has no such option). */
    int (*set_option)(train_config_t *cfg, const char *name, const char *value, char *msg,
                      size_t n);
    const char *options_help; /* lines for --help */
    const char *const *option_names; /* NULL-terminated names of set_option's options (each
                                        takes a value), for the command-line parser */
    /* Makes an environment for one worker; returns an opaque handle for env_destroy. */
    void *(*env_create)(const train_config_t *cfg, env_t *env);
    void (*env_destroy)(void *handle);
    /* Optional: true poses of the world for trajectory logs: robot x, y, theta and ball x, y
     * (field frame, m and rad). Returns 0, or -1 if the problem has no such notion. */
    int (*poses)(void *handle, double *pose5);
    /* Simulated seconds per environment step, for the stamps of drl-eval's step log. */
    double (*control_period_s)(const train_config_t *cfg);
    /* The paper's performance index of each episode of one run. */
    void (*paper_index)(const train_config_t *cfg, const exp_episode_t *rec, int n,
                        double *index);
} problem_t;

extern const problem_t problem_mcar3d;
extern const problem_t problem_ballpush;
extern const problem_t problem_dribbling;

/* The problems this build knows, NULL-terminated, and one by name (NULL if unknown). */
extern const problem_t *const problem_list[];
const problem_t *problem_find(const char *name);

/* For the problems' configure: SARSA(lambda) with discount gamma and the given trace, no
 * double trace, raw trace features; softmax exploration tau0 * exp(-tau_dec * e / E) with the
 * paper's schedule and no epsilon; no bootstrapping from terminal states. */
void problem_sarsa_softmax(train_config_t *cfg, double alpha, double lambda, double gamma,
                           sarsa_trace_t trace, double tau0, double tau_dec);

/* For the problems' set_option: an "on"/"off" value of option --name into *out (1/0).
 * Returns RL_OK, or RL_ERR_ARG with the reason in msg. */
int problem_on_off(const char *name, const char *value, int *out, char *msg, size_t n);
/* The field problems' one option, --noise on|off, into *noise; RL_ERR_UNKNOWN for another name. */
int problem_noise_option(int *noise, const char *name, const char *value, char *msg, size_t n);

/* A DRL agent that sets one command component: name, action count, the component, and the
 * env reward it learns from; the rest of *sp zeroed (the caller fills value[a][0]). */
void problem_agent_1d(rl_agent_spec_t *sp, const char *name, int nactions, int comp,
                      int reward_index);
/* For the problems' poses hook: robot x, y, theta and ball x, y into pose5; returns 0. */
int problem_pose5(const field_pose_t *robot, const field_point_t *ball, double *pose5);

/* For the problems' hooks: writes the message (printf format) into msg and returns
 * RL_ERR_ARG. */
int problem_fail(char *msg, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Fills cfg for problem/scheme/preset with the preset's defaults (cores, jobs, seed 1).
 * Returns RL_OK, or RL_ERR_ARG with the reason in msg (n bytes; RL_ERR_ARG with a message
 * too for a NULL problem). */
int problem_configure(const problem_t *prob, train_config_t *cfg, const char *scheme,
                      const char *preset, char *msg, size_t n);

#endif
