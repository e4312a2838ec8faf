/* The fixed-point core of the evaluator (number formats and bounds: fw/qeval.h): the float32
 * state in fixed point (per dimension through mac.h's qeval_fix_all), the active cores of each
 * dimension (mac.h's qeval_active_cores), greedy selection, and the two ways
 * to a decision: the streaming evaluation (qeval_eval: the grid pass flushing into the sums,
 * exact Q values) and qeval_decide (the fast path of fast.c by default). */
#include "internal.h"

#include "gauss.h"
#include "mac.h"

qeval_status_t qeval_fix_from_f32(uint32_t bits, int8_t xshift, int32_t *out)
{
    uint16_t hi = (uint16_t)(bits >> 16); /* the top half: byte moves, not a 23-bit shift */
    uint8_t e = (uint8_t)(hi >> 7);
    uint32_t m = bits & 0x7FFFFFul;
    int neg = (hi >> 15) != 0;
    *out = 0;
    if (e == 0xFF)
        return QEVAL_ERR_ARG;
    if (e == 0) /* zero or subnormal: far below any state resolution */
        return QEVAL_OK;
    m |= 0x800000ul;
    /* value * 2^xshift = m * 2^s */
    int16_t s = (int16_t)((int16_t)e - 150 + xshift);
    uint32_t mag;
    if (s >= 0) {
        if (s >= 7 || (m << s) >= (uint32_t)POL_X_LIMIT) /* m < 2^24, so s < 7 cannot wrap */
            mag = (uint32_t)POL_X_LIMIT;
        else
            mag = m << s;
    } else if (s < -25) {
        mag = 0;
    } else {
        /* round(m / 2^r): shift by r - 1 (whole bytes first: cheap on the AVR), then halve
         * with the last bit as the rounding bit */
        uint8_t r = (uint8_t)(-s - 1);
        while (r >= 8) {
            m >>= 8;
            r = (uint8_t)(r - 8);
        }
        m >>= r;
        mag = (m + 1u) >> 1;
    }
    *out = neg ? -(int32_t)mag : (int32_t)mag;
    return QEVAL_OK;
}

qeval_status_t qeval_state_from_f32(const qeval_policy_t *p, const uint32_t *bits, uint8_t n,
                                    int32_t *x_fix)
{
    if (n != p->ndims)
        return QEVAL_ERR_ARG;
    return qeval_fix_all(p, bits, x_fix) ? QEVAL_ERR_ARG : QEVAL_OK; /* mac.h */
}

/* Per-dimension active cores (sum of ncores Gaussians, not their product; for a compact
 * policy only the few around x, pol_format.h): mac.h's qeval_active_cores. */
qeval_status_t qeval_cores(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w)
{
    if (!qeval_active_cores(p, x_fix, w, FW_ADDR_OF(gauss_tab)))
        return QEVAL_OK;
    w->den = 0;
    w->nfeat_used = 0;
    return QEVAL_ERR_NOFEATURE;
}

qeval_status_t qeval_eval(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w)
{
    qeval_status_t st = qeval_cores(p, x_fix, w);
    if (st)
        return st;
    qeval_grid(p, w, 1);
    w->fallback = 0;
    qeval_clear_best(w);
    return w->den ? QEVAL_OK : QEVAL_ERR_NOFEATURE;
}

QEVAL_COLD void qeval_greedy(const qeval_policy_t *p, const qeval_work_t *w, qeval_result_t *r)
{
    /* the actions of absent agents and the unset components: stores, not memset's loop */
    _Static_assert(POL_MAX_AGENTS == 4 && POL_MAX_CMD == 4, "qeval_result_t as cleared here");
    r->action[0] = r->action[1] = r->action[2] = r->action[3] = 0;
    r->cmd[0] = r->cmd[1] = r->cmd[2] = r->cmd[3] = 0;
    for (uint8_t i = 0; i < p->nagents; i++) {
        const qeval_agent_t *ag = &p->agent[i];
        const int32_t *num = &w->num[ag->first];
        uint8_t best = w->best[i];
        if (best >= ag->nactions) { /* not certified by the fast path's first stage */
            best = 0;
            int32_t top = num[0];
            for (uint8_t a = 1; a < ag->nactions; a++)
                if (num[a] > top) { /* ties stay with the lowest index */
                    top = num[a];
                    best = a;
                }
        }
        r->action[i] = best;
        fw_addr_t v = ag->value + 4u * (fw_addr_t)best * ag->ncomp;
        for (uint8_t j = 0; j < ag->ncomp; j++)
            r->cmd[ag->comp[j]] = (int32_t)FW_RD32(v + 4u * j);
    }
}

qeval_status_t qeval_decide(const qeval_policy_t *p, const uint32_t *state_bits, uint8_t n,
                            qeval_work_t *w, qeval_result_t *r)
{
    int32_t x[POL_MAX_DIMS];
    qeval_status_t st = qeval_state_from_f32(p, state_bits, n, x);
    if (st)
        return st;
#if QEVAL_DECIDE_FAST
    st = qeval_eval_fast(p, x, w);
#else
    st = qeval_eval(p, x, w);
#endif
    if (st)
        return st;
    qeval_greedy(p, w, r);
    return QEVAL_OK;
}

void qeval_values_q8(const qeval_policy_t *p, const qeval_work_t *w, uint8_t agent, int32_t *q8)
{
    const qeval_agent_t *ag = &p->agent[agent];
    for (uint8_t a = 0; a < ag->nactions; a++) {
        int32_t num = w->num[ag->first + a];
        if ((p->flags & POL_FLAG_NORMALISED) && w->den)
            q8[a] = (int32_t)(((int64_t)num * 65536) / (int64_t)w->den);
        else
            q8[a] = num;
    }
}
