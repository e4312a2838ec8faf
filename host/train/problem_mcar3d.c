/* The 3-D mountain car for drl-train: the paper's Table 2 as the preset `paper`, following the
 * authors' code (quirks included; README.md, "Fidelity"), and `textbook` with the Taylor / RL-Library
 * conventions. Every default of this problem lives in this file. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "problem.h"
#include "sim/mcar3d.h"

typedef struct {
    mcar3d_params_t car;
} mcar3d_problem_t;

/* One static copy per process: drl-train configures one problem once. */
static mcar3d_problem_t g_params;

static void spec_axis(rl_agent_spec_t *sp, const char *name, int comp, int reward_index)
{
    problem_agent_1d(sp, name, 3, comp, reward_index);
    /* {Neutral, minus, plus}: West/East for x, South/North for y (the paper's order). */
    sp->value[0][0] = 0.0;
    sp->value[1][0] = -1.0;
    sp->value[2][0] = 1.0;
}

static void spec_joint(rl_agent_spec_t *sp, int nine)
{
    /* CRL-5a: Neutral, West, East, South, North. CRL-9a adds the four diagonals. */
    static const double five[5][2] = {{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    static const double nine_a[9][2] = {{0, 0},  {-1, 0}, {-1, 1}, {0, 1},  {1, 1},
                                        {1, 0},  {1, -1}, {0, -1}, {-1, -1}};
    memset(sp, 0, sizeof *sp);
    snprintf(sp->name, sizeof sp->name, "joint");
    sp->nactions = nine ? 9 : 5;
    sp->ncomp = 2;
    sp->comp[0] = 0;
    sp->comp[1] = 1;
    sp->reward_index = -1;
    for (int a = 0; a < sp->nactions; a++)
        for (int j = 0; j < 2; j++)
            sp->value[a][j] = nine ? nine_a[a][j] : five[a][j];
}

static int configure(train_config_t *cfg, const char *scheme, const char *preset, char *msg,
                     size_t n)
{
    int paper;
    if (strcmp(preset, "paper") == 0)
        paper = 1;
    else if (strcmp(preset, "textbook") == 0)
        paper = 0;
    else
        return problem_fail(msg, n, "unknown preset (mcar3d has: paper, textbook)");

    /* Table 2: DRL alpha 0.2, CRL-5a 0.25, CRL-9a 0.2; lambda 0.95, epsilon 0.06 for all.
     * The coordinated DRL schemes (beyond the paper) take the values the authors' hill climbing
     * found for their joint-state agents: DRL-CA alpha 0.2, epsilon 0.05; DRL-CA-Inc alpha 0.3,
     * epsilon 0.02; DRL-Lenient alpha 0.15, epsilon 0.10, k 3, beta 0.75; lambda 0.95 for all. */
    int kind = coord_kind_parse(scheme);
    double epsilon0 = 0.06;
    if (kind >= 0) {
        cfg->nagents = 2;
        spec_axis(&cfg->agents[0], "x", 0, 0);
        spec_axis(&cfg->agents[1], "y", 1, 1);
        cfg->sarsa.alpha = 0.2;
        cfg->coord = coord_defaults((coord_kind_t)kind);
        if (kind == COORD_CA_DEC) {
            epsilon0 = 0.05;
        } else if (kind == COORD_CA_INC) {
            cfg->sarsa.alpha = 0.3;
            epsilon0 = 0.02;
        } else if (kind == COORD_LENIENT) {
            cfg->sarsa.alpha = 0.15;
            epsilon0 = 0.10;
            cfg->coord.lenient_k = 3.0;
            cfg->coord.lenient_beta = 0.75;
        }
    } else if (strcmp(scheme, "crl5") == 0) {
        cfg->nagents = 1;
        spec_joint(&cfg->agents[0], 0);
        cfg->sarsa.alpha = 0.25;
    } else if (strcmp(scheme, "crl9") == 0) {
        cfg->nagents = 1;
        spec_joint(&cfg->agents[0], 1);
        cfg->sarsa.alpha = 0.2;
    } else {
        return problem_fail(msg, n,
                            "unknown scheme (mcar3d has: drl, drl-ca, drl-ca-inc, drl-lenient, "
                            "crl5, crl9)");
    }
    cfg->ncmd = 2;
    cfg->sarsa.lambda = 0.95;
    cfg->sarsa.gamma = 0.99;
    cfg->sarsa.trace = SARSA_TRACE_ACCUMULATE;
    /* The authors' Table 2 code applies the trace step twice, both before the weight step. */
    cfg->sarsa.double_trace = paper ? SARSA_DOUBLE_BEFORE : SARSA_DOUBLE_OFF;
    cfg->sarsa.trace_normalised = !paper; /* the authors' traces get the raw features */

    g_params.car = paper ? mcar3d_params_paper() : mcar3d_params_textbook();
    cfg->problem_params = &g_params;

    /* 9 x 6 x 9 x 6 Gaussians over [x, xdot, y, ydot], both ends included, sigma half the
     * spacing (0.1125 for positions, 0.014 for speeds); normalised Q. */
    const mcar3d_params_t *c = &g_params.car;
    rbf_grid_init(&cfg->grid);
    rbf_grid_add_uniform(&cfg->grid, 9, c->pos_min, c->pos_max, 0.5);
    rbf_grid_add_uniform(&cfg->grid, 6, -c->vel_max, c->vel_max, 0.5);
    rbf_grid_add_uniform(&cfg->grid, 9, c->pos_min, c->pos_max, 0.5);
    rbf_grid_add_uniform(&cfg->grid, 6, -c->vel_max, c->vel_max, 0.5);
    cfg->dim_names[0] = "x";
    cfg->dim_names[1] = "xdot";
    cfg->dim_names[2] = "y";
    cfg->dim_names[3] = "ydot";
    /* --features compact's default support here: 1.5 spacings learn as the dense grid does
     * (DRL, 100 runs: final index -206.7 +- 4.0 against -207.5 +- 4.0), 1 ends about 25 worse
     * (README, "Compact features"). */
    cfg->features.support = 1.5;

    cfg->runs = 25;
    cfg->exp.episodes = 300;
    cfg->exp.max_steps = 5000;
    cfg->exp.explore = EXPLORE_EGREEDY;
    cfg->exp.epsilon0 = epsilon0;
    cfg->exp.epsilon_decay = 0.99;
    cfg->exp.terminal_bootstrap = paper; /* the authors do not zero the goal's next value */
    cfg->exp.giveup_total_steps = paper ? (long)(5000.0 * 300 / 2.5) : 0;
    cfg->threshold = -240.91;
    cfg->final_window = 100;
    cfg->authors_window = 0.7; /* MC3D_run.m: ceil(0.7 * 300) = 210 .. 300, Table 2's numbers */
    cfg->report_joint = 1;
    cfg->index_name = cfg->nagents > 1 ? "mean of the agents' own returns (the paper's DRL index)"
                                       : "episode return";
    return RL_OK;
}

/* A whole, finite number (no blanks, nothing after it). */
static int strict_real(const char *s, double *out)
{
    char *end;
    if (!*s || isspace((unsigned char)*s))
        return -1;
    double v = strtod(s, &end);
    if (*end || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static int set_option(train_config_t *cfg, const char *name, const char *value, char *msg,
                      size_t n)
{
    mcar3d_params_t *c = &((mcar3d_problem_t *)cfg->problem_params)->car;
    if (strcmp(name, "friction") == 0) {
        double f;
        if (strict_real(value, &f) || !(f > 0.0 && f <= 1.0))
            return problem_fail(msg, n,
                                "--friction wants a speed factor in (0, 1] (authors 0.999, "
                                "textbook 1)");
        c->friction = f;
    } else if (strcmp(name, "wall") == 0) {
        if (strcmp(value, "either") == 0)
            c->wall = MCAR3D_WALL_EITHER;
        else if (strcmp(value, "outward") == 0)
            c->wall = MCAR3D_WALL_OUTWARD;
        else
            return problem_fail(msg, n, "--wall wants either (authors) or outward (RL-Library)");
    } else if (strcmp(name, "start-noise") == 0) {
        double f;
        if (strict_real(value, &f) || !(f >= 0.0 && f < 0.5))
            return problem_fail(msg, n,
                                "--start-noise wants a half-width in [0, 0.5) (RL-Library 0.005)");
        c->start_noise = f;
    } else if (strcmp(name, "normalise-command") == 0) {
        return problem_on_off(name, value, &c->normalise_command, msg, n);
    } else if (strcmp(name, "reward") == 0) {
        /* Beyond the paper: what each DRL agent learns from. own (the paper's): -1 per step
         * until its own coordinate is at the goal; shared: the joint-goal reward, -1 per step
         * until both are (what CRL learns from and is scored by); shaped: the mean of the two
         * (mcar3d_reward), so each agent keeps its own signal and is paid for the joint goal. */
        int kind;
        if (strcmp(value, "own") == 0)
            kind = 0;
        else if (strcmp(value, "shared") == 0)
            kind = 1;
        else if (strcmp(value, "shaped") == 0)
            kind = 2;
        else
            return problem_fail(msg, n, "--reward wants own (the paper's), shared (the "
                                        "joint-goal reward for every agent) or shaped (the mean "
                                        "of the agent's own and the joint-goal reward)");
        if (cfg->nagents < 2)
            return problem_fail(msg, n, "--reward applies to the DRL schemes only (CRL's one "
                                        "agent learns from the joint-goal reward already)");
        for (int i = 0; i < cfg->nagents; i++)
            cfg->agents[i].reward_index = kind == 1 ? -1 : kind == 2 ? MCAR3D_REWARD_SHAPED + i : i;
        cfg->reward_kind = kind;
    } else {
        return RL_ERR_UNKNOWN;
    }
    return RL_OK;
}

static void *env_create(const train_config_t *cfg, env_t *env)
{
    mcar3d_t *car = malloc(sizeof *car);
    if (!car)
        return NULL;
    mcar3d_init(car, &((const mcar3d_problem_t *)cfg->problem_params)->car);
    *env = mcar3d_env(car);
    return car;
}

static void env_destroy(void *handle) { free(handle); }

static void paper_index(const train_config_t *cfg, const exp_episode_t *rec, int n,
                        double *index)
{
    /* The authors score DRL by the mean of the agents' own returns and CRL by the episode
     * return; the joint-goal return of DRL is kept in global_return for a fair comparison. */
    for (int e = 0; e < n; e++) {
        if (cfg->nagents == 1) {
            index[e] = rec[e].global_return;
        } else {
            double s = 0.0;
            for (int i = 0; i < cfg->nagents; i++)
                s += rec[e].agent_return[i];
            index[e] = s / cfg->nagents;
        }
    }
}

/* The mountain car has no physical time; its steps are replayed 20 ms apart (50 Hz). */
static double control_period_s(const train_config_t *cfg)
{
    (void)cfg;
    return 0.02;
}

static const char *const option_names[] = {"friction", "wall", "start-noise",
                                           "normalise-command", "reward", NULL};

const problem_t problem_mcar3d = {
    .name = "mcar3d",
    .schemes = "drl|drl-ca|drl-ca-inc|drl-lenient|crl5|crl9",
    .presets = "paper|textbook",
    .configure = configure,
    .set_option = set_option,
    .options_help =
        "  mcar3d options:\n"
        "    --friction F          speed factor per step (paper preset 0.999, textbook 1)\n"
        "    --wall either|outward zero the speed at either bound (paper) or only moving out\n"
        "    --start-noise H       uniform start offset half-width (default 0; RL-Library 0.005)\n"
        "    --normalise-command on|off  scale diagonal commands to unit norm (default on)\n"
        "    --reward own|shared|shaped  DRL agents learn from their own coordinate's reward\n"
        "                          (paper), all from the joint-goal reward (shared), or from\n"
        "                          the mean of the two (shaped)\n",
    .option_names = option_names,
    .env_create = env_create,
    .env_destroy = env_destroy,
    .control_period_s = control_period_s,
    .paper_index = paper_index,
};
