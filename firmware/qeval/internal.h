/* Private to firmware/qeval: what its files share. The evaluator is split along its seams:
 *
 *   open.c       qeval_open: checks an untrusted policy image (format, version, sizes, offsets,
 *                limits, CRC-32) before anything reads it; qeval_signature
 *   core.c       the fixed-point core: float32 state -> x_fix, the active cores of each
 *                dimension, greedy selection, the streaming evaluation (qeval_eval), qeval_decide
 *   grid.c       the grid pass: lists the features of the active grid (phi, index)
 *   fast.c       the sums of listed features into the actions (both passes), and the certified
 *                fast path (qeval_eval_fast); one file, so that the compiler sees the sums and
 *                their callers together (on the AVR, how it compiles them depends on that)
 *   mac.h        the inner loops (state conversion, active cores, lists, multiply-accumulate
 *                kernels, the bound), implemented twice: mac_avr.S (assembly) and mac_host.c (C)
 *   gauss.h      the Gaussian table and its interpolation
 *
 * Code generation on the AVR: the firmware is built with -Os to fit the flash; the decision
 * path is worth -O2 (this header raises every file that includes it), except its control code
 * around the assembly loops (QEVAL_COLD), where size wins. */
#ifndef QEVAL_INTERNAL_H
#define QEVAL_INTERNAL_H

#include "fw/qeval.h"

#ifdef __AVR__
#pragma GCC optimize("O2")
#define QEVAL_COLD __attribute__((optimize("Os")))
#else
#define QEVAL_COLD
#endif

/* core.c: the active cores of every dimension at x_fix (w->n, idx, g); QEVAL_ERR_NOFEATURE
 * (and den = 0) if a dimension has none. */
qeval_status_t qeval_cores(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w);

/* fast.c: the streaming pass's flush: the w->nfront listed features into every action, then an
 * empty list. */
void qeval_flush(const qeval_policy_t *p, qeval_work_t *w);

/* grid.c: lists every feature of the active grid with phi >= gmin and sums den.
 * stream = 1 (qeval_eval): everything in front, the list is flushed into num whenever it could
 * overflow. stream = 0 (the fast path): front = phi >= QEVAL_FAST_PHI0 and nothing is flushed;
 * returns 1 if the list would overflow (then it is incomplete), else 0. */
uint8_t qeval_grid(const qeval_policy_t *p, qeval_work_t *w, uint8_t stream);

/* No agent's action certified yet (w->best all 0xFF): by stores, not memset's loop. Always
 * inlined: its callers are QEVAL_COLD (-Os) and this header -O2, and for that mismatch
 * avr-gcc would otherwise call it out of line (6 bytes more, measured). */
static inline __attribute__((always_inline)) void qeval_clear_best(qeval_work_t *w)
{
    _Static_assert(POL_MAX_AGENTS == 4, "w->best as cleared here");
    w->best[0] = w->best[1] = w->best[2] = w->best[3] = 0xFF;
}

#endif
