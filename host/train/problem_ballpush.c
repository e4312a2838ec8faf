/* Ball-pushing for drl-train: the paper's Table 3 schemes over the Box2D MiaBot Pro field. The
 * world and the task come from the simulator's preset (sim/ballpush_preset.h); how it is learnt
 * (RBF grid, action counts, learning parameters) is set here. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "problem.h"
#include "problem_field.h"
#include "sim/ballpush.h"
#include "sim/ballpush_preset.h"

#define DEG (3.14159265358979323846 / 180.0)

/* Learning parameters of one scheme (Table 3). Softmax: tau = tau0 * exp(-tau_dec * e / E). */
typedef struct {
    double alpha;
    double lambda;
    double tau0;
    double tau_dec;
    int vl_levels; /* v_l actions, evenly spaced over [vl_min, vl_max], both ends included */
} ballpush_scheme_params_t;

/* How the paper learns ball-pushing (Table 3). */
typedef struct {
    double discount;              /* SARSA gamma; 0.99 (the authors' code hard-codes it) */
    int episodes;                 /* per run; 1000 */
    int runs;                     /* 25 */
    ballpush_scheme_params_t drl; /* alpha 0.3, lambda 0.9, tau0 1, dec 10, 7 v_l levels */
    ballpush_scheme_params_t crl; /* alpha 0.5, lambda 0.9, tau0 2, dec 7, 5 v_l levels */
} ballpush_learning_t;

static ballpush_learning_t paper_learning(void)
{
    return (ballpush_learning_t){
        .discount = 0.99,
        .episodes = 1000,
        .runs = 25,
        .drl = {.alpha = 0.3, .lambda = 0.9, .tau0 = 1.0, .tau_dec = 10.0, .vl_levels = 7},
        .crl = {.alpha = 0.5, .lambda = 0.9, .tau0 = 2.0, .tau_dec = 7.0, .vl_levels = 5},
    };
}

/* The Gaussian RBF grid over [rho, gamma, phi, v_w], 5 cores each: rho and v_w evenly spaced
 * over the state ranges; gamma and phi at the authors' -45, -15, 0, 15, 45 deg, denser near 0
 * where aligning needs resolution. Every sigma is 0.5 * range / (n - 1) (the authors'
 * mountain-car convention): 0.125 m, 11.25 deg, 11.25 deg, 2.5 deg/s. */
static int ballpush_grid(const ballpush_preset_t *p, rbf_grid_t *g)
{
    static const double ang_deg[5] = {-45, -15, 0, 15, 45};
    rbf_grid_init(g);
    for (int d = 0; d < BALLPUSH_NSTATE; d++) {
        double lo = p->state_lo[d], hi = p->state_hi[d], c[5], s[5];
        for (int k = 0; k < 5; k++) {
            int angle = d == BALLPUSH_GAMMA || d == BALLPUSH_PHI;
            c[k] = angle ? ang_deg[k] * DEG : lo + (hi - lo) * k / 4;
            s[k] = angle ? 0.5 * 90.0 / 4 * DEG : 0.5 * (hi - lo) / 4;
        }
        int st = rbf_grid_add_explicit(g, 5, c, s);
        if (st != RL_OK)
            return st;
    }
    return RL_OK;
}

typedef struct {
    ballpush_preset_t preset;
    ballpush_learning_t learn;
} ballpush_problem_t;

static ballpush_problem_t g_params;

/* preset_of, set_option, env_create, env_destroy, poses, control_period_s (problem_field.h). */
PROBLEM_FIELD_HOOKS(ballpush);

/* The `authors` preset: where the authors' ball-pushing code differs from the paper's text.
 * A square 800 mm field with the goal centre on the middle of one side and the ball 200 mm in
 * front of it, a 60 mm/s linear speed cap, 5 v_l actions for DRL as for CRL (every saved DRL
 * policy of theirs has 5), their steeper softmax schedule and the zeroed first update of every
 * episode (set in configure). The start poses are not in their saved files: the paper's (robot
 * behind the ball, bearing within 45 deg) with the distance capped at 0.45 m so that every
 * start lies inside the smaller field. DRL's tau0 is 1 (their 2016 rerun; 1.1 in 2015). */
static void authors_conventions(ballpush_preset_t *p, ballpush_learning_t *l)
{
    p->field_length = 0.8;
    p->field_width = 0.8;
    p->target_x = p->field_length / 2;
    p->target_y = 0.0;
    p->ball_start_x = p->field_length / 2 - 0.2;
    p->ball_start_y = 0.0;
    p->start_dist_max = 0.45;
    p->vl_max = 0.06;
    l->drl.vl_levels = 5;
}

static int configure(train_config_t *cfg, const char *scheme, const char *preset, char *msg,
                     size_t n)
{
    int authors = strcmp(preset, "authors") == 0;
    if (strcmp(preset, "paper") != 0 && !authors)
        return problem_fail(msg, n, "unknown preset (ballpush has: paper, authors)");
    ballpush_preset_t *p = &g_params.preset;
    ballpush_learning_t *l = &g_params.learn;
    *p = ballpush_default_preset();
    *l = paper_learning();
    if (authors)
        authors_conventions(p, l);
    cfg->problem_params = &g_params;
    const ballpush_scheme_params_t *sp;
    static ballpush_scheme_params_t coord_sp;
    int kind = coord_kind_parse(scheme);
    if (kind >= 0) {
        /* The coordinated DRL schemes (beyond the paper) take the authors' tuned values for
         * ball-pushing: DRL-CA alpha 0.4, lambda 0.95, tau0 1.1, dec 10; DRL-CA-Inc alpha 0.3,
         * lambda 0.95, tau0 0.5, dec 13; DRL-Lenient alpha 0.2, lambda 0.95, k 1, beta 0.6 with
         * DRL's softmax schedule. CA subtracts the uniform probability 1/|A_m| (their
         * ball-pushing form). Everything else (v_l levels, RBF grid) is DRL's. */
        coord_sp = l->drl;
        cfg->coord = coord_defaults((coord_kind_t)kind);
        cfg->coord.ca_uniform_baseline = 1;
        if (kind == COORD_CA_DEC) {
            coord_sp.alpha = 0.4;
            coord_sp.lambda = 0.95;
            coord_sp.tau0 = 1.1;
            coord_sp.tau_dec = 10.0;
        } else if (kind == COORD_CA_INC) {
            coord_sp.alpha = 0.3;
            coord_sp.lambda = 0.95;
            coord_sp.tau0 = 0.5;
            coord_sp.tau_dec = 13.0;
        } else if (kind == COORD_LENIENT) {
            coord_sp.alpha = 0.2;
            coord_sp.lambda = 0.95;
            cfg->coord.lenient_k = 1.0;
            cfg->coord.lenient_beta = 0.6;
        }
        sp = &coord_sp;
        /* Agent v_l sets the linear speed, agent a_w the angular acceleration; one common
         * reward (the env reports it once per agent). */
        cfg->nagents = 2;
        rl_agent_spec_t *v = &cfg->agents[0], *w = &cfg->agents[1];
        memset(cfg->agents, 0, sizeof cfg->agents);
        problem_agent_1d(v, "v_l", sp->vl_levels, BALLPUSH_CMD_VL, 0);
        for (int a = 0; a < v->nactions; a++)
            v->value[a][0] = ballpush_preset_vl_level(p, sp->vl_levels, a);
        problem_agent_1d(w, "a_w", p->aw_levels, BALLPUSH_CMD_AW, 1);
        for (int a = 0; a < w->nactions; a++)
            w->value[a][0] = ballpush_preset_aw_level(p, a);
    } else if (strcmp(scheme, "crl") == 0) {
        sp = &l->crl;
        /* One agent over the joint list v_l x a_w (5 x 3 = 15 actions). */
        cfg->nagents = 1;
        rl_agent_spec_t *j = &cfg->agents[0];
        memset(j, 0, sizeof *j);
        snprintf(j->name, sizeof j->name, "joint");
        j->nactions = sp->vl_levels * p->aw_levels;
        j->ncomp = 2;
        j->comp[0] = BALLPUSH_CMD_VL;
        j->comp[1] = BALLPUSH_CMD_AW;
        j->reward_index = -1;
        if (j->nactions > RL_MAX_ACTIONS)
            return problem_fail(msg, n, "too many joint actions");
        for (int a = 0; a < j->nactions; a++) {
            j->value[a][0] = ballpush_preset_vl_level(p, sp->vl_levels, a / p->aw_levels);
            j->value[a][1] = ballpush_preset_aw_level(p, a % p->aw_levels);
        }
    } else {
        return problem_fail(msg, n,
                            "unknown scheme (ballpush has: drl, drl-ca, drl-ca-inc, drl-lenient, "
                            "crl)");
    }
    cfg->ncmd = BALLPUSH_NCMD;
    problem_sarsa_softmax(cfg, sp->alpha, sp->lambda, l->discount, SARSA_TRACE_ACCUMULATE,
                          sp->tau0, sp->tau_dec);
    if (ballpush_grid(p, &cfg->grid) != RL_OK)
        return problem_fail(msg, n, "the RBF grid is invalid");
    cfg->dim_names[0] = "rho";
    cfg->dim_names[1] = "gamma";
    cfg->dim_names[2] = "phi";
    cfg->dim_names[3] = "v_w";
    cfg->runs = l->runs;
    cfg->exp.episodes = l->episodes;
    cfg->exp.max_steps = p->max_steps;
    cfg->exp.tau_schedule = authors ? TAU_SCHEDULE_AUTHORS : TAU_SCHEDULE_PAPER;
    cfg->exp.zero_first_update = authors;
    cfg->threshold = 37.98;
    cfg->final_window = 1; /* the index is already cumulative: its last value */
    cfg->index_name = "% of episodes so far that scored (the paper's index)";
    return RL_OK;
}

static void paper_index(const train_config_t *cfg, const exp_episode_t *rec, int n,
                        double *index)
{
    (void)cfg;
    int goals = 0;
    for (int e = 0; e < n; e++) {
        goals += rec[e].goal != 0;
        index[e] = 100.0 * goals / (e + 1);
    }
}

const problem_t problem_ballpush = {
    .name = "ballpush",
    .schemes = "drl|drl-ca|drl-ca-inc|drl-lenient|crl",
    .presets = "paper|authors",
    .configure = configure,
    .options_help = "  ballpush options:\n"
                    "    --noise on|off        observation and actuation noise (default on)\n",
    .paper_index = paper_index,
    PROBLEM_FIELD_ENTRIES,
};
