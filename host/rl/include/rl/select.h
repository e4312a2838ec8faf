/* Action selection and exploration schedules. All draws come from the rl_rng_t passed in. */
#ifndef RL_SELECT_H
#define RL_SELECT_H

#include "sim/rng.h"

/* Index of the largest q[0..n-1]; ties are broken uniformly at random. */
int select_greedy(const double *q, int n, rl_rng_t *rng);

/* With probability epsilon a uniformly random action, otherwise select_greedy. */
int select_egreedy(const double *q, int n, double epsilon, rl_rng_t *rng);

/* Boltzmann (softmax) selection: P(a) proportional to exp(q[a] / tau), computed stably
 * (q shifted by its maximum). tau <= 0 or tiny falls back to select_greedy. */
int select_softmax(const double *q, int n, double tau, rl_rng_t *rng);

/* epsilon in force in episode k (0-based): epsilon0 * decay^k (the paper: decay 0.99). */
double select_epsilon_schedule(double epsilon0, double decay, int episode);

/* tau in force in episode k (0-based): tau0 * exp(-dec * k / max_episodes). */
double select_tau_schedule(double tau0, double dec, int episode, int max_episodes);

#endif
