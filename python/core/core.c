/* decrl._core: the project's C problems, simulators and learner for Python (the module; the
 * types live in env.c and vec.c, the learner's entry points in learn.c). */
#define DECRL_CORE_MAIN
#include "core.h"

#include <stdio.h>
#include <string.h>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "cli/cli.h"
#include "sim/ballpush.h"
#include "sim/dribbling.h"
#include "sim/mcar3d.h"
#include "sim/rng.h"
#include "train_coord.h"
#include "train_settings.h"

unsigned core_fp_enter(void)
{
#if defined(__SSE__)
    unsigned saved = _mm_getcsr();
    _mm_setcsr(saved | 0x8040); /* FTZ (bit 15) and DAZ (bit 6), as sarsa_fast_float_mode */
    return saved;
#else
    return 0;
#endif
}

void core_fp_leave(unsigned saved)
{
#if defined(__SSE__)
    _mm_setcsr(saved);
#else
    (void)saved;
#endif
}

/* One option of core_configure: drl-train's order (coordination, generic, the problem's). */
static int apply_option(const problem_t *prob, train_config_t *cfg, const char *name,
                        const char *value)
{
    /* host/cli and train_coord print their reasons to stderr; the exception names the option. */
    int r = train_coord_option(cfg, name, value);
    if (r == 1)
        r = cli_apply_setting("decrl", train_settings, cfg, name, value);
    if (r == 1 && !strcmp(name, "giveup")) {
        if (!strcmp(value, "off")) {
            cfg->exp.giveup_total_steps = 0;
            return 0;
        }
        char *end;
        long long v = strtoll(value, &end, 10);
        if (*value && !*end && v >= 1) {
            cfg->exp.giveup_total_steps = (long)v;
            return 0;
        }
        r = -1;
    }
    if (r < 0) {
        PyErr_Format(PyExc_ValueError, "option %s=%s: bad value (see drl-train --help)", name,
                     value);
        return -1;
    }
    if (r == 0)
        return 0;
    char msg[512] = "";
    int st = prob->set_option ? prob->set_option(cfg, name, value, msg, sizeof msg)
                              : RL_ERR_UNKNOWN;
    if (st == RL_ERR_UNKNOWN) {
        PyErr_Format(PyExc_ValueError, "option %s does not apply to problem %s", name,
                     prob->name);
        return -1;
    }
    if (st != RL_OK) {
        PyErr_Format(PyExc_ValueError, "%s", msg);
        return -1;
    }
    return 0;
}

int core_configure(const char *problem, const char *scheme, const char *preset,
                   PyObject *options, const problem_t **prob, train_config_t *cfg)
{
    *prob = problem_find(problem);
    if (!*prob) {
        PyErr_Format(PyExc_ValueError, "unknown problem '%s' (have: mcar3d, ballpush, dribbling)",
                     problem);
        return -1;
    }
    char msg[512] = "";
    if (problem_configure(*prob, cfg, scheme, preset, msg, sizeof msg) != RL_OK) {
        PyErr_Format(PyExc_ValueError, "%s: scheme %s, preset %s: %s", problem, scheme, preset,
                     msg);
        return -1;
    }
    if (!options || options == Py_None)
        return 0;
    if (!PyDict_Check(options)) {
        PyErr_SetString(PyExc_TypeError, "options must be a dict of option name -> value");
        return -1;
    }
    PyObject *key, *val;
    Py_ssize_t pos = 0;
    while (PyDict_Next(options, &pos, &key, &val)) {
        PyObject *ks = PyObject_Str(key), *vs = PyObject_Str(val);
        const char *k = ks ? PyUnicode_AsUTF8(ks) : NULL, *v = vs ? PyUnicode_AsUTF8(vs) : NULL;
        int st = (k && v) ? apply_option(*prob, cfg, k, v) : -1;
        Py_XDECREF(ks);
        Py_XDECREF(vs);
        if (st)
            return -1;
    }
    return 0;
}

int core_obs_bounds(const problem_t *prob, const env_t *env, void *handle, double *lo,
                    double *hi)
{
    if (prob == &problem_mcar3d) {
        const mcar3d_params_t *p = &((const mcar3d_t *)handle)->p;
        const double l[4] = {p->pos_min, -p->vel_max, p->pos_min, -p->vel_max};
        const double h[4] = {p->pos_max, p->vel_max, p->pos_max, p->vel_max};
        memcpy(lo, l, sizeof l);
        memcpy(hi, h, sizeof h);
    } else if (prob == &problem_ballpush) {
        const ballpush_preset_t *p = ballpush_preset(handle);
        memcpy(lo, p->state_lo, sizeof p->state_lo);
        memcpy(hi, p->state_hi, sizeof p->state_hi);
    } else if (prob == &problem_dribbling) {
        /* the clip ranges are not an option: the default preset's are the simulator's */
        dribbling_preset_t p = dribbling_default_preset();
        lo[0] = 0.0;
        for (int d = 0; d < DRIBBLING_NSTATE; d++) {
            hi[d] = p.state_hi[d];
            if (d)
                lo[d] = -p.state_hi[d];
        }
    } else {
        PyErr_Format(PyExc_ValueError, "problem %s has no observation bounds here", prob->name);
        return -1;
    }
    (void)env;
    return 0;
}

int core_timed_out(const problem_t *prob, void *handle)
{
    if (prob == &problem_ballpush)
        return ballpush_timed_out(handle);
    if (prob == &problem_dribbling)
        return dribbling_timed_out(handle);
    return 0;
}

/* problems() -> tuple of the problem names this build knows. */
static PyObject *core_problems(PyObject *self, PyObject *unused)
{
    int n = 0;
    while (problem_list[n])
        n++;
    PyObject *t = PyTuple_New(n);
    if (!t)
        return NULL;
    for (int i = 0; i < n; i++) {
        PyObject *s = PyUnicode_FromString(problem_list[i]->name);
        if (!s) {
            Py_DECREF(t);
            return NULL;
        }
        PyTuple_SET_ITEM(t, i, s);
    }
    return t;
}

/* derive_seed(base, index) -> rl_rng_derive(base, index): the seed of run (drl-train) or
 * episode (drl-eval) `index`. */
static PyObject *core_derive_seed(PyObject *self, PyObject *args)
{
    unsigned long long base, index;
    if (!PyArg_ParseTuple(args, "KK:derive_seed", &base, &index))
        return NULL;
    return PyLong_FromUnsignedLongLong(rl_rng_derive(base, index));
}

static PyMethodDef core_methods[] = {
    {"problems", core_problems, METH_NOARGS, "problems() -> names of the problems this build knows"},
    {"derive_seed", core_derive_seed, METH_VARARGS,
     "derive_seed(base, index) -> the seed drl-train gives run `index` (drl-eval: episode)"},
    {"train", (PyCFunction)(void (*)(void))core_train, METH_VARARGS | METH_KEYWORDS,
     "train(problem, scheme, preset='paper', seed=1, runs=None, episodes=None, options=None)\n"
     "-> dict of arrays: drl-train's runs, bit for bit"},
    {"learn", (PyCFunction)(void (*)(void))core_learn, METH_VARARGS | METH_KEYWORDS,
     "learn(reset, step, low, high, cores, nactions, scheme, episodes, max_steps, ...)\n"
     "-> per-episode records (decrl.learner.learn is the way in)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "decrl._core", "The project's C problems, simulators and learner.", -1,
    core_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__core(void);
PyMODINIT_FUNC PyInit__core(void)
{
    import_array();
    PyObject *m = PyModule_Create(&core_module);
    if (!m)
        return NULL;
    if (core_env_add(m) || core_vec_add(m)) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
