/* drl-eval: greedy evaluation of trained policies (.qtab), the paper's "best of the 25 final
 * policies over 1000 new episodes", and a random-policy baseline. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drl_episode_t.h"
#include "drl_eval_step_t.h"
#include "event_out.h"
#include "problem.h"
#include "rl/qtab.h"
#include "rl/status.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: drl-eval --problem P [options] POLICY.qtab [POLICY.qtab ...]\n"
            "       drl-eval --problem P --random SCHEME [options]\n"
            "\n"
            "Runs greedy episodes (no learning, no exploration) of trained policies. With several\n"
            "policies it first scores each over --select-episodes episodes and keeps the best\n"
            "(the paper's best of 25 runs), then evaluates that one over --episodes new episodes\n"
            "(other random draws than the selection's). --random evaluates a uniformly random\n"
            "policy of SCHEME's action set as a baseline.\n"
            "\n"
            "  --problem P            ballpush|mcar3d\n"
            "  --preset NAME          the preset the policies were trained with (default paper;\n"
            "                         ballpush also has authors)\n"
            "  --episodes N           evaluation episodes (default 1000)\n"
            "  --select-episodes N    episodes per policy for choosing the best (default 100)\n"
            "  --seed N               base seed (default 1000)\n"
            "  --log FILE.lcmlog      write drl_episode_t (DRL_EVAL) and every step's poses,\n"
            "                         state and command as drl_eval_step_t (DRL_EVAL_STEP)\n"
            "  --summary FILE         also write the result lines to FILE\n"
            "  --random SCHEME        evaluate a random policy instead of files\n"
            "  --noise on|off         (ballpush) observation and actuation noise, default on\n"
            "  --help\n");
}

typedef struct {
    event_out_t out;
    int logging;
    const problem_t *prob;
    void *handle;
    env_t *env;
    const char *scheme;
    int policy, episode;
} step_log_t;

static int enc_step(void *b, int o, int m, const void *msg)
{
    return drl_eval_step_t_encode(b, o, m, msg);
}
static int enc_ep(void *b, int o, int m, const void *msg)
{
    return drl_episode_t_encode(b, o, m, msg);
}

static void on_step(void *ctx, int step, const double *cmd, const env_step_t *out)
{
    step_log_t *sl = ctx;
    if (!sl->logging)
        return;
    drl_eval_step_t m;
    memset(&m, 0, sizeof m);
    double pose[5] = {0}, x[ENV_MAX_STATE] = {0}, c[ENV_MAX_CMD] = {0};
    if (sl->prob->poses)
        sl->prob->poses(sl->handle, pose);
    sl->env->ops->observe(sl->env->self, x);
    if (cmd)
        memcpy(c, cmd, sizeof(double) * (size_t)sl->env->ncmd);
    m.utime = (int64_t)sl->episode * 1000000 + (int64_t)step * 1000;
    m.problem = (char *)sl->prob->name;
    m.scheme = (char *)sl->scheme;
    m.policy = sl->policy;
    m.episode = sl->episode;
    m.step = step;
    memcpy(m.robot, pose, sizeof m.robot);
    memcpy(m.ball, pose + 3, sizeof m.ball);
    m.nstate = (int8_t)sl->env->nstate;
    m.state = x;
    m.ncmd = (int8_t)sl->env->ncmd;
    m.cmd = c;
    m.reward = out ? out->reward : 0.0;
    m.terminal = out ? (int8_t)out->terminal : 0;
    m.goal = out ? (int8_t)out->goal : 0;
    event_out_write(&sl->out, "DRL_EVAL_STEP", m.utime, drl_eval_step_t_encoded_size(&m),
                    enc_step, &m);
}

/* Greedy episodes of one scheme; returns the number that reached the goal. */
static int evaluate(const train_config_t *cfg, const problem_t *prob, const scheme_t *s,
                    int episodes, uint64_t seed, step_log_t *sl, int policy)
{
    env_t env;
    void *handle = prob->env_create(cfg, &env);
    if (!handle) {
        fprintf(stderr, "drl-eval: cannot create the %s environment\n", prob->name);
        exit(1);
    }
    float *scratch = aligned_alloc(64, 3 * rbf_padded(&cfg->grid) * sizeof(float));
    rl_rng_t rng;
    rl_rng_seed(&rng, seed);
    int goals = 0;
    for (int e = 0; e < episodes; e++) {
        if (sl) {
            sl->handle = handle;
            sl->env = &env;
            sl->policy = policy;
            sl->episode = e;
        }
        exp_episode_t r = exp_greedy_episode(&cfg->exp, &env, &cfg->grid, s, &rng, scratch,
                                             sl ? on_step : NULL, sl);
        goals += r.goal != 0;
        if (sl && sl->logging) {
            drl_episode_t m;
            memset(&m, 0, sizeof m);
            m.utime = (int64_t)e * 1000000 + 999999;
            m.problem = (char *)prob->name;
            m.scheme = (char *)sl->scheme;
            m.run = policy;
            m.episode = e;
            m.steps = r.steps;
            m.global_return = r.global_return;
            m.nagents = (int8_t)s->nagents;
            m.agent_return = r.agent_return;
            m.paper_index = 100.0 * goals / (e + 1);
            m.goal = (int8_t)r.goal;
            event_out_write(&sl->out, "DRL_EVAL", m.utime, drl_episode_t_encoded_size(&m), enc_ep,
                            &m);
        }
    }
    free(scratch);
    prob->env_destroy(handle);
    return goals;
}

/* Standard error of a proportion k/n. */
static double sqrt_binomial(int k, int n)
{
    double p = (double)k / n;
    return sqrt(p * (1.0 - p) / n);
}

static long parse_count(const char *opt, const char *v)
{
    char *end;
    long n = strtol(v, &end, 10);
    if (*end || end == v || n < 1 || n > 100000000) {
        fprintf(stderr, "drl-eval: %s %s: wants a positive integer\n", opt, v);
        exit(2);
    }
    return n;
}

int main(int argc, char **argv)
{
    const char *problem = NULL, *random_scheme = NULL, *log_path = NULL, *summary = NULL,
               *noise = NULL, *preset = "paper";
    int episodes = 1000, select_episodes = 100;
    uint64_t seed = 1000;
    const char **files = calloc((size_t)argc, sizeof *files);
    int nfiles = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        }
        if (strncmp(a, "--", 2) != 0) {
            files[nfiles++] = a;
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "drl-eval: option %s needs a value (see --help)\n", a);
            return 2;
        }
        const char *v = argv[++i];
        if (!strcmp(a, "--problem")) problem = v;
        else if (!strcmp(a, "--episodes")) episodes = (int)parse_count(a, v);
        else if (!strcmp(a, "--select-episodes")) select_episodes = (int)parse_count(a, v);
        else if (!strcmp(a, "--seed")) seed = (uint64_t)strtoull(v, NULL, 10);
        else if (!strcmp(a, "--log")) log_path = v;
        else if (!strcmp(a, "--summary")) summary = v;
        else if (!strcmp(a, "--random")) random_scheme = v;
        else if (!strcmp(a, "--noise")) noise = v;
        else if (!strcmp(a, "--preset")) preset = v;
        else {
            fprintf(stderr, "drl-eval: unknown option %s (see --help)\n", a);
            return 2;
        }
    }
    if (!problem) {
        fprintf(stderr, "drl-eval: --problem is required (see --help)\n");
        return 2;
    }
    const problem_t *prob = problem_find(problem);
    if (!prob) {
        fprintf(stderr, "drl-eval: unknown problem '%s'\n", problem);
        return 2;
    }
    if (!nfiles && !random_scheme) {
        fprintf(stderr, "drl-eval: give policy files or --random SCHEME (see --help)\n");
        return 2;
    }

    /* Load every policy first: a bad file is refused before any episode runs. */
    qtab_t *q = calloc((size_t)(nfiles ? nfiles : 1), sizeof *q);
    for (int i = 0; i < nfiles; i++) {
        int st = qtab_load(files[i], &q[i]);
        if (st) {
            fprintf(stderr, "drl-eval: %s: %s%s%s\n", files[i], rl_status_str(st),
                    st == RL_ERR_IO ? ": " : "", st == RL_ERR_IO ? strerror(errno) : "");
            return 1;
        }
        if (strcmp(q[i].problem, prob->name) != 0) {
            fprintf(stderr, "drl-eval: %s is a %s policy, not %s\n", files[i], q[i].problem,
                    prob->name);
            return 1;
        }
    }
    const char *scheme = random_scheme ? random_scheme : q[0].scheme;
    train_config_t cfg;
    const char *err = problem_configure(prob, &cfg, scheme, preset);
    if (err) {
        fprintf(stderr, "drl-eval: %s %s: %s\n", prob->name, scheme, err);
        return 2;
    }
    /* A policy carries its own action values; the environment comes from the preset. A policy
     * whose actions are not the preset's was trained under another preset (e.g. the authors'
     * 60 mm/s cap): refuse it rather than evaluate it on the wrong field. */
    for (int i = 0; i < nfiles; i++) {
        int same = q[i].nagents == cfg.nagents && q[i].ncmd == cfg.ncmd;
        for (int k = 0; same && k < cfg.nagents; k++) {
            const rl_agent_spec_t *x = &q[i].agent[k], *y = &cfg.agents[k];
            same = x->nactions == y->nactions && x->ncomp == y->ncomp;
            for (int a = 0; same && a < x->nactions; a++)
                for (int j = 0; same && j < x->ncomp; j++)
                    same = fabs(x->value[a][j] - y->value[a][j]) <= 1e-6 * (1.0 + fabs(y->value[a][j]));
        }
        if (!same) {
            fprintf(stderr, "drl-eval: %s: its actions are not those of %s %s under preset '%s'"
                            " (trained with another --preset?)\n", files[i], prob->name,
                    scheme, preset);
            return 2;
        }
    }
    if (noise) {
        const char *e2 = prob->set_option ? prob->set_option(&cfg, "noise", noise) : "unknown";
        if (e2) {
            fprintf(stderr, "drl-eval: --noise: %s\n", strcmp(e2, "unknown") ? e2
                                                       : "this problem has no noise switch");
            return 2;
        }
    }
    step_log_t sl = {.prob = prob, .scheme = scheme};
    if (log_path) {
        sl.logging = 1;
        if (event_out_open(&sl.out, log_path) != 0) {
            fprintf(stderr, "drl-eval: cannot open log %s for writing: %s\n", log_path,
                    strerror(errno));
            return 1;
        }
    }
    sarsa_params_t none = {0};
    scheme_t s;
    int best = -1;
    if (random_scheme) {
        /* All-zero weights under greedy selection with random tie-breaking: every action is
         * equally likely at every step, i.e. the uniformly random policy. */
        if (scheme_init(&s, cfg.nagents, cfg.agents, cfg.ncmd, rbf_padded(&cfg.grid), &none)) {
            fprintf(stderr, "drl-eval: cannot set up scheme %s\n", scheme);
            return 1;
        }
    } else {
        best = 0;
        if (nfiles > 1) {
            int best_goals = -1;
            for (int i = 0; i < nfiles; i++) {
                scheme_t si;
                if (qtab_to_scheme(&q[i], &none, &si)) {
                    fprintf(stderr, "drl-eval: %s does not fit this build's limits\n", files[i]);
                    return 1;
                }
                int g = evaluate(&cfg, prob, &si, select_episodes, rl_rng_derive(seed, 1), NULL,
                                 i);
                scheme_free(&si);
                fprintf(stderr, "drl-eval: select %2d/%d %s: %.1f %% goals\n", i + 1, nfiles,
                        files[i], 100.0 * g / select_episodes);
                if (g > best_goals) {
                    best_goals = g;
                    best = i;
                }
            }
        }
        if (qtab_to_scheme(&q[best], &none, &s)) {
            fprintf(stderr, "drl-eval: %s does not fit this build's limits\n", files[best]);
            return 1;
        }
    }
    int goals = evaluate(&cfg, prob, &s, episodes, rl_rng_derive(seed, 2), &sl, best);
    double pct = 100.0 * goals / episodes;
    double se = 100.0 * sqrt_binomial(goals, episodes);
    char line[1024];
    snprintf(line, sizeof line,
             "%s %s: %s: %d/%d greedy episodes scored = %.2f %% (+- %.2f s.e.)%s%s\n",
             prob->name, scheme, random_scheme ? "random policy" : "best policy", goals,
             episodes, pct, se, random_scheme ? "" : ", policy ",
             random_scheme ? "" : files[best]);
    fputs(line, stdout);
    if (summary) {
        FILE *f = fopen(summary, "w");
        if (!f || fputs(line, f) < 0 || fclose(f) != 0) {
            fprintf(stderr, "drl-eval: cannot write %s: %s\n", summary, strerror(errno));
            return 1;
        }
    }
    if (sl.logging)
        event_out_close(&sl.out);
    scheme_free(&s);
    for (int i = 0; i < nfiles; i++)
        qtab_free(&q[i]);
    free(q);
    free(files);
    return 0;
}
