/* Fixed-point evaluation of an RBF Q-function policy (.pol, fw/pol_format.h) and greedy action
 * selection, with no floating point and no libm: it runs unchanged on the ATmega64 and the host.
 *
 * Number formats (CMSIS-DSP naming: the type says the format):
 *   state       x_fix   int32, state units * 2^xshift(d), saturated to +-POL_X_LIMIT (2^30)
 *   distance    z       uq4.12 (|x - c| / sigma, 12 fraction bits), 0 <= z < QEVAL_ZMAX
 *   activation  g, phi  uq0.16 (uint16_t; 1.0 is represented by 65535, i.e. saturated)
 *   weight      w       int16 with wfrac fraction bits per agent (value w * 2^-wfrac)
 *   sums        num     int32, weight LSB * 2^8 (sum of (phi * w) >> 8)
 *               den     uint32, sum of phi (uq8.16 in effect)
 *   command     cmd     q16.16 (int32) SI units
 *
 * Error bound (tested in tests/firmware/test_qeval.c against qtab_values in double precision):
 * for a normalised grid and a state given as float32, with gmin = 0,
 *     |Q_fix - Q_ref * 2^wfrac| <= QEVAL_BOUND_ABS_LSB + QEVAL_BOUND_REL * max|w| (in LSB)
 * where Q_fix = num * 2^8 / den is in weight LSB and max|w| is the largest weight of the agent in
 * LSB (<= 32767). The absolute part covers weight rounding (0.5 LSB) and the sum truncation;
 * the relative part covers the activation error (z rounded to 2^-12, table step 1/64 with
 * linear interpolation: about 1e-4 per factor, plus product rounding) and skipped cores.
 * With gmin > 0 features below gmin are skipped; the error then grows with the skipped mass
 * (up to max|w| * skipped / sum(phi)) and is not covered by this bound: drl-export reports the
 * measured error and greedy agreement for the gmin it used, test_gmin_tradeoff prints the
 * trade-off on a synthetic ball-pushing policy.
 * qeval_eval_fast (below, what qeval_decide uses) has no Q-value bound of its own: its greedy
 * actions are qeval_eval's (certified by a bound on the features it reads last; tested in
 * test_fast_same_actions). */
#ifndef FW_QEVAL_H
#define FW_QEVAL_H

#include <stdint.h>

#include "fw/fwmem.h"
#include "fw/pol_format.h"

#define QEVAL_ZMAX 5 /* activations with z >= 5 (exp(-12.5) < 2^-16) are 0 */
#define QEVAL_TABLE_STEP_LOG2 6 /* table step 1/64 in z */
#define QEVAL_TABLE_LEN (QEVAL_ZMAX * 64 + 1)
#define QEVAL_TABLE_MAX_STEP 1023u /* largest table step the 16-bit interpolation allows */
#define QEVAL_MAX_SUM_PHI 127 /* bound on sum(phi) that keeps num inside int32 (exporter checks) */
#define QEVAL_MAX_ACT_TOTAL (POL_MAX_AGENTS * POL_MAX_ACTIONS)

#define QEVAL_BOUND_ABS_LSB 1.0
#define QEVAL_BOUND_REL 1.0e-3

typedef enum {
    QEVAL_OK = 0,
    QEVAL_ERR_FORMAT = -1,    /* bad magic, version, sizes or offsets */
    QEVAL_ERR_CRC = -2,       /* the CRC-32 does not match */
    QEVAL_ERR_LIMIT = -3,     /* a count over a POL_MAX_* limit */
    QEVAL_ERR_ARG = -4,       /* wrong number of state values, NaN or infinite state */
    QEVAL_ERR_NOFEATURE = -5  /* every feature is 0 at this state (far outside the grid) */
} qeval_status_t;

typedef uint16_t uq0_16_t;
typedef int32_t q16_16_t;

typedef struct {
    uint8_t ncores;
    int8_t xshift;
    uint16_t stride;  /* feature index step of one core of this dimension */
    fw_addr_t centre; /* i32[ncores]; isig follows at +4 ncores, dlim at +8 ncores (compact:
                       * then u32 goff at +12 ncores; ih is the u16 before centre) */
} qeval_dim_t;

typedef struct {
    uint8_t nactions;
    uint8_t ncomp;
    uint8_t comp[4];
    int8_t wfrac;
    uint8_t first;   /* index of this agent's first accumulator in qeval_work_t.num */
    uint16_t wrange; /* max(w) - min(w) over the agent's weights (and 0), LSB; qeval_open */   /* index of this agent's first accumulator in qeval_work_t.num */
    fw_addr_t value; /* q16.16 [nactions][ncomp] */
    fw_addr_t w;     /* int16 [nfeatures][nactions] */
    fw_addr_t spread; /* uint16 [nfeatures] (version 2), 0 for a version 1 file */
} qeval_agent_t;

/* A policy opened in place (the bytes stay where they are: flash on the robot). */
typedef struct {
    fw_addr_t base;
    uint32_t total;
    uint32_t crc;
    uint8_t ndims, nagents, ncmd, flags;
    uint16_t nfeatures;
    uint16_t gmin;
    uint8_t drive, drive_v, drive_w;
    int32_t drive_w_max;
    uint8_t nact_total;
    qeval_dim_t dim[POL_MAX_DIMS];
    qeval_agent_t agent[POL_MAX_AGENTS];
    uint8_t kind, kback; /* POL_KIND_*; POL_KIND_COMPACT: cores the index estimate steps back */
} qeval_policy_t;

#define QEVAL_BATCH 255 /* features listed before their weights are read */
#define QEVAL_BLIST 64 /* longest list of back-dimension products (at most QEVAL_BATCH) */

/* A batched feature: its activation and index. */
typedef struct {
    uq0_16_t phi;
    uint16_t f;
} qeval_ent_t;

/* Scratch of one evaluation (caller-owned; about 1.4 KB on the AVR). Features are listed (up
 * to QEVAL_BATCH) and their weights then read by groups of up to 4 actions, so the
 * accumulators stay in registers on the AVR (firmware/qeval/mac_avr.S: 27-30 cycles per
 * multiply-accumulate). */
typedef struct {
    qeval_ent_t ent[QEVAL_BATCH];              /* the feature list: front and back (qeval/grid.c) */
    uint8_t nfront, nback;
    qeval_ent_t bl[QEVAL_BLIST];               /* the B list (qeval/grid.c), largest first */
    uint8_t n[POL_MAX_DIMS];                   /* active cores per dimension */
    uint8_t idx[POL_MAX_DIMS][POL_MAX_CORES];  /* their indices */
    uq0_16_t g[POL_MAX_DIMS][POL_MAX_CORES];   /* their activations */
    int32_t num[QEVAL_MAX_ACT_TOTAL];          /* per agent and action, weight LSB * 2^8 */
    uint32_t den;                              /* sum of phi, uq16 */
    uint16_t nfeat_used;                       /* features that entered the sums (both passes) */
    uint8_t fallback;                          /* qeval_eval_fast: 1 if the exact pass ran */
    uint8_t best[POL_MAX_AGENTS];              /* an agent's greedy action when the fast path
                                                * certified it from its first stage (the other
                                                * sums then partial), else 0xFF */
} qeval_work_t;

typedef struct {
    uint8_t action[POL_MAX_AGENTS];
    q16_16_t cmd[POL_MAX_CMD]; /* components no agent sets are 0 */
} qeval_result_t;

/* The problem part of an opened policy: CRC-32 of its bytes from POL_OFF_DRIVE to the end of
 * the dimension tables (drive mapping, drive_w_max, and every dimension's cores, centres,
 * widths and limits; not gmin, the weights or their scales). Two exports of one problem have the
 * same value; the robot reports it in INFO (grid_crc) and drl-flash compares it with the file's. */
uint32_t qeval_signature(const qeval_policy_t *p);

/* The Gaussian table: exp(-z^2/2) for z = i/64, i = 0..QEVAL_TABLE_LEN-1, uq0.16 saturated. */
uq0_16_t qeval_table_entry(uint16_t i);

/* Activation exp(-z^2/2) of a distance z in uq4.12 by linear interpolation in the table.
 * Scaling and overflow: input any uint32 (>= ZMAX in uq4.12 gives 0); output uq0.16 <= 65535;
 * error < 3.5 LSB against 65536 exp(-z^2/2) (interpolation h^2/8 * max|g''| = 2 LSB, plus the
 * roundings of the table and the interpolation). */
uq0_16_t qeval_gauss_uq16(uint32_t z_uq12);

/* Checks a policy of len bytes at base (format, limits, offsets, CRC-32) and fills p.
 * Returns QEVAL_OK or a negative status; p is zeroed on failure. Reads every byte once (the
 * CRC): about 0.1 s for 20 KB on the robot, so it runs at boot and on commit, not per step. */
qeval_status_t qeval_open(qeval_policy_t *p, fw_addr_t base, uint32_t len);

/* Converts an IEEE-754 binary32 (given as its bit pattern) to x * 2^xshift, rounded to
 * nearest, saturated to +-POL_X_LIMIT. Integer operations only.
 * Returns QEVAL_ERR_ARG (and 0) for NaN or infinity. */
qeval_status_t qeval_fix_from_f32(uint32_t bits, int8_t xshift, int32_t *out);

/* Converts n = p->ndims float32 bit patterns into x_fix (ndims int32). */
qeval_status_t qeval_state_from_f32(const qeval_policy_t *p, const uint32_t *bits, uint8_t n,
                                    int32_t *x_fix);

/* Active cores and the sums num (all agents) and den at state x_fix.
 * Scaling and overflow: z = (|x - c| * isig) >> 16 with |x - c| <= dlim, so the uint32 product
 * is < 5 * 2^28 + 2^16; phi = product of activations with uq0.16 rounding per factor (32-bit
 * intermediate, never above 2^32); num += (phi * w) >> 8 with int32 product (|.| < 2^31) and
 * int32 sum, safe while sum(phi) <= QEVAL_MAX_SUM_PHI (the exporter checks the grid's bound);
 * den <= 2^23. Cores, partial products and features below p->gmin are skipped.
 * Returns QEVAL_ERR_NOFEATURE if den is 0. */
qeval_status_t qeval_eval(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w);

/* Split of the fast path (uq0.16): features with phi at or above it go into every action
 * first (on the ball-pushing evaluation states about 24 of 75-130 features). */
#ifndef QEVAL_FAST_PHI0
#define QEVAL_FAST_PHI0 1024u
#endif

/* Certified fast evaluation for greedy decisions: the same features as qeval_eval (the same
 * phi, the same gmin skips), listed first (at most QEVAL_BATCH of them; more and it runs the
 * streaming pass of qeval_eval, w->fallback = 1). Stage 1 adds the features with
 * phi >= QEVAL_FAST_PHI0 to every action. For the rest, per agent,
 *     B = sum_f phi_f (floor(spread_f / 256) + 1) + 2          (num units; spread_f = max_a w -
 *                                                              min_a w of feature f, from the
 *                                                              file's table; the agent's whole
 *                                                              range in a version 1 file)
 * exceeds what they can change in num[a] - num[b] for any two actions (each floor term errs by
 * < 1). An action whose stage-1 sum is more than B below its agent's best cannot be the greedy
 * one: if only the best is left the decision is certified (its action in w->best[agent], found
 * with the next best in one pass, so no candidate list is built); otherwise (w->fallback = 1)
 * stage 2 adds the rest to the actions left, and sets the others' num to INT32_MIN. Either way
 * qeval_greedy then gives qeval_eval's actions. num is not qeval_eval's (use qeval_eval for Q
 * values); den is. nfeat_used counts a feature once per stage that read its weights. */
qeval_status_t qeval_eval_fast(const qeval_policy_t *p, const int32_t *x_fix, qeval_work_t *w);

/* Greedy action of every agent from the sums of qeval_eval (argmax of num, which orders the
 * actions as Q does because den > 0; ties go to the lowest index) or qeval_eval_fast (its
 * certified w->best where it has one, else the same argmax), and the command they make:
 * cmd[comp[j]] = value[action][j]. */
void qeval_greedy(const qeval_policy_t *p, const qeval_work_t *w, qeval_result_t *r);

/* Convenience: float32 state -> qeval_eval_fast -> qeval_greedy (with QEVAL_DECIDE_FAST = 0:
 * qeval_eval, the same actions, slower; see firmware/README.md, "Decision cost"). */
#ifndef QEVAL_DECIDE_FAST
#define QEVAL_DECIDE_FAST 1
#endif
qeval_status_t qeval_decide(const qeval_policy_t *p, const uint32_t *state_bits, uint8_t n,
                            qeval_work_t *w, qeval_result_t *r);

/* Q values of one agent in weight LSB with 8 fraction bits (Q * 2^wfrac * 2^8), for reports
 * and tests. Normalised: num * 2^16 / den in 64-bit (rounded toward zero); else num.
 * Host-side use; it links 64-bit division on the AVR. */
void qeval_values_q8(const qeval_policy_t *p, const qeval_work_t *w, uint8_t agent, int32_t *q8);

#endif
