/* Float policy files (.qtab): a trained scheme's Q functions with everything needed to evaluate
 * them. Written by drl-train, read by drl-export (quantisation for the firmware) and drl-eval.
 *
 * Layout, all little-endian, no padding:
 *   char     magic[8]      "DRLQTAB" followed by a zero byte
 *   uint32   version       1 for RBF_GAUSS, QTAB_VERSION (2) for a compact kind
 *   char     problem[16]   zero-padded, e.g. "mcar3d", "ballpush"
 *   char     scheme[16]    e.g. "drl", "crl9"
 *   uint32   ndims         state dimensions of the RBF grid (1..RBF_MAX_DIMS)
 *   uint32   normalised    1: Q = w.phi / sum(phi); 0: Q = w.phi
 *   uint32   ncmd          command vector length
 *   uint32   nagents       1..RL_MAX_AGENTS
 *   per dimension:  uint32 ncores; float64 centre[ncores]; float64 sigma[ncores]
 *   version 2 only: uint32 kind (rbf_kind_t); float64 support; uint32 ntilings;
 *                   float64 tile_width (rl/rbf.h; the unused ones 0)
 *   per agent:      char name[16]; uint32 nactions; uint32 ncomp; uint32 comp[ncomp];
 *                   int32 reward_index; float64 value[nactions * ncomp] (row per action)
 *   per agent:      float32 w[nactions * nfeatures] (action-major, feature index as in rbf.h)
 *   uint32   crc32         CRC-32 (IEEE 802.3, as zlib's crc32) of every byte before it
 * Units are those of the problem's state and command (SI). */
#ifndef RL_QTAB_H
#define RL_QTAB_H

#include "rl/rbf.h"
#include "rl/scheme.h"

#define QTAB_VERSION 2u
#define QTAB_MAGIC "DRLQTAB"

typedef struct {
    char problem[16];
    char scheme[16];
    rbf_grid_t grid;
    int ncmd;
    int nagents;
    rl_agent_spec_t agent[RL_MAX_AGENTS];
    float *w[RL_MAX_AGENTS]; /* nactions * grid.nfeatures each (not padded) */
} qtab_t;

/* Fills q from a trained scheme (copies weights; allocates). */
int qtab_from_scheme(qtab_t *q, const char *problem, const char *scheme_name,
                     const rbf_grid_t *grid, const scheme_t *s);

/* Builds a scheme holding the policy's weights (padded layout), ready for greedy evaluation;
 * p gives the learning parameters (may be zero for evaluation only). */
int qtab_to_scheme(const qtab_t *q, const sarsa_params_t *p, scheme_t *s);

/* Writes atomically (temporary file, then rename): an existing file is replaced only by a
 * complete one. Returns RL_OK or RL_ERR_IO. */
int qtab_save(const char *path, const qtab_t *q);

/* Reads and validates a file. On any error (RL_ERR_IO, RL_ERR_FORMAT, RL_ERR_TRUNCATED,
 * RL_ERR_CHECKSUM, RL_ERR_LIMIT) *q is left zeroed with nothing allocated. */
int qtab_load(const char *path, qtab_t *q);
/* The same checks on a file's n bytes already in memory (qtab_load reads the file and calls
 * this; the fuzz harness calls it directly). */
int qtab_parse(const uint8_t *buf, size_t n, qtab_t *q);

/* Every weight finite and |w| <= QTAB_MAX_WEIGHT? Returns RL_OK, or RL_ERR_FORMAT with the
 * first bad one named in why ("agent 1 action 3 feature 17: weight nan; wants a finite
 * number within +-1e+06"). A training that diverged writes such a file; drl-eval and
 * drl-export refuse it here rather than score or export it. */
#define QTAB_MAX_WEIGHT 1e6
int qtab_check_weights(const qtab_t *q, char *why, size_t n);

/* Frees the weights. */
void qtab_free(qtab_t *q);

/* Double-precision reference values of every action of one agent at state x. */
void qtab_values(const qtab_t *q, int agent, const double *x, double *values);

#endif
