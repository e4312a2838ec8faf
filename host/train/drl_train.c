/* drl-train: trains CRL or DRL SARSA(lambda) schemes against a simulator, many runs in
 * parallel, and writes LCM logs, float policy files and a summary. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cli/io.h"
#include "cli/cli.h"
#include "manifest.h"
#include "problem.h"
#include "run_pool.h"
#include "rl/qtab.h"
#include "rl/rbf.h"
#include "sim/status.h"
#include "train_coord.h"
#include "train_features.h"
#include "train_settings.h"
#include "train_log.h"
#include "train_resume.h"
#include "train_stats.h"


static void usage(FILE *f)
{
    fprintf(f,
            "usage: drl-train --problem P --scheme S --out DIR [options]\n"
            "       drl-train --problem P --scheme S --log FILE.lcmlog [options]\n"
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
            "  --out DIR              the experiment folder: DIR/train.lcmlog, DIR/policies/ and\n"
            "                         DIR/manifest.json (command, configuration and its hash,\n"
            "                         versions, per-run results); refused if not empty\n"
            "  --overwrite            replace the experiment in a non-empty --out folder\n"
            "  --resume DIR           finish the experiment in folder DIR that was killed or\n"
            "                         interrupted: its finished runs are kept, the others\n"
            "                         trained, with the options its manifest recorded (only\n"
            "                         --jobs, --quiet and --stop-after may be given with it); the\n"
            "                         records and policies are those of an uninterrupted training\n"
            "  --stop-after N         train only until N runs of the experiment are finished,\n"
            "                         then stop with status \"stopped\" (with --out; --resume\n"
            "                         trains the rest): a search looks at the first runs before\n"
            "                         it pays for the others\n"
            "  --log FILE             LCM log to write (replaced; a missing directory is created);\n"
            "                         without --out the manifest goes beside it as FILE's name\n"
            "                         with .manifest.json\n"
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
            "  --dry-run                         check the options, print the configuration (and\n"
            "                                    the experiment id its manifest would carry) and\n"
            "                                    exit without training or writing anything\n"
            "  -h, --help                        this text\n"
            "\n"
            "SIGINT and SIGTERM end a training with its manifest's status \"interrupted\" and\n"
            "the runs finished so far kept (--resume finishes it).\n"
            "Options that do not apply are refused: --tau0/--dec with epsilon-greedy exploration,\n"
            "--epsilon/--epsilon-decay with softmax, a problem's own options on another problem.\n"
            "Progress: one updating line on a terminal; a plain line every DRL_PROGRESS_S seconds\n"
            "(default 10) when stderr is not a terminal. Log records are stamped with the\n"
            "wall-clock time they were produced (episode end, run end).\n");
    fputs(train_coord_help, f);
    fputs(train_features_help, f);
    for (int i = 0; problem_list[i]; i++)
        if (problem_list[i]->options_help)
            fputs(problem_list[i]->options_help, f);
}

/* ---------------------------------------------------------------- argument parsing */

static const char *const PROG = "drl-train";
static char g_optname[64]; /* "--name" of the option being applied, for messages */
#define STOP_AFTER_MAX 1000000 /* --stop-after's largest value (as --runs') */

static int parse_long(const char *s, long lo, long hi, long *out)
{
    return cli_long(PROG, g_optname, s, lo, hi, out);
}

typedef struct {
    const char *log;
    const char *policy_dir;
    const char *out;
    int quiet;
    int overwrite;
    int stop_after; /* 0: all runs */
} cli_t;

/* Applies one generic option; returns 0, -1 on a bad value (message printed), or 1 if the
 * option is not generic. */
static int apply_generic(train_config_t *cfg, cli_t *cli, const char *name, const char *v)
{
    if (!strcmp(name, "log")) {
        cli->log = v;
    } else if (!strcmp(name, "policy-dir")) {
        cli->policy_dir = v;
    } else if (!strcmp(name, "out")) {
        cli->out = v;
    } else if (!strcmp(name, "stop-after")) {
        long l;
        if (parse_long(v, 1, STOP_AFTER_MAX, &l))
            return -1;
        cli->stop_after = (int)l;
    } else if (!strcmp(name, "giveup")) {
        long l;
        if (!strcmp(v, "off")) cfg->exp.giveup_total_steps = 0;
        else if (parse_long(v, 1, 1L << 60, &l)) {
            fprintf(stderr, "drl-train: (--giveup also takes off)\n");
            return -1;
        } else cfg->exp.giveup_total_steps = l;
    } else {
        return cli_apply_setting(PROG, train_settings, cfg, name, v);
    }
    return 0;
}

/* Options that take a value and are not a problem's own (apply_generic handles them, with
 * problem, scheme and preset read first). */
static const char *const generic_value_opts[] = {
    "problem", "scheme", "preset", "log", "policy-dir", "out", "runs", "episodes", "seed", "jobs",
    "alpha", "lambda", "gamma", "epsilon", "epsilon-decay", "tau0", "dec", "explore", "trace",
    "double-trace", "trace-features", "rbf-value", "terminal-bootstrap", "max-steps", "giveup",
    "resume", "stop-after", NULL};
enum { OPT_HELP = 'h', OPT_QUIET = 1000, OPT_DRY_RUN, OPT_OVERWRITE, OPT_VALUE_BASE = 1100 };
#define MAX_LONGOPTS 96

/* The getopt_long table: the flags, the generic options, then every problem's own options
 * (whether they apply to the chosen problem is decided after parsing). */
static int build_longopts(struct option *lo, const char **names)
{
    int n = 0;
    lo[n++] = (struct option){"help", no_argument, NULL, OPT_HELP};
    lo[n++] = (struct option){"quiet", no_argument, NULL, OPT_QUIET};
    lo[n++] = (struct option){"dry-run", no_argument, NULL, OPT_DRY_RUN};
    lo[n++] = (struct option){"overwrite", no_argument, NULL, OPT_OVERWRITE};
    int k = 0;
    for (int i = 0; generic_value_opts[i]; i++, k++) {
        names[k] = generic_value_opts[i];
        lo[n++] = (struct option){generic_value_opts[i], required_argument, NULL,
                                  OPT_VALUE_BASE + k};
    }
    for (int i = 0; train_features_option_names[i]; i++, k++) {
        names[k] = train_features_option_names[i];
        lo[n++] = (struct option){train_features_option_names[i], required_argument, NULL,
                                  OPT_VALUE_BASE + k};
    }
    for (int i = 0; train_coord_option_names[i]; i++, k++) {
        names[k] = train_coord_option_names[i];
        lo[n++] = (struct option){train_coord_option_names[i], required_argument, NULL,
                                  OPT_VALUE_BASE + k};
    }
    for (int p = 0; problem_list[p]; p++)
        for (int i = 0; problem_list[p]->option_names && problem_list[p]->option_names[i]; i++) {
            const char *nm = problem_list[p]->option_names[i];
            int dup = 0;
            for (int j = 0; j < k; j++)
                dup |= !strcmp(names[j], nm);
            if (dup || n >= MAX_LONGOPTS - 1)
                continue;
            names[k] = nm;
            lo[n++] = (struct option){nm, required_argument, NULL, OPT_VALUE_BASE + k};
            k++;
        }
    lo[n] = (struct option){NULL, 0, NULL, 0};
    return k;
}

/* The exploration options that the configured exploration does not use. */
static const char *inapplicable(const train_config_t *cfg, const char *name)
{
    int eg = cfg->exp.explore == EXPLORE_EGREEDY;
    if (eg && (!strcmp(name, "tau0") || !strcmp(name, "dec")))
        return "epsilon-greedy";
    if (!eg && (!strcmp(name, "epsilon") || !strcmp(name, "epsilon-decay")))
        return "softmax";
    return NULL;
}

static void print_config(const train_config_t *cfg, const char *log, const char *policy_dir)
{
    printf("%s %s (preset %s): %d runs x %d episodes, seed %llu, %d jobs\n", cfg->problem,
           cfg->scheme, cfg->preset, cfg->runs, cfg->exp.episodes,
           (unsigned long long)cfg->seed, cfg->jobs);
    printf("  alpha %g, lambda %g, gamma %g, trace %s, double trace %s, trace features %s\n",
           cfg->sarsa.alpha, cfg->sarsa.lambda, cfg->sarsa.gamma,
           cfg->sarsa.trace == SARSA_TRACE_REPLACE ? "replace" : "accumulate",
           cfg->sarsa.double_trace == SARSA_DOUBLE_BEFORE  ? "before"
           : cfg->sarsa.double_trace == SARSA_DOUBLE_AFTER ? "after"
                                                           : "off",
           cfg->sarsa.trace_normalised ? "normalised" : "raw");
    if (cfg->exp.explore == EXPLORE_EGREEDY)
        printf("  epsilon-greedy: epsilon %g, decay %g per episode\n", cfg->exp.epsilon0,
               cfg->exp.epsilon_decay);
    else
        printf("  softmax: tau0 %g, dec %g\n", cfg->exp.tau0, cfg->exp.tau_dec);
    printf("  max steps %d, give-up %ld, terminal bootstrap %s, RBF value %s\n",
           cfg->exp.max_steps, cfg->exp.giveup_total_steps,
           cfg->exp.terminal_bootstrap ? "on" : "off", cfg->grid.normalised ? "normalised" : "raw");
    char feat[160];
    train_features_describe(cfg, feat, sizeof feat);
    printf("  features %s\n", feat);
    printf("  log %s, policies in %s/\n", log, policy_dir);
}

/* ---------------------------------------------------------------- the runs */

/* "runs 3/25, episodes 812/7500, mean return -312.4, goals 100 % (last 50 episodes)" */
static void show_progress(cli_progress_t *pr, run_pool_t *pool, const train_config_t *cfg,
                          long total_episodes, int force)
{
    run_pool_progress_t g;
    run_pool_progress(pool, &g);
    if (g.recent == 0) {
        cli_progress(pr, 0.0, force, "%s %s: runs %d/%d, episodes 0/%ld", cfg->problem,
                     cfg->scheme, g.runs_done, cfg->runs, total_episodes);
        return;
    }
    cli_progress(pr, (double)g.episodes_done / (double)total_episodes, force,
                 "%s %s: runs %d/%d, episodes %ld/%ld, mean return %.1f, goals %.0f %% "
                 "(last %ld episodes)",
                 cfg->problem, cfg->scheme, g.runs_done, cfg->runs, g.episodes_done,
                 total_episodes, g.recent_return, 100.0 * g.recent_goals, g.recent);
}

/* ---------------------------------------------------------------- interruption */

/* The signal that asked the training to end (0: none). The main loop looks at it between
 * waits (at most 200 ms apart); the manifest is marked there, not in the handler. */
static volatile sig_atomic_t g_stop;
/* What an interrupted exit leaves reachable (its workers are still running). */
static run_pool_t *volatile g_pool; /* volatile: a store the compiler keeps */

static void on_stop_signal(int sig) { g_stop = sig; }

static void catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    /* A second Ctrl-C while the manifest is being marked ends the program at once. */
    sa.sa_flags = SA_RESTART | SA_RESETHAND;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

static int train_main(int argc, char **argv, const char *resume_dir, int rec_argc,
                      char **rec_argv);

/* A write of the log or the manifest failed mid-training (a full disk, a size limit): the runs
 * written before stay, the log is closed, the manifest marked "interrupted" if it can still be
 * written, and the user told how to finish. Returns the exit status, 1. */
static int stop_after_write_error(cli_progress_t *pr, train_log_t *log, manifest_t *man,
                                  const char *manifest_path, const char *out, int written,
                                  int runs)
{
    cli_progress_end(pr);
    train_log_close(log); /* its error was reported; the runs before it are whole */
    int marked = manifest_set_status(man, "interrupted") == 0;
    manifest_free(man);
    fprintf(stderr, "drl-train: stopped: %d of %d runs finished and kept", written, runs);
    if (out && marked)
        fprintf(stderr, "; make room, then drl-train --resume %s finishes the experiment\n", out);
    else if (!marked)
        fprintf(stderr, "; the manifest %s could not be marked either\n", manifest_path);
    else
        fprintf(stderr, " (it cannot be resumed: it was not given --out)\n");
    return 1;
}

/* drl-train --resume DIR [--jobs N] [--quiet]: the experiment's recorded command, run again
 * on the folder with its finished runs kept. */
static int resume_main(const char *dir, const char *jobs, int quiet, const char *stop_after)
{
    char err[4400];
    if (!io_is_dir(dir)) {
        fprintf(stderr, "drl-train: --resume %s: %s\n", dir,
                access(dir, F_OK) == 0 ? "not a folder" : "no such experiment folder");
        return 2;
    }
    /* Locked before its manifest is read: a training still writing it is refused here. */
    if (resume_lock_dir(dir, err, sizeof err) < 0) {
        fprintf(stderr, "drl-train: --resume: %s\n", err);
        return 2;
    }
    char manifest_path[4200];
    snprintf(manifest_path, sizeof manifest_path, "%s/%s", dir, MANIFEST_NAME);
    if (access(manifest_path, F_OK) != 0) {
        fprintf(stderr, "drl-train: --resume %s: no %s there (not a drl-train --out "
                "experiment folder)\n", dir, MANIFEST_NAME);
        return 2;
    }
    char **rec, status[32];
    const int n = resume_read_command(manifest_path, &rec, status, sizeof status, err,
                                      sizeof err);
    if (n < 0) {
        fprintf(stderr, "drl-train: --resume: %s\n", err);
        return 2;
    }
    if (!strcmp(status, "complete")) {
        fprintf(stderr, "drl-train: --resume %s: the experiment is complete; nothing to "
                "resume\n", dir);
        free(rec);
        return 2;
    }
    if (strcmp(status, "running") && strcmp(status, "interrupted") && strcmp(status, "failed") &&
        strcmp(status, "stopped")) {
        fprintf(stderr, "drl-train: --resume %s: %s: unknown status '%s'\n", dir,
                manifest_path, status);
        free(rec);
        return 2;
    }
    /* The recorded options (less --overwrite, which a resume must not act on), then the
     * resume's own --jobs and --quiet, which change nothing that is learned. */
    static char **argv2; /* static: reachable at any exit */
    argv2 = calloc((size_t)n + 7, sizeof *argv2);
    if (!argv2) {
        fprintf(stderr, "drl-train: out of memory\n");
        return 1;
    }
    /* ... and less the first training's --stop-after: how far to go now is the resume's. */
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (!strcmp(rec[i], "--stop-after") && i + 1 < n) {
            i++;
            continue;
        }
        if (strcmp(rec[i], "--overwrite") && strncmp(rec[i], "--stop-after=", 13))
            argv2[m++] = rec[i];
    }
    static char jobs_opt[] = "--jobs", quiet_opt[] = "--quiet", stop_opt[] = "--stop-after";
    if (stop_after) {
        argv2[m++] = stop_opt;
        argv2[m++] = (char *)stop_after;
    }
    if (jobs) {
        argv2[m++] = jobs_opt;
        argv2[m++] = (char *)jobs;
    }
    if (quiet)
        argv2[m++] = quiet_opt;
    argv2[m] = NULL;
    const int rc = train_main(m, argv2, dir, n, rec);
    free(argv2);
    free(rec);
    return rc;
}

int main(int argc, char **argv)
{
    io_init("drl-train");
    return train_main(argc, argv, NULL, argc, argv);
}

/* The training: argv the command line (in a resume, the recorded one with the resume's own
 * options; rec_argv is what the manifest records). */
static int train_main(int argc, char **argv, const char *resume_dir, int rec_argc,
                      char **rec_argv)
{
    const char *problem_name = NULL, *scheme = NULL, *preset = "paper";
    const char *resume_arg = NULL;
    int preset_given = 0;
    struct option longopts[MAX_LONGOPTS];
    const char *names[MAX_LONGOPTS];
    build_longopts(longopts, names);
    /* Parse everything first (nothing is done before the whole line is known to be good);
     * the values are applied in order once the problem's preset is configured. */
    int nset = 0, dry_run = 0;
    /* Static: an early usage-error exit leaves them reachable (no LeakSanitizer report). */
    static const char **set_name, **set_value;
    set_name = calloc((size_t)argc + 1, sizeof *set_name);
    set_value = calloc((size_t)argc + 1, sizeof *set_value);
    if (!set_name || !set_value) {
        fprintf(stderr, "drl-train: out of memory\n");
        return 1;
    }
    cli_t cli = {0};
    opterr = 0;
    optind = 0; /* a resume parses a second command line */
    int c;
    while ((c = getopt_long(argc, argv, ":h", longopts, NULL)) != -1) {
        if (c == OPT_HELP) {
            usage(stdout);
            return 0;
        } else if (c == OPT_QUIET) {
            cli.quiet = 1;
        } else if (c == OPT_DRY_RUN) {
            dry_run = 1;
        } else if (c == OPT_OVERWRITE) {
            cli.overwrite = 1;
        } else if (c >= OPT_VALUE_BASE) {
            const char *nm = names[c - OPT_VALUE_BASE];
            if (!strcmp(nm, "problem")) problem_name = optarg;
            else if (!strcmp(nm, "scheme")) scheme = optarg;
            else if (!strcmp(nm, "preset")) preset = optarg, preset_given = 1;
            else if (!strcmp(nm, "resume")) resume_arg = optarg;
            else {
                set_name[nset] = nm;
                set_value[nset++] = optarg;
            }
        } else {
            cli_bad_option(PROG, c, argv);
            usage(stderr);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", PROG, argv[optind]);
        return 2;
    }
    if (resume_arg && resume_dir) {
        fprintf(stderr, "drl-train: --resume %s: its manifest's command holds --resume\n",
                resume_dir);
        return 2;
    }
    if (resume_arg) {
        /* Everything that is learned comes from the manifest: only what does not change the
         * results goes with --resume. */
        const char *jobs = NULL, *stop = NULL;
        const char *other = problem_name ? "--problem" : scheme ? "--scheme"
                            : preset_given ? "--preset" : dry_run ? "--dry-run"
                            : cli.overwrite ? "--overwrite" : NULL;
        for (int i = 0; i < nset && !other; i++) {
            if (!strcmp(set_name[i], "jobs"))
                jobs = set_value[i];
            else if (!strcmp(set_name[i], "stop-after"))
                stop = set_value[i];
            else
                other = set_name[i];
        }
        if (other) {
            fprintf(stderr, "drl-train: --resume takes the experiment's options from its "
                    "manifest; %s%s does not go with it (only --jobs, --quiet and --stop-after "
                    "do)\n",
                    other[0] == '-' ? "" : "--", other);
            return 2;
        }
        if (jobs) {
            long j;
            snprintf(g_optname, sizeof g_optname, "--jobs");
            if (parse_long(jobs, 1, 4096, &j))
                return 2;
        }
        if (stop) {
            long j;
            snprintf(g_optname, sizeof g_optname, "--stop-after");
            if (parse_long(stop, 1, STOP_AFTER_MAX, &j))
                return 2;
        }
        free(set_name);
        free(set_value);
        return resume_main(resume_arg, jobs, cli.quiet, stop);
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
    char err[512];
    if (problem_configure(prob, &cfg, scheme, preset, err, sizeof err) != RL_OK) {
        fprintf(stderr, "drl-train: %s: --scheme %s --preset %s: %s\n", prob->name, scheme,
                preset, err);
        return 2;
    }
    manifest_opts_t mopts = {0};
    for (int i = 0; i < nset; i++) {
        const char *name = set_name[i], *value = set_value[i];
        snprintf(g_optname, sizeof g_optname, "--%s", name);
        manifest_note_option(&mopts, name, value);
        int r = train_coord_option(&cfg, name, value);
        if (r == 1)
            r = train_features_option(&cfg, name, value);
        if (r == 1)
            r = apply_generic(&cfg, &cli, name, value);
        if (r < 0)
            return 2;
        if (r == 0)
            continue;
        int st = prob->set_option ? prob->set_option(&cfg, name, value, err, sizeof err)
                                  : RL_ERR_UNKNOWN;
        if (st == RL_ERR_UNKNOWN) {
            fprintf(stderr, "drl-train: option --%s does not apply to problem %s (see --help)\n",
                    name, prob->name);
            return 2;
        }
        if (st != RL_OK) {
            fprintf(stderr, "drl-train: %s\n", err);
            return 2;
        }
    }
    /* An option the final configuration does not use is refused, not silently recorded. */
    for (int i = 0; i < nset; i++) {
        const char *how = inapplicable(&cfg, set_name[i]);
        if (how) {
            int eg = !strcmp(how, "epsilon-greedy");
            fprintf(stderr,
                    "drl-train: option --%s does not apply: %s %s explores %s (with --explore "
                    "%s it would)\n",
                    set_name[i], cfg.problem, cfg.scheme, how, eg ? "softmax" : "egreedy");
            return 2;
        }
    }
    if (train_features_apply(&cfg, err, sizeof err) != 0) {
        fprintf(stderr, "drl-train: %s\n", err);
        return 2;
    }
    char out_log[4096], out_pol[4096], manifest_path[4096];
    if (resume_dir) {
        if (cli.log || cli.policy_dir || !cli.out) {
            fprintf(stderr, "drl-train: --resume %s: only an experiment whose log and "
                    "policies are in its --out folder can be resumed (its command gave "
                    "%s)\n", resume_dir, cli.log ? "--log" : cli.policy_dir ? "--policy-dir"
                                                                      : "no --out");
            return 2;
        }
        /* The folder as named now (the recorded --out may be relative to another cwd). */
        cli.out = resume_dir;
    }
    /* Checked before --dry-run, which says whether the command would run. */
    if (cli.stop_after && !cli.out) {
        fprintf(stderr, "drl-train: --stop-after needs --out (the experiment it stops is "
                "finished later by --resume DIR)\n");
        return 2;
    }
    if (cli.stop_after && !resume_dir && (cli.log || cli.policy_dir)) {
        fprintf(stderr, "drl-train: --stop-after does not go with %s: the experiment it stops "
                "is finished by --resume DIR, which needs its log and policies in its --out "
                "folder\n", cli.log ? "--log" : "--policy-dir");
        return 2;
    }
    if (cli.out) {
        snprintf(out_log, sizeof out_log, "%s/train.lcmlog", cli.out);
        snprintf(out_pol, sizeof out_pol, "%s/policies", cli.out);
        snprintf(manifest_path, sizeof manifest_path, "%s/%s", cli.out, MANIFEST_NAME);
        if (!cli.log)
            cli.log = out_log;
        if (!cli.policy_dir)
            cli.policy_dir = out_pol;
    } else if (cli.log) {
        size_t L = strlen(cli.log);
        int cut = L > 7 && !strcmp(cli.log + L - 7, ".lcmlog") ? 7 : 0;
        snprintf(manifest_path, sizeof manifest_path, "%.*s.manifest.json", (int)(L - cut),
                 cli.log);
    } else {
        fprintf(stderr, "drl-train: --out DIR or --log FILE.lcmlog is required (see --help)\n");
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
    if (dry_run) {
        print_config(&cfg, cli.log, policy_dir);
        /* The experiment it would be (the manifest's "experiment" and "config_hash"), so a
         * script can tell whether a folder already holds it. */
        char hash[17], id[200];
        manifest_config_hash(&cfg, &mopts, hash);
        manifest_experiment_id(&cfg, hash, id, sizeof id);
        printf("  experiment %s (configuration %s)\n", id, hash);
        return 0;
    }
    if (cli.out && !resume_dir) {
        char perr[4200];
        if (manifest_prepare_dir(cli.out, cli.overwrite, perr, sizeof perr) != 0) {
            fprintf(stderr, "drl-train: --out: %s\n", perr);
            return 2;
        }
    }
    if (cli_output_file(PROG, "--log", cli.log) != 0 ||
        cli_make_dir(PROG, "--policy-dir", policy_dir) != 0)
        return 1;
    int E = cfg.exp.episodes;
    int jobs = cfg.jobs < cfg.runs ? cfg.jobs : cfg.runs;
    double t0 = cli_now();
    run_pool_t *pool;
    int pst = run_pool_create(&pool, prob, &cfg, policy_dir, jobs);
    if (pst != RL_OK) {
        fprintf(stderr, "drl-train: cannot start %d runs x %d episodes: out of memory\n",
                cfg.runs, E);
        return 1;
    }
    g_pool = pool;
    /* A resume: the runs the manifest lists as finished come back from the log (cut after
     * them), the rest are trained and appended. */
    int kept = 0;
    long kept_events = -1;
    static uint8_t *old_manifest; /* static: reachable at any exit */
    if (resume_dir) {
        char rerr[4600], hash[17];
        size_t len;
        manifest_config_hash(&cfg, &mopts, hash);
        if (io_read_file(manifest_path, 0, &old_manifest, &len) != 0) {
            fprintf(stderr, "drl-train: --resume: cannot read %s: %s\n", manifest_path,
                    strerror(errno));
            return 1;
        }
        char note[400];
        kept = resume_finished_runs(manifest_path, policy_dir, &cfg, hash, rerr, sizeof rerr);
        if (kept < 0 || resume_restore_runs(cli.log, &cfg, pool, kept, &kept_events, note,
                                            sizeof note, rerr, sizeof rerr)) {
            fprintf(stderr, "drl-train: --resume: %s\n", rerr);
            return 1;
        }
        if (note[0])
            fprintf(stderr, "drl-train: --resume: %s: %s\n", cli.log, note);
        resume_remove_temporaries(cli.out);
        resume_remove_temporaries(policy_dir);
        fprintf(stderr, "drl-train: resuming %s: %d of %d runs kept\n", cli.out, kept,
                cfg.runs);
    }
    train_log_t *log = train_log_open(cli.log, kept_events);
    if (!log) {
        fprintf(stderr, "drl-train: cannot open log %s for writing: %s\n", cli.log,
                strerror(errno));
        return 1;
    }
    manifest_t *man = manifest_begin(manifest_path, &cfg, &mopts, rec_argc, rec_argv, cli.log,
                                     policy_dir, jobs);
    if (!man || (old_manifest && manifest_adopt_runs(man, (const char *)old_manifest, kept))) {
        fprintf(stderr, "drl-train: cannot write manifest %s: %s\n", manifest_path,
                strerror(errno));
        if (man)
            manifest_free(man);
        train_log_close(log);
        free(old_manifest);
        free(set_name);
        free(set_value);
        return 1;
    }
    free(old_manifest);
    old_manifest = NULL;
    train_log_set_identity(log, manifest_id(man), manifest_hash(man));
    free(set_name);
    free(set_value);
    catch_stop_signals();
    /* --stop-after: the runs below it only (those kept by a resume count). */
    const int until = cli.stop_after && cli.stop_after < cfg.runs ? cli.stop_after : cfg.runs;
    run_pool_limit(pool, until);
    pst = run_pool_run(pool, kept);
    if (pst != RL_OK) {
        fprintf(stderr, "drl-train: cannot start %d runs x %d episodes: no worker thread\n",
                cfg.runs, E);
        return 1;
    }
    cli_progress_t pr;
    cli_progress_init(&pr, PROG, !cli.quiet);
    if (!cli.quiet)
        fprintf(stderr, "drl-train: %s %s (preset %s): %d runs x %d episodes on %d threads\n",
                cfg.problem, cfg.scheme, cfg.preset, cfg.runs, E, jobs);

    /* Write runs in run order as they finish, so the log holds the same events in the same
     * order for any --jobs (only the measured wall times and the wall-clock stamps differ). */
    int failed = 0;
    long total_episodes = (long)until * E;
    int written = kept;
    while (written < until) {
        if (g_stop) {
            /* The runs written so far stay (log and manifest agree on them); the ones in
             * progress are lost and a --resume trains them again. */
            const int sig = g_stop;
            cli_progress_end(&pr);
            const int lrc = train_log_close(log);
            if (lrc != 0)
                fprintf(stderr, "drl-train: writing %s failed: %s\n", cli.log,
                        strerror(errno));
            if (manifest_set_status(man, "interrupted") != 0) {
                fprintf(stderr, "drl-train: cannot write manifest %s: %s\n", manifest_path,
                        strerror(errno));
                return 1;
            }
            manifest_free(man);
            fprintf(stderr, "drl-train: interrupted by %s: %d of %d runs finished and kept; ",
                    sig == SIGINT ? "SIGINT" : "SIGTERM", written, cfg.runs);
            if (cli.out)
                fprintf(stderr, "drl-train --resume %s finishes the experiment\n", cli.out);
            else
                fprintf(stderr, "it cannot be resumed (it was not given --out)\n");
            return 128 + sig;
        }
        const run_result_t *rr = run_pool_wait(pool, written, 200);
        if (!rr) {
            show_progress(&pr, pool, &cfg, total_episodes, 0);
            continue;
        }
        if (rr->failed)
            failed++;
        double fp = stats_window_mean(rr->index, E, cfg.final_window);
        if (train_log_write_run(log, &cfg, written, rr->seed, rr->rec, rr->index, rr->utime,
                                rr->run_utime, rr->env_steps, rr->wall_s, fp) != 0) {
            fprintf(stderr, "\ndrl-train: writing %s failed: %s\n", cli.log, strerror(errno));
            return stop_after_write_error(&pr, log, man, manifest_path, cli.out, written,
                                          cfg.runs);
        }
        if (manifest_record_run(man, &cfg, written, rr->seed, rr->rec, fp, rr->env_steps,
                                rr->wall_s, policy_dir, !rr->failed, rr->diverged) != 0) {
            fprintf(stderr, "\ndrl-train: writing %s failed: %s\n", manifest_path,
                    strerror(errno));
            return stop_after_write_error(&pr, log, man, manifest_path, cli.out, written,
                                          cfg.runs);
        }
        written++;
        show_progress(&pr, pool, &cfg, total_episodes, 0);
    }
    show_progress(&pr, pool, &cfg, total_episodes, 1);
    cli_progress_end(&pr);
    run_pool_join(pool);
    double wall = cli_now() - t0;
    if (train_log_close(log) != 0) {
        fprintf(stderr, "drl-train: writing %s failed: %s\n", cli.log, strerror(errno));
        return 1;
    }
    if (until < cfg.runs) {
        /* --stop-after: the runs written stay, as after an interruption, and the manifest
         * says so; no summary yet (it is over all runs). */
        const int mst = manifest_set_status(man, "stopped");
        manifest_free(man);
        run_pool_free(pool);
        if (mst != 0) {
            fprintf(stderr, "drl-train: cannot write manifest %s: %s\n", manifest_path,
                    strerror(errno));
            return 1;
        }
        fprintf(stderr, "drl-train: stopped after %d of %d runs (--stop-after %d); "
                "drl-train --resume %s trains the rest\n", written, cfg.runs, cli.stop_after,
                cli.out);
        return failed ? 1 : 0;
    }

    /* Summary: the paper's index and the joint-goal return, averaged over runs. */
    double *curve = calloc((size_t)E, sizeof(double));
    double *joint = calloc((size_t)E, sizeof(double));
    long steps = 0, steps_here = 0; /* steps_here: of the runs trained by this process */
    double cpu = 0.0;
    for (int r = 0; r < cfg.runs; r++) {
        const run_result_t *rr = run_pool_result(pool, r);
        for (int e = 0; e < E; e++) {
            curve[e] += rr->index[e] / cfg.runs;
            joint[e] += rr->rec[e].global_return / cfg.runs;
        }
        steps += rr->env_steps;
        if (r >= kept)
            steps_here += rr->env_steps;
        cpu += rr->cpu_s;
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
    if (cfg.authors_window > 0.0) {
        int from = (int)ceil(cfg.authors_window * E - 1e-9); /* 1-based first episode */
        if (from < 1)
            from = 1;
        int w = E - from + 1;
        printf("\n  final performance, authors' window (episodes %d-%d): %.2f (paper index)", from,
               E, stats_window_mean(curve, E, w));
        if (cfg.report_joint)
            printf(", %.2f (joint-goal return)", stats_window_mean(joint, E, w));
    }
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
    printf("  environment steps: %ld (%.0f steps/s per core)\n", steps,
           cpu > 0 ? steps_here / cpu : 0.0);
    printf("  wall time: %.2f s on %d threads; log %s, policies in %s/\n", wall, jobs, cli.log,
           policy_dir);
    if (manifest_finish(man, stats_window_mean(curve, E, cfg.final_window),
                        stats_window_mean(joint, E, cfg.final_window), ttt >= 0 ? ttt + 1 : -1,
                        ttt_joint >= 0 ? ttt_joint + 1 : -1, cells, steps, wall, cpu,
                        failed) != 0) {
        fprintf(stderr, "drl-train: cannot write manifest %s: %s\n", manifest_path,
                strerror(errno));
        return 1;
    }
    printf("  experiment %s (configuration %s), manifest %s\n", manifest_id(man),
           manifest_hash(man), manifest_path);
    char dlist[512];
    int ndiv = manifest_diverged_runs(man, dlist, sizeof dlist);
    if (ndiv)
        fprintf(stderr,
                "drl-train: %d of %d run(s) diverged (run %s): their weights are not finite or "
                "beyond +-%g, so drl-eval leaves them out of --experiment and refuses them by "
                "name; a smaller --alpha or --lambda learns without that (the manifest's run "
                "records say \"diverged\" and why)\n",
                ndiv, cfg.runs, dlist, QTAB_MAX_WEIGHT);
    manifest_free(man);
    if (failed)
        fprintf(stderr, "drl-train: %d run(s) could not save their policy\n", failed);
    run_pool_free(pool);
    free(curve);
    free(joint);
    return failed ? 1 : 0;
}
