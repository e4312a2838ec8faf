#include "train_resume.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <lcm/eventlog.h>

#include "cli/io.h"
#include "drl_channels.h"
#include "drl_episode_t.h"
#include "drl_run_t.h"
#include "rl/qtab.h"
#include "sim/status.h"
#include "sim/rng.h"

int resume_lock_dir(const char *dir, char *err, size_t nerr)
{
    /* The folder itself is locked (flock works on a directory's descriptor): no lock file
     * to leave behind or to count as the folder's content. */
    const int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, nerr, "cannot open experiment folder %s: %s", dir, strerror(errno));
        return -1;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int e = errno;
        close(fd);
        if (e == EWOULDBLOCK)
            snprintf(err, nerr, "another drl-train is writing the experiment in %s (its lock "
                     "is held); refused", dir);
        else
            snprintf(err, nerr, "cannot lock experiment folder %s: %s", dir, strerror(e));
        return -1;
    }
    return fd;
}

static cJSON *read_manifest(const char *path, char *err, size_t nerr)
{
    uint8_t *text;
    size_t len;
    if (io_read_file(path, 0, &text, &len) != 0) {
        snprintf(err, nerr, "%s: %s", path, strerror(errno));
        return NULL;
    }
    cJSON *root = cJSON_Parse((char *)text);
    free(text);
    if (!root)
        snprintf(err, nerr, "%s: not valid JSON", path);
    return root;
}

int resume_read_command(const char *manifest_path, char ***argv, char *status, size_t nstatus,
                        char *err, size_t nerr)
{
    cJSON *root = read_manifest(manifest_path, err, nerr);
    if (!root)
        return -1;
    const cJSON *cmd = cJSON_GetObjectItem(root, "command");
    const cJSON *st = cJSON_GetObjectItem(root, "status");
    const int n = cJSON_GetArraySize(cmd);
    if (!cJSON_IsArray(cmd) || n < 1 || !cJSON_IsString(st)) {
        snprintf(err, nerr, "%s: not a drl-train manifest (no command or status)", manifest_path);
        cJSON_Delete(root);
        return -1;
    }
    size_t bytes = (size_t)(n + 1) * sizeof(char *);
    const cJSON *e;
    cJSON_ArrayForEach(e, cmd)
    {
        if (!cJSON_IsString(e)) {
            snprintf(err, nerr, "%s: \"command\" holds a non-string", manifest_path);
            cJSON_Delete(root);
            return -1;
        }
        bytes += strlen(e->valuestring) + 1;
    }
    char **v = malloc(bytes);
    if (!v) {
        snprintf(err, nerr, "out of memory");
        cJSON_Delete(root);
        return -1;
    }
    char *p = (char *)(v + n + 1);
    int i = 0;
    cJSON_ArrayForEach(e, cmd)
    {
        v[i++] = p;
        const size_t L = strlen(e->valuestring) + 1;
        memcpy(p, e->valuestring, L);
        p += L;
    }
    v[n] = NULL;
    snprintf(status, nstatus, "%s", st->valuestring);
    cJSON_Delete(root);
    *argv = v;
    return n;
}

int resume_finished_runs(const char *manifest_path, const char *policy_dir,
                         const train_config_t *cfg, const char *config_hash, char *err,
                         size_t nerr)
{
    cJSON *root = read_manifest(manifest_path, err, nerr);
    if (!root)
        return -1;
    const cJSON *h = cJSON_GetObjectItem(root, "config_hash");
    if (!cJSON_IsString(h) || strcmp(h->valuestring, config_hash) != 0) {
        snprintf(err, nerr, "%s: its configuration hash %s is not the one its command gives "
                 "now (%s): the code changed what the options mean; train it again with "
                 "--overwrite", manifest_path, cJSON_IsString(h) ? h->valuestring : "(none)",
                 config_hash);
        cJSON_Delete(root);
        return -1;
    }
    const cJSON *runs = cJSON_GetObjectItem(root, "run_results");
    int n = 0;
    for (;; n++) {
        const cJSON *found = NULL, *e;
        cJSON_ArrayForEach(e, runs)
        {
            const cJSON *r = cJSON_GetObjectItem(e, "run");
            if (cJSON_IsNumber(r) && r->valueint == n &&
                cJSON_IsTrue(cJSON_GetObjectItem(e, "policy_saved")))
                found = e;
        }
        char path[4200];
        snprintf(path, sizeof path, "%s/%s-run%02d.qtab", policy_dir, cfg->scheme, n);
        struct stat st;
        if (!found || n >= cfg->runs || stat(path, &st) != 0 || !S_ISREG(st.st_mode))
            break;
        /* A policy file cut short or changed since (its checksum): that run is not kept, so
         * it is trained again, with the runs after it (the log keeps runs in order; the same
         * seeds give the same runs). */
        qtab_t q;
        const int qs = qtab_load(path, &q);
        const int same = qs == RL_OK && !strcmp(q.scheme, cfg->scheme);
        if (qs == RL_OK)
            qtab_free(&q);
        if (!same) {
            fprintf(stderr, "drl-train: --resume: %s: %s; run %d is trained again%s\n", path,
                    qs != RL_OK ? rl_status_str(qs) : "the policy of another scheme", n,
                    n + 1 < cfg->runs ? ", and the runs after it" : "");
            break;
        }
    }
    cJSON_Delete(root);
    return n;
}

/* The n-th run's records as read back: its episodes in order, then its run record. */
static int restore_event(const lcm_eventlog_event_t *ev, const train_config_t *cfg, int *run,
                         int *episode, run_pool_t *pool, char *err, size_t nerr)
{
    const int E = cfg->exp.episodes;
    if (!strcmp(ev->channel, DRL_CHANNEL_EPISODE)) {
        drl_episode_t m;
        if (drl_episode_t_decode(ev->data, 0, ev->datalen, &m) < 0) {
            snprintf(err, nerr, "an unreadable episode record");
            return -1;
        }
        int ok = m.run == *run && m.episode == *episode && *episode < E &&
                 m.nagents == cfg->nagents;
        if (ok) {
            run_result_t *r = run_pool_slot(pool, *run);
            exp_episode_t *x = &r->rec[*episode];
            x->steps = m.steps;
            x->global_return = m.global_return;
            for (int i = 0; i < m.nagents && i < RL_MAX_AGENTS; i++)
                x->agent_return[i] = m.agent_return[i];
            x->goal = m.goal;
            x->gave_up = m.gave_up;
            x->explore = m.explore;
            r->index[*episode] = m.paper_index;
            r->utime[*episode] = m.utime;
            (*episode)++;
        } else {
            snprintf(err, nerr, "episode record run %d episode %d where run %d episode %d was "
                     "expected", m.run, m.episode, *run, *episode);
        }
        drl_episode_t_decode_cleanup(&m);
        return ok ? 0 : -1;
    }
    if (!strcmp(ev->channel, DRL_CHANNEL_RUN)) {
        drl_run_t m;
        if (drl_run_t_decode(ev->data, 0, ev->datalen, &m) < 0) {
            snprintf(err, nerr, "an unreadable run record");
            return -1;
        }
        run_result_t *r = run_pool_slot(pool, *run);
        r->seed = rl_rng_derive(cfg->seed, (uint64_t)*run);
        const int ok = m.run == *run && *episode == E && m.episodes == E &&
                       (uint64_t)m.seed == r->seed && m.runs == cfg->runs;
        if (ok) {
            r->env_steps = (long)m.env_steps;
            r->wall_s = m.wall_s;
            r->run_utime = m.utime;
            (*run)++;
            *episode = 0;
        } else if (m.runs != cfg->runs) {
            snprintf(err, nerr, "its runs are of an experiment of %d runs, the manifest's "
                     "command says %d", (int)m.runs, cfg->runs);
        } else {
            /* the record's int64 holds the seed's 64 bits */
            snprintf(err, nerr, "run record of run %d (seed %llu, %d episodes) where run %d "
                     "with %d episodes and seed %llu was expected", m.run,
                     (unsigned long long)(uint64_t)m.seed, *episode, *run, E,
                     (unsigned long long)r->seed);
        }
        drl_run_t_decode_cleanup(&m);
        return ok ? 0 : -1;
    }
    return 0; /* another channel: not drl-train's; kept */
}

/* ".NAME.XXXXXX" where NAME ends in .qtab or is the manifest's. */
static int is_temporary(const char *name)
{
    const size_t L = strlen(name);
    if (name[0] != '.' || L < 8 || name[L - 7] != '.')
        return 0;
    const char *end = name + L - 7;
    static const char *const kinds[] = {".qtab", "manifest.json"};
    for (int i = 0; i < 2; i++) {
        const size_t k = strlen(kinds[i]);
        if ((size_t)(end - name) > k && !strncmp(end - k, kinds[i], k))
            return 1;
    }
    return 0;
}

int resume_remove_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        char p[4400];
        if (is_temporary(e->d_name) &&
            snprintf(p, sizeof p, "%s/%s", dir, e->d_name) < (int)sizeof p && unlink(p) == 0)
            n++;
    }
    closedir(d);
    return n;
}

int resume_restore_runs(const char *log_path, const train_config_t *cfg, run_pool_t *pool,
                        int n, long *events, char *note, size_t nnote, char *err, size_t nerr)
{
    *events = 0;
    note[0] = '\0';
    struct stat lst;
    const long size = stat(log_path, &lst) == 0 ? (long)lst.st_size : 0;
    if (n == 0) {
        if (size > 0)
            snprintf(note, nnote, "cut all of its %ld bytes (the manifest lists no finished run)",
                     size);
        /* Nothing kept: the log starts again empty. */
        if (truncate(log_path, 0) != 0 && errno != ENOENT) {
            snprintf(err, nerr, "cannot cut %s: %s", log_path, strerror(errno));
            return -1;
        }
        return 0;
    }
    lcm_eventlog_t *log = lcm_eventlog_create(log_path, "r");
    if (!log) {
        snprintf(err, nerr, "cannot read %s: %s", log_path, strerror(errno ? errno : EIO));
        return -1;
    }
    int run = 0, episode = 0, rc = 0;
    long end = 0, kept = 0;
    char why[400] = "";
    lcm_eventlog_event_t *ev;
    while (run < n && (ev = lcm_eventlog_read_next_event(log)) != NULL) {
        rc = restore_event(ev, cfg, &run, &episode, pool, why, sizeof why);
        lcm_eventlog_free_event(ev);
        if (rc != 0)
            break;
        end = ftell(log->f);
        kept++;
    }
    lcm_eventlog_destroy(log);
    if (rc == 0 && run < n)
        snprintf(why, sizeof why, "it holds %d whole run(s), the manifest lists %d (%ld "
                 "readable records, then %s at offset %ld)", run, n, kept,
                 end < size ? "an unreadable or cut-short record" : "its end", end);
    if (rc != 0 || run < n) {
        snprintf(err, nerr, "%s does not match its manifest: %s", log_path, why);
        return -1;
    }
    if (end < size) {
        /* What goes: whole records of runs the manifest does not list, and a torn tail. */
        lcm_eventlog_t *t = lcm_eventlog_create(log_path, "r");
        long whole = 0, after = end;
        if (t && fseek(t->f, end, SEEK_SET) == 0) {
            lcm_eventlog_event_t *e;
            while ((e = lcm_eventlog_read_next_event(t)) != NULL) {
                lcm_eventlog_free_event(e);
                whole++;
                after = ftell(t->f);
            }
        }
        if (t)
            lcm_eventlog_destroy(t);
        char torn[80] = "";
        if (after < size)
            snprintf(torn, sizeof torn, "%s%ld bytes of a record cut short", whole ? ", and " : "",
                     size - after);
        char what[160];
        if (whole)
            snprintf(what, sizeof what, "%ld whole record%s of runs the manifest does not list%s",
                     whole, whole == 1 ? "" : "s", torn);
        else
            snprintf(what, sizeof what, "%s", torn);
        snprintf(note, nnote, "cut %ld bytes at offset %ld (%s)", size - end, end, what);
    }
    if (truncate(log_path, end) != 0) {
        snprintf(err, nerr, "cannot cut %s after run %d: %s", log_path, n - 1, strerror(errno));
        return -1;
    }
    *events = kept;
    return 0;
}
