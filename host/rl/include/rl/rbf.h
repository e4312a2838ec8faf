/* Gaussian radial-basis features on a grid.
 *
 * A grid has up to RBF_MAX_DIMS state dimensions with n_d cores each. Per dimension d the
 * activation of core k is g_d[k] = exp(-(x_d - c_d[k])^2 / (2 sigma_d[k]^2)); the feature of the
 * grid cell (k_0, ..., k_{D-1}) is the product of its cores' activations. Cells are numbered with
 * the first dimension most significant: index = ((k_0 * n_1 + k_1) * n_2 + k_2) * ...
 *
 * The value of an action is Q(s, a) = w_a . phi(s) / sum(phi(s)) when the grid is normalised
 * (the authors' convention, the default) and w_a . phi(s) when it is not.
 *
 * Feature vectors are stored as float with length rbf_padded(grid): the tail past
 * nfeatures is zero, so SIMD loops can run over whole blocks. */
#ifndef RL_RBF_H
#define RL_RBF_H

#include <stddef.h>

#define RBF_MAX_DIMS 6
#define RBF_MAX_CORES 16
#define RBF_BLOCK 16 /* feature vectors are padded to a multiple of this many floats */

typedef struct {
    int ndims;
    int ncores[RBF_MAX_DIMS];
    double centre[RBF_MAX_DIMS][RBF_MAX_CORES];
    double sigma[RBF_MAX_DIMS][RBF_MAX_CORES];
    int normalised;  /* 1: Q is divided by the sum of the features */
    int nfeatures;   /* product of ncores */
} rbf_grid_t;

/* Starts an empty grid (no dimensions, normalised). */
void rbf_grid_init(rbf_grid_t *grid);

/* Appends a dimension with n cores evenly spaced from lo to hi, both ends included, each of
 * width sigma = width * (hi - lo) / (n - 1). The authors use width = 0.5.
 * Returns RL_OK, RL_ERR_LIMIT past RBF_MAX_DIMS/RBF_MAX_CORES, RL_ERR_ARG for n < 2 or hi <= lo. */
int rbf_grid_add_uniform(rbf_grid_t *grid, int n, double lo, double hi, double width);

/* Appends a dimension with explicit centres (increasing) and one sigma per core. */
int rbf_grid_add_explicit(rbf_grid_t *grid, int n, const double *centres, const double *sigmas);

/* Length of a feature vector buffer for this grid: nfeatures rounded up to RBF_BLOCK. */
size_t rbf_padded(const rbf_grid_t *grid);

/* Computes the unnormalised features of state x (grid->ndims values) into phi
 * (rbf_padded(grid) floats, tail zeroed) and returns the factor that turns w . phi into Q:
 * 1/sum(phi) for a normalised grid, 1 otherwise. No allocation. */
double rbf_features(const rbf_grid_t *grid, const double *x, float *phi);

#endif
