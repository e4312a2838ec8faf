/* Seeded pseudo-random numbers. Every random draw in the project comes from an rl_rng_t passed
 * in explicitly (never rand()), so the same seed gives the same results bit for bit.
 * Generator: xoshiro256** (Blackman and Vigna), seeded through splitmix64. */
#ifndef SIM_RNG_H
#define SIM_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} rl_rng_t;

/* Seeds the generator; any 64-bit seed (0 too) gives a valid, distinct stream. */
void rl_rng_seed(rl_rng_t *rng, uint64_t seed);

/* The seed of stream `index` derived from a base seed (run k of an experiment uses
 * rl_rng_derive(seed, k)), so runs are independent of how they are scheduled. */
uint64_t rl_rng_derive(uint64_t base_seed, uint64_t index);

uint64_t rl_rng_u64(rl_rng_t *rng);

/* Uniform double in [0, 1), 53 random bits. */
double rl_rng_uniform(rl_rng_t *rng);

/* Uniform integer in [0, n), n >= 1, without modulo bias. */
uint32_t rl_rng_below(rl_rng_t *rng, uint32_t n);

/* Standard normal deviate (Box-Muller, one value per call). */
double rl_rng_normal(rl_rng_t *rng);

#endif
