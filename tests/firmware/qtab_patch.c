/* Test helper: a copy of a .qtab with one thing changed, saved as a valid file (right CRC),
 * as a training that diverged or a careless tool could leave it.
 *   qtab_patch IN OUT problem NAME            the problem name
 *   qtab_patch IN OUT weight AGENT INDEX V    one weight (V as strtod reads it: nan, 3e38) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rl/qtab.h"
#include "sim/status.h"

int main(int argc, char **argv)
{
    qtab_t q;
    if (argc < 5 || qtab_load(argv[1], &q) != RL_OK) {
        fprintf(stderr, "usage: qtab_patch IN OUT problem NAME | weight AGENT INDEX VALUE\n");
        return 2;
    }
    if (!strcmp(argv[3], "problem") && argc == 5) {
        snprintf(q.problem, sizeof q.problem, "%s", argv[4]);
    } else if (!strcmp(argv[3], "weight") && argc == 7) {
        const int a = atoi(argv[4]);
        const long i = atol(argv[5]);
        if (a < 0 || a >= q.nagents || i < 0 ||
            i >= (long)q.agent[a].nactions * q.grid.nfeatures) {
            fprintf(stderr, "qtab_patch: no weight %d/%ld\n", a, i);
            return 2;
        }
        q.w[a][i] = strtof(argv[6], NULL);
    } else {
        fprintf(stderr, "qtab_patch: bad arguments\n");
        return 2;
    }
    const int st = qtab_save(argv[2], &q);
    qtab_free(&q);
    return st == RL_OK ? 0 : 1;
}
