#include "run_pool.h"
#include "cli/io.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rl/qtab.h"
#include "rl/rbf.h"
#include "rl/sarsa.h"
#include "sim/rng.h"

struct run_pool {
    const problem_t *prob;
    const train_config_t *cfg;
    char policy_dir[4096];
    run_result_t *res;
    int *done;
    pthread_t *threads;
    int jobs, joined;
    atomic_int next_run;
    int limit; /* runs below it are trained (cfg->runs unless run_pool_limit) */
    atomic_long episodes_done;
    pthread_mutex_t mu; /* done[] */
    pthread_cond_t cv;
    /* The latest episodes' returns and goals over all runs, for the progress line. */
    pthread_mutex_t pmu;
    double recent_return[RUN_POOL_WINDOW];
    int recent_goal[RUN_POOL_WINDOW];
    long recent_n;
};

static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int64_t wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

typedef struct {
    run_pool_t *pool;
    run_result_t *out;
} episode_ctx_t;

/* After every training episode: its wall-clock stamp and the progress figures (reads the
 * record only; the learning does not see this). */
static void on_episode(void *ctx, int e, const exp_episode_t *rec)
{
    episode_ctx_t *ec = ctx;
    ec->out->utime[e] = wall_us();
    run_pool_t *p = ec->pool;
    pthread_mutex_lock(&p->pmu);
    int k = (int)(p->recent_n++ % RUN_POOL_WINDOW);
    p->recent_return[k] = rec->global_return;
    p->recent_goal[k] = rec->goal != 0;
    pthread_mutex_unlock(&p->pmu);
    atomic_fetch_add(&p->episodes_done, 1);
}

static int run_one(run_pool_t *p, int run, run_result_t *out)
{
    const train_config_t *cfg = p->cfg;
    env_t env;
    void *handle = p->prob->env_create(cfg, &env);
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
        p->prob->env_destroy(handle);
        return st ? st : RL_ERR_NOMEM;
    }
    out->seed = rl_rng_derive(cfg->seed, (uint64_t)run);
    rl_rng_t rng;
    rl_rng_seed(&rng, out->seed);
    double t0 = io_now(), c0 = cpu_s();
    episode_ctx_t ec = {p, out};
    out->env_steps = exp_run_cb(&cfg->exp, &env, &cfg->grid, &s, &rng, scratch, out->rec,
                                on_episode, &ec);
    out->wall_s = io_now() - t0;
    out->cpu_s = cpu_s() - c0;
    out->run_utime = wall_us();
    p->prob->paper_index(cfg, out->rec, cfg->exp.episodes, out->index);

    qtab_t q;
    st = qtab_from_scheme(&q, cfg->problem, cfg->scheme, &cfg->grid, &s);
    out->diverged[0] = '\0'; /* the check names the first bad weight there, if any */
    if (st == RL_OK)
        qtab_check_weights(&q, out->diverged, sizeof out->diverged);
    if (st == RL_OK) {
        char path[4200];
        snprintf(path, sizeof path, "%s/%s-run%02d.qtab", p->policy_dir, cfg->scheme, run);
        st = qtab_save(path, &q);
        if (st)
            fprintf(stderr, "\ndrl-train: cannot write policy %s: %s (%s)\n", path,
                    rl_status_str(st), strerror(errno));
        qtab_free(&q);
    }
    free(scratch);
    scheme_free(&s);
    p->prob->env_destroy(handle);
    return st;
}

static void *worker(void *arg)
{
    run_pool_t *p = arg;
    sarsa_fast_float_mode();
    for (;;) {
        int run = atomic_fetch_add(&p->next_run, 1);
        if (run >= p->limit)
            break;
        int st = run_one(p, run, &p->res[run]);
        pthread_mutex_lock(&p->mu);
        p->res[run].failed = st != RL_OK;
        p->done[run] = 1;
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
    }
    return NULL;
}

int run_pool_create(run_pool_t **out, const problem_t *prob, const train_config_t *cfg,
                    const char *policy_dir, int jobs)
{
    *out = NULL;
    run_pool_t *p = calloc(1, sizeof *p);
    if (!p)
        return RL_ERR_NOMEM;
    p->prob = prob;
    p->cfg = cfg;
    p->joined = 1; /* no thread yet */
    snprintf(p->policy_dir, sizeof p->policy_dir, "%s", policy_dir);
    p->jobs = jobs < cfg->runs ? jobs : cfg->runs;
    size_t E = (size_t)cfg->exp.episodes;
    p->res = calloc((size_t)cfg->runs, sizeof *p->res);
    p->done = calloc((size_t)cfg->runs, sizeof *p->done);
    p->threads = calloc((size_t)p->jobs, sizeof *p->threads);
    int ok = p->res && p->done && p->threads;
    for (int r = 0; ok && r < cfg->runs; r++) {
        p->res[r].rec = calloc(E, sizeof(exp_episode_t));
        p->res[r].index = calloc(E, sizeof(double));
        p->res[r].utime = calloc(E, sizeof(int64_t));
        ok = p->res[r].rec && p->res[r].index && p->res[r].utime;
    }
    if (!ok) {
        run_pool_free(p);
        return RL_ERR_NOMEM;
    }
    atomic_init(&p->next_run, 0);
    p->limit = cfg->runs;
    atomic_init(&p->episodes_done, 0);
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    pthread_mutex_init(&p->pmu, NULL);
    *out = p;
    return RL_OK;
}

run_result_t *run_pool_slot(run_pool_t *p, int run) { return &p->res[run]; }

void run_pool_limit(run_pool_t *p, int n)
{
    p->limit = n < 0 ? 0 : n > p->cfg->runs ? p->cfg->runs : n;
}

int run_pool_run(run_pool_t *p, int first_run)
{
    for (int r = 0; r < first_run && r < p->cfg->runs; r++)
        p->done[r] = 1;
    atomic_store(&p->next_run, first_run);
    atomic_store(&p->episodes_done, (long)first_run * p->cfg->exp.episodes);
    const int left = p->limit - first_run;
    if (p->jobs > left)
        p->jobs = left;
    if (p->jobs <= 0) {
        p->jobs = 0;
        return RL_OK;
    }
    p->joined = 0;
    for (int j = 0; j < p->jobs; j++)
        if (pthread_create(&p->threads[j], NULL, worker, p) != 0) {
            /* the ones started finish the runs; nothing more is started */
            p->jobs = j;
            if (j == 0) {
                p->joined = 1;
                return RL_ERR_ARG;
            }
            break;
        }
    return RL_OK;
}

int run_pool_start(run_pool_t **out, const problem_t *prob, const train_config_t *cfg,
                   const char *policy_dir, int jobs)
{
    int st = run_pool_create(out, prob, cfg, policy_dir, jobs);
    if (st == RL_OK && (st = run_pool_run(*out, 0)) != RL_OK) {
        run_pool_free(*out);
        *out = NULL;
    }
    return st;
}

const run_result_t *run_pool_wait(run_pool_t *p, int run, int timeout_ms)
{
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += timeout_ms / 1000;
    until.tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
    if (until.tv_nsec >= 1000000000L) {
        until.tv_sec++;
        until.tv_nsec -= 1000000000L;
    }
    pthread_mutex_lock(&p->mu);
    int rc = 0;
    while (!p->done[run] && rc == 0)
        rc = pthread_cond_timedwait(&p->cv, &p->mu, &until);
    int done = p->done[run];
    pthread_mutex_unlock(&p->mu);
    return done ? &p->res[run] : NULL;
}

const run_result_t *run_pool_result(const run_pool_t *p, int run) { return &p->res[run]; }

void run_pool_progress(run_pool_t *p, run_pool_progress_t *out)
{
    memset(out, 0, sizeof *out);
    pthread_mutex_lock(&p->mu);
    for (int r = 0; r < p->cfg->runs; r++)
        out->runs_done += p->done[r];
    pthread_mutex_unlock(&p->mu);
    out->episodes_done = atomic_load(&p->episodes_done);
    pthread_mutex_lock(&p->pmu);
    long n = p->recent_n < RUN_POOL_WINDOW ? p->recent_n : RUN_POOL_WINDOW;
    double ret = 0.0;
    int goals = 0;
    for (long i = 0; i < n; i++) {
        ret += p->recent_return[i];
        goals += p->recent_goal[i];
    }
    pthread_mutex_unlock(&p->pmu);
    out->recent = n;
    if (n > 0) {
        out->recent_return = ret / (double)n;
        out->recent_goals = (double)goals / (double)n;
    }
}

void run_pool_join(run_pool_t *p)
{
    if (p->joined)
        return;
    for (int j = 0; j < p->jobs; j++)
        pthread_join(p->threads[j], NULL);
    p->joined = 1;
}

void run_pool_free(run_pool_t *p)
{
    if (!p)
        return;
    run_pool_join(p);
    if (p->res)
        for (int r = 0; r < p->cfg->runs; r++) {
            free(p->res[r].rec);
            free(p->res[r].index);
            free(p->res[r].utime);
        }
    free(p->res);
    free(p->done);
    free(p->threads);
    free(p);
}
