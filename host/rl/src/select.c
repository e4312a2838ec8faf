#include "rl/select.h"

#include <math.h>

#include "rl/sarsa.h"

int select_greedy(const double *q, int n, rl_rng_t *rng)
{
    /* Reservoir choice among the maxima: one pass, uniform over ties. */
    int best = 0, ties = 1;
    for (int a = 1; a < n; a++) {
        if (q[a] > q[best]) {
            best = a;
            ties = 1;
        } else if (q[a] == q[best]) {
            ties++;
            if (rl_rng_below(rng, (uint32_t)ties) == 0)
                best = a;
        }
    }
    return best;
}

int select_egreedy(const double *q, int n, double epsilon, rl_rng_t *rng)
{
    if (rl_rng_uniform(rng) < epsilon)
        return (int)rl_rng_below(rng, (uint32_t)n);
    return select_greedy(q, n, rng);
}

int select_softmax(const double *q, int n, double tau, rl_rng_t *rng)
{
    if (!(tau > 1e-12))
        return select_greedy(q, n, rng);
    double qmax = q[0];
    for (int a = 1; a < n; a++)
        if (q[a] > qmax)
            qmax = q[a];
    double p[SARSA_MAX_ACTIONS], total = 0.0; /* n <= SARSA_MAX_ACTIONS (scheme_init) */
    for (int a = 0; a < n; a++) {
        p[a] = exp((q[a] - qmax) / tau);
        total += p[a];
    }
    double u = rl_rng_uniform(rng) * total;
    for (int a = 0; a < n - 1; a++) {
        if (u < p[a])
            return a;
        u -= p[a];
    }
    return n - 1;
}

double select_epsilon_schedule(double epsilon0, double decay, int episode)
{
    return epsilon0 * pow(decay, episode);
}

double select_tau_schedule(double tau0, double dec, int episode, int max_episodes)
{
    return tau0 * exp(-dec * (double)episode / (double)max_episodes);
}
