/* The inner loops of mac.h in C, for the host: the same sums as mac_avr.S, bit for bit. */
#include "mac.h"

static void mac_big(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m,
                    uint8_t g)
{
    for (uint8_t j = 0; j < g; j++) {
        uint32_t s = acc[j];
        for (uint8_t k = 0; k < n; k++) {
            uint16_t u = (uint16_t)(FW_RD16(base + (fw_addr_t)ent[k].f * m + 2u * j) ^ 0x8000u);
            s += ((uint32_t)ent[k].phi * u) >> 8; /* < 2^24: no carry out of a term */
        }
        acc[j] = s;
    }
}

void qeval_mac_big1(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m)
{
    mac_big(acc, ent, n, base, m, 1);
}

void qeval_mac_big2(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m)
{
    mac_big(acc, ent, n, base, m, 2);
}

void qeval_mac_big3(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m)
{
    mac_big(acc, ent, n, base, m, 3);
}

void qeval_mac_big4(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t base, uint8_t m)
{
    mac_big(acc, ent, n, base, m, 4);
}

void qeval_bound(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t hi, uint8_t m)
{
    for (uint8_t k = 0; k < n; k++)
        *acc += (uint32_t)ent[k].phi * (FW_RD8(hi + (fw_addr_t)m * ent[k].f) + 1u);
}

void qeval_bound2(uint32_t *acc, const qeval_ent_t *ent, uint8_t n, fw_addr_t hi0, fw_addr_t hi1)
{
    qeval_bound(&acc[0], ent, n, hi0, 2);
    qeval_bound(&acc[1], ent, n, hi1, 2);
}

void qeval_row(qeval_row_t *r, const qeval_ent_t *bl, uint8_t nb, uint16_t pa, uint16_t fa,
               uint16_t gmin, uint16_t split)
{
    qeval_row_c(r, bl, nb, pa, fa, gmin, split, 0);
}
