/* Strict parsing of numeric command-line values for the camera and tracker programs: the whole
 * string must be a finite number in the accepted range (no trailing garbage, no NaN or inf, no
 * overflow). On failure the caller prints a message naming the option and the range and exits 2.
 * Header-only, C and C++. */
#ifndef SIM_CLI_NUM_H
#define SIM_CLI_NUM_H

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* A finite double in [lo, hi]. Returns 1 and sets *out, or 0. */
static inline int cli_parse_double(const char *s, double lo, double hi, double *out)
{
    char *end;
    double v;
    if (!s || !*s)
        return 0;
    errno = 0;
    v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v) || v < lo || v > hi)
        return 0;
    *out = v;
    return 1;
}

/* An integer in [lo, hi] written in decimal. Returns 1 and sets *out, or 0. */
static inline int cli_parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    if (!s || !*s)
        return 0;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        return 0;
    *out = v;
    return 1;
}

/* Parses or exits 2 with "PROG: --OPT: 'VALUE' is not a number in LO..HI". */
static inline double cli_double_or_exit(const char *prog, const char *opt, const char *s,
                                        double lo, double hi)
{
    double v;
    if (!cli_parse_double(s, lo, hi, &v)) {
        fprintf(stderr, "%s: --%s: '%s' is not a number in %g..%g\n", prog, opt, s ? s : "", lo,
                hi);
        exit(2);
    }
    return v;
}

static inline long cli_long_or_exit(const char *prog, const char *opt, const char *s, long lo,
                                    long hi)
{
    long v;
    if (!cli_parse_long(s, lo, hi, &v)) {
        fprintf(stderr, "%s: --%s: '%s' is not an integer in %ld..%ld\n", prog, opt, s ? s : "",
                lo, hi);
        exit(2);
    }
    return v;
}

#endif
