/* The seeded generator: repeatable streams and the distributions it promises. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "../test_main.h"

#include "../near.h"
#include "sim/rng.h"

static void test_same_seed_same_stream(void **state)
{
    (void)state;
    rl_rng_t a, b, c;
    rl_rng_seed(&a, 42);
    rl_rng_seed(&b, 42);
    rl_rng_seed(&c, 43);
    int differ = 0;
    for (int i = 0; i < 1000; i++) {
        uint64_t x = rl_rng_u64(&a);
        assert_true(x == rl_rng_u64(&b));
        differ += x != rl_rng_u64(&c);
    }
    assert_true(differ > 990);
    assert_true(rl_rng_derive(1, 0) != rl_rng_derive(1, 1));
    assert_true(rl_rng_derive(1, 0) == rl_rng_derive(1, 0));
}

static void test_distributions(void **state)
{
    (void)state;
    rl_rng_t r;
    rl_rng_seed(&r, 9);
    enum { N = 200000 };
    double s = 0, s2 = 0, u = 0;
    int count[7] = {0};
    for (int i = 0; i < N; i++) {
        double z = rl_rng_normal(&r);
        s += z;
        s2 += z * z;
        double v = rl_rng_uniform(&r);
        assert_true(v >= 0.0 && v < 1.0);
        u += v;
        uint32_t k = rl_rng_below(&r, 7);
        assert_true(k < 7);
        count[k]++;
    }
    assert_near(s / N, 0.0, 0.01);
    assert_near(s2 / N, 1.0, 0.02);
    assert_near(u / N, 0.5, 0.005);
    for (int k = 0; k < 7; k++)
        assert_near(count[k] / (double)N, 1.0 / 7.0, 0.005);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_same_seed_same_stream),
    cmocka_unit_test(test_distributions))
