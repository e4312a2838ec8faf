/* decrl._core's parts (core.c the module, env.c the single environment, vec.c the vector
 * environment, learn.c the learner over Python environments): what they share. Every function
 * that can fail sets a Python exception and returns -1 (or NULL). */
#ifndef DECRL_CORE_H
#define DECRL_CORE_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#define PY_ARRAY_UNIQUE_SYMBOL decrl_core_ARRAY_API
#ifndef DECRL_CORE_MAIN
#define NO_IMPORT_ARRAY /* import_array() runs once, in core.c */
#endif
#include <numpy/arrayobject.h>

#include "problem.h"

/* A problem configured as drl-train configures it: problem_configure for problem/scheme/preset,
 * then every option of the dict `options` (names as drl-train's long options without "--",
 * values str() of the item, e.g. {"noise": "off", "episodes": 20}) applied in drl-train's
 * order: coordination options, the generic settings table, then the problem's own. The
 * problems keep their own settings in one static copy each (problem.h), so the result is
 * valid until the next configure of the same problem: callers create what they need from it
 * (env_create copies the settings into the simulator) before returning to Python. */
int core_configure(const char *problem, const char *scheme, const char *preset,
                   PyObject *options, const problem_t **prob, train_config_t *cfg);

/* drl-train's learning threads flush subnormal floats to zero (sarsa_fast_float_mode); the
 * extension does the same around every simulator step and training run, so its results are
 * drl-train's bit for bit, and puts the caller's floating-point mode back afterwards (numpy
 * keeps IEEE subnormals). */
unsigned core_fp_enter(void);
void core_fp_leave(unsigned saved);

/* The Env and VecEnv types and the learner entry points, added to the module. */
int core_env_add(PyObject *m);
int core_vec_add(PyObject *m);
PyObject *core_train(PyObject *self, PyObject *args, PyObject *kw);
PyObject *core_learn(PyObject *self, PyObject *args, PyObject *kw);

/* The bounds of a problem's observation (its clipping ranges) and of its joint command. */
int core_obs_bounds(const problem_t *prob, const env_t *env, void *handle, double *lo,
                    double *hi);

/* 1 if the episode that just ended stopped only at the problem's step cap (a time limit). */
int core_timed_out(const problem_t *prob, void *handle);

#endif
