/* drl-polgen: writes a synthetic float policy (.qtab) of a given shape with seeded random
 * weights, for benchmarks and tests while no trained policy exists.
 *   drl-polgen SHAPE SEED OUT.qtab     SHAPE: drl-ballpush (625 features, agents of 7 and 3
 *   actions), crl-ballpush (625 x 15), mcar-drl (2916 features, 2 x 3), tiny (2 dims). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export/polgen.h"
#include "rl/status.h"

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: drl-polgen drl-ballpush|crl-ballpush|mcar-drl|tiny SEED OUT.qtab\n");
        return 2;
    }
    qtab_t q;
    int st = polgen_make(&q, argv[1], strtoull(argv[2], NULL, 0));
    if (st) {
        fprintf(stderr, "drl-polgen: %s: %s\n", argv[1], rl_status_str(st));
        return 2;
    }
    st = qtab_save(argv[3], &q);
    qtab_free(&q);
    if (st) {
        fprintf(stderr, "drl-polgen: %s: %s\n", argv[3], rl_status_str(st));
        return 1;
    }
    return 0;
}
