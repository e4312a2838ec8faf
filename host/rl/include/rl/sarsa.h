/* SARSA(lambda) with linear function approximation over RBF features, for one agent.
 *
 * Q(s, a) = q_scale(s) * (w_a . phi(s)), with q_scale from rbf_features(). Weights and traces
 * are float, stored action-major: w[a * stride + i], stride = rbf_padded(grid), so one action's
 * weights are one contiguous, 64-byte aligned block (the hot loops are SIMD over it).
 *
 * One learning step (sarsa_update) with TD error delta = r + gamma Q(s', a') - Q(s, a):
 *   accumulating trace: e <- gamma lambda e + g(s) [for action a]     (g as below)
 *   replacing trace:    e_a <- max(gamma lambda e_a, g(s)), other actions e <- gamma lambda e
 *   w <- w + alpha delta e
 *   double_trace (the authors' quirk, off by default) applies the trace step twice per update:
 *   SARSA_DOUBLE_BEFORE (the authors' code that produced the paper's Table 2): both trace
 *     steps before the weight step, so the weights move along
 *     e <- (gamma lambda)^2 e + (1 + gamma lambda) g   (accumulating; replacing: max(., g));
 *   SARSA_DOUBLE_AFTER (a later revision of the authors' code): one trace step before the
 *     weight step and one after it.
 * g(s) is phi(s) ("raw" trace features, the authors' choice) or q_scale(s) phi(s), the gradient
 * of Q ("normalised" trace features).
 *
 * Sparse traces (sparse_traces = 1, for the compact feature kinds of rl/rbf.h): the traces are
 * a list of the weights whose trace is nonzero, and sarsa_values_sparse / sarsa_update_sparse
 * take the state's active features (rbf_active_t). The trace rule is the same as above (the
 * taken action's active weights get g(s) val added or replacing, the double trace likewise).
 * The common decay and the weight steps are kept as two numbers (sarsa.c), so a step costs
 * the active count times the actions, not the list's length nor the grid's size: the list is
 * walked only when the common decay since the last walk falls below 1/256 (a "fold", every
 * log(256) / -log(gamma lambda) trace steps), and there the traces below trace_cutoff * g(s)
 * are dropped (set to zero). With trace_cutoff 0 the sparse update is the dense one restricted
 * to the weights whose features were active since the last reset (up to rounding; the sparse
 * learner's arithmetic is double). Its float weights w are current after
 * sarsa_reset_traces (an episode's start and end); sarsa_weight reads any weight at any time.
 *
 * Memory is allocated by sarsa_init and freed by sarsa_free; no step allocates. */
#ifndef RL_SARSA_H
#define RL_SARSA_H

#include <stddef.h>

#include "rl/rbf.h"

typedef enum { SARSA_TRACE_ACCUMULATE = 0, SARSA_TRACE_REPLACE = 1 } sarsa_trace_t;

/* Where the authors' second trace step goes (see above); OFF: one trace step per update. */
typedef enum { SARSA_DOUBLE_OFF = 0, SARSA_DOUBLE_BEFORE = 1, SARSA_DOUBLE_AFTER = 2 } sarsa_double_t;

typedef struct {
    double alpha;          /* learning rate */
    double gamma;          /* discount */
    double lambda;         /* trace decay */
    sarsa_trace_t trace;   /* accumulating or replacing */
    sarsa_double_t double_trace; /* the authors' second trace step per update, and where */
    int trace_normalised;  /* 1: traces receive q_scale * phi instead of phi */
    int sparse_traces;     /* 1: a trace list for the sparse calls (dense calls refused) */
    double trace_cutoff;   /* sparse: traces below this times g(s) are dropped (>= 0) */
} sarsa_params_t;

typedef struct {
    int nactions;
    size_t stride;     /* floats per action (padded feature count) */
    float *w;          /* nactions * stride weights */
    float *e;          /* nactions * stride scaled traces: the trace is trace_scale * e */
    double trace_scale;
    sarsa_params_t p;
    /* sparse traces (sarsa.c): weight i of action a, cell c = i * nactions + a, is wt[2c] +
     * wt[2c+1] * dsum, its trace trace_scale * wt[2c+1]; w is their float copy, current after
     * sarsa_reset_traces. The list: the tr_n cells tr_idx[j] with a nonzero trace. */
    double *wt;
    double dsum;
    int tr_n;
    int *tr_idx;
} sarsa_t;

/* How many feature vectors sarsa_update can return updated values for in its one pass. */
#define SARSA_MAX_LOOKAHEAD 2
#define SARSA_MAX_ACTIONS 128 /* e.g. a coarse joint action list of 5 x 5 x 5 */

/* Makes the calling thread flush subnormal floats to zero (x86 FTZ and DAZ). Traces decay
 * geometrically and far-away Gaussian features are tiny, so without this the hot loops run into
 * subnormal operands, which cost x86 cores about a hundred cycles each (measured: 17x slower
 * training). Call it once per learning thread; it changes results only below 1.2e-38. */
void sarsa_fast_float_mode(void);

/* Allocates weights (zero) and traces (zero). Returns RL_OK or RL_ERR_NOMEM / RL_ERR_ARG. */
int sarsa_init(sarsa_t *s, int nactions, size_t stride, const sarsa_params_t *p);
void sarsa_free(sarsa_t *s);

/* Zeroes the traces (start of an episode). */
void sarsa_reset_traces(sarsa_t *s);

/* Weight i of action a (sparse learners: including the weight steps not yet folded into w). */
double sarsa_weight(const sarsa_t *s, int a, size_t i);

/* Takes the float weights w, written by the caller, as the learner's weights; traces zeroed. */
void sarsa_load_weights(sarsa_t *s);

/* The eligibility trace of weight i of action a. */
double sarsa_trace(const sarsa_t *s, int a, size_t i);

/* q[a] = q_scale * (w_a . phi) for every action. */
void sarsa_values(const sarsa_t *s, const float *phi, double q_scale, double *q);

/* q_scale * (w_a . phi) for one action. */
double sarsa_value(const sarsa_t *s, const float *phi, double q_scale, int a);

/* One SARSA(lambda) update for the transition (s, a) with TD error delta, as described above.
 * phi/q_scale are the features of s. For each of the nlook (0..SARSA_MAX_LOOKAHEAD) feature
 * vectors look[k] the values of all actions under the updated weights go to
 * q_look[k][0..nactions-1], computed in the same pass over the weights.
 *
 * Cost: one pass that reads every weight and trace and writes every weight; only the taken
 * action's traces are written, because the common decay gamma*lambda is kept in trace_scale
 * (renormalised into the traces before it underflows). */
void sarsa_update(sarsa_t *s, const float *phi, double q_scale, int a, double delta, int nlook,
                  const float *const *look, const double *look_scale, double (*q_look)[SARSA_MAX_ACTIONS]);

/* q[a] = phi->q_scale * sum_j w_a[phi->idx[j]] phi->val[j] for every action (any learner). */
void sarsa_values_sparse(const sarsa_t *s, const rbf_active_t *phi, double *q);

/* The same for one action: the same bits as q[a] of sarsa_values_sparse. */
double sarsa_value_sparse(const sarsa_t *s, const rbf_active_t *phi, int a);

/* sarsa_update for a learner with sparse traces, over the active features phi of s and of the
 * nlook look-ahead states. Cost: O(nactions * (active counts)), plus a walk over the trace
 * list at a fold. */
void sarsa_update_sparse(sarsa_t *s, const rbf_active_t *phi, int a, double delta, int nlook,
                         const rbf_active_t *const *look, double (*q_look)[SARSA_MAX_ACTIONS]);

/* Entries in the trace list (sparse learners; 0 otherwise). */
int sarsa_trace_count(const sarsa_t *s);

#endif
