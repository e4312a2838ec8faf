#define _GNU_SOURCE
#include "cli/io.h"

#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *io_prog = "program";

/* At exit: stdout is flushed here, where its error can still be seen; exit's own flush
 * would drop it. A closed pipe (EPIPE) or a full disk under `> file` would otherwise lose
 * the program's output without a word. */
static void check_stdout(void)
{
    if (fflush(stdout) == 0 && !ferror(stdout))
        return;
    const int e = errno ? errno : EIO;
    fprintf(stderr, "%s: standard output: %s\n", io_prog, strerror(e));
    _exit(1);
}

void io_init(const char *prog)
{
    static int done;
    if (prog)
        io_prog = prog;
    if (done)
        return;
    done = 1;
    signal(SIGPIPE, SIG_IGN);
    signal(SIGXFSZ, SIG_IGN);
    atexit(check_stdout);
}

int io_read_file(const char *path, size_t max, uint8_t **buf, size_t *len)
{
    *buf = NULL;
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || S_ISDIR(st.st_mode)) {
        const int e = S_ISDIR(st.st_mode) ? EISDIR : errno;
        fclose(f);
        errno = e;
        return -1;
    }
    /* Read to the end rather than trusting st_size: /dev/stdin, /proc files and a file
     * still growing have no size worth believing. */
    size_t cap = st.st_size > 0 ? (size_t)st.st_size + 1 : 4096, n = 0;
    uint8_t *b = malloc(cap);
    int err = b ? 0 : ENOMEM;
    while (!err) {
        if (n + 1 >= cap) {
            uint8_t *nb = cap > SIZE_MAX / 2 ? NULL : realloc(b, cap * 2);
            if (!nb) {
                err = ENOMEM;
                break;
            }
            b = nb;
            cap *= 2;
        }
        const size_t k = fread(b + n, 1, cap - n - 1, f);
        n += k;
        if (max && n > max)
            err = EFBIG;
        else if (k == 0)
            err = ferror(f) ? (errno ? errno : EIO) : -1;
    }
    fclose(f);
    if (err != -1) {
        free(b);
        errno = err;
        return -1;
    }
    b[n] = 0;
    *buf = b;
    *len = n;
    return 0;
}

int io_is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

int io_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}

int io_atomic_open(io_atomic_t *a, const char *path)
{
    memset(a, 0, sizeof *a);
    if (strlen(path) >= sizeof a->path || !*path) {
        errno = *path ? ENAMETOOLONG : ENOENT;
        return -1;
    }
    struct stat st;
    const int exists = stat(path, &st) == 0;
    if (exists && S_ISDIR(st.st_mode)) {
        errno = EISDIR;
        return -1;
    }
    /* A device, a pipe or a terminal (/dev/null, /dev/stdout, a fifo) is written in place:
     * renaming a file over it would replace the device node itself. */
    if (exists && !S_ISREG(st.st_mode)) {
        a->f = fopen(path, "wb");
        a->in_place = 1;
        return a->f ? 0 : -1;
    }
    /* A symbolic link to a file: the file it names is replaced, the link stays. */
    char real[PATH_MAX];
    snprintf(a->path, sizeof a->path, "%s", exists && realpath(path, real) ? real : path);
    const char *slash = strrchr(a->path, '/');
    const int dirlen = slash ? (int)(slash - a->path + 1) : 0;
    snprintf(a->tmp, sizeof a->tmp, "%.*s.%s.XXXXXX", dirlen, a->path,
             slash ? slash + 1 : a->path);
    const int fd = mkstemp(a->tmp);
    if (fd < 0)
        return -1;
    /* mkstemp makes the file 0600; a policy or a log is the user's ordinary file. */
    const mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    a->f = fdopen(fd, "wb");
    if (!a->f) {
        const int e = errno;
        close(fd);
        unlink(a->tmp);
        errno = e;
        return -1;
    }
    return 0;
}

int io_atomic_write(io_atomic_t *a, const void *buf, size_t len)
{
    if (a->failed)
        return -1;
    if (len && fwrite(buf, 1, len, a->f) != len) {
        a->failed = 1;
        a->err = errno ? errno : EIO;
        return -1;
    }
    return 0;
}

void io_atomic_abort(io_atomic_t *a)
{
    if (a->f) {
        fclose(a->f);
        if (!a->in_place)
            unlink(a->tmp);
    }
    a->f = NULL;
}

int io_atomic_commit(io_atomic_t *a)
{
    if (!a->f) {
        errno = EBADF;
        return -1;
    }
    FILE *f = a->f;
    a->f = NULL;
    int rc = io_close(f);
    if (a->failed) {
        errno = a->err;
        rc = -1;
    }
    if (a->in_place)
        return rc;
    if (rc == 0 && rename(a->tmp, a->path) == 0)
        return 0;
    const int e = errno;
    unlink(a->tmp);
    errno = e;
    return -1;
}

int io_write_file(const char *path, const void *buf, size_t len)
{
    io_atomic_t a;
    if (io_atomic_open(&a, path) != 0)
        return -1;
    io_atomic_write(&a, buf, len);
    return io_atomic_commit(&a);
}

int io_sync(FILE *f)
{
    int e = 0;
    if (ferror(f))
        e = errno ? errno : EIO;
    errno = 0;
    if (fflush(f) != 0 && !e)
        e = errno ? errno : EIO;
    struct stat st;
    if (!e && fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && fsync(fileno(f)) != 0)
        e = errno;
    if (!e)
        return 0;
    errno = e;
    return -1;
}

int io_close(FILE *f)
{
    int e = io_sync(f) != 0 ? errno : 0;
    if (fclose(f) != 0 && !e)
        e = errno ? errno : EIO;
    if (!e)
        return 0;
    errno = e;
    return -1;
}

int io_mkdir_p(const char *dir)
{
    char buf[PATH_MAX];
    if (!*dir) {
        errno = ENOENT;
        return -1;
    }
    if (snprintf(buf, sizeof buf, "%s", dir) >= (int)sizeof buf) {
        errno = ENAMETOOLONG;
        return -1;
    }
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return -1;
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return -1;
    if (!io_is_dir(dir)) {
        errno = ENOTDIR;
        return -1;
    }
    return 0;
}

double io_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int64_t io_now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

void io_sleep_us(int64_t us)
{
    if (us <= 0)
        return;
    struct timespec ts = {(time_t)(us / 1000000), (long)(us % 1000000) * 1000};
    nanosleep(&ts, NULL);
}

void io_reap_child(pid_t pid, int grace_ms)
{
    if (pid <= 0)
        return;
    int saved = errno; /* a signal handler's caller keeps its errno */
    pid_t r0 = waitpid(pid, NULL, WNOHANG);
    if (r0 != 0) /* ended (now reaped), or not a child: never signal a pid not ours */
        goto out;
    kill(pid, SIGTERM);
    for (int waited = 0;; waited += 20) {
        pid_t r = waitpid(pid, NULL, WNOHANG);
        if (r == pid || (r < 0 && errno != EINTR)) /* ended, or not a child (reaped already) */
            goto out;
        if (waited >= grace_ms)
            break;
        io_sleep_us(20000);
    }
    kill(pid, SIGKILL);
    while (waitpid(pid, NULL, 0) < 0 && errno == EINTR)
        ;
out:
    errno = saved;
}
