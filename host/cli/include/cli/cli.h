/* Command-line helpers shared by the host programs: strict number parsing with range checks,
 * the output-directory rule, and the progress line of long runs.
 *
 * Numbers: the whole argument must be the number (no leading blanks, no trailing characters),
 * finite, and inside [lo, hi]; otherwise a message names the program, the option, the value
 * and the accepted range on stderr, and the caller exits 2 (a usage error).
 *
 * Output directories: an output file whose directory does not exist gets that directory
 * created, and the program says so on stderr ("created directory D for --log"). A directory
 * that cannot be created is an error naming it. */
#ifndef CLI_CLI_H
#define CLI_CLI_H

#include <getopt.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Integer in [lo, hi]. Returns 0, or -1 after printing the message. */
int cli_long(const char *prog, const char *opt, const char *s, long lo, long hi, long *out);
/* int in [lo, hi], lo and hi within int. */
int cli_int(const char *prog, const char *opt, const char *s, int lo, int hi, int *out);
/* Unsigned 64-bit integer in [0, 2^64 - 1] (no sign accepted). */
int cli_u64(const char *prog, const char *opt, const char *s, uint64_t *out);
/* Finite real in [lo, hi] (NaN and infinities refused). */
int cli_double(const char *prog, const char *opt, const char *s, double lo, double hi,
               double *out);
/* n comma-separated finite reals, each in [lo, hi] ("0.35,0.45"), into out[0..n-1] (untouched
 * on failure). Returns 0, or -1 after printing the message ("PROG: OPT S: 2 values; wants 3
 * comma-separated numbers in [0, 255]"). */
int cli_doubles(const char *prog, const char *opt, const char *s, int n, double lo, double hi,
                double *out);

/* s as one of the NULL-terminated words in choices: returns its index, or prints
 * "PROG: OPT S: not one of: a, b, c" and returns -1. */
int cli_choice(const char *prog, const char *opt, const char *s, const char *const *choices);

/* Creates directory dir (and missing parents) if it does not exist, saying so on stderr
 * ("prog: created directory DIR for OPT"). Returns 0, or -1 after printing an error naming
 * the directory (exists as a file, permission, ...). */
int cli_make_dir(const char *prog, const char *opt, const char *dir);
/* The same for the directory part of an output file's path (nothing to do for a bare name). */
int cli_output_file(const char *prog, const char *opt, const char *path);

/* ---------------------------------------------------------------- settings tables
 * A configuration struct's options as data: a row names the option, the kind of its value and
 * the accepted range or words, and where the value goes (offsetof the field in the struct).
 * A table ends with a row whose name is NULL. */
typedef enum {
    CLI_SET_INT,    /* int field, range [lo, hi] */
    CLI_SET_DOUBLE, /* double field, range [lo, hi] */
    CLI_SET_U64,    /* uint64_t field, any value */
    CLI_SET_WORD    /* int-sized (or enum) field: values[i] for words[i] */
} cli_set_kind_t;

typedef struct {
    const char *name;         /* without the leading -- */
    cli_set_kind_t kind;
    double lo, hi;
    size_t off;
    const char *const *words; /* CLI_SET_WORD: NULL-terminated */
    const int *values;
} cli_setting_t;

/* Applies "--NAME VALUE" to the struct at base if NAME is in table: returns 0, -1 after printing
 * what is wrong with VALUE (the numbers' messages above; "not one of: a, b" for words), or 1 if
 * NAME is not in the table. */
int cli_apply_setting(const char *prog, const cli_setting_t *table, void *base, const char *name,
                      const char *value);

/* ---------------------------------------------------------------- options */

/* What getopt_long (with ":" first in its short options and opterr = 0) refused: for c == ':'
 * "PROG: option X needs a value", else "PROG: unknown option X". The caller then prints its
 * usage to stderr and exits 2. */
void cli_bad_option(const char *prog, int c, char **argv);

/* getopt_long with the command-line conventions built in: optstring ":h", so opts must hold
 * {"help", no_argument, NULL, 'h'}. Returns the next option (and its index in opts through
 * *index if not NULL), or -1 after the last. -h/--help prints `usage` to stdout and exits 0; an
 * unknown option or a missing value prints cli_bad_option's message and `usage` to stderr and
 * exits 2. */
int cli_getopt(const char *prog, const char *usage, int argc, char *const argv[],
               const struct option *opts, int *index);
/* The same for a program whose usage is printed by a function (usage(stdout), usage(stderr)). */
int cli_getopt_fn(const char *prog, void (*usage)(FILE *), int argc, char *const argv[],
                  const struct option *opts, int *index);

/* A usage error: "PROG: MESSAGE" (printf-formatted) and `usage` on stderr, then exit 2. */
void cli_usage_error(const char *prog, const char *usage, const char *fmt, ...)
    __attribute__((noreturn, format(printf, 3, 4)));

/* ---------------------------------------------------------------- progress
 * One line that updates in place on a terminal (carriage return, at most 5 times a second),
 * or plain lines every `period` seconds when stderr is not a terminal (a log file, CI).
 * The period is 10 s unless DRL_PROGRESS_S sets it (seconds, 0.001..1e6); a value that is
 * not such a number ("abc", "-1", "nan", "0") is a usage error: cli_progress_init prints
 * "PROG: DRL_PROGRESS_S V: why; wants ..." and exits 2. */
typedef struct {
    const char *prog;
    int enabled;
    int tty;
    double t0;        /* monotonic start */
    double last;      /* last print */
    double period;    /* plain-line period */
    int shown;        /* a tty line is on screen */
} cli_progress_t;

/* Seconds on the monotonic clock. */
double cli_now(void);

void cli_progress_init(cli_progress_t *p, const char *prog, int enabled);
/* Prints "prog: TEXT, elapsed E, ETA T" when it is time to (or always when force is set);
 * fraction is the share of the work done (0..1), for the ETA; text is printf-formatted. */
void cli_progress(cli_progress_t *p, double fraction, int force, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* Ends the updating line (a newline on a terminal, keeping the last figures on screen). */
void cli_progress_end(cli_progress_t *p);
/* Erases the updating line (before another message; it is drawn again at the next update). */
void cli_progress_clear(cli_progress_t *p);

/* Formats seconds as "42 s", "3 min 05 s" or "1 h 02 min" into buf. */
const char *cli_duration(double s, char *buf, size_t n);

#ifdef __cplusplus
}
#endif

#endif
