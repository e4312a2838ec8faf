/* decrl._core.Env: one C simulator of a problem as drl-train configures it, stepped one call
 * per step (the whole Gymnasium 5-tuple, or the per-agent rewards for PettingZoo). */
#include "core.h"

#include <string.h>

#include "rl/scheme.h"
#include "sim/ballpush.h"
#include "sim/dribbling.h"
#include "sim/rng.h"

typedef struct {
    PyObject_HEAD
    const problem_t *prob;
    train_config_t cfg;
    void *handle;          /* the simulator (prob->env_destroy frees it) */
    env_t env;
    rl_rng_t rng;
    scheme_t cmdmap;       /* only nagents, ncmd and the agents' specs: for scheme_command */
    int steps, ended;      /* of the current episode; ended: terminated or truncated */
    int started;           /* reset was called */
    env_step_t last;       /* the last step's rewards */
    double lo[ENV_MAX_STATE], hi[ENV_MAX_STATE];
} core_env_t;

static void env_release(core_env_t *e)
{
    if (e->handle)
        e->prob->env_destroy(e->handle);
    e->handle = NULL;
}

static void env_dealloc(core_env_t *e)
{
    env_release(e);
    Py_TYPE(e)->tp_free((PyObject *)e);
}

static int env_init(core_env_t *e, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"problem", "scheme", "preset", "options", NULL};
    const char *problem, *scheme, *preset = "paper";
    PyObject *options = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "ss|sO:Env", kwlist, &problem, &scheme, &preset,
                                     &options))
        return -1;
    env_release(e);
    if (core_configure(problem, scheme, preset, options, &e->prob, &e->cfg))
        return -1;
    e->handle = e->prob->env_create(&e->cfg, &e->env);
    if (!e->handle) {
        PyErr_Format(PyExc_MemoryError, "cannot create the %s simulator", problem);
        return -1;
    }
    if (core_obs_bounds(e->prob, &e->env, e->handle, e->lo, e->hi)) {
        env_release(e);
        return -1;
    }
    memset(&e->cmdmap, 0, sizeof e->cmdmap);
    e->cmdmap.nagents = e->cfg.nagents;
    e->cmdmap.ncmd = e->cfg.ncmd;
    for (int i = 0; i < e->cfg.nagents; i++)
        e->cmdmap.agent[i].spec = e->cfg.agents[i];
    rl_rng_seed(&e->rng, 0);
    e->steps = e->ended = e->started = 0;
    return 0;
}

static int env_ready(core_env_t *e)
{
    if (!e->handle) {
        PyErr_SetString(PyExc_RuntimeError, "Env.__init__ was not called");
        return -1;
    }
    return 0;
}

static PyObject *observation(core_env_t *e)
{
    npy_intp n = e->env.nstate;
    PyObject *a = PyArray_SimpleNew(1, &n, NPY_FLOAT64);
    if (a)
        e->env.ops->observe(e->env.self, (double *)PyArray_DATA((PyArrayObject *)a));
    return a;
}

static PyObject *env_seed(core_env_t *e, PyObject *arg)
{
    unsigned long long s = PyLong_AsUnsignedLongLongMask(arg);
    if (PyErr_Occurred())
        return NULL;
    rl_rng_seed(&e->rng, s);
    Py_RETURN_NONE;
}

static PyObject *env_observe(core_env_t *e, PyObject *unused)
{
    return env_ready(e) ? NULL : observation(e);
}

static PyObject *env_reset(core_env_t *e, PyObject *unused)
{
    if (env_ready(e))
        return NULL;
    unsigned fp = core_fp_enter();
    e->env.ops->reset(e->env.self, &e->rng);
    core_fp_leave(fp);
    e->steps = e->ended = 0;
    e->started = 1;
    memset(&e->last, 0, sizeof e->last);
    return observation(e);
}

/* Steps with one action per agent; *term and *trunc as Gymnasium means them. */
static int advance(core_env_t *e, const int *a, int *term, int *trunc)
{
    if (env_ready(e))
        return -1;
    if (!e->started || e->ended) {
        PyErr_SetString(PyExc_RuntimeError,
                        e->started ? "the episode has ended: call reset() first"
                                   : "call reset() before step()");
        return -1;
    }
    for (int i = 0; i < e->cfg.nagents; i++)
        if (a[i] < 0 || a[i] >= e->cfg.agents[i].nactions) {
            PyErr_Format(PyExc_ValueError, "action %d of agent %s is outside 0..%d", a[i],
                         e->cfg.agents[i].name, e->cfg.agents[i].nactions - 1);
            return -1;
        }
    double cmd[ENV_MAX_CMD];
    scheme_command(&e->cmdmap, a, cmd);
    memset(&e->last, 0, sizeof e->last);
    unsigned fp = core_fp_enter();
    e->env.ops->step(e->env.self, cmd, &e->rng, &e->last);
    core_fp_leave(fp);
    e->steps++;
    int cap = core_timed_out(e->prob, e->handle);
    *term = e->last.terminal && !cap;
    *trunc = !*term && (cap || e->steps >= e->cfg.exp.max_steps);
    e->ended = *term || *trunc;
    return 0;
}

static double agent_reward(const env_step_t *out, int index)
{
    return index < 0 ? out->reward : out->agent_reward[index];
}

/* step(action) -> (obs, reward, terminated, truncated, {}) for a one-agent (CRL) scheme; the
 * reward is the one that agent learns from in drl-train. */
static PyObject *env_step(core_env_t *e, PyObject *action)
{
    if (e->cfg.nagents != 1) {
        PyErr_SetString(PyExc_TypeError, "step() is for one-agent schemes: use step_agents()");
        return NULL;
    }
    long v = PyLong_AsLong(action);
    if (v == -1 && PyErr_Occurred())
        return NULL;
    int a = v < -1 || v > 1 << 20 ? -1 : (int)v, term, trunc;
    if (advance(e, &a, &term, &trunc))
        return NULL;
    PyObject *obs = observation(e);
    if (!obs)
        return NULL;
    return Py_BuildValue("(NdOON)", obs, agent_reward(&e->last, e->cfg.agents[0].reward_index),
                         term ? Py_True : Py_False, trunc ? Py_True : Py_False, PyDict_New());
}

/* step_agents(actions) -> (obs, agent rewards tuple, global reward, terminated, truncated). */
static PyObject *env_step_agents(core_env_t *e, PyObject *actions)
{
    PyObject *seq = PySequence_Fast(actions, "step_agents wants a sequence of action indices");
    if (!seq)
        return NULL;
    int n = e->cfg.nagents, a[RL_MAX_AGENTS], term, trunc;
    if (PySequence_Fast_GET_SIZE(seq) != n) {
        PyErr_Format(PyExc_ValueError, "step_agents wants %d actions, got %zd", n,
                     PySequence_Fast_GET_SIZE(seq));
        Py_DECREF(seq);
        return NULL;
    }
    for (int i = 0; i < n; i++) {
        long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(seq, i));
        a[i] = v < -1 || v > 1 << 20 ? -1 : (int)v;
    }
    Py_DECREF(seq);
    if (PyErr_Occurred() || advance(e, a, &term, &trunc))
        return NULL;
    PyObject *r = PyTuple_New(n);
    for (int i = 0; r && i < n; i++)
        PyTuple_SET_ITEM(r, i, PyFloat_FromDouble(agent_reward(&e->last,
                                                               e->cfg.agents[i].reward_index)));
    PyObject *obs = r ? observation(e) : NULL;
    if (!obs) {
        Py_XDECREF(r);
        return NULL;
    }
    return Py_BuildValue("(NNdOO)", obs, r, e->last.reward, term ? Py_True : Py_False,
                         trunc ? Py_True : Py_False);
}

/* rewards() -> (global reward, (agent rewards of the simulator)) of the last step. */
static PyObject *env_rewards(core_env_t *e, PyObject *unused)
{
    PyObject *t = PyTuple_New(e->env.nrewards);
    for (int i = 0; t && i < e->env.nrewards; i++)
        PyTuple_SET_ITEM(t, i, PyFloat_FromDouble(e->last.agent_reward[i]));
    return t ? Py_BuildValue("(dN)", e->last.reward, t) : NULL;
}

/* poses() -> (robot x, y, theta, ball x, y) in the field frame, or None (mcar3d). */
static PyObject *env_poses(core_env_t *e, PyObject *unused)
{
    double p[5];
    if (env_ready(e))
        return NULL;
    if (!e->prob->poses || e->prob->poses(e->handle, p))
        Py_RETURN_NONE;
    return Py_BuildValue("(ddddd)", p[0], p[1], p[2], p[3], p[4]);
}

/* agents() -> tuple of (name, nactions, commands) per agent; commands[a] the command values
 * action a sets (one per component the agent sets). */
static PyObject *env_agents(core_env_t *e, PyObject *unused)
{
    if (env_ready(e))
        return NULL;
    PyObject *t = PyTuple_New(e->cfg.nagents);
    for (int i = 0; t && i < e->cfg.nagents; i++) {
        const rl_agent_spec_t *sp = &e->cfg.agents[i];
        PyObject *cmds = PyTuple_New(sp->nactions);
        for (int a = 0; cmds && a < sp->nactions; a++) {
            PyObject *c = PyTuple_New(sp->ncomp);
            for (int j = 0; c && j < sp->ncomp; j++)
                PyTuple_SET_ITEM(c, j, PyFloat_FromDouble(sp->value[a][j]));
            PyTuple_SET_ITEM(cmds, a, c);
        }
        PyObject *item = cmds ? Py_BuildValue("(siN)", sp->name, sp->nactions, cmds) : NULL;
        if (!item) {
            Py_DECREF(t);
            return NULL;
        }
        PyTuple_SET_ITEM(t, i, item);
    }
    return t;
}

static PyObject *bounds_array(const double *v, int n)
{
    npy_intp dims = n;
    PyObject *a = PyArray_SimpleNew(1, &dims, NPY_FLOAT64);
    if (a)
        memcpy(PyArray_DATA((PyArrayObject *)a), v, sizeof(double) * (size_t)n);
    return a;
}

/* info() -> dict: problem, scheme, preset, nstate, max_steps, control_period, low, high. */
static PyObject *env_info(core_env_t *e, PyObject *unused)
{
    if (env_ready(e))
        return NULL;
    double period = e->prob->control_period_s ? e->prob->control_period_s(&e->cfg) : 0.0;
    return Py_BuildValue("{s:s,s:s,s:s,s:i,s:i,s:d,s:N,s:N,s:i}", "problem", e->cfg.problem,
                         "scheme", e->cfg.scheme, "preset", e->cfg.preset, "nstate",
                         e->env.nstate, "max_steps", e->cfg.exp.max_steps, "control_period",
                         period, "low", bounds_array(e->lo, e->env.nstate), "high",
                         bounds_array(e->hi, e->env.nstate), "steps", e->steps);
}


/* field() -> dict of the field's geometry (m) for drawing, or None (mcar3d): x_min, x_max,
 * y_half (the field or lane), goal_x and goal_half_width (ballpush's goal line and posts;
 * dribbling's success line, half_width the lane), target (x, y), robot_radius (half the side of
 * ballpush's square body), robot_square, ball_radius. */
static PyObject *env_field(core_env_t *e, PyObject *unused)
{
    if (env_ready(e))
        return NULL;
    if (e->prob == &problem_ballpush) {
        const ballpush_preset_t *p = ballpush_preset(e->handle);
        return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d,s:(dd),s:d,s:O,s:d}", "x_min",
                             -p->field_length / 2, "x_max", p->field_length / 2, "y_half",
                             p->field_width / 2, "goal_x", p->field_length / 2,
                             "goal_half_width", p->goal_half_width, "target", p->target_x,
                             p->target_y, "robot_radius", p->robot_size / 2, "robot_square",
                             Py_True, "ball_radius", p->ball_diameter / 2);
    }
    if (e->prob == &problem_dribbling) {
        /* geometry is not an option: the default preset's is the simulator's */
        dribbling_preset_t p = dribbling_default_preset();
        return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d,s:(dd),s:d,s:O,s:d}", "x_min",
                             p.start_x - 0.15, "x_max", p.success_x + 0.15,
                             "y_half", p.half_width, "goal_x", p.success_x, "goal_half_width",
                             p.half_width, "target", p.target_x, p.target_y, "robot_radius",
                             p.robot_radius, "robot_square", Py_False, "ball_radius",
                             p.ball_radius);
    }
    Py_RETURN_NONE;
}

static PyMethodDef env_methods[] = {
    {"rng_seed", (PyCFunction)env_seed, METH_O, "rng_seed(n): seeds the simulator's generator (64 bits)"},
    {"reset", (PyCFunction)env_reset, METH_NOARGS, "reset() -> observation of a new episode"},
    {"observe", (PyCFunction)env_observe, METH_NOARGS, "observe() -> the current observation"},
    {"step", (PyCFunction)env_step, METH_O,
     "step(action) -> (obs, reward, terminated, truncated, {}) (one-agent schemes)"},
    {"step_agents", (PyCFunction)env_step_agents, METH_O,
     "step_agents(actions) -> (obs, agent rewards, global reward, terminated, truncated)"},
    {"rewards", (PyCFunction)env_rewards, METH_NOARGS,
     "rewards() -> (global reward, simulator agent rewards) of the last step"},
    {"poses", (PyCFunction)env_poses, METH_NOARGS, "poses() -> robot x, y, theta, ball x, y"},
    {"agents", (PyCFunction)env_agents, METH_NOARGS,
     "agents() -> ((name, nactions, commands), ...) of the scheme"},
    {"field", (PyCFunction)env_field, METH_NOARGS, "field() -> the field's geometry, or None"},
    {"info", (PyCFunction)env_info, METH_NOARGS, "info() -> the configuration in force"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject core_env_type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "decrl._core.Env",
    .tp_basicsize = sizeof(core_env_t),
    .tp_dealloc = (destructor)env_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "Env(problem, scheme, preset='paper', options=None): one C simulator as drl-train "
              "configures it",
    .tp_methods = env_methods,
    .tp_init = (initproc)env_init,
    .tp_new = PyType_GenericNew,
};

int core_env_add(PyObject *m)
{
    if (PyType_Ready(&core_env_type) < 0)
        return -1;
    Py_INCREF(&core_env_type);
    return PyModule_AddObject(m, "Env", (PyObject *)&core_env_type);
}
