/* decrl._core: the project's C problems, simulators and learner for Python. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "problem.h"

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

static PyMethodDef core_methods[] = {
    {"problems", core_problems, METH_NOARGS, "problems() -> names of the problems this build knows"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "decrl._core", "The project's C problems, simulators and learner.", -1,
    core_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__core(void);
PyMODINIT_FUNC PyInit__core(void)
{
    return PyModule_Create(&core_module);
}
