/* Coordination of decentralised agents: what turns a set of independent SARSA(lambda) learners
 * (DRL-Independent) into DRL-CA or DRL-Lenient. The learners, their features and their
 * selection stay as they are; a coordination scheme only changes each agent's weight step.
 *
 * DRL-CA (cooperative adaptive learning rate): every agent's weight step is scaled by one common
 * factor sigma, w += alpha * sigma * delta * e, computed from p_m, the probability with which
 * agent m chose its action a_m:
 *   decreasing form (COORD_CA_DEC):  sigma = clip(1 - min_m (p_m - b_m) + 1e-6, floor, 1)
 *   increasing form (COORD_CA_INC):  sigma = clip(    min_m (p_m - b_m) + 1e-6, floor, 1)
 * with b_m = 1/|A_m| when uniform_baseline is set (as the ball-pushing code had it), else 0.
 * The update of the transition (s_t, a_t) uses the sigma of the actions a_t (chosen one step
 * before); the first update of an episode uses sigma0. Which probability p_m is:
 *   CA_PROB_POLICY (default): the probability of the executed action under the policy that chose
 *     it. Softmax: exp(Q_a/tau) / sum_b exp(Q_b/tau). Epsilon-greedy: (1 - eps)/k + eps/n for
 *     one of the k greedy actions, eps/n for any other.
 *   CA_PROB_BOLTZMANN (the 3-D mountain car code of the authors): a separate Boltzmann draw at
 *     temperature ca_tau over the agent's Q(s', .), whose sampled action is discarded; p_m is the
 *     probability of that sampled action, not of the executed one. One extra random draw per
 *     agent and step.
 *
 * DRL-Lenient: each agent keeps a temperature T[a][i] per action and feature (initially 1). At
 * the update of (s, a) with features phi:
 *   Tbar = sum_i phi_i T[a][i] / sum_i phi_i            (the visited pair's temperature)
 *   T[a][i] <- clip(T[a][i] - (1 - beta) Tbar phi_i, 0, 1) for every i (decay in proportion to
 *                                                        activation; other actions untouched)
 *   leniency l = 1 - exp(-k Tbar)                       (with the pre-decay Tbar)
 *   the update is applied iff delta > 0 or u > l, u uniform in [0, 1) drawn only when delta <= 0.
 * A skipped update leaves the weights as they are; its traces take one ordinary trace step
 * (decay and add), even where the preset applies the trace step twice per applied update (the
 * authors' code did the same: one trace step always, the second inside the update).
 *
 * Memory: CA none; Lenient one float per weight (nactions * stride per agent), allocated once.
 * No step allocates; every draw comes from the rng passed in. */
#ifndef RL_COORD_H
#define RL_COORD_H

#include <stddef.h>

#include "rl/rbf.h"
#include "sim/rng.h"

#define COORD_MAX_AGENTS 4

typedef enum {
    COORD_INDEPENDENT = 0, /* DRL-Independent: nothing shared */
    COORD_CA_DEC = 1,      /* DRL-CA, sigma = 1 - min p */
    COORD_CA_INC = 2,      /* DRL-CA, sigma = min p */
    COORD_LENIENT = 3,     /* DRL-Lenient */
} coord_kind_t;

typedef enum { CA_PROB_POLICY = 0, CA_PROB_BOLTZMANN = 1 } ca_prob_t;

typedef struct {
    coord_kind_t kind;
    /* CA */
    ca_prob_t ca_prob;
    double ca_tau;           /* temperature of the CA_PROB_BOLTZMANN draw */
    int ca_uniform_baseline; /* 1: p_m - 1/|A_m| */
    double ca_floor;         /* lower clip of sigma, in [0, 1] */
    double ca_sigma0;        /* sigma of the first update of an episode */
    /* Lenient */
    double lenient_k;        /* leniency gain k > 0 */
    double lenient_beta;     /* temperature decay beta in [0, 1] */
} coord_params_t;

typedef struct {
    coord_params_t p;
    int nagents;
    size_t stride;
    int nactions[COORD_MAX_AGENTS];
    float *temp[COORD_MAX_AGENTS]; /* Lenient: nactions * stride temperatures per agent */
    long applied, skipped;         /* Lenient: updates applied and skipped so far */
} coord_t;

/* Defaults of each kind (the 3-D mountain car code's conventions): CA policy probabilities,
 * no baseline, floor 0, sigma0 1, ca_tau 1; Lenient k 3, beta 0.75. */
coord_params_t coord_defaults(coord_kind_t kind);

/* Name of a kind ("drl", "drl-ca", "drl-ca-inc", "drl-lenient") and back (-1 if unknown). */
const char *coord_kind_name(coord_kind_t kind);
int coord_kind_parse(const char *name);

/* Checks the parameters; returns NULL or a message naming the bad one and its range. */
const char *coord_check(const coord_params_t *p);

/* Sets up c for nagents agents with nactions[m] actions over features of length stride (a
 * multiple of 16 floats). Allocates the Lenient temperatures (set to 1). Returns RL_OK,
 * RL_ERR_ARG or RL_ERR_NOMEM (nothing left allocated). */
int coord_init(coord_t *c, const coord_params_t *p, int nagents, const int *nactions,
               size_t stride);
void coord_free(coord_t *c);

/* Bytes of coordination state (Lenient temperatures), for memory accounting. */
size_t coord_bytes(const coord_t *c);

/* Probability of action a under epsilon-greedy (ties among the maxima share 1 - eps) and under
 * softmax at temperature tau (tau <= 1e-12: greedy, 1/k for each of k maxima). */
double coord_prob_egreedy(const double *q, int n, double eps, int a);
double coord_prob_softmax(const double *q, int n, double tau, int a);

/* The authors' separate Boltzmann draw: samples b from softmax(q / tau) with one uniform draw
 * and returns the probability of b. */
double coord_prob_boltzmann_draw(const double *q, int n, double tau, rl_rng_t *rng);

/* CA's sigma from the agents' probabilities p[m] (m < nagents) and action counts. */
double coord_ca_sigma(const coord_params_t *p, const double *prob, const int *nactions,
                      int nagents);

/* Lenient: the temperature bookkeeping of one visit of (phi, a) by agent m, then the decision:
 * returns 1 if the update is to be applied, 0 if it is skipped (see the header comment).
 * *tbar receives the pre-decay temperature (may be NULL). */
int coord_lenient_visit(coord_t *c, int m, const float *phi, int a, double delta, rl_rng_t *rng,
                        double *tbar);

/* coord_lenient_visit over the active features of the visited state (the same result as the
 * dense call with the inactive features zero, up to float rounding), at their cost. */
int coord_lenient_visit_sparse(coord_t *c, int m, const rbf_active_t *phi, int a, double delta,
                               rl_rng_t *rng, double *tbar);

#endif
