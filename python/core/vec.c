/* decrl._core.VecEnv: N C simulators of one configuration stepped in one call: actions in,
 * observations, rewards and flags out as NumPy arrays, with Gymnasium's next-step autoreset
 * (an environment whose episode ended at the previous call is reset by this one instead of
 * stepped: its reward 0, both flags false, its observation the new episode's first). */
#include "core.h"

#include <stdlib.h>
#include <string.h>

#include "rl/scheme.h"
#include "sim/mcar3d.h"
#include "sim/rng.h"

typedef struct {
    void *handle;
    env_t env;
    rl_rng_t rng;
    int steps;
    int pending_reset; /* ended at the previous call */
} vec_slot_t;

typedef struct {
    PyObject_HEAD
    const problem_t *prob;
    train_config_t cfg;
    int n, nstate;
    vec_slot_t *slot;
    scheme_t cmdmap; /* only nagents, ncmd and the one agent's spec: for scheme_command */
    double cmd[RL_MAX_ACTIONS][ENV_MAX_CMD]; /* the command of each action */
    double car_cmd[RL_MAX_ACTIONS][2]; /* mountain car: each action's command, mcar3d_command'ed */
    int reward_index;
    double lo[ENV_MAX_STATE], hi[ENV_MAX_STATE];
} core_vec_t;

static void vec_release(core_vec_t *v)
{
    for (int i = 0; v->slot && i < v->n; i++)
        if (v->slot[i].handle)
            v->prob->env_destroy(v->slot[i].handle);
    free(v->slot);
    v->slot = NULL;
    v->n = 0;
}

static void vec_dealloc(core_vec_t *v)
{
    vec_release(v);
    Py_TYPE(v)->tp_free((PyObject *)v);
}

static int vec_init(core_vec_t *v, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"problem", "scheme", "num_envs", "preset", "options", NULL};
    const char *problem, *scheme, *preset = "paper";
    int n;
    PyObject *options = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "ssi|sO:VecEnv", kwlist, &problem, &scheme, &n,
                                     &preset, &options))
        return -1;
    vec_release(v);
    if (n < 1 || n > 1 << 24) {
        PyErr_Format(PyExc_ValueError, "num_envs must be in 1..%d, not %d", 1 << 24, n);
        return -1;
    }
    if (core_configure(problem, scheme, preset, options, &v->prob, &v->cfg))
        return -1;
    if (v->cfg.nagents != 1) {
        PyErr_Format(PyExc_ValueError, "VecEnv takes a one-agent scheme (%s has %d agents)",
                     scheme, v->cfg.nagents);
        return -1;
    }
    v->slot = calloc((size_t)n, sizeof *v->slot);
    if (!v->slot) {
        PyErr_NoMemory();
        return -1;
    }
    v->n = n;
    for (int i = 0; i < n; i++) {
        v->slot[i].handle = v->prob->env_create(&v->cfg, &v->slot[i].env);
        if (!v->slot[i].handle) {
            vec_release(v);
            PyErr_Format(PyExc_MemoryError, "cannot create %s simulator %d", problem, i);
            return -1;
        }
        rl_rng_seed(&v->slot[i].rng, (uint64_t)i);
    }
    v->nstate = v->slot[0].env.nstate;
    if (core_obs_bounds(v->prob, &v->slot[0].env, v->slot[0].handle, v->lo, v->hi)) {
        vec_release(v);
        return -1;
    }
    memset(&v->cmdmap, 0, sizeof v->cmdmap);
    v->cmdmap.nagents = 1;
    v->cmdmap.ncmd = v->cfg.ncmd;
    v->cmdmap.agent[0].spec = v->cfg.agents[0];
    v->reward_index = v->cfg.agents[0].reward_index;
    for (int a = 0; a < v->cfg.agents[0].nactions; a++)
        scheme_command(&v->cmdmap, &a, v->cmd[a]);
    if (v->prob == &problem_mcar3d) {
        const mcar3d_t *car = v->slot[0].handle;
        for (int a = 0; a < v->cfg.agents[0].nactions; a++) {
            v->car_cmd[a][0] = v->cmd[a][0];
            v->car_cmd[a][1] = v->cmd[a][1];
            mcar3d_command(&car->p, &v->car_cmd[a][0], &v->car_cmd[a][1]);
        }
    }
    return 0;
}

static int vec_ready(core_vec_t *v)
{
    if (!v->slot) {
        PyErr_SetString(PyExc_RuntimeError, "VecEnv.__init__ was not called");
        return -1;
    }
    return 0;
}

/* An array of n items of type t from obj (a new reference), or NULL with the reason. */
static PyArrayObject *as_array(PyObject *obj, int type, npy_intp n, const char *what)
{
    PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(obj, type, 0, 1,
                                                        NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
    if (!a)
        return NULL;
    if (PyArray_SIZE(a) != n) {
        PyErr_Format(PyExc_ValueError, "%s: %zd values for %zd environments", what,
                     (Py_ssize_t)PyArray_SIZE(a), (Py_ssize_t)n);
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* rng_seed(seeds): one 64-bit seed per environment (an array of num_envs integers). */
static PyObject *vec_seed(core_vec_t *v, PyObject *seeds)
{
    if (vec_ready(v))
        return NULL;
    PyArrayObject *a = as_array(seeds, NPY_UINT64, v->n, "seed");
    if (!a)
        return NULL;
    const npy_uint64 *s = PyArray_DATA(a);
    for (int i = 0; i < v->n; i++)
        rl_rng_seed(&v->slot[i].rng, s[i]);
    Py_DECREF(a);
    Py_RETURN_NONE;
}

static PyObject *new_obs(core_vec_t *v)
{
    npy_intp dims[2] = {v->n, v->nstate};
    return PyArray_SimpleNew(2, dims, NPY_FLOAT64);
}

static void reset_slot(vec_slot_t *s)
{
    s->env.ops->reset(s->env.self, &s->rng);
    s->steps = 0;
    s->pending_reset = 0;
}

/* reset(mask=None) -> observations (num_envs, nstate): resets every environment, or those
 * where the boolean array mask is true (the others keep their episodes). */
static PyObject *vec_reset(core_vec_t *v, PyObject *args)
{
    PyObject *mask_obj = Py_None;
    if (vec_ready(v) || !PyArg_ParseTuple(args, "|O:reset", &mask_obj))
        return NULL;
    PyArrayObject *mask = NULL;
    if (mask_obj != Py_None && !(mask = as_array(mask_obj, NPY_BOOL, v->n, "reset mask")))
        return NULL;
    const npy_bool *m = mask ? PyArray_DATA(mask) : NULL;
    PyObject *obs = new_obs(v);
    if (obs) {
        double *o = PyArray_DATA((PyArrayObject *)obs);
        unsigned fp = core_fp_enter();
        for (int i = 0; i < v->n; i++) {
            vec_slot_t *s = &v->slot[i];
            if (!m || m[i])
                reset_slot(s);
            s->env.ops->observe(s->env.self, o + (size_t)i * v->nstate);
        }
        core_fp_leave(fp);
    }
    Py_XDECREF(mask);
    return obs;
}

/* The mountain car's loop: the simulator's own step (mcar3d_step's two halves, the command's
 * normalisation done once per action at construction) and state, without the env_t
 * indirection (the vector environment's speed is this loop's); the rewards mcar3d_reward's. */
static void step_mcar3d(core_vec_t *v, const npy_int64 *act, double *o, double *rew,
                        npy_bool *term, npy_bool *trunc)
{
    const int max_steps = v->cfg.exp.max_steps;
    const int ri = v->reward_index;
    for (int i = 0; i < v->n; i++) {
        vec_slot_t *s = &v->slot[i];
        mcar3d_t *car = s->handle;
        if (s->pending_reset) {
            reset_slot(s);
            rew[i] = 0.0;
            term[i] = trunc[i] = 0;
        } else {
            const double *c = v->car_cmd[act[i]];
            int goals = mcar3d_advance(car, c[0], c[1]);
            s->steps++;
            term[i] = goals == MCAR3D_GOAL_BOTH;
            trunc[i] = !term[i] && s->steps >= max_steps;
            rew[i] = mcar3d_reward(goals, ri);
            s->pending_reset = term[i] || trunc[i];
        }
        double *x = o + (size_t)i * 4;
        x[0] = car->x;
        x[1] = car->xdot;
        x[2] = car->y;
        x[3] = car->ydot;
    }
}

/* The loop of step(): every environment once (stepped, or reset if its episode ended). */
static int step_all(core_vec_t *v, const npy_int64 *act, double *o, double *rew, npy_bool *term,
                    npy_bool *trunc)
{
    const int nactions = v->cmdmap.agent[0].spec.nactions;
    for (int i = 0; i < v->n; i++)
        if (act[i] < 0 || act[i] >= nactions) {
            PyErr_Format(PyExc_ValueError, "action %lld of environment %d is outside 0..%d",
                         (long long)act[i], i, nactions - 1);
            return -1;
        }
    unsigned fp = core_fp_enter();
    if (v->prob == &problem_mcar3d) {
        step_mcar3d(v, act, o, rew, term, trunc);
        core_fp_leave(fp);
        return 0;
    }
    for (int i = 0; i < v->n; i++) {
        vec_slot_t *s = &v->slot[i];
        if (s->pending_reset) {
            reset_slot(s);
            rew[i] = 0.0;
            term[i] = trunc[i] = 0;
        } else {
            env_step_t out;
            memset(&out, 0, sizeof out);
            s->env.ops->step(s->env.self, v->cmd[act[i]], &s->rng, &out);
            s->steps++;
            int cap = core_timed_out(v->prob, s->handle);
            term[i] = out.terminal && !cap;
            trunc[i] = !term[i] && (cap || s->steps >= v->cfg.exp.max_steps);
            rew[i] = v->reward_index < 0 ? out.reward : out.agent_reward[v->reward_index];
            s->pending_reset = term[i] || trunc[i];
        }
        s->env.ops->observe(s->env.self, o + (size_t)i * v->nstate);
    }
    core_fp_leave(fp);
    return 0;
}

/* step(actions) -> (obs, rewards, terminated, truncated, {}) for num_envs actions. */
static PyObject *vec_step(core_vec_t *v, PyObject *actions)
{
    if (vec_ready(v))
        return NULL;
    PyArrayObject *a = as_array(actions, NPY_INT64, v->n, "actions");
    if (!a)
        return NULL;
    npy_intp n = v->n;
    PyObject *obs = new_obs(v), *rew = PyArray_SimpleNew(1, &n, NPY_FLOAT64),
             *term = PyArray_SimpleNew(1, &n, NPY_BOOL), *trunc = PyArray_SimpleNew(1, &n, NPY_BOOL);
    PyObject *info = PyDict_New();
    PyObject *res = NULL;
    if (obs && rew && term && trunc && info &&
        step_all(v, PyArray_DATA(a), PyArray_DATA((PyArrayObject *)obs),
                 PyArray_DATA((PyArrayObject *)rew), PyArray_DATA((PyArrayObject *)term),
                 PyArray_DATA((PyArrayObject *)trunc)) == 0)
        res = PyTuple_Pack(5, obs, rew, term, trunc, info);
    Py_DECREF(a);
    Py_XDECREF(obs);
    Py_XDECREF(rew);
    Py_XDECREF(term);
    Py_XDECREF(trunc);
    Py_XDECREF(info);
    return res;
}

static PyObject *vec_bounds(core_vec_t *v, PyObject *unused)
{
    if (vec_ready(v))
        return NULL;
    npy_intp n = v->nstate;
    PyObject *lo = PyArray_SimpleNew(1, &n, NPY_FLOAT64), *hi = PyArray_SimpleNew(1, &n, NPY_FLOAT64);
    if (!lo || !hi) {
        Py_XDECREF(lo);
        Py_XDECREF(hi);
        return NULL;
    }
    memcpy(PyArray_DATA((PyArrayObject *)lo), v->lo, sizeof(double) * (size_t)n);
    memcpy(PyArray_DATA((PyArrayObject *)hi), v->hi, sizeof(double) * (size_t)n);
    return Py_BuildValue("(NNi)", lo, hi, v->cfg.agents[0].nactions);
}

static PyMethodDef vec_methods[] = {
    {"rng_seed", (PyCFunction)vec_seed, METH_O, "rng_seed(seeds): one 64-bit seed per environment"},
    {"reset", (PyCFunction)vec_reset, METH_VARARGS,
     "reset(mask=None) -> observations (num_envs, nstate)"},
    {"step", (PyCFunction)vec_step, METH_O,
     "step(actions) -> (obs, rewards, terminated, truncated, {}), next-step autoreset"},
    {"bounds", (PyCFunction)vec_bounds, METH_NOARGS,
     "bounds() -> (observation low, high, number of actions)"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject core_vec_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "decrl._core.VecEnv",
    .tp_basicsize = sizeof(core_vec_t),
    .tp_dealloc = (destructor)vec_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "VecEnv(problem, scheme, num_envs, preset='paper', options=None): num_envs C "
              "simulators stepped in one call",
    .tp_methods = vec_methods,
    .tp_init = (initproc)vec_init,
    .tp_new = PyType_GenericNew,
};

int core_vec_add(PyObject *m)
{
    if (PyType_Ready(&core_vec_type) < 0)
        return -1;
    Py_INCREF(&core_vec_type);
    return PyModule_AddObject(m, "VecEnv", (PyObject *)&core_vec_type);
}
