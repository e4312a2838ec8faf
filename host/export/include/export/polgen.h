/* Synthetic float policies with the shapes of the paper's problems and seeded random weights
 * (uniform in [-10, 0), like returns of a -1-per-step task), for tests and benchmarks. */
#ifndef EXPORT_POLGEN_H
#define EXPORT_POLGEN_H

#include <stdint.h>

#include "rl/qtab.h"

/* shape: "drl-ballpush", "crl-ballpush" and "mcar-drl" take the RBF grid and the agents (their
 * actions and command components) from drl-train's paper preset for that problem and scheme
 * (host/train/problem_*.c), so a synthetic policy has exactly a trained one's shape: ball-pushing
 * 625 features (5 cores each of rho, gamma, phi, v_w) with agents v_l (7 speeds) and a_w (3), or
 * one agent of 5 x 3 joint actions; mcar-drl 9 x 6 x 9 x 6 cores, two agents of 3. "tiny": 2 dims
 * of 4 and 3 cores, one agent of 4 actions, unnormalised.
 * Returns RL_OK, RL_ERR_ARG (unknown shape) or RL_ERR_NOMEM; free with qtab_free. */
int polgen_make(qtab_t *q, const char *shape, uint64_t seed);

#endif
