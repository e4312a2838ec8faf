/* The one command line of every CMocka test binary:
 *
 *   test_x              run every case
 *   test_x PATTERN      run only the cases whose name matches PATTERN ('*' and '?' wildcards,
 *                       CMocka's filter), e.g. `build/bin/test_qeval 'test_open_*'`
 *   test_x -t PATTERN   the same (the form ctest users pass through)
 *   test_x -h|--help    this usage
 *
 * Call drl_test_args(argc, argv) first in main(), or let DRL_TEST_MAIN below write main(). */
#ifndef TESTS_TEST_MAIN_H
#define TESTS_TEST_MAIN_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static inline void drl_test_args(int argc, char **argv)
{
    const char *pattern = NULL;
    if (argc == 2 && (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help"))) {
        printf("usage: %s [[-t] PATTERN]\nRuns the test cases whose name matches PATTERN "
               "('*' and '?' wildcards; all without one).\n",
               argv[0]);
        exit(0);
    }
    if (argc == 3 && !strcmp(argv[1], "-t"))
        pattern = argv[2];
    else if (argc == 2 && argv[1][0] != '-')
        pattern = argv[1];
    else if (argc != 1) {
        fprintf(stderr, "usage: %s [[-t] PATTERN]\n", argv[0]);
        exit(2);
    }
    if (pattern)
        cmocka_set_test_filter(pattern);
}

/* The main() of a test binary: the command line above, then the cases given after the group
 * setup and teardown (NULL for none), each a cmocka_unit_test(...) or
 * cmocka_unit_test_setup_teardown(...) entry, run as one CMocka group:
 *
 *   DRL_TEST_MAIN(NULL, NULL,
 *                 cmocka_unit_test(test_a),
 *                 cmocka_unit_test(test_b))
 */
#define DRL_TEST_MAIN(group_setup, group_teardown, ...)                    \
    int main(int argc, char **argv)                                        \
    {                                                                      \
        drl_test_args(argc, argv);                                         \
        const struct CMUnitTest tests[] = {__VA_ARGS__};                   \
        return cmocka_run_group_tests(tests, group_setup, group_teardown); \
    }

#endif
