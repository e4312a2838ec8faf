#include "robot/cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cli_double(const char *prog, const char *opt, const char *s, double lo, double hi,
               double *out)
{
    char *end;
    errno = 0;
    double v = s && *s ? strtod(s, &end) : NAN;
    if (!s || !*s || errno || *end || !isfinite(v) || v < lo || v > hi) {
        fprintf(stderr, "%s: %s: \"%s\" is not a number in [%g, %g]\n", prog, opt, s ? s : "",
                lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_long(const char *prog, const char *opt, const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = s && *s ? strtol(s, &end, 10) : 0;
    if (!s || !*s || errno || *end || v < lo || v > hi) {
        fprintf(stderr, "%s: %s: \"%s\" is not an integer in [%ld, %ld]\n", prog, opt,
                s ? s : "", lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_int(const char *prog, const char *opt, const char *s, int lo, int hi, int *out)
{
    long v;
    if (cli_long(prog, opt, s, lo, hi, &v))
        return -1;
    *out = (int)v;
    return 0;
}

int cli_choice(const char *prog, const char *opt, const char *s, const char *const *choices)
{
    for (int i = 0; choices[i]; i++)
        if (!strcmp(s, choices[i]))
            return i;
    fprintf(stderr, "%s: %s: \"%s\" is not one of:", prog, opt, s);
    for (int i = 0; choices[i]; i++)
        fprintf(stderr, "%s %s", i ? "," : "", choices[i]);
    fputc('\n', stderr);
    return -1;
}
