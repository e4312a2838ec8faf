#include "rl/rbf.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "sim/status.h"

void rbf_grid_init(rbf_grid_t *grid)
{
    memset(grid, 0, sizeof *grid);
    grid->normalised = 1;
    grid->nfeatures = 1;
}

static int add_dim(rbf_grid_t *grid, int n)
{
    if (grid->kind != RBF_GAUSS)
        return RL_ERR_ARG; /* a compact kind's layout is fixed by its dimensions */
    if (grid->ndims >= RBF_MAX_DIMS || n > RBF_MAX_CORES)
        return RL_ERR_LIMIT;
    if (n < 1)
        return RL_ERR_ARG;
    grid->ncores[grid->ndims] = n;
    return RL_OK;
}

int rbf_grid_add_uniform(rbf_grid_t *grid, int n, double lo, double hi, double width)
{
    if (n < 2 || !(hi > lo) || !(width > 0))
        return RL_ERR_ARG;
    int st = add_dim(grid, n);
    if (st)
        return st;
    int d = grid->ndims;
    double spacing = (hi - lo) / (n - 1);
    for (int k = 0; k < n; k++) {
        /* The last centre is hi exactly, not lo + (n-1)*spacing with its rounding. */
        grid->centre[d][k] = (k == n - 1) ? hi : lo + k * spacing;
        grid->sigma[d][k] = width * spacing;
    }
    grid->ndims++;
    grid->nfeatures *= n;
    return RL_OK;
}

int rbf_grid_add_explicit(rbf_grid_t *grid, int n, const double *centres, const double *sigmas)
{
    for (int k = 0; k < n; k++)
        if (!(sigmas[k] > 0) || (k > 0 && !(centres[k] > centres[k - 1])))
            return RL_ERR_ARG;
    int st = add_dim(grid, n);
    if (st)
        return st;
    int d = grid->ndims;
    for (int k = 0; k < n; k++) {
        grid->centre[d][k] = centres[k];
        grid->sigma[d][k] = sigmas[k];
    }
    grid->ndims++;
    grid->nfeatures *= n;
    return RL_OK;
}

size_t rbf_padded(const rbf_grid_t *grid)
{
    return ((size_t)grid->nfeatures + RBF_BLOCK - 1) / RBF_BLOCK * RBF_BLOCK;
}

static double features_compact(const rbf_grid_t *grid, const double *x, float *phi);

double rbf_features(const rbf_grid_t *grid, const double *x, float *phi)
{
    if (grid->kind != RBF_GAUSS)
        return features_compact(grid, x, phi);
    /* Per-dimension activations first (sum(n_d) exponentials, not prod(n_d)), then the outer
     * product built up one dimension at a time, last dimension fastest. The sum of the
     * product features is the product of the per-dimension sums, so normalising costs nothing. */
    double g[RBF_MAX_DIMS][RBF_MAX_CORES];
    double total = 1.0;
    for (int d = 0; d < grid->ndims; d++) {
        double sum = 0.0;
        for (int k = 0; k < grid->ncores[d]; k++) {
            double z = (x[d] - grid->centre[d][k]) / grid->sigma[d][k];
            g[d][k] = exp(-0.5 * z * z);
            sum += g[d][k];
        }
        total *= sum;
    }
    /* Two partial products in double (leading dims, trailing dims), then one multiply per
     * feature. With ndims <= 6 and <= 16 cores each, each part has at most 16^3 entries. */
    double head[RBF_MAX_CORES * RBF_MAX_CORES * RBF_MAX_CORES];
    double tail[RBF_MAX_CORES * RBF_MAX_CORES * RBF_MAX_CORES];
    int split = grid->ndims / 2;
    int nhead = 1, ntail = 1;
    head[0] = 1.0;
    for (int d = 0; d < split; d++) {
        int n = grid->ncores[d];
        for (int i = nhead - 1; i >= 0; i--)
            for (int k = n - 1; k >= 0; k--)
                head[i * n + k] = head[i] * g[d][k];
        nhead *= n;
    }
    tail[0] = 1.0;
    for (int d = split; d < grid->ndims; d++) {
        int n = grid->ncores[d];
        for (int i = ntail - 1; i >= 0; i--)
            for (int k = n - 1; k >= 0; k--)
                tail[i * n + k] = tail[i] * g[d][k];
        ntail *= n;
    }
    float *out = phi;
    for (int i = 0; i < nhead; i++)
        for (int j = 0; j < ntail; j++)
            *out++ = (float)(head[i] * tail[j]);
    size_t padded = rbf_padded(grid);
    for (size_t i = (size_t)grid->nfeatures; i < padded; i++)
        phi[i] = 0.0f;
    return grid->normalised ? 1.0 / total : 1.0;
}

/* ---------------------------------------------------------------- compact kinds */

const char *rbf_kind_name(rbf_kind_t kind)
{
    switch (kind) {
    case RBF_GAUSS: return "gauss";
    case RBF_COMPACT: return "compact";
    case RBF_TILES: return "tiles";
    }
    return "?";
}

int rbf_kind_parse(const char *name)
{
    for (int k = RBF_GAUSS; k <= RBF_TILES; k++)
        if (!strcmp(name, rbf_kind_name((rbf_kind_t)k)))
            return k;
    return -1;
}

/* Index arithmetic needs c_k = c_0 + k h; a grid from rbf_grid_add_uniform is that up to the
 * rounding of its last centre. */
static int grid_is_uniform(const rbf_grid_t *grid)
{
    for (int d = 0; d < grid->ndims; d++) {
        int n = grid->ncores[d];
        if (n < 2)
            return 0;
        double h = (grid->centre[d][n - 1] - grid->centre[d][0]) / (n - 1);
        for (int k = 0; k < n; k++)
            if (fabs(grid->centre[d][k] - (grid->centre[d][0] + k * h)) > 1e-9 * h)
                return 0;
    }
    return grid->ndims > 0;
}

static double spacing(const rbf_grid_t *grid, int d)
{
    int n = grid->ncores[d];
    return (grid->centre[d][n - 1] - grid->centre[d][0]) / (n - 1);
}

/* x_d held to the grid's range. */
static double clamp_dim(const rbf_grid_t *grid, int d, double x)
{
    double lo = grid->centre[d][0], hi = grid->centre[d][grid->ncores[d] - 1];
    return x < lo ? lo : x > hi ? hi : x;
}

int rbf_grid_set_compact(rbf_grid_t *grid, double r)
{
    if (grid->kind != RBF_GAUSS || !(r > 0.5 && r <= 8.0) || !grid_is_uniform(grid))
        return RL_ERR_ARG;
    long most = 1;
    for (int d = 0; d < grid->ndims; d++) {
        int per = (int)ceil(2.0 * r); /* integers in the open interval (u - r, u + r) */
        most *= per < grid->ncores[d] ? per : grid->ncores[d];
        if (most > RBF_MAX_ACTIVE)
            return RL_ERR_LIMIT;
    }
    grid->kind = RBF_COMPACT;
    grid->support = r;
    for (int d = 0; d < grid->ndims; d++)
        for (int j = 0; j < grid->ncores[d]; j++) {
            double zr = r * spacing(grid, d) / grid->sigma[d][j];
            grid->shift[d][j] = exp(-0.5 * zr * zr);
        }
    grid->max_active = (int)most;
    return RL_OK;
}

int rbf_grid_set_tiles(rbf_grid_t *grid, int n, double w)
{
    if (grid->kind != RBF_GAUSS || n < 1 || n > RBF_MAX_TILINGS || !(w > 0 && w <= 64.0) ||
        !grid_is_uniform(grid))
        return RL_ERR_ARG;
    long total = n;
    int ntiles[RBF_MAX_DIMS];
    for (int d = 0; d < grid->ndims; d++) {
        ntiles[d] = (int)floor((grid->ncores[d] - 1) / w + (n - 1.0) / n) + 1;
        total *= ntiles[d];
        if (total > (1L << 24))
            return RL_ERR_LIMIT;
    }
    grid->kind = RBF_TILES;
    grid->ntilings = n;
    grid->tile_width = w;
    memcpy(grid->ntiles, ntiles, sizeof ntiles);
    grid->nfeatures = (int)total;
    grid->max_active = n;
    return RL_OK;
}

/* The active cores of one dimension of a compact grid: their indices (increasing) and
 * activations; returns the count (>= 1 since R > 0.5). The shift makes the activation reach
 * 0 at the support's edge, so a core entering or leaving the support changes Q continuously. */
static int compact_dim(const rbf_grid_t *grid, int d, double x, int *k, double *g)
{
    double h = spacing(grid, d), c0 = grid->centre[d][0], r = grid->support;
    double u = (clamp_dim(grid, d, x) - c0) / h;
    /* The cores strictly inside (u - r, u + r), at most ceil(2r) of them, decided in grid
     * units so that the count bound holds whatever the rounding of x - c. */
    int lo = (int)floor(u - r) + 1, hi = (int)ceil(u + r) - 1;
    if (lo < 0)
        lo = 0;
    if (hi > grid->ncores[d] - 1)
        hi = grid->ncores[d] - 1;
    int n = 0;
    double xc = clamp_dim(grid, d, x);
    for (int j = lo; j <= hi; j++) {
        double z = (xc - grid->centre[d][j]) / grid->sigma[d][j];
        double v = exp(-0.5 * z * z) - grid->shift[d][j];
        if (v > 0.0) {
            k[n] = j;
            g[n++] = v;
        }
    }
    return n;
}

/* One tile per tiling: the tiling's offset moves the tile boundaries by a fraction of a tile,
 * different per dimension (the (2d + 1) multiplier), so tilings do not move along the
 * diagonal together. */
static int tiles_active(const rbf_grid_t *grid, const double *x, int *idx)
{
    int n = grid->ntilings, per_tiling = grid->nfeatures / n;
    int index[RBF_MAX_TILINGS] = {0};
    /* Dimension by dimension (what depends on the dimension alone once), every tiling's
     * index with the same arithmetic as one tiling at a time. */
    for (int d = 0; d < grid->ndims; d++) {
        double w = grid->tile_width * spacing(grid, d);
        double u = clamp_dim(grid, d, x[d]) - grid->centre[d][0];
        int top = grid->ntiles[d] - 1;
        for (int t = 0; t < n; t++) {
            double off = (double)((t * (2 * d + 1)) % n) * w / n;
            int j = (int)floor((u + off) / w);
            if (j > top)
                j = top;
            if (j < 0)
                j = 0;
            index[t] = index[t] * grid->ntiles[d] + j;
        }
    }
    for (int t = 0; t < n; t++)
        idx[t] = t * per_tiling + index[t];
    return n;
}

int rbf_active_exact(const rbf_grid_t *grid, const double *x, int *idx, double *val,
                     double *q_scale)
{
    if (grid->kind == RBF_TILES) {
        int n = tiles_active(grid, x, idx);
        for (int t = 0; t < n; t++)
            val[t] = 1.0;
        *q_scale = grid->normalised ? 1.0 / n : 1.0;
        return n;
    }
    int kk[RBF_MAX_DIMS][RBF_MAX_CORES];
    double gg[RBF_MAX_DIMS][RBF_MAX_CORES];
    int cnt[RBF_MAX_DIMS];
    double total = 1.0;
    for (int d = 0; d < grid->ndims; d++) {
        if (grid->kind == RBF_COMPACT) {
            cnt[d] = compact_dim(grid, d, x[d], kk[d], gg[d]);
        } else {
            cnt[d] = grid->ncores[d];
            for (int k = 0; k < cnt[d]; k++) {
                double z = (x[d] - grid->centre[d][k]) / grid->sigma[d][k];
                kk[d][k] = k;
                gg[d][k] = exp(-0.5 * z * z);
            }
        }
        double sum = 0.0;
        for (int j = 0; j < cnt[d]; j++)
            sum += gg[d][j];
        total *= sum;
    }
    /* Outer product, last dimension fastest, so the indices come out increasing. */
    int n = 1;
    idx[0] = 0;
    val[0] = 1.0;
    for (int d = 0; d < grid->ndims; d++) {
        assert((long)n * cnt[d] <= RBF_MAX_ACTIVE);
        for (int i = n - 1; i >= 0; i--) {
            /* read once: entry i is overwritten by its own j = 0 (in place, from the end) */
            const int base = idx[i] * grid->ncores[d];
            const double v = val[i];
            for (int j = cnt[d] - 1; j >= 0; j--) {
                idx[i * cnt[d] + j] = base + kk[d][j];
                val[i * cnt[d] + j] = v * gg[d][j];
            }
        }
        n *= cnt[d];
    }
    *q_scale = grid->normalised ? 1.0 / total : 1.0;
    return n;
}

void rbf_active(const rbf_grid_t *grid, const double *x, rbf_active_t *out)
{
    double val[RBF_MAX_ACTIVE];
    out->n = rbf_active_exact(grid, x, out->idx, val, &out->q_scale);
    for (int i = 0; i < out->n; i++)
        out->val[i] = (float)val[i];
}

/* The compact kinds' dense vector: zeros with the active set scattered in. */
static double features_compact(const rbf_grid_t *grid, const double *x, float *phi)
{
    rbf_active_t a;
    rbf_active(grid, x, &a);
    memset(phi, 0, rbf_padded(grid) * sizeof(float));
    for (int i = 0; i < a.n; i++)
        phi[a.idx[i]] = a.val[i];
    return a.q_scale;
}
