/* Command-line conventions of the robot-side programs (drl-flash, drl-link, drl-link-bench,
 * drl-avrsim, drl-avrprof, drl-robot-emu, drl-export, drl-polgen): getopt_long; --help / -h
 * prints the usage to stdout and exits 0 before any work; an unknown option or a bad value
 * prints a line naming it (and the usage for an unknown option) to stderr and exits 2.
 *
 * The number parsers below take the whole string or nothing (no "12abc", no empty string, no
 * NaN or infinity) and check a closed range; on failure they print
 *   PROG: --OPT: "TEXT" is not a number in [LO, HI]
 * to stderr and return -1 (the caller exits 2). */
#ifndef ROBOT_CLI_H
#define ROBOT_CLI_H

int cli_double(const char *prog, const char *opt, const char *s, double lo, double hi,
               double *out);
int cli_long(const char *prog, const char *opt, const char *s, long lo, long hi, long *out);
int cli_int(const char *prog, const char *opt, const char *s, int lo, int hi, int *out);

/* One of the words in choices (NULL-terminated): its index, or -1 after printing
 *   PROG: --OPT: "TEXT" is not one of: a, b, c */
int cli_choice(const char *prog, const char *opt, const char *s, const char *const *choices);

#endif
