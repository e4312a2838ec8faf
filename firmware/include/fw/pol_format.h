/* Fixed-point policy files (.pol): what drl-export writes, what the firmware stores in a flash
 * slot and evaluates in place, and what drl-flash uploads. One format for host and robot.
 *
 * All multi-byte fields little-endian; every field is naturally aligned (int32 at multiples of 4,
 * int16 at multiples of 2) so the robot can read the file where it lies in flash.
 *
 *   off size  field
 *   --- ----  -----------------------------------------------------------------------------
 *     0   4   magic        POL_MAGIC ("DPOL")
 *     4   2   version      POL_VERSION
 *     6   2   header_bytes POL_HEADER_BYTES (64)
 *     8   4   total_bytes  size of the whole file, CRC included (multiple of 4)
 *    12  16   problem      zero-padded ASCII, e.g. "ballpush", "mcar3d"
 *    28  16   scheme       zero-padded ASCII, e.g. "drl", "crl15"
 *    44   1   ndims        1..POL_MAX_DIMS
 *    45   1   nagents      1..POL_MAX_AGENTS
 *    46   1   ncmd         command vector length, 1..POL_MAX_CMD
 *    47   1   flags        bit 0 POL_FLAG_NORMALISED: Q = w.phi / sum(phi), else Q = w.phi
 *    48   2   nfeatures    product of the ncores (<= POL_MAX_FEATURES)
 *    50   2   gmin         UQ0.16 activation threshold: a core, a partial product of cores, or a
 *                          feature whose activation is below it is skipped (0: skip only exact
 *                          zeros). A speed / accuracy trade-off chosen by drl-export --gmin.
 *    52   1   drive        POL_DRIVE_*: how the command becomes wheel speeds in greedy mode
 *    53   1   drive_v      command component holding the linear speed (m/s)
 *    54   1   drive_w      command component holding the angular speed (rad/s) or, for
 *                          POL_DRIVE_VA, the angular acceleration per decision (rad/s per step)
 *    55   1   kind         POL_KIND_GAUSS (0; versions 1 and 2) or POL_KIND_COMPACT (version 3)
 *    56   4   drive_w_max  Q16.16 rad/s: |w| limit of the integrated angular speed (POL_DRIVE_VA)
 *    60   1   kback        POL_KIND_COMPACT: ceil(R) - 1, the cores an index estimate steps
 *                          back (below); 0 for POL_KIND_GAUSS
 *    61   3   reserved     0
 *    64       dimensions, ndims times:
 *               u8 ncores (1..POL_MAX_CORES), i8 xshift, u16 ih (POL_KIND_COMPACT: floor(2^24 /
 *                                   (h * 2^xshift)), h the even core spacing; else 0),
 *               i32 centre[ncores]  centre in state units times 2^xshift
 *               i32 isig[ncores]    round(2^28 / (sigma * 2^xshift))
 *               i32 dlim[ncores]    floor(QEVAL_ZMAX * sigma * 2^xshift): |x - c| above it gives 0
 *                                   (POL_KIND_COMPACT: floor(R h 2^xshift), the support's edge)
 *               u32 goff[ncores]    (POL_KIND_COMPACT only) the shift g(z_R) in uq0.16, z_R =
 *                                   (dlim isig) >> 16 through the evaluator's table
 *             A state value x (SI) enters as x_fix = round(x * 2^xshift), saturated to
 *             +-POL_X_LIMIT; the exporter picks xshift so that sigma_min * 2^xshift lies in
 *             (2^13, 2^14] and checks that every |centre| + dlim stays below POL_X_LIMIT.
 *             agents, nagents times:
 *               char name[8]; u8 nactions (1..POL_MAX_ACTIONS); u8 ncomp (1..ncmd);
 *               u8 comp[4] (command components set, unused 0xFF); i8 wfrac; u8 reserved;
 *               i32 value[nactions][ncomp]  Q16.16 physical command values (SI units)
 *               u32 w_offset    byte offset of this agent's weights from the file start (4-aligned)
 *             weights, per agent at w_offset:
 *               i16 w[nfeatures][nactions]  feature-major (all actions of one feature together,
 *                                           the order the evaluator reads them); the weight is
 *                                           w * 2^-wfrac in the Q function's units; the feature
 *                                           index is the rbf.h one (first dimension most
 *                                           significant).
 *               u16 spread[nfeatures]  (version 2 only) max_a w[f][a] - min_a w[f][a]: the
 *                                           fast path's bound on what feature f can change
 *                                           between two actions (qeval.h, qeval_eval_fast).
 *                                           Padded with zero bytes to 4.
 *   total-4   4   crc32        CRC-32 (IEEE 802.3, zlib's crc32) of bytes [0, total_bytes - 4)
 *
 * POL_KIND_COMPACT (host/rl's RBF_COMPACT with support R spacings): the centres are evenly
 * spaced, c_k = c_0 + k h; the state is first held to [c_0, c_{n-1}] per dimension; a core's
 * activation is g(z) - goff, z = |x - c| / sigma through the table, 0 once |x - c| reaches dlim; the active cores of a dimension are found from
 * k = floor((x - c_0) ih / 2^24) - kback upward, stopping at the first core past the support,
 * so at most ceil(2R) + 2 cores are looked at whatever ncores is. The estimate e lies in
 * {floor(u) - 1, floor(u)}, u = (x - c_0) / h (ih is rounded down, (n - 1) / ih < 1), and the
 * first active core is floor(u - R) + 1 >= floor(u) - ceil(R) + 1 >= e - kback.
 *
 * Sizes: header 64 + dims sum(4 + 12 n_d) (compact: 16 n_d) + agents sum(20 + 4 nactions ncomp) + weights and
 * spreads 2 nfeatures sum(nactions + 1) + 4. Ball pushing DRL (625 features, 7 + 3 actions):
 * 15 408 bytes; CRL (625 x 15): 20 468 bytes. A 3-D mountain car policy (2916 features) needs
 * 35 KB (CRL-5a), 47 KB (DRL, 2 x 3 actions) or 58 KB (CRL-9a): none fits a robot slot
 * (STORE_ATMEGA64_POLICY_BYTES in store.h). Version 1 files (no spread tables) still open; the fast path
 * then uses the agent's whole weight range for every feature (looser, more exact fallbacks). */
#ifndef FW_POL_FORMAT_H
#define FW_POL_FORMAT_H

#include <stdint.h>

#define POL_MAGIC 0x4C4F5044ul /* "DPOL" read as a little-endian uint32 */
#define POL_VERSION 2u          /* weights followed by per-feature spreads */
#define POL_VERSION_NOSPREAD 1u /* older files: no spread tables */
#define POL_VERSION_COMPACT 3u  /* version 2's layout with kind POL_KIND_COMPACT */
#define POL_HEADER_BYTES 64u

#define POL_MAX_DIMS 4
#define POL_MAX_CORES 16
#define POL_MAX_AGENTS 4
#define POL_MAX_ACTIONS 16
#define POL_MAX_CMD 4
#define POL_MAX_FEATURES 65535ul
#define POL_X_LIMIT 0x40000000l /* 2^30: state and centres saturate here so x - c fits int32 */

#define POL_FLAG_NORMALISED 0x01u

#define POL_KIND_GAUSS 0u   /* the paper's Gaussian RBFs, every core everywhere */
#define POL_KIND_COMPACT 1u /* Gaussians truncated at a support radius and shifted to 0 there */
#define POL_MAX_KBACK 8u

#define POL_DRIVE_NONE 0u /* greedy mode answers with the action but leaves the wheels alone */
#define POL_DRIVE_VW 1u   /* cmd[drive_v] m/s and cmd[drive_w] rad/s */
#define POL_DRIVE_VA 2u   /* cmd[drive_w] is added to an integrated w each decision (ball pushing) */

/* Byte offsets inside the header. */
#define POL_OFF_MAGIC 0u
#define POL_OFF_VERSION 4u
#define POL_OFF_HEADER_BYTES 6u
#define POL_OFF_TOTAL 8u
#define POL_OFF_PROBLEM 12u
#define POL_OFF_SCHEME 28u
#define POL_OFF_NDIMS 44u
#define POL_OFF_NAGENTS 45u
#define POL_OFF_NCMD 46u
#define POL_OFF_FLAGS 47u
#define POL_OFF_NFEATURES 48u
#define POL_OFF_GMIN 50u
#define POL_OFF_DRIVE 52u
#define POL_OFF_DRIVE_V 53u
#define POL_OFF_DRIVE_W 54u
#define POL_OFF_KIND 55u
#define POL_OFF_DRIVE_W_MAX 56u
#define POL_OFF_KBACK 60u

#define POL_DIM_HEAD_BYTES 4u    /* ncores, xshift, ih */
#define POL_AGENT_HEAD_BYTES 16u /* name .. reserved */
#define POL_NAME_BYTES 8u

#endif
