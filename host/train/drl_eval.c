/* drl-eval: greedy evaluation of trained policies (.qtab), the paper's "best of the 25 final
 * policies over 1000 new episodes", and a random-policy baseline. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cli.h"
#include "cli/io.h"
#include "drl_episode_t.h"
#include "drl_eval_step_t.h"
#include "event_out.h"
#include "manifest.h"
#include "problem.h"
#include "rl/qtab.h"
#include "sim/status.h"
#include "drl_channels.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: drl-eval --problem P [options] POLICY.qtab [POLICY.qtab ...]\n"
            "       drl-eval --problem P --experiment DIR [options]\n"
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
            "  --episodes N           evaluation episodes, 1..100000000 (default 1000)\n"
            "  --select-episodes N    episodes per policy for choosing the best, 1..100000000\n"
            "                         (default 100; only with several policy files). A\n"
            "                         100-episode score has a standard error of about 4.3\n"
            "                         points at 75 %%, more than good runs differ by: give\n"
            "                         1000 when comparing best policies\n"
            "  --seed N               base seed, 0..2^64-1 (default 1000)\n"
            "  --log FILE.lcmlog      write drl_episode_t (DRL_EVAL) and every step's poses,\n"
            "                         state and command as drl_eval_step_t (DRL_EVAL_STEP);\n"
            "                         steps are stamped at the simulated control period (0.2 s\n"
            "                         for ballpush, 20 ms for mcar3d) from the wall-clock start\n"
            "  --summary FILE         also write the result lines to FILE, and the same as JSON\n"
            "                         to FILE's name with .json (percent, s.e., Wilson 95 %%)\n"
            "  --experiment DIR       the policies drl-train --out DIR listed in DIR/manifest.json\n"
            "                         (or a manifest file): the best of exactly that experiment's\n"
            "                         runs, whatever else lies in its policies folder; a run\n"
            "                         whose weights diverged (not finite) is left out of the\n"
            "                         choice and counted in the summary (a policy file given\n"
            "                         by name with such weights is refused)\n"
            "  --random SCHEME        evaluate a random policy instead of files\n"
            "  --noise on|off         (ballpush only) observation and actuation noise, default on\n"
            "  --quiet                no progress line\n"
            "  -h, --help             this text\n"
            "\n"
            "A missing directory of --log or --summary is created (and said so); an existing\n"
            "file there is replaced only by a whole new one (a failed or interrupted evaluation\n"
            "leaves it as it was). Progress: one updating line on a terminal, a plain line every\n"
            "DRL_PROGRESS_S seconds (default 10) otherwise.\n");
}

typedef struct {
    event_out_t out;
    int logging;
    const char *path;   /* --log, for the message when a write fails */
    const problem_t *prob;
    void *handle;
    env_t *env;
    const char *scheme;
    int policy, episode;
    int64_t t0_us;      /* wall-clock start of the evaluation: the first step's stamp */
    int64_t period_us;  /* simulated control period */
    int64_t sim_steps;  /* steps stamped so far (continuous over episodes) */
    int64_t last_us;    /* stamp of the last step written */
} step_log_t;

/* Progress over the selection and evaluation episodes. */
typedef struct {
    cli_progress_t pr;
    long done, total;
    const char *what;   /* "selecting policy 3/25" or "evaluating" */
    int goals, episodes; /* of the current pass */
} eval_progress_t;

static eval_progress_t g_prog;

static void progress_tick(int force)
{
    eval_progress_t *p = &g_prog;
    cli_progress(&p->pr, p->total ? (double)p->done / p->total : 0.0, force,
                 "%s, episodes %ld/%ld, goals %.1f %% of %d", p->what, p->done, p->total,
                 p->episodes ? 100.0 * p->goals / p->episodes : 0.0, p->episodes);
}

static int enc_step(void *b, int o, int m, const void *msg)
{
    return drl_eval_step_t_encode(b, o, m, msg);
}
static int enc_ep(void *b, int o, int m, const void *msg)
{
    return drl_episode_t_encode(b, o, m, msg);
}

/* The --log is written to a temporary file beside it (".NAME.XXXXXX") and renamed over it
 * once whole, so a failed or interrupted evaluation leaves an existing log as it was; the
 * temporary file is removed on any exit before that (an error's exit, SIGINT, SIGTERM).
 * A log that is not a regular file (/dev/null, a fifo) is written in place. */
static char g_log_tmp[4096 + 16];

static void remove_log_tmp(void)
{
    if (g_log_tmp[0])
        unlink(g_log_tmp);
}

static void on_fatal_signal(int sig)
{
    remove_log_tmp(); /* unlink is async-signal-safe */
    signal(sig, SIG_DFL);
    raise(sig);
}

static int open_log_tmp(event_out_t *out, const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) { /* /dev/null, a fifo, a folder */
        g_log_tmp[0] = 0;
        return event_out_open(out, path); /* in place (a folder fails there, EISDIR) */
    }
    const char *slash = strrchr(path, '/');
    int dlen = slash ? (int)(slash - path + 1) : 0;
    if (snprintf(g_log_tmp, sizeof g_log_tmp, "%.*s.%s.XXXXXX", dlen, path,
                 slash ? slash + 1 : path) >= (int)sizeof g_log_tmp) {
        g_log_tmp[0] = 0;
        errno = ENAMETOOLONG;
        return -1;
    }
    int fd = mkstemp(g_log_tmp);
    if (fd < 0) {
        g_log_tmp[0] = 0;
        return -1;
    }
    /* the mode a plain write would give: the old log's, else 0666 less the umask */
    mode_t um = umask(0);
    umask(um);
    fchmod(fd, stat(path, &st) == 0 ? (st.st_mode & 07777) : (0666 & ~um));
    close(fd);
    atexit(remove_log_tmp);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_fatal_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    if (event_out_open(out, g_log_tmp) != 0) {
        int e = errno;
        remove_log_tmp();
        g_log_tmp[0] = 0;
        errno = e;
        return -1;
    }
    return 0;
}

/* A record that cannot be written ends the evaluation at once (a full disk, ulimit -f, ...):
 * a log cut short would otherwise pass for a whole one. */
static void log_event(step_log_t *sl, const char *channel, int64_t utime, int size,
                      event_encode_t enc, const void *m)
{
    if (event_out_write(&sl->out, channel, utime, size, enc, m) == 0)
        return;
    cli_progress_clear(&g_prog.pr);
    fprintf(stderr, "drl-eval: writing %s failed: %s\n", sl->path, strerror(errno));
    exit(1);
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
    m.utime = sl->t0_us + sl->sim_steps * sl->period_us;
    sl->last_us = m.utime;
    sl->sim_steps++;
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
    log_event(sl, DRL_CHANNEL_EVAL_STEP, m.utime, drl_eval_step_t_encoded_size(&m), enc_step,
              &m);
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
    int goals = 0;
    g_prog.goals = g_prog.episodes = 0;
    for (int e = 0; e < episodes; e++) {
        /* Episode e draws from its own stream: its start pose (and noise) do not depend on
         * what earlier episodes consumed, so every policy evaluated with one seed meets the
         * same start poses (DRL and CRL side by side in the trajectory figure). */
        rl_rng_seed(&rng, rl_rng_derive(seed, (uint64_t)e));
        if (sl) {
            sl->handle = handle;
            sl->env = &env;
            sl->policy = policy;
            sl->episode = e;
        }
        exp_episode_t r = exp_greedy_episode(&cfg->exp, &env, &cfg->grid, s, &rng, scratch,
                                             sl ? on_step : NULL, sl);
        goals += r.goal != 0;
        g_prog.done++;
        g_prog.goals = goals;
        g_prog.episodes = e + 1;
        progress_tick(0);
        if (sl && sl->logging) {
            drl_episode_t m;
            memset(&m, 0, sizeof m);
            m.utime = sl->last_us; /* with the episode's last step */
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
            log_event(sl, DRL_CHANNEL_EVAL, m.utime, drl_episode_t_encoded_size(&m), enc_ep, &m);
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

static const char *const PROG = "drl-eval";

/* The policy files of --experiment, freed at exit (an error exit included). */
static char **g_listed;
static int g_nlisted;
static void free_listed(void)
{
    manifest_free_policies(g_listed, g_nlisted);
    g_listed = NULL;
}

int main(int argc, char **argv)
{
    io_init("drl-eval");
    const char *problem = NULL, *random_scheme = NULL, *log_path = NULL, *summary = NULL,
               *noise = NULL, *preset = "paper", *experiment = NULL;
    int episodes = 1000, select_episodes = 100, select_given = 0, quiet = 0;
    uint64_t seed = 1000;
    enum { O_PROBLEM = 1000, O_EPISODES, O_SELECT, O_SEED, O_LOG, O_SUMMARY, O_RANDOM, O_NOISE,
           O_QUIET, O_PRESET, O_EXPERIMENT };
    static const struct option longopts[] = {
        {"help", no_argument, NULL, 'h'},
        {"problem", required_argument, NULL, O_PROBLEM},
        {"episodes", required_argument, NULL, O_EPISODES},
        {"select-episodes", required_argument, NULL, O_SELECT},
        {"seed", required_argument, NULL, O_SEED},
        {"log", required_argument, NULL, O_LOG},
        {"summary", required_argument, NULL, O_SUMMARY},
        {"random", required_argument, NULL, O_RANDOM},
        {"noise", required_argument, NULL, O_NOISE},
        {"quiet", no_argument, NULL, O_QUIET},
        {"preset", required_argument, NULL, O_PRESET},
        {"experiment", required_argument, NULL, O_EXPERIMENT},
        {NULL, 0, NULL, 0}};
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":h", longopts, NULL)) != -1) {
        switch (c) {
        case 'h': usage(stdout); return 0;
        case O_PROBLEM: problem = optarg; break;
        case O_EPISODES:
            if (cli_int(PROG, "--episodes", optarg, 1, 100000000, &episodes)) return 2;
            break;
        case O_SELECT:
            if (cli_int(PROG, "--select-episodes", optarg, 1, 100000000, &select_episodes))
                return 2;
            select_given = 1;
            break;
        case O_SEED:
            if (cli_u64(PROG, "--seed", optarg, &seed)) return 2;
            break;
        case O_LOG: log_path = optarg; break;
        case O_SUMMARY: summary = optarg; break;
        case O_RANDOM: random_scheme = optarg; break;
        case O_NOISE: noise = optarg; break;
        case O_QUIET: quiet = 1; break;
        case O_PRESET: preset = optarg; break;
        case O_EXPERIMENT: experiment = optarg; break;
        default: /* ':' or '?' */
            cli_bad_option(PROG, c, argv);
            usage(stderr);
            return 2;
        }
    }
    const char **files = (const char **)argv + optind;
    int nfiles = argc - optind;
    if (!problem) {
        fprintf(stderr, "drl-eval: --problem is required (see --help)\n");
        return 2;
    }
    const problem_t *prob = problem_find(problem);
    if (!prob) {
        fprintf(stderr, "drl-eval: unknown problem '%s'\n", problem);
        return 2;
    }
    if (experiment) {
        if (nfiles) {
            fprintf(stderr, "drl-eval: give --experiment or policy files, not both\n");
            return 2;
        }
        char merr[4200];
        int complete = 0;
        int n = manifest_read_policies(experiment, &g_listed, &complete, merr, sizeof merr);
        if (n < 0) {
            fprintf(stderr, "drl-eval: --experiment: %s\n", merr);
            return 1;
        }
        g_nlisted = n;
        atexit(free_listed); /* whichever way the program ends */
        if (!complete)
            fprintf(stderr, "drl-eval: %s: the experiment did not finish; choosing among its "
                            "%d finished run(s)\n", experiment, n);
        files = (const char **)g_listed;
        nfiles = n;
    }
    if (!nfiles && !random_scheme) {
        fprintf(stderr, "drl-eval: give policy files or --random SCHEME (see --help)\n");
        return 2;
    }
    if (nfiles && random_scheme) {
        fprintf(stderr, "drl-eval: --random evaluates a random policy: give it or policy files, "
                        "not both\n");
        return 2;
    }
    if (select_given && experiment && nfiles == 1) {
        /* A one-run experiment (or one run finished) has nothing to choose among: the same
         * command serves experiments of any size. */
        fprintf(stderr, "drl-eval: %s: one run, so no choice: --select-episodes unused\n",
                experiment);
    } else if (select_given && nfiles < 2) {
        fprintf(stderr, "drl-eval: option --select-episodes does not apply: it chooses the best of "
                        "several policy files (%s)\n",
                random_scheme ? "--random has none" : "one given");
        return 2;
    }

    /* No output may be a policy file given (or the other output): it would be replaced. */
    {
        const char *outs[2] = {log_path, summary}, *names[2] = {"--log", "--summary"};
        for (int o = 0; o < 2; o++)
            for (int i = 0; outs[o] && i < nfiles; i++)
                if (!strcmp(outs[o], files[i]) || io_same_file(outs[o], files[i])) {
                    fprintf(stderr, "drl-eval: %s %s is the policy file %s: refused (it would "
                            "be overwritten)\n", names[o], outs[o], files[i]);
                    return 2;
                }
        if (log_path && summary && (!strcmp(log_path, summary) || io_same_file(log_path, summary))) {
            fprintf(stderr, "drl-eval: --log and --summary are the same file %s: refused\n",
                    summary);
            return 2;
        }
    }

    /* Load every policy first: a bad file is refused before any episode runs. */
    /* Kept in a static so that an early error exit leaves it reachable (no leak report under
     * LeakSanitizer); the normal exit frees it. */
    static qtab_t *q;
    static const char **kept; /* --experiment: the runs' policies left after the diverged */
    q = calloc((size_t)(nfiles ? nfiles : 1), sizeof *q);
    kept = calloc((size_t)(nfiles ? nfiles : 1), sizeof *kept);
    if (!q || !kept) {
        fprintf(stderr, "drl-eval: out of memory\n");
        return 1;
    }
    const int listed = nfiles;
    int left_out = 0, nkept = 0;
    for (int i = 0; i < listed; i++) {
        int st = qtab_load(files[i], &q[nkept]);
        if (st) {
            if (st == RL_ERR_IO)
                fprintf(stderr, "drl-eval: cannot read %s: %s\n", files[i], strerror(errno));
            else
                fprintf(stderr, "drl-eval: %s: %s\n", files[i], rl_status_str(st));
            return 1;
        }
        if (strcmp(q[nkept].problem, prob->name) != 0) {
            fprintf(stderr, "drl-eval: %s is a %s policy, not %s\n", files[i], q[nkept].problem,
                    prob->name);
            return 1;
        }
        char why[200];
        if (qtab_check_weights(&q[nkept], why, sizeof why) != RL_OK) {
            if (!experiment) {
                fprintf(stderr, "drl-eval: %s: %s\n", files[i], why);
                return 1;
            }
            /* one of the experiment's runs diverged (its learner wrote what it had): not a
             * policy to choose; the choice is among the others, and the summary says so */
            fprintf(stderr, "drl-eval: %s: %s: a diverged run, left out of the choice\n",
                    files[i], why);
            qtab_free(&q[nkept]);
            left_out++;
            continue;
        }
        kept[nkept++] = files[i];
    }
    if (experiment) {
        if (!nkept) {
            fprintf(stderr, "drl-eval: --experiment %s: every one of its %d run(s) diverged; "
                            "nothing to evaluate\n", experiment, listed);
            return 1;
        }
        files = kept;
        nfiles = nkept;
    }
    const char *scheme = random_scheme ? random_scheme : q[0].scheme;
    train_config_t cfg;
    char err[512];
    if (problem_configure(prob, &cfg, scheme, preset, err, sizeof err) != RL_OK) {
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
        int st = prob->set_option ? prob->set_option(&cfg, "noise", noise, err, sizeof err)
                                  : RL_ERR_UNKNOWN;
        if (st != RL_OK) {
            fprintf(stderr, "drl-eval: --noise: %s\n",
                    st == RL_ERR_UNKNOWN ? "this problem has no noise switch" : err);
            return 2;
        }
    }
    if ((log_path && cli_output_file(PROG, "--log", log_path) != 0) ||
        (summary && cli_output_file(PROG, "--summary", summary) != 0))
        return 1;
    step_log_t sl = {.prob = prob, .scheme = scheme};
    if (log_path) {
        sl.logging = 1;
        sl.path = log_path;
        double period = prob->control_period_s ? prob->control_period_s(&cfg) : 0.001;
        sl.period_us = (int64_t)llround(period * 1e6);
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        sl.t0_us = (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
        if (open_log_tmp(&sl.out, log_path) != 0) {
            fprintf(stderr, "drl-eval: cannot open log %s for writing: %s\n", log_path,
                    strerror(errno));
            return 1;
        }
    }
    cli_progress_init(&g_prog.pr, PROG, !quiet);
    g_prog.total = (nfiles > 1 ? (long)nfiles * select_episodes : 0) + episodes;
    char what[128];
    g_prog.what = what;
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
                snprintf(what, sizeof what, "%s %s: selecting policy %d/%d", prob->name, scheme,
                         i + 1, nfiles);
                int g = evaluate(&cfg, prob, &si, select_episodes, rl_rng_derive(seed, 1), NULL,
                                 i);
                scheme_free(&si);
                cli_progress_clear(&g_prog.pr);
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
    snprintf(what, sizeof what, "%s %s: evaluating %s", prob->name, scheme,
             random_scheme ? "a random policy" : files[best]);
    int goals = evaluate(&cfg, prob, &s, episodes, rl_rng_derive(seed, 2), &sl, best);
    progress_tick(1);
    cli_progress_end(&g_prog.pr);
    double pct = 100.0 * goals / episodes;
    double se = 100.0 * sqrt_binomial(goals, episodes);
    char line[1024];
    snprintf(line, sizeof line,
             "%s %s: %s: %d/%d greedy episodes scored = %.2f %% (+- %.2f s.e.)%s%s\n",
             prob->name, scheme, random_scheme ? "random policy" : "best policy", goals,
             episodes, pct, se, random_scheme ? "" : ", policy ",
             random_scheme ? "" : files[best]);
    fputs(line, stdout);
    int rc = 0;
    if (summary) {
        if (io_write_file(summary, line, strlen(line)) != 0) {
            fprintf(stderr, "drl-eval: cannot write %s: %s\n", summary, strerror(errno));
            rc = 1;
        } else if (eval_summary_json(summary, prob->name, scheme,
                                     random_scheme ? NULL : files[best], goals, episodes,
                                     select_episodes, listed, left_out, seed) != 0) {
            fprintf(stderr, "drl-eval: cannot write the JSON beside %s: %s\n", summary,
                    strerror(errno));
            rc = 1;
        }
    }
    if (sl.logging) {
        int bad = event_out_close(&sl.out) != 0 ||
                  (rc == 0 && g_log_tmp[0] && rename(g_log_tmp, log_path) != 0);
        if (bad) {
            fprintf(stderr, "drl-eval: writing %s failed: %s\n", log_path, strerror(errno));
            rc = 1;
        }
        if (rc == 0)
            g_log_tmp[0] = 0; /* renamed: nothing to remove */
    }
    scheme_free(&s);
    for (int i = 0; i < nfiles; i++)
        qtab_free(&q[i]);
    free(q);
    free(kept);
    return rc;
}
