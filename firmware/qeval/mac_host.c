/* The inner loops of mac.h in C, for the host: the same sums as mac_avr.S, bit for bit. */
#include "mac.h"

#include "gauss.h"

static void mac_big(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m,
                    uint32_t bias, uint8_t g)
{
    uint8_t set = m & 0x80u;
    m &= 0x7Fu;
    for (uint8_t j = 0; j < g; j++) {
        uint32_t s = (set ? 0u : acc[j]) - bias;
        for (uint8_t k = 0; k < n; k++) {
            uint16_t u = (uint16_t)(FW_RD16(base + (fw_addr_t)ent[k].f * m + 2u * j) ^ 0x8000u);
            s += ((uint32_t)ent[k].phi * u) >> 8; /* < 2^24: no carry out of a term */
        }
        acc[j] = s;
    }
}

void qeval_mac_big1(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m,
                    uint32_t bias)
{
    mac_big(acc, ent, n, base, m, bias, 1);
}

void qeval_mac_big3(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m,
                    uint32_t bias)
{
    mac_big(acc, ent, n, base, m, bias, 3);
}

void qeval_mac_big4(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m,
                    uint32_t bias)
{
    mac_big(acc, ent, n, base, m, bias, 4);
}

void qeval_mac_agent(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t w, uint8_t na,
                     uint32_t bias)
{
    uint8_t m = (uint8_t)(2u * (na & 0x7Fu) | (na & 0x80u));
    na &= 0x7Fu;
    for (uint8_t a = 0, g; a < na; a = (uint8_t)(a + g)) {
        uint8_t rem = (uint8_t)(na - a);
        g = rem >= 7 || rem == 4 ? 4 : rem >= 3 ? 3 : 1;
        mac_big(acc + a, ent, n, w + 2u * (fw_addr_t)a, m, bias, g);
    }
}

static uint32_t bound1(const qeval_ent_t *ent, uint8_t n, fw_addr_t hi)
{
    uint32_t acc = 0;
    for (uint8_t k = 0; k < n; k++)
        acc += (uint32_t)ent[k].phi * (FW_RD8(hi + 2u * (fw_addr_t)ent[k].f) + 1u);
    return acc;
}

void qeval_bound(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t hi0, fw_addr_t hi1)
{
    acc[0] = bound1(ent, n, hi0);
    acc[1] = hi1 ? bound1(ent, n, hi1) : 0;
}

void qeval_row(qeval_row_t *r, const qeval_ent_t *bl, uint8_t nb, uint16_t pa, uint16_t fa,
               uint16_t gmin, uint16_t split)
{
    qeval_row_c(r, bl, nb, pa, fa, gmin, split, 0);
}

/* Every pair of x[0 .. nx) and y[0 .. ny) into r (qeval_row's placement, nothing stops early). */
static void cross(qeval_row_t *r, const qeval_ent_t *x, uint8_t nx, const qeval_ent_t *y,
                  uint8_t ny, uint16_t gmin, uint16_t split)
{
    for (uint8_t i = 0; i < nx; i++)
        for (uint8_t j = 0; j < ny; j++) {
            uint16_t phi = qeval_mul_uq16(x[i].phi, y[j].phi);
            if (phi < gmin)
                continue;
            r->den += phi;
            qeval_ent_t *e = phi >= split ? r->front++ : --r->back;
            e->phi = phi;
            e->f = (uint16_t)(x[i].f + y[j].f);
        }
}

uint8_t qeval_compact_list(qeval_work_t *w, const qeval_dim_t *dim, uint16_t gmin, uint16_t split)
{
    for (uint8_t d = 0; d < 4; d++)
        if (w->n[d] > 7)
            return 1;
    if (w->n[0] * w->n[1] > 16 || w->n[2] * w->n[3] > 16)
        return 1;
    for (uint8_t d = 0; d < 4; d++)
        for (uint8_t i = 0; i < w->n[d]; i++) {
            w->bl[8 * d + i].phi = w->g[d][i];
            w->bl[8 * d + i].f = (uint16_t)(w->idx[d][i] * dim[d].stride);
        }
    qeval_row_t ra = {w->bl + 32, w->bl + 48, 0}, rb = {w->bl + 48, w->bl + 64, 0};
    cross(&ra, w->bl, w->n[0], w->bl + 8, w->n[1], gmin, 0);
    cross(&rb, w->bl + 16, w->n[2], w->bl + 24, w->n[3], gmin, 0);
    uint8_t na = (uint8_t)(ra.front - (w->bl + 32)), nb = (uint8_t)(rb.front - (w->bl + 48));
    if (na * nb > QEVAL_BATCH)
        return 1;
    qeval_row_t r = {w->ent, w->ent + QEVAL_BATCH, 0};
    cross(&r, w->bl + 32, na, w->bl + 48, nb, gmin, split);
    w->den = r.den;
    w->nfeat_used = 0;
    w->nfront = (uint8_t)(r.front - w->ent);
    w->nback = (uint8_t)(w->ent + QEVAL_BATCH - r.back);
    return 0;
}

uint8_t qeval_active_cores(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w,
                           fw_addr_t tab)
{
    (void)tab;
    uint8_t compact = p->kind == POL_KIND_COMPACT;
    for (uint8_t d = 0; d < p->ndims; d++) {
        const qeval_dim_t *dm = &p->dim[d];
        uint8_t nc = dm->ncores, n = 0, k = 0;
        fw_addr_t pc = dm->centre, o4 = 4u * (fw_addr_t)nc;
        int32_t x = x_fix[d];
        if (compact) {
            int32_t c0 = (int32_t)FW_RD32(pc), c1 = (int32_t)FW_RD32(pc + o4 - 4u);
            x = x < c0 ? c0 : x > c1 ? c1 : x;
            uint8_t e = (uint8_t)(((uint32_t)(x - c0) * FW_RD16(pc - 2u)) >> 24);
            k = e > p->kback ? (uint8_t)(e - p->kback) : 0;
        }
        for (pc += 4u * k; k < nc; k++, pc += 4) {
            int32_t c = (int32_t)FW_RD32(pc);
            /* |x|, |c| <= 2^30, so x - c fits int32 */
            uint32_t ad = x >= c ? (uint32_t)(x - c) : (uint32_t)(c - x);
            if (ad > FW_RD32(pc + 2u * o4)) {
                if (compact && c > x)
                    break; /* every further core is past the support too */
                continue;
            }
            uint16_t g = gauss_uq16((uint32_t)(ad * FW_RD32(pc + o4)) >> 16);
            if (compact)
                g = (uint16_t)(g - FW_RD16(pc + 3u * o4));
            if (g == 0 || g < p->gmin)
                continue;
            w->idx[d][n] = k;
            w->g[d][n] = g;
            n++;
        }
        w->n[d] = n;
        if (n == 0)
            return 1;
    }
    return 0;
}

uint8_t qeval_fix_all(const qeval_policy_t *p, const uint32_t *bits, int32_t *x_fix)
{
    for (uint8_t d = 0; d < p->ndims; d++)
        if (qeval_fix_from_f32(bits[d], p->dim[d].xshift, &x_fix[d]))
            return 1;
    return 0;
}
