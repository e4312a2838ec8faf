/* What the host checks in a .pol file before it talks to the robot, with the firmware's own
 * evaluator (qeval_open, fw/qeval.h: format, version, sizes, offsets, limits, CRC-32), and the
 * problem signature that says whether a policy fits the problem the robot runs.
 *
 * A problem signature: the problem and scheme names, dimensions, features (the grid's size), agents and
 * their action counts, command components, the normalisation flag, and qeval_signature() (a
 * CRC-32 of the drive mapping and of the feature grid: cores, centres and widths of every
 * dimension). Two policies of one problem (another training run, another --gmin) have equal
 * signatures, policies of two schemes do not, nor do drl-polgen's tiny policy and a
 * ball-pushing one. A scheme name must agree with the file's agents: "crl..." (centralised) one
 * agent, "drl..." (decentralised) two or more; a file whose name says otherwise (a relabelled
 * file, its CRC fixed) is refused. The robot reports its
 * live policy's signature in its INFO reply (firmware 1.1 on; older firmware reports no grid
 * CRC, and then only the other fields are compared). */
#ifndef ROBOT_POLICY_CHECK_H
#define ROBOT_POLICY_CHECK_H

#include <stddef.h>
#include <stdint.h>

#include "fw/proto_msg.h"
#include "fw/qeval.h"
#include "fw/store.h"

/* Bytes of policy an ATmega64 slot takes (fw/store.h). */
#define ROBOT_SLOT_POLICY_BYTES STORE_ATMEGA64_POLICY_BYTES

typedef struct {
    char problem[17], scheme[17];
    uint8_t ndims, nagents, ncmd, flags;
    uint16_t nfeatures;
    uint8_t nactions[4];
    uint32_t grid_crc; /* qeval_signature(); 0 when unknown (older firmware) */
    int has_grid_crc;
} robot_signature_t;

/* Opens the file's bytes with qeval_open. QEVAL_OK, or its status with a sentence in msg that
 * names the problem (e.g. "CRC-32 mismatch: the file says 1234abcd, its bytes give ..."). On
 * success *sig gets the file's signature and *pol the opened policy (may be NULL). */
int robot_policy_check(const uint8_t *buf, size_t len, qeval_policy_t *pol,
                       robot_signature_t *sig, char *msg, size_t cap);

/* The signature of the robot's live policy from its INFO reply (info->live_slot != 0xFF). */
void robot_signature_from_info(const proto_info_t *info, robot_signature_t *sig);

/* NULL if the scheme name (16 bytes, zero-padded) agrees with nagents; else a sentence in msg
 * saying how it does not, and msg. Names of other families make no claim. */
const char *robot_scheme_mismatch(const char *scheme, unsigned nagents, char *msg, size_t cap);

/* 1 if a and b are the same problem and scheme (the grid CRCs compared only when both have one). */
int robot_signature_equal(const robot_signature_t *a, const robot_signature_t *b);

/* One line: "ballpush 4 dims, 625 features, agents 7+3 actions, 2 cmd, normalised, grid+drive
 * crc 1a2b3c4d". */
void robot_signature_format(const robot_signature_t *s, char *out, size_t cap);

#endif
