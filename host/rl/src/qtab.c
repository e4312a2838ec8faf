#include "rl/qtab.h"

#include "cli/io.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "sim/status.h"

#define QTAB_MAX_BYTES (256u << 20)

/* ---- a growable little-endian byte buffer for writing ---- */
typedef struct {
    uint8_t *p;
    size_t n, cap;
    int failed;
} wbuf_t;

static void put(wbuf_t *b, const void *src, size_t n)
{
    if (b->failed)
        return;
    if (b->n + n > b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 4096;
        while (cap < b->n + n)
            cap *= 2;
        uint8_t *p = realloc(b->p, cap);
        if (!p) {
            b->failed = 1;
            return;
        }
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, src, n);
    b->n += n;
}

/* The format is little-endian; these hosts (x86-64, and the AVR) are too, which the static
 * assertion below keeps honest for the float encodings. */
_Static_assert(sizeof(double) == 8 && sizeof(float) == 4, "IEEE 754 binary32/binary64 expected");

static void put_u32(wbuf_t *b, uint32_t v)
{
    uint8_t le[4] = {(uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    put(b, le, 4);
}
static void put_f64(wbuf_t *b, double v) { put(b, &v, 8); }
static void put_name(wbuf_t *b, const char *s)
{
    char field[16] = {0};
    size_t n = strnlen(s, sizeof field - 1);
    memcpy(field, s, n);
    put(b, field, sizeof field);
}

/* ---- a bounds-checked reader ---- */
typedef struct {
    const uint8_t *p;
    size_t n, off;
    int short_read;
} rbuf_t;

static int get(rbuf_t *b, void *dst, size_t n)
{
    if (b->n - b->off < n) {
        b->short_read = 1;
        memset(dst, 0, n);
        return 0;
    }
    memcpy(dst, b->p + b->off, n);
    b->off += n;
    return 1;
}
static uint32_t get_u32(rbuf_t *b)
{
    uint8_t le[4];
    get(b, le, 4);
    return (uint32_t)le[0] | (uint32_t)le[1] << 8 | (uint32_t)le[2] << 16 | (uint32_t)le[3] << 24;
}
static double get_f64(rbuf_t *b)
{
    double v;
    get(b, &v, 8);
    return v;
}
/* A 16-byte name field; 0 if it does not end in a zero byte (not a name this format writes). */
static int get_name(rbuf_t *b, char *dst)
{
    get(b, dst, 16);
    const int ok = dst[15] == '\0';
    dst[15] = '\0';
    return ok;
}

int qtab_from_scheme(qtab_t *q, const char *problem, const char *scheme_name,
                     const rbf_grid_t *grid, const scheme_t *s)
{
    memset(q, 0, sizeof *q);
    snprintf(q->problem, sizeof q->problem, "%s", problem);
    snprintf(q->scheme, sizeof q->scheme, "%s", scheme_name);
    q->grid = *grid;
    q->ncmd = s->ncmd;
    q->nagents = s->nagents;
    for (int i = 0; i < s->nagents; i++) {
        const sarsa_t *l = &s->agent[i].learner;
        q->agent[i] = s->agent[i].spec;
        size_t nf = (size_t)grid->nfeatures;
        q->w[i] = malloc((size_t)l->nactions * nf * sizeof(float));
        if (!q->w[i]) {
            qtab_free(q);
            return RL_ERR_NOMEM;
        }
        for (int a = 0; a < l->nactions; a++)
            memcpy(q->w[i] + (size_t)a * nf, l->w + (size_t)a * l->stride, nf * sizeof(float));
    }
    return RL_OK;
}

int qtab_to_scheme(const qtab_t *q, const sarsa_params_t *p, scheme_t *s)
{
    size_t stride = rbf_padded(&q->grid);
    int st = scheme_init(s, q->nagents, q->agent, q->ncmd, stride, p);
    if (st)
        return st;
    size_t nf = (size_t)q->grid.nfeatures;
    for (int i = 0; i < q->nagents; i++) {
        sarsa_t *l = &s->agent[i].learner;
        for (int a = 0; a < l->nactions; a++)
            memcpy(l->w + (size_t)a * stride, q->w[i] + (size_t)a * nf, nf * sizeof(float));
        sarsa_load_weights(l);
    }
    return RL_OK;
}

void qtab_free(qtab_t *q)
{
    for (int i = 0; i < RL_MAX_AGENTS; i++) {
        free(q->w[i]);
        q->w[i] = NULL;
    }
}

int qtab_save(const char *path, const qtab_t *q)
{
    wbuf_t b = {0};
    char magic[8] = QTAB_MAGIC;
    put(&b, magic, 8);
    /* A dense policy stays a version 1 file, byte for byte as before the compact kinds. */
    put_u32(&b, q->grid.kind == RBF_GAUSS ? 1u : QTAB_VERSION);
    put_name(&b, q->problem);
    put_name(&b, q->scheme);
    put_u32(&b, (uint32_t)q->grid.ndims);
    put_u32(&b, (uint32_t)q->grid.normalised);
    put_u32(&b, (uint32_t)q->ncmd);
    put_u32(&b, (uint32_t)q->nagents);
    for (int d = 0; d < q->grid.ndims; d++) {
        put_u32(&b, (uint32_t)q->grid.ncores[d]);
        for (int k = 0; k < q->grid.ncores[d]; k++)
            put_f64(&b, q->grid.centre[d][k]);
        for (int k = 0; k < q->grid.ncores[d]; k++)
            put_f64(&b, q->grid.sigma[d][k]);
    }
    if (q->grid.kind != RBF_GAUSS) {
        put_u32(&b, (uint32_t)q->grid.kind);
        put_f64(&b, q->grid.kind == RBF_COMPACT ? q->grid.support : 0.0);
        put_u32(&b, (uint32_t)(q->grid.kind == RBF_TILES ? q->grid.ntilings : 0));
        put_f64(&b, q->grid.kind == RBF_TILES ? q->grid.tile_width : 0.0);
    }
    for (int i = 0; i < q->nagents; i++) {
        const rl_agent_spec_t *sp = &q->agent[i];
        put_name(&b, sp->name);
        put_u32(&b, (uint32_t)sp->nactions);
        put_u32(&b, (uint32_t)sp->ncomp);
        for (int j = 0; j < sp->ncomp; j++)
            put_u32(&b, (uint32_t)sp->comp[j]);
        put_u32(&b, (uint32_t)(int32_t)sp->reward_index);
        for (int a = 0; a < sp->nactions; a++)
            for (int j = 0; j < sp->ncomp; j++)
                put_f64(&b, sp->value[a][j]);
    }
    for (int i = 0; i < q->nagents; i++)
        put(&b, q->w[i], (size_t)q->agent[i].nactions * q->grid.nfeatures * sizeof(float));
    uint32_t crc = (uint32_t)crc32(0L, b.p, (uInt)b.n);
    put_u32(&b, crc);
    if (b.failed) {
        free(b.p);
        return RL_ERR_NOMEM;
    }

    /* Write beside the target and rename over it: a reader never sees half a file, and a
     * crash mid-write leaves the previous policy in place. */
    const int st = io_write_file(path, b.p, b.n) == 0 ? RL_OK : RL_ERR_IO;
    const int saved = errno;
    free(b.p);
    errno = saved;
    return st;
}

static int parse(rbuf_t *b, qtab_t *q)
{
    char magic[8];
    get(b, magic, 8);
    if (memcmp(magic, QTAB_MAGIC, 8) != 0)
        return RL_ERR_FORMAT;
    uint32_t version = get_u32(b);
    if (version < 1 || version > QTAB_VERSION)
        return RL_ERR_FORMAT;
    const int names_ok = get_name(b, q->problem) & get_name(b, q->scheme);
    uint32_t ndims = get_u32(b), normalised = get_u32(b), ncmd = get_u32(b),
             nagents = get_u32(b);
    if (b->short_read)
        return RL_ERR_TRUNCATED;
    if (!names_ok || ndims < 1 || ndims > RBF_MAX_DIMS || normalised > 1 || ncmd < 1 ||
        ncmd > ENV_MAX_CMD || nagents < 1 || nagents > RL_MAX_AGENTS)
        return RL_ERR_FORMAT;
    rbf_grid_init(&q->grid);
    q->grid.normalised = (int)normalised;
    for (uint32_t d = 0; d < ndims; d++) {
        uint32_t n = get_u32(b);
        if (b->short_read)
            return RL_ERR_TRUNCATED;
        if (n < 1 || n > RBF_MAX_CORES)
            return RL_ERR_FORMAT;
        double c[RBF_MAX_CORES], sg[RBF_MAX_CORES];
        for (uint32_t k = 0; k < n; k++)
            c[k] = get_f64(b);
        for (uint32_t k = 0; k < n; k++)
            sg[k] = get_f64(b);
        if (b->short_read)
            return RL_ERR_TRUNCATED;
        if (rbf_grid_add_explicit(&q->grid, (int)n, c, sg) != RL_OK)
            return RL_ERR_FORMAT;
    }
    if (version >= 2) {
        uint32_t kind = get_u32(b);
        double support = get_f64(b);
        uint32_t ntilings = get_u32(b);
        double width = get_f64(b);
        if (b->short_read)
            return RL_ERR_TRUNCATED;
        int st = kind == RBF_COMPACT ? rbf_grid_set_compact(&q->grid, support)
                 : kind == RBF_TILES ? rbf_grid_set_tiles(&q->grid, (int)ntilings, width)
                                     : RL_ERR_FORMAT;
        if (st != RL_OK)
            return RL_ERR_FORMAT;
    }
    q->ncmd = (int)ncmd;
    q->nagents = (int)nagents;
    for (uint32_t i = 0; i < nagents; i++) {
        rl_agent_spec_t *sp = &q->agent[i];
        const int name_ok = get_name(b, sp->name);
        uint32_t na = get_u32(b), nc = get_u32(b);
        if (b->short_read)
            return RL_ERR_TRUNCATED;
        if (!name_ok || na < 1 || na > RL_MAX_ACTIONS || nc < 1 || nc > ncmd)
            return RL_ERR_FORMAT;
        sp->nactions = (int)na;
        sp->ncomp = (int)nc;
        for (uint32_t j = 0; j < nc; j++) {
            uint32_t c = get_u32(b);
            if (c >= ncmd)
                return b->short_read ? RL_ERR_TRUNCATED : RL_ERR_FORMAT;
            sp->comp[j] = (int)c;
        }
        sp->reward_index = (int32_t)get_u32(b);
        for (uint32_t a = 0; a < na; a++)
            for (uint32_t j = 0; j < nc; j++)
                sp->value[a][j] = get_f64(b);
        if (b->short_read)
            return RL_ERR_TRUNCATED;
    }
    for (uint32_t i = 0; i < nagents; i++) {
        size_t n = (size_t)q->agent[i].nactions * (size_t)q->grid.nfeatures;
        if (b->n - b->off < n * sizeof(float))
            return RL_ERR_TRUNCATED;
        q->w[i] = malloc(n * sizeof(float));
        if (!q->w[i])
            return RL_ERR_NOMEM;
        get(b, q->w[i], n * sizeof(float));
    }
    if (b->n - b->off != 4)
        return b->n - b->off < 4 ? RL_ERR_TRUNCATED : RL_ERR_FORMAT;
    return RL_OK;
}

int qtab_parse(const uint8_t *buf, size_t n, qtab_t *q)
{
    memset(q, 0, sizeof *q);
    if (n > QTAB_MAX_BYTES)
        return RL_ERR_LIMIT;
    rbuf_t b = {buf, n, 0, 0};
    int st = parse(&b, q);
    /* A structurally complete file is then held to its checksum; a truncated or malformed
     * one is reported as such (more useful than "checksum mismatch"). */
    if (st == RL_OK) {
        uint32_t stored = (uint32_t)buf[n - 4] | (uint32_t)buf[n - 3] << 8 |
                          (uint32_t)buf[n - 2] << 16 | (uint32_t)buf[n - 1] << 24;
        if ((uint32_t)crc32(0L, buf, (uInt)(n - 4)) != stored)
            st = RL_ERR_CHECKSUM;
    }
    if (st != RL_OK) {
        qtab_free(q);
        memset(q, 0, sizeof *q);
    }
    return st;
}

int qtab_load(const char *path, qtab_t *q)
{
    memset(q, 0, sizeof *q);
    uint8_t *buf;
    size_t n;
    if (io_read_file(path, QTAB_MAX_BYTES, &buf, &n) != 0)
        return errno == EFBIG ? RL_ERR_LIMIT : errno == ENOMEM ? RL_ERR_NOMEM : RL_ERR_IO;
    const int st = qtab_parse(buf, n, q);
    free(buf);
    return st;
}

void qtab_values(const qtab_t *q, int agent, const double *x, double *values)
{
    /* Straightforward double-precision evaluation, the reference the fixed-point evaluator
     * is held to: no padding, no vector tricks. */
    const rbf_grid_t *g = &q->grid;
    int nf = g->nfeatures;
    int na = q->agent[agent].nactions;
    for (int a = 0; a < na; a++)
        values[a] = 0.0;
    if (g->kind != RBF_GAUSS) {
        /* The compact kinds' reference is their active set in double precision. */
        int idx[RBF_MAX_ACTIVE];
        double val[RBF_MAX_ACTIVE], scale;
        int n = rbf_active_exact(g, x, idx, val, &scale);
        for (int a = 0; a < na; a++) {
            for (int j = 0; j < n; j++)
                values[a] += (double)q->w[agent][(size_t)a * nf + idx[j]] * val[j];
            values[a] *= scale;
        }
        return;
    }
    double total = 0.0;
    for (int idx = 0; idx < nf; idx++) {
        int rem = idx;
        double phi = 1.0;
        for (int d = g->ndims - 1; d >= 0; d--) {
            int k = rem % g->ncores[d];
            rem /= g->ncores[d];
            double z = (x[d] - g->centre[d][k]) / g->sigma[d][k];
            phi *= exp(-0.5 * z * z);
        }
        total += phi;
        for (int a = 0; a < na; a++)
            values[a] += (double)q->w[agent][(size_t)a * nf + idx] * phi;
    }
    if (g->normalised)
        for (int a = 0; a < na; a++)
            values[a] /= total;
}

int qtab_check_weights(const qtab_t *q, char *why, size_t n)
{
    for (int a = 0; a < q->nagents; a++) {
        const size_t nw = (size_t)q->agent[a].nactions * (size_t)q->grid.nfeatures;
        for (size_t i = 0; i < nw; i++) {
            const double w = q->w[a][i];
            if (isfinite(w) && fabs(w) <= QTAB_MAX_WEIGHT)
                continue;
            snprintf(why, n, "agent %d action %zu feature %zu: weight %g; wants a finite number "
                     "within +-%g", a, i / (size_t)q->grid.nfeatures,
                     i % (size_t)q->grid.nfeatures, w, QTAB_MAX_WEIGHT);
            return RL_ERR_FORMAT;
        }
    }
    return RL_OK;
}
