#include "train_features.h"

#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

const char *const train_features_option_names[] = {"features", "support", "tilings",
                                                   "tile-width", "trace-cutoff", NULL};

const char train_features_help[] =
    "  features (default gauss, the paper's dense Gaussian RBFs):\n"
    "    --features gauss|compact|tiles  compact: each Gaussian truncated at --support grid\n"
    "                          spacings and shifted to 0 there; tiles: --tilings offset tilings\n"
    "                          of --tile-width spacings; both train through the active\n"
    "                          features only, with a sparse trace list\n"
    "    --support R           compact: support radius in grid spacings, (0.5, 8] (default 1,\n"
    "                          mcar3d 1.5)\n"
    "    --tilings N           tiles: tilings, 1..64 (default 8)\n"
    "    --tile-width W        tiles: tile width in grid spacings, (0, 64] (default 2)\n"
    "    --trace-cutoff C      compact kinds: traces below C (times the trace gain) are\n"
    "                          dropped where the trace list is walked (each time the\n"
    "                          common decay falls below 1/256), [0, 1] (default 0.01)\n";

static const char *const KIND_W[] = {"gauss", "compact", "tiles", NULL};
static const int KIND_V[] = {RBF_GAUSS, RBF_COMPACT, RBF_TILES};
_Static_assert(sizeof(rbf_kind_t) == sizeof(int), "word settings are stored as int");
#define TF(field) offsetof(train_features_t, field)
static const cli_setting_t FEATURE_SETTINGS[] = {
    {"features", CLI_SET_WORD, 0, 0, TF(kind), KIND_W, KIND_V},
    {"support", CLI_SET_DOUBLE, 0.500001, 8.0, TF(support), NULL, NULL},
    {"tilings", CLI_SET_INT, 1, RBF_MAX_TILINGS, TF(tilings), NULL, NULL},
    {"tile-width", CLI_SET_DOUBLE, 1e-6, 64.0, TF(tile_width), NULL, NULL},
    {"trace-cutoff", CLI_SET_DOUBLE, 0.0, 1.0, TF(trace_cutoff), NULL, NULL},
    {NULL, CLI_SET_INT, 0, 0, 0, NULL, NULL}};
#undef TF

void train_features_defaults(train_config_t *cfg)
{
    cfg->features = (train_features_t){RBF_GAUSS, TRAIN_FEATURES_SUPPORT, TRAIN_FEATURES_TILINGS,
                                       TRAIN_FEATURES_TILE_WIDTH, TRAIN_FEATURES_TRACE_CUTOFF, 0};
}

int train_features_option(train_config_t *cfg, const char *name, const char *v)
{
    for (int i = 0; train_features_option_names[i]; i++)
        if (!strcmp(name, train_features_option_names[i])) {
            int st = cli_apply_setting("drl-train", FEATURE_SETTINGS, &cfg->features, name, v);
            if (st == 0 && i > 0)
                cfg->features.given |= 1 << i;
            return st;
        }
    return 1;
}

/* Evenly spaced cores from the first centre to the last, each keeping its width. */
static int make_uniform(rbf_grid_t *g)
{
    rbf_grid_t u;
    rbf_grid_init(&u);
    u.normalised = g->normalised;
    for (int d = 0; d < g->ndims; d++) {
        int n = g->ncores[d];
        double c[RBF_MAX_CORES], lo = g->centre[d][0], hi = g->centre[d][n - 1];
        for (int k = 0; k < n; k++)
            c[k] = k == n - 1 ? hi : lo + k * (hi - lo) / (n - 1);
        if (rbf_grid_add_explicit(&u, n, c, g->sigma[d]) != RL_OK)
            return -1;
    }
    *g = u;
    return 0;
}

int train_features_apply(train_config_t *cfg, char *msg, size_t n)
{
    const train_features_t *f = &cfg->features;
    /* Bit i of given: option i of train_features_option_names; which kind uses it. */
    static const int used_by[] = {-1, RBF_COMPACT, RBF_TILES, RBF_TILES, -2};
    for (int i = 1; train_features_option_names[i]; i++) {
        if (!(f->given >> i & 1))
            continue;
        int ok = used_by[i] == -2 ? f->kind != RBF_GAUSS : used_by[i] == (int)f->kind;
        if (!ok) {
            snprintf(msg, n, "--%s does not apply to --features %s", train_features_option_names[i],
                     rbf_kind_name(f->kind));
            return -1;
        }
    }
    if (f->kind == RBF_GAUSS)
        return 0;
    if (make_uniform(&cfg->grid) != 0) {
        snprintf(msg, n, "the grid cannot be evenly spaced");
        return -1;
    }
    int st = f->kind == RBF_COMPACT ? rbf_grid_set_compact(&cfg->grid, f->support)
                                    : rbf_grid_set_tiles(&cfg->grid, f->tilings, f->tile_width);
    if (st != RL_OK) {
        snprintf(msg, n, "--features %s: %s", rbf_kind_name(f->kind),
                 st == RL_ERR_LIMIT ? "too many features (fewer tilings, wider tiles or a "
                                      "smaller support)"
                                    : "the grid does not take these parameters");
        return -1;
    }
    cfg->sarsa.sparse_traces = 1;
    cfg->sarsa.trace_cutoff = f->trace_cutoff;
    return 0;
}

void train_features_describe(const train_config_t *cfg, char *buf, size_t n)
{
    const train_features_t *f = &cfg->features;
    if (f->kind == RBF_COMPACT)
        snprintf(buf, n, "compact, support %g spacings, trace cut-off %g, at most %d active",
                 f->support, f->trace_cutoff, cfg->grid.max_active);
    else if (f->kind == RBF_TILES)
        snprintf(buf, n, "tiles, %d tilings of %g spacings, trace cut-off %g, %d features",
                 f->tilings, f->tile_width, f->trace_cutoff, cfg->grid.nfeatures);
    else
        snprintf(buf, n, "gauss (dense), %d features", cfg->grid.nfeatures);
}
