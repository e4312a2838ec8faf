#define _DEFAULT_SOURCE /* realpath */
#include "manifest.h"
#include "train_settings.h"
#include "train_log.h"
#include "train_resume.h"

#include <dirent.h>
#include <stdarg.h>
#include <errno.h>
#include <gnu/libc-version.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli/io.h"

#ifndef DRL_CODE_VERSION
#define DRL_CODE_VERSION "unknown"
#endif
#ifndef DRL_LCM_VERSION
#define DRL_LCM_VERSION "unknown"
#endif
#ifndef DRL_BOX2D_VERSION
#define DRL_BOX2D_VERSION "unknown"
#endif

/* ---------------------------------------------------------------- configuration and hash */

void manifest_note_option(manifest_opts_t *o, const char *name, const char *value)
{
    for (int i = 0; i < o->n; i++)
        if (!strcmp(o->name[i], name)) {
            o->value[i] = value; /* the last one given wins, as in drl-train's parsing */
            return;
        }
    if (o->n < MANIFEST_MAX_OPTS) {
        o->name[o->n] = name;
        o->value[o->n] = value;
        o->n++;
    }
}

/* Options that do not change what is learned, and options whose resolved value is written
 * from train_config_t below (so --alpha 0.20, --alpha 0.2 and the default 0.2 agree). */
static const char *const not_hashed[] = {
    "log", "policy-dir", "out", "overwrite", "runs", "seed", "jobs", "quiet", "help", "stop-after",
    "problem", "scheme", "preset", "episodes", "alpha", "lambda", "gamma", "epsilon",
    "epsilon-decay", "tau0", "dec", "explore", "trace", "double-trace", "trace-features",
    "rbf-value", "terminal-bootstrap", "max-steps", "giveup", "features", "support", "tilings",
    "tile-width", "trace-cutoff", NULL};

static int is_not_hashed(const char *name)
{
    for (int i = 0; not_hashed[i]; i++)
        if (!strcmp(not_hashed[i], name))
            return 1;
    return 0;
}

typedef struct {
    char *buf;
    size_t n, len;
} sbuf_t;

static void put(sbuf_t *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(sbuf_t *s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    size_t room = s->len < s->n ? s->n - s->len : 0;
    int k = vsnprintf(room ? s->buf + s->len : NULL, room, fmt, ap);
    va_end(ap);
    if (k > 0)
        s->len += (size_t)k;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

size_t manifest_config_text(const train_config_t *cfg, const manifest_opts_t *o, char *buf,
                            size_t n)
{
    sbuf_t s = {buf, n, 0};
    if (n)
        buf[0] = '\0';
    put(&s, "problem=%s\nscheme=%s\npreset=%s\nepisodes=%d\n", cfg->problem, cfg->scheme,
        cfg->preset, cfg->exp.episodes);
    /* The named parameters of every run record (train_log_params), so a parameter added
     * there is covered here without another edit; then what they leave out. */
    const char *names[TRAIN_MAX_PARAMS];
    double values[TRAIN_MAX_PARAMS];
    int np = train_log_params(cfg, names, values, TRAIN_MAX_PARAMS);
    for (int i = 0; i < np && i < TRAIN_MAX_PARAMS; i++)
        put(&s, "%s=%.17g\n", names[i], values[i]);
    put(&s, "explore=%d\n", (int)cfg->exp.explore);
    for (int d = 0; d < cfg->grid.ndims; d++) {
        put(&s, "rbf.%s=%d:", cfg->dim_names[d] ? cfg->dim_names[d] : "?", cfg->grid.ncores[d]);
        for (int c = 0; c < cfg->grid.ncores[d]; c++)
            put(&s, "%s%.17g/%.17g", c ? "," : "", cfg->grid.centre[d][c], cfg->grid.sigma[d][c]);
        put(&s, "\n");
    }
    put(&s, "ncmd=%d\n", cfg->ncmd);
    for (int i = 0; i < cfg->nagents; i++) {
        const rl_agent_spec_t *a = &cfg->agents[i];
        put(&s, "agent%d=%d:", i, a->nactions);
        for (int k = 0; k < a->nactions; k++)
            for (int j = 0; j < a->ncomp; j++)
                put(&s, "%s%.17g", (k || j) ? "," : "", a->value[k][j]);
        put(&s, "\n");
    }
    /* The problem's own options (and any option this file does not know), as given. */
    const char *extra[MANIFEST_MAX_OPTS];
    char lines[MANIFEST_MAX_OPTS][256];
    int ne = 0;
    for (int i = 0; o && i < o->n; i++) {
        if (is_not_hashed(o->name[i]))
            continue;
        snprintf(lines[ne], sizeof lines[ne], "option.%s=%s", o->name[i],
                 o->value[i] ? o->value[i] : "");
        extra[ne] = lines[ne];
        ne++;
    }
    qsort(extra, (size_t)ne, sizeof extra[0], cmp_str);
    for (int i = 0; i < ne; i++)
        put(&s, "%s\n", extra[i]);
    return s.len;
}

static uint64_t fnv1a64(const char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t i = 0; i < n; i++) {
        h ^= (unsigned char)p[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

void manifest_experiment_id(const train_config_t *cfg, const char *hash, char *id, size_t n)
{
    snprintf(id, n, "%s-%s-%.8s-s%llu-n%d", cfg->problem, cfg->scheme, hash,
             (unsigned long long)cfg->seed, cfg->runs);
}

void manifest_config_hash(const train_config_t *cfg, const manifest_opts_t *o, char hash[17])
{
    size_t len = manifest_config_text(cfg, o, NULL, 0);
    char *text = malloc(len + 1);
    if (!text) {
        snprintf(hash, 17, "%016llx", 0ULL);
        return;
    }
    manifest_config_text(cfg, o, text, len + 1);
    snprintf(hash, 17, "%016llx", (unsigned long long)fnv1a64(text, len));
    free(text);
}

/* ---------------------------------------------------------------- the folder */

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return errno == ENOENT ? 0 : -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

int manifest_prepare_dir(const char *dir, int overwrite, char *err, size_t nerr)
{
    struct stat st;
    if (stat(dir, &st) == 0 && !S_ISDIR(st.st_mode)) {
        snprintf(err, nerr, "%s exists and is not a folder", dir);
        return -1;
    }
    if (io_mkdir_p(dir) != 0) {
        snprintf(err, nerr, "cannot create experiment folder %s: %s", dir, strerror(errno));
        return -1;
    }
    if (resume_lock_dir(dir, err, nerr) < 0)
        return -1;
    int n = count_entries(dir);
    if (n < 0) {
        snprintf(err, nerr, "cannot read folder %s: %s", dir, strerror(errno));
        return -1;
    }
    if (n > 0 && !overwrite) {
        snprintf(err, nerr,
                 "experiment folder %s is not empty (%d entr%s); give --overwrite to replace "
                 "the experiment in it, or another --out",
                 dir, n, n == 1 ? "y" : "ies");
        return -1;
    }
    if (n > 0) {
        char p[PATH_MAX];
        snprintf(p, sizeof p, "%s/%s", dir, MANIFEST_NAME);
        unlink(p);
        snprintf(p, sizeof p, "%s/train.lcmlog", dir);
        unlink(p);
        snprintf(p, sizeof p, "%s/policies", dir);
        DIR *d = opendir(p);
        if (d) {
            struct dirent *e;
            while ((e = readdir(d))) {
                size_t L = strlen(e->d_name);
                if (L > 5 && !strcmp(e->d_name + L - 5, ".qtab")) {
                    char f[2 * PATH_MAX];
                    if (snprintf(f, sizeof f, "%s/%s", p, e->d_name) >= (int)sizeof f ||
                        unlink(f) != 0) {
                        snprintf(err, nerr, "--overwrite: cannot remove %s: %s", f,
                                 strerror(errno));
                        closedir(d);
                        return -1;
                    }
                }
            }
            closedir(d);
        }
    }
    if (io_mkdir_p(dir) != 0) {
        snprintf(err, nerr, "cannot create experiment folder %s: %s", dir, strerror(errno));
        return -1;
    }
    return 0;
}

/* ---------------------------------------------------------------- the manifest */

struct manifest {
    char path[PATH_MAX];
    char dir[PATH_MAX]; /* absolute folder of the manifest */
    char id[128];
    char hash[17];
    double t0;
    cJSON *root;
    cJSON *runs;
};

static void utc_now(char *buf, size_t n, const char *fmt)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    strftime(buf, n, fmt, &tm);
}

/* path relative to the manifest's folder if it lies inside it, else absolute. */
static void rel_path(const manifest_t *m, const char *path, char *out, size_t n)
{
    char abs[PATH_MAX];
    char dirpart[PATH_MAX];
    snprintf(dirpart, sizeof dirpart, "%s", path);
    char *slash = strrchr(dirpart, '/');
    const char *base = path;
    if (slash) {
        *slash = '\0';
        base = path + (slash - dirpart) + 1;
    } else {
        snprintf(dirpart, sizeof dirpart, ".");
    }
    if (!realpath(dirpart[0] ? dirpart : "/", abs)) {
        snprintf(out, n, "%s", path);
        return;
    }
    size_t L = strlen(m->dir);
    if (!strncmp(abs, m->dir, L) && (abs[L] == '/' || abs[L] == '\0')) {
        if (abs[L] == '\0')
            snprintf(out, n, "%s", base);
        else if (snprintf(out, n, "%s/%s", abs + L + 1, base) >= (int)n)
            snprintf(out, n, "%s", path);
    } else {
        if (snprintf(out, n, "%s/%s", abs, base) >= (int)n)
            snprintf(out, n, "%s", path);
    }
}

/* text and a newline as the file at path, atomically. */
static int write_text(const char *path, const char *text)
{
    io_atomic_t a;
    if (io_atomic_open(&a, path) != 0)
        return -1;
    io_atomic_write(&a, text, strlen(text));
    io_atomic_write(&a, "\n", 1);
    return io_atomic_commit(&a);
}

static int write_atomic(const manifest_t *m)
{
    char *text = cJSON_Print(m->root);
    if (!text) {
        errno = ENOMEM;
        return -1;
    }
    const int rc = write_text(m->path, text);
    const int e = errno;
    free(text);
    errno = e;
    return rc;
}

/* An option name as a JSON key: its dashes as underscores (double-trace -> double_trace). */
static void json_key(const char *name, char *key, size_t n)
{
    snprintf(key, n, "%s", name);
    for (char *p = key; *p; p++)
        if (*p == '-')
            *p = '_';
}

static void add_config(cJSON *c, const train_config_t *cfg, const manifest_opts_t *o)
{
    cJSON_AddNumberToObject(c, "episodes", cfg->exp.episodes);
    cJSON_AddNumberToObject(c, "alpha", cfg->sarsa.alpha);
    cJSON_AddNumberToObject(c, "lambda", cfg->sarsa.lambda);
    cJSON_AddNumberToObject(c, "gamma", cfg->sarsa.gamma);
    cJSON_AddNumberToObject(c, "epsilon", cfg->exp.epsilon0);
    cJSON_AddNumberToObject(c, "epsilon_decay", cfg->exp.epsilon_decay);
    cJSON_AddNumberToObject(c, "tau0", cfg->exp.tau0);
    cJSON_AddNumberToObject(c, "dec", cfg->exp.tau_dec);
    /* explore, trace, double_trace, trace_features, rbf_value: the option's word. */
    static const char *const words[] = {"explore", "trace", "double-trace", "trace-features",
                                        "rbf-value", NULL};
    for (int i = 0; words[i]; i++) {
        char key[32];
        json_key(words[i], key, sizeof key);
        const char *w = train_setting_word(cfg, words[i]);
        cJSON_AddStringToObject(c, key, w ? w : "?");
    }
    cJSON_AddBoolToObject(c, "terminal_bootstrap", cfg->exp.terminal_bootstrap);
    cJSON_AddNumberToObject(c, "max_steps", cfg->exp.max_steps);
    cJSON_AddNumberToObject(c, "giveup_total_steps", (double)cfg->exp.giveup_total_steps);
    cJSON_AddNumberToObject(c, "threshold", cfg->threshold);
    cJSON_AddNumberToObject(c, "final_window", cfg->final_window);
    cJSON *cores = cJSON_AddObjectToObject(c, "rbf_cores");
    for (int d = 0; d < cfg->grid.ndims; d++)
        cJSON_AddNumberToObject(cores, cfg->dim_names[d] ? cfg->dim_names[d] : "?",
                                cfg->grid.ncores[d]);
    const train_features_t *f = &cfg->features;
    cJSON_AddStringToObject(c, "features", rbf_kind_name(f->kind));
    if (f->kind == RBF_COMPACT)
        cJSON_AddNumberToObject(c, "support", f->support);
    if (f->kind == RBF_TILES) {
        cJSON_AddNumberToObject(c, "tilings", f->tilings);
        cJSON_AddNumberToObject(c, "tile_width", f->tile_width);
    }
    if (f->kind != RBF_GAUSS) {
        cJSON_AddNumberToObject(c, "trace_cutoff", f->trace_cutoff);
        cJSON_AddNumberToObject(c, "nfeatures", cfg->grid.nfeatures);
    }
    cJSON *na = cJSON_AddArrayToObject(c, "nactions");
    for (int i = 0; i < cfg->nagents; i++)
        cJSON_AddItemToArray(na, cJSON_CreateNumber(cfg->agents[i].nactions));
    for (int i = 0; o && i < o->n; i++)
        if (!is_not_hashed(o->name[i])) {
            char key[96];
            json_key(o->name[i], key, sizeof key);
            cJSON_AddStringToObject(c, key, o->value[i] ? o->value[i] : "");
        }
}

manifest_t *manifest_begin(const char *path, const train_config_t *cfg,
                           const manifest_opts_t *o, int argc, char **argv, const char *log,
                           const char *policy_dir, int jobs)
{
    manifest_t *m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    snprintf(m->path, sizeof m->path, "%s", path);
    char d[PATH_MAX];
    snprintf(d, sizeof d, "%s", path);
    char *slash = strrchr(d, '/');
    if (slash)
        *slash = '\0';
    if (!realpath(slash ? (d[0] ? d : "/") : ".", m->dir)) {
        free(m);
        return NULL;
    }
    manifest_config_hash(cfg, o, m->hash);
    char start[40];
    utc_now(start, sizeof start, "%Y-%m-%dT%H:%M:%SZ");
    /* The id names what was run, not when: the same configuration, seed and run count give
     * the same runs bit for bit (for any --jobs), so they are the same experiment, and the
     * log stays reproducible byte for byte. When it ran is in start_utc. */
    manifest_experiment_id(cfg, m->hash, m->id, sizeof m->id);
    m->t0 = io_now();

    cJSON *r = m->root = cJSON_CreateObject();
    cJSON_AddStringToObject(r, "format", MANIFEST_FORMAT);
    cJSON_AddStringToObject(r, "experiment", m->id);
    cJSON_AddStringToObject(r, "config_hash", m->hash);
    cJSON_AddStringToObject(r, "status", "running");
    cJSON_AddStringToObject(r, "problem", cfg->problem);
    cJSON_AddStringToObject(r, "scheme", cfg->scheme);
    cJSON_AddStringToObject(r, "preset", cfg->preset);
    cJSON_AddNumberToObject(r, "seed", (double)cfg->seed);
    cJSON_AddNumberToObject(r, "runs", cfg->runs);
    cJSON_AddNumberToObject(r, "episodes", cfg->exp.episodes);
    add_config(cJSON_AddObjectToObject(r, "config"), cfg, o);
    size_t len = manifest_config_text(cfg, o, NULL, 0);
    char *text = malloc(len + 1);
    if (text) {
        manifest_config_text(cfg, o, text, len + 1);
        cJSON_AddStringToObject(r, "config_text", text);
        free(text);
    }
    cJSON *cmd = cJSON_AddArrayToObject(r, "command");
    for (int i = 0; i < argc; i++)
        cJSON_AddItemToArray(cmd, cJSON_CreateString(argv[i]));
    char cwd[PATH_MAX];
    if (getcwd(cwd, sizeof cwd))
        cJSON_AddStringToObject(r, "cwd", cwd);
    cJSON_AddStringToObject(r, "code_version", DRL_CODE_VERSION);
    cJSON *lib = cJSON_AddObjectToObject(r, "libraries");
    cJSON_AddStringToObject(lib, "lcm", DRL_LCM_VERSION);
    cJSON_AddStringToObject(lib, "box2d", DRL_BOX2D_VERSION);
    cJSON_AddStringToObject(lib, "cjson", cJSON_Version());
    cJSON_AddStringToObject(lib, "glibc", gnu_get_libc_version());
    cJSON_AddStringToObject(lib, "compiler", __VERSION__);
    struct utsname u;
    if (uname(&u) == 0) {
        cJSON_AddStringToObject(r, "host", u.nodename);
        char sys[3 * sizeof u.release];
        snprintf(sys, sizeof sys, "%s %s %s", u.sysname, u.release, u.machine);
        cJSON_AddStringToObject(r, "system", sys);
    }
    cJSON_AddNumberToObject(r, "jobs", jobs);
    cJSON_AddStringToObject(r, "start_utc", start);
    char rel[PATH_MAX];
    rel_path(m, log, rel, sizeof rel);
    cJSON_AddStringToObject(r, "log", rel);
    char pdir[PATH_MAX + 4];
    snprintf(pdir, sizeof pdir, "%s/x", policy_dir);
    rel_path(m, pdir, rel, sizeof rel);
    size_t rl = strlen(rel); /* "P/x", or "x" alone when the policies sit beside the manifest */
    if (rl >= 2 && !strcmp(rel + rl - 2, "/x"))
        rel[rl - 2] = '\0';
    else if (!strcmp(rel, "x"))
        rel[0] = '\0';
    cJSON_AddStringToObject(r, "policy_dir", rel[0] ? rel : ".");
    m->runs = cJSON_AddArrayToObject(r, "run_results");
    if (write_atomic(m) != 0) {
        manifest_free(m);
        return NULL;
    }
    return m;
}

int manifest_adopt_runs(manifest_t *m, const char *old_text, int n)
{
    cJSON *old = cJSON_Parse(old_text);
    if (!old) {
        errno = EINVAL;
        return -1;
    }
    const cJSON *start = cJSON_GetObjectItem(old, "start_utc");
    if (cJSON_IsString(start))
        cJSON_ReplaceItemInObject(m->root, "start_utc", cJSON_CreateString(start->valuestring));
    cJSON *resumed = cJSON_DetachItemFromObject(old, "resumed_utc");
    if (!cJSON_IsArray(resumed)) {
        cJSON_Delete(resumed);
        resumed = cJSON_CreateArray();
    }
    char now[40];
    utc_now(now, sizeof now, "%Y-%m-%dT%H:%M:%SZ");
    cJSON_AddItemToArray(resumed, cJSON_CreateString(now));
    cJSON_AddItemToObject(m->root, "resumed_utc", resumed);
    const cJSON *runs = cJSON_GetObjectItem(old, "run_results");
    for (int k = 0; k < n; k++) {
        const cJSON *e;
        cJSON_ArrayForEach(e, runs)
        {
            const cJSON *r = cJSON_GetObjectItem(e, "run");
            if (cJSON_IsNumber(r) && r->valueint == k) {
                cJSON_AddItemToArray(m->runs, cJSON_Duplicate(e, 1));
                break;
            }
        }
    }
    cJSON_Delete(old);
    cJSON_AddNumberToObject(m->root, "runs_done", cJSON_GetArraySize(m->runs));
    return write_atomic(m);
}

int manifest_set_status(manifest_t *m, const char *status)
{
    cJSON_ReplaceItemInObject(m->root, "status", cJSON_CreateString(status));
    return write_atomic(m);
}

const char *manifest_id(const manifest_t *m) { return m->id; }
const char *manifest_hash(const manifest_t *m) { return m->hash; }

int manifest_add_run(manifest_t *m, int run, uint64_t seed, double final_index,
                     double final_joint, long env_steps, double wall_s, const char *policy,
                     int policy_saved, const char *diverged)
{
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "run", run);
    char s[32];
    snprintf(s, sizeof s, "%llu", (unsigned long long)seed); /* 64 bits: a double would round */
    cJSON_AddStringToObject(e, "run_seed", s);
    cJSON_AddNumberToObject(e, "final_index", final_index);
    cJSON_AddNumberToObject(e, "final_joint", final_joint);
    cJSON_AddNumberToObject(e, "env_steps", (double)env_steps);
    cJSON_AddNumberToObject(e, "wall_s", wall_s);
    char rel[PATH_MAX];
    rel_path(m, policy, rel, sizeof rel);
    cJSON_AddStringToObject(e, "policy", rel);
    cJSON_AddBoolToObject(e, "policy_saved", policy_saved);
    cJSON_AddBoolToObject(e, "diverged", diverged && *diverged);
    if (diverged && *diverged)
        cJSON_AddStringToObject(e, "diverged_why", diverged);
    cJSON_AddItemToArray(m->runs, e);
    /* Replace only an item that is there: cJSON_ReplaceItemInObject does not take (or free)
     * the new item when the key is missing. */
    if (cJSON_GetObjectItem(m->root, "runs_done"))
        cJSON_ReplaceItemInObject(m->root, "runs_done",
                                  cJSON_CreateNumber(cJSON_GetArraySize(m->runs)));
    else
        cJSON_AddNumberToObject(m->root, "runs_done", cJSON_GetArraySize(m->runs));
    return write_atomic(m);
}

int manifest_record_run(manifest_t *m, const train_config_t *cfg, int run, uint64_t seed,
                        const exp_episode_t *rec, double final_index, long env_steps,
                        double wall_s, const char *policy_dir, int policy_saved,
                        const char *diverged)
{
    int E = cfg->exp.episodes, w = cfg->final_window < E ? cfg->final_window : E;
    double joint = 0.0;
    for (int e = E - w; e < E; e++)
        joint += rec[e].global_return / w;
    char policy[PATH_MAX];
    snprintf(policy, sizeof policy, "%s/%s-run%02d.qtab", policy_dir, cfg->scheme, run);
    return manifest_add_run(m, run, seed, final_index, joint, env_steps, wall_s, policy,
                            policy_saved, diverged);
}

int manifest_diverged_runs(const manifest_t *m, char *list, size_t n)
{
    int count = 0;
    size_t used = 0;
    if (list && n)
        list[0] = '\0';
    cJSON *e;
    cJSON_ArrayForEach(e, m->runs)
    {
        if (!cJSON_IsTrue(cJSON_GetObjectItem(e, "diverged")))
            continue;
        count++;
        cJSON *r = cJSON_GetObjectItem(e, "run");
        if (list && used < n && cJSON_IsNumber(r)) {
            int k = snprintf(list + used, n - used, "%s%d", count > 1 ? ", " : "",
                             (int)r->valuedouble);
            used += k > 0 ? (size_t)k : 0;
        }
    }
    return count;
}

int manifest_finish(manifest_t *m, double final_index, double final_joint, int ttt_index,
                    int ttt_joint, long q_cells, long env_steps, double wall_s, double cpu_s,
                    int failed)
{
    char end[40];
    utc_now(end, sizeof end, "%Y-%m-%dT%H:%M:%SZ");
    cJSON_AddStringToObject(m->root, "end_utc", end);
    cJSON_AddNumberToObject(m->root, "wall_s", wall_s);
    cJSON *s = cJSON_AddObjectToObject(m->root, "summary");
    cJSON_AddNumberToObject(s, "final_index", final_index);
    cJSON_AddNumberToObject(s, "final_joint", final_joint);
    if (ttt_index >= 0)
        cJSON_AddNumberToObject(s, "ttt_index", ttt_index);
    else
        cJSON_AddNullToObject(s, "ttt_index");
    if (ttt_joint >= 0)
        cJSON_AddNumberToObject(s, "ttt_joint", ttt_joint);
    else
        cJSON_AddNullToObject(s, "ttt_joint");
    cJSON_AddNumberToObject(s, "q_cells", (double)q_cells);
    cJSON_AddNumberToObject(s, "env_steps", (double)env_steps);
    cJSON_AddNumberToObject(s, "cpu_s", cpu_s);
    cJSON_AddNumberToObject(s, "steps_per_core_s", cpu_s > 0 ? env_steps / cpu_s : 0.0);
    cJSON_AddNumberToObject(s, "diverged_runs", manifest_diverged_runs(m, NULL, 0));
    cJSON_ReplaceItemInObject(m->root, "status", cJSON_CreateString(failed ? "failed" : "complete"));
    return write_atomic(m);
}

void manifest_free(manifest_t *m)
{
    if (!m)
        return;
    cJSON_Delete(m->root);
    free(m);
}

/* ---------------------------------------------------------------- reading (drl-eval) */

static char *slurp(const char *path, char *err, size_t nerr)
{
    uint8_t *buf;
    size_t len;
    if (io_read_file(path, 0, &buf, &len) != 0) {
        snprintf(err, nerr, "%s: %s", path, strerror(errno));
        return NULL;
    }
    return (char *)buf;
}
typedef struct {
    int run;
    char *path;
} run_path_t;

static int cmp_run(const void *a, const void *b)
{
    return ((const run_path_t *)a)->run - ((const run_path_t *)b)->run;
}

int manifest_read_policies(const char *arg, char ***out, int *complete, char *err, size_t nerr)
{
    char path[PATH_MAX];
    struct stat st;
    if (stat(arg, &st) == 0 && S_ISDIR(st.st_mode))
        snprintf(path, sizeof path, "%s/%s", arg, MANIFEST_NAME);
    else
        snprintf(path, sizeof path, "%s", arg);
    char *text = slurp(path, err, nerr);
    if (!text)
        return -1;
    cJSON *root = cJSON_Parse(text);
    free(text);
    const cJSON *fmt = root ? cJSON_GetObjectItem(root, "format") : NULL;
    if (!root || !cJSON_IsString(fmt) || strcmp(fmt->valuestring, MANIFEST_FORMAT)) {
        snprintf(err, nerr, "%s: not a drl-train manifest (%s)", path,
                 root ? "no \"format\": \"" MANIFEST_FORMAT "\"" : "not valid JSON");
        cJSON_Delete(root);
        return -1;
    }
    const cJSON *status = cJSON_GetObjectItem(root, "status");
    *complete = cJSON_IsString(status) && !strcmp(status->valuestring, "complete");
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    const cJSON *runs = cJSON_GetObjectItem(root, "run_results");
    int n = cJSON_GetArraySize(runs);
    run_path_t *rp = calloc((size_t)(n ? n : 1), sizeof *rp);
    int k = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, runs)
    {
        const cJSON *r = cJSON_GetObjectItem(e, "run");
        const cJSON *p = cJSON_GetObjectItem(e, "policy");
        if (!rp || !cJSON_IsNumber(r) || !cJSON_IsString(p) ||
            !cJSON_IsTrue(cJSON_GetObjectItem(e, "policy_saved")))
            continue;
        size_t L = strlen(dir) + strlen(p->valuestring) + 2;
        rp[k].path = malloc(L);
        if (!rp[k].path)
            continue;
        snprintf(rp[k].path, L, "%s%s%s", p->valuestring[0] == '/' ? "" : dir,
                 p->valuestring[0] == '/' ? "" : "/", p->valuestring);
        rp[k].run = r->valueint;
        k++;
    }
    qsort(rp, (size_t)k, sizeof *rp, cmp_run);
    char **list = calloc((size_t)(k ? k : 1), sizeof *list);
    for (int i = 0; list && i < k; i++)
        list[i] = rp[i].path;
    free(rp);
    cJSON_Delete(root);
    if (k == 0) {
        free(list);
        snprintf(err, nerr, "%s: lists no saved policy (no finished run)", path);
        return -1;
    }
    *out = list;
    return k;
}

void manifest_free_policies(char **list, int n)
{
    for (int i = 0; list && i < n; i++)
        free(list[i]);
    free(list);
}

/* ---------------------------------------------------------------- drl-eval's summary */

int eval_summary_json(const char *summary_path, const char *problem, const char *scheme,
                      const char *policy, int goals, int episodes, int select_episodes,
                      int candidates, int left_out, uint64_t seed)
{
    char path[PATH_MAX];
    const char *dot = strrchr(summary_path, '.');
    const char *slash = strrchr(summary_path, '/');
    int cut = (dot && (!slash || dot > slash)) ? (int)(dot - summary_path) : (int)strlen(summary_path);
    if (snprintf(path, sizeof path, "%.*s.json", cut, summary_path) >= (int)sizeof path) {
        errno = ENAMETOOLONG;
        return -1;
    }
    double n = episodes, p = goals / n, z = 1.959963984540054, z2 = z * z;
    double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
    double half = z * sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
    cJSON *r = cJSON_CreateObject();
    cJSON_AddStringToObject(r, "problem", problem);
    cJSON_AddStringToObject(r, "scheme", scheme);
    if (policy)
        cJSON_AddStringToObject(r, "policy", policy);
    else
        cJSON_AddStringToObject(r, "policy", "random");
    cJSON_AddNumberToObject(r, "candidates", candidates);
    cJSON_AddNumberToObject(r, "left_out_diverged", left_out);
    cJSON_AddNumberToObject(r, "select_episodes", select_episodes);
    char sd[32];
    snprintf(sd, sizeof sd, "%llu", (unsigned long long)seed);
    cJSON_AddStringToObject(r, "seed", sd);
    cJSON_AddNumberToObject(r, "goals", goals);
    cJSON_AddNumberToObject(r, "episodes", episodes);
    cJSON_AddNumberToObject(r, "percent", 100.0 * p);
    cJSON_AddNumberToObject(r, "percent_se", 100.0 * sqrt(p * (1 - p) / n));
    cJSON *w = cJSON_AddArrayToObject(r, "percent_wilson95");
    cJSON_AddItemToArray(w, cJSON_CreateNumber(100.0 * fmax(0.0, centre - half)));
    cJSON_AddItemToArray(w, cJSON_CreateNumber(100.0 * fmin(1.0, centre + half)));
    char *text = cJSON_Print(r);
    cJSON_Delete(r);
    const int rc = text ? write_text(path, text) : -1;
    free(text);
    return rc;
}
