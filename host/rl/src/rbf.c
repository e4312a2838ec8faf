#include "rl/rbf.h"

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

double rbf_features(const rbf_grid_t *grid, const double *x, float *phi)
{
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
