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
 * nfeatures is zero, so SIMD loops can run over whole blocks.
 *
 * Three representations share the grid (grid->kind):
 *   RBF_GAUSS (the paper's, the default): every core active everywhere, as above.
 *   RBF_COMPACT: the same cells, each core's Gaussian truncated at a support radius of R grid
 *     spacings and shifted to reach zero there, g_d[k] = max(0, exp(-z^2/2) - exp(-z_R^2/2))
 *     with z = (x_d - c_d[k]) / sigma_d[k], z_R = R h_d / sigma_d[k]; Q is normalised by the
 *     sum as for RBF_GAUSS (so the shift and truncation are renormalised away). A dimension
 *     then has at most ceil(2R) active cores, found by index arithmetic, and the cell's
 *     feature is their product. The grid must be uniform (centres c_0 + k h_d) and R > 0.5, so
 *     that every state has an active core in every dimension.
 *   RBF_TILES: N tilings of box tiles of width W grid spacings per dimension; tiling t is
 *     displaced by ((t (2d + 1)) mod N) W h_d / N along dimension d (the asymmetric offsets of
 *     Sutton and Barto, 9.5.4), each tiling covering [c_0, c_{n-1}] with
 *     ntiles_d = floor((n_d - 1) / W + (N - 1) / N) + 1 tiles. A state activates one tile per
 *     tiling, feature value 1; feature index = t * prod(ntiles) + tile index (first dimension
 *     most significant). nfeatures = N prod(ntiles); Q = sum of the N active weights / N when
 *     normalised.
 * For the two compact kinds a state outside [c_0, c_{n-1}] in some dimension is evaluated at
 * the nearest end of that range. */
#ifndef RL_RBF_H
#define RL_RBF_H

#include <stddef.h>

#define RBF_MAX_DIMS 6
#define RBF_MAX_CORES 16
#define RBF_BLOCK 16 /* feature vectors are padded to a multiple of this many floats */
#define RBF_MAX_ACTIVE 1024 /* active features of a state, at most (compact kinds) */
#define RBF_MAX_TILINGS 64

typedef enum { RBF_GAUSS = 0, RBF_COMPACT = 1, RBF_TILES = 2 } rbf_kind_t;

typedef struct {
    int ndims;
    int ncores[RBF_MAX_DIMS];
    double centre[RBF_MAX_DIMS][RBF_MAX_CORES];
    double sigma[RBF_MAX_DIMS][RBF_MAX_CORES];
    int normalised;  /* 1: Q is divided by the sum of the features */
    int nfeatures;   /* weights per action: product of ncores (RBF_TILES: see above) */
    rbf_kind_t kind; /* RBF_GAUSS after rbf_grid_init */
    double support;  /* RBF_COMPACT: support radius R in grid spacings */
    double shift[RBF_MAX_DIMS][RBF_MAX_CORES]; /* RBF_COMPACT: each core's Gaussian at R */
    int ntilings;    /* RBF_TILES: N */
    double tile_width; /* RBF_TILES: W, in grid spacings */
    int ntiles[RBF_MAX_DIMS]; /* RBF_TILES: tiles per dimension and tiling */
    int max_active;  /* compact kinds: the most features one state can activate */
} rbf_grid_t;

/* The active features of one state: n (index, value) pairs with index increasing, and the
 * factor q_scale that turns sum(w[idx] val) into Q (as rbf_features' return value). */
typedef struct {
    int n;
    double q_scale;
    int idx[RBF_MAX_ACTIVE];
    float val[RBF_MAX_ACTIVE];
} rbf_active_t;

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

/* Makes a grid (all dimensions added, uniform) compact with support radius r grid spacings
 * (0.5 < r <= 8). Returns RL_OK; RL_ERR_ARG for a bad r, a non-uniform dimension or a grid that
 * is not RBF_GAUSS; RL_ERR_LIMIT if a state could activate more than RBF_MAX_ACTIVE cells. */
int rbf_grid_set_compact(rbf_grid_t *grid, double r);

/* Makes a grid (all dimensions added, uniform) tile-coded with n tilings (1..RBF_MAX_TILINGS)
 * of width w grid spacings (0 < w <= 64). Returns RL_OK, RL_ERR_ARG (bad n or w, non-uniform
 * or already compact) or RL_ERR_LIMIT (more than 2^24 features). */
int rbf_grid_set_tiles(rbf_grid_t *grid, int n, double w);

/* "gauss", "compact", "tiles"; and back (-1 if unknown). */
const char *rbf_kind_name(rbf_kind_t kind);
int rbf_kind_parse(const char *name);

/* The active features of state x (grid->ndims values) for a compact kind, by index
 * arithmetic: cost follows the active count, not the grid's size. For RBF_GAUSS every feature
 * is listed when nfeatures <= RBF_MAX_ACTIVE (a reference for tests), else the call asserts. */
void rbf_active(const rbf_grid_t *grid, const double *x, rbf_active_t *out);

/* rbf_active in double precision (the reference evaluation): the active indices into idx and
 * values into val (RBF_MAX_ACTIVE each), the factor into *q_scale; returns the count. */
int rbf_active_exact(const rbf_grid_t *grid, const double *x, int *idx, double *val,
                     double *q_scale);
#endif
