/* decrl._camera: the synthetic overhead camera's picture of a ball-pushing field (sim/camera:
 * perspective, lens, lighting, noise and blur as the tracker sees them), for
 * render_mode="camera_rgb_array". A module of its own, apart from decrl._core, because OpenCV
 * brings some hundred shared libraries (half a second at import) that only this needs. One
 * camera per process, made on first use with camera_default_config() and the given noise
 * seed; frames run under the GIL. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define PY_ARRAY_UNIQUE_SYMBOL decrl_camera_ARRAY_API
#include <numpy/arrayobject.h>

#include "sim/camera.h"

static camera_t *g_cam;
static unsigned long long g_seed;

static PyObject *camera_frame(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"pose", "frame", "seed", NULL};
    double rx, ry, th, bx, by;
    unsigned long long frame = 0, seed = 1;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "(ddddd)|KK:camera_frame", kwlist, &rx, &ry, &th,
                                     &bx, &by, &frame, &seed))
        return NULL;
    if (!g_cam || seed != g_seed) {
        camera_destroy(g_cam);
        g_cam = NULL;
        camera_config_t cfg = camera_default_config();
        cfg.seed = seed;
        int st = camera_create(&cfg, &g_cam);
        if (st != CAMERA_OK) {
            PyErr_Format(PyExc_RuntimeError, "cannot create the synthetic camera: %s",
                         camera_status_str(st));
            return NULL;
        }
        g_seed = seed;
    }
    const camera_config_t *cfg = camera_config(g_cam);
    npy_intp dims[3] = {cfg->height, cfg->width, 3};
    PyObject *img = PyArray_SimpleNew(3, dims, NPY_UINT8);
    if (!img)
        return NULL;
    uint8_t *px = PyArray_DATA((PyArrayObject *)img);
    camera_scene_t scene = {.robot = {rx, ry, th}, .ball = {bx, by}, .robot_present = 1,
                            .ball_present = 1};
    int st = camera_render(g_cam, &scene, frame, px, (size_t)cfg->width * 3);
    if (st != CAMERA_OK) {
        Py_DECREF(img);
        PyErr_Format(PyExc_RuntimeError, "camera_render: %s", camera_status_str(st));
        return NULL;
    }
    for (npy_intp i = 0, n = dims[0] * dims[1]; i < n; i++) { /* B, G, R -> R, G, B */
        uint8_t b = px[3 * i];
        px[3 * i] = px[3 * i + 2];
        px[3 * i + 2] = b;
    }
    return img;
}

static PyMethodDef camera_methods[] = {
    {"camera_frame", (PyCFunction)(void (*)(void))camera_frame, METH_VARARGS | METH_KEYWORDS,
     "camera_frame(pose, frame=0, seed=1) -> the synthetic overhead camera's RGB picture\n"
     "(height x width x 3 uint8) of the robot and the ball at pose (robot x, y, theta, ball\n"
     "x, y; field frame, m, rad); frame selects the pixel noise"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef camera_module = {
    PyModuleDef_HEAD_INIT, "decrl._camera", "The synthetic overhead camera (sim/camera).", -1,
    camera_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__camera(void);
PyMODINIT_FUNC PyInit__camera(void)
{
    import_array();
    return PyModule_Create(&camera_module);
}
