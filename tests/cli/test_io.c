/* host/cli's file layer: whole-file reads, atomic writes that keep the old file on any error
 * (a full device, a file-size limit), checked closes, mkdir -p, same-file detection. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <dirent.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>
#include "../test_main.h"

#include "cli/io.h"

static char g_dir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/drl_test_io.XXXXXX");
    return mkdtemp(g_dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", g_dir);
    return system(cmd);
}

static void put(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* Entries of g_dir whose name starts with a dot (the atomic writer's temporary files). */
static int hidden_entries(void)
{
    DIR *d = opendir(g_dir);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += e->d_name[0] == '.' && strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    closedir(d);
    return n;
}

static void test_read_file(void **state)
{
    (void)state;
    char p[300];
    snprintf(p, sizeof p, "%s/a.txt", g_dir);
    put(p, "hello\n");
    uint8_t *b;
    size_t n;
    assert_int_equal(io_read_file(p, 0, &b, &n), 0);
    assert_int_equal(n, 6);
    assert_string_equal((char *)b, "hello\n"); /* NUL after the last byte */
    free(b);
    errno = 0;
    assert_int_equal(io_read_file(p, 5, &b, &n), -1);
    assert_int_equal(errno, EFBIG);
    assert_null(b);
    assert_int_equal(io_read_file(g_dir, 0, &b, &n), -1);
    assert_int_equal(errno, EISDIR);
    snprintf(p, sizeof p, "%s/missing", g_dir);
    assert_int_equal(io_read_file(p, 0, &b, &n), -1);
    assert_int_equal(errno, ENOENT);
    /* An empty file is read (0 bytes), not an error: the caller says what is wrong with it. */
    snprintf(p, sizeof p, "%s/empty", g_dir);
    put(p, "");
    assert_int_equal(io_read_file(p, 0, &b, &n), 0);
    assert_int_equal(n, 0);
    free(b);
    /* Longer than the first guess of the buffer: a 100 000-byte file, every byte kept. */
    snprintf(p, sizeof p, "%s/big", g_dir);
    FILE *f = fopen(p, "wb");
    for (int i = 0; i < 100000; i++)
        fputc(i % 251, f);
    fclose(f);
    assert_int_equal(io_read_file(p, 0, &b, &n), 0);
    assert_int_equal(n, 100000);
    for (int i = 0; i < 100000; i++)
        if (b[i] != i % 251)
            fail_msg("byte %d", i);
    free(b);
}

static void test_write_atomic(void **state)
{
    (void)state;
    char p[300];
    snprintf(p, sizeof p, "%s/out.bin", g_dir);
    assert_int_equal(io_write_file(p, "first", 5), 0);
    assert_int_equal(io_write_file(p, "second!", 7), 0);
    uint8_t *b;
    size_t n;
    assert_int_equal(io_read_file(p, 0, &b, &n), 0);
    assert_int_equal(n, 7);
    assert_memory_equal(b, "second!", 7);
    free(b);
    assert_int_equal(hidden_entries(), 0);
    /* An aborted write leaves the old file and no temporary file. */
    io_atomic_t a;
    assert_int_equal(io_atomic_open(&a, p), 0);
    fputs("half", a.f);
    io_atomic_abort(&a);
    assert_int_equal(io_read_file(p, 0, &b, &n), 0);
    assert_memory_equal(b, "second!", 7);
    free(b);
    assert_int_equal(hidden_entries(), 0);
    /* A folder is never replaced by a file. */
    assert_int_equal(io_write_file(g_dir, "x", 1), -1);
    assert_int_equal(errno, EISDIR);
    assert_true(io_is_dir(g_dir));
}

/* Past the file-size limit (`ulimit -f`, SIGXFSZ ignored as io_init does) the write fails
 * with EFBIG and the old file stays whole. */
static void test_write_past_size_limit(void **state)
{
    (void)state;
    char p[300];
    snprintf(p, sizeof p, "%s/limited.bin", g_dir);
    assert_int_equal(io_write_file(p, "old", 3), 0);
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit old, lim;
    getrlimit(RLIMIT_FSIZE, &old);
    lim = old;
    lim.rlim_cur = 4096;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    static uint8_t big[65536];
    errno = 0;
    const int rc = io_write_file(p, big, sizeof big);
    const int e = errno;
    setrlimit(RLIMIT_FSIZE, &old);
    assert_int_equal(rc, -1);
    assert_int_equal(e, EFBIG);
    uint8_t *b;
    size_t n;
    assert_int_equal(io_read_file(p, 0, &b, &n), 0);
    assert_int_equal(n, 3);
    assert_memory_equal(b, "old", 3);
    free(b);
    assert_int_equal(hidden_entries(), 0);
}

/* A full device: every byte is refused at the flush, and io_close says ENOSPC. */
static void test_close_full_device(void **state)
{
    (void)state;
    FILE *f = fopen("/dev/full", "w");
    if (!f)
        skip();
    fputs("lost", f);
    errno = 0;
    assert_int_equal(io_close(f), -1);
    assert_int_equal(errno, ENOSPC);
    char p[300];
    snprintf(p, sizeof p, "%s/fine.txt", g_dir);
    f = fopen(p, "w");
    fputs("kept", f);
    assert_int_equal(io_close(f), 0);
}

/* A device is written in place with every error reported, never replaced by a file; a
 * symbolic link to a file keeps the link. (The device is reached through a link in the test's
 * folder, so a writer that renamed over its path would replace that link, not /dev/full.) */
static void test_write_device_and_link(void **state)
{
    (void)state;
    char dev[300], link[300], target[300];
    snprintf(dev, sizeof dev, "%s/full", g_dir);
    if (symlink("/dev/full", dev) != 0)
        skip();
    errno = 0;
    assert_int_equal(io_write_file(dev, "x", 1), -1);
    assert_int_equal(errno, ENOSPC);
    struct stat st;
    assert_int_equal(lstat(dev, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    assert_int_equal(stat(dev, &st), 0);
    assert_true(S_ISCHR(st.st_mode));
    snprintf(target, sizeof target, "%s/target.txt", g_dir);
    snprintf(link, sizeof link, "%s/link.txt", g_dir);
    put(target, "old");
    assert_int_equal(symlink("target.txt", link), 0);
    assert_int_equal(io_write_file(link, "new", 3), 0);
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    uint8_t *b;
    size_t n;
    assert_int_equal(io_read_file(target, 0, &b, &n), 0);
    assert_int_equal(n, 3);
    assert_memory_equal(b, "new", 3);
    free(b);
    assert_int_equal(hidden_entries(), 0);
}

static void test_mkdir_and_same(void **state)
{
    (void)state;
    char p[300], q[300];
    snprintf(p, sizeof p, "%s/x/y/z", g_dir);
    assert_int_equal(io_mkdir_p(p), 0);
    assert_true(io_is_dir(p));
    assert_int_equal(io_mkdir_p(p), 0); /* existing: fine */
    snprintf(q, sizeof q, "%s/file", g_dir);
    put(q, "f");
    snprintf(p, sizeof p, "%s/file/sub", g_dir);
    assert_int_equal(io_mkdir_p(p), -1);
    assert_int_equal(errno, ENOTDIR);
    assert_int_equal(io_mkdir_p(q), -1);
    assert_int_equal(errno, ENOTDIR);
    snprintf(p, sizeof p, "%s/x/../file", g_dir);
    assert_int_equal(io_same_file(p, q), 1);
    snprintf(p, sizeof p, "%s/x", g_dir);
    assert_int_equal(io_same_file(p, q), 0);
    snprintf(p, sizeof p, "%s/none", g_dir);
    assert_int_equal(io_same_file(p, q), 0);
}

static void test_clock(void **state)
{
    (void)state;
    const double a = io_now();
    const int64_t ua = io_now_us();
    usleep(20000);
    const double b = io_now();
    const int64_t ub = io_now_us();
    assert_true(b - a >= 0.019);
    assert_true(ub - ua >= 19000);
    /* The two views of one clock agree (within the 20 ms slept plus scheduling). */
    assert_true(fabs((double)ua * 1e-6 - a) < 0.5);
}

/* io_reap_child: a child that ends on SIGTERM is reaped at once; one that ignores it gets
 * SIGKILL after the grace time and is reaped too (no zombie left: waitpid has no child); a
 * pid already reaped returns at once, with errno as it was. */
static void test_reap_child(void **st)
{
    (void)st;
    pid_t p = fork();
    if (p == 0) {
        pause();
        _exit(0);
    }
    assert_true(p > 0);
    double t0 = io_now();
    io_reap_child(p, 2000);
    assert_true(io_now() - t0 < 1.0);
    assert_int_equal(waitpid(p, NULL, WNOHANG), -1);
    assert_int_equal(errno, ECHILD);

    int ready[2];
    assert_int_equal(pipe(ready), 0);
    p = fork();
    if (p == 0) {
        signal(SIGTERM, SIG_IGN);
        (void)!write(ready[1], "x", 1);
        for (;;)
            pause();
    }
    char c;
    assert_int_equal(read(ready[0], &c, 1), 1); /* SIGTERM ignored from here on */
    close(ready[0]);
    close(ready[1]);
    t0 = io_now();
    io_reap_child(p, 200);
    double took = io_now() - t0;
    assert_true(took >= 0.19);
    assert_int_equal(waitpid(p, NULL, WNOHANG), -1);

    errno = EDOM;
    t0 = io_now();
    io_reap_child(p, 2000); /* reaped already: not a child any more */
    assert_true(io_now() - t0 < 0.5);
    assert_int_equal(errno, EDOM);
    io_reap_child(0, 1000);
    io_reap_child(-1, 1000);
}

DRL_TEST_MAIN(NULL, NULL,
              cmocka_unit_test_setup_teardown(test_read_file, setup, teardown),
              cmocka_unit_test_setup_teardown(test_write_atomic, setup, teardown),
              cmocka_unit_test_setup_teardown(test_write_past_size_limit, setup, teardown),
              cmocka_unit_test_setup_teardown(test_close_full_device, setup, teardown),
              cmocka_unit_test_setup_teardown(test_write_device_and_link, setup, teardown),
              cmocka_unit_test_setup_teardown(test_mkdir_and_same, setup, teardown),
              cmocka_unit_test(test_clock),
              cmocka_unit_test(test_reap_child))
