#include "fw/qeval.h"

#include <string.h>

#include "fw/crc.h"
#include "gauss.h"

/* CRC-32 of bytes in policy memory, in small blocks (on the AVR they come out of flash). */
static uint32_t crc_mem(fw_addr_t a, uint32_t n)
{
    uint32_t crc = CRC32_INIT;
    uint8_t buf[32];
    while (n) {
        uint8_t k = n > sizeof buf ? (uint8_t)sizeof buf : (uint8_t)n;
        for (uint8_t i = 0; i < k; i++)
            buf[i] = FW_RD8(a + i);
        crc = crc32_update(crc, buf, k);
        a += k;
        n -= k;
    }
    return crc;
}

__attribute__((optimize("Os"))) qeval_status_t qeval_open(qeval_policy_t *p, fw_addr_t base, uint32_t len)
{
    memset(p, 0, sizeof *p);
    qeval_policy_t q;
    memset(&q, 0, sizeof q);
    if (len < POL_HEADER_BYTES + 4u)
        return QEVAL_ERR_FORMAT;
    uint16_t version = FW_RD16(base + POL_OFF_VERSION);
    if (FW_RD32(base + POL_OFF_MAGIC) != POL_MAGIC ||
        (version != POL_VERSION && version != POL_VERSION_NOSPREAD) ||
        FW_RD16(base + POL_OFF_HEADER_BYTES) != POL_HEADER_BYTES)
        return QEVAL_ERR_FORMAT;
    uint32_t total = FW_RD32(base + POL_OFF_TOTAL);
    if (total > len || total < POL_HEADER_BYTES + 4u || (total & 3u))
        return QEVAL_ERR_FORMAT;
    uint32_t crc = FW_RD32(base + total - 4u);
    if (crc_mem(base, total - 4u) != crc)
        return QEVAL_ERR_CRC;
    q.base = base;
    q.total = total;
    q.crc = crc;
    q.ndims = FW_RD8(base + POL_OFF_NDIMS);
    q.nagents = FW_RD8(base + POL_OFF_NAGENTS);
    q.ncmd = FW_RD8(base + POL_OFF_NCMD);
    q.flags = FW_RD8(base + POL_OFF_FLAGS);
    q.nfeatures = FW_RD16(base + POL_OFF_NFEATURES);
    q.gmin = FW_RD16(base + POL_OFF_GMIN);
    q.drive = FW_RD8(base + POL_OFF_DRIVE);
    q.drive_v = FW_RD8(base + POL_OFF_DRIVE_V);
    q.drive_w = FW_RD8(base + POL_OFF_DRIVE_W);
    q.drive_w_max = (int32_t)FW_RD32(base + POL_OFF_DRIVE_W_MAX);
    if (q.ndims < 1 || q.ndims > POL_MAX_DIMS || q.nagents < 1 || q.nagents > POL_MAX_AGENTS ||
        q.ncmd < 1 || q.ncmd > POL_MAX_CMD)
        return QEVAL_ERR_LIMIT;
    if (q.drive > POL_DRIVE_VA ||
        (q.drive != POL_DRIVE_NONE && (q.drive_v >= q.ncmd || q.drive_w >= q.ncmd)))
        return QEVAL_ERR_FORMAT;

    /* Offsets grow only by bounded steps, so a uint32 cursor cannot wrap before the checks. */
    uint32_t off = POL_HEADER_BYTES;
    uint32_t nf = 1;
    for (uint8_t d = 0; d < q.ndims; d++) {
        if (off + POL_DIM_HEAD_BYTES > total - 4u)
            return QEVAL_ERR_FORMAT;
        uint8_t n = FW_RD8(base + off);
        if (n < 1 || n > POL_MAX_CORES)
            return QEVAL_ERR_LIMIT;
        q.dim[d].ncores = n;
        q.dim[d].xshift = (int8_t)FW_RD8(base + off + 1u);
        q.dim[d].centre = base + off + POL_DIM_HEAD_BYTES;
        off += POL_DIM_HEAD_BYTES + 12u * n;
        nf *= n;
    }
    if (nf != q.nfeatures || nf > POL_MAX_FEATURES)
        return QEVAL_ERR_FORMAT;
    uint16_t stride = 1;
    for (int8_t d = (int8_t)(q.ndims - 1); d >= 0; d--) {
        q.dim[d].stride = stride;
        stride = (uint16_t)(stride * q.dim[d].ncores);
    }
    uint8_t first = 0;
    for (uint8_t i = 0; i < q.nagents; i++) {
        qeval_agent_t *ag = &q.agent[i];
        if (off + POL_AGENT_HEAD_BYTES + 4u > total - 4u)
            return QEVAL_ERR_FORMAT;
        ag->nactions = FW_RD8(base + off + POL_NAME_BYTES);
        ag->ncomp = FW_RD8(base + off + POL_NAME_BYTES + 1u);
        for (uint8_t j = 0; j < 4; j++)
            ag->comp[j] = FW_RD8(base + off + POL_NAME_BYTES + 2u + j);
        ag->wfrac = (int8_t)FW_RD8(base + off + POL_NAME_BYTES + 6u);
        if (ag->nactions < 1 || ag->nactions > POL_MAX_ACTIONS || ag->ncomp < 1 ||
            ag->ncomp > 4 || ag->ncomp > q.ncmd)
            return QEVAL_ERR_LIMIT;
        for (uint8_t j = 0; j < ag->ncomp; j++)
            if (ag->comp[j] >= q.ncmd)
                return QEVAL_ERR_FORMAT;
        ag->value = base + off + POL_AGENT_HEAD_BYTES;
        off += POL_AGENT_HEAD_BYTES + 4u * ag->nactions * ag->ncomp;
        if (off + 4u > total - 4u)
            return QEVAL_ERR_FORMAT;
        uint32_t woff = FW_RD32(base + off);
        off += 4u;
        uint32_t wbytes = 2ul * nf * ag->nactions;
        if (version == POL_VERSION)
            wbytes += 2ul * nf; /* the spread table follows the weights */
        if ((woff & 3u) || woff < off || woff > total - 4u || wbytes > total - 4u - woff)
            return QEVAL_ERR_FORMAT;
        ag->w = base + woff;
        int16_t wlo = 0, whi = 0;
        for (uint32_t k = 0; k < nf * ag->nactions; k++) {
            int16_t v = (int16_t)FW_RD16(ag->w + 2u * k);
            if (v < wlo)
                wlo = v;
            if (v > whi)
                whi = v;
        }
        ag->wrange = (uint16_t)((int32_t)whi - wlo);
        ag->spread = version == POL_VERSION ? ag->w + 2ul * nf * ag->nactions : 0;
        ag->first = first;
        first = (uint8_t)(first + ag->nactions);
    }
    q.nact_total = first;
    *p = q;
    return QEVAL_OK;
}

qeval_status_t qeval_fix_from_f32(uint32_t bits, int8_t xshift, int32_t *out)
{
    uint8_t e = (uint8_t)(bits >> 23);
    uint32_t m = bits & 0x7FFFFFul;
    int neg = (bits >> 31) != 0;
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
    for (uint8_t d = 0; d < n; d++) {
        qeval_status_t st = qeval_fix_from_f32(bits[d], p->dim[d].xshift, &x_fix[d]);
        if (st)
            return st;
    }
    return QEVAL_OK;
}

/* uq0.16 times uq0.16 with rounding: a * b + 2^15 < 2^32. */
static inline uint16_t mul_uq16(uint16_t a, uint16_t b)
{
#ifdef __AVR__
    /* The same bits as the C line below: bits 0..7 of a * b never carry (the cross products
     * start at bit 8), and the rounding adds bit 15. */
    uint16_t r;
    uint8_t t, zero = 0;
    __asm__("mul  %B[a], %B[b]  \n\t"
            "movw %A[r], r0     \n\t"
            "mul  %A[a], %A[b]  \n\t"
            "mov  %[t], r1      \n\t"
            "mul  %A[a], %B[b]  \n\t"
            "add  %[t], r0      \n\t"
            "adc  %A[r], r1     \n\t"
            "adc  %B[r], %[z]   \n\t"
            "mul  %B[a], %A[b]  \n\t"
            "add  %[t], r0      \n\t"
            "adc  %A[r], r1     \n\t"
            "adc  %B[r], %[z]   \n\t"
            "lsl  %[t]          \n\t"
            "adc  %A[r], %[z]   \n\t"
            "adc  %B[r], %[z]   \n\t"
            "clr  r1            \n\t"
            : [r] "=&r"(r), [t] "=&r"(t)
            : [a] "r"(a), [b] "r"(b), [z] "r"(zero)
            : "r0");
    return r;
#else
    return (uint16_t)(((uint32_t)a * b + 32768ul) >> 16);
#endif
}

/* acc + ((phi * w) >> 8): the uint16 x int16 product is exact in 32 bits (|.| < 2^31) and the
 * shift is a floor division by 256. On the AVR the product is four hardware multiplies and the
 * low byte is never formed into the sum (the C helper would call a 32-bit multiply). Both
 * versions give the same bits. */
static inline int32_t mac_uq16_q15(int32_t acc, uint16_t phi, int16_t w)
{
#ifdef __AVR__
    uint8_t t1, t2, t3, zero = 0;
    __asm__("mul  %A[p], %A[w]   \n\t" /* bits 0..15: only the carry into byte 1 matters */
            "mov  %[t1], r1      \n\t"
            "mulsu %B[w], %B[p]  \n\t" /* bits 16..31, signed */
            "mov  %[t2], r0      \n\t"
            "mov  %[t3], r1      \n\t"
            "mul  %B[p], %A[w]   \n\t" /* bits 8..23 */
            "add  %[t1], r0      \n\t"
            "adc  %[t2], r1      \n\t"
            "adc  %[t3], %[z]    \n\t"
            "mulsu %B[w], %A[p]  \n\t" /* bits 8..23, signed: C = sign of the product */
            "sbc  %[t3], %[z]    \n\t"
            "add  %[t1], r0      \n\t"
            "adc  %[t2], r1      \n\t"
            "adc  %[t3], %[z]    \n\t"
            "clr  r1             \n\t"
            "add  %A[acc], %[t1] \n\t"
            "adc  %B[acc], %[t2] \n\t"
            "adc  %C[acc], %[t3] \n\t"
            "adc  %D[acc], %[z]  \n\t"
            "sbrc %[t3], 7       \n\t" /* sign-extend bits 24..31 of the shifted product */
            "dec  %D[acc]        \n\t"
            : [acc] "+r"(acc), [t1] "=&r"(t1), [t2] "=&r"(t2), [t3] "=&r"(t3)
            : [p] "a"(phi), [w] "a"(w), [z] "r"(zero)
            : "r0", "r1");
    return acc;
#else
    return acc + (((int32_t)phi * w) >> 8); /* >> of a negative value is arithmetic in gcc */
#endif
}

/* The batch: features gathered by the grid pass before their weights are read, as (phi,
 * feature index). Big features (phi >= 256) fill w->ent from the front, small ones (phi < 256)
 * from the back. */
#ifdef __AVR__
/* firmware/qeval/mac_avr.S: acc[j] += sum_k floor(ent[k].phi * (w + 32768) / 256) over the
 * weights w of actions j = 0..G-1 at base + ent[k].f * m + 2 j, n >= 1 (see there). */
typedef void mac_fn(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, uint16_t base, uint8_t m);
mac_fn qeval_mac_big1, qeval_mac_big2, qeval_mac_big3, qeval_mac_big4;
mac_fn qeval_mac_small1, qeval_mac_small2, qeval_mac_small3, qeval_mac_small4;
static mac_fn *const mac_big[4] = {qeval_mac_big1, qeval_mac_big2, qeval_mac_big3, qeval_mac_big4};
static mac_fn *const mac_small[4] = {qeval_mac_small1, qeval_mac_small2, qeval_mac_small3,
                                     qeval_mac_small4};
#endif

#ifndef __AVR__
/* The host's form of the kernels: acc + sum_k floor(phi w / 256), w at base + f m. */
static int32_t dot_host(int32_t acc, const qeval_ent_t *e, uint8_t n, fw_addr_t base, uint8_t m)
{
    for (; n; n--, e++)
        acc = mac_uq16_q15(acc, e->phi, (int16_t)FW_RD16(base + (fw_addr_t)e->f * m));
    return acc;
}
#endif

/* Actions per kernel call: 4 while that leaves 0, 3, 4 or more; 3 for 3, 5 and 6; else 2 / 1. */
static inline uint8_t group_size(uint8_t rem)
{
    return rem >= 7 || rem == 4 ? 4 : rem >= 3 ? 3 : rem;
}

/* Adds floor(phi * w / 256) of every batched feature to every action of every agent and the
 * batch's phi to den, then empties the batch. */
__attribute__((noinline)) static void flush_batch(const qeval_policy_t *p, qeval_work_t *w)
{
    uint8_t nb = w->nbig, ns = w->nsmall, s0 = (uint8_t)(QEVAL_BATCH - ns);
    if (!nb && !ns)
        return;
    uint32_t den = 0;
    for (uint8_t k = 0; k < nb; k++)
        den += w->ent[k].phi;
    for (uint8_t k = s0; k < QEVAL_BATCH; k++)
        den += w->ent[k].phi;
    w->den += den;
    w->nfeat_used = (uint16_t)(w->nfeat_used + nb + ns);
    for (uint8_t i = 0; i < p->nagents; i++) {
        const qeval_agent_t *ag = &p->agent[i];
        int32_t *num = &w->num[ag->first];
        uint8_t m = (uint8_t)(2u * ag->nactions);
        for (uint8_t a = 0, g; a < ag->nactions; a = (uint8_t)(a + g)) {
            g = group_size((uint8_t)(ag->nactions - a));
#ifdef __AVR__
            uint32_t *acc = (uint32_t *)&num[a];
            fw_addr_t base = (fw_addr_t)(ag->w + 2u * a);
            if (nb)
                mac_big[g - 1](acc, w->ent, nb, base, m);
            if (ns)
                mac_small[g - 1](acc, w->ent + s0, ns, base, m);
            /* the kernels summed floor(phi (w + 32768) / 256) = floor(phi w / 256) + 128 phi */
            for (uint8_t j = 0; j < g; j++)
                acc[j] -= den << 7;
#else
            for (uint8_t j = 0; j < g; j++) {
                int32_t s = num[a + j];
                fw_addr_t base = ag->w + 2u * (fw_addr_t)(a + j);
                s = dot_host(s, w->ent, nb, base, m);
                s = dot_host(s, w->ent + s0, ns, base, m);
                num[a + j] = s;
            }
#endif
        }
    }
    w->nbig = 0;
    w->nsmall = 0;
}

/* Per-dimension active cores (w->n, idx, g). */
__attribute__((noinline)) static qeval_status_t eval_cores(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w)
{
    /* Per-dimension active cores first (sum of ncores Gaussians, not their product). */
    for (uint8_t d = 0; d < p->ndims; d++) {
        const qeval_dim_t *dm = &p->dim[d];
        uint8_t n = 0;
        int32_t x = x_fix[d];
        uint8_t nc = dm->ncores;
        fw_addr_t pc = dm->centre, pi = pc + 4u * nc, pd = pi + 4u * nc;
        for (uint8_t k = 0; k < nc; k++, pc += 4, pi += 4, pd += 4) {
            int32_t c = (int32_t)FW_RD32(pc);
            /* |x|, |c| <= 2^30, so x - c fits int32 */
            uint32_t ad = x >= c ? (uint32_t)(x - c) : (uint32_t)(c - x);
            if (ad > FW_RD32(pd))
                continue;
            uint32_t isig = FW_RD32(pi);
            /* ad * isig < 5 * 2^28 + 2^16 (see pol_format.h); the exporter's xshift makes both
             * fit 16 bits for the narrowest cores, which takes the cheap multiply */
            uint32_t z = (ad <= 0xFFFFu && isig <= 0xFFFFu)
                             ? ((uint32_t)(uint16_t)ad * (uint16_t)isig) >> 16
                             : (ad * isig) >> 16;
            uq0_16_t g = gauss_uq16(z);
            if (g == 0 || g < p->gmin)
                continue;
            w->idx[d][n] = k;
            w->g[d][n] = g;
            n++;
        }
        w->n[d] = n;
        if (n == 0) {
            w->den = 0;
            w->nfeat_used = 0;
            return QEVAL_ERR_NOFEATURE;
        }
    }
    return QEVAL_OK;
}

/* How a feature's activation is formed, the same in every pass: the dimensions split into a
 * front part A (the first ndims - nb) and a back part B (the last nb, one or two: two when
 * their active cores make at most QEVAL_BLIST pairs), each a chain of rounded uq0.16 products
 * in dimension order, and phi = pA * pB rounded (phi = pB when A is empty). The grid pass lists
 * B's products once, sorted, and runs A as an odometer: each A product then meets B's list
 * from the largest down and stops at the first feature below gmin. */
static uint8_t b_dims(const qeval_policy_t *p, const qeval_work_t *w)
{
    uint8_t nd = p->ndims;
    return nd >= 2 && w->n[nd - 2] * w->n[nd - 1] <= QEVAL_BLIST ? 2 : 1;
}

/* The sums num and den over the sub-grid of cores lo[d] .. lo[d] + cnt[d] - 1 of each dimension
 * (indices into w->idx / w->g). Features below gmin are skipped: a partial product below gmin
 * cannot grow back (the factors still to come are <= 1), so the chains stop there too; gmin = 0
 * skips only exact zeros. */
__attribute__((noinline)) static void eval_grid(const qeval_policy_t *p, qeval_work_t *w, const uint8_t *lo,
                      const uint8_t *cnt)
{
    for (uint8_t i = 0; i < p->nact_total; i++)
        w->num[i] = 0;
    w->den = 0;
    w->nfeat_used = 0;
    w->nbig = 0;
    w->nsmall = 0;
    uint16_t gmin = p->gmin ? p->gmin : 1;
    uint8_t nd = p->ndims, nbd = b_dims(p, w), na_dims = (uint8_t)(nd - nbd);

    /* B's list: products over the last nbd dimensions, with their feature-index part */
    uint8_t nb = 0;
    {
        uint8_t d1 = (uint8_t)(nd - 1), d0 = nbd == 2 ? (uint8_t)(nd - 2) : d1;
        uint8_t n0 = nbd == 2 ? cnt[d0] : 1;
        for (uint8_t i = 0; i < n0; i++) {
            uint8_t k0 = (uint8_t)(lo[d0] + i);
            uint16_t g0 = nbd == 2 ? w->g[d0][k0] : 0;
            uint16_t f0 = nbd == 2 ? (uint16_t)(w->idx[d0][k0] * p->dim[d0].stride) : 0;
            for (uint8_t j = 0; j < cnt[d1]; j++) {
                uint8_t k1 = (uint8_t)(lo[d1] + j);
                uint16_t pb = nbd == 2 ? mul_uq16(g0, w->g[d1][k1]) : w->g[d1][k1];
                if (pb < gmin)
                    continue;
                /* insertion by size, largest first */
                uint8_t at = nb;
                while (at && w->bl_p[at - 1] < pb) {
                    w->bl_p[at] = w->bl_p[at - 1];
                    w->bl_f[at] = w->bl_f[at - 1];
                    at--;
                }
                w->bl_p[at] = pb;
                w->bl_f[at] = (uint16_t)(f0 + w->idx[d1][k1]);
                nb++;
            }
        }
    }
    if (!nb)
        return;

    /* A's odometer over dimensions 0 .. fa_dims - 1 (none: one pass with pa unused) */
    uint8_t ix[POL_MAX_DIMS];
    uint16_t pp[POL_MAX_DIMS], ff[POL_MAX_DIMS];
    uint8_t d = 0, last = (uint8_t)(na_dims - 1u);
    ix[0] = 0;
    for (;;) {
        uint16_t pa = 0, fa = 0;
        if (na_dims) {
            uint8_t k = ix[d];
            if (k == cnt[d]) {
                if (d == 0)
                    break;
                d--; /* ix[d] already names the next core of the level above */
                continue;
            }
            ix[d] = (uint8_t)(k + 1u);
            uint8_t c = (uint8_t)(lo[d] + k);
            uint16_t g = w->g[d][c];
            uint16_t pr = d ? mul_uq16(pp[d - 1], g) : g;
            if (pr < gmin)
                continue;
            uint16_t f = (uint16_t)((d ? ff[d - 1] : 0) + w->idx[d][c] * p->dim[d].stride);
            if (d < last) {
                pp[d] = pr;
                ff[d] = f;
                d++;
                ix[d] = 0;
                continue;
            }
            pa = pr;
            fa = f;
        }
        /* room for the whole list first; den and the feature count are summed when the batch
         * is flushed */
        if (w->nbig + w->nsmall + nb > QEVAL_BATCH)
            flush_batch(p, w);
        for (uint8_t j = 0; j < nb; j++) {
            uint16_t phi = na_dims ? mul_uq16(pa, w->bl_p[j]) : w->bl_p[j];
            if (phi < gmin)
                break; /* the rest of the list is no larger */
            qeval_ent_t *e = &w->ent[phi >= 256u ? w->nbig++ : QEVAL_BATCH - ++w->nsmall];
            e->phi = phi;
            e->f = (uint16_t)(fa + w->bl_f[j]);
        }
        if (!na_dims)
            break;
    }
    flush_batch(p, w);
}

qeval_status_t qeval_eval(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w)
{
    qeval_status_t st = eval_cores(p, x_fix, w);
    if (st)
        return st;
    static const uint8_t zero_lo[POL_MAX_DIMS] = {0};
    eval_grid(p, w, zero_lo, w->n);
    w->fallback = 0;
    return w->den ? QEVAL_OK : QEVAL_ERR_NOFEATURE;
}

/* Bound of the skipped features' effect on action differences, per agent: over the features of
 * the full active grid outside the kept box (some core outside lo[d] .. lo[d] + cnt[d] - 1), the
 * sum of (phi * spread_f) >> 8 plus 2 (one for the floor of that product, one for the floors of
 * the two terms), spread_f = max_a w - min_a w of feature f (the agent's whole range for a
 * version 1 file). The same phi as eval_grid (the A and B chains, the same gmin skips), from a
 * compact odometer over all dimensions; cold next to the multiply-accumulates. */
__attribute__((noinline)) static void skip_bound(const qeval_policy_t *p,
                                                                  const qeval_work_t *w,
                                                                  const uint8_t *lo,
                                                                  const uint8_t *cnt,
                                                                  uint32_t *bound)
{
    uint16_t gmin = p->gmin ? p->gmin : 1;
    for (uint8_t i = 0; i < p->nagents; i++)
        bound[i] = 0;
    uint8_t last = (uint8_t)(p->ndims - 1u), d = 0, fb = (uint8_t)(p->ndims - b_dims(p, w));
    uint8_t ix[POL_MAX_DIMS], out[POL_MAX_DIMS];
    uint16_t pp[POL_MAX_DIMS], ff[POL_MAX_DIMS];
    ix[0] = 0;
    for (;;) {
        uint8_t k = ix[d];
        if (k == w->n[d]) {
            if (d == 0)
                break;
            d--; /* ix[d] already names the next core of the level above */
            continue;
        }
        ix[d] = (uint8_t)(k + 1u);
        uint16_t g = w->g[d][k];
        /* pp[d]: the chain of A (d < fb) or of B (d >= fb) up to d */
        uint16_t pr = d == 0 || d == fb ? g : mul_uq16(pp[d - 1], g);
        if (pr < gmin)
            continue;
        uint8_t o = (uint8_t)((d ? out[d - 1] : 0) | (k < lo[d] || k >= lo[d] + cnt[d]));
        uint16_t f = (uint16_t)((d ? ff[d - 1] : 0) + w->idx[d][k] * p->dim[d].stride);
        pp[d] = pr;
        if (d < last) {
            ff[d] = f;
            out[d] = o;
            d++;
            ix[d] = 0;
            continue;
        }
        if (!o)
            continue;
        uint16_t phi = fb == 0 ? pr : mul_uq16(pp[fb - 1], pr);
        if (phi < gmin)
            continue;
        for (uint8_t i = 0; i < p->nagents; i++) {
            const qeval_agent_t *ag = &p->agent[i];
            uint16_t sp = ag->spread ? FW_RD16(ag->spread + 2u * f) : ag->wrange;
            bound[i] += (((uint32_t)phi * sp) >> 8) + 2u;
        }
    }
}

/* See qeval.h. The kept cores of a dimension are its active range with the ends below
 * QEVAL_FAST_GTHR trimmed off: a contiguous sub-range, so one grid pass serves both. */
qeval_status_t qeval_eval_fast(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w)
{
    qeval_status_t st = eval_cores(p, x_fix, w);
    if (st)
        return st;
    uint8_t lo[POL_MAX_DIMS] = {0}, cnt[POL_MAX_DIMS] = {0}, trimmed = 0;
    for (uint8_t d = 0; d < p->ndims; d++) {
        uint8_t n = w->n[d], a = 0, b = n;
        const uq0_16_t *g = w->g[d];
        while (a < b && g[a] < QEVAL_FAST_GTHR)
            a++;
        while (b > a && g[b - 1] < QEVAL_FAST_GTHR)
            b--;
        if (a == b) { /* nothing above the threshold: keep the whole dimension */
            a = 0;
            b = n;
        }
        trimmed |= (uint8_t)(a != 0 || b != n);
        lo[d] = a;
        cnt[d] = (uint8_t)(b - a);
    }
    eval_grid(p, w, lo, cnt);
    w->fallback = 0;
    if (!trimmed) /* the kept grid is the whole one: exact */
        return w->den ? QEVAL_OK : QEVAL_ERR_NOFEATURE;
    uint16_t fast_used = w->nfeat_used;
    uint8_t ok = w->den != 0;
    if (ok) {
        uint32_t bound[POL_MAX_AGENTS];
        skip_bound(p, w, lo, cnt, bound);
        for (uint8_t i = 0; ok && i < p->nagents; i++) {
            const qeval_agent_t *ag = &p->agent[i];
            const int32_t *num = &w->num[ag->first];
            uint8_t best = 0;
            for (uint8_t a = 1; a < ag->nactions; a++)
                if (num[a] > num[best])
                    best = a;
            /* the true difference num[best] - num[a] is >= 0 and < 2^32 */
            for (uint8_t a = 0; a < ag->nactions; a++)
                if (a != best && (uint32_t)(num[best] - num[a]) <= bound[i])
                    ok = 0;
        }
    }
    if (ok)
        return QEVAL_OK;
    static const uint8_t zero_lo[POL_MAX_DIMS] = {0};
    eval_grid(p, w, zero_lo, w->n);
    w->nfeat_used = (uint16_t)(w->nfeat_used + fast_used);
    w->fallback = 1;
    return w->den ? QEVAL_OK : QEVAL_ERR_NOFEATURE;
}

void qeval_greedy(const qeval_policy_t *p, const qeval_work_t *w, qeval_result_t *r)
{
    for (uint8_t j = 0; j < POL_MAX_CMD; j++)
        r->cmd[j] = 0;
    for (uint8_t i = 0; i < p->nagents; i++) {
        const qeval_agent_t *ag = &p->agent[i];
        const int32_t *num = &w->num[ag->first];
        uint8_t best = 0;
        for (uint8_t a = 1; a < ag->nactions; a++)
            if (num[a] > num[best])
                best = a;
        r->action[i] = best;
        fw_addr_t v = ag->value + 4u * (fw_addr_t)best * ag->ncomp;
        for (uint8_t j = 0; j < ag->ncomp; j++)
            r->cmd[ag->comp[j]] = (int32_t)FW_RD32(v + 4u * j);
    }
    for (uint8_t i = p->nagents; i < POL_MAX_AGENTS; i++)
        r->action[i] = 0;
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
