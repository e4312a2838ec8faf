/* A ball-pushing policy evaluated on the host (drl-link --mode host): a float policy (.qtab,
 * rl/qtab.h, evaluated in double precision) or a fixed-point one (.pol, fw/pol_format.h,
 * evaluated by the firmware's own qeval on the host), told apart by their magic bytes.
 * Greedy selection, ties to the lowest action index (as the firmware does). */
#ifndef LINK_POLICY_H
#define LINK_POLICY_H

#include <stddef.h>
#include <stdint.h>

#include "fw/qeval.h"
#include "rl/qtab.h"

/* Status of the link's functions (link.h, policy.h), in the link's own range -80..-89 (the
 * host's ranges: docs/DESIGN.md, "Status codes"). The serial line's own codes are
 * robot_status_t (robot/status.h, -50..-59). */
typedef enum {
    DLINK_OK = 0,
    DLINK_ERR_ARG = -80,    /* bad argument or option value */
    DLINK_ERR_POLICY = -81, /* the policy file could not be loaded or does not fit the problem */
    DLINK_ERR_LCM = -82,    /* LCM could not be created or subscribed */
    DLINK_ERR_NOMEM = -83   /* allocation failed (set-up time only) */
} dlink_status_t;

/* A short English name of a status, for error messages. Never NULL. */
const char *dlink_status_str(int status);

#define DLINK_MAX_AGENTS 4

typedef enum { DLINK_POLICY_QTAB = 1, DLINK_POLICY_POL = 2 } dlink_policy_kind_t;

typedef struct {
    int kind;
    char problem[17], scheme[17];
    int ndims, nagents, ncmd;
    qtab_t q;               /* kind QTAB */
    uint8_t *pol;           /* kind POL: the file's bytes */
    size_t pol_len;
    qeval_policy_t qp;
    qeval_work_t work;
} dlink_policy_t;

/* Loads path (.qtab or .pol by content) and checks that it is a 4-dimensional ball-pushing
 * policy with 2 command components. Returns DLINK_OK or DLINK_ERR_POLICY (with a reason on
 * stderr); on failure nothing stays allocated. */
int dlink_policy_load(dlink_policy_t *p, const char *path);

/* Greedy decision at state x[ndims] (SI, already clipped): action[nagents] and cmd[ncmd]
 * (components no agent sets are 0). Returns DLINK_OK or DLINK_ERR_POLICY (the fixed-point
 * evaluator found no active feature, or x is not finite). No allocation. */
int dlink_policy_decide(dlink_policy_t *p, const double *x, int *action, double *cmd);

void dlink_policy_free(dlink_policy_t *p);

#endif
