/* drl-train's generic settings as one table (host/cli's settings tables): drl-train parses its
 * options with it and the manifest writes the words of the word-valued ones from it. */
#include "train_settings.h"

#include <stddef.h>
#include <string.h>

static const char *const EXPLORE_W[] = {"egreedy", "softmax", NULL};
static const int EXPLORE_V[] = {EXPLORE_EGREEDY, EXPLORE_SOFTMAX};
static const char *const TRACE_W[] = {"accumulate", "replace", NULL};
static const int TRACE_V[] = {SARSA_TRACE_ACCUMULATE, SARSA_TRACE_REPLACE};
static const char *const DOUBLE_W[] = {"off", "before", "on", "after", NULL};
static const int DOUBLE_V[] = {SARSA_DOUBLE_OFF, SARSA_DOUBLE_BEFORE, SARSA_DOUBLE_BEFORE,
                               SARSA_DOUBLE_AFTER};
static const char *const FEATURES_W[] = {"raw", "normalised", NULL};
static const char *const ONOFF_W[] = {"off", "on", NULL};
static const int ZERO_ONE[] = {0, 1};
_Static_assert(sizeof(explore_kind_t) == sizeof(int) && sizeof(sarsa_trace_t) == sizeof(int) &&
                   sizeof(sarsa_double_t) == sizeof(int),
               "word settings are stored as int");
#define CFG(field) offsetof(train_config_t, field)
const cli_setting_t train_settings[] = {
    {"runs", CLI_SET_INT, 1, 100000, CFG(runs), NULL, NULL},
    {"episodes", CLI_SET_INT, 1, 10000000, CFG(exp.episodes), NULL, NULL},
    {"seed", CLI_SET_U64, 0, 0, CFG(seed), NULL, NULL},
    {"jobs", CLI_SET_INT, 1, 1024, CFG(jobs), NULL, NULL},
    {"alpha", CLI_SET_DOUBLE, 0.0, 10.0, CFG(sarsa.alpha), NULL, NULL},
    {"lambda", CLI_SET_DOUBLE, 0.0, 1.0, CFG(sarsa.lambda), NULL, NULL},
    {"gamma", CLI_SET_DOUBLE, 0.0, 1.0, CFG(sarsa.gamma), NULL, NULL},
    {"epsilon", CLI_SET_DOUBLE, 0.0, 1.0, CFG(exp.epsilon0), NULL, NULL},
    {"epsilon-decay", CLI_SET_DOUBLE, 0.0, 1.0, CFG(exp.epsilon_decay), NULL, NULL},
    {"tau0", CLI_SET_DOUBLE, 0.0, 1e6, CFG(exp.tau0), NULL, NULL},
    {"dec", CLI_SET_DOUBLE, 0.0, 1e6, CFG(exp.tau_dec), NULL, NULL},
    {"max-steps", CLI_SET_INT, 1, 100000000, CFG(exp.max_steps), NULL, NULL},
    {"explore", CLI_SET_WORD, 0, 0, CFG(exp.explore), EXPLORE_W, EXPLORE_V},
    {"trace", CLI_SET_WORD, 0, 0, CFG(sarsa.trace), TRACE_W, TRACE_V},
    {"double-trace", CLI_SET_WORD, 0, 0, CFG(sarsa.double_trace), DOUBLE_W, DOUBLE_V},
    {"trace-features", CLI_SET_WORD, 0, 0, CFG(sarsa.trace_normalised), FEATURES_W, ZERO_ONE},
    {"rbf-value", CLI_SET_WORD, 0, 0, CFG(grid.normalised), FEATURES_W, ZERO_ONE},
    {"terminal-bootstrap", CLI_SET_WORD, 0, 0, CFG(exp.terminal_bootstrap), ONOFF_W, ZERO_ONE},
    {NULL, CLI_SET_INT, 0, 0, 0, NULL, NULL}};
#undef CFG

const char *train_setting_word(const train_config_t *cfg, const char *name)
{
    for (const cli_setting_t *t = train_settings; t->name; t++) {
        if (t->kind != CLI_SET_WORD || strcmp(t->name, name))
            continue;
        const int v = *(const int *)(const void *)((const char *)cfg + t->off);
        for (int i = 0; t->words[i]; i++)
            if (t->values[i] == v)
                return t->words[i];
    }
    return NULL;
}
