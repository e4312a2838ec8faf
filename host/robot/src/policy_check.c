#include "robot/policy_check.h"

#include <stdio.h>
#include <string.h>

#include "fw/crc.h"
#include "fw/pol_format.h"

static uint32_t le32(const uint8_t *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static uint16_t le16(const uint8_t *b) { return (uint16_t)(b[0] | b[1] << 8); }

const char *robot_scheme_mismatch(const char *scheme, unsigned nagents, char *msg, size_t cap)
{
    char name[17];
    memcpy(name, scheme, 16);
    name[16] = '\0';
    if (!strncmp(name, "crl", 3) && nagents != 1)
        snprintf(msg, cap, "the scheme name \"%s\" says centralised (one agent over the joint "
                 "actions), the file has %u agents", name, nagents);
    else if (!strncmp(name, "drl", 3) && nagents < 2)
        snprintf(msg, cap, "the scheme name \"%s\" says decentralised (an agent per command "
                 "component), the file has 1 agent", name);
    else
        return NULL;
    return msg;
}

int robot_policy_check(const uint8_t *buf, size_t len, qeval_policy_t *pol,
                       robot_signature_t *sig, char *msg, size_t cap)
{
    qeval_policy_t tmp;
    if (!pol)
        pol = &tmp;
    msg[0] = '\0';
    /* The checks qeval_open makes, one at a time, so that the message can name the one that
     * failed; qeval_open below is still the judge. */
    if (len < POL_HEADER_BYTES + 4u) {
        snprintf(msg, cap, "format: %zu bytes, shorter than the %u-byte header and CRC", len,
                 POL_HEADER_BYTES + 4u);
        return QEVAL_ERR_FORMAT;
    }
    if (le32(buf + POL_OFF_MAGIC) != POL_MAGIC) {
        snprintf(msg, cap, "format: not a .pol file (magic %08x, expected %08lx \"DPOL\")",
                 (unsigned)le32(buf), (unsigned long)POL_MAGIC);
        return QEVAL_ERR_FORMAT;
    }
    unsigned version = le16(buf + POL_OFF_VERSION);
    if (version != POL_VERSION && version != POL_VERSION_NOSPREAD &&
        version != POL_VERSION_COMPACT) {
        snprintf(msg, cap, "version: format version %u, this firmware reads %u, %u and %u (compact)",
                 version, POL_VERSION_NOSPREAD, POL_VERSION, POL_VERSION_COMPACT);
        return QEVAL_ERR_FORMAT;
    }
    unsigned kind = buf[POL_OFF_KIND];
    if (kind > POL_KIND_COMPACT || (kind == POL_KIND_COMPACT) != (version == POL_VERSION_COMPACT)) {
        snprintf(msg, cap, "format: feature kind %u with format version %u (a compact policy, "
                 "kind %u, is version %u and only it)", kind, version, POL_KIND_COMPACT,
                 POL_VERSION_COMPACT);
        return QEVAL_ERR_FORMAT;
    }
    if (le16(buf + POL_OFF_HEADER_BYTES) != POL_HEADER_BYTES) {
        snprintf(msg, cap, "format: header of %u bytes, expected %u",
                 (unsigned)le16(buf + POL_OFF_HEADER_BYTES), POL_HEADER_BYTES);
        return QEVAL_ERR_FORMAT;
    }
    uint32_t total = le32(buf + POL_OFF_TOTAL);
    if (total != len || (total & 3u)) {
        snprintf(msg, cap, "size: the header says %u bytes, the file has %zu%s", (unsigned)total,
                 len, (total & 3u) ? " (and a size must be a multiple of 4)" : "");
        return QEVAL_ERR_FORMAT;
    }
    uint32_t want = le32(buf + total - 4u), got = crc32_update(CRC32_INIT, buf, total - 4u);
    if (want != got) {
        snprintf(msg, cap, "CRC: CRC-32 mismatch: the file says %08x, its bytes give %08x "
                 "(the file is damaged)", (unsigned)want, (unsigned)got);
        return QEVAL_ERR_CRC;
    }
    int st = qeval_open(pol, FW_ADDR_OF(buf), (uint32_t)len);
    if (st == QEVAL_ERR_LIMIT) {
        snprintf(msg, cap, "limits: a count over the evaluator's limits (dims <= %d, cores <= %d, "
                 "agents <= %d, actions <= %d, command components <= %d)", POL_MAX_DIMS,
                 POL_MAX_CORES, POL_MAX_AGENTS, POL_MAX_ACTIONS, POL_MAX_CMD);
        return st;
    }
    if (st != QEVAL_OK) {
        snprintf(msg, cap, "format: the evaluator refuses the tables (status %d: sizes, offsets "
                 "or drive mapping)", st);
        return st;
    }
    char why[160];
    if (robot_scheme_mismatch((const char *)buf + POL_OFF_SCHEME, pol->nagents, why, sizeof why)) {
        snprintf(msg, cap, "scheme: %s", why);
        return QEVAL_ERR_FORMAT;
    }
    if (sig) {
        memset(sig, 0, sizeof *sig);
        memcpy(sig->problem, buf + POL_OFF_PROBLEM, 16);
        memcpy(sig->scheme, buf + POL_OFF_SCHEME, 16);
        sig->ndims = pol->ndims;
        sig->nagents = pol->nagents;
        sig->ncmd = pol->ncmd;
        sig->flags = pol->flags;
        sig->nfeatures = pol->nfeatures;
        for (int i = 0; i < pol->nagents && i < 4; i++)
            sig->nactions[i] = pol->agent[i].nactions;
        sig->grid_crc = qeval_signature(pol);
        sig->has_grid_crc = 1;
    }
    return QEVAL_OK;
}

void robot_signature_from_info(const proto_info_t *info, robot_signature_t *sig)
{
    memset(sig, 0, sizeof *sig);
    memcpy(sig->problem, info->problem, 16);
    memcpy(sig->scheme, info->scheme, 16);
    sig->ndims = info->ndims;
    sig->nagents = info->nagents;
    sig->ncmd = info->ncmd;
    sig->flags = info->flags;
    sig->nfeatures = info->nfeatures;
    memcpy(sig->nactions, info->nactions, 4);
    sig->grid_crc = info->grid_crc;
    sig->has_grid_crc = info->has_grid_crc;
}

int robot_signature_equal(const robot_signature_t *a, const robot_signature_t *b)
{
    if (strncmp(a->problem, b->problem, 16) || strncmp(a->scheme, b->scheme, 16) || a->ndims != b->ndims || a->nagents != b->nagents ||
        a->ncmd != b->ncmd || (a->flags & POL_FLAG_NORMALISED) != (b->flags & POL_FLAG_NORMALISED) ||
        a->nfeatures != b->nfeatures)
        return 0;
    for (int i = 0; i < a->nagents && i < 4; i++)
        if (a->nactions[i] != b->nactions[i])
            return 0;
    return !(a->has_grid_crc && b->has_grid_crc && a->grid_crc != b->grid_crc);
}

void robot_signature_format(const robot_signature_t *s, char *out, size_t cap)
{
    char acts[32] = "";
    size_t n = 0;
    for (int i = 0; i < s->nagents && i < 4 && n < sizeof acts; i++)
        n += (size_t)snprintf(acts + n, sizeof acts - n, "%s%u", i ? "+" : "", s->nactions[i]);
    char grid[48] = "grid+drive crc unknown (firmware 1.0)";
    if (s->has_grid_crc)
        snprintf(grid, sizeof grid, "grid+drive crc %08x", (unsigned)s->grid_crc);
    snprintf(out, cap, "%.16s/%.16s: %u dims, %u features, %u agents (%s actions), %u cmd, %s, %s",
             s->problem[0] ? s->problem : "?", s->scheme[0] ? s->scheme : "?", s->ndims,
             s->nfeatures, s->nagents, acts, s->ncmd,
             (s->flags & POL_FLAG_NORMALISED) ? "normalised" : "plain", grid);
}
