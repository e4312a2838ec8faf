/* The learner from Python: train() runs drl-train's runs (the same configuration, seeds and
 * code: exp_run over the C simulator), learn() runs the same learner (exp_run, the schemes,
 * coordination) over an environment written in Python, reached through two callables. */
#include "core.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rl/experiment.h"
#include "rl/scheme.h"
#include "sim/rng.h"

/* The arrays train() and learn() return, filled from the episode records of `runs` runs. */
typedef struct {
    PyArrayObject *ret, *agent_ret, *steps, *goal, *gave_up, *explore, *index;
} records_t;

static int records_new(records_t *r, int runs, int episodes, int nagents)
{
    npy_intp d2[2] = {runs, episodes}, d3[3] = {runs, episodes, nagents};
    r->ret = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_FLOAT64);
    r->agent_ret = (PyArrayObject *)PyArray_SimpleNew(3, d3, NPY_FLOAT64);
    r->steps = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_INT32);
    r->goal = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_BOOL);
    r->gave_up = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_BOOL);
    r->explore = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_FLOAT64);
    r->index = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_FLOAT64);
    return r->ret && r->agent_ret && r->steps && r->goal && r->gave_up && r->explore && r->index
               ? 0
               : -1;
}

static void records_free(records_t *r)
{
    Py_XDECREF(r->ret);
    Py_XDECREF(r->agent_ret);
    Py_XDECREF(r->steps);
    Py_XDECREF(r->goal);
    Py_XDECREF(r->gave_up);
    Py_XDECREF(r->explore);
    Py_XDECREF(r->index);
}

static void records_put(records_t *r, int run, int E, int nagents, const exp_episode_t *rec,
                        const double *index)
{
    for (int e = 0; e < E; e++) {
        size_t k = (size_t)run * E + e;
        ((double *)PyArray_DATA(r->ret))[k] = rec[e].global_return;
        for (int i = 0; i < nagents; i++)
            ((double *)PyArray_DATA(r->agent_ret))[k * nagents + i] = rec[e].agent_return[i];
        ((npy_int32 *)PyArray_DATA(r->steps))[k] = rec[e].steps;
        ((npy_bool *)PyArray_DATA(r->goal))[k] = rec[e].goal != 0;
        ((npy_bool *)PyArray_DATA(r->gave_up))[k] = rec[e].gave_up != 0;
        ((double *)PyArray_DATA(r->explore))[k] = rec[e].explore;
        ((double *)PyArray_DATA(r->index))[k] = index ? index[e] : rec[e].global_return;
    }
}

/* The result dict; steals the arrays. */
static PyObject *records_dict(records_t *r, const train_config_t *cfg, PyObject *seeds)
{
    PyObject *names = PyTuple_New(cfg->nagents);
    for (int i = 0; names && i < cfg->nagents; i++)
        PyTuple_SET_ITEM(names, i, PyUnicode_FromString(cfg->agents[i].name));
    if (!names) {
        records_free(r);
        Py_DECREF(seeds);
        return NULL;
    }
    return Py_BuildValue("{s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N}", "global_return", r->ret,
                         "agent_return", r->agent_ret, "steps", r->steps, "goal", r->goal,
                         "gave_up", r->gave_up, "explore", r->explore, "paper_index", r->index,
                         "seeds", seeds, "agents", names);
}

/* A scheme and its scratch for one run of cfg; RL status. */
static int run_setup(const train_config_t *cfg, scheme_t *s, float **scratch)
{
    size_t stride = rbf_padded(&cfg->grid);
    int st = scheme_init(s, cfg->nagents, cfg->agents, cfg->ncmd, stride, &cfg->sarsa);
    if (st == RL_OK && (st = scheme_set_coord(s, &cfg->coord)) != RL_OK)
        scheme_free(s);
    if (st != RL_OK)
        return st;
    *scratch = aligned_alloc(64, 3 * stride * sizeof(float));
    if (!*scratch) {
        scheme_free(s);
        return RL_ERR_NOMEM;
    }
    return RL_OK;
}

/* One run as drl-train's run_pool.c runs it (seed rl_rng_derive(cfg->seed, run)), without the
 * GIL; RL status. */
static int train_run(const problem_t *prob, const train_config_t *cfg, int run,
                     exp_episode_t *rec, double *index, uint64_t *seed)
{
    env_t env;
    void *handle = prob->env_create(cfg, &env);
    if (!handle)
        return RL_ERR_NOMEM;
    scheme_t s;
    float *scratch = NULL;
    int st = run_setup(cfg, &s, &scratch);
    if (st != RL_OK) {
        prob->env_destroy(handle);
        return st;
    }
    *seed = rl_rng_derive(cfg->seed, (uint64_t)run);
    rl_rng_t rng;
    rl_rng_seed(&rng, *seed);
    Py_BEGIN_ALLOW_THREADS
    unsigned fp = core_fp_enter();
    exp_run(&cfg->exp, &env, &cfg->grid, &s, &rng, scratch, rec);
    core_fp_leave(fp);
    Py_END_ALLOW_THREADS
    prob->paper_index(cfg, rec, cfg->exp.episodes, index);
    free(scratch);
    scheme_free(&s);
    prob->env_destroy(handle);
    return RL_OK;
}

PyObject *core_train(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"problem", "scheme", "preset", "seed", "runs", "episodes",
                             "options", NULL};
    const char *problem, *scheme, *preset = "paper";
    unsigned long long seed = 1;
    int runs = 1, episodes = 0;
    PyObject *options = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "ss|sKiiO:train", kwlist, &problem, &scheme,
                                     &preset, &seed, &runs, &episodes, &options))
        return NULL;
    const problem_t *prob;
    train_config_t cfg;
    if (core_configure(problem, scheme, preset, options, &prob, &cfg))
        return NULL;
    if (runs < 1 || runs > 100000 || episodes < 0 || episodes > 10000000) {
        PyErr_Format(PyExc_ValueError, "runs must be in 1..100000 and episodes in 1..10000000");
        return NULL;
    }
    cfg.seed = seed;
    cfg.runs = runs;
    if (episodes)
        cfg.exp.episodes = episodes;
    int E = cfg.exp.episodes;
    records_t r;
    npy_intp nr = runs;
    PyObject *seeds = PyArray_SimpleNew(1, &nr, NPY_UINT64);
    exp_episode_t *rec = calloc((size_t)E, sizeof *rec);
    double *index = calloc((size_t)E, sizeof *index);
    int st = records_new(&r, runs, E, cfg.nagents) || !seeds || !rec || !index ? RL_ERR_NOMEM : 0;
    for (int run = 0; st == RL_OK && run < runs; run++) {
        st = train_run(prob, &cfg, run, rec, index, &((uint64_t *)PyArray_DATA((PyArrayObject *)seeds))[run]);
        if (st == RL_OK)
            records_put(&r, run, E, cfg.nagents, rec, index);
        if (st == RL_OK && PyErr_CheckSignals())
            st = RL_ERR_ARG;
    }
    free(rec);
    free(index);
    if (st != RL_OK) {
        records_free(&r);
        Py_XDECREF(seeds);
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_RuntimeError, "training failed: %s", rl_status_str(st));
        return NULL;
    }
    return records_dict(&r, &cfg, seeds);
}

/* ------------------------------------------------------------ learn(): a Python environment */

/* An env_t whose operations call Python: reset() -> observation; step(actions) -> (obs,
 * global reward, agent rewards, terminated, truncated). The command an agent sets is its
 * action index (component i of agent i), so step receives one index per agent. After the
 * first exception nothing more is called: every later episode ends at its first step and
 * learn() raises the exception. */
typedef struct {
    PyObject *reset, *step;
    int nstate, nagents, max_steps, steps;
    double x[ENV_MAX_STATE];
    int failed;
    unsigned fp; /* the caller's floating-point mode, in force while Python runs */
} pyenv_t;

static int read_obs(pyenv_t *p, PyObject *o)
{
    PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(o, NPY_FLOAT64, 0, 1,
                                                        NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
    if (!a)
        return -1;
    int ok = PyArray_SIZE(a) == p->nstate;
    const double *v = PyArray_DATA(a);
    for (int d = 0; ok && d < p->nstate; d++)
        ok = isfinite(v[d]);
    if (ok)
        memcpy(p->x, v, sizeof(double) * (size_t)p->nstate);
    else
        PyErr_Format(PyExc_ValueError, "the observation must be %d finite numbers", p->nstate);
    Py_DECREF(a);
    return ok ? 0 : -1;
}

static void py_reset(void *self, rl_rng_t *rng)
{
    pyenv_t *p = self;
    (void)rng;
    p->steps = 0;
    if (p->failed)
        return;
    unsigned mine = core_fp_enter();
    core_fp_leave(p->fp);
    PyObject *o = PyObject_CallNoArgs(p->reset);
    p->failed = !o || read_obs(p, o);
    Py_XDECREF(o);
    core_fp_leave(mine);
}

static void py_observe(const void *self, double *x)
{
    const pyenv_t *p = self;
    memcpy(x, p->x, sizeof(double) * (size_t)p->nstate);
}

/* Reads step()'s answer into out; -1 with an exception if it is malformed. */
static int read_step(pyenv_t *p, PyObject *res, env_step_t *out)
{
    PyObject *obs, *agent;
    double r;
    int term, trunc;
    if (!PyTuple_Check(res) ||
        !PyArg_ParseTuple(res, "OdOpp;step must return (obs, reward, agent rewards, "
                               "terminated, truncated)",
                          &obs, &r, &agent, &term, &trunc))
        return -1;
    if (read_obs(p, obs))
        return -1;
    PyObject *seq = PySequence_Fast(agent, "agent rewards must be a sequence");
    if (!seq)
        return -1;
    int ok = PySequence_Fast_GET_SIZE(seq) == p->nagents;
    for (int i = 0; ok && i < p->nagents; i++) {
        out->agent_reward[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
        ok = !PyErr_Occurred();
    }
    Py_DECREF(seq);
    if (!ok) {
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_ValueError, "step must return %d agent rewards", p->nagents);
        return -1;
    }
    out->reward = r;
    /* A truncation at the learner's own step cap ends the episode there with a bootstrapped
     * update (as drl-train's cap does); an earlier one can only end it as a terminal step. */
    out->terminal = term || (trunc && p->steps < p->max_steps);
    out->goal = term;
    return 0;
}

static void py_step(void *self, const double *cmd, rl_rng_t *rng, env_step_t *out)
{
    pyenv_t *p = self;
    (void)rng;
    p->steps++;
    if (p->failed) {
        out->terminal = 1;
        return;
    }
    unsigned mine = core_fp_enter();
    core_fp_leave(p->fp);
    PyObject *acts = PyTuple_New(p->nagents);
    for (int i = 0; acts && i < p->nagents; i++)
        PyTuple_SET_ITEM(acts, i, PyLong_FromLong((long)cmd[i]));
    PyObject *res = acts ? PyObject_CallOneArg(p->step, acts) : NULL;
    p->failed = !res || read_step(p, res, out);
    if (p->failed)
        out->terminal = 1;
    Py_XDECREF(acts);
    Py_XDECREF(res);
    core_fp_leave(mine);
}

static const env_ops_t py_ops = {py_reset, py_observe, py_step};

/* Reads a sequence of n doubles (n <= max) into v; returns n or -1. */
static int doubles(PyObject *o, double *v, int max, const char *what)
{
    PyObject *seq = PySequence_Fast(o, what);
    if (!seq)
        return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    if (n < 1 || n > max) {
        PyErr_Format(PyExc_ValueError, "%s: %zd values (1..%d wanted)", what, n, max);
        Py_DECREF(seq);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++)
        v[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
    Py_DECREF(seq);
    return PyErr_Occurred() ? -1 : (int)n;
}

/* The scheme of learn(): agents (one per entry of nactions), grid and learning settings. */
static int learn_config(train_config_t *cfg, PyObject *low, PyObject *high, PyObject *cores,
                        PyObject *nactions, const char *scheme, int own_rewards)
{
    double lo[RBF_MAX_DIMS], hi[RBF_MAX_DIMS], nc[RBF_MAX_DIMS], na[RL_MAX_AGENTS];
    int d = doubles(low, lo, RBF_MAX_DIMS, "low"), dh = doubles(high, hi, RBF_MAX_DIMS, "high");
    int dc = doubles(cores, nc, RBF_MAX_DIMS, "cores"), m = doubles(nactions, na, RL_MAX_AGENTS,
                                                                    "nactions");
    if (d < 0 || dh < 0 || dc < 0 || m < 0)
        return -1;
    if (dh != d || dc != d) {
        PyErr_SetString(PyExc_ValueError, "low, high and cores must have one value per dimension");
        return -1;
    }
    rbf_grid_init(&cfg->grid);
    for (int k = 0; k < d; k++)
        if (!(isfinite(lo[k]) && isfinite(hi[k]) && hi[k] > lo[k]) || nc[k] < 2 ||
            nc[k] > RBF_MAX_CORES ||
            rbf_grid_add_uniform(&cfg->grid, (int)nc[k], lo[k], hi[k], 0.5) != RL_OK) {
            PyErr_Format(PyExc_ValueError,
                         "dimension %d: finite low < high and 2..%d cores wanted (have %g, %g, %g)",
                         k, RBF_MAX_CORES, lo[k], hi[k], nc[k]);
            return -1;
        }
    int kind = coord_kind_parse(scheme);
    if (kind < 0 && strcmp(scheme, "crl")) {
        PyErr_Format(PyExc_ValueError,
                     "scheme must be crl, drl, drl-ca, drl-ca-inc or drl-lenient, not '%s'", scheme);
        return -1;
    }
    if ((kind < 0) != (m == 1)) {
        PyErr_Format(PyExc_ValueError, "scheme %s with %d agents: crl takes one, the drl schemes "
                     "several", scheme, m);
        return -1;
    }
    cfg->coord = coord_defaults(kind < 0 ? COORD_INDEPENDENT : (coord_kind_t)kind);
    cfg->nagents = cfg->ncmd = m;
    for (int i = 0; i < m; i++) {
        if (na[i] < 2 || na[i] > RL_MAX_ACTIONS) {
            PyErr_Format(PyExc_ValueError, "agent %d: 2..%d actions wanted, not %g", i,
                         RL_MAX_ACTIONS, na[i]);
            return -1;
        }
        problem_agent_1d(&cfg->agents[i], kind < 0 ? "joint" : "agent", (int)na[i], i,
                         own_rewards && kind >= 0 ? i : -1);
        for (int a = 0; a < (int)na[i]; a++)
            cfg->agents[i].value[a][0] = a;
    }
    return d;
}

PyObject *core_learn(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"reset", "step", "low", "high", "cores", "nactions", "scheme",
                             "episodes", "max_steps", "seed", "own_rewards", "alpha", "lam",
                             "gamma", "trace", "explore", "epsilon", "epsilon_decay", "tau0",
                             "dec", NULL};
    PyObject *reset, *step, *low, *high, *cores, *nactions;
    const char *scheme, *trace = "accumulate", *explore = "egreedy";
    int episodes, max_steps, own = 1;
    unsigned long long seed = 1;
    double alpha = 0.2, lam = 0.9, gamma = 0.99, eps = 0.05, eps_dec = 0.99, tau0 = 1.0,
           dec = 5.0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOOOOOsii|Kpdddssdddd:learn", kwlist, &reset,
                                     &step, &low, &high, &cores, &nactions, &scheme, &episodes,
                                     &max_steps, &seed, &own, &alpha, &lam, &gamma, &trace,
                                     &explore, &eps, &eps_dec, &tau0, &dec))
        return NULL;
    if (!PyCallable_Check(reset) || !PyCallable_Check(step)) {
        PyErr_SetString(PyExc_TypeError, "reset and step must be callables");
        return NULL;
    }
    int replace = !strcmp(trace, "replace"), softmax = !strcmp(explore, "softmax");
    if ((!replace && strcmp(trace, "accumulate")) || (!softmax && strcmp(explore, "egreedy")) ||
        episodes < 1 || max_steps < 1 || !(alpha > 0) || !(lam >= 0 && lam <= 1) ||
        !(gamma >= 0 && gamma <= 1)) {
        PyErr_SetString(PyExc_ValueError,
                        "trace accumulate|replace, explore egreedy|softmax, episodes and "
                        "max_steps >= 1, alpha > 0, lam and gamma in [0, 1] wanted");
        return NULL;
    }
    train_config_t cfg;
    memset(&cfg, 0, sizeof cfg);
    int nstate = learn_config(&cfg, low, high, cores, nactions, scheme, own);
    if (nstate < 0)
        return NULL;
    cfg.sarsa = (sarsa_params_t){.alpha = alpha, .gamma = gamma, .lambda = lam,
                                 .trace = replace ? SARSA_TRACE_REPLACE : SARSA_TRACE_ACCUMULATE};
    cfg.exp = (exp_config_t){.episodes = episodes, .max_steps = max_steps,
                             .explore = softmax ? EXPLORE_SOFTMAX : EXPLORE_EGREEDY,
                             .epsilon0 = eps, .epsilon_decay = eps_dec, .tau0 = tau0,
                             .tau_dec = dec};
    pyenv_t p = {.reset = reset, .step = step, .nstate = nstate, .nagents = cfg.nagents,
                 .max_steps = max_steps};
    env_t env = {&py_ops, &p, nstate, cfg.nagents, cfg.nagents};
    scheme_t s;
    float *scratch = NULL;
    records_t r;
    npy_intp one = 1;
    PyObject *seeds = PyArray_SimpleNew(1, &one, NPY_UINT64);
    exp_episode_t *rec = calloc((size_t)episodes, sizeof *rec);
    int st = records_new(&r, 1, episodes, cfg.nagents) || !seeds || !rec ? RL_ERR_NOMEM : RL_OK;
    if (st == RL_OK && (st = run_setup(&cfg, &s, &scratch)) == RL_OK) {
        rl_rng_t rng;
        rl_rng_seed(&rng, seed);
        *(uint64_t *)PyArray_DATA((PyArrayObject *)seeds) = seed;
        p.fp = core_fp_enter();
        exp_run(&cfg.exp, &env, &cfg.grid, &s, &rng, scratch, rec);
        core_fp_leave(p.fp);
        free(scratch);
        scheme_free(&s);
        if (!p.failed)
            records_put(&r, 0, episodes, cfg.nagents, rec, NULL);
    }
    free(rec);
    if (st != RL_OK || p.failed) {
        records_free(&r);
        Py_XDECREF(seeds);
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_RuntimeError, "learning failed: %s", rl_status_str(st));
        return NULL;
    }
    return records_dict(&r, &cfg, seeds);
}
