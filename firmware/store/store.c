#include "fw/store.h"

#include <string.h>

#include "fw/crc.h"
#include "fw/proto.h" /* proto_put_u32: the header is little-endian like the frames */

uint32_t store_capacity(void)
{
    return hal_slot_bytes() - HAL_FLASH_PAGE_BYTES;
}

const qeval_policy_t *store_policy(const store_t *s)
{
    return s->live >= 0 ? &s->pol : 0;
}

/* A slot's header, if it is whole and its policy opens; returns its sequence number. */
static int slot_check(uint8_t slot, uint32_t *seq, qeval_policy_t *pol)
{
    fw_addr_t a = hal_slot_addr(slot);
    uint8_t h[STORE_HEADER_BYTES];
    for (uint8_t i = 0; i < STORE_HEADER_BYTES; i++)
        h[i] = FW_RD8(a + i);
    uint32_t len = proto_get_u32(h + 8);
    if (proto_get_u32(h) != STORE_SLOT_MAGIC ||
        crc32_update(CRC32_INIT, h, 16) != proto_get_u32(h + 16))
        return 0;
    if (len == 0 || len > store_capacity())
        return 0;
    /* the policy's own CRC-32 (header bytes 12..15), checked by qeval_open, covers its bytes */
    if (qeval_open(pol, a + HAL_FLASH_PAGE_BYTES, len) != QEVAL_OK || pol->total != len)
        return 0;
    *seq = proto_get_u32(h + 4);
    return 1;
}

store_status_t store_init(store_t *s)
{
    memset(s, 0, sizeof *s);
    s->live = -1;
    uint32_t seq[2];
    int ok[2];
    for (uint8_t k = 0; k < 2; k++)
        ok[k] = slot_check(k, &seq[k], &s->pol);
    int8_t best = -1;
    if (ok[0] && ok[1])
        best = (int32_t)(seq[1] - seq[0]) > 0 ? 1 : 0; /* serial-number order survives wrap */
    else if (ok[0])
        best = 0;
    else if (ok[1])
        best = 1;
    if (best < 0) {
        memset(&s->pol, 0, sizeof s->pol);
        return STORE_ERR_NONE;
    }
    slot_check((uint8_t)best, &s->seq, &s->pol);
    s->live = best;
    return STORE_OK;
}

void store_abort(store_t *s)
{
    s->up_active = 0;
    s->up_got = 0;
    s->up_fill = 0;
}

store_status_t store_begin(store_t *s, uint32_t len, uint32_t crc)
{
    store_abort(s);
    if (len == 0 || len > store_capacity())
        return STORE_ERR_SIZE;
    s->up_slot = s->live == 0 ? 1 : 0;
    memset(s->page, 0xFF, sizeof s->page);
    if (hal_flash_write_page(s->up_slot, 0, s->page) != HAL_OK)
        return STORE_ERR_FLASH;
    s->up_active = 1;
    s->up_len = len;
    s->up_crc = crc;
    s->up_run_crc = CRC32_INIT;
    s->up_page = 1;
    return STORE_OK;
}

static store_status_t flush_page(store_t *s)
{
    if (s->up_fill < HAL_FLASH_PAGE_BYTES)
        memset(s->page + s->up_fill, 0xFF, HAL_FLASH_PAGE_BYTES - s->up_fill);
    if (hal_flash_write_page(s->up_slot, s->up_page, s->page) != HAL_OK) {
        store_abort(s);
        return STORE_ERR_FLASH;
    }
    s->up_page++;
    s->up_fill = 0;
    return STORE_OK;
}

store_status_t store_chunk(store_t *s, uint32_t off, const uint8_t *data, uint16_t n)
{
    if (!s->up_active)
        return STORE_ERR_STATE;
    if (off != s->up_got || n > s->up_len - s->up_got)
        return STORE_ERR_OFFSET;
    s->up_run_crc = crc32_update(s->up_run_crc, data, n);
    while (n) {
        uint16_t k = (uint16_t)(HAL_FLASH_PAGE_BYTES - s->up_fill);
        if (k > n)
            k = n;
        memcpy(s->page + s->up_fill, data, k);
        s->up_fill = (uint16_t)(s->up_fill + k);
        s->up_got += k;
        data += k;
        n = (uint16_t)(n - k);
        if (s->up_fill == HAL_FLASH_PAGE_BYTES) {
            store_status_t st = flush_page(s);
            if (st)
                return st;
        }
    }
    return STORE_OK;
}

store_status_t store_commit(store_t *s)
{
    if (!s->up_active)
        return STORE_ERR_STATE;
    if (s->up_got != s->up_len) {
        store_abort(s);
        return STORE_ERR_OFFSET;
    }
    if (s->up_run_crc != s->up_crc) {
        store_abort(s);
        return STORE_ERR_CRC;
    }
    if (s->up_fill) {
        store_status_t st = flush_page(s);
        if (st)
            return st;
    }
    uint8_t slot = s->up_slot;
    store_abort(s);
    /* The flash, not the RAM copy, is what the robot will evaluate: check it as written. */
    qeval_policy_t pol;
    int8_t q = qeval_open(&pol, hal_slot_addr(slot) + HAL_FLASH_PAGE_BYTES, s->up_len);
    if (q < QEVAL_ERR_FORMAT) /* CRC -2 -> -27, LIMIT -3 -> -28 */
        return (store_status_t)(q + STORE_ERR_FORMAT);
    if (q || pol.total != s->up_len)
        return STORE_ERR_FORMAT;
    uint32_t seq = s->live >= 0 ? s->seq + 1u : 1u;
    memset(s->page, 0xFF, sizeof s->page);
    proto_put_u32(s->page, STORE_SLOT_MAGIC);
    proto_put_u32(s->page + 4, seq);
    proto_put_u32(s->page + 8, s->up_len);
    proto_put_u32(s->page + 12, s->up_crc);
    proto_put_u32(s->page + 16, crc32_update(CRC32_INIT, s->page, 16));
    if (hal_flash_write_page(slot, 0, s->page) != HAL_OK)
        return STORE_ERR_FLASH;
    s->pol = pol;
    s->live = (int8_t)slot;
    s->seq = seq;
    return STORE_OK;
}
