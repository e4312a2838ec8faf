/* libFuzzer target: the robot's policy store (two flash slots, one live policy) driven by any
 * sequence of uploads, commits, aborts, reboots, power cuts and flash damage.
 * Input: u16 payload length L (little-endian), L payload bytes (the policy being uploaded;
 * its total length and CRC-32 are made right when the first op byte's bit 7 is set, so that
 * mutated policies still reach qeval_open), then one op per byte (low 3 bits; the rest and the
 * following bytes are its arguments):
 *   0 begin (len = L, or a length from the next 2 bytes; CRC right, or from the next 4)
 *   1 chunk (n from the next byte, at the next offset, or 1 in 8 at a wrong one)
 *   2 commit   3 abort   4 reboot (store_init)
 *   5 power cut: the next k page writes succeed, later ones fail (k from the next byte)
 *   6 flash damage: one byte of the non-live slot flipped (or, 1 in 4, of the live one)
 *   7 write errors off
 * What must hold: a commit that succeeds makes exactly the uploaded bytes live with a higher
 * sequence number; any other op leaves the live policy and its sequence as they were (damage to
 * the live slot aside: then only the next claim holds); after a reboot the live policy, if any,
 * opens again with qeval_open and is one that was committed (sequence and CRC), never an upload
 * that did not commit. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "board_host.h"
#include "fuzz_flags.h"
#include "fw/crc.h"
#include "fw/hal.h"
#include "fw/pol_format.h"
#include "fw/store.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    return fuzz_flags(argc, argv, "fuzz_store", "the policy store (uploads, commits, reboots, "
                      "power cuts and flash damage in any order)");
}

static void put32(uint8_t *b, size_t off, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        b[off + (size_t)k] = (uint8_t)(v >> (8 * k));
}

typedef struct {
    const uint8_t *p;
    size_t n, off;
} in_t;

static uint32_t take(in_t *in, int bytes)
{
    uint32_t v = 0;
    for (int k = 0; k < bytes; k++)
        v |= (uint32_t)(in->off < in->n ? in->p[in->off++] : 0) << (8 * k);
    return v;
}

/* What the store is known to hold: the live slot's bytes as committed. */
typedef struct {
    int live;
    uint32_t seq, len;
    uint8_t bytes[BOARD_HOST_SLOT_BYTES];
    int damaged; /* the live slot was damaged: from then on only the weaker claims hold */
    int ncommitted;
    uint32_t committed_seq[64], committed_crc[64]; /* every commit's sequence and policy CRC */
} model_t;

/* A live policy after damage must still be one that was committed (sequence and CRC): a later
 * flip can undo an earlier one and bring an older commit back, never an uncommitted upload. */
static void check_committed(const store_t *s, const model_t *m)
{
    if (s->live < 0)
        return;
    for (int i = 0; i < m->ncommitted; i++)
        if (m->committed_seq[i] == s->seq && m->committed_crc[i] == s->pol.crc)
            return;
    abort();
}

static void check_live(const store_t *s, const model_t *m)
{
    if (m->damaged)
        return;
    if ((m->live < 0) != (store_policy(s) == NULL) || s->live != m->live)
        abort();
    if (m->live >= 0) {
        if (s->seq != m->seq)
            abort();
        const uint8_t *slot = board_host_flash_slot((uint8_t)m->live);
        if (memcmp(slot + HAL_FLASH_PAGE_BYTES, m->bytes, m->len) != 0)
            abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2)
        return 0;
    board_host_flash_reset();
    board_host_flash_fail_after(-1);
    in_t in = {data, size, 0};
    uint32_t L = take(&in, 2);
    if (L > size - 2)
        L = (uint32_t)(size - 2);
    uint8_t *pay = malloc(L ? L : 1);
    if (!pay)
        return 0;
    memcpy(pay, data + 2, L);
    in.off = 2 + L;
    if (in.off < size && (data[in.off] & 0x80) && L >= POL_HEADER_BYTES + 4) {
        const uint32_t total = L & ~3u;
        put32(pay, POL_OFF_TOTAL, total);
        put32(pay, total - 4, crc32_update(CRC32_INIT, pay, total - 4));
    }
    const uint32_t pay_crc = crc32_update(CRC32_INIT, pay, L);
    static store_t s;
    static model_t m;
    static uint8_t up[BOARD_HOST_SLOT_BYTES]; /* the bytes of the upload as accepted */
    m.live = -1;
    m.seq = 0;
    m.len = 0;
    m.damaged = 0;
    m.ncommitted = 0;
    store_init(&s);
    check_live(&s, &m);
    uint32_t up_len = 0, sent = 0;
    int uploading = 0, write_failed = 0;
    int ops = 0;
    while (in.off < in.n && ops++ < 64) {
        const uint8_t op = (uint8_t)take(&in, 1);
        store_status_t st;
        switch (op & 7) {
        case 0: {
            up_len = (op & 8) ? take(&in, 2) : L;
            const uint32_t crc = (op & 16) ? take(&in, 4) : pay_crc;
            st = store_begin(&s, up_len, crc);
            uploading = st == STORE_OK;
            sent = 0;
            write_failed = 0;
            if (st == STORE_OK && (up_len == 0 || up_len > store_capacity()))
                abort();
            break;
        }
        case 1: {
            uint16_t n = (uint16_t)take(&in, 1) + 1u;
            uint32_t off = (op & 0x38) == 0x38 ? take(&in, 2) : sent;
            static uint8_t chunk[256];
            for (uint16_t k = 0; k < n; k++)
                chunk[k] = off + k < L ? pay[off + k] : (uint8_t)(off + k);
            st = store_chunk(&s, off, chunk, n);
            if (st == STORE_OK) {
                if (!uploading || off != sent || off + n > up_len)
                    abort(); /* accepted a chunk it should have refused */
                memcpy(up + off, chunk, n);
                sent += n;
            } else if (st == STORE_ERR_FLASH) {
                write_failed = 1;
            }
            break;
        }
        case 2: {
            const int8_t before = s.live;
            st = store_commit(&s);
            if (st == STORE_OK) {
                if (!uploading || sent != up_len || write_failed ||
                    memcmp(up, board_host_flash_slot((uint8_t)s.live) + HAL_FLASH_PAGE_BYTES,
                           up_len) != 0)
                    abort();
                if (before >= 0 && !m.damaged && s.seq != m.seq + 1)
                    abort();
                m.live = s.live;
                m.seq = s.seq;
                m.len = up_len;
                memcpy(m.bytes, up, up_len);
                if (m.ncommitted < 64) {
                    m.committed_seq[m.ncommitted] = s.seq;
                    m.committed_crc[m.ncommitted++] = s.pol.crc;
                }
            }
            uploading = s.up_active;
            break;
        }
        case 3:
            store_abort(&s);
            uploading = s.up_active;
            break;
        case 4:
            board_host_flash_fail_after(-1);
            store_init(&s);
            uploading = 0;
            if (store_policy(&s)) {
                qeval_policy_t again;
                const uint8_t *slot = board_host_flash_slot((uint8_t)s.live);
                if (qeval_open(&again, FW_ADDR_OF(slot + HAL_FLASH_PAGE_BYTES),
                               s.pol.total) != QEVAL_OK || again.crc != s.pol.crc)
                    abort();
            }
            if (m.damaged && m.ncommitted < 64)
                check_committed(&s, &m);
            break;
        case 5:
            board_host_flash_fail_after((int)take(&in, 1));
            break;
        case 6: {
            const uint32_t where = take(&in, 2) % BOARD_HOST_SLOT_BYTES;
            const uint8_t flip = (uint8_t)(take(&in, 1) | 1u);
            int slot = s.live >= 0 ? 1 - s.live : (op >> 3) & 1;
            if (s.live >= 0 && (op & 0x30) == 0x30) {
                slot = s.live;
                m.damaged = 1;
            }
            board_host_flash_slot((uint8_t)slot)[where] ^= flip;
            break;
        }
        case 7:
            board_host_flash_fail_after(-1);
            break;
        }
        check_live(&s, &m);
    }
    free(pay);
    return 0;
}
