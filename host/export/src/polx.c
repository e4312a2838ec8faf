#include "export/polx.h"

#include "cli/io.h"

#include <errno.h>
#include <math.h>
#include <ctype.h>
#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fw/crc.h"
#include "fw/pol_format.h"
#include "fw/qeval.h"
#include "fw/store.h"
#include "sim/status.h"

void polx_default_opts(polx_opts_t *o, const qtab_t *q)
{
    memset(o, 0, sizeof *o);
    o->drive = POL_DRIVE_NONE;
    if (!strcmp(q->problem, "ballpush") && q->ncmd >= 2) {
        /* the ball-pushing command is [v_l, a_w]; v_w = v_w + a_w within +-10 deg/s */
        o->drive = POL_DRIVE_VA;
        o->drive_v = 0;
        o->drive_w = 1;
        o->drive_w_max = 10.0 * 3.14159265358979323846 / 180.0;
    }
}

static void put16(uint8_t *b, size_t off, uint16_t v)
{
    b[off] = (uint8_t)v;
    b[off + 1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *b, size_t off, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[off + (size_t)i] = (uint8_t)(v >> (8 * i));
}

/* The largest sum over cores of one dimension's activations, sampled finely over its range. */
static double max_dim_sum(const rbf_grid_t *g, int d)
{
    int n = g->ncores[d];
    double lo = g->centre[d][0], hi = g->centre[d][n - 1], best = 0;
    for (int i = 0; i <= 4000; i++) {
        double x = lo + (hi - lo) * i / 4000.0, s = 0;
        for (int k = 0; k < n; k++) {
            double z = (x - g->centre[d][k]) / g->sigma[d][k];
            s += exp(-0.5 * z * z);
        }
        if (s > best)
            best = s;
    }
    return best;
}

static int q16(double v, int32_t *out)
{
    double s = nearbyint(v * 65536.0);
    if (!(fabs(s) < 2147483647.0))
        return RL_ERR_LIMIT;
    *out = (int32_t)s;
    return RL_OK;
}

int polx_build(const qtab_t *q, const polx_opts_t *o, uint8_t **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    const rbf_grid_t *g = &q->grid;
    /* the firmware carries the dense grid and the compact Gaussians, not tiles */
    if (g->kind != RBF_GAUSS && g->kind != RBF_COMPACT)
        return RL_ERR_ARG;
    int compact = g->kind == RBF_COMPACT;
    if (compact && !(g->support > 0.5 && ceil(g->support) - 1 <= POL_MAX_KBACK))
        return RL_ERR_ARG;
    if (g->ndims < 1 || g->ndims > POL_MAX_DIMS || q->nagents < 1 || q->nagents > POL_MAX_AGENTS ||
        q->ncmd < 1 || q->ncmd > POL_MAX_CMD || g->nfeatures > (int)POL_MAX_FEATURES)
        return RL_ERR_LIMIT;
    /* A NaN or huge weight has no fixed-point value (converting it to int16 is undefined). */
    char why[160];
    if (qtab_check_weights(q, why, sizeof why) != RL_OK)
        return RL_ERR_FORMAT;
    double sum_bound = 1;
    size_t size = POL_HEADER_BYTES;
    for (int d = 0; d < g->ndims; d++) {
        if (g->ncores[d] < 1 || g->ncores[d] > POL_MAX_CORES)
            return RL_ERR_LIMIT;
        size += POL_DIM_HEAD_BYTES + (compact ? 16u : 12u) * (size_t)g->ncores[d];
        sum_bound *= max_dim_sum(g, d);
    }
    if (sum_bound > QEVAL_MAX_SUM_PHI)
        return RL_ERR_LIMIT;
    size_t agent_off[POL_MAX_AGENTS];
    for (int i = 0; i < q->nagents; i++) {
        const rl_agent_spec_t *a = &q->agent[i];
        if (a->nactions < 1 || a->nactions > POL_MAX_ACTIONS || a->ncomp < 1 || a->ncomp > 4)
            return RL_ERR_LIMIT;
        agent_off[i] = size;
        size += POL_AGENT_HEAD_BYTES + 4u * (size_t)a->nactions * (size_t)a->ncomp + 4u;
    }
    size_t w_off[POL_MAX_AGENTS];
    for (int i = 0; i < q->nagents; i++) {
        size = (size + 3u) & ~(size_t)3u;
        w_off[i] = size;
        size += 2u * (size_t)g->nfeatures * ((size_t)q->agent[i].nactions + 1u);
    }
    size = (size + 3u) & ~(size_t)3u;
    size += 4u;
    uint8_t *b = calloc(1, size);
    if (!b)
        return RL_ERR_NOMEM;
    int st = RL_ERR_LIMIT;

    put32(b, POL_OFF_MAGIC, POL_MAGIC);
    put16(b, POL_OFF_VERSION, compact ? POL_VERSION_COMPACT : POL_VERSION);
    put16(b, POL_OFF_HEADER_BYTES, POL_HEADER_BYTES);
    put32(b, POL_OFF_TOTAL, (uint32_t)size);
    memcpy(b + POL_OFF_PROBLEM, q->problem, strnlen(q->problem, 15));
    memcpy(b + POL_OFF_SCHEME, q->scheme, strnlen(q->scheme, 15));
    b[POL_OFF_NDIMS] = (uint8_t)g->ndims;
    b[POL_OFF_NAGENTS] = (uint8_t)q->nagents;
    b[POL_OFF_NCMD] = (uint8_t)q->ncmd;
    b[POL_OFF_FLAGS] = g->normalised ? POL_FLAG_NORMALISED : 0;
    put16(b, POL_OFF_NFEATURES, (uint16_t)g->nfeatures);
    put16(b, POL_OFF_GMIN, o->gmin);
    b[POL_OFF_DRIVE] = (uint8_t)o->drive;
    b[POL_OFF_DRIVE_V] = (uint8_t)o->drive_v;
    b[POL_OFF_DRIVE_W] = (uint8_t)o->drive_w;
    int32_t wmax;
    if (q16(o->drive_w_max, &wmax))
        goto fail;
    put32(b, POL_OFF_DRIVE_W_MAX, (uint32_t)wmax);
    if (compact) {
        b[POL_OFF_KIND] = POL_KIND_COMPACT;
        b[POL_OFF_KBACK] = (uint8_t)(ceil(g->support) - 1);
    }

    size_t off = POL_HEADER_BYTES;
    for (int d = 0; d < g->ndims; d++) {
        int n = g->ncores[d];
        double smin = INFINITY;
        for (int k = 0; k < n; k++)
            smin = fmin(smin, g->sigma[d][k]);
        if (!(smin > 0))
            goto fail;
        /* sigma_min * 2^xshift in (2^12, 2^13]: x resolves 2^-12 sigma or better, and for the
         * narrowest cores |x - c| <= 5 sigma and isig both fit 16 bits (the cheap multiply) */
        /* a subnormal or infinite width gives +-inf here: refused before any conversion */
        const double lx = floor(log2(8192.0 / smin));
        if (!(lx >= -128 && lx <= 127))
            goto fail;
        int xshift = (int)lx;
        double X = ldexp(1.0, xshift);
        b[off] = (uint8_t)n;
        b[off + 1] = (uint8_t)(int8_t)xshift;
        /* compact: the even spacing in fixed point, its index factor and the support's edge */
        double hx = n > 1 ? (g->centre[d][n - 1] - g->centre[d][0]) / (n - 1) * X : 0;
        if (compact) {
            double ih = floor(16777216.0 / hx);
            if (n < 2 || !(ih >= 1 && ih <= 65535))
                goto fail;
            put16(b, off + 2, (uint16_t)ih);
        }
        for (int k = 0; k < n; k++) {
            double c = nearbyint(g->centre[d][k] * X);
            double sx = g->sigma[d][k] * X;
            double isig = nearbyint(268435456.0 / sx);
            double dlim = compact ? floor(g->support * hx) : floor(QEVAL_ZMAX * sx);
            if (fabs(c) + dlim >= (double)POL_X_LIMIT || isig < 1 ||
                dlim * isig >= 4294967296.0 - 65536.0)
                goto fail;
            put32(b, off + 4 + 4u * (size_t)k, (uint32_t)(int32_t)c);
            put32(b, off + 4 + 4u * (size_t)(n + k), (uint32_t)isig);
            put32(b, off + 4 + 4u * (size_t)(2 * n + k), (uint32_t)dlim);
            if (compact) {
                /* the shift g(z_R) by the firmware's own arithmetic (mac.h's
                 * qeval_active_cores: z = (|x - c| isig) >> 16 through the table), so that
                 * g(z) - g(z_R) >= 0 on the support */
                uint32_t zr = (uint32_t)(((uint64_t)dlim * (uint64_t)isig) >> 16);
                put32(b, off + 4 + 4u * (size_t)(3 * n + k), qeval_gauss_uq16(zr));
            }
        }
        off += POL_DIM_HEAD_BYTES + (compact ? 16u : 12u) * (size_t)n;
    }
    for (int i = 0; i < q->nagents; i++) {
        const rl_agent_spec_t *a = &q->agent[i];
        size_t ao = agent_off[i];
        memcpy(b + ao, a->name, strnlen(a->name, POL_NAME_BYTES));
        b[ao + POL_NAME_BYTES] = (uint8_t)a->nactions;
        b[ao + POL_NAME_BYTES + 1] = (uint8_t)a->ncomp;
        for (int j = 0; j < 4; j++)
            b[ao + POL_NAME_BYTES + 2 + (size_t)j] = j < a->ncomp ? (uint8_t)a->comp[j] : 0xFF;
        double maxw = 0;
        size_t nf = (size_t)g->nfeatures;
        for (size_t k = 0; k < nf * (size_t)a->nactions; k++)
            maxw = fmax(maxw, fabs((double)q->w[i][k]));
        int wfrac = maxw > 0 ? (int)floor(log2(32767.0 / maxw)) : 0;
        if (wfrac > 127)
            wfrac = 127;
        if (wfrac < -128)
            goto fail;
        b[ao + POL_NAME_BYTES + 6] = (uint8_t)(int8_t)wfrac;
        for (int act = 0; act < a->nactions; act++)
            for (int j = 0; j < a->ncomp; j++) {
                int32_t v;
                if (q16(a->value[act][j], &v))
                    goto fail;
                put32(b, ao + POL_AGENT_HEAD_BYTES + 4u * (size_t)(act * a->ncomp + j), (uint32_t)v);
            }
        put32(b, ao + POL_AGENT_HEAD_BYTES + 4u * (size_t)a->nactions * (size_t)a->ncomp,
              (uint32_t)w_off[i]);
        double scale = ldexp(1.0, wfrac);
        for (size_t f = 0; f < nf; f++)
            for (int act = 0; act < a->nactions; act++) {
                double v = nearbyint((double)q->w[i][(size_t)act * nf + f] * scale);
                if (v > 32767)
                    v = 32767;
                if (v < -32768)
                    v = -32768;
                put16(b, w_off[i] + 2u * (f * (size_t)a->nactions + (size_t)act),
                      (uint16_t)(int16_t)v);
            }
        /* spread table (format version 2): max - min of each feature's quantised weights */
        size_t so = w_off[i] + 2u * nf * (size_t)a->nactions;
        for (size_t f = 0; f < nf; f++) {
            int lo = 32767, hi = -32768;
            for (int act = 0; act < a->nactions; act++) {
                int v = (int16_t)(b[w_off[i] + 2u * (f * (size_t)a->nactions + (size_t)act)] |
                                  b[w_off[i] + 2u * (f * (size_t)a->nactions + (size_t)act) + 1] << 8);
                lo = v < lo ? v : lo;
                hi = v > hi ? v : hi;
            }
            put16(b, so + 2u * f, (uint16_t)(hi - lo));
        }
    }
    put32(b, size - 4, crc32_update(CRC32_INIT, b, size - 4));
    qeval_policy_t check;
    if (qeval_open(&check, FW_ADDR_OF(b), (uint32_t)size) != QEVAL_OK) {
        st = RL_ERR_FORMAT;
        goto fail;
    }
    *out = b;
    *len = size;
    return RL_OK;
fail:
    free(b);
    return st;
}

/* Whether, with the double-precision activations of state x and agent i's rounded weights of
 * the policy p, action fw leads action ref or ties it from a lower index (polx_report_t,
 * differing_weights). 0 where the active features cannot be listed. */
static int rounded_weights_choose(const qtab_t *q, const qeval_policy_t *p, int i,
                                  const double *x, int ref, int fw)
{
    const rbf_grid_t *g = &q->grid;
    if (g->kind != RBF_COMPACT && !(g->kind == RBF_GAUSS && g->nfeatures <= RBF_MAX_ACTIVE))
        return 0;
    static int idx[RBF_MAX_ACTIVE];
    static double val[RBF_MAX_ACTIVE];
    double qs, vr = 0, vf = 0;
    int n = rbf_active_exact(g, x, idx, val, &qs), na = p->agent[i].nactions;
    for (int j = 0; j < n; j++) {
        fw_addr_t wf = p->agent[i].w + 2u * (fw_addr_t)idx[j] * (fw_addr_t)na;
        vr += val[j] * (int16_t)FW_RD16(wf + 2u * (fw_addr_t)ref);
        vf += val[j] * (int16_t)FW_RD16(wf + 2u * (fw_addr_t)fw);
    }
    return vf > vr || (vf == vr && fw < ref);
}

static void ref_greedy(const double *v, int n, int *best)
{
    *best = 0;
    for (int a = 1; a < n; a++)
        if (v[a] > v[*best])
            *best = a;
}

int polx_compare(const qtab_t *q, const uint8_t *pol, size_t len, const float *states, long n,
                 polx_report_t *r)
{
    memset(r, 0, sizeof *r);
    qeval_policy_t p;
    if (qeval_open(&p, FW_ADDR_OF(pol), (uint32_t)len) != QEVAL_OK)
        return RL_ERR_FORMAT;
    int nd = q->grid.ndims;
    double sum_err = 0;
    long nerr = 0;
    double maxw[POL_MAX_AGENTS];
    for (int i = 0; i < q->nagents; i++) {
        size_t nw = (size_t)q->grid.nfeatures * (size_t)p.agent[i].nactions;
        maxw[i] = 1;
        for (size_t k = 0; k < nw; k++)
            maxw[i] = fmax(maxw[i], fabs((double)(int16_t)FW_RD16(p.agent[i].w + 2 * k)));
    }
    static qeval_work_t w;
    for (long s = 0; s < n; s++) {
        const float *xs = states + s * nd;
        uint32_t bits[POL_MAX_DIMS];
        double x[POL_MAX_DIMS];
        for (int d = 0; d < nd; d++) {
            memcpy(&bits[d], &xs[d], 4);
            x[d] = xs[d];
        }
        r->states++;
        int32_t xf[POL_MAX_DIMS];
        if (qeval_state_from_f32(&p, bits, (uint8_t)nd, xf) != QEVAL_OK ||
            qeval_eval(&p, xf, &w) != QEVAL_OK) {
            r->nofeature++;
            continue;
        }
        qeval_result_t res;
        qeval_greedy(&p, &w, &res);
        {
            /* the certified fast path (qeval_eval_fast, what the robot runs) must give the exact
             * sums' actions; its feature reads and second-stage rate are reported */
            static qeval_work_t wf;
            qeval_result_t rf;
            if (qeval_eval_fast(&p, xf, &wf) != QEVAL_OK) {
                r->fast_mismatch++;
            } else {
                qeval_greedy(&p, &wf, &rf);
                if (memcmp(rf.action, res.action, sizeof res.action))
                    r->fast_mismatch++;
                r->fast_fallback += wf.fallback;
                r->fast_features += wf.nfeat_used;
            }
        }
        int all = 1;
        for (int i = 0; i < q->nagents; i++) {
            double ref[RL_MAX_ACTIONS];
            int32_t q8[POL_MAX_ACTIONS];
            qtab_values(q, i, x, ref);
            qeval_values_q8(&p, &w, (uint8_t)i, q8);
            int best;
            ref_greedy(ref, q->agent[i].nactions, &best);
            if (best == res.action[i]) {
                r->agree[i]++;
            } else {
                all = 0;
                r->differing++;
                if (rounded_weights_choose(q, &p, i, x, best, res.action[i]))
                    r->differing_weights++;
            }
            double scale = ldexp(1.0, p.agent[i].wfrac);
            for (int a = 0; a < q->agent[i].nactions; a++) {
                double e = fabs(q8[a] / 256.0 - ref[a] * scale);
                if (!isfinite(e))
                    continue;
                r->max_err_lsb = fmax(r->max_err_lsb, e);
                r->max_err_rel = fmax(r->max_err_rel, e / maxw[i]);
                sum_err += e;
                nerr++;
            }
        }
        r->agree_all += all;
    }
    r->mean_err_lsb = nerr ? sum_err / (double)nerr : 0;
    {
        long ok = r->states - r->nofeature;
        r->fast_features = ok ? r->fast_features / (double)ok : 0;
    }
    return RL_OK;
}

static void box(const qtab_t *q, int d, double *lo, double *hi)
{
    int n = q->grid.ncores[d];
    *lo = q->grid.centre[d][0] - q->grid.sigma[d][0];
    *hi = q->grid.centre[d][n - 1] + q->grid.sigma[d][n - 1];
}

long polx_grid_states(const qtab_t *q, int per_dim, float **out)
{
    int nd = q->grid.ndims;
    long total = 1;
    *out = NULL;
    if (per_dim < 1)
        return 0;
    for (int d = 0; d < nd; d++) {
        if (total > POLX_MAX_GRID_STATES / per_dim)
            return 0; /* too many: refused, not wrapped */
        total *= per_dim;
    }
    float *s = malloc((size_t)total * (size_t)nd * sizeof(float));
    *out = s;
    if (!s)
        return 0;
    for (long i = 0; i < total; i++) {
        long rem = i;
        for (int d = nd - 1; d >= 0; d--) {
            double lo, hi;
            box(q, d, &lo, &hi);
            long k = rem % per_dim;
            rem /= per_dim;
            s[i * nd + d] = (float)(per_dim > 1 ? lo + (hi - lo) * (double)k / (per_dim - 1) : lo);
        }
    }
    return total;
}

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

long polx_random_states(const qtab_t *q, long n, uint64_t seed, float **out)
{
    int nd = q->grid.ndims;
    float *s = malloc((size_t)n * (size_t)nd * sizeof(float));
    *out = s;
    if (!s)
        return 0;
    for (long i = 0; i < n; i++)
        for (int d = 0; d < nd; d++) {
            double lo, hi;
            box(q, d, &lo, &hi);
            double u = (double)(splitmix(&seed) >> 11) * 0x1.0p-53;
            s[i * nd + d] = (float)(lo + (hi - lo) * u);
        }
    return n;
}

int polx_write_file(const char *path, const uint8_t *buf, size_t len)
{
    return io_write_file(path, buf, len) == 0 ? RL_OK : RL_ERR_IO;
}

/* A column name of a header line: a word that is not a number (nan, inf are numbers). */
static int is_name(const char *tok, size_t len)
{
    if (!len || !(isalpha((unsigned char)tok[0]) || tok[0] == '_'))
        return 0;
    for (size_t i = 0; i < len; i++)
        if (!(isalnum((unsigned char)tok[i]) || tok[i] == '_'))
            return 0;
    char w[16];
    snprintf(w, sizeof w, "%.*s", (int)(len < 15 ? len : 15), tok);
    for (char *c = w; *c; c++)
        *c = (char)tolower((unsigned char)*c);
    return strcmp(w, "nan") && strcmp(w, "inf") && strcmp(w, "infinity");
}

/* One line's tokens (separated by blanks and commas): nd finite numbers into x, or a message
 * in why. *header is set for a line of column names only. */
static int parse_state_line(const char *line, int nd, float *x, int *header, char *why,
                            size_t nwhy)
{
    const char *p = line;
    int k = 0, names = 0, tokens = 0;
    *header = 0;
    for (;;) {
        while (*p == ',' || *p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')
            p++;
        if (!*p)
            break;
        const char *t = p;
        while (*p && *p != ',' && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n')
            p++;
        const size_t len = (size_t)(p - t);
        tokens++;
        if (is_name(t, len)) {
            names++;
            continue;
        }
        char tok[64];
        snprintf(tok, sizeof tok, "%.*s", (int)(len < 63 ? len : 63), t);
        char *end;
        errno = 0;
        const double v = strtod(tok, &end);
        if (end == tok || *end) {
            snprintf(why, nwhy, "'%s' is not a number", tok);
            return -1;
        }
        if (!isfinite(v) || fabs(v) > FLT_MAX) { /* an underflow to 0 is fine */
            snprintf(why, nwhy, "%s is not a finite number in float's range", tok);
            return -1;
        }
        if (k < 16)
            x[k] = (float)v;
        k++;
    }
    if (names && names == tokens) {
        *header = 1;
        return 0;
    }
    if (names) {
        snprintf(why, nwhy, "a word among the numbers");
        return -1;
    }
    if (k != nd) {
        snprintf(why, nwhy, "%d number%s; the policy's states have %d", k, k == 1 ? "" : "s",
                 nd);
        return -1;
    }
    return 0;
}

long polx_read_states(const char *path, int nd, float **out, char *why, size_t nwhy)
{
    *out = NULL;
    if (nd < 1 || nd > 16) {
        snprintf(why, nwhy, "states of %d dimensions are not supported (1..16)", nd);
        return -1;
    }
    uint8_t *text;
    size_t len;
    if (io_read_file(path, 0, &text, &len) != 0) {
        snprintf(why, nwhy, "%s", strerror(errno));
        return -1;
    }
    if (memchr(text, '\0', len)) {
        snprintf(why, nwhy, "a NUL byte: not a text file");
        free(text);
        return -1;
    }
    long cap = 1024, n = 0, lineno = 0, content = 0;
    float *s = malloc((size_t)cap * (size_t)nd * sizeof(float));
    char *line = (char *)text;
    while (s && line && *line) {
        char *nl = strchr(line, '\n');
        if (nl)
            *nl = '\0';
        lineno++;
        const char *q = line;
        while (*q == ' ' || *q == '\t' || *q == '\r')
            q++;
        int header = 0;
        float x[16];
        char lwhy[160];
        if (*q && *q != '#') {
            if (parse_state_line(q, nd, x, &header, lwhy, sizeof lwhy) != 0 ||
                (header && content)) {
                snprintf(why, nwhy, "line %ld: %s", lineno,
                         header ? "column names after the first line" : lwhy);
                free(s);
                free(text);
                return -1;
            }
            content++;
            if (!header) {
                if (n == cap) {
                    cap *= 2;
                    float *ns = realloc(s, (size_t)cap * (size_t)nd * sizeof(float));
                    if (!ns) {
                        free(s);
                        s = NULL;
                        break;
                    }
                    s = ns;
                }
                memcpy(s + n * nd, x, (size_t)nd * sizeof(float));
                n++;
            }
        }
        line = nl ? nl + 1 : NULL;
    }
    free(text);
    if (!s) {
        snprintf(why, nwhy, "out of memory");
        return -1;
    }
    if (n == 0) {
        snprintf(why, nwhy, "no states in it (one state a line, %d numbers)", nd);
        free(s);
        return -1;
    }
    *out = s;
    return n;
}

int polx_read_file(const char *path, uint8_t **buf, size_t *len)
{
    if (io_read_file(path, 0, buf, len) == 0)
        return RL_OK;
    return errno == ENOMEM ? RL_ERR_NOMEM : RL_ERR_IO;
}

int polx_write_c(const char *path, const uint8_t *pol, size_t len)
{
    uint8_t hdr[STORE_HEADER_BYTES];
    uint32_t crc = crc32_update(CRC32_INIT, pol, len);
    put32(hdr, 0, STORE_SLOT_MAGIC);
    put32(hdr, 4, 1);
    put32(hdr, 8, (uint32_t)len);
    put32(hdr, 12, crc);
    put32(hdr, 16, crc32_update(CRC32_INIT, hdr, 16));
    io_atomic_t out;
    if (io_atomic_open(&out, path) != 0)
        return RL_ERR_IO;
    FILE *f = out.f;
    fprintf(f, "/* Generated by drl-export --c-source: a policy baked into slot 0. */\n"
               "#include <stdint.h>\n\n"
               "/* link with -Wl,--section-start=.polslot0=SLOT0 -Wl,--undefined=fw_baked_slot0 */\n"
               "const uint8_t fw_baked_slot0[] __attribute__((section(\".polslot0\"), used, "
               "aligned(4))) = {\n");
    size_t total = HAL_FLASH_PAGE_BYTES + len;
    for (size_t i = 0; i < total; i++) {
        unsigned v = i < STORE_HEADER_BYTES ? hdr[i] : i < HAL_FLASH_PAGE_BYTES ? 0xFFu
                                                                                : pol[i - HAL_FLASH_PAGE_BYTES];
        fprintf(f, "%s0x%02x,%s", i % 16 ? " " : "    ", v, i % 16 == 15 ? "\n" : "");
    }
    fprintf(f, "\n};\n");
    return io_atomic_commit(&out) == 0 ? RL_OK : RL_ERR_IO;
}
