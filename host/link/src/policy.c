#define _GNU_SOURCE /* program_invocation_short_name */
#include "link/policy.h"

#include <errno.h> /* program_invocation_short_name (GNU) */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/io.h"
#include "sim/ballpush_preset.h"
#include "sim/status.h"

/* Messages name the program that loads the policy (drl-link, drl-field). */
#define ME program_invocation_short_name

static const char *qeval_status_text(int st)
{
    switch (st) {
    case QEVAL_ERR_FORMAT: return "bad magic, version, sizes or offsets";
    case QEVAL_ERR_CRC: return "CRC-32 mismatch (file corrupt)";
    case QEVAL_ERR_LIMIT: return "a count over the evaluator's limits";
    default: return "refused by the evaluator";
    }
}

static int check_shape(dlink_policy_t *p, const char *path)
{
    if (strcmp(p->problem, "ballpush") != 0 || p->ndims != BALLPUSH_NSTATE ||
        p->ncmd != BALLPUSH_NCMD || p->nagents < 1 || p->nagents > DLINK_MAX_AGENTS) {
        fprintf(stderr,
                "%s: %s: not a ball-pushing policy (problem \"%s\", %d dims, %d command "
                "components, %d agents; need \"ballpush\", 4, 2, 1..4)\n",
                ME, path, p->problem, p->ndims, p->ncmd, p->nagents);
        return DLINK_ERR_POLICY;
    }
    return DLINK_OK;
}

int dlink_policy_load(dlink_policy_t *p, const char *path)
{
    memset(p, 0, sizeof *p);
    uint8_t *buf;
    size_t len;
    if (io_read_file(path, 0, &buf, &len) != 0) {
        fprintf(stderr, "%s: cannot read policy %s: %s\n", ME, path, strerror(errno));
        return DLINK_ERR_POLICY;
    }
    if (len >= 8 && memcmp(buf, QTAB_MAGIC, 8) == 0) {
        free(buf);
        int st = qtab_load(path, &p->q);
        if (st != 0) {
            fprintf(stderr, "%s: %s: bad .qtab file: %s\n", ME, path, rl_status_str(st));
            return DLINK_ERR_POLICY;
        }
        p->kind = DLINK_POLICY_QTAB;
        memcpy(p->problem, p->q.problem, 16);
        memcpy(p->scheme, p->q.scheme, 16);
        p->ndims = p->q.grid.ndims;
        p->nagents = p->q.nagents;
        p->ncmd = p->q.ncmd;
    } else if (len >= 4 && buf[0] == 'D' && buf[1] == 'P' && buf[2] == 'O' && buf[3] == 'L') {
        int st = qeval_open(&p->qp, FW_ADDR_OF(buf), (uint32_t)len);
        if (st != QEVAL_OK) {
            fprintf(stderr, "%s: %s: bad .pol file: %s\n", ME, path, qeval_status_text(st));
            free(buf);
            return DLINK_ERR_POLICY;
        }
        p->kind = DLINK_POLICY_POL;
        p->pol = buf;
        p->pol_len = len;
        memcpy(p->problem, buf + POL_OFF_PROBLEM, 16);
        memcpy(p->scheme, buf + POL_OFF_SCHEME, 16);
        p->ndims = p->qp.ndims;
        p->nagents = p->qp.nagents;
        p->ncmd = p->qp.ncmd;
    } else {
        free(buf);
        fprintf(stderr, "%s: %s: neither a .qtab nor a .pol file (bad magic)\n", ME, path);
        return DLINK_ERR_POLICY;
    }
    if (check_shape(p, path) != DLINK_OK) {
        dlink_policy_free(p);
        return DLINK_ERR_POLICY;
    }
    return DLINK_OK;
}

int dlink_policy_decide(dlink_policy_t *p, const double *x, int *action, double *cmd)
{
    for (int d = 0; d < p->ndims; d++)
        if (!isfinite(x[d]))
            return DLINK_ERR_POLICY;
    for (int c = 0; c < p->ncmd; c++)
        cmd[c] = 0.0;
    if (p->kind == DLINK_POLICY_QTAB) {
        for (int a = 0; a < p->nagents; a++) {
            const rl_agent_spec_t *sp = &p->q.agent[a];
            double v[RL_MAX_ACTIONS];
            qtab_values(&p->q, a, x, v);
            int best = 0;
            for (int k = 1; k < sp->nactions; k++)
                if (v[k] > v[best])
                    best = k;
            action[a] = best;
            for (int j = 0; j < sp->ncomp; j++)
                cmd[sp->comp[j]] = sp->value[best][j];
        }
        return DLINK_OK;
    }
    uint32_t bits[POL_MAX_DIMS];
    for (int d = 0; d < p->ndims; d++) {
        float f = (float)x[d];
        memcpy(&bits[d], &f, sizeof f);
    }
    qeval_result_t r;
    if (qeval_decide(&p->qp, bits, (uint8_t)p->ndims, &p->work, &r) != QEVAL_OK)
        return DLINK_ERR_POLICY;
    for (int a = 0; a < p->nagents; a++)
        action[a] = r.action[a];
    for (int c = 0; c < p->ncmd; c++)
        cmd[c] = r.cmd[c] / 65536.0;
    return DLINK_OK;
}

void dlink_policy_free(dlink_policy_t *p)
{
    if (p->kind == DLINK_POLICY_QTAB)
        qtab_free(&p->q);
    free(p->pol);
    memset(p, 0, sizeof *p);
}

const char *dlink_status_str(int status)
{
    switch (status) {
    case DLINK_OK: return "ok";
    case DLINK_ERR_ARG: return "invalid argument or option value";
    case DLINK_ERR_POLICY: return "policy not loaded or not for this problem";
    case DLINK_ERR_LCM: return "LCM could not be created or subscribed";
    case DLINK_ERR_NOMEM: return "out of memory";
    default: return "not a drl-link status";
    }
}
