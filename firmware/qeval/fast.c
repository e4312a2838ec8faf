/* The sums of listed features into the actions, over the kernels of mac.h (qeval_flush: the
 * streaming pass's; mac_all: the fast path's first stage; mac_list: its second stage),
 * and the certified fast path of a greedy decision (qeval_eval_fast; the contract is in
 * fw/qeval.h). */
#include "internal.h"

#include "mac.h"

/* The kernels per group size (mac.h; none for two actions, which go one by one: that kernel's
 * flash went to the compact list). */
static qeval_mac_fn *const mac_big[4] = {qeval_mac_big1, qeval_mac_big1, qeval_mac_big3,
                                         qeval_mac_big4};

/* num[a + j] += sum_k floor(phi_k w_j / 256) for the g = 1, 3 or 4 actions a .. a + g - 1 of agent ag
 * over n >= 1 entries whose phi sum to phisum. */
static void mac_list(const qeval_agent_t *ag, int32_t *num, uint8_t a, uint8_t g,
                     const qeval_ent_t *e, uint8_t n, uint32_t phisum)
{
    uint8_t m = (uint8_t)(2u * ag->nactions);
    fw_addr_t base = ag->w + 2u * (fw_addr_t)a;
    /* the kernels sum floor(phi (w + 32768) / 256) = floor(phi w / 256) + 128 phi and take
     * the bias off; phisum < 2^24, and a byte move and one shift are cheaper on the AVR than
     * << 7 */
    mac_big[g - 1]((uint32_t *)&num[a], e, n, base, m, (phisum << 8) >> 1);
}

/* Sum of the entries' phi. */
static uint32_t phi_sum(const qeval_ent_t *e, uint8_t n)
{
    uint32_t s = 0;
    for (; n; n--, e++)
        s += e->phi;
    return s;
}

/* All actions of all agents over n entries whose phi sum to ps: num += their sums, or (set =
 * 0x80) num = them; none: nothing (set: num = 0); counts them in w->nfeat_used. */
QEVAL_COLD static void mac_all(const qeval_policy_t *p, qeval_work_t *w, const qeval_ent_t *e,
                               uint8_t n, uint32_t ps, uint8_t set)
{
    if (!n) {
        if (set)
            for (uint8_t i = 0; i < p->nact_total; i++)
                w->num[i] = 0;
        return;
    }
    uint32_t bias = (ps << 8) >> 1; /* mac_list */
    for (uint8_t i = 0; i < p->nagents; i++) {
        const qeval_agent_t *ag = &p->agent[i];
        qeval_mac_agent((uint32_t *)&w->num[ag->first], e, n, ag->w,
                        (uint8_t)(ag->nactions | set), bias);
    }
    w->nfeat_used = (uint16_t)(w->nfeat_used + n);
}

/* See qeval.h. Stage 1: the front features (phi >= QEVAL_FAST_PHI0) into every action. Bound:
 * per agent, B = sum over the back features of phi (s_f + 1) + 2 per feature, s_f = the high
 * byte of spread_f (so s_f + 1 > spread_f / 256): B exceeds what the back features can change
 * in num[a] - num[b] (each floor term errs by < 1). Stage 2, only for the actions still within
 * B of their agent's best: the back features. */
QEVAL_COLD qeval_status_t qeval_eval_fast(const qeval_policy_t *p, const int32_t *x_fix,
                                           qeval_work_t *w)
{
    qeval_status_t st = qeval_cores(p, x_fix, w);
    if (st)
        return st;
    w->fallback = 0;
    qeval_clear_best(w);
    /* a compact policy of four dimensions: its short lists (mac.h), else the grid pass. Its
     * split: the bound and the second stage pay for themselves when the agents have many
     * actions (a front feature costs a multiply-accumulate an action, the bound one a
     * feature): measured on ball pushing's logged states, the 15-action CRL gains 300-700
     * cycles on the mean with QEVAL_FAST_PHI0 and DRL's 7 + 3 loses 250 (firmware/README.md),
     * so every feature goes in front (exact sums) below 8 actions an agent on average */
    uint16_t split = p->nact_total >= 8u * p->nagents ? QEVAL_FAST_PHI0 : 0;
    if ((p->kind != POL_KIND_COMPACT || p->ndims != 4 ||
         qeval_compact_list(w, p->dim, p->gmin ? p->gmin : 1, split)) &&
        qeval_grid(p, w, 0)) {
        /* too many features to list: the streaming pass */
        qeval_grid(p, w, 1);
        w->fallback = 1;
        return w->den == 0 ? QEVAL_ERR_NOFEATURE : QEVAL_OK;
    }
    if (!w->den)
        return QEVAL_ERR_NOFEATURE;
    uint8_t nf = w->nfront, nr = w->nback;
    const qeval_ent_t *rest = w->ent + QEVAL_BATCH - nr;
    if (!nr) { /* every feature in front (a compact policy of few actions an agent): exact */
        mac_all(p, w, w->ent, nf, w->den, 0x80);
        return QEVAL_OK;
    }
    uint32_t front_phi = phi_sum(w->ent, nf), rest_phi = w->den - front_phi;
    mac_all(p, w, w->ent, nf, front_phi, 0x80);
    /* per agent, sum over the back features of phi (s_f + 1) */
    /* bnd[i] set for the agents with spread tables (the others' unread); + 1: qeval_bound's
     * acc[1] for the last agent */
    uint32_t bnd[POL_MAX_AGENTS + 1];
    if (p->nagents == 2 && p->agent[0].spread && p->agent[1].spread)
        qeval_bound(bnd, rest, nr, p->agent[0].spread + 1u, p->agent[1].spread + 1u);
    else
        for (uint8_t i = 0; i < p->nagents; i++)
            if (p->agent[i].spread)
                qeval_bound(&bnd[i], rest, nr, p->agent[i].spread + 1u, 0);
    for (uint8_t i = 0; i < p->nagents; i++) {
        const qeval_agent_t *ag = &p->agent[i];
        int32_t *num = &w->num[ag->first];
        uint8_t na = ag->nactions, best = 0;
        int32_t top = num[0], second = INT32_MIN; /* the best partial sum and the next */
        for (uint8_t a = 1; a < na; a++) {
            int32_t v = num[a];
            if (v > top) { /* ties stay with the lowest index, as in qeval_greedy */
                second = top;
                top = v;
                best = a;
            } else if (v > second) {
                second = v;
            }
        }
        /* version 1 file: the agent's whole range for every feature */
        uint32_t b = ag->spread ? bnd[i] : ((rest_phi >> 8) + 1u) * ag->wrange;
        b += 2u * nr;
        _Static_assert((uint64_t)QEVAL_BATCH * QEVAL_FAST_PHI0 * 256u + 2u * QEVAL_BATCH < 0xFFFFFFFFull,
                       "the bound of the back features must fit 32 bits");
        /* actions whose partial sum is more than B below the best can't be the greedy one:
         * the rest have num[a] >= top - B (exact integers; when top - B is below INT32_MIN,
         * every action); bit a of keep for action a (masks moved one place a step: the AVR
         * shifts by a variable count one bit at a time) */
        int32_t thr = b > ((uint32_t)top ^ 0x80000000u) ? INT32_MIN : (int32_t)((uint32_t)top - b);
        if (second < thr) {
            w->best[i] = best; /* certified: top's action is the greedy one */
            continue;
        }
        uint16_t keep = 0, bit = 1;
        for (uint8_t a = 0; a < na; a++, bit = (uint16_t)(bit << 1))
            if (num[a] >= thr)
                keep |= bit;
        w->fallback = 1;
        for (uint8_t a = 0; a < na;) {
            if (!(keep & 1u)) {
                num[a] = INT32_MIN; /* out of the running */
                a++;
                keep >>= 1;
                continue;
            }
            uint8_t g = 1;
            for (uint16_t k = keep >> 1; g < 4 && a + g < na && (k & 1u); k >>= 1)
                g++;
            if (g == 2)
                g = 1; /* no kernel for two */
            mac_list(ag, num, a, g, rest, nr, rest_phi);
            a = (uint8_t)(a + g);
            for (uint8_t j = 0; j < g; j++)
                keep >>= 1;
        }
    }
    if (w->fallback)
        w->nfeat_used = (uint16_t)(w->nfeat_used + nr);
    return QEVAL_OK;
}

/* The streaming pass's flush: every listed feature (the streaming pass lists all of them in
 * front) into every action, then an empty list. */
__attribute__((noinline)) void qeval_flush(const qeval_policy_t *p, qeval_work_t *w)
{
    mac_all(p, w, w->ent, w->nfront, phi_sum(w->ent, w->nfront), 0);
    w->nfront = 0;
}
