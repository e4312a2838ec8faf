#include "train_coord.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

static int num(const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(v, &end);
    if (errno || end == v || *end || !(d >= lo && d <= hi))
        return -1;
    *out = d;
    return 0;
}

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
    double d;
#define BAD(msg)                                                   \
    do {                                                           \
        fprintf(stderr, "drl-train: --%s %s: %s\n", name, v, msg); \
        return -1;                                                 \
    } while (0)
    if (!strcmp(name, "ca-prob")) {
        if (!strcmp(v, "policy")) p->ca_prob = CA_PROB_POLICY;
        else if (!strcmp(v, "boltzmann")) p->ca_prob = CA_PROB_BOLTZMANN;
        else BAD("wants policy or boltzmann");
    } else if (!strcmp(name, "ca-tau")) {
        if (num(v, 1e-9, 1e6, &d)) BAD("wants a temperature in (0, 1e6]");
        p->ca_tau = d;
    } else if (!strcmp(name, "ca-baseline")) {
        if (!strcmp(v, "zero")) p->ca_uniform_baseline = 0;
        else if (!strcmp(v, "uniform")) p->ca_uniform_baseline = 1;
        else BAD("wants zero or uniform");
    } else if (!strcmp(name, "ca-floor")) {
        if (num(v, 0.0, 1.0, &d)) BAD("wants a value in [0, 1]");
        p->ca_floor = d;
    } else if (!strcmp(name, "ca-sigma0")) {
        if (num(v, 0.0, 1.0, &d)) BAD("wants a value in [0, 1]");
        p->ca_sigma0 = d;
    } else if (!strcmp(name, "lenient-k")) {
        if (num(v, 1e-9, 1000.0, &d)) BAD("wants a gain in (0, 1000]");
        p->lenient_k = d;
    } else if (!strcmp(name, "lenient-beta")) {
        if (num(v, 0.0, 1.0, &d)) BAD("wants a decay in [0, 1]");
        p->lenient_beta = d;
    }
#undef BAD
    return 0;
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
