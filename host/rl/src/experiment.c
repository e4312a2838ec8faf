#include "rl/experiment.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "rl/select.h"

static int choose(const exp_config_t *cfg, const double *q, int n, double explore,
                  rl_rng_t *rng)
{
    if (cfg->explore == EXPLORE_SOFTMAX)
        return select_softmax(q, n, explore, rng);
    return select_egreedy(q, n, explore, rng);
}

/* CA: the probability p_m with which an agent chose action a from values q (rl/coord.h). */
static double ca_prob(const exp_config_t *cfg, const coord_t *co, const double *q, int n,
                      double explore, int a, rl_rng_t *rng)
{
    if (co->p.ca_prob == CA_PROB_BOLTZMANN)
        return coord_prob_boltzmann_draw(q, n, co->p.ca_tau, rng);
    if (cfg->explore == EXPLORE_SOFTMAX)
        return coord_prob_softmax(q, n, explore, a);
    return coord_prob_egreedy(q, n, explore, a);
}

static double agent_reward(const scheme_agent_t *ag, const env_step_t *out)
{
    return ag->spec.reward_index < 0 ? out->reward : out->agent_reward[ag->spec.reward_index];
}

static double explore_in_force(const exp_config_t *cfg, int episode)
{
    if (cfg->explore == EXPLORE_SOFTMAX)
        return cfg->tau_schedule == TAU_SCHEDULE_AUTHORS
                   ? select_tau_schedule(cfg->tau0, -log(0.05) * cfg->tau_dec, episode,
                                         cfg->episodes)
                   : select_tau_schedule(cfg->tau0, cfg->tau_dec, episode, cfg->episodes);
    return select_epsilon_schedule(cfg->epsilon0, cfg->epsilon_decay, episode);
}

/* The features of one state in the form the learners take: the dense vector (RBF_GAUSS, or
 * learners without sparse traces) or the active list (compact kinds with sparse learners). */
typedef struct {
    float *phi;
    double qs;
    rbf_active_t *act;
} feat_state_t;

static void feat_observe(const rbf_grid_t *grid, const double *x, feat_state_t *f)
{
    if (f->act) {
        rbf_active(grid, x, f->act);
        f->qs = f->act->q_scale;
    } else {
        f->qs = rbf_features(grid, x, f->phi);
    }
}

static void feat_values(const sarsa_t *l, const feat_state_t *f, double *q)
{
    if (f->act)
        sarsa_values_sparse(l, f->act, q);
    else
        sarsa_values(l, f->phi, f->qs, q);
}

/* One learner's update of the transition from f0; returns Q(f1, a1) under the new weights,
 * and if f2 is given, its values under them into q2. */
static double feat_update(sarsa_t *l, const feat_state_t *f0, int a, double delta,
                          const feat_state_t *f1, int a1, const feat_state_t *f2, double *q2)
{
    if (f0->act) {
        /* Sparse: only the one value of f1 that SARSA's next TD error needs. */
        sarsa_update_sparse(l, f0->act, a, delta, 0, NULL, NULL);
        if (f2)
            sarsa_values_sparse(l, f2->act, q2);
        return sarsa_value_sparse(l, f1->act, a1);
    }
    double q_look[2][SARSA_MAX_ACTIONS];
    const float *look[2] = {f1->phi, f2 ? f2->phi : NULL};
    double look_scale[2] = {f1->qs, f2 ? f2->qs : 1.0};
    sarsa_update(l, f0->phi, f0->qs, a, delta, f2 ? 2 : 1, look, look_scale, q_look);
    if (f2)
        memcpy(q2, q_look[1], (size_t)l->nactions * sizeof q_look[1][0]);
    return q_look[0][a1];
}

static int lenient_visit(coord_t *co, int m, const feat_state_t *f, int a, double delta,
                         rl_rng_t *rng)
{
    return f->act ? coord_lenient_visit_sparse(co, m, f->act, a, delta, rng, NULL)
                  : coord_lenient_visit(co, m, f->phi, a, delta, rng, NULL);
}

/* One learning episode, software-pipelined: the environment step for the next action is taken
 * before the weight update of the current transition (the step does not depend on the
 * weights), so the update's single pass over the weights also yields the values the next
 * step needs: Q(s', .) for the next TD error and Q(s'', .) for the next action choice.
 * Per step and agent that is one pass over the weights instead of two.
 *
 * fs[0..2] are three feature states, rotated: s_t, s_{t+1}, s_{t+2}. Returns env steps. */
static int learn_episode(const exp_config_t *cfg, env_t *env, const rbf_grid_t *grid,
                         scheme_t *s, rl_rng_t *rng, feat_state_t fs[3], int step_limit,
                         double explore, exp_episode_t *rec)
{
    double x[ENV_MAX_STATE], cmd[ENV_MAX_CMD];
    double q_next[RL_MAX_AGENTS][SARSA_MAX_ACTIONS]; /* Q(s_{t+1}, .), old weights */
    double q_sa[RL_MAX_AGENTS];                      /* Q(s_t, a_t), current weights */
    int a[RL_MAX_AGENTS], a_next[RL_MAX_AGENTS];
    feat_state_t *f0 = &fs[0], *f1 = &fs[1], *f2 = &fs[2];
    f2->qs = 1.0;
    env_step_t out, out_next;
    coord_t *co = &s->coord;
    int ca = co->p.kind == COORD_CA_DEC || co->p.kind == COORD_CA_INC;
    int lenient = co->p.kind == COORD_LENIENT && co->temp[0] != NULL;
    double prob[RL_MAX_AGENTS];
    int nact[RL_MAX_AGENTS];
    double sigma = ca ? co->p.ca_sigma0 : 1.0, sigma_next = sigma;
    for (int i = 0; i < s->nagents; i++)
        nact[i] = s->agent[i].learner.nactions;

    memset(rec, 0, sizeof *rec);
    rec->explore = explore;
    for (int i = 0; i < s->nagents; i++)
        sarsa_reset_traces(&s->agent[i].learner);
    env->ops->reset(env->self, rng);
    env->ops->observe(env->self, x);
    feat_observe(grid, x, f0);
    for (int i = 0; i < s->nagents; i++) {
        sarsa_t *l = &s->agent[i].learner;
        double q[SARSA_MAX_ACTIONS];
        feat_values(l, f0, q);
        a[i] = choose(cfg, q, l->nactions, explore, rng);
        q_sa[i] = q[a[i]];
    }
    /* The first transition, and the values of its successor under the initial weights. */
    memset(&out, 0, sizeof out);
    scheme_command(s, a, cmd);
    env->ops->step(env->self, cmd, rng, &out);
    int steps = 1;
    env->ops->observe(env->self, x);
    feat_observe(grid, x, f1);
    for (int i = 0; i < s->nagents; i++)
        feat_values(&s->agent[i].learner, f1, q_next[i]);

    for (int first = 1;; first = 0) {
        /* Transition t: (s_t, a_t) -> r_t, s_{t+1}; choose a_{t+1} from the old weights. */
        rec->global_return += out.reward;
        for (int i = 0; i < s->nagents; i++)
            a_next[i] = choose(cfg, q_next[i], s->agent[i].learner.nactions, explore, rng);
        if (ca) {
            /* The sigma of a_{t+1}: used by the next transition's update (one step of lag). */
            for (int i = 0; i < s->nagents; i++)
                prob[i] = ca_prob(cfg, co, q_next[i], nact[i], explore, a_next[i], rng);
            sigma_next = coord_ca_sigma(&co->p, prob, nact, s->nagents);
        }
        int more = !out.terminal && steps < step_limit;
        if (more) {
            memset(&out_next, 0, sizeof out_next);
            scheme_command(s, a_next, cmd);
            env->ops->step(env->self, cmd, rng, &out_next);
            steps++;
            env->ops->observe(env->self, x);
            feat_observe(grid, x, f2);
        }
        for (int i = 0; i < s->nagents; i++) {
            scheme_agent_t *ag = &s->agent[i];
            sarsa_t *l = &ag->learner;
            double r = agent_reward(ag, &out);
            rec->agent_return[i] += r;
            double boot = (out.terminal && !cfg->terminal_bootstrap) ? 0.0 : l->p.gamma;
            double delta = r + boot * q_next[i][a_next[i]] - q_sa[i];
            if (first && cfg->zero_first_update)
                delta = 0.0;
            const feat_state_t *look2 = more ? f2 : NULL;
            if (lenient && !lenient_visit(co, i, f0, a[i], delta, rng)) {
                /* Skipped: weights unchanged, one ordinary trace step. */
                sarsa_double_t dt = l->p.double_trace;
                l->p.double_trace = SARSA_DOUBLE_OFF;
                q_sa[i] = feat_update(l, f0, a[i], 0.0, f1, a_next[i], look2, q_next[i]);
                l->p.double_trace = dt;
            } else {
                q_sa[i] = feat_update(l, f0, a[i], sigma * delta, f1, a_next[i], look2, q_next[i]);
            }
            a[i] = a_next[i];
        }
        sigma = sigma_next;
        if (!more) {
            rec->goal = out.terminal && out.goal;
            break;
        }
        feat_state_t *t = f0;
        f0 = f1;
        f1 = f2;
        f2 = t;
        out = out_next;
    }
    /* A sparse learner's float weights take its pending steps (rl/sarsa.h). */
    for (int i = 0; i < s->nagents; i++)
        if (s->agent[i].learner.p.sparse_traces)
            sarsa_reset_traces(&s->agent[i].learner);
    rec->steps = steps;
    return steps;
}

long exp_run(const exp_config_t *cfg, env_t *env, const rbf_grid_t *grid, scheme_t *s,
             rl_rng_t *rng, float *scratch, exp_episode_t *records)
{
    return exp_run_cb(cfg, env, grid, s, rng, scratch, records, NULL, NULL);
}

long exp_run_cb(const exp_config_t *cfg, env_t *env, const rbf_grid_t *grid, scheme_t *s,
                rl_rng_t *rng, float *scratch, exp_episode_t *records, exp_episode_cb_t cb,
                void *ctx)
{
    size_t stride = rbf_padded(grid);
    /* Learners with sparse traces take the active lists; the scratch vectors are then unused. */
    rbf_active_t act[3];
    int sparse = s->agent[0].learner.p.sparse_traces;
    assert(!sparse || grid->kind != RBF_GAUSS || grid->nfeatures <= RBF_MAX_ACTIVE);
    feat_state_t fs[3];
    for (int k = 0; k < 3; k++)
        fs[k] = (feat_state_t){scratch + k * stride, 1.0, sparse ? &act[k] : NULL};
    long total = 0;
    for (int e = 0; e < cfg->episodes; e++) {
        double explore = explore_in_force(cfg, e);
        int gave_up = cfg->giveup_total_steps > 0 && total > cfg->giveup_total_steps;
        total += learn_episode(cfg, env, grid, s, rng, fs, gave_up ? 1 : cfg->max_steps,
                               explore, &records[e]);
        if (gave_up) {
            /* The authors' guard: a run that has not converged is scored as the worst case. */
            exp_episode_t *r = &records[e];
            r->gave_up = 1;
            r->goal = 0;
            r->steps = cfg->max_steps;
            r->global_return = -(double)cfg->max_steps;
            for (int i = 0; i < s->nagents; i++)
                r->agent_return[i] = -(double)cfg->max_steps;
        }
        if (cb)
            cb(ctx, e, &records[e]);
    }
    return total;
}

exp_episode_t exp_greedy_episode(const exp_config_t *cfg, env_t *env, const rbf_grid_t *grid,
                                 const scheme_t *s, rl_rng_t *rng, float *scratch,
                                 exp_step_cb_t cb, void *ctx)
{
    exp_episode_t rec;
    memset(&rec, 0, sizeof rec);
    double x[ENV_MAX_STATE], cmd[ENV_MAX_CMD], q[RL_MAX_ACTIONS];
    int a[RL_MAX_AGENTS];
    env->ops->reset(env->self, rng);
    if (cb)
        cb(ctx, 0, NULL, NULL);
    /* A compact kind is evaluated through its active list whatever the learners' traces. */
    rbf_active_t act;
    feat_state_t f = {scratch, 1.0, grid->kind != RBF_GAUSS ? &act : NULL};
    for (int steps = 1; steps <= cfg->max_steps; steps++) {
        env->ops->observe(env->self, x);
        feat_observe(grid, x, &f);
        for (int i = 0; i < s->nagents; i++) {
            const sarsa_t *l = &s->agent[i].learner;
            feat_values(l, &f, q);
            a[i] = select_greedy(q, l->nactions, rng);
        }
        scheme_command(s, a, cmd);
        env_step_t out;
        memset(&out, 0, sizeof out);
        env->ops->step(env->self, cmd, rng, &out);
        rec.steps = steps;
        rec.global_return += out.reward;
        for (int i = 0; i < s->nagents; i++)
            rec.agent_return[i] += agent_reward(&s->agent[i], &out);
        if (cb)
            cb(ctx, steps, cmd, &out);
        if (out.terminal) {
            rec.goal = out.goal;
            break;
        }
    }
    return rec;
}
