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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "track/track_calibrate.h"
#include "track/track_colours.h"
#include "track/track_config.h"
#include "track/track_geometry.h"
#include "track/track_jpeg.h"
#include "track/track_tracker.h"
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

/* The robot at (x, y) facing theta with the ball in front of it, touching its front face but
 * for a gap (m). */
inline camera_scene_t ball_at_front(const camera_config_t &cc, double x, double y, double theta,
                                    double gap)
{
    camera_scene_t s = empty_scene();
    s.robot_present = s.ball_present = 1;
    s.robot = field_pose_t{x, y, theta};
    const double d = cc.robot_size_m / 2 + cc.ball_radius_m + gap;
    s.ball.x = x + d * std::cos(theta);
    s.ball.y = y + d * std::sin(theta);
    return s;
}

/* One pushing scene of ball_ring: the truth, the tracker's result and its errors. */
struct ring_scene_t {
    camera_scene_t truth;
    track_result_t r;
    track_sim_error_t err;
};

/* Twelve pushing scenes round the field (frame i: heading th = -pi + i pi/6, the robot at
 * (ax cos th, ay sin th), the ball at its front but for gap), tracked by tr; both objects must
 * be found in each. */
inline std::vector<ring_scene_t> ball_ring(camera_t *cam, track_tracker_t &tr, double ax,
                                           double ay, double gap)
{
    const camera_config_t &cc = *camera_config(cam);
    std::vector<ring_scene_t> out;
    for (int i = 0; i < 12; i++) {
        double th = -M_PI + i * M_PI / 6;
        ring_scene_t c;
        c.truth = ball_at_front(cc, ax * std::cos(th), ay * std::sin(th), th, gap);
        assert_int_equal(tr.process(render(cam, c.truth, (uint64_t)i), &c.r), TRACK_OK);
        assert_true(c.r.robot_seen && c.r.ball_seen);
        c.err = track_sim_error(c.r, c.truth);
        out.push_back(c);
    }
    return out;
}

/* Largest carpet error (mm) of cfg against the true camera over a grid of the field at z. */
inline double model_error_mm(camera_t *cam, const track_config_t &cfg, double z)
{
    track_geometry_t g(cfg);
    double worst = 0;
    for (double x = -0.72; x <= 0.72; x += 0.06)
        for (double y = -0.47; y <= 0.47; y += 0.047) {
            double u, v;
            camera_project(cam, x, y, z, &u, &v);
            field_point_t p = g.to_field(u, v, z);
            worst = std::max(worst, 1000 * std::hypot(p.x - x, p.y - y));
        }
    return worst;
}

/* The tracker's camera model g against cam's own projection at 100 random points above the
 * field (drawn from seed): the pixels agree within tol_px; with back_tol_m >= 0, to_field also
 * takes each pixel back to its point within back_tol_m. */
inline void check_model_projects_as_camera(camera_t *cam, const track_geometry_t &g,
                                           uint64_t seed, double tol_px, double back_tol_m = -1)
{
    cv::RNG rng(seed);
    for (int i = 0; i < 100; i++) {
        double x = rng.uniform(-0.8, 0.8), y = rng.uniform(-0.55, 0.55), z = rng.uniform(0.0, 0.1);
        double u, v, tu, tv;
        assert_true(g.to_pixel(x, y, z, &u, &v));
        camera_project(cam, x, y, z, &tu, &tv);
        assert_true(std::hypot(u - tu, v - tv) < tol_px);
        if (back_tol_m >= 0) {
            field_point_t p = g.to_field(u, v, z);
            assert_true(std::hypot(p.x - x, p.y - y) < back_tol_m);
        }
    }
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
