#include "cli/cli.h"
#include "cli/io.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static int bad(const char *prog, const char *opt, const char *s, const char *why,
               const char *range)
{
    fprintf(stderr, "%s: %s %s: %s; wants %s\n", prog, opt, s, why, range);
    return -1;
}

static int blank_or_empty(const char *s) { return !*s || isspace((unsigned char)*s); }

int cli_long(const char *prog, const char *opt, const char *s, long lo, long hi, long *out)
{
    char range[96];
    snprintf(range, sizeof range, "an integer in %ld..%ld", lo, hi);
    if (blank_or_empty(s))
        return bad(prog, opt, s, "not a number", range);
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (*end)
        return bad(prog, opt, s, "not an integer", range);
    if (errno == ERANGE || v < lo || v > hi)
        return bad(prog, opt, s, "out of range", range);
    *out = v;
    return 0;
}

int cli_int(const char *prog, const char *opt, const char *s, int lo, int hi, int *out)
{
    long v;
    if (cli_long(prog, opt, s, lo, hi, &v))
        return -1;
    *out = (int)v;
    return 0;
}

int cli_u64(const char *prog, const char *opt, const char *s, uint64_t *out)
{
    const char *range = "an integer in 0..18446744073709551615";
    if (blank_or_empty(s))
        return bad(prog, opt, s, "not a number", range);
    if (*s == '-' || *s == '+')
        return bad(prog, opt, s, *s == '-' ? "negative" : "not an integer", range);
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (*end)
        return bad(prog, opt, s, "not an integer", range);
    if (errno == ERANGE)
        return bad(prog, opt, s, "out of range", range);
    *out = (uint64_t)v;
    return 0;
}

int cli_double(const char *prog, const char *opt, const char *s, double lo, double hi,
               double *out)
{
    char range[128], *end = NULL;
    snprintf(range, sizeof range, "a number in [%g, %g]", lo, hi);
    const double v = blank_or_empty(s) ? NAN : strtod(s, &end);
    if (!end || *end || end == s || isnan(v))
        return bad(prog, opt, s, "not a number", range);
    if (!isfinite(v))
        return bad(prog, opt, s, "not finite", range);
    if (!(v >= lo && v <= hi))
        return bad(prog, opt, s, "out of range", range);
    *out = v;
    return 0;
}

int cli_doubles(const char *prog, const char *opt, const char *s, int n, double lo, double hi,
                double *out)
{
    char range[160], why[160];
    snprintf(range, sizeof range, "%d comma-separated numbers in [%g, %g]", n, lo, hi);
    int count = 1;
    for (const char *p = s; *p; p++)
        count += *p == ',';
    if (count != n) {
        snprintf(why, sizeof why, "%d value%s", count, count == 1 ? "" : "s");
        return bad(prog, opt, s, why, range);
    }
    double v[64];
    if (n < 1 || n > (int)(sizeof v / sizeof v[0]))
        return bad(prog, opt, s, "too many values", range);
    const char *p = s;
    for (int i = 0; i < n; i++) {
        const char *comma = strchr(p, ',');
        const size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char item[64], *end;
        if (len >= sizeof item) {
            snprintf(why, sizeof why, "value %d is too long", i + 1);
            return bad(prog, opt, s, why, range);
        }
        memcpy(item, p, len);
        item[len] = '\0';
        errno = 0;
        v[i] = blank_or_empty(item) ? NAN : strtod(item, &end);
        if (blank_or_empty(item) || *end || !isfinite(v[i])) {
            snprintf(why, sizeof why, "value %d '%s' is not a number", i + 1, item);
            return bad(prog, opt, s, why, range);
        }
        if (!(v[i] >= lo && v[i] <= hi)) {
            snprintf(why, sizeof why, "value %d (%s) out of range", i + 1, item);
            return bad(prog, opt, s, why, range);
        }
        p += len + 1;
    }
    memcpy(out, v, (size_t)n * sizeof *out);
    return 0;
}

int cli_choice(const char *prog, const char *opt, const char *s, const char *const *choices)
{
    for (int i = 0; choices[i]; i++)
        if (!strcmp(s, choices[i]))
            return i;
    fprintf(stderr, "%s: %s %s: not one of:", prog, opt, s);
    for (int i = 0; choices[i]; i++)
        fprintf(stderr, "%s %s", i ? "," : "", choices[i]);
    fputc('\n', stderr);
    return -1;
}

int cli_apply_setting(const char *prog, const cli_setting_t *table, void *base, const char *name,
                      const char *value)
{
    const cli_setting_t *t = table;
    while (t->name && strcmp(t->name, name))
        t++;
    if (!t->name)
        return 1;
    char opt[80];
    snprintf(opt, sizeof opt, "--%s", name);
    char *field = (char *)base + t->off;
    int i;
    switch (t->kind) {
    case CLI_SET_INT:
        return cli_int(prog, opt, value, (int)t->lo, (int)t->hi, (int *)(void *)field);
    case CLI_SET_DOUBLE:
        return cli_double(prog, opt, value, t->lo, t->hi, (double *)(void *)field);
    case CLI_SET_U64:
        return cli_u64(prog, opt, value, (uint64_t *)(void *)field);
    case CLI_SET_WORD:
        if ((i = cli_choice(prog, opt, value, t->words)) < 0)
            return -1;
        *(int *)(void *)field = t->values[i];
        return 0;
    }
    return 1;
}

int cli_make_dir(const char *prog, const char *opt, const char *dir)
{
    if (!*dir || io_is_dir(dir))
        return 0;
    struct stat st;
    if (stat(dir, &st) == 0) {
        fprintf(stderr, "%s: %s: %s exists and is not a directory\n", prog, opt, dir);
        return -1;
    }
    if (io_mkdir_p(dir) != 0) {
        fprintf(stderr, "%s: %s: cannot create directory %s: %s\n", prog, opt, dir,
                strerror(errno));
        return -1;
    }
    fprintf(stderr, "%s: created directory %s for %s\n", prog, dir, opt);
    return 0;
}

int cli_output_file(const char *prog, const char *opt, const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash || slash == path)
        return 0;
    char dir[4096];
    int n = (int)(slash - path);
    if (n >= (int)sizeof dir) {
        fprintf(stderr, "%s: %s: path too long\n", prog, opt);
        return -1;
    }
    memcpy(dir, path, (size_t)n);
    dir[n] = '\0';
    return cli_make_dir(prog, opt, dir);
}

/* ---------------------------------------------------------------- options */

void cli_bad_option(const char *prog, int c, char **argv)
{
    const char *arg = optind > 0 ? argv[optind - 1] : "";
    if (c == ':')
        fprintf(stderr, "%s: option %s needs a value\n", prog, arg);
    else if (optopt > 0 && optopt < 256 && strncmp(arg, "--", 2) != 0)
        fprintf(stderr, "%s: unknown option -%c\n", prog, optopt);
    else
        fprintf(stderr, "%s: unknown option %s\n", prog, arg);
}

static int next_option(const char *prog, const char *text, void (*print)(FILE *), int argc,
                       char *const argv[], const struct option *opts, int *index)
{
    opterr = 0;
    const int c = getopt_long(argc, argv, ":h", opts, index);
    if (c != 'h' && c != ':' && c != '?')
        return c;
    FILE *to = c == 'h' ? stdout : stderr;
    if (c != 'h')
        cli_bad_option(prog, c, (char **)argv);
    if (print)
        print(to);
    else if (text)
        fputs(text, to);
    exit(c == 'h' ? 0 : 2);
}

int cli_getopt(const char *prog, const char *usage, int argc, char *const argv[],
               const struct option *opts, int *index)
{
    return next_option(prog, usage, NULL, argc, argv, opts, index);
}

int cli_getopt_fn(const char *prog, void (*usage)(FILE *), int argc, char *const argv[],
                  const struct option *opts, int *index)
{
    return next_option(prog, NULL, usage, argc, argv, opts, index);
}

void cli_usage_error(const char *prog, const char *usage, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", prog);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    fputs(usage, stderr);
    exit(2);
}

/* ---------------------------------------------------------------- progress */

double cli_now(void) { return io_now(); }

const char *cli_duration(double s, char *buf, size_t n)
{
    if (!(s >= 0) || s > 1e8)
        snprintf(buf, n, "?");
    else if (s < 60)
        snprintf(buf, n, "%.0f s", s);
    else if (s < 3600)
        snprintf(buf, n, "%d min %02d s", (int)s / 60, (int)s % 60);
    else
        snprintf(buf, n, "%d h %02d min", (int)s / 3600, ((int)s % 3600) / 60);
    return buf;
}

void cli_progress_init(cli_progress_t *p, const char *prog, int enabled)
{
    memset(p, 0, sizeof *p);
    p->prog = prog;
    p->enabled = enabled;
    p->tty = isatty(2);
    p->t0 = p->last = cli_now();
    p->period = 10.0;
    /* An environment variable is an option like the others: a bad value is a usage error,
     * not a silent default. */
    const char *e = getenv("DRL_PROGRESS_S");
    if (e && cli_double(prog, "DRL_PROGRESS_S", e, 1e-3, 1e6, &p->period) != 0)
        exit(2);
}

void cli_progress(cli_progress_t *p, double fraction, int force, const char *fmt, ...)
{
    if (!p->enabled)
        return;
    double t = cli_now();
    if (!force && t - p->last < (p->tty ? 0.2 : p->period))
        return;
    p->last = t;
    char text[512], el[32], eta[32];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    double elapsed = t - p->t0;
    if (fraction > 0 && fraction < 1)
        cli_duration(elapsed * (1.0 - fraction) / fraction, eta, sizeof eta);
    else
        snprintf(eta, sizeof eta, fraction >= 1 ? "0 s" : "?");
    fprintf(stderr, "%s%s: %s, elapsed %s, ETA %s%s", p->tty ? "\r" : "", p->prog, text,
            cli_duration(elapsed, el, sizeof el), eta, p->tty ? "\033[K" : "\n");
    fflush(stderr);
    p->shown = p->tty;
}

void cli_progress_clear(cli_progress_t *p)
{
    if (p->enabled && p->shown)
        fputs("\r\033[K", stderr);
    p->shown = 0;
}

void cli_progress_end(cli_progress_t *p)
{
    if (p->enabled && p->shown)
        fputc('\n', stderr);
    p->shown = 0;
}
