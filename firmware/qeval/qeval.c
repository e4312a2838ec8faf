#include "fw/qeval.h"

#include <string.h>

#ifdef __AVR__
/* The firmware is built with -Os to fit the flash; the decision path is worth -O2, except its
 * control code around the assembly loops (QEVAL_COLD), where size wins. */
#pragma GCC optimize("O2")
#define QEVAL_COLD __attribute__((optimize("Os")))
#else
#define QEVAL_COLD
#endif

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

QEVAL_COLD uint32_t qeval_signature(const qeval_policy_t *p)
{
    /* the dimension tables end where the first agent's table begins */
    fw_addr_t a = p->base + POL_OFF_DRIVE;
    return crc_mem(a, p->agent[0].value - POL_AGENT_HEAD_BYTES - a);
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

/* The high 16 bits of the uint16 product a * b, rounded (round = 1: + 2^15 first) or not; round
 * is a constant at every call. On the AVR four hardware multiplies (gcc would call a 32-bit
 * multiply): bits 0..7 of the product never carry (the cross products start at bit 8), and its
 * bit 15, kept or masked off, is the rounding. The same bits as the C line. */
static inline uint16_t mul16_hi(uint16_t a, uint16_t b, uint8_t round)
{
#ifdef __AVR__
    uint16_t r;
    uint8_t t, zero = 0, mask = round ? 0x80u : 0;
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
            "and  %[t], %[m]    \n\t"
            "lsl  %[t]          \n\t"
            "adc  %A[r], %[z]   \n\t"
            "adc  %B[r], %[z]   \n\t"
            "clr  r1            \n\t"
            : [r] "=&r"(r), [t] "=&r"(t)
            : [a] "r"(a), [b] "r"(b), [z] "r"(zero), [m] "r"(mask)
            : "r0");
    return r;
#else
    return (uint16_t)(((uint32_t)a * b + (round ? 32768ul : 0)) >> 16);
#endif
}

/* uq0.16 times uq0.16 with rounding: a * b + 2^15 < 2^32. */
static inline uint16_t mul_uq16(uint16_t a, uint16_t b) { return mul16_hi(a, b, 1); }

#ifndef __AVR__
/* acc + ((phi * w) >> 8): the uint16 x int16 product is exact in 32 bits (|.| < 2^31) and the
 * shift is a floor division by 256. The host's form of the sums; on the AVR the kernels of
 * mac_avr.S give the same bits. */
static inline int32_t mac_uq16_q15(int32_t acc, uint16_t phi, int16_t w)
{
    return acc + (((int32_t)phi * w) >> 8); /* >> of a negative value is arithmetic in gcc */
}
#endif

/* The feature list: (phi, feature index) entries gathered by the grid pass before their
 * weights are read. "Front" features (phi >= the pass's split) fill w->ent from the front, the
 * others from the back: the fast path splits at QEVAL_FAST_PHI0, the streaming pass
 * (qeval_eval) puts everything in front. */
#ifdef __AVR__
/* firmware/qeval/mac_avr.S: acc[j] += sum_k floor(ent[k].phi * (w + 32768) / 256) over the
 * weights w of actions j = 0..G-1 at base + ent[k].f * m + 2 j, n >= 1 (see there). */
typedef void mac_fn(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, uint16_t base, uint8_t m);
mac_fn qeval_mac_big1, qeval_mac_big2, qeval_mac_big3, qeval_mac_big4;
mac_fn qeval_bound;
void qeval_bound2(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, uint16_t hi0, uint16_t hi1);
static mac_fn *const mac_big[4] = {qeval_mac_big1, qeval_mac_big2, qeval_mac_big3, qeval_mac_big4};
#endif

/* num[a + j] += sum_k floor(phi_k w_j / 256) for the g <= 4 actions a .. a + g - 1 of agent ag
 * over n >= 1 entries whose phi sum to phisum. */
static void mac_list(const qeval_agent_t *ag, int32_t *num, uint8_t a, uint8_t g,
                     const qeval_ent_t *e, uint8_t n, uint32_t phisum)
{
    uint8_t m = (uint8_t)(2u * ag->nactions);
    fw_addr_t base = ag->w + 2u * (fw_addr_t)a;
#ifdef __AVR__
    mac_big[g - 1]((uint32_t *)&num[a], e, n, base, m);
    /* the kernels summed floor(phi (w + 32768) / 256) = floor(phi w / 256) + 128 phi */
    for (uint8_t j = 0; j < g; j++)
        num[a + j] = (int32_t)((uint32_t)num[a + j] - (phisum << 7));
#else
    (void)phisum;
    for (uint8_t j = 0; j < g; j++, base += 2u) {
        int32_t s = num[a + j];
        for (uint8_t k = 0; k < n; k++)
            s = mac_uq16_q15(s, e[k].phi, (int16_t)FW_RD16(base + (fw_addr_t)e[k].f * m));
        num[a + j] = s;
    }
#endif
}

/* Actions per kernel call: 4 while that leaves 0, 3, 4 or more; 3 for 3, 5 and 6; else 2 / 1. */
static inline uint8_t group_size(uint8_t rem)
{
    return rem >= 7 || rem == 4 ? 4 : rem >= 3 ? 3 : rem;
}

/* Sum of the entries' phi. */
static uint32_t phi_sum(const qeval_ent_t *e, uint8_t n)
{
    uint32_t s = 0;
    for (; n; n--, e++)
        s += e->phi;
    return s;
}

/* All actions of all agents over n entries. */
QEVAL_COLD static void mac_all(const qeval_policy_t *p, qeval_work_t *w, const qeval_ent_t *e,
                               uint8_t n)
{
    if (!n)
        return;
    uint32_t ps = phi_sum(e, n);
    for (uint8_t i = 0; i < p->nagents; i++) {
        const qeval_agent_t *ag = &p->agent[i];
        for (uint8_t a = 0, g; a < ag->nactions; a = (uint8_t)(a + g)) {
            g = group_size((uint8_t)(ag->nactions - a));
            mac_list(ag, &w->num[ag->first], a, g, e, n, ps);
        }
    }
    w->nfeat_used = (uint16_t)(w->nfeat_used + n);
}

/* The streaming pass's flush: every listed feature (the streaming pass lists all of them in
 * front) into every action, then an empty list. */
__attribute__((noinline)) static void flush_batch(const qeval_policy_t *p, qeval_work_t *w)
{
    mac_all(p, w, w->ent, w->nfront);
    w->nfront = 0;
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
                             ? mul16_hi((uint16_t)ad, (uint16_t)isig, 0)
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

/* The grid pass's inner loop over B's list for one A product (pa, fa): features in order until
 * the first below gmin, to the front (phi >= split) or the back of the list, phi into den.
 * On the AVR firmware/qeval/mac_avr.S has it (qeval_row); a_empty: A has no dimensions, phi is
 * B's product itself. */
typedef struct {
    qeval_ent_t *front, *back; /* the next front entry; the last back entry written */
    uint32_t den;
} qeval_row_t;
#ifdef __AVR__
void qeval_row(qeval_row_t *r, const qeval_ent_t *bl, uint8_t nb, uint16_t pa, uint16_t fa,
               uint16_t gmin, uint16_t split);
#endif
static void row_c(qeval_row_t *r, const qeval_ent_t *bl, uint8_t nb, uint16_t pa, uint16_t fa,
                  uint16_t gmin, uint16_t split, uint8_t a_empty)
{
    for (uint8_t j = 0; j < nb; j++) {
        uint16_t phi = a_empty ? bl[j].phi : mul_uq16(pa, bl[j].phi);
        if (phi < gmin)
            break; /* the rest of the list is no larger */
        r->den += phi;
        qeval_ent_t *e = phi >= split ? r->front++ : --r->back;
        e->phi = phi;
        e->f = (uint16_t)(fa + bl[j].f);
    }
}

/* Lists every feature of the active grid with phi >= gmin (gmin = 0 skips only exact zeros; a
 * partial product below gmin cannot grow back, so the chains stop there too) and sums den.
 * stream = 1 (qeval_eval): everything in front, the list is flushed into num whenever it could
 * overflow. stream = 0 (the fast path): front = phi >= QEVAL_FAST_PHI0 and nothing is flushed;
 * returns 1 if the list would overflow (then it is incomplete), else 0. */
__attribute__((noinline)) static uint8_t eval_grid(const qeval_policy_t *p, qeval_work_t *w,
                                                   uint8_t stream)
{
    for (uint8_t i = 0; i < p->nact_total; i++)
        w->num[i] = 0;
    w->den = 0;
    w->nfeat_used = 0;
    w->nfront = 0;
    w->nback = 0;
    uint16_t gmin = p->gmin ? p->gmin : 1, split = stream ? 0 : QEVAL_FAST_PHI0;
    uint8_t nd = p->ndims, nbd = b_dims(p, w), na_dims = (uint8_t)(nd - nbd);

    /* B's list: products over the last nbd dimensions, with their feature-index part */
    uint8_t nb = 0;
    {
        uint8_t d1 = (uint8_t)(nd - 1), d0 = nbd == 2 ? (uint8_t)(nd - 2) : d1;
        uint8_t n0 = nbd == 2 ? w->n[d0] : 1;
        for (uint8_t i = 0; i < n0; i++) {
            uint16_t g0 = nbd == 2 ? w->g[d0][i] : 0;
            uint16_t f0 = nbd == 2 ? (uint16_t)(w->idx[d0][i] * p->dim[d0].stride) : 0;
            for (uint8_t j = 0; j < w->n[d1]; j++) {
                uint16_t pb = nbd == 2 ? mul_uq16(g0, w->g[d1][j]) : w->g[d1][j];
                if (pb < gmin)
                    continue;
                /* insertion by size, largest first */
                uint8_t at = nb;
                while (at && w->bl[at - 1].phi < pb) {
                    w->bl[at] = w->bl[at - 1];
                    at--;
                }
                w->bl[at].phi = pb;
                w->bl[at].f = (uint16_t)(f0 + w->idx[d1][j]);
                nb++;
            }
        }
    }
    if (!nb)
        return 0;

    /* A's odometer over dimensions 0 .. na_dims - 1 (none: one pass with pa unused) */
    uint8_t ix[POL_MAX_DIMS];
    uint16_t pp[POL_MAX_DIMS], ff[POL_MAX_DIMS];
    uint8_t d = 0, last = (uint8_t)(na_dims - 1u), overflow = 0;
    qeval_row_t row = {w->ent, w->ent + QEVAL_BATCH, 0};
    ix[0] = 0;
    for (;;) {
        uint16_t pa = 0, fa = 0;
        if (na_dims) {
            uint8_t k = ix[d];
            if (k == w->n[d]) {
                if (d == 0)
                    break;
                d--; /* ix[d] already names the next core of the level above */
                continue;
            }
            ix[d] = (uint8_t)(k + 1u);
            uint16_t g = w->g[d][k];
            uint16_t pr = d ? mul_uq16(pp[d - 1], g) : g;
            if (pr < gmin)
                continue;
            uint16_t f = (uint16_t)((d ? ff[d - 1] : 0) + w->idx[d][k] * p->dim[d].stride);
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
        if (row.back - row.front < nb) { /* room for the whole list first */
            if (!stream) {
                overflow = 1;
                break;
            }
            w->nfront = (uint8_t)(row.front - w->ent);
            flush_batch(p, w);
            row.front = w->ent;
            row.back = w->ent + QEVAL_BATCH;
        }
#ifdef __AVR__
        if (na_dims)
            qeval_row(&row, w->bl, nb, pa, fa, gmin, split);
        else
#endif
            row_c(&row, w->bl, nb, pa, fa, gmin, split, na_dims == 0);
        if (!na_dims)
            break;
    }
    w->nfront = (uint8_t)(row.front - w->ent);
    w->nback = (uint8_t)(w->ent + QEVAL_BATCH - row.back);
    w->den += row.den;
    if (stream)
        flush_batch(p, w);
    return overflow;
}

qeval_status_t qeval_eval(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w)
{
    qeval_status_t st = eval_cores(p, x_fix, w);
    if (st)
        return st;
    eval_grid(p, w, 1);
    w->fallback = 0;
    return w->den ? QEVAL_OK : QEVAL_ERR_NOFEATURE;
}

/* See qeval.h. Stage 1: the front features (phi >= QEVAL_FAST_PHI0) into every action. Bound:
 * per agent, B = sum over the back features of phi (s_f + 1) + 2 per feature, s_f = the high
 * byte of spread_f (so s_f + 1 > spread_f / 256): B exceeds what the back features can change
 * in num[a] - num[b] (each floor term errs by < 1). Stage 2, only for the actions still within
 * B of their agent's best: the back features. */
QEVAL_COLD qeval_status_t qeval_eval_fast(const qeval_policy_t *p, const int32_t *x_fix,
                                           qeval_work_t *w)
{
    qeval_status_t st = eval_cores(p, x_fix, w);
    if (st)
        return st;
    w->fallback = 0;
    if (eval_grid(p, w, 0)) { /* too many features to list: the streaming pass */
        eval_grid(p, w, 1);
        w->fallback = 1;
        return w->den ? QEVAL_OK : QEVAL_ERR_NOFEATURE;
    }
    if (!w->den)
        return QEVAL_ERR_NOFEATURE;
    uint8_t nf = w->nfront, nr = w->nback;
    const qeval_ent_t *rest = w->ent + QEVAL_BATCH - nr;
    mac_all(p, w, w->ent, nf);
    if (!nr)
        return QEVAL_OK; /* every feature is in: exact */
    uint32_t rest_phi = w->den - phi_sum(w->ent, nf);
    /* per agent, sum over the back features of phi (s_f + 1) */
    uint32_t bnd[POL_MAX_AGENTS] = {0};
#ifdef __AVR__
    if (p->nagents == 2 && p->agent[0].spread && p->agent[1].spread)
        qeval_bound2(bnd, rest, nr, (uint16_t)(p->agent[0].spread + 1u),
                     (uint16_t)(p->agent[1].spread + 1u));
    else
        for (uint8_t i = 0; i < p->nagents; i++)
            if (p->agent[i].spread)
                qeval_bound(&bnd[i], rest, nr, (uint16_t)(p->agent[i].spread + 1u), 2);
#else
    for (uint8_t i = 0; i < p->nagents; i++)
        for (uint8_t k = 0; p->agent[i].spread && k < nr; k++)
            bnd[i] += (uint32_t)rest[k].phi *
                      (FW_RD8(p->agent[i].spread + 2u * rest[k].f + 1u) + 1u);
#endif
    for (uint8_t i = 0; i < p->nagents; i++) {
        const qeval_agent_t *ag = &p->agent[i];
        int32_t *num = &w->num[ag->first];
        uint8_t na = ag->nactions, best = 0, alive = 0;
        for (uint8_t a = 1; a < na; a++)
            if (num[a] > num[best])
                best = a;
        /* version 1 file: the agent's whole range for every feature */
        uint32_t b = ag->spread ? bnd[i] : ((rest_phi >> 8) + 1u) * ag->wrange;
        b += 2u * nr;
        _Static_assert((uint64_t)QEVAL_BATCH * QEVAL_FAST_PHI0 * 256u + 2u * QEVAL_BATCH < 0xFFFFFFFFull,
                       "the bound of the back features must fit 32 bits");
        /* actions whose partial sum is more than B below the best can't be the greedy one:
         * num[best] - num[a] >= 0 is exact in uint32 */
        uint16_t keep = 0;
        for (uint8_t a = 0; a < na; a++)
            if ((uint32_t)(num[best] - num[a]) <= b) {
                keep |= (uint16_t)(1u << a);
                alive++;
            }
        if (alive == 1)
            continue; /* certified: best is the greedy action */
        w->fallback = 1;
        for (uint8_t a = 0; a < na;) {
            if (!(keep >> a & 1u)) {
                num[a] = INT32_MIN; /* out of the running */
                a++;
                continue;
            }
            uint8_t g = 1;
            while (g < 4 && a + g < na && (keep >> (a + g) & 1u))
                g++;
            mac_list(ag, num, a, g, rest, nr, rest_phi);
            a = (uint8_t)(a + g);
        }
    }
    if (w->fallback)
        w->nfeat_used = (uint16_t)(w->nfeat_used + nr);
    return QEVAL_OK;
}

QEVAL_COLD void qeval_greedy(const qeval_policy_t *p, const qeval_work_t *w, qeval_result_t *r)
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
