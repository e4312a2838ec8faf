/* Ball-dribbling for drl-train (beyond the 2016 paper): an omnidirectional robot (vx, vy,
 * vtheta) drives a ball past a line (sim/dribbling.h). DRL is three agents, one per velocity,
 * each with 17 actions and its own reward; CRL over the full 17^3 = 4913 joint actions is
 * refused with its memory bill; a coarse CRL over 5 x 5 x 5 = 125 joint actions learns the sum
 * of the three rewards. Every learning default of the problem lives in this file.
 *
 * Learning settings (the authors' tuned values for their dribbling problem where they exist):
 *   DRL-Independent alpha 0.5, lambda 0.9, softmax tau0 70, dec 6; DRL-CA alpha 0.2, lambda 0.8,
 *   tau0 11, dec 7, sigma = clip(1 - min p, 1e-3, 1); DRL-Lenient alpha 0.1, lambda 0.9, k 1.5,
 *   beta 0.9, tau0 70, dec 6. Chosen here (not known from the authors): gamma 0.99, replacing
 *   traces (their dribbling code replaced), Gaussian RBF features with sigma half the spacing on
 *   their 13 x 9 x 9 grid (they used the nearest grid point, a table), normalised Q, our softmax
 *   schedule tau0 exp(-dec e / E) on exp(Q / tau) (theirs differs), DRL-CA-Inc with CA's values,
 *   coarse CRL with DRL-Independent's values. 2000 episodes per run as the authors. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "problem.h"
#include "problem_field.h"
#include "sim/dribbling.h"

typedef struct {
    dribbling_preset_t preset;
} dribbling_problem_t;

static dribbling_problem_t g_params;

/* preset_of, set_option, env_create, env_destroy, poses, control_period_s (problem_field.h). */
PROBLEM_FIELD_HOOKS(dribbling);

#define DEG (3.14159265358979323846 / 180.0)

static double level(int k, int n, double lo, double hi) { return lo + (hi - lo) * k / (n - 1); }

static const double LO[3] = {0.0, -0.04, -40.0 * DEG}, HI[3] = {0.1, 0.04, 40.0 * DEG};
static const char *const NAMES[3] = {"vx", "vy", "vtheta"};

static int configure(train_config_t *cfg, const char *scheme, const char *preset, char *msg,
                     size_t n)
{
    if (strcmp(preset, "paper") != 0)
        return problem_fail(msg, n,
                            "unknown preset (dribbling has: paper, the authors' later settings)");
    g_params.preset = dribbling_default_preset();
    cfg->problem_params = &g_params;
    int kind = coord_kind_parse(scheme);
    double alpha = 0.5, lambda = 0.9, tau0 = 70.0, dec = 6.0;
    memset(cfg->agents, 0, sizeof cfg->agents);
    if (kind >= 0) {
        cfg->nagents = 3;
        for (int m = 0; m < 3; m++) {
            rl_agent_spec_t *sp = &cfg->agents[m];
            problem_agent_1d(sp, NAMES[m], 17, m, m);
            for (int a = 0; a < 17; a++)
                sp->value[a][0] = level(a, 17, LO[m], HI[m]);
        }
        cfg->coord = coord_defaults((coord_kind_t)kind);
        cfg->coord.ca_floor = 1e-3;
        if (kind == COORD_CA_DEC || kind == COORD_CA_INC) {
            alpha = 0.2;
            lambda = 0.8;
            tau0 = 11.0;
            dec = 7.0;
        } else if (kind == COORD_LENIENT) {
            alpha = 0.1;
            cfg->coord.lenient_k = 1.5;
            cfg->coord.lenient_beta = 0.9;
        }
    } else if (strcmp(scheme, "crl5") == 0) {
        cfg->nagents = 1;
        rl_agent_spec_t *j = &cfg->agents[0];
        snprintf(j->name, sizeof j->name, "joint");
        j->nactions = 125;
        j->ncomp = 3;
        for (int c = 0; c < 3; c++)
            j->comp[c] = c;
        j->reward_index = 3; /* the sum of the three agents' rewards */
        for (int a = 0; a < 125; a++) {
            j->value[a][0] = level(a / 25, 5, LO[0], HI[0]);
            j->value[a][1] = level(a / 5 % 5, 5, LO[1], HI[1]);
            j->value[a][2] = level(a % 5, 5, LO[2], HI[2]);
        }
    } else if (strcmp(scheme, "crl17") == 0) {
        return problem_fail(msg, n,
                            "crl17 would need 17^3 = 4913 joint actions x 1053 features = 5173389 "
                            "Q cells (20.7 MB of float weights and 20.7 MB of traces per run, all "
                            "read and written at every step), against 3 x 17 x 1053 = 53703 for "
                            "DRL; drl-train holds at most 128 actions per agent: use crl5 (5 x 5 "
                            "x 5 = 125 joint actions)");
    } else {
        return problem_fail(msg, n,
                            "unknown scheme (dribbling has: drl, drl-ca, drl-ca-inc, drl-lenient, "
                            "crl5; crl17 only as a memory bill)");
    }
    cfg->ncmd = DRIBBLING_NCMD;
    problem_sarsa_softmax(cfg, alpha, lambda, 0.99, SARSA_TRACE_REPLACE, tau0, dec);
    rbf_grid_init(&cfg->grid);
    rbf_grid_add_uniform(&cfg->grid, 13, 0.0, 0.6, 0.5);
    rbf_grid_add_uniform(&cfg->grid, 9, -40.0 * DEG, 40.0 * DEG, 0.5);
    rbf_grid_add_uniform(&cfg->grid, 9, -40.0 * DEG, 40.0 * DEG, 0.5);
    cfg->dim_names[0] = "rho";
    cfg->dim_names[1] = "gamma";
    cfg->dim_names[2] = "phi";
    cfg->runs = 25;
    cfg->exp.episodes = 2000;
    cfg->exp.max_steps = g_params.preset.max_steps + 1; /* the simulator ends episodes itself */
    cfg->threshold = 100.0 - 23.30; /* the authors' DRL-Independent fitness 23.30 */
    cfg->final_window = 600;        /* the last 30 % of 2000 episodes */
    cfg->index_name = "100 - fitness, fitness = (100 - % max forward speed + % faulty steps) / 2";
    return RL_OK;
}

static void paper_index(const train_config_t *cfg, const exp_episode_t *rec, int n,
                        double *index)
{
    (void)cfg;
    /* The global return is built so that return / steps = 100 - fitness (sim/dribbling.h). */
    for (int e = 0; e < n; e++)
        index[e] = rec[e].steps > 0 ? rec[e].global_return / rec[e].steps : 0.0;
}

const problem_t problem_dribbling = {
    .name = "dribbling",
    .schemes = "drl|drl-ca|drl-ca-inc|drl-lenient|crl5",
    .presets = "paper",
    .configure = configure,
    .options_help = "  dribbling options:\n"
                    "    --noise on|off        multiplicative actuator noise (default on)\n",
    .paper_index = paper_index,
    PROBLEM_FIELD_ENTRIES,
};
