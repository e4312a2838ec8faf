/* drl-train: trains CRL or DRL SARSA(lambda) schemes against a simulator, many runs in
 * parallel, and writes LCM logs, float policy files and a summary. */
#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "problem.h"
#include "rl/qtab.h"
#include "rl/rbf.h"
#include "rl/status.h"
#include "train_coord.h"
#include "train_log.h"
#include "train_stats.h"


static void usage(FILE *f)
{
    fprintf(f,
            "usage: drl-train --problem P --scheme S --log FILE.lcmlog [options]\n"
            "\n"
            "Trains a centralized (CRL) or decentralized (DRL) SARSA(lambda) scheme with Gaussian\n"
            "RBF features, --runs independent runs in parallel, and writes one drl_episode_t per\n"
            "episode (channel DRL_EPISODE) and one drl_run_t per run (DRL_RUN) to the LCM log.\n"
            "Defaults come from the problem's preset (the paper's values).\n"
            "\n"
            "  --problem P            ");
    for (int i = 0; problem_list[i]; i++)
        fprintf(f, "%s%s", i ? "|" : "", problem_list[i]->name);
    fprintf(f, "\n  --scheme S             ");
    for (int i = 0; problem_list[i]; i++)
        fprintf(f, "%s%s: %s", i ? "; " : "", problem_list[i]->name, problem_list[i]->schemes);
    fprintf(f,
            "\n  --preset NAME          conventions preset (default paper; mcar3d also textbook)\n"
            "  --log FILE             LCM log to write (replaced)\n"
            "  --policy-dir DIR       where each run's final Q functions go as .qtab\n"
            "                         (default: DIR/policies beside the log)\n"
            "  --runs N               independent runs (default 25)\n"
            "  --episodes N           episodes per run (default from the preset)\n"
            "  --seed N               base seed; run k uses a seed derived from (N, k) (default 1)\n"
            "  --jobs N               parallel runs (default: the number of cores); results do\n"
            "                         not depend on it\n"
            "  --alpha A --lambda L --gamma G    learning rate, trace decay, discount\n"
            "  --epsilon E --epsilon-decay D     epsilon-greedy: E * D^episode\n"
            "  --tau0 T --dec D                  softmax: T * exp(-D * episode / episodes)\n"
            "  --explore egreedy|softmax\n"
            "  --trace accumulate|replace        eligibility traces\n"
            "  --double-trace off|before|after   the authors' second trace step per update: before\n"
            "                                    the weight step (their Table 2 code; 'on' says the\n"
            "                                    same) or after it (a later revision of their code)\n"
            "  --trace-features raw|normalised   what the trace receives: phi or phi/sum(phi)\n"
            "  --rbf-value normalised|raw        Q = w.phi/sum(phi) (default) or w.phi\n"
            "  --terminal-bootstrap on|off       keep gamma*Q(s',a') in the goal's TD error\n"
            "  --max-steps N                     step cap per episode\n"
            "  --giveup N|off                    the authors' guard: after N total steps in a run,\n"
            "                                    later episodes stop at once and score the worst\n"
            "  --quiet                           no progress line\n"
            "  --help\n");
    fputs(train_coord_help, f);
    for (int i = 0; problem_list[i]; i++)
        if (problem_list[i]->options_help)
            fputs(problem_list[i]->options_help, f);
}

static double now_s(clockid_t clk)
{
    struct timespec ts;
    clock_gettime(clk, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---------------------------------------------------------------- argument parsing */

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || *end || end == s || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static int parse_double(const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || *end || end == s || !(v >= lo && v <= hi))
        return -1;
    *out = v;
    return 0;
}

static int parse_onoff(const char *s, int *out)
{
    if (strcmp(s, "on") == 0)
        *out = 1;
    else if (strcmp(s, "off") == 0)
        *out = 0;
    else
        return -1;
    return 0;
}

typedef struct {
    const char *log;
    const char *policy_dir;
    int quiet;
} cli_t;

/* Applies one generic option; returns 0, -1 on a bad value (message printed), or 1 if the
 * option is not generic. */
static int apply_generic(train_config_t *cfg, cli_t *cli, const char *name, const char *v)
{
    long l;
    double d;
    int b;
#define BAD(msg)                                                   \
    do {                                                           \
        fprintf(stderr, "drl-train: --%s %s: %s\n", name, v, msg); \
        return -1;                                                 \
    } while (0)
    if (!strcmp(name, "log")) {
        cli->log = v;
    } else if (!strcmp(name, "policy-dir")) {
        cli->policy_dir = v;
    } else if (!strcmp(name, "runs")) {
        if (parse_long(v, 1, 100000, &l)) BAD("wants an integer in 1..100000");
        cfg->runs = (int)l;
    } else if (!strcmp(name, "episodes")) {
        if (parse_long(v, 1, 10000000, &l)) BAD("wants an integer >= 1");
        cfg->exp.episodes = (int)l;
    } else if (!strcmp(name, "seed")) {
        char *end;
        errno = 0;
        unsigned long long s = strtoull(v, &end, 10);
        if (errno || *end || end == v || v[0] == '-') BAD("wants a non-negative integer");
        cfg->seed = s;
    } else if (!strcmp(name, "jobs")) {
        if (parse_long(v, 1, 1024, &l)) BAD("wants an integer in 1..1024");
        cfg->jobs = (int)l;
    } else if (!strcmp(name, "alpha")) {
        if (parse_double(v, 0.0, 10.0, &d)) BAD("wants a learning rate in [0, 10]");
        cfg->sarsa.alpha = d;
    } else if (!strcmp(name, "lambda")) {
        if (parse_double(v, 0.0, 1.0, &d)) BAD("wants a trace decay in [0, 1]");
        cfg->sarsa.lambda = d;
    } else if (!strcmp(name, "gamma")) {
        if (parse_double(v, 0.0, 1.0, &d)) BAD("wants a discount in [0, 1]");
        cfg->sarsa.gamma = d;
    } else if (!strcmp(name, "epsilon")) {
        if (parse_double(v, 0.0, 1.0, &d)) BAD("wants a probability in [0, 1]");
        cfg->exp.epsilon0 = d;
    } else if (!strcmp(name, "epsilon-decay")) {
        if (parse_double(v, 0.0, 1.0, &d)) BAD("wants a factor in [0, 1]");
        cfg->exp.epsilon_decay = d;
    } else if (!strcmp(name, "tau0")) {
        if (parse_double(v, 0.0, 1e6, &d)) BAD("wants a temperature >= 0");
        cfg->exp.tau0 = d;
    } else if (!strcmp(name, "dec")) {
        if (parse_double(v, 0.0, 1e6, &d)) BAD("wants a decay rate >= 0");
        cfg->exp.tau_dec = d;
    } else if (!strcmp(name, "explore")) {
        if (!strcmp(v, "egreedy")) cfg->exp.explore = EXPLORE_EGREEDY;
        else if (!strcmp(v, "softmax")) cfg->exp.explore = EXPLORE_SOFTMAX;
        else BAD("wants egreedy or softmax");
    } else if (!strcmp(name, "trace")) {
        if (!strcmp(v, "accumulate")) cfg->sarsa.trace = SARSA_TRACE_ACCUMULATE;
        else if (!strcmp(v, "replace")) cfg->sarsa.trace = SARSA_TRACE_REPLACE;
        else BAD("wants accumulate or replace");
    } else if (!strcmp(name, "double-trace")) {
        if (!strcmp(v, "before") || !strcmp(v, "on")) cfg->sarsa.double_trace = SARSA_DOUBLE_BEFORE;
        else if (!strcmp(v, "after")) cfg->sarsa.double_trace = SARSA_DOUBLE_AFTER;
        else if (!strcmp(v, "off")) cfg->sarsa.double_trace = SARSA_DOUBLE_OFF;
        else BAD("wants off, before (or on) or after");
    } else if (!strcmp(name, "trace-features")) {
        if (!strcmp(v, "raw")) cfg->sarsa.trace_normalised = 0;
        else if (!strcmp(v, "normalised")) cfg->sarsa.trace_normalised = 1;
        else BAD("wants raw or normalised");
    } else if (!strcmp(name, "rbf-value")) {
        if (!strcmp(v, "normalised")) cfg->grid.normalised = 1;
        else if (!strcmp(v, "raw")) cfg->grid.normalised = 0;
        else BAD("wants normalised or raw");
    } else if (!strcmp(name, "terminal-bootstrap")) {
        if (parse_onoff(v, &b)) BAD("wants on or off");
        cfg->exp.terminal_bootstrap = b;
    } else if (!strcmp(name, "max-steps")) {
        if (parse_long(v, 1, 100000000, &l)) BAD("wants an integer >= 1");
        cfg->exp.max_steps = (int)l;
    } else if (!strcmp(name, "giveup")) {
        if (!strcmp(v, "off")) cfg->exp.giveup_total_steps = 0;
        else if (parse_long(v, 1, 1L << 60, &l)) BAD("wants a step count or off");
        else cfg->exp.giveup_total_steps = l;
    } else {
        return 1;
    }
#undef BAD
    return 0;
}

static int is_flag(const char *name) { return !strcmp(name, "quiet") || !strcmp(name, "help"); }

/* Splits argv[i] into an option name and its value (--name value or --name=value). */
static int next_option(int argc, char **argv, int *i, const char **name, const char **value,
                       char *namebuf, size_t nbuf)
{
    const char *a = argv[*i];
    if (strncmp(a, "--", 2) != 0 || a[2] == '\0') {
        fprintf(stderr, "drl-train: unexpected argument '%s' (see --help)\n", a);
        return -1;
    }
    const char *eq = strchr(a, '=');
    if (eq) {
        size_t n = (size_t)(eq - a - 2);
        if (n >= nbuf)
            n = nbuf - 1;
        memcpy(namebuf, a + 2, n);
        namebuf[n] = '\0';
        *name = namebuf;
        *value = eq + 1;
        return 0;
    }
    *name = a + 2;
    if (is_flag(*name)) {
        *value = NULL;
        return 0;
    }
    if (*i + 1 >= argc) {
        fprintf(stderr, "drl-train: option --%s needs a value (see --help)\n", *name);
        return -1;
    }
    *value = argv[++*i];
    return 0;
}

/* ---------------------------------------------------------------- the runs */

typedef struct {
    exp_episode_t *rec;
    double *index;
    long env_steps;
    double wall_s, cpu_s;
    int done;
    int failed;
    uint64_t seed;
} run_result_t;

typedef struct {
    const problem_t *prob;
    const train_config_t *cfg;
    const char *policy_dir;
    run_result_t *res;
    atomic_int next_run;
    atomic_long episodes_done;
    atomic_long steps_done;
    pthread_mutex_t mu;
    pthread_cond_t cv;
} shared_t;

static int run_one(shared_t *sh, int run, run_result_t *out)
{
    const train_config_t *cfg = sh->cfg;
    env_t env;
    void *handle = sh->prob->env_create(cfg, &env);
    if (!handle)
        return RL_ERR_NOMEM;
    scheme_t s;
    size_t stride = rbf_padded(&cfg->grid);
    int st = scheme_init(&s, cfg->nagents, cfg->agents, cfg->ncmd, stride, &cfg->sarsa);
    if (st == RL_OK && (st = scheme_set_coord(&s, &cfg->coord)) != RL_OK)
        scheme_free(&s);
    float *scratch = st ? NULL : aligned_alloc(64, 3 * stride * sizeof(float));
    if (st || !scratch) {
        free(scratch);
        sh->prob->env_destroy(handle);
        return st ? st : RL_ERR_NOMEM;
    }
    out->seed = rl_rng_derive(cfg->seed, (uint64_t)run);
    rl_rng_t rng;
    rl_rng_seed(&rng, out->seed);
    double t0 = now_s(CLOCK_MONOTONIC), c0 = now_s(CLOCK_THREAD_CPUTIME_ID);
    out->env_steps = exp_run(&cfg->exp, &env, &cfg->grid, &s, &rng, scratch, out->rec);
    out->wall_s = now_s(CLOCK_MONOTONIC) - t0;
    out->cpu_s = now_s(CLOCK_THREAD_CPUTIME_ID) - c0;
    atomic_fetch_add(&sh->episodes_done, cfg->exp.episodes);
    atomic_fetch_add(&sh->steps_done, out->env_steps);
    sh->prob->paper_index(cfg, out->rec, cfg->exp.episodes, out->index);

    qtab_t q;
    st = qtab_from_scheme(&q, cfg->problem, cfg->scheme, &cfg->grid, &s);
    if (st == RL_OK) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s-run%02d.qtab", sh->policy_dir, cfg->scheme, run);
        st = qtab_save(path, &q);
        if (st)
            fprintf(stderr, "\ndrl-train: cannot write policy %s: %s (%s)\n", path,
                    rl_status_str(st), strerror(errno));
        qtab_free(&q);
    }
    free(scratch);
    scheme_free(&s);
    sh->prob->env_destroy(handle);
    return st;
}

static void *worker(void *arg)
{
    shared_t *sh = arg;
    sarsa_fast_float_mode();
    for (;;) {
        int run = atomic_fetch_add(&sh->next_run, 1);
        if (run >= sh->cfg->runs)
            break;
        int st = run_one(sh, run, &sh->res[run]);
        pthread_mutex_lock(&sh->mu);
        sh->res[run].failed = st != RL_OK;
        sh->res[run].done = 1;
        pthread_cond_broadcast(&sh->cv);
        pthread_mutex_unlock(&sh->mu);
    }
    return NULL;
}

static int mkdir_p(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return -1;
            *p = '/';
        }
    }
    return (mkdir(buf, 0777) == 0 || errno == EEXIST) ? 0 : -1;
}

int main(int argc, char **argv)
{
    const char *problem_name = NULL, *scheme = NULL, *preset = "paper";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        }
    }
    /* First pass: what to configure. */
    for (int i = 1; i < argc; i++) {
        const char *name, *value;
        char nb[64];
        if (next_option(argc, argv, &i, &name, &value, nb, sizeof nb))
            return 2;
        if (!strcmp(name, "problem")) problem_name = value;
        else if (!strcmp(name, "scheme")) scheme = value;
        else if (!strcmp(name, "preset")) preset = value;
    }
    if (!problem_name || !scheme) {
        fprintf(stderr, "drl-train: --problem and --scheme are required (see --help)\n");
        return 2;
    }
    const problem_t *prob = problem_find(problem_name);
    if (!prob) {
        fprintf(stderr, "drl-train: unknown problem '%s' (have:", problem_name);
        for (int i = 0; problem_list[i]; i++)
            fprintf(stderr, " %s", problem_list[i]->name);
        fprintf(stderr, ")\n");
        return 2;
    }
    train_config_t cfg;
    const char *err = problem_configure(prob, &cfg, scheme, preset);
    if (err) {
        fprintf(stderr, "drl-train: %s: --scheme %s --preset %s: %s\n", prob->name, scheme,
                preset, err);
        return 2;
    }
    /* Second pass: everything else, in order. */
    cli_t cli = {0};
    for (int i = 1; i < argc; i++) {
        const char *name, *value;
        char nb[64];
        next_option(argc, argv, &i, &name, &value, nb, sizeof nb);
        if (!strcmp(name, "problem") || !strcmp(name, "scheme") || !strcmp(name, "preset"))
            continue;
        if (!strcmp(name, "quiet")) {
            cli.quiet = 1;
            continue;
        }
        int r = train_coord_option(&cfg, name, value);
        if (r == 1)
            r = apply_generic(&cfg, &cli, name, value);
        if (r < 0)
            return 2;
        if (r == 0)
            continue;
        const char *perr = prob->set_option ? prob->set_option(&cfg, name, value) : "unknown";
        if (perr && !strcmp(perr, "unknown")) {
            fprintf(stderr, "drl-train: unknown option --%s for problem %s (see --help)\n", name,
                    prob->name);
            return 2;
        }
        if (perr) {
            fprintf(stderr, "drl-train: %s\n", perr);
            return 2;
        }
    }
    if (!cli.log) {
        fprintf(stderr, "drl-train: --log FILE.lcmlog is required (see --help)\n");
        return 2;
    }
    if (cfg.final_window > cfg.exp.episodes)
        cfg.final_window = cfg.exp.episodes;

    char policy_dir[4096];
    if (cli.policy_dir) {
        snprintf(policy_dir, sizeof policy_dir, "%s", cli.policy_dir);
    } else {
        const char *slash = strrchr(cli.log, '/');
        int n = slash ? (int)(slash - cli.log) : 0;
        snprintf(policy_dir, sizeof policy_dir, "%.*s%spolicies", n, cli.log, slash ? "/" : "");
    }
    if (mkdir_p(policy_dir) != 0) {
        fprintf(stderr, "drl-train: cannot create policy directory %s: %s\n", policy_dir,
                strerror(errno));
        return 1;
    }
    train_log_t *log = train_log_open(cli.log);
    if (!log) {
        fprintf(stderr, "drl-train: cannot open log %s for writing: %s\n", cli.log,
                strerror(errno));
        return 1;
    }

    int E = cfg.exp.episodes;
    run_result_t *res = calloc((size_t)cfg.runs, sizeof *res);
    for (int r = 0; res && r < cfg.runs; r++) {
        res[r].rec = calloc((size_t)E, sizeof(exp_episode_t));
        res[r].index = calloc((size_t)E, sizeof(double));
        if (!res[r].rec || !res[r].index) {
            fprintf(stderr, "drl-train: out of memory for %d runs x %d episodes\n", cfg.runs, E);
            return 1;
        }
    }
    shared_t sh = {.prob = prob, .cfg = &cfg, .policy_dir = policy_dir, .res = res};
    atomic_init(&sh.next_run, 0);
    atomic_init(&sh.episodes_done, 0);
    atomic_init(&sh.steps_done, 0);
    pthread_mutex_init(&sh.mu, NULL);
    pthread_cond_init(&sh.cv, NULL);
    int jobs = cfg.jobs < cfg.runs ? cfg.jobs : cfg.runs;
    pthread_t *th = calloc((size_t)jobs, sizeof *th);
    double t0 = now_s(CLOCK_MONOTONIC);
    for (int j = 0; j < jobs; j++)
        if (pthread_create(&th[j], NULL, worker, &sh) != 0) {
            fprintf(stderr, "drl-train: cannot start worker thread %d\n", j);
            return 1;
        }
    int tty = isatty(2);
    if (!cli.quiet)
        fprintf(stderr, "drl-train: %s %s (preset %s): %d runs x %d episodes on %d threads\n",
                cfg.problem, cfg.scheme, cfg.preset, cfg.runs, E, jobs);

    /* Write runs in run order as they finish, so the log holds the same events in the same
     * order for any --jobs (only the measured wall times differ). */
    int written = 0, failed = 0, last_print = -1;
    pthread_mutex_lock(&sh.mu);
    while (written < cfg.runs) {
        while (written < cfg.runs && res[written].done) {
            run_result_t *rr = &res[written];
            pthread_mutex_unlock(&sh.mu);
            if (rr->failed)
                failed++;
            double fp = stats_window_mean(rr->index, E, cfg.final_window);
            if (train_log_write_run(log, &cfg, written, rr->seed, rr->rec, rr->index,
                                    rr->env_steps, rr->wall_s, fp) != 0) {
                fprintf(stderr, "\ndrl-train: writing %s failed: %s\n", cli.log, strerror(errno));
                return 1;
            }
            pthread_mutex_lock(&sh.mu);
            written++;
        }
        if (written >= cfg.runs)
            break;
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_sec += 1;
        pthread_cond_timedwait(&sh.cv, &sh.mu, &until);
        int done = 0;
        for (int r = 0; r < cfg.runs; r++)
            done += res[r].done;
        if (!cli.quiet && (tty || done != last_print)) {
            fprintf(stderr, "%sdrl-train: %s %s: %d/%d runs done, %ld env steps, %.1f s%s",
                    tty ? "\r" : "", cfg.problem, cfg.scheme, done, cfg.runs,
                    atomic_load(&sh.steps_done), now_s(CLOCK_MONOTONIC) - t0, tty ? "" : "\n");
            last_print = done;
        }
    }
    pthread_mutex_unlock(&sh.mu);
    for (int j = 0; j < jobs; j++)
        pthread_join(th[j], NULL);
    double wall = now_s(CLOCK_MONOTONIC) - t0;
    train_log_close(log);
    if (!cli.quiet && tty)
        fputc('\n', stderr);

    /* Summary: the paper's index and the joint-goal return, averaged over runs. */
    double *curve = calloc((size_t)E, sizeof(double));
    double *joint = calloc((size_t)E, sizeof(double));
    long steps = 0;
    double cpu = 0.0;
    for (int r = 0; r < cfg.runs; r++) {
        for (int e = 0; e < E; e++) {
            curve[e] += res[r].index[e] / cfg.runs;
            joint[e] += res[r].rec[e].global_return / cfg.runs;
        }
        steps += res[r].env_steps;
        cpu += res[r].cpu_s;
    }
    long cells = 0;
    for (int i = 0; i < cfg.nagents; i++)
        cells += (long)cfg.agents[i].nactions * cfg.grid.nfeatures;
    int ttt = stats_first_at_or_above(curve, E, cfg.threshold);
    int ttt_joint = stats_first_at_or_above(joint, E, cfg.threshold);
    printf("%s %s (preset %s): %d runs x %d episodes, seed %llu\n", cfg.problem, cfg.scheme,
           cfg.preset, cfg.runs, E, (unsigned long long)cfg.seed);
    printf("  paper index: %s\n", cfg.index_name);
    printf("  final performance (mean of the last %d episodes): %.2f (paper index)",
           cfg.final_window, stats_window_mean(curve, E, cfg.final_window));
    if (cfg.report_joint)
        printf(", %.2f (joint-goal return)", stats_window_mean(joint, E, cfg.final_window));
    printf("\n  time to threshold %.2f: ", cfg.threshold);
    if (ttt >= 0)
        printf("episode %d (paper index)", ttt + 1);
    else
        printf("not reached (paper index)");
    if (cfg.report_joint) {
        if (ttt_joint >= 0)
            printf(", episode %d (joint-goal return)", ttt_joint + 1);
        else
            printf(", not reached (joint-goal return)");
    }
    printf("\n");
    printf("  Q memory cells: %ld\n", cells);
    if (train_coord_cells(&cfg))
        printf("  coordination memory cells: %ld (lenient temperatures)\n", train_coord_cells(&cfg));
    printf("  environment steps: %ld (%.0f steps/s per core)\n", steps, cpu > 0 ? steps / cpu : 0.0);
    printf("  wall time: %.2f s on %d threads; log %s, policies in %s/\n", wall, jobs, cli.log,
           policy_dir);
    if (failed)
        fprintf(stderr, "drl-train: %d run(s) could not save their policy\n", failed);
    for (int r = 0; r < cfg.runs; r++) {
        free(res[r].rec);
        free(res[r].index);
    }
    free(res);
    free(th);
    free(curve);
    free(joint);
    return failed ? 1 : 0;
}
