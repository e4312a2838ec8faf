/* Action selection and exploration schedules against their formulas. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"

#include "../near.h"
#include "rl/select.h"

enum { DRAWS = 60000 };

static void test_greedy_breaks_ties_uniformly(void **state)
{
    (void)state;
    double q[4] = {1.0, 3.0, 3.0, 3.0};
    int count[4] = {0};
    rl_rng_t rng;
    rl_rng_seed(&rng, 11);
    for (int i = 0; i < DRAWS; i++)
        count[select_greedy(q, 4, &rng)]++;
    assert_int_equal(count[0], 0);
    for (int a = 1; a < 4; a++) /* 1/3 each; 5 sigma is about 0.01 */
        assert_near((double)count[a] / DRAWS, 1.0 / 3.0, 0.01);
    double single[3] = {-1.0, 2.0, 1.0};
    assert_int_equal(select_greedy(single, 3, &rng), 1);
}

static void test_egreedy_rates(void **state)
{
    (void)state;
    double q[5] = {0, 0, 10, 0, 0};
    rl_rng_t rng;
    rl_rng_seed(&rng, 3);
    for (int i = 0; i < 1000; i++)
        assert_int_equal(select_egreedy(q, 5, 0.0, &rng), 2);
    /* epsilon 0.2: greedy with 0.8 + 0.2/5 = 0.84. */
    int greedy = 0;
    for (int i = 0; i < DRAWS; i++)
        greedy += select_egreedy(q, 5, 0.2, &rng) == 2;
    assert_near((double)greedy / DRAWS, 0.84, 0.01);
}

static void test_softmax_probabilities(void **state)
{
    (void)state;
    double q[3] = {1.0, 2.0, 0.0}, tau = 0.5;
    double z = exp(1.0 / tau) + exp(2.0 / tau) + 1.0;
    int count[3] = {0};
    rl_rng_t rng;
    rl_rng_seed(&rng, 5);
    for (int i = 0; i < DRAWS; i++)
        count[select_softmax(q, 3, tau, &rng)]++;
    assert_near((double)count[0] / DRAWS, exp(2.0) / z, 0.01);
    assert_near((double)count[1] / DRAWS, exp(4.0) / z, 0.01);
    assert_near((double)count[2] / DRAWS, 1.0 / z, 0.01);
    /* Large values do not overflow (the maximum is subtracted first). */
    double big[2] = {1e6, 1e6 - 1.0};
    int first = 0;
    for (int i = 0; i < 10000; i++)
        first += select_softmax(big, 2, 1.0, &rng) == 0;
    assert_near(first / 10000.0, 1.0 / (1.0 + exp(-1.0)), 0.02);
    /* tau 0 is greedy. */
    assert_int_equal(select_softmax(q, 3, 0.0, &rng), 1);
}

static void test_schedules(void **state)
{
    (void)state;
    assert_near(select_epsilon_schedule(0.06, 0.99, 0), 0.06, 1e-15);
    assert_near(select_epsilon_schedule(0.06, 0.99, 10), 0.06 * 0.904382075008805, 1e-12);
    /* tau = tau0 exp(-dec * k / K): the paper's DRL (tau0 1, dec 10) at the end is e^-10. */
    assert_near(select_tau_schedule(1.0, 10.0, 0, 1000), 1.0, 0.0);
    assert_near(select_tau_schedule(1.0, 10.0, 1000, 1000), 4.539992976248485e-05, 1e-15);
    assert_near(select_tau_schedule(2.0, 7.0, 500, 1000), 2.0 * exp(-3.5), 1e-15);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_greedy_breaks_ties_uniformly),
    cmocka_unit_test(test_egreedy_rates),
    cmocka_unit_test(test_softmax_probabilities),
    cmocka_unit_test(test_schedules))
