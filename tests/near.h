/* A tolerance assertion for CMocka tests (CMocka 1.1.5 has none for doubles). */
#ifndef TESTS_NEAR_H
#define TESTS_NEAR_H

#include <math.h>
#include <stdio.h>

#define assert_near(a, b, tol)                                                              \
    do {                                                                                    \
        double a_ = (a), b_ = (b), t_ = (tol);                                              \
        if (!(fabs(a_ - b_) <= t_)) {                                                       \
            print_error("%s = %.12g, expected %s = %.12g within %g\n", #a, a_, #b, b_, t_); \
            fail();                                                                         \
        }                                                                                   \
    } while (0)

#endif
