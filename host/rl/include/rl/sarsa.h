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
 *   double_trace (the authors' quirk, off by default): the trace step above is applied again
 *   after the weight update.
 * g(s) is phi(s) ("raw" trace features, the authors' choice) or q_scale(s) phi(s), the gradient
 * of Q ("normalised" trace features).
 *
 * Memory is allocated by sarsa_init and freed by sarsa_free; no step allocates. */
#ifndef RL_SARSA_H
#define RL_SARSA_H

#include <stddef.h>

typedef enum { SARSA_TRACE_ACCUMULATE = 0, SARSA_TRACE_REPLACE = 1 } sarsa_trace_t;

typedef struct {
    double alpha;          /* learning rate */
    double gamma;          /* discount */
    double lambda;         /* trace decay */
    sarsa_trace_t trace;   /* accumulating or replacing */
    int double_trace;      /* 1: the authors' second trace step per update */
    int trace_normalised;  /* 1: traces receive q_scale * phi instead of phi */
} sarsa_params_t;

typedef struct {
    int nactions;
    size_t stride;     /* floats per action (padded feature count) */
    float *w;          /* nactions * stride weights */
    float *e;          /* nactions * stride traces */
    sarsa_params_t p;
} sarsa_t;

/* Allocates weights (zero) and traces (zero). Returns RL_OK or RL_ERR_NOMEM / RL_ERR_ARG. */
int sarsa_init(sarsa_t *s, int nactions, size_t stride, const sarsa_params_t *p);
void sarsa_free(sarsa_t *s);

/* Zeroes the traces (start of an episode). */
void sarsa_reset_traces(sarsa_t *s);

/* q[a] = q_scale * (w_a . phi) for every action. */
void sarsa_values(const sarsa_t *s, const float *phi, double q_scale, double *q);

/* q_scale * (w_a . phi) for one action. */
double sarsa_value(const sarsa_t *s, const float *phi, double q_scale, int a);

/* One SARSA(lambda) update for the transition (s, a) with TD error delta, as described above.
 * phi/q_scale are the features of s. If phi_next is not NULL the values of the next state
 * under the updated weights are returned in q_next (all actions), computed in the same pass
 * over the weights. */
void sarsa_update(sarsa_t *s, const float *phi, double q_scale, int a, double delta,
                  const float *phi_next, double q_scale_next, double *q_next);

#endif
