#include "rl/coord.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rl/rbf.h"
#include "sim/status.h"

/* 8-float vectors with a fixed lane order (as in sarsa.c): the same bits on any instruction
 * set. Feature vectors are padded to RBF_BLOCK floats and 64-byte aligned. */
typedef float v8f __attribute__((vector_size(32), aligned(32)));

coord_params_t coord_defaults(coord_kind_t kind)
{
    /* Fields not named are zero: the zero baseline, no sigma floor. */
    return (coord_params_t){.kind = kind, .ca_prob = CA_PROB_POLICY, .ca_tau = 1.0,
                            .ca_sigma0 = 1.0, .lenient_k = 3.0, .lenient_beta = 0.75};
}

static const char *const NAMES[] = {"drl", "drl-ca", "drl-ca-inc", "drl-lenient"};

const char *coord_kind_name(coord_kind_t kind)
{
    return (unsigned)kind < 4 ? NAMES[kind] : "?";
}

int coord_kind_parse(const char *name)
{
    for (int k = 0; k < 4; k++)
        if (!strcmp(name, NAMES[k]))
            return k;
    return -1;
}

const char *coord_check(const coord_params_t *p)
{
    if ((unsigned)p->kind > COORD_LENIENT)
        return "unknown coordination kind";
    if (!(p->ca_tau > 0.0 && p->ca_tau <= 1e6))
        return "CA Boltzmann temperature must be in (0, 1e6]";
    if (!(p->ca_floor >= 0.0 && p->ca_floor <= 1.0))
        return "CA sigma floor must be in [0, 1]";
    if (!(p->ca_sigma0 >= 0.0 && p->ca_sigma0 <= 1.0))
        return "CA first-update sigma must be in [0, 1]";
    if (!(p->lenient_k > 0.0 && p->lenient_k <= 1e3))
        return "leniency gain k must be in (0, 1000]";
    if (!(p->lenient_beta >= 0.0 && p->lenient_beta <= 1.0))
        return "lenient temperature decay beta must be in [0, 1]";
    return NULL;
}

int coord_init(coord_t *c, const coord_params_t *p, int nagents, const int *nactions,
               size_t stride)
{
    memset(c, 0, sizeof *c);
    if (coord_check(p) || nagents < 1 || nagents > COORD_MAX_AGENTS || stride == 0 ||
        stride % RBF_BLOCK != 0)
        return RL_ERR_ARG;
    c->p = *p;
    c->nagents = nagents;
    c->stride = stride;
    for (int m = 0; m < nagents; m++) {
        if (nactions[m] < 1)
            return RL_ERR_ARG;
        c->nactions[m] = nactions[m];
    }
    if (p->kind != COORD_LENIENT)
        return RL_OK;
    for (int m = 0; m < nagents; m++) {
        size_t n = (size_t)nactions[m] * stride;
        c->temp[m] = aligned_alloc(64, n * sizeof(float));
        if (!c->temp[m]) {
            coord_free(c);
            return RL_ERR_NOMEM;
        }
        for (size_t i = 0; i < n; i++)
            c->temp[m][i] = 1.0f;
    }
    return RL_OK;
}

void coord_free(coord_t *c)
{
    for (int m = 0; m < COORD_MAX_AGENTS; m++) {
        free(c->temp[m]);
        c->temp[m] = NULL;
    }
}

size_t coord_bytes(const coord_t *c)
{
    size_t b = 0;
    for (int m = 0; m < c->nagents; m++)
        if (c->temp[m])
            b += (size_t)c->nactions[m] * c->stride * sizeof(float);
    return b;
}

static double max_of(const double *q, int n)
{
    double m = q[0];
    for (int b = 1; b < n; b++)
        if (q[b] > m)
            m = q[b];
    return m;
}

double coord_prob_egreedy(const double *q, int n, double eps, int a)
{
    const double qmax = max_of(q, n);
    int ties = 0;
    for (int b = 0; b < n; b++)
        ties += q[b] == qmax;
    double p = eps / n;
    if (q[a] == qmax)
        p += (1.0 - eps) / ties;
    return p;
}

double coord_prob_softmax(const double *q, int n, double tau, int a)
{
    const double qmax = max_of(q, n);
    if (!(tau > 1e-12))
        return coord_prob_egreedy(q, n, 0.0, a);
    double total = 0.0;
    for (int b = 0; b < n; b++)
        total += exp((q[b] - qmax) / tau);
    return exp((q[a] - qmax) / tau) / total;
}

double coord_prob_boltzmann_draw(const double *q, int n, double tau, rl_rng_t *rng)
{
    double qmax = q[0];
    for (int b = 1; b < n; b++)
        if (q[b] > qmax)
            qmax = q[b];
    double total = 0.0;
    for (int b = 0; b < n; b++)
        total += exp((q[b] - qmax) / tau);
    double u = rl_rng_uniform(rng) * total;
    int pick = n - 1;
    for (int b = 0; b < n - 1; b++) {
        double e = exp((q[b] - qmax) / tau);
        if (u < e) {
            pick = b;
            break;
        }
        u -= e;
    }
    return exp((q[pick] - qmax) / tau) / total;
}

double coord_ca_sigma(const coord_params_t *p, const double *prob, const int *nactions,
                      int nagents)
{
    double m = 2.0;
    for (int i = 0; i < nagents; i++) {
        double v = prob[i] - (p->ca_uniform_baseline ? 1.0 / nactions[i] : 0.0);
        if (v < m)
            m = v;
    }
    double s = (p->kind == COORD_CA_INC ? m : 1.0 - m) + 1e-6;
    if (s < p->ca_floor)
        s = p->ca_floor;
    if (s > 1.0)
        s = 1.0;
    return s;
}

static double lane_sum(v8f a)
{
    double t = 0.0;
    for (int i = 0; i < 8; i++)
        t += (double)a[i];
    return t;
}

static int lenient_decide(coord_t *c, double tbar, double delta, rl_rng_t *rng,
                          double *tbar_out);

int coord_lenient_visit(coord_t *c, int m, const float *phi, int a, double delta, rl_rng_t *rng,
                        double *tbar_out)
{
    v8f *t = (v8f *)(c->temp[m] + (size_t)a * c->stride);
    const v8f *f = (const v8f *)phi;
    size_t nv = c->stride / 8;
    v8f num = {0}, den = {0};
    for (size_t i = 0; i < nv; i++) {
        num += f[i] * t[i];
        den += f[i];
    }
    double sphi = lane_sum(den);
    double tbar = sphi > 0.0 ? lane_sum(num) / sphi : 1.0;
    /* Decay in proportion to activation, clipped at 0 (the upper clip never binds: the step
     * only subtracts). */
    float k = (float)((1.0 - c->p.lenient_beta) * tbar);
    v8f zero = {0};
    for (size_t i = 0; i < nv; i++) {
        v8f v = t[i] - k * f[i];
        typedef int v8i __attribute__((vector_size(32), aligned(32)));
        v8i pos = v > zero;
        t[i] = (v8f)((v8i)v & pos);
    }
    return lenient_decide(c, tbar, delta, rng, tbar_out);
}

int coord_lenient_visit_sparse(coord_t *c, int m, const rbf_active_t *phi, int a, double delta,
                               rl_rng_t *rng, double *tbar_out)
{
    float *t = c->temp[m] + (size_t)a * c->stride;
    double num = 0.0, den = 0.0;
    for (int j = 0; j < phi->n; j++) {
        num += (double)phi->val[j] * (double)t[phi->idx[j]];
        den += (double)phi->val[j];
    }
    double tbar = den > 0.0 ? num / den : 1.0;
    float k = (float)((1.0 - c->p.lenient_beta) * tbar);
    for (int j = 0; j < phi->n; j++) {
        float v = t[phi->idx[j]] - k * phi->val[j];
        t[phi->idx[j]] = v > 0.0f ? v : 0.0f;
    }
    return lenient_decide(c, tbar, delta, rng, tbar_out);
}

/* The leniency draw, shared by the dense and sparse visits. */
static int lenient_decide(coord_t *c, double tbar, double delta, rl_rng_t *rng, double *tbar_out)
{
    if (tbar_out)
        *tbar_out = tbar;
    int apply = delta > 0.0;
    if (!apply) {
        double leniency = 1.0 - exp(-c->p.lenient_k * tbar);
        apply = rl_rng_uniform(rng) > leniency;
    }
    if (apply)
        c->applied++;
    else
        c->skipped++;
    return apply;
}
