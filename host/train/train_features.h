/* drl-train's feature representation (host/rl/include/rl/rbf.h): the paper's dense Gaussian
 * RBFs (the default, every preset's), a compact-support truncated Gaussian, or tile coding,
 * chosen per run with --features and its parameters, applied to the problem's grid once all
 * options are read. */
#ifndef TRAIN_FEATURES_H
#define TRAIN_FEATURES_H

#include <stddef.h>

#include "problem.h"

/* Defaults of the compact kinds' parameters. R = 1 grid spacing leaves at most 2 active cores
 * per dimension (16 cells in four dimensions); 8 tilings of 2 spacings give a resolution of a
 * quarter spacing with about as many weights as the dense grid. */
#define TRAIN_FEATURES_SUPPORT 1.0
#define TRAIN_FEATURES_TILINGS 8
#define TRAIN_FEATURES_TILE_WIDTH 2.0
#define TRAIN_FEATURES_TRACE_CUTOFF 0.01

/* Sets cfg->features to the defaults above with kind RBF_GAUSS (problem_configure calls it). */
void train_features_defaults(train_config_t *cfg);

/* Applies --features gauss|compact|tiles, --support R, --tilings N, --tile-width W,
 * --trace-cutoff C. Returns 0 if applied, 1 if name is none of them, -1 on a bad value
 * (message printed). */
int train_features_option(train_config_t *cfg, const char *name, const char *value);

/* The option names (without "--"), NULL-terminated, for the getopt_long table. */
extern const char *const train_features_option_names[];

/* Lines for --help. */
extern const char train_features_help[];

/* Turns cfg->grid into the chosen representation and the learners' traces sparse for a compact
 * kind; a grid whose cores are not evenly spaced (ballpush's angles) gets the same count of
 * cores evenly spaced over the same range, with the same widths. Refuses a parameter given for
 * a kind that does not use it. Returns 0, or -1 with the reason in msg. Nothing is changed for
 * --features gauss. */
int train_features_apply(train_config_t *cfg, char *msg, size_t n);

/* "gauss", or e.g. "compact R 1", "tiles 8 x 2 spacings", for the configuration summary. */
void train_features_describe(const train_config_t *cfg, char *buf, size_t n);

#endif
