/* drl-train's generic settings (runs, episodes, seed, jobs, alpha, lambda, gamma, epsilon, ...)
 * as a host/cli settings table over train_config_t: name, kind, range or words, field. */
#ifndef TRAIN_SETTINGS_H
#define TRAIN_SETTINGS_H

#include "cli/cli.h"
#include "problem.h"

extern const cli_setting_t train_settings[];

/* The word of a word-valued setting's current value in cfg (the first word for it, e.g.
 * "before" for --double-trace), or NULL if name is not a word-valued setting. */
const char *train_setting_word(const train_config_t *cfg, const char *name);

#endif
