/* Policy store: two slots in flash, one live policy. A new policy is written into the slot that
 * is not live, page by page; it goes live only after all of it arrived, its CRC-32 matches the
 * one announced, and qeval_open accepts it; only then is the slot's header page written (last,
 * with a sequence number one above the live one). An upload that stops anywhere, or a corrupt
 * one, leaves the old policy live; at boot the valid slot with the highest sequence is live.
 *
 * Slot layout: page 0 header {u32 STORE_SLOT_MAGIC, u32 seq, u32 len, u32 crc32 of the policy,
 * u32 crc32 of these 16 bytes}, rest 0xFF; the policy (.pol bytes) from page 1 on. */
#ifndef FW_STORE_H
#define FW_STORE_H

#include <stdint.h>

#include "fw/hal.h"
#include "fw/qeval.h"

#define STORE_SLOT_MAGIC 0x544F4C53ul /* "SLOT" */
#define STORE_HEADER_BYTES 20u
/* Bytes of policy an ATmega64 slot takes: 22 528-byte slot less its header page. */
#define STORE_ATMEGA64_POLICY_BYTES 22272u

typedef enum {
    STORE_OK = 0,
    STORE_ERR_NONE = -20,   /* no valid policy in either slot */
    STORE_ERR_SIZE = -21,   /* the policy does not fit a slot, or is empty */
    STORE_ERR_STATE = -22,  /* chunk or commit without a begun upload */
    STORE_ERR_OFFSET = -23, /* chunk not at the next expected offset, or past the end */
    STORE_ERR_CRC = -24,    /* the received bytes do not have the announced CRC-32 (damaged
                               on the way) */
    STORE_ERR_FORMAT = -25, /* qeval_open: bad magic, version, sizes or offsets */
    STORE_ERR_FLASH = -26,  /* a page write failed */
    STORE_ERR_POL_CRC = -27, /* qeval_open: the policy's own CRC-32 does not match its bytes */
    STORE_ERR_LIMIT = -28   /* qeval_open: a count over a POL_MAX_* limit */
} store_status_t;

typedef struct {
    int8_t live;     /* 0, 1, or -1: none */
    uint32_t seq;    /* sequence number of the live slot */
    qeval_policy_t pol;
    uint8_t up_active, up_slot;
    uint32_t up_len, up_crc, up_got, up_run_crc;
    uint16_t up_page, up_fill;
    uint8_t page[HAL_FLASH_PAGE_BYTES];
} store_t;

/* Scans both slots and opens the newest valid policy. STORE_OK or STORE_ERR_NONE. */
store_status_t store_init(store_t *s);

/* The live policy, or 0 if there is none. */
const qeval_policy_t *store_policy(const store_t *s);

/* Largest policy a slot takes, in bytes. */
uint32_t store_capacity(void);

/* Starts an upload of len bytes whose CRC-32 is crc into the slot that is not live (cancelling
 * an upload in progress). The target slot's header is erased first, so it is invalid until
 * commit. STORE_ERR_SIZE if len is 0 or above store_capacity(). */
store_status_t store_begin(store_t *s, uint32_t len, uint32_t crc);

/* Appends n bytes at offset off, which must equal the bytes received so far. */
store_status_t store_chunk(store_t *s, uint32_t off, const uint8_t *data, uint16_t n);

/* Finishes the upload: checks length, CRC and format, then makes it live. On any error the
 * previous policy stays live and the upload is cancelled. */
store_status_t store_commit(store_t *s);

/* Cancels an upload; the live policy is unchanged. */
void store_abort(store_t *s);

#endif
