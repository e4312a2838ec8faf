/* drl-train's coordination schemes (DRL-CA, DRL-Lenient; host/rl/include/rl/coord.h): their
 * scheme names, their command-line options, and a summary line. The learning parameters of
 * each scheme are in the problem presets (problem_*.c). */
#ifndef TRAIN_COORD_H
#define TRAIN_COORD_H

#include "problem.h"

/* The coordination kind a scheme name asks for: "drl" -> COORD_INDEPENDENT, "drl-ca",
 * "drl-ca-inc", "drl-lenient"; -1 for any other name (a CRL scheme). */
int train_coord_kind(const char *scheme);

/* Applies --ca-prob, --ca-tau, --ca-baseline, --ca-floor, --ca-sigma0, --lenient-k,
 * --lenient-beta. Returns 0 if applied, 1 if name is none of them, -1 on a bad value or an
 * option that does not belong to the scheme (message printed). */
int train_coord_option(train_config_t *cfg, const char *name, const char *value);

/* The option names (without "--"), NULL-terminated, for the getopt_long table. */
extern const char *const train_coord_option_names[];

/* Lines for --help. */
extern const char train_coord_help[];

/* Memory of the coordination state in cells (one per float), 0 for none. */
long train_coord_cells(const train_config_t *cfg);

#endif
