/* libFuzzer target: the robot's policy checks (qeval_open, the .pol reader of drl-export,
 * drl-link and the firmware) on any bytes, and every policy they accept evaluated. Input: one
 * flag byte, then the policy image. Flag bit 0 sets the header's total length to the image's
 * (rounded down to 4), bit 1 writes the right CRC-32 at the end, so that most inputs get past
 * the checksum to the tables behind it; bits 2-3 pick the two states evaluated.
 * A refused image must leave the policy zeroed; an accepted one must evaluate without reading
 * outside its image (ASan, with the image in its own exact-size allocation), with qeval_eval
 * and qeval_eval_fast agreeing on whether any feature is active and every greedy action in
 * range. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_flags.h"
#include "fw/crc.h"
#include "fw/pol_format.h"
#include "fw/qeval.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    return fuzz_flags(argc, argv, "fuzz_qeval_open", "the policy checks (qeval_open) and the "
                      "evaluation of every policy they accept");
}

static void put32(uint8_t *b, size_t off, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        b[off + (size_t)k] = (uint8_t)(v >> (8 * k));
}

static uint32_t get32(const uint8_t *b, size_t off)
{
    return (uint32_t)b[off] | (uint32_t)b[off + 1] << 8 | (uint32_t)b[off + 2] << 16 |
           (uint32_t)b[off + 3] << 24;
}

/* A state's float bits: around the first core's centre, far out, or NaN/inf (refused). */
static void pick_state(const qeval_policy_t *p, uint32_t seed, int k, uint32_t *bits)
{
    for (int d = 0; d < p->ndims; d++) {
        const int32_t c0 = (int32_t)FW_RD32(p->dim[d].centre);
        float x = (float)ldexp((double)c0, -p->dim[d].xshift);
        seed = seed * 1664525u + 1013904223u;
        switch (k) {
        case 0: break;
        case 1: x += (float)((int32_t)seed >> 8) * 1e-6f; break;
        case 2: x = (float)((int32_t)seed) * 1e-3f; break;
        default: x = (seed & 1) ? NAN : INFINITY; break;
        }
        memcpy(&bits[d], &x, 4);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    const uint8_t flags = data[0];
    const size_t n = size - 1;
    uint8_t *img = malloc(n ? n : 1);
    if (!img)
        return 0;
    memcpy(img, data + 1, n);
    if ((flags & 1) && n >= POL_OFF_TOTAL + 4)
        put32(img, POL_OFF_TOTAL, (uint32_t)(n & ~(size_t)3));
    if ((flags & 2) && n >= POL_OFF_TOTAL + 4) {
        const uint32_t total = get32(img, POL_OFF_TOTAL);
        if (total >= 8 && total <= n)
            put32(img, total - 4, crc32_update(CRC32_INIT, img, total - 4));
    }
    qeval_policy_t p;
    const qeval_status_t st = qeval_open(&p, FW_ADDR_OF(img), (uint32_t)n);
    if (st != QEVAL_OK) {
        /* a refused image leaves nothing behind */
        static const qeval_policy_t zero;
        if (memcmp(&p, &zero, sizeof p))
            abort();
        free(img);
        return 0;
    }
    if (p.ndims < 1 || p.ndims > POL_MAX_DIMS || p.nagents < 1 || p.nagents > POL_MAX_AGENTS ||
        p.total > n)
        abort();
    (void)qeval_signature(&p);
    static qeval_work_t w, wf;
    /* Two states an input (flag bits 2-3 pick the kinds): a big policy costs one evaluation a
     * state, and the fuzzer's time is better spent on more images. */
    for (int k = 0; k < 2; k++) {
        uint32_t bits[POL_MAX_DIMS];
        pick_state(&p, (uint32_t)size * 2654435761u + flags, (k + (flags >> 2)) & 3, bits);
        int32_t x[POL_MAX_DIMS];
        if (qeval_state_from_f32(&p, bits, p.ndims, x) != QEVAL_OK)
            continue;
        qeval_result_t r, rf;
        const qeval_status_t e = qeval_eval(&p, x, &w);
        const qeval_status_t ef = qeval_eval_fast(&p, x, &wf);
        if (e != ef)
            abort(); /* the same features, so the same "no feature" answer */
        if (e != QEVAL_OK)
            continue;
        qeval_greedy(&p, &w, &r);
        qeval_greedy(&p, &wf, &rf);
        for (int a = 0; a < p.nagents; a++)
            if (r.action[a] >= p.agent[a].nactions || rf.action[a] >= p.agent[a].nactions)
                abort();
        int32_t q8[POL_MAX_ACTIONS];
        qeval_values_q8(&p, &w, 0, q8);
        qeval_result_t rd;
        (void)qeval_decide(&p, bits, p.ndims, &wf, &rd);
    }
    free(img);
    return 0;
}
