#include "train_coord.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

int train_coord_kind(const char *scheme) { return coord_kind_parse(scheme); }

const char *const train_coord_option_names[] = {"ca-prob",   "ca-tau",    "ca-baseline",
                                                "ca-floor",  "ca-sigma0", "lenient-k",
                                                "lenient-beta", NULL};

const char train_coord_help[] =
    "  coordination (schemes drl-ca, drl-ca-inc, drl-lenient; defaults from the preset):\n"
    "    --ca-prob policy|boltzmann  CA: p = the probability of the executed action under the\n"
    "                          policy that chose it (default), or the authors' separate\n"
    "                          Boltzmann draw at --ca-tau, whose sampled action is discarded\n"
    "    --ca-tau T            temperature of that Boltzmann draw (default 1)\n"
    "    --ca-baseline zero|uniform  CA: min over agents of p_m (zero) or of p_m - 1/|A_m|\n"
    "    --ca-floor F          CA: sigma is clipped to [F, 1], F in [0, 1]\n"
    "    --ca-sigma0 S         CA: sigma of the first update of each episode, in [0, 1]\n"
    "    --lenient-k K         Lenient: leniency 1 - exp(-K T), K in (0, 1000]\n"
    "    --lenient-beta B      Lenient: temperature decay, in [0, 1]\n";

static const char *const CA_PROB_W[] = {"policy", "boltzmann", NULL};
static const int CA_PROB_V[] = {CA_PROB_POLICY, CA_PROB_BOLTZMANN};
static const char *const BASELINE_W[] = {"zero", "uniform", NULL};
static const int ZERO_ONE[] = {0, 1};
_Static_assert(sizeof(ca_prob_t) == sizeof(int), "word settings are stored as int");
/* (0, X] ranges start at 1e-9. */
#define CP(field) offsetof(coord_params_t, field)
static const cli_setting_t COORD_SETTINGS[] = {
    {"ca-prob", CLI_SET_WORD, 0, 0, CP(ca_prob), CA_PROB_W, CA_PROB_V},
    {"ca-tau", CLI_SET_DOUBLE, 1e-9, 1e6, CP(ca_tau), NULL, NULL},
    {"ca-baseline", CLI_SET_WORD, 0, 0, CP(ca_uniform_baseline), BASELINE_W, ZERO_ONE},
    {"ca-floor", CLI_SET_DOUBLE, 0.0, 1.0, CP(ca_floor), NULL, NULL},
    {"ca-sigma0", CLI_SET_DOUBLE, 0.0, 1.0, CP(ca_sigma0), NULL, NULL},
    {"lenient-k", CLI_SET_DOUBLE, 1e-9, 1000.0, CP(lenient_k), NULL, NULL},
    {"lenient-beta", CLI_SET_DOUBLE, 0.0, 1.0, CP(lenient_beta), NULL, NULL},
    {NULL, CLI_SET_INT, 0, 0, 0, NULL, NULL}};
#undef CP

int train_coord_option(train_config_t *cfg, const char *name, const char *v)
{
    coord_params_t *p = &cfg->coord;
    int is_ca = !strncmp(name, "ca-", 3), is_len = !strncmp(name, "lenient-", 8);
    if (!is_ca && !is_len)
        return 1;
    int found = 0;
    for (int i = 0; train_coord_option_names[i]; i++)
        found |= !strcmp(name, train_coord_option_names[i]);
    if (!found)
        return 1;
    int kind = train_coord_kind(cfg->scheme);
    if ((is_ca && kind != COORD_CA_DEC && kind != COORD_CA_INC) ||
        (is_len && kind != COORD_LENIENT)) {
        fprintf(stderr, "drl-train: --%s applies to scheme%s only, not to %s\n", name,
                is_ca ? "s drl-ca and drl-ca-inc" : " drl-lenient", cfg->scheme);
        return -1;
    }
    return cli_apply_setting("drl-train", COORD_SETTINGS, p, name, v);
}

long train_coord_cells(const train_config_t *cfg)
{
    if (cfg->coord.kind != COORD_LENIENT)
        return 0;
    long cells = 0;
    for (int i = 0; i < cfg->nagents; i++)
        cells += (long)cfg->agents[i].nactions * cfg->grid.nfeatures;
    return cells;
}
