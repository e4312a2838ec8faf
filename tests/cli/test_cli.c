/* host/cli: strict numbers (whole argument, finite, in range) and the output-folder rule. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>
#include "../test_main.h"

#include "cli/cli.h"

static void test_long(void **state)
{
    (void)state;
    long v = -7;
    assert_int_equal(cli_long("t", "--n", "42", 1, 100, &v), 0);
    assert_int_equal(v, 42);
    assert_int_equal(cli_long("t", "--n", "-3", -5, 5, &v), 0);
    assert_int_equal(v, -3);
    assert_int_equal(cli_long("t", "--n", "100", 1, 100, &v), 0); /* both ends included */
    assert_int_equal(cli_long("t", "--n", "1", 1, 100, &v), 0);
    const char *bad[] = {"", " 5", "5 ", "5x", "0x10", "1e3", "nan", "inf", "101", "0",
                         "-1", "99999999999999999999", "--5", "+"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        v = 77;
        assert_int_equal(cli_long("t", "--n", bad[i], 1, 100, &v), -1);
        assert_int_equal(v, 77); /* untouched on error */
    }
    int iv = 0;
    assert_int_equal(cli_int("t", "--n", "2147483648", 0, 2147483647, &iv), -1);
    assert_int_equal(cli_int("t", "--n", "2147483647", 0, 2147483647, &iv), 0);
    assert_int_equal(iv, 2147483647);
}

static void test_u64(void **state)
{
    (void)state;
    uint64_t v = 0;
    assert_int_equal(cli_u64("t", "--seed", "18446744073709551615", &v), 0);
    assert_true(v == UINT64_MAX);
    assert_int_equal(cli_u64("t", "--seed", "0", &v), 0);
    assert_true(v == 0);
    const char *bad[] = {"18446744073709551616", "-1", "+1", "", " 1", "1.0", "abc", "-0"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(cli_u64("t", "--seed", bad[i], &v), -1);
}

static void test_double(void **state)
{
    (void)state;
    double v = 0;
    assert_int_equal(cli_double("t", "--a", "0.25", 0, 1, &v), 0);
    assert_true(v == 0.25);
    assert_int_equal(cli_double("t", "--a", "1e-3", 0, 1, &v), 0);
    assert_true(v == 1e-3);
    assert_int_equal(cli_double("t", "--a", "1", 0, 1, &v), 0);
    const char *bad[] = {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e999", "1.5",
                         "-0.1", "", " 0.5", "0.5 ", "0.5x", "x"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        v = 9;
        assert_int_equal(cli_double("t", "--a", bad[i], 0, 1, &v), -1);
        assert_true(v == 9);
    }
}

static void test_doubles(void **state)
{
    (void)state;
    double v[3] = {-1, -1, -1};
    assert_int_equal(cli_doubles("t", "--bgr", "30,200.5,0", 3, 0, 255, v), 0);
    assert_true(v[0] == 30 && v[1] == 200.5 && v[2] == 0);
    assert_int_equal(cli_doubles("t", "--at", "-0.25", 1, -1, 1, v), 0);
    assert_true(v[0] == -0.25);
    /* Wrong counts, empty items, blanks, trailing characters, non-finite, out of range. */
    const char *bad[] = {"1,2", "1,2,3,4", "", ",1,2", "1,,2", "1,2,", " 1,2,3", "1,2 ,3",
                         "1,2,3x", "1,nan,3", "inf,1,2", "1,2,256", "-1,2,3", "1;2;3"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        v[0] = v[1] = v[2] = 77;
        assert_int_equal(cli_doubles("t", "--bgr", bad[i], 3, 0, 255, v), -1);
        assert_true(v[0] == 77 && v[1] == 77 && v[2] == 77); /* untouched on error */
    }
}

static void test_output_folders(void **state)
{
    (void)state;
    char dir[] = "/tmp/test_cli.XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[256], sub[256];
    snprintf(path, sizeof path, "%s/a/b/out.lcmlog", dir);
    assert_int_equal(cli_output_file("t", "--log", path), 0);
    snprintf(sub, sizeof sub, "%s/a/b", dir);
    struct stat st;
    assert_int_equal(stat(sub, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_int_equal(cli_output_file("t", "--log", path), 0); /* exists: nothing to do */
    assert_int_equal(cli_output_file("t", "--log", "bare-name.lcmlog"), 0);
    /* a file where the folder should be */
    snprintf(sub, sizeof sub, "%s/file", dir);
    FILE *f = fopen(sub, "w");
    assert_non_null(f);
    fclose(f);
    snprintf(path, sizeof path, "%s/file/x.lcmlog", dir);
    assert_int_equal(cli_output_file("t", "--log", path), -1);
    assert_int_equal(cli_make_dir("t", "--out", sub), -1);
    snprintf(path, sizeof path, "%s/file/deeper/x", dir);
    assert_int_equal(cli_output_file("t", "--log", path), -1);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

static void test_duration(void **state)
{
    (void)state;
    char b[32];
    assert_string_equal(cli_duration(42.4, b, sizeof b), "42 s");
    assert_string_equal(cli_duration(185, b, sizeof b), "3 min 05 s");
    assert_string_equal(cli_duration(3720, b, sizeof b), "1 h 02 min");
    assert_string_equal(cli_duration(NAN, b, sizeof b), "?");
    assert_string_equal(cli_duration(-1, b, sizeof b), "?");
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_long),
    cmocka_unit_test(test_u64),
    cmocka_unit_test(test_double),
    cmocka_unit_test(test_output_folders),
    cmocka_unit_test(test_duration),
    cmocka_unit_test(test_doubles))
