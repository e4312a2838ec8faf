/* Opening a policy image (fw/pol_format.h). The bytes come from outside (an upload, a file),
 * so nothing else reads them before they pass here: magic, version, header size, total length,
 * CRC-32, the counts against the POL_MAX_* limits, and every table's offset and size against
 * the image's end. */
#include <string.h>

#include "internal.h"

#include "fw/crc.h"

/* CRC-32 of bytes in policy memory, in small blocks (on the AVR they come out of flash). Not on
 * the decision path (qeval_open, qeval_signature): size wins. */
QEVAL_COLD static uint32_t crc_mem(fw_addr_t a, uint32_t n)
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
        (version != POL_VERSION && version != POL_VERSION_NOSPREAD &&
         version != POL_VERSION_COMPACT) ||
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
    q.kind = FW_RD8(base + POL_OFF_KIND);
    q.kback = FW_RD8(base + POL_OFF_KBACK);
    /* a compact file is version 3 (older firmware refuses it by its version) and a dense one
     * is not; the index estimate's step back is bounded */
    if ((q.kind == POL_KIND_COMPACT) != (version == POL_VERSION_COMPACT) ||
        q.kind > POL_KIND_COMPACT || q.kback > POL_MAX_KBACK)
        return QEVAL_ERR_FORMAT;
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
        uint32_t per = q.kind == POL_KIND_COMPACT ? 16u : 12u;  /* bytes per core */
        if (off + POL_DIM_HEAD_BYTES + per * n > total - 4u)
            return QEVAL_ERR_FORMAT;
        /* Centres inside +-POL_X_LIMIT, as the evaluator's x - c (x saturated there) needs to
         * fit int32: the exporter keeps them well inside; a file that does not is refused. */
        for (uint8_t k = 0; k < n; k++) {
            int32_t c = (int32_t)FW_RD32(q.dim[d].centre + 4u * k);
            if (c >= (int32_t)POL_X_LIMIT || c <= -(int32_t)POL_X_LIMIT)
                return QEVAL_ERR_FORMAT;
        }
        off += POL_DIM_HEAD_BYTES + per * n;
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
        if (version != POL_VERSION_NOSPREAD)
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
        ag->spread = version != POL_VERSION_NOSPREAD ? ag->w + 2ul * nf * ag->nactions : 0;
        ag->first = first;
        first = (uint8_t)(first + ag->nactions);
    }
    q.nact_total = first;
    *p = q;
    return QEVAL_OK;
}
