/* Quantising float policies (.qtab, rl/qtab.h) into fixed-point policies (.pol,
 * fw/pol_format.h) and measuring what the quantisation changed. Host-side only. */
#ifndef EXPORT_POLX_H
#define EXPORT_POLX_H

#include <stddef.h>
#include <stdint.h>

#include "rl/qtab.h"

typedef struct {
    uint16_t gmin;       /* uq0.16 core activation threshold written to the policy (0: exact) */
    int drive;           /* POL_DRIVE_*; polx_default_opts picks VA for "ballpush", else NONE */
    int drive_v, drive_w;
    double drive_w_max;  /* rad/s, for POL_DRIVE_VA */
} polx_opts_t;

typedef struct {
    long states;                  /* states compared */
    long agree[4];                /* states where agent i's greedy action matches the float one */
    long agree_all;               /* states where every agent matches */
    long nofeature;               /* states the fixed-point evaluator could not evaluate */
    double max_err_lsb;           /* largest |Q_fix - Q_ref| over states, agents, actions (LSB) */
    double mean_err_lsb;          /* mean of the same */
    double max_err_rel;           /* largest |Q_fix - Q_ref| / max|w| (both LSB) */
    long fast_fallback;           /* states where qeval_eval_fast fell back to the exact pass */
    long fast_mismatch;           /* states where its greedy actions differ from qeval_eval's (0) */
    double fast_features;         /* mean features it used per state */
    long differing;               /* agent decisions whose action is not the float one */
    long differing_weights;       /* of them, those where the 16-bit weights alone choose the
                                   * robot's action: with the host's double-precision
                                   * activations and the policy's rounded weights it leads the
                                   * float argmax, or ties it from a lower index (weight rounding
                                   * at a near-tie, not the activation arithmetic); counted where
                                   * the active features can be listed (compact grids, or at most
                                   * RBF_MAX_ACTIVE features) */
} polx_report_t;

void polx_default_opts(polx_opts_t *o, const qtab_t *q);

/* Builds the .pol bytes of q into a new buffer (*out, *len; free() it). Returns RL_OK,
 * RL_ERR_LIMIT (over a POL_MAX_* limit, or a grid whose sum of features can exceed
 * QEVAL_MAX_SUM_PHI, or a value outside q16.16), RL_ERR_ARG, or RL_ERR_NOMEM. */
int polx_build(const qtab_t *q, const polx_opts_t *o, uint8_t **out, size_t *len);

/* Greedy agreement and Q error of the fixed-point policy pol against qtab_values on n states
 * (row-major, q->grid.ndims floats each; the reference sees the same float values).
 * Ties in the float policy go to the lowest index, as in the firmware. RL_OK or RL_ERR_FORMAT. */
int polx_compare(const qtab_t *q, const uint8_t *pol, size_t len, const float *states, long n,
                 polx_report_t *r);

/* States on a dense grid: per dimension `per_dim` points evenly from the first centre minus
 * one sigma to the last centre plus one sigma. Returns the count (per_dim^ndims); *out is
 * malloc'ed. 0 (and *out NULL) if per_dim < 1 or per_dim^ndims is above POLX_MAX_GRID_STATES. */
#define POLX_MAX_GRID_STATES 10000000L
long polx_grid_states(const qtab_t *q, int per_dim, float **out);

/* States from a text file (drl-states writes them): one state per line, nd finite
 * numbers (1..16 of them, each within float's range) separated by blanks or commas. Blank lines
 * and comment lines (first non-blank character '#') are skipped, and so is a first line of
 * column names (words only). Anything else is an error: a line with another count of numbers,
 * nan, inf, 1e400, a token that is not wholly a number ("0x", "1.5abc"). Returns the number of
 * states (>= 1, into a malloc'd *out), or -1 with the reason in why ("line 7: 5 numbers; the
 * policy's states have 4", "no states in it", a directory: "Is a directory"). */
long polx_read_states(const char *path, int nd, float **out, char *why, size_t nwhy);

/* Random states, uniform over the same box, from a seeded generator (seed). */
long polx_random_states(const qtab_t *q, long n, uint64_t seed, float **out);

/* Writes a C file that bakes pol into the firmware image as slot 0 (section .polslot0), with a
 * valid slot header of sequence number 1. RL_OK or RL_ERR_IO. */
int polx_write_c(const char *path, const uint8_t *pol, size_t len);

/* Writes / reads a whole file. */
int polx_write_file(const char *path, const uint8_t *buf, size_t len);
int polx_read_file(const char *path, uint8_t **buf, size_t *len);

#endif
