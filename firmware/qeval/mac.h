/* Private to firmware/qeval: the inner loops of a decision, where nearly all of its cycles go.
 * One interface, two implementations with the same bits: mac_avr.S on the AVR (assembly,
 * accumulators in registers) and mac_host.c on the host (C); firmware/CMakeLists.txt picks the
 * one of the platform. The 16-bit multiply the other files use inline is here too. */
#ifndef QEVAL_MAC_H
#define QEVAL_MAC_H

#include "fw/qeval.h"

/* Multiply-accumulate for G = 1, 3 or 4 adjacent actions of one agent over n >= 1 listed features:
 *   acc[j] += sum_k floor(ent[k].phi * u / 256) - bias,   u = w ^ 0x8000 = w + 32768 (unsigned),
 * w the int16 weight of action j at base + ent[k].f * m + 2 j (m: bytes per feature, 2 nactions,
 * plus 0x80 for acc[j] = the sum instead of +=; base: the agent's weights plus 2 x its first
 * action). As 128 phi is an integer, the sum is floor(phi w / 256) + 128 phi exactly: with
 * bias = 128 sum(phi) (mac_list in fast.c) it is floor(phi w / 256) summed. The accumulators wrap modulo 2^32; the true sums fit int32
 * (qeval.h). */
typedef void qeval_mac_fn(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base,
                          uint8_t m, uint32_t bias);
qeval_mac_fn qeval_mac_big1, qeval_mac_big3, qeval_mac_big4;

/* Every action of one agent (na & 0x7F of them, weights at w) through the kernels above, in
 * groups of 4 while that leaves 0, 3, 4 or more actions, 3 for 3, 5 and 6, else 1: acc[a] +=
 * the sum for action a (= with bit 7 of na set), bias as above. */
void qeval_mac_agent(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t w, uint8_t na,
                     uint32_t bias);

/* The fast path's bound: acc[i] = sum_k phi (s + 1), s = the byte at hi_i + 2 f (hi_i the
 * address of the first high byte of a uint16 table, s + 1 > entry / 256), for two tables in
 * one pass, or for one when hi1 = 0 (acc[1] is then set to 0, so it must exist). */
void qeval_bound(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t hi0, fw_addr_t hi1);

/* The grid pass's inner loop (grid.c) for one product pa of the front dimensions, with
 * feature-index part fa: over the back list bl (largest phi first, nb >= 1),
 * phi = qeval_mul_uq16(pa, bl[j].phi) until the first phi < gmin; each feature, as
 * (phi, fa + bl[j].f), goes to r->front++ if phi >= split, else to --r->back, its phi into
 * r->den. mac_avr.S relies on this layout. */
typedef struct {
    qeval_ent_t *front, *back; /* the next front entry; the last back entry written */
    uint32_t den;
} qeval_row_t;
void qeval_row(qeval_row_t *r, const qeval_ent_t *bl, uint8_t nb, uint16_t pa, uint16_t fa,
               uint16_t gmin, uint16_t split);

/* The grid pass of a compact policy of four dimensions (fast.c, qeval_eval_fast), where each
 * dimension has a few active cores (w->n, idx, g from qeval_cores): the features qeval_grid(p,
 * w, 0) lists, with the same phi (its chains of rounded products: pA = g0 g1, pB = g2 g3, phi =
 * pA pB, a product below gmin skipped; a rounded uq0.16 product is never above either factor,
 * so this skips what qeval_grid skips) and the same den, in another order and without its
 * sorted list and odometer: the cores of each dimension as (g, idx * stride) at w->bl + 8 d,
 * the products of dimensions 0-1 at w->bl + 32 and of 2-3 at w->bl + 48, then every pair of
 * the two into w->ent, front if phi >= split, else back. split 0 puts every feature in front:
 * the fast path then sums every feature into every action, exactly, with no bound and no
 * second stage (fast.c picks it for agents of few actions, where the bound costs more than it
 * saves). nfeat_used is zeroed, den, nfront and nback set; num is left alone (the first stage
 * sets it). Returns 0; or 1, having listed nothing, for another shape: a dimension with more
 * than 7 cores (qeval_cores leaves none with 0, which the AVR code relies on), more than 16
 * products of a pair, more than QEVAL_BATCH features (then qeval_grid lists them). dim: the
 * policy's dim[4] (the strides). mac_avr.S relies on qeval_work_t's and qeval_dim_t's layout
 * (checked below). About 50 cycles per product on the AVR. */
uint8_t qeval_compact_list(qeval_work_t *w, const qeval_dim_t *dim, uint16_t gmin,
                           uint16_t split);

/* qeval_fix_from_f32 for every dimension: x_fix[d] from bits[d] with p->dim[d].xshift, d <
 * p->ndims. Returns 0; or 1 at the first NaN or infinity (its x_fix[d] = 0, later ones
 * untouched). mac_avr.S: about 95 cycles a dimension (the C function's bits). */
uint8_t qeval_fix_all(const qeval_policy_t *p, const uint32_t *bits, int32_t *x_fix);

/* The active cores of every dimension (qeval_cores' work): per dimension d, for each core k
 * looked at, ad = |x - c_k|; ad > dlim_k: outside; else g = gauss_uq16((ad isig_k modulo 2^32)
 * >> 16) (gauss.h), kept as (k, g) in w->idx[d], w->g[d] unless g == 0 or g < p->gmin; w->n[d]
 * their count. A Gaussian policy looks at every core with x = x_fix[d]. A compact one
 * (pol_format.h) holds x to [c_0, c_{n-1}], starts at k = floor((x - c_0) ih / 2^24) - kback
 * (0 at least; the product modulo 2^32), stops at the first core outside and above x, and
 * subtracts goff_k from g (uint16). Returns 0; or 1 at the first dimension with no core (its
 * w->n[d] = 0, later dimensions untouched). tab: the address of gauss.h's table (the AVR code
 * reads it; the host's has its own). On the AVR about 55 cycles a core looked at, 120 more a
 * core inside, 160 a dimension. mac_avr.S relies on qeval_policy_t's layout (below). */
uint8_t qeval_active_cores(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w,
                           fw_addr_t tab);

#ifdef __AVR__
#include <stddef.h>
/* mac_avr.S's qeval_compact_list reads these fields at fixed offsets */
_Static_assert(offsetof(qeval_work_t, nfront) == 1020 && offsetof(qeval_work_t, nback) == 1021 &&
                   offsetof(qeval_work_t, bl) == 1022 && offsetof(qeval_work_t, n) == 1278 &&
                   offsetof(qeval_work_t, idx) == 1282 && offsetof(qeval_work_t, g) == 1346 &&
                   offsetof(qeval_work_t, num) == 1474 && offsetof(qeval_work_t, den) == 1730 &&
                   offsetof(qeval_work_t, nfeat_used) == 1734 && QEVAL_BATCH == 255 &&
                   QEVAL_BLIST == 64,
               "qeval_work_t as mac_avr.S has it");
_Static_assert(sizeof(qeval_dim_t) == 6 && offsetof(qeval_dim_t, stride) == 2 &&
                   offsetof(qeval_dim_t, ncores) == 0 && offsetof(qeval_dim_t, centre) == 4,
               "qeval_dim_t as mac_avr.S has it");
_Static_assert(offsetof(qeval_policy_t, ndims) == 10 && offsetof(qeval_policy_t, gmin) == 16 &&
                   offsetof(qeval_policy_t, dim) == 26 && offsetof(qeval_policy_t, kind) == 114 &&
                   offsetof(qeval_policy_t, kback) == 115 && POL_MAX_KBACK < 0x80,
               "qeval_policy_t as mac_avr.S has it");
#endif

/* The high 16 bits of the uint16 product a * b, rounded (round = 1: + 2^15 first) or not; round
 * is a constant at every call. On the AVR four hardware multiplies (gcc would call a 32-bit
 * multiply): bits 0..7 of the product never carry (the cross products start at bit 8), and its
 * bit 15, kept or masked off, is the rounding. The same bits as the C line. */
static inline uint16_t qeval_mul16_hi(uint16_t a, uint16_t b, uint8_t round)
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
static inline uint16_t qeval_mul_uq16(uint16_t a, uint16_t b) { return qeval_mul16_hi(a, b, 1); }

/* qeval_row in C (a_empty = 0: mac_host.c), and the row when the front part has no dimensions
 * (a_empty = 1: phi is the back product itself; grid.c, on every platform). */
static inline void qeval_row_c(qeval_row_t *r, const qeval_ent_t *bl, uint8_t nb, uint16_t pa,
                               uint16_t fa, uint16_t gmin, uint16_t split, uint8_t a_empty)
{
    for (uint8_t j = 0; j < nb; j++) {
        uint16_t phi = a_empty ? bl[j].phi : qeval_mul_uq16(pa, bl[j].phi);
        if (phi < gmin)
            break; /* the rest of the list is no larger */
        r->den += phi;
        qeval_ent_t *e = phi >= split ? r->front++ : --r->back;
        e->phi = phi;
        e->f = (uint16_t)(fa + bl[j].f);
    }
}

#endif
