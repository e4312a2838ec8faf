/* The host programs' one file layer: read a whole file, write a file atomically, create
 * folders, close a written file with every error checked, the monotonic clock, and the
 * process set-up that turns write errors into return values.
 *
 * Errors: every function that can fail returns 0 or -1 with errno saying why (ENOSPC for a
 * full disk, EFBIG past `ulimit -f`, EPIPE for a closed pipe, EISDIR for a folder where a
 * file is wanted, ...); the caller prints the file's name with strerror(errno) and exits 1.
 * Nothing here prints, except io_init's check of stdout at exit. */
#ifndef CLI_IO_H
#define CLI_IO_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Process set-up, first thing in main: SIGPIPE and SIGXFSZ ignored, so a write to a closed
 * pipe fails with EPIPE and a write past `ulimit -f` with EFBIG instead of killing the
 * program without a word; and at exit stdout is flushed and checked: if it could not be
 * written, "PROG: standard output: REASON" on stderr and the exit status becomes 1. */
void io_init(const char *prog);

/* Reads the whole regular file at path (at most max bytes; 0: no limit) into a malloc'd
 * buffer with one NUL byte after the last (so a text file is a C string); *len excludes that
 * NUL. On failure *buf is NULL and errno is set: EISDIR for a folder, EFBIG over max, ENOMEM,
 * or open's/read's own. The caller frees *buf. */
int io_read_file(const char *path, size_t max, uint8_t **buf, size_t *len);

/* Writing a file atomically: the bytes go to a temporary file in the destination's folder
 * (".NAME.XXXXXX", so the rename stays on one file system), which commit checks (every
 * write, fflush, fsync, fclose) and renames over path; a reader sees the old file or the new
 * one whole, never a part. abort, or a failed commit, removes the temporary file and leaves
 * any old file at path as it was. A path that is an existing folder is refused (EISDIR); one
 * that is a device, a pipe or a terminal (/dev/null, /dev/stdout, a fifo) is written in place
 * with the same checks (renaming over it would replace the device node); a symbolic link to
 * a file keeps the link and replaces the file it names. */
typedef struct {
    FILE *f;            /* write here (fwrite, fprintf, ...) between open and commit */
    char path[4096];
    char tmp[4096 + 16];
    int failed;         /* a write through io_atomic_write failed; errno kept in err */
    int in_place;       /* path is not a regular file: written directly, no rename */
    int err;
} io_atomic_t;

int io_atomic_open(io_atomic_t *a, const char *path);
/* fwrite with the error remembered for commit (which then fails with this errno). */
int io_atomic_write(io_atomic_t *a, const void *buf, size_t len);
int io_atomic_commit(io_atomic_t *a);
void io_atomic_abort(io_atomic_t *a);

/* The whole of buf as the file at path, atomically (open, write, commit). */
int io_write_file(const char *path, const void *buf, size_t len);

/* Closes a file written in place with every error checked: an earlier write error on the
 * stream (ferror; errno EIO when its own is gone), fflush, fsync (regular files only), fclose.
 * The stream is closed whatever happens. */
int io_close(FILE *f);
/* The same checks without closing (for a stream another library closes): ferror, fflush,
 * fsync of a regular file. */
int io_sync(FILE *f);

/* Creates folder dir and its missing parents (mkdir -p; mode 0777 before the umask). An
 * existing folder is success; an existing non-folder is ENOTDIR; a name longer than
 * PATH_MAX is ENAMETOOLONG. */
int io_mkdir_p(const char *dir);

/* 1 if a and b name the same existing file (device and inode, so links and ./ spellings
 * count), else 0. */
int io_same_file(const char *a, const char *b);

/* 1 if path exists and is a folder. */
int io_is_dir(const char *path);

/* The monotonic clock (CLOCK_MONOTONIC): seconds, and whole microseconds. */
double io_now(void);
int64_t io_now_us(void);

/* Sleeps us microseconds (nanosleep; a signal may end it early). Async-signal-safe. */
void io_sleep_us(int64_t us);

/* Ends a child process and reaps it: SIGTERM, then SIGKILL if it has not ended grace_ms
 * later, waiting for it either way. Nothing for pid <= 0 or a pid that is not a running
 * child (reaped already: it is never signalled). Async-signal-safe (kill, waitpid and
 * nanosleep only), so a signal handler may call it; errno is kept. */
void io_reap_child(pid_t pid, int grace_ms);

#ifdef __cplusplus
}
#endif

#endif
