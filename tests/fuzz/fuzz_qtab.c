/* libFuzzer target: the float policy reader (qtab_parse, behind qtab_load in drl-eval,
 * drl-export and drl-link) on any bytes, and every policy it accepts taken on to what the
 * programs do with it: the weight check, the double reference values at a state, and the
 * quantisation into a .pol (polx_build), whose output the robot's checks (qeval_open) must
 * accept. Input: one flag byte (bit 0: write the right CRC-32 at the end, so that most inputs
 * get past the checksum), then the file's bytes. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "export/polx.h"
#include "fuzz_flags.h"
#include "fw/qeval.h"
#include "rl/qtab.h"
#include "sim/status.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    return fuzz_flags(argc, argv, "fuzz_qtab", "the .qtab reader (qtab_parse), the weight "
                      "check, the reference values and the export of every policy it accepts");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    const size_t n = size - 1;
    uint8_t *buf = malloc(n ? n : 1);
    if (!buf)
        return 0;
    memcpy(buf, data + 1, n);
    if ((data[0] & 1) && n >= 4) {
        const uint32_t crc = (uint32_t)crc32(0L, buf, (uInt)(n - 4));
        for (int k = 0; k < 4; k++)
            buf[n - 4 + (size_t)k] = (uint8_t)(crc >> (8 * k));
    }
    qtab_t q;
    const int st = qtab_parse(buf, n, &q);
    free(buf);
    if (st != RL_OK) {
        for (int i = 0; i < RL_MAX_AGENTS; i++)
            if (q.w[i])
                abort(); /* a refused file leaves nothing allocated */
        return 0;
    }
    if (q.nagents < 1 || q.nagents > RL_MAX_AGENTS || q.grid.ndims < 1 ||
        q.grid.ndims > RBF_MAX_DIMS || q.grid.nfeatures < 1 || q.problem[15] || q.scheme[15])
        abort();
    char why[200];
    if (qtab_check_weights(&q, why, sizeof why) == RL_OK) {
        /* the reference values at the grid's first centre, for agent 0 (skipped for grids too
         * big to evaluate many times a second) */
        if (q.grid.nfeatures <= 4096) {
            double x[RBF_MAX_DIMS], v[RL_MAX_ACTIONS];
            for (int d = 0; d < q.grid.ndims; d++)
                x[d] = q.grid.centre[d][0];
            qtab_values(&q, 0, x, v);
        }
        polx_opts_t o;
        polx_default_opts(&o, &q);
        uint8_t *pol;
        size_t len;
        if (polx_build(&q, &o, &pol, &len) == RL_OK) {
            qeval_policy_t p;
            if (qeval_open(&p, FW_ADDR_OF(pol), (uint32_t)len) != QEVAL_OK ||
                p.nagents != q.nagents || p.ndims != q.grid.ndims)
                abort(); /* the exporter made a policy the robot refuses */
            free(pol);
        }
    } else {
        /* the exporter refuses what the check refuses (no NaN to int16) */
        polx_opts_t o;
        polx_default_opts(&o, &q);
        uint8_t *pol = NULL;
        size_t len;
        if (polx_build(&q, &o, &pol, &len) == RL_OK)
            abort();
        free(pol);
    }
    qtab_free(&q);
    return 0;
}
