/* What the tracker's CMocka tests share: a camera, a rendered frame, temporary files, and the
 * scoring of results against the truth (through track/track_sim.h, which the benchmark uses
 * too). Include after the C++ headers: cmocka.h defines a fail() macro that breaks them. */
#ifndef TESTS_TRACK_TRACK_TEST_H
#define TESTS_TRACK_TRACK_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "track/track.h"
#include "track/track_sim.h"

/* cmocka.h has no extern "C" of its own. */
extern "C" {
#include <cmocka.h>
#include "../test_main.h"
}

inline camera_t *make_camera(const camera_config_t &cc)
{
    camera_t *cam = nullptr;
    assert_int_equal(camera_create(&cc, &cam), CAMERA_OK);
    return cam;
}

/* A preset of track_sim_preset ("default", "wide", "lab", "harsh"). */
inline camera_config_t preset_camera(const char *name)
{
    camera_config_t cc;
    assert_true(track_sim_preset(name, &cc));
    return cc;
}

inline cv::Mat render(camera_t *cam, const camera_scene_t &s, uint64_t frame)
{
    const camera_config_t *cc = camera_config(cam);
    cv::Mat img(cc->height, cc->width, CV_8UC3);
    assert_int_equal(camera_render(cam, &s, frame, img.data, img.step), CAMERA_OK);
    return img;
}

/* A scene with nothing on the field. */
inline camera_scene_t empty_scene()
{
    camera_scene_t s;
    std::memset(&s, 0, sizeof s);
    return s;
}

/* A file name of this process in TMPDIR (or /tmp). */
inline std::string tmp_path(const char *name)
{
    const char *d = std::getenv("TMPDIR");
    return std::string(d ? d : "/tmp") + "/drl_test_track_" + std::to_string(::getpid()) + "_" +
           name;
}

inline void write_file(const std::string &p, const char *text)
{
    std::ofstream f(p);
    f << text;
}

/* A track_* call that must succeed: on failure the reason is printed before the assertion. */
inline void assert_track_ok(int status, const std::string &why)
{
    if (status != TRACK_OK)
        std::printf("# %s\n", why.c_str());
    assert_int_equal(status, TRACK_OK);
}

inline double pct95(const std::vector<double> &v) { return track_sim_quantile(v, 0.95); }

/* The group setup of the tracker's test binaries (DRL_TEST_MAIN's first argument): OpenCV on
 * one thread. */
inline int one_opencv_thread(void **)
{
    cv::setNumThreads(1);
    return 0;
}

#endif
