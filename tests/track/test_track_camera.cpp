/* drl-track on a camera as labs have one: the lens model against hand-computed projections, the
 * two intrinsics file formats, self-calibration from one rendered still frame, the border under
 * a soft shadow, colours sampled from one frame, the ball's rim next to a patch, morph_px. */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "track_test.h"

namespace {

struct acc_t {
    double pos, head, ball;
    int missed;
};

acc_t accuracy(camera_t *cam, const track_config_t &tc, int n, uint64_t seed, double speed)
{
    track_tracker_t tr(tc);
    cv::RNG rng(seed);
    std::vector<double> p, h, b;
    int missed = 0;
    for (int i = 0; i < n; i++) {
        camera_scene_t s = track_sim_random_scene(rng);
        if (speed > 0) {
            s.robot_vel[0] = rng.uniform(-speed, speed);
            s.robot_vel[1] = rng.uniform(-speed, speed);
            s.robot_vel[2] = rng.uniform(-2.0, 2.0);
        }
        track_result_t r;
        assert_int_equal(tr.process(render(cam, s, (uint64_t)i), &r), TRACK_OK);
        if (!r.robot_seen || !r.ball_seen) {
            missed++;
            continue;
        }
        const track_sim_error_t e = track_sim_error(r, s);
        p.push_back(e.robot_mm);
        h.push_back(e.heading_deg);
        b.push_back(e.ball_mm);
    }
    return acc_t{pct95(p), pct95(h), pct95(b), missed};
}

/* HSV windows for the lab colours (yellow front, azure back), as a user would set them. */
const track_hsv_t LAB_FRONT{20, 40, 100, 255, 60, 255}, LAB_BACK{90, 112, 110, 255, 60, 255};

/* The wide-lens camera with the lab colours, its frames through MJPG at jpeg_quality (0: not). */
camera_config_t wide_lab_colours(int jpeg_quality)
{
    camera_config_t cc = preset_camera("wide");
    track_sim_lab_colours(&cc);
    cc.jpeg_quality = jpeg_quality;
    return cc;
}

/* A camera and the tracker config of its exact model. */
camera_t *make_camera_config(const camera_config_t &cc, track_config_t *cfg)
{
    camera_t *cam = make_camera(cc);
    *cfg = track_config_from_camera(cam);
    return cam;
}

void set_windows(track_config_t *c, const track_hsv_t &ball, const track_hsv_t &front,
                 const track_hsv_t &back)
{
    c->ball = ball;
    c->front = front;
    c->back = back;
}

/* ---- lens model ---- */

void test_lens_model_hand_computed(void **)
{
    track_config_t c = track_default_config();
    c.has_camera = 1;
    c.camera = track_camera_t{500, 510, 320, 240, {-0.1, 0.01, 0.001, -0.002, 0}, {M_PI, 0, 0},
                              {0, 0, 2}};
    track_config_derive(&c);
    track_geometry_t g(c);
    /* rvec (pi, 0, 0) turns (x, y, z) into (x, -y, -z); the field point (0.4, 0.3, 0) is at
     * (0.4, -0.3, 2) in the camera: a = 0.2, b = -0.15, r^2 = 0.0625,
     * radial 1 - 0.1 * 0.0625 + 0.01 * 0.0625^2 = 0.9937890625,
     * x' = 0.2 * radial + 2 * 0.001 * 0.2 * -0.15 + -0.002 * (0.0625 + 2 * 0.04) = 0.1984128125,
     * y' = -0.15 * radial + 0.001 * (0.0625 + 2 * 0.0225) + 2 * -0.002 * 0.2 * -0.15
     *    = -0.148840859375,
     * u = 500 x' + 320 = 419.20640625, v = 510 y' + 240 = 164.091161719. */
    double u, v;
    assert_true(g.to_pixel(0.4, 0.3, 0, &u, &v));
    assert_true(std::fabs(u - 419.20640625) < 1e-6);
    assert_true(std::fabs(v - 164.09116172) < 1e-6);
    /* The same point seen through the plane at the marker height (75 mm): camera z 1.925. */
    assert_true(g.to_pixel(0.4, 0.3, 0.075, &u, &v));
    field_point_t p = g.to_field(u, v, 0.075);
    assert_true(std::hypot(p.x - 0.4, p.y - 0.3) < 1e-7);
    /* Round trips over the field at both heights, and agreement with cv::projectPoints. */
    cv::RNG rng(3);
    for (int i = 0; i < 50; i++) {
        double x = rng.uniform(-0.8, 0.8), y = rng.uniform(-0.55, 0.55);
        for (double z : {0.0, 0.02135, 0.075}) {
            assert_true(g.to_pixel(x, y, z, &u, &v));
            std::vector<cv::Point3d> obj{cv::Point3d(x, y, z)};
            std::vector<cv::Point2d> img;
            cv::projectPoints(obj, cv::Vec3d(M_PI, 0, 0), cv::Vec3d(0, 0, 2),
                              cv::Matx33d(500, 0, 320, 0, 510, 240, 0, 0, 1),
                              std::vector<double>{-0.1, 0.01, 0.001, -0.002, 0}, img);
            assert_true(std::hypot(img[0].x - u, img[0].y - v) < 1e-6);
            field_point_t q = g.to_field(u, v, z);
            assert_true(std::hypot(q.x - x, q.y - y) < 1e-6);
        }
    }
    /* The camera centre is -R^T t = (0, 0, 2). */
    assert_true(std::fabs(c.camera_xyz[2] - 2.0) < 1e-9 && std::fabs(c.camera_xyz[0]) < 1e-9);
}

void test_lens_model_matches_renderer(void **)
{
    /* The synthetic camera's own projection and the tracker's model agree to 0.01 px. */
    camera_t *cam = make_camera(preset_camera("wide"));
    track_config_t c = track_config_from_camera(cam);
    track_geometry_t g(c);
    check_model_projects_as_camera(cam, g, 4, 0.01);
    camera_destroy(cam);
}

/* ---- intrinsics files ---- */

/* An intrinsics file read back: track_intrinsics_load's status, camera, image size, reason. */
struct intrinsics_t {
    int status;
    track_camera_t k;
    int w, h;
    std::string why;
};

intrinsics_t intrinsics_from_text(const char *text)
{
    const std::string p = tmp_path("intrinsics.yml");
    write_file(p, text);
    intrinsics_t in{};
    in.status = track_intrinsics_load(p.c_str(), &in.k, &in.w, &in.h, &in.why);
    std::remove(p.c_str());
    return in;
}

void test_intrinsics_opencv_yaml(void **)
{
    /* As OpenCV's calibration sample writes it. */
    const char *opencv =
        "%YAML:1.0\n---\ncalibration_time: \"Mon 01 Jan\"\nnframes: 20\n"
        "image_width: 640\nimage_height: 480\nboard_width: 9\nboard_height: 6\n"
        "square_size: 2.5e-02\nflags: 0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n"
        "   cols: 3\n   dt: d\n   data: [ 5.6012e+02, 0., 3.1950e+02, 0., 5.6134e+02,\n"
        "       2.3950e+02, 0., 0., 1. ]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n"
        "   data: [ -1.0123e-01, 1.2e-02, 3.0e-04, -2.0e-04, -1.5e-03 ]\n"
        "avg_reprojection_error: 2.1e-01\n";
    /* Bad: skew, wrong sizes. */
    const char *skew = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: "
                       "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500, 2, 320, "
                       "0, 500, 240, 0, 0, 1 ]\n";
    const char *two_by_two = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: "
                             "!!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [ 500, "
                             "0, 0, 500 ]\n";
    const intrinsics_t in = intrinsics_from_text(opencv);
    assert_track_ok(in.status, in.why);
    assert_int_equal(in.w, 640);
    assert_int_equal(in.h, 480);
    const track_camera_t &k = in.k;
    assert_true(k.fx == 560.12 && k.fy == 561.34 && k.cx == 319.5 && k.cy == 239.5);
    assert_true(k.dist[0] == -0.10123 && k.dist[1] == 0.012 && k.dist[2] == 0.0003 &&
                k.dist[3] == -0.0002 && k.dist[4] == -0.0015);
    /* What we write reads back the same. */
    const std::string q = tmp_path("ocv2.yml");
    std::string why;
    int w = 0, h = 0;
    assert_int_equal(track_intrinsics_save(q.c_str(), k, 640, 480, 0.2, &why), TRACK_OK);
    track_camera_t k2{};
    assert_int_equal(track_intrinsics_load(q.c_str(), &k2, &w, &h, &why), TRACK_OK);
    assert_true(std::memcmp(&k.dist, &k2.dist, sizeof k.dist) == 0 && k2.fx == k.fx);
    std::remove(q.c_str());
    const intrinsics_t bad_skew = intrinsics_from_text(skew);
    assert_int_equal(bad_skew.status, TRACK_ERR_FORMAT);
    assert_true(bad_skew.why.find("skew") != std::string::npos);
    assert_int_equal(intrinsics_from_text(two_by_two).status, TRACK_ERR_FORMAT);
}

void test_intrinsics_ros_camera_info(void **)
{
    /* As ROS camera_calibration writes ost.yaml: no %YAML line, matrices as maps. */
    const char *ros =
        "image_width: 640\nimage_height: 480\ncamera_name: overhead\ncamera_matrix:\n"
        "  rows: 3\n  cols: 3\n  data: [552.5, 0, 321.25, 0, 553.75, 238.5, 0, 0, 1]\n"
        "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
        "  data: [-0.0987, 0.0112, -0.0004, 0.0006, 0]\n"
        "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
        "projection_matrix:\n  rows: 3\n  cols: 4\n"
        "  data: [530, 0, 320, 0, 0, 531, 240, 0, 0, 0, 1, 0]\n";
    const char *fisheye =
        "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
        "  data: [552.5, 0, 321.25, 0, 553.75, 238.5, 0, 0, 1]\n"
        "distortion_model: equidistant\ndistortion_coefficients:\n  rows: 1\n  cols: 4\n"
        "  data: [0.1, 0.01, 0, 0]\n";
    const intrinsics_t in = intrinsics_from_text(ros);
    assert_track_ok(in.status, in.why);
    assert_true(in.w == 640 && in.h == 480);
    /* camera_matrix, not projection_matrix, is the raw camera's. */
    const track_camera_t &k = in.k;
    assert_true(k.fx == 552.5 && k.fy == 553.75 && k.cx == 321.25 && k.cy == 238.5);
    assert_true(k.dist[0] == -0.0987 && k.dist[1] == 0.0112 && k.dist[2] == -0.0004 &&
                k.dist[3] == 0.0006 && k.dist[4] == 0);
    const intrinsics_t bad = intrinsics_from_text(fisheye);
    assert_int_equal(bad.status, TRACK_ERR_FORMAT);
    assert_true(bad.why.find("equidistant") != std::string::npos);
}

void test_config_with_camera_model_round_trip(void **)
{
    camera_t *cam = make_camera(preset_camera("wide"));
    track_config_t c = track_config_from_camera(cam);
    camera_destroy(cam);
    const std::string p = tmp_path("model.yml");
    std::string why;
    assert_int_equal(track_config_save(p.c_str(), &c, &why), TRACK_OK);
    track_config_t d = track_default_config();
    assert_int_equal(track_config_load(p.c_str(), &d, &why), TRACK_OK);
    assert_int_equal(d.has_camera, 1);
    assert_true(std::memcmp(&c.camera, &d.camera, sizeof c.camera) == 0);
    for (int i = 0; i < 4; i++)
        assert_true(std::hypot(c.corners_px[i][0] - d.corners_px[i][0],
                               c.corners_px[i][1] - d.corners_px[i][1]) < 1e-9);
    std::remove(p.c_str());
}

/* ---- calibration from one frame ---- */


/* A camera of cc, its still frame (robot and ball on the field) and the config and report that
 * self-calibration (no intrinsics; the height given, or none if 0) makes of it. */
struct self_cal_t {
    camera_t *cam;
    cv::Mat still;
    track_config_t got;
    track_calib_report_t rep;
};
self_cal_t self_calibrated(const camera_config_t &cc, double height_m, int tangential = 0)
{
    self_cal_t r{make_camera(cc), cv::Mat(), track_default_config(), {}};
    r.still = render(r.cam, track_sim_still_scene(), 5);
    track_calib_opts_t o = {nullptr, height_m, nullptr, 0, nullptr, nullptr, tangential, 0};
    std::string why;
    assert_track_ok(track_calibrate_field(r.still, o, &r.got, &r.rep, &why), why);
    return r;
}

void test_self_calibration_recovers_lens_and_pose(void **)
{
    /* No intrinsics: f, k1, k2 and the pose from one still frame, robot and ball on the field,
     * a soft shadow across a corner of the border; the camera's height given (variants 0, 1).
     * Variant 2: no height, but a camera tilted 10 degrees (the field off-centre in the image),
     * whose perspective fixes the focal length, so the height comes out of the frame itself:
     * 1.6 m, not the 2 m the search starts from. (Tilted cameras used to fail: the start was
     * searched for on a range where a tilted camera's height is not monotonic in f.) */
    for (int variant = 0; variant < 3; variant++) {
        camera_config_t cc = preset_camera("wide");
        cc.shadow = 0.5;
        cc.shadow_u = 0.15;
        cc.shadow_v = 0.2;
        if (variant == 1) {
            cc.k1 = -0.15;
            cc.k2 = 0.03;
            cc.tilt_deg = 4;
            cc.pos_z = 1.8;
        }
        if (variant == 2) {
            cc.tilt_deg = 10;
            cc.pos_z = 1.6;
            cc.focal_px = 480;
        }
        auto [cam, still, got, rep] = self_calibrated(cc, variant == 2 ? 0 : cc.pos_z);
        std::string why;
        double C[3];
        camera_position(cam, C);
        const double e0 = model_error_mm(cam, got, 0), e75 = model_error_mm(cam, got, 0.075);
        /* The lens: the radial displacement at the image corner must be recovered to 1 px. */
        const double r2 = std::pow(400.0 / cc.focal_px, 2), rf2 = std::pow(400.0 / rep.focal_px, 2);
        const double disp_true = 400 * (cc.k1 * r2 + cc.k2 * r2 * r2);
        const double disp_got = 400 * (rep.k1 * rf2 + rep.k2 * rf2 * rf2);
        std::printf("# self-calibration %d: rms %.3f mm, f %.1f (true %.1f), k1 %.4f (%.4f), k2 "
                    "%.4f (%.4f); corner displacement %.2f px (true %.2f); camera (%.3f, %.3f, "
                    "%.3f) true (%.3f, %.3f, %.3f); worst field error %.2f mm at 0, %.2f mm at "
                    "75 mm\n",
                    variant, rep.rms_mm, rep.focal_px, cc.focal_px, rep.k1, cc.k1, rep.k2, cc.k2,
                    disp_got, disp_true, got.camera_xyz[0], got.camera_xyz[1], got.camera_xyz[2],
                    C[0], C[1], C[2], e0, e75);
        assert_true(rep.rms_mm < 0.5);
        assert_true(std::fabs(disp_got - disp_true) < 1.0);
        assert_true(std::fabs(rep.k1 - cc.k1) < 0.04);
        assert_true(std::hypot(got.camera_xyz[0] - C[0], got.camera_xyz[1] - C[1]) < 0.02);
        assert_true(std::fabs(got.camera_xyz[2] - C[2]) < 0.06);
        assert_true(e0 < 1.5 && e75 < 1.5);
        if (variant == 2) {
            /* This view puts a field corner just outside the image (0.5 px); the rest of the
             * border fits well, so it calibrates, with a warning. */
            assert_int_equal(rep.corner_at_edge, 1);
            assert_true(std::fabs(got.camera_xyz[2] - C[2]) < 0.02 * C[2]);
            assert_true(std::fabs(rep.focal_px - cc.focal_px) < 0.02 * cc.focal_px);
        }
        /* With the true intrinsics, the pose alone is better still. */
        const track_camera_t in = track_sim_camera_model(cam); /* its pose is not used */
        track_config_t got2 = track_default_config();
        track_calib_opts_t o2 = {&in, 0, nullptr, 0, nullptr, nullptr, 0, 0};
        assert_int_equal(track_calibrate_field(still, o2, &got2, &rep, &why), TRACK_OK);
        const double f0 = model_error_mm(cam, got2, 0), f75 = model_error_mm(cam, got2, 0.075);
        std::printf("# with intrinsics %d: worst field error %.2f mm at 0, %.2f mm at 75 mm\n",
                    variant, f0, f75);
        assert_true(f0 < 0.7 && f75 < 0.7);
        camera_destroy(cam);
    }
}

/* A wide lens looking nearly straight down (2 m, tilt 1 degree, k1 -0.25, k2 0.06) whose
 * principal point, the centre of its distortion, is 12 px right of and 7 px above the image
 * centre, as a webcam's often is. Self-calibrated from one still with a tape height 5 cm short
 * and 5 cm long: the principal point must come back within 3 px, and the field at the robot's
 * top (75 mm) within 1.5 mm everywhere. The 1.5 mm: a height off by dh moves a point at height
 * z and distance rho from the camera's foot point by z rho dh / h^2 (focal length and k1, k2
 * follow the height; carpet points stay), 0.075 * 0.92 * 0.05 / 4 = 0.86 mm at the far corner,
 * plus the carpet's own error (0.3-0.5 mm in the tests above); measured 0.83-1.31 mm. With
 * the principal point held at the image centre (--centred-principal) the bowed border lines are
 * straightened about the wrong point: 1.26 mm off on the carpet and 1.85 mm at the top
 * (measured), so both bounds fail. The frame alone must also say that it does not fix the
 * height (three standard deviations over 0.5 m; 1.1-1.2 m here). */
void test_self_calibration_off_centre_principal_point(void **)
{
    for (int variant = 0; variant < 2; variant++) {
        camera_config_t cc = camera_default_config();
        track_sim_lab_colours(&cc);
        cc.focal_px = 580;
        cc.k1 = -0.25;
        cc.k2 = 0.06;
        cc.tilt_deg = 1;
        cc.yaw_deg = 2;
        cc.cx_px = (cc.width - 1) / 2.0 + 12;
        cc.cy_px = (cc.height - 1) / 2.0 - 7;
        cc.jpeg_quality = 80;
        const double tape = cc.pos_z + (variant == 0 ? -0.05 : 0.05);
        auto [cam, still, got, rep] = self_calibrated(cc, tape);
        const double e0 = model_error_mm(cam, got, 0), e75 = model_error_mm(cam, got, 0.075);
        std::printf("# off-centre principal point, tape %.2f m (true %.2f): principal point "
                    "(%.1f, %.1f) px (true %.1f, %.1f), f %.1f (%.1f), k1 %.4f, k2 %.4f, "
                    "height %.3f m; worst field error %.2f mm at 0, %.2f mm at 75 mm; height "
                    "fixed by the frame to +-%.2f m\n",
                    tape, cc.pos_z, rep.cx, rep.cy, cc.cx_px, cc.cy_px, rep.focal_px,
                    cc.focal_px, rep.k1, rep.k2, got.camera_xyz[2], e0, e75, rep.height_sd_m);
        assert_true(std::hypot(rep.cx - cc.cx_px, rep.cy - cc.cy_px) < 3.0);
        assert_true(e0 < 1.0);
        assert_true(e75 < 1.5);
        assert_true(rep.height_sd_m > 0.5);
        camera_destroy(cam);
    }
}

/* From the frame alone (no height given). Variant 0: the `lab` camera (k1 -0.1, f 560, 2 m
 * up, 2 degrees of tilt) with its principal point at (331, 232) px, 11.5 px right of and 7.5 px
 * above the centre. Held at the centre, the offset reads as extra tilt, whose perspective
 * then "fixes" the height: 1.23 m, 39 % short (measured with free_principal off), against the
 * 2.0 m default guess. Fitted (to within 5 px), the false tilt goes and the height is left to
 * the guess (+-0.5 m) and the frame's weak pull: within 12 % of the truth (measured 8 %). The
 * truth here is the guess, so this checks that the false tilt no longer overrides it, not
 * that the frame finds the height (it cannot: +-0.4 m). Variant 1: tangential distortion (p1
 * 0.004, p2 -0.003) that the model without --tangential cannot follow: fitting the principal
 * point then runs to 0.70 m and f 183 px (measured with the rule off), over two sigmas of the
 * height prior from it, so the centred fit must stand and the report say so. */
void test_self_calibration_frame_alone_principal_point(void **)
{
    for (int variant = 0; variant < 2; variant++) {
        camera_config_t cc = preset_camera("lab");
        cc.jpeg_quality = 80;
        if (variant == 0) {
            cc.cx_px = 331;
            cc.cy_px = 232;
        } else {
            cc.focal_px = 520;
            cc.k1 = -0.12;
            cc.k2 = 0;
            cc.p1 = 0.004;
            cc.p2 = -0.003;
            cc.tilt_deg = 5;
        }
        auto [cam, still, got, rep] = self_calibrated(cc, 0);
        std::printf("# frame alone %d: principal point (%.1f, %.1f) px, %s, height %.3f m "
                    "(true %.3f), f %.1f (%.1f); height fixed by the frame to +-%.2f m\n",
                    variant, rep.cx, rep.cy,
                    rep.principal == PRINCIPAL_FITTED ? "fitted"
                    : rep.principal == PRINCIPAL_REJECTED ? "rejected" : "held",
                    got.camera_xyz[2], cc.pos_z, rep.focal_px, cc.focal_px, rep.height_sd_m);
        if (variant == 0) {
            assert_int_equal(rep.principal, PRINCIPAL_FITTED);
            assert_true(std::hypot(rep.cx - cc.cx_px, rep.cy - cc.cy_px) < 5.0);
            assert_true(std::fabs(got.camera_xyz[2] - cc.pos_z) < 0.12 * cc.pos_z);
        } else {
            assert_int_equal(rep.principal, PRINCIPAL_REJECTED);
            assert_true(rep.cx == (cc.width - 1) / 2.0 && rep.cy == (cc.height - 1) / 2.0);
            assert_true(got.camera_xyz[2] > 1.2);
        }
        camera_destroy(cam);
    }
}

void test_self_calibration_with_tangential_distortion(void **)
{
    /* The wide lens with tangential distortion too (p1 0.004, p2 -0.003: a lens off-centre on
     * its sensor), the camera's height given. Fitting f, k1, k2 alone bends the field to fit
     * (3-4 mm off at the marker height, drl-track-cameras' `tangential`); with
     * fit_tangential p1 and p2 come back and the field is in place. */
    camera_config_t cc = preset_camera("wide");
    cc.p1 = 0.004;
    cc.p2 = -0.003;
    cc.tilt_deg = 5;
    double worst[2];
    for (int tang = 0; tang < 2; tang++) {
        auto [cam, still, got, rep] = self_calibrated(cc, cc.pos_z, tang);
        worst[tang] = std::max(model_error_mm(cam, got, 0), model_error_mm(cam, got, 0.075));
        std::printf("# tangential lens, fit_tangential %d: f %.1f (true %.1f), k1 %.4f, p1 %.5f "
                    "(true %.4f), p2 %.5f (true %.4f); worst field error %.2f mm\n", tang,
                    rep.focal_px, cc.focal_px, rep.k1, rep.p1, cc.p1, rep.p2, cc.p2, worst[tang]);
        if (tang) {
            assert_true(std::fabs(rep.p1 - cc.p1) < 0.001);
            assert_true(std::fabs(rep.p2 - cc.p2) < 0.001);
        } else {
            assert_true(rep.p1 == 0 && rep.p2 == 0);
        }
        camera_destroy(cam);
    }
    assert_true(worst[1] < 1.5); /* the bound of the self-calibration test above */
    assert_true(worst[0] > 2 * worst[1]);
}

void test_shadowed_field_and_corner_fallback(void **)
{
    /* A dark soft shadow over the border's top-left part and a strong light gradient: the border
     * is still found. */
    camera_config_t cc = preset_camera("wide");
    cc.shadow = 0.65;
    cc.shadow_u = 0.1;
    cc.shadow_v = 0.15;
    cc.shadow_radius_px = 120;
    cc.shadow_soft_px = 60;
    cc.light_gradient = 0.6;
    camera_t *cam = make_camera(cc);
    cv::Mat img = render(cam, empty_scene(), 8);
    /* In the shadow the border line is darker than the sunlit carpet elsewhere: no global
     * threshold separates them (the test's premise). */
    double u, v;
    camera_project(cam, -0.75, 0.5, 0, &u, &v);
    const cv::Vec3b line_dark = img.at<cv::Vec3b>((int)std::lround(v), (int)std::lround(u));
    const int min_line = std::min({line_dark[0], line_dark[1], line_dark[2]});
    assert_true(min_line < 120);
    track_config_t got = track_default_config();
    track_calib_opts_t o = {nullptr, cc.pos_z, nullptr, 0, nullptr, nullptr, 0, 0};
    track_calib_report_t rep{};
    std::string why;
    assert_track_ok(track_calibrate_field(img, o, &got, &rep, &why), why);
    track_config_t t = track_config_from_camera(cam);
    double worst = 0;
    for (int i = 0; i < 4; i++)
        worst = std::max(worst, std::hypot(got.corners_px[i][0] - t.corners_px[i][0],
                                           got.corners_px[i][1] - t.corners_px[i][1]));
    std::printf("# shadowed field: worst corner %.3f px, rms %.3f mm\n", worst, rep.rms_mm);
    assert_true(worst < 0.5);
    /* Given corners (a few pixels off, as clicked) instead of the border search. */
    double corners[4][2];
    cv::RNG rng(9);
    for (int i = 0; i < 4; i++) {
        corners[i][0] = t.corners_px[i][0] + rng.uniform(-3.0, 3.0);
        corners[i][1] = t.corners_px[i][1] + rng.uniform(-3.0, 3.0);
    }
    track_config_t got2 = track_default_config();
    track_calib_opts_t o2 = {nullptr, cc.pos_z, corners, 0, nullptr, nullptr, 0, 0};
    assert_int_equal(track_calibrate_field(img, o2, &got2, &rep, &why), TRACK_OK);
    assert_true(model_error_mm(cam, got2, 0.075) < 1.5);
    /* No border at all: the error says what was found and what to try. */
    cv::Mat green(480, 640, CV_8UC3, cv::Scalar(40, 130, 30));
    assert_int_equal(track_calibrate_field(green, o, &got, &rep, &why), TRACK_ERR_NOTFOUND);
    assert_true(why.find("line candidate") != std::string::npos);
    assert_true(why.find("--corners") != std::string::npos);
    camera_destroy(cam);
}

/* Self-calibration of cam's still frame (the height given) refuses with TRACK_ERR_NOTFOUND;
 * returns the reason, the frame and the options. */
std::string calibration_refused(camera_t *cam, cv::Mat *still, track_calib_opts_t *o)
{
    *still = render(cam, track_sim_still_scene(), 5);
    *o = track_calib_opts_t{nullptr, camera_config(cam)->pos_z, nullptr, 0, nullptr, nullptr, 0, 0};
    track_config_t got = track_default_config();
    track_calib_report_t rep{};
    std::string why;
    assert_int_equal(track_calibrate_field(*still, *o, &got, &rep, &why), TRACK_ERR_NOTFOUND);
    std::printf("# refused: %s\n", why.c_str());
    return why;
}

void test_field_cut_by_the_image_edge(void **)
{
    /* A long lens, tilted: the far end of the field runs off the image by a few pixels. The
     * border's lines are fitted to what is in view and the corner taken from their
     * intersection, so the cut corner still counts and the field comes out right. */
    camera_config_t cc = preset_camera("lab");
    cc.focal_px = 688;
    cc.pos_z = 2.374;
    cc.tilt_deg = 8.1;
    cc.yaw_deg = -6.5;
    cc.k1 = -0.01;
    camera_t *cam = make_camera(cc);
    double u, v;
    camera_project(cam, -FIELD_LENGTH / 2, FIELD_WIDTH / 2, 0, &u, &v);
    assert_true(u < 0); /* the premise: out of the image */
    const cv::Mat still = render(cam, track_sim_still_scene(), 5);
    const track_calib_opts_t o{nullptr, cc.pos_z, nullptr, 0, nullptr, nullptr, 0, 0};
    track_config_t got = track_default_config();
    track_calib_report_t rep{};
    std::string why;
    assert_track_ok(track_calibrate_field(still, o, &got, &rep, &why), why);
    const double e0 = model_error_mm(cam, got, 0), e75 = model_error_mm(cam, got, 0.075);
    std::printf("# the corner (-L/2, +W/2) at (%.1f, %.1f) px, found at (%.1f, %.1f) px; rms "
                "%.2f mm; worst field error %.2f mm at 0, %.2f mm at 75 mm\n", u, v,
                got.corners_px[3][0], got.corners_px[3][1], rep.rms_mm, e0, e75);
    assert_true(rep.rms_mm < 0.5);
    assert_true(e0 < 1.0 && e75 < 2.0);
    camera_destroy(cam);
}

/* Under the sanitizers (DRL_TEST_SANITIZED, tests/CMakeLists.txt) the two accuracy studies over
 * hundreds of frames are left out: every other case runs their code (calibration of each goal
 * style, the pose fit), and they were a third of this binary's time there. */
void skip_when_sanitized()
{
    if (std::getenv("DRL_TEST_SANITIZED"))
        skip();
}

void test_goal_end_in_every_goal_style(void **)
{
    skip_when_sanitized();
    /* Which end of the field has the goal decides the whole pose (a wrong end turns every
     * position by 180 degrees): for a goal box edged by white lines, one without lines (only its
     * grey), and a lined one with no border line across its mouth, with the goal seen on the
     * image's right, bottom, left and top, on the lab camera (MJPG, the shadow, a floor lighter
     * than the carpet beyond its margin). A plain goal used to give the wrong end on three of
     * these four views: the whiteness beyond the whole short side, not just its middle, was
     * counted, and the grey floor is whiter than the carpet. */
    const int styles[3] = {CAMERA_GOAL_LINED, CAMERA_GOAL_PLAIN, CAMERA_GOAL_OPEN};
    const double yaws[4] = {1, 90, 180, -90};
    for (int si = 0; si < 3; si++)
        for (int yi = 0; yi < 4; yi++) {
            camera_config_t cc = preset_camera("lab");
            cc.goal_style = styles[si];
            cc.yaw_deg = yaws[yi];
            if (yi % 2 == 1) { /* the field's long side along the image's short one */
                cc.focal_px = 420;
                cc.pos_z = 1.7;
            }
            auto [cam, still, got, rep] = self_calibrated(cc, cc.pos_z);
            const double e75 = model_error_mm(cam, got, 0.075);
            std::printf("# goal style %d, yaw %.0f: %s; worst error at 75 mm %.2f mm\n",
                        styles[si], yaws[yi], rep.goal_cue, e75);
            assert_true(e75 < 2.0);
            assert_non_null(rep.goal_cue);
            assert_non_null(std::strstr(rep.goal_cue, si == 1 ? "colour" : "lines"));
            camera_destroy(cam);
        }
    /* A field whose goal looks like the carpet around it: no end can be told, and calibration
     * says so instead of guessing (given corners in field order then decide). */
    camera_config_t cc = preset_camera("lab");
    cc.goal_style = CAMERA_GOAL_PLAIN;
    std::memcpy(cc.goal_bgr, cc.carpet_bgr, 3);
    camera_t *cam = make_camera(cc);
    cv::Mat still;
    track_calib_opts_t o;
    std::string why = calibration_refused(cam, &still, &o);
    assert_true(why.find("cannot tell which end") != std::string::npos);
    track_config_t got = track_default_config();
    track_calib_report_t rep{};
    const track_config_t t = track_config_from_camera(cam);
    double corners[4][2];
    std::memcpy(corners, t.corners_px, sizeof corners);
    o.corners_px = corners;
    assert_track_ok(track_calibrate_field(still, o, &got, &rep, &why), why);
    assert_true(model_error_mm(cam, got, 0.075) < 2.0);
    assert_non_null(std::strstr(rep.goal_cue, "order"));
    camera_destroy(cam);
}

/* ---- colours ---- */

int hue_of(const uint8_t bgr[3])
{
    cv::Mat m(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), h;
    cv::cvtColor(m, h, cv::COLOR_BGR2HSV);
    return h.at<cv::Vec3b>(0, 0)[0];
}

bool hue_in(const track_hsv_t &r, int h)
{
    return r.h_lo <= r.h_hi ? (h >= r.h_lo && h <= r.h_hi) : (h >= r.h_lo || h <= r.h_hi);
}

/* Each sampled window takes in its own colour's hue and neither other's, the patch distance is
 * within dist_tol_m of the truth, and the robot then tracks over n random scenes (p95 robot
 * < 3 mm, heading < 5 deg, ball < 3 mm, none missed). */
void assert_windows_and_tracking(camera_t *cam, const camera_config_t &cc,
                                 const track_config_t &cfg, double dist_tol_m, int n,
                                 const char *what)
{
    const int hf = hue_of(cc.front_bgr), hb = hue_of(cc.back_bgr), hball = hue_of(cc.ball_bgr);
    assert_true(hue_in(cfg.front, hf) && !hue_in(cfg.front, hb) && !hue_in(cfg.front, hball));
    assert_true(hue_in(cfg.back, hb) && !hue_in(cfg.back, hf) && !hue_in(cfg.back, hball));
    assert_true(hue_in(cfg.ball, hball) && !hue_in(cfg.ball, hf) && !hue_in(cfg.ball, hb));
    assert_true(std::fabs(cfg.patch_distance_m - 2 * cc.patch_offset_m) < dist_tol_m);
    acc_t a = accuracy(cam, cfg, n, 6, 0);
    std::printf("# %s: p95 robot %.2f mm, heading %.2f deg, ball %.2f mm, %d missed\n", what,
                a.pos, a.head, a.ball, a.missed);
    assert_int_equal(a.missed, 0);
    assert_true(a.pos < 3 && a.head < 5 && a.ball < 3);
}

void test_sample_colours_then_track(void **)
{
    /* Yellow front and azure back patches (not the defaults), MJPG, shadow: the default windows
     * see no robot; sampled ones do, and track well. */
    camera_config_t cc = wide_lab_colours(75);
    cc.shadow = 0.45;
    cc.shadow_u = 0.35;
    cc.shadow_v = 0.45;
    track_config_t exact;
    camera_t *cam = make_camera_config(cc, &exact);
    cv::RNG rng(2);
    {
        track_tracker_t tr(exact);
        int seen = 0;
        for (int i = 0; i < 20; i++) {
            track_result_t r;
            tr.process(render(cam, track_sim_random_scene(rng), (uint64_t)i), &r);
            seen += r.robot_seen;
        }
        assert_int_equal(seen, 0);
    }
    cv::Mat still = render(cam, track_sim_still_scene(), 1);
    track_config_t cfg = exact;
    std::string rep, why;
    assert_track_ok(track_sample_colours(still, &cfg, &rep, &why), why);
    std::printf("# %s\n", rep.c_str());
    assert_windows_and_tracking(cam, cc, cfg, 0.002, 80, "sampled colours, MJPG, shadow, wide lens");
    camera_destroy(cam);
}

void test_sample_colours_at_given_pixels(void **)
{
    /* The robot facing away from the goal: the search, which takes the patch nearer the goal for
     * the front, swaps the two windows (every heading would be 180 degrees off); with the
     * patches' and the ball's pixels given (as clicked), the windows are right and the robot
     * tracks, whichever way it faces. */
    camera_config_t cc = wide_lab_colours(75);
    track_config_t exact;
    camera_t *cam = make_camera_config(cc, &exact);
    camera_scene_t s = track_sim_still_scene();
    s.robot.theta = M_PI - 0.3;
    cv::Mat still = render(cam, s, 1);
    const int hf = hue_of(cc.front_bgr), hb = hue_of(cc.back_bgr);
    track_config_t cfg = exact;
    std::string rep, why;
    assert_track_ok(track_sample_colours(still, &cfg, &rep, &why), why);
    assert_true(hue_in(cfg.front, hb) && hue_in(cfg.back, hf)); /* swapped, as documented */
    /* The pixels: the patch centres at the top's height, the ball's centre; 3 px off, as a
     * click is. */
    double at[3][2];
    const double ct = std::cos(s.robot.theta), st = std::sin(s.robot.theta);
    for (int k = 0; k < 2; k++) {
        const double off = k == 0 ? cc.patch_offset_m : -cc.patch_offset_m;
        camera_project(cam, s.robot.x + off * ct, s.robot.y + off * st, cc.robot_height_m,
                       &at[k][0], &at[k][1]);
    }
    camera_project(cam, s.ball.x, s.ball.y, cc.ball_radius_m, &at[2][0], &at[2][1]);
    for (int k = 0; k < 3; k++)
        at[k][0] += 2, at[k][1] -= 2;
    cfg = exact;
    assert_track_ok(track_sample_colours_at(still, &cfg, at, &rep, &why), why);
    std::printf("# at given pixels: %s\n", rep.c_str());
    /* The blobs' centroids sit 1-3 mm further apart than the patches' centres over headings
     * (measured: 39.0-40.9 mm for 38 mm; the seam between the patches is lost to the hue
     * split), so the distance's tolerance is wider than the search's test at its one heading. */
    assert_windows_and_tracking(cam, cc, cfg, 0.004, 40, "colours from given pixels");
    /* A pixel on bare carpet, one blob given twice, a pixel outside the image. */
    double bad[3][2];
    std::memcpy(bad, at, sizeof bad);
    camera_project(cam, 0.5, 0.3, 0, &bad[2][0], &bad[2][1]);
    assert_int_equal(track_sample_colours_at(still, &cfg, bad, &rep, &why), TRACK_ERR_NOTFOUND);
    assert_true(why.find("no coloured blob at") != std::string::npos);
    assert_true(why.find("ball") != std::string::npos);
    std::memcpy(bad, at, sizeof bad);
    std::memcpy(bad[1], at[0], sizeof bad[1]);
    assert_int_equal(track_sample_colours_at(still, &cfg, bad, &rep, &why), TRACK_ERR_NOTFOUND);
    assert_true(why.find("front patch and the back patch are the same blob") != std::string::npos);
    bad[1][0] = 5000;
    assert_int_equal(track_sample_colours_at(still, &cfg, bad, &rep, &why), TRACK_ERR_ARG);
    assert_true(why.find("outside the image") != std::string::npos);
    camera_destroy(cam);
}

void test_robot_in_deep_shadow_is_seen(void **)
{
    /* A dim field (a strong lighting gradient, vignetting) with a deep soft shadow, 60 % gain
     * loss at its core: the colours sampled from a still frame with the robot in the light
     * must still find the patches at the field's dark end, in the shadow and the gradient's
     * low side, where the blue patch falls to V 35-45 (the carpet there: V 40). A value floor
     * of 60 lost the robot in 5 of 100 random frames of this camera, all there. */
    camera_config_t cc = preset_camera("dim");
    track_config_t cfg;
    camera_t *cam = make_camera_config(cc, &cfg);
    std::string rep, why;
    assert_track_ok(track_sample_colours(render(cam, track_sim_still_scene(), 1), &cfg, &rep, &why),
                    why);
    std::printf("# %s\n", rep.c_str());
    track_tracker_t tr(cfg);
    int seen = 0, n = 0;
    double worst = 0;
    for (int k = 0; k < 16; k++, n++) {
        camera_scene_t s = track_sim_still_scene();
        s.robot.x = -0.6 + 0.03 * std::cos(3.0 * k);
        s.robot.y = 0.02 + 0.017 * k;
        s.robot.theta = -M_PI + k * (2 * M_PI / 16);
        track_result_t r;
        assert_int_equal(tr.process(render(cam, s, (uint64_t)k + 2), &r), TRACK_OK);
        if (r.robot_seen) {
            seen++;
            worst = std::max(worst, track_sim_error(r, s).robot_mm);
        }
    }
    std::printf("# robot at the dark end: seen %d of %d, worst %.2f mm\n", seen, n, worst);
    assert_int_equal(seen, n);
    assert_true(worst < 2.0);
    camera_destroy(cam);
}

void test_sample_colours_refuses_overlap(void **)
{
    /* A front patch of nearly the ball's orange: refused, naming both. Two blues for the two
     * patches (hues about 103 and 114): refused, saying the pair was found at its distance and
     * why it was not taken, not only that no pair was found. */
    const uint8_t colours[2][2][3] = {{{20, 120, 250}, {220, 90, 20}}, {{230, 140, 20}, {220, 60, 20}}};
    const char *says[2][2] = {{"front patch", "ball"}, {"38 mm apart", "too close to tell the patches apart"}};
    for (int k = 0; k < 2; k++) {
        camera_config_t cc = preset_camera("wide");
        std::memcpy(cc.front_bgr, colours[k][0], 3);
        std::memcpy(cc.back_bgr, colours[k][1], 3);
        track_config_t cfg;
        camera_t *cam = make_camera_config(cc, &cfg);
        const track_config_t before = cfg;
        std::string rep, why;
        assert_int_equal(track_sample_colours(render(cam, track_sim_still_scene(), 1), &cfg, &rep,
                                              &why),
                         TRACK_ERR_NOTFOUND);
        std::printf("# %s\n", why.c_str());
        assert_true(why.find(says[k][0]) != std::string::npos &&
                    why.find(says[k][1]) != std::string::npos);
        assert_true(std::memcmp(&before.front, &cfg.front, sizeof cfg.front) == 0);
        camera_destroy(cam);
    }
}

void test_ball_rim_never_joins_a_patch(void **)
{
    /* A yellow front patch with the orange ball touching the robot's front, blurred: the ball's
     * yellowish rim must not pull the front patch's centroid (nor become a patch). */
    camera_config_t cc = wide_lab_colours(0);
    cc.blur_sigma_px = 1.2;
    track_config_t cfg;
    camera_t *cam = make_camera_config(cc, &cfg);
    /* A wide front window: it takes in orange-yellow rims. */
    set_windows(&cfg, {0, 17, 100, 255, 60, 255}, {18, 40, 90, 255, 50, 255},
                {90, 112, 110, 255, 40, 255});
    track_tracker_t tr(cfg);
    double worst_p = 0, worst_h = 0;
    for (const ring_scene_t &c : ball_ring(cam, tr, 0.45, 0.3, 0.001)) {
        worst_p = std::max(worst_p, c.err.robot_mm);
        worst_h = std::max(worst_h, c.err.heading_deg);
        /* The patch pair is the real one: its front is not the ball. */
        const track_result_t &r = c.r;
        assert_true(std::hypot(r.front_px[0] - r.ball_px[0], r.front_px[1] - r.ball_px[1]) > 5);
    }
    std::printf("# ball touching a yellow front patch: worst robot %.2f mm, heading %.2f deg\n",
                worst_p, worst_h);
    assert_true(worst_p < 2.0);
    assert_true(worst_h < 3.0);
    camera_destroy(cam);
}

void test_ball_half_hidden_by_the_top(void **)
{
    /* A camera 1.6 m up with a 480 px lens, MJPG, motion blur over 1/60 s, the robot pushing
     * the ball outwards at 0.3 m/s near the end of the field: the top, 75 mm up, leans outwards
     * in the image over up to half of the ball, and the blur thins what is left of its mask.
     * The outline fit alone then failed (fewer than 10 outline pixels, the mask broken where
     * the ball crosses the white goal line) and left the centroid of the visible crescent,
     * millimetres outwards. */
    camera_config_t cc = preset_camera("wide");
    std::tie(cc.pos_z, cc.focal_px, cc.jpeg_quality, cc.exposure_s) =
        std::make_tuple(1.6, 480.0, 75, 1.0 / 60);
    track_config_t exact;
    camera_t *cam = make_camera_config(cc, &exact);
    double worst[2] = {0, 0}, mean[2] = {0, 0};
    int n = 0;
    for (int primed = 0; primed < 2; primed++) {
        track_tracker_t tr(exact);
        cv::RNG rng(4);
        /* primed: the tracker has seen the ball clear first (10 random scenes, the ball apart
         * from the robot), so it holds a hidden ball's radius at the clear balls' one. */
        for (int k = 0; k < 10 * primed; k++) {
            track_result_t r;
            assert_int_equal(tr.process(render(cam, track_sim_random_scene(rng), 100 + k), &r),
                             TRACK_OK);
        }
        n = 0;
        for (double x = 0.40; x <= 0.68 + 1e-9; x += 0.02)
            for (double th : {-0.4, 0.0, 0.3}) {
                camera_scene_t s = ball_at_front(cc, x, 0.05, th, 0.0);
                s.robot_vel[0] = s.ball_vel[0] = 0.3 * std::cos(th);
                s.robot_vel[1] = s.ball_vel[1] = 0.3 * std::sin(th);
                track_result_t r;
                assert_int_equal(tr.process(render(cam, s, (uint64_t)n), &r), TRACK_OK);
                assert_true(r.ball_seen && r.robot_seen);
                const double e = track_sim_error(r, s).ball_mm;
                worst[primed] = std::max(worst[primed], e);
                mean[primed] += e;
                n++;
            }
        mean[primed] /= n;
        std::printf("# ball pushed outwards, half hidden by the top%s: mean %.2f mm, worst %.2f mm "
                    "over %d frames\n", primed ? ", radius from clear balls" : "", mean[primed],
                    worst[primed], n);
    }
    /* Measured: fresh, mean 1.55 mm, worst 5.39 mm (at the goal line; the outline fit alone:
     * mean 1.80 mm, worst 7.90 mm); primed, where a free fit's radius strays from the clear
     * balls' the radius is held at theirs: mean 1.40 mm, the same worst. */
    assert_true(mean[0] < 2.0 && worst[0] < 6.5);
    assert_true(mean[1] < mean[0] && worst[1] < worst[0] + 0.5);
    camera_destroy(cam);
}

void test_min_ball_area_follows_the_camera(void **)
{
    /* A camera 2.4 m up with a 486 px lens (k1 -0.18, tilted 5.5 deg, the field along the
     * image's height): a free ball is about 36 px, and pushed by the robot it is up to half
     * hidden by the top. On lab-like videos of such cameras the default minimum of 25 px lost
     * the ball in 10-14 of 16 pushing frames (and the robot in up to 5); calibration lowers the
     * minimum to 30 % of the smallest ball image on the field, measured here against the true
     * camera's projection of a ball at the field's corners. A close camera keeps the default. */
    camera_config_t cc = preset_camera("lab");
    std::tie(cc.pos_z, cc.focal_px, cc.k1, cc.tilt_deg, cc.yaw_deg, cc.shadow) =
        std::make_tuple(2.4, 486.0, -0.18, 5.5, -90.0, 0.0);
    auto [cam, still, got, rep] = self_calibrated(cc, cc.pos_z);
    double r_min = 1e9;
    for (int kk = 0; kk < 4; kk++) {
        const double x = TRACK_CORNERS_M[kk][0], y = TRACK_CORNERS_M[kk][1], zb = cc.ball_radius_m;
        double u0, v0, u1, v1;
        camera_project(cam, x, y, zb, &u0, &v0);
        camera_project(cam, x - std::copysign(zb, x), y, zb, &u1, &v1);
        r_min = std::min(r_min, std::hypot(u1 - u0, v1 - v0));
    }
    const double want = 0.3 * M_PI * r_min * r_min;
    std::printf("# camera 2.4 m up, f 486 px: min_ball_area_px %d (30 %% of the smallest ball "
                "image, %.1f px, is %.1f)\n", got.min_ball_area_px, M_PI * r_min * r_min, want);
    assert_true(std::fabs(got.min_ball_area_px - want) <= 1.0);
    assert_true(got.min_ball_area_px < 25);
    camera_destroy(cam);
    /* The lab camera (2 m, 560 px): the ball is larger, the default stays. */
    auto [cam2, still2, got2, rep2] = self_calibrated(preset_camera("lab"), 2.0);
    assert_int_equal(got2.min_ball_area_px, track_default_config().min_ball_area_px);
    camera_destroy(cam2);
}

void test_small_field_calibrates_and_says_so(void **)
{
    /* A camera 3 m up with a 420 px lens looking straight down: the field fills under a tenth of
     * the image (once refused: "a border should enclose >= 10 %"). It calibrates, and the report
     * gives a patch's image size, which for a pinhole camera looking straight down is the
     * patch's area at f / (height - 75 mm) pixels per metre: 0.028 x 0.06 x 143.6^2 = 34.6 px. */
    camera_config_t cc = preset_camera("wide");
    std::tie(cc.pos_z, cc.focal_px, cc.k1, cc.k2, cc.tilt_deg) = std::make_tuple(3.0, 420.0, 0.0, 0.0, 0.0);
    auto [cam, still, got, rep] = self_calibrated(cc, cc.pos_z);
    const double ppm = cc.focal_px / (cc.pos_z - 0.075);
    const double want = 0.028 * 0.06 * ppm * ppm;
    std::printf("# field small in the image: patch %.1f px (pinhole, straight down: %.1f)\n",
                rep.patch_px, want);
    assert_true(std::fabs(rep.patch_px - want) < 0.03 * want);
    camera_destroy(cam);
}

/* The ball's centre from its outline's edges along rays, against the centroid of its colour
 * likelihood, for a ball across a white line (half its background white, half carpet) on the
 * lab camera with a sampled-like ball window that stops short of the rim's yellowish hues: the
 * rays must place it within 2 mm and clearly better than the centroid. (The hardest places are
 * those where the line's edge runs a fraction of a pixel outside the ball's: a third colour
 * too thin to be seen on the ray.) */
void test_ball_edges_across_a_line(void **)
{
    camera_config_t cc = wide_lab_colours(75);
    track_config_t cfg;
    camera_t *cam = make_camera_config(cc, &cfg);
    set_windows(&cfg, {0, 17, 112, 255, 90, 255}, LAB_FRONT, LAB_BACK);
    track_config_t cen = cfg;
    cen.ball_fit = 0;
    track_tracker_t rays(cfg), cent(cen);
    double worst_rays = 0, worst_cent = 0;
    int frame = 0;
    for (double x : {-0.024, -0.012, 0.0, 0.012, 0.024})
        for (double y : {-0.3, 0.35}) {
            camera_scene_t s = track_sim_still_scene();
            s.robot = field_pose_t{-0.5, 0.0, 0.4};
            s.ball = field_point_t{x, y};
            const cv::Mat img = render(cam, s, (uint64_t)frame++);
            track_result_t a, b;
            assert_int_equal(rays.process(img, &a), TRACK_OK);
            assert_int_equal(cent.process(img, &b), TRACK_OK);
            assert_true(a.ball_seen && b.ball_seen);
            worst_rays = std::max(worst_rays, track_sim_error(a, s).ball_mm);
            worst_cent = std::max(worst_cent, track_sim_error(b, s).ball_mm);
        }
    std::printf("# ball across the centre line: worst %.2f mm from edges, %.2f mm from the "
                "centroid\n", worst_rays, worst_cent);
    assert_true(worst_rays < 2.0 && worst_rays < 0.8 * worst_cent);
    std::string why;
    cfg.ball_fit = -1;
    assert_int_equal(track_config_check(&cfg, &why), TRACK_ERR_FORMAT);
    assert_true(why.find("ball_fit") != std::string::npos);
    camera_destroy(cam);
}

/* ---- morph_px ---- */

void test_morph_px_odd_and_unbiased(void **)
{
    track_config_t c = track_default_config();
    std::string why;
    for (int m : {2, 4, 6}) {
        c.morph_px = m;
        assert_int_equal(track_config_check(&c, &why), TRACK_ERR_FORMAT);
        assert_true(why.find("odd") != std::string::npos);
    }
    for (int m : {0, 1, 3, 5, 7}) {
        c.morph_px = m;
        assert_int_equal(track_config_check(&c, &why), TRACK_OK);
    }
    /* Centroids do not move with the kernel size: mean offset between morph 1 and 3 or 5 over
     * frames stays below 0.05 px (an even kernel shifted it by half a pixel or more). */
    camera_t *cam = make_camera(camera_default_config());
    track_config_t base = track_config_from_camera(cam);
    base.morph_px = 1;
    track_tracker_t t1(base);
    for (int m : {3, 5}) {
        track_config_t cm = base;
        cm.morph_px = m;
        track_tracker_t tm(cm);
        cv::RNG rng(12);
        double du = 0, dv = 0;
        int n = 0;
        for (int i = 0; i < 30; i++) {
            cv::Mat img = render(cam, track_sim_random_scene(rng), (uint64_t)i);
            track_result_t a, b;
            t1.process(img, &a);
            tm.process(img, &b);
            if (!a.robot_seen || !b.robot_seen)
                continue;
            du += b.front_px[0] - a.front_px[0] + b.back_px[0] - a.back_px[0];
            dv += b.front_px[1] - a.front_px[1] + b.back_px[1] - a.back_px[1];
            n += 2;
        }
        assert_true(n > 40);
        std::printf("# morph_px %d: mean centroid shift (%.3f, %.3f) px\n", m, du / n, dv / n);
        assert_true(std::fabs(du / n) < 0.05 && std::fabs(dv / n) < 0.05);
    }
    camera_destroy(cam);
}

/* ---- a lab camera end to end ---- */

void test_lab_camera_motion_blur_and_out_of_view(void **)
{
    camera_config_t cc = preset_camera("wide");
    cc.jpeg_quality = 75;
    cc.exposure_s = 1.0 / 60;
    track_config_t cfg;
    camera_t *cam = make_camera_config(cc, &cfg);
    acc_t a = accuracy(cam, cfg, 80, 14, 0.4);
    std::printf("# MJPG + motion blur, exact model: p95 robot %.2f mm, heading %.2f deg, ball %.2f "
                "mm, %d missed\n", a.pos, a.head, a.ball, a.missed);
    assert_int_equal(a.missed, 0);
    assert_true(a.pos < 2.0 && a.head < 3.0 && a.ball < 2.0);
    /* Out of view: off the carpet beyond the image edge, or only half in the image. */
    track_tracker_t tr(cfg);
    camera_scene_t s = track_sim_still_scene();
    s.robot_present = 0;
    track_result_t r;
    tr.process(render(cam, s, 3), &r);
    assert_false(r.robot_seen);
    s.robot_present = 1;
    double u, v;
    for (double x = 0.9; x < 1.5; x += 0.01) {
        camera_project(cam, x, 0, 0.075, &u, &v);
        if (u > cc.width)
            break;
        s.robot = field_pose_t{x, 0, M_PI / 2};  /* patches side by side across the edge */
    }
    s.robot.x += 0.005;
    tr.process(render(cam, s, 4), &r);
    assert_false(r.robot_seen);
    camera_destroy(cam);
}

/* The largest image u of a patch (side 0 front, 1 back) of a robot at pose p, or of its top
 * (side 2), on the renderer's own projection: rectangles by their corners, discs by 64 points. */
double max_u_of(camera_t *cam, const field_pose_t &p, int side)
{
    const camera_config_t &c = *camera_config(cam);
    const double ct = std::cos(p.theta), st = std::sin(p.theta), z = c.robot_height_m;
    const double off = side == 0 ? c.patch_offset_m : -c.patch_offset_m;
    const double hl = side == 2 ? c.robot_size_m / 2 : c.patch_length_m / 2,
                 hw = side == 2 ? c.robot_size_m / 2 : c.patch_width_m / 2;
    const double cx = side == 2 ? 0 : off;
    double best = -1e9, u, v;
    for (int i = 0; i < 64; i++) {
        double a, b;
        if (side < 2 && c.round_patches) {
            a = cx + hl * std::cos(2 * M_PI * i / 64);
            b = hl * std::sin(2 * M_PI * i / 64);
        } else {
            a = cx + (i & 1 ? hl : -hl);
            b = i & 2 ? hw : -hw;
        }
        camera_project(cam, p.x + ct * a - st * b, p.y + st * a + ct * b, z, &u, &v);
        best = std::max(best, u);
    }
    return best;
}

void test_robot_half_out_of_view(void **)
{
    /* A long lens cuts the field's ends off the image. The robot driven out across the right
     * edge: while both patches are whole in the image (all of them at least 2 px inside) it is
     * reported, in place, even with its top cut by the edge; once a patch is cut (any of it
     * beyond the last pixel's centre) never. The patches side by side along the edge (heading
     * 90 deg): rectangles leave 7.5 mm of the top beyond them, discs 30 mm across 22.5 mm. */
    for (int round = 0; round < 2; round++) {
        camera_config_t cc = camera_default_config();
        cc.focal_px = 1000;
        if (round) {
            cc.round_patches = 1;
            cc.patch_length_m = 0.03;
        }
        track_config_t cfg;
        camera_t *cam = make_camera_config(cc, &cfg);
        if (round)
            cfg.patch_size_m[0] = cfg.patch_size_m[1] = 0.03;
        track_tracker_t tr(cfg);
        const double last = cc.width - 1;
        int whole_top_cut = 0, whole = 0, cut = 0;
        double worst = 0;
        for (double x = 0.62; x < 0.72; x += 0.001) {
            camera_scene_t s = empty_scene();
            s.robot_present = 1;
            s.robot = field_pose_t{x, 0.05, M_PI / 2};
            const double pu = std::max(max_u_of(cam, s.robot, 0), max_u_of(cam, s.robot, 1));
            const double tu = max_u_of(cam, s.robot, 2);
            track_result_t r;
            assert_int_equal(tr.process(render(cam, s, 1), &r), TRACK_OK);
            if (pu < last - 2) {
                whole++;
                whole_top_cut += tu > last;
                if (!r.robot_seen)
                    std::printf("# x %.3f: patches to u %.1f, top to %.1f: not seen\n", x, pu, tu);
                assert_true(r.robot_seen);
                const double e = 1000 * std::hypot(r.robot.x - s.robot.x, r.robot.y - s.robot.y);
                if (tu > last)
                    worst = std::max(worst, e);
            } else if (pu > last) {
                cut++;
                if (r.robot_seen)
                    std::printf("# x %.3f: patches to u %.1f: seen\n", x, pu);
                assert_false(r.robot_seen);
            }
        }
        std::printf("# %s patches: %d frames whole (%d with the top cut, worst %.2f mm there), %d "
                    "cut\n", round ? "round" : "rectangular", whole, whole_top_cut, worst, cut);
        assert_true(whole_top_cut >= 3 && cut >= 10);
        assert_true(worst < 1.5);
        camera_destroy(cam);
    }
}

void test_nothing_off_the_field_disturbs(void **)
{
    /* Beyond the carpet (more than 0.15 m off the field, where the default camera sees floor):
     * a decoy robot (two patch-coloured rectangles 38 mm apart, larger than the real patches),
     * a decoy ball larger than the real one, and a large block of each tracked colour. The
     * real robot and ball are found where they are, as without the clutter; with nothing on
     * the field nothing is reported. (A shorter lens than the default, to see floor.) */
    camera_config_t cc = camera_default_config();
    cc.focal_px = 500;
    track_config_t cfg;
    camera_t *cam = make_camera_config(cc, &cfg);
    const track_geometry_t g(cfg);
    auto off_field = [&](int u, int v) {
        for (double z : {0.0, 0.075}) {
            const field_point_t p = g.to_field(u, v, z);
            if (std::fabs(p.x) < FIELD_LENGTH / 2 + 0.15 && std::fabs(p.y) < FIELD_WIDTH / 2 + 0.15)
                return false;
        }
        return true;
    };
    /* The decoys at the image's right edge, in the middle, and the blocks at the corners. */
    const int du = cc.width - 40, dv = cc.height / 2;
    assert_true(off_field(du - 20, dv - 60) && off_field(du + 20, dv + 60));
    assert_true(off_field(0, 0) && off_field(cc.width - 1, 0) && off_field(0, cc.height - 1));
    auto clutter = [&](cv::Mat img) {
        const cv::Scalar ball(cc.ball_bgr[0], cc.ball_bgr[1], cc.ball_bgr[2]),
            front(cc.front_bgr[0], cc.front_bgr[1], cc.front_bgr[2]),
            back(cc.back_bgr[0], cc.back_bgr[1], cc.back_bgr[2]);
        cv::rectangle(img, cv::Rect(du - 10, dv - 40, 9, 20), front, cv::FILLED);
        cv::rectangle(img, cv::Rect(du + 1, dv - 40, 9, 20), back, cv::FILLED);
        cv::circle(img, cv::Point(du, dv + 40), 7, ball, cv::FILLED);
        cv::rectangle(img, cv::Rect(0, 0, 14, 14), ball, cv::FILLED);
        cv::rectangle(img, cv::Rect(cc.width - 14, 0, 14, 14), front, cv::FILLED);
        cv::rectangle(img, cv::Rect(0, cc.height - 14, 14, 14), back, cv::FILLED);
        return img;
    };
    const camera_scene_t s = track_sim_still_scene();
    track_tracker_t tr(cfg);
    track_result_t clean, r;
    assert_int_equal(tr.process(render(cam, s, 1), &clean), TRACK_OK);
    assert_true(clean.robot_seen && clean.ball_seen);
    track_tracker_t tr2(cfg);
    assert_int_equal(tr2.process(clutter(render(cam, s, 1)), &r), TRACK_OK);
    assert_true(r.robot_seen && r.ball_seen);
    std::printf("# with clutter off the field: robot moved %.3f mm, ball %.3f mm\n",
                1000 * std::hypot(r.robot.x - clean.robot.x, r.robot.y - clean.robot.y),
                1000 * std::hypot(r.ball.x - clean.ball.x, r.ball.y - clean.ball.y));
    assert_true(std::hypot(r.robot.x - clean.robot.x, r.robot.y - clean.robot.y) < 1e-4);
    assert_true(std::hypot(r.ball.x - clean.ball.x, r.ball.y - clean.ball.y) < 1e-4);
    track_tracker_t tr3(cfg);
    assert_int_equal(tr3.process(clutter(render(cam, empty_scene(), 1)), &r), TRACK_OK);
    assert_false(r.robot_seen);
    assert_false(r.ball_seen);
    camera_destroy(cam);
}

/* The patch-rectangle fit against the patch centroids, on the lab camera (wide lens, MJPG,
 * motion blur, lab colours): the fit must place the heading clearly better (it uses the patches'
 * long edges, centroids only their areas) and the position no worse; with patch sizes in the
 * config that are wrong by a third it still tracks (the sizes are fitted, or it falls back to
 * the centroids), and pose_fit is checked and kept by a config round trip. */
void test_pose_fit_beats_centroids(void **)
{
    skip_when_sanitized();
    camera_config_t cc = wide_lab_colours(75);
    cc.exposure_s = 1.0 / 60;
    track_config_t cfg;
    camera_t *cam = make_camera_config(cc, &cfg);
    set_windows(&cfg, cfg.ball, LAB_FRONT, LAB_BACK);
    track_config_t cen = cfg;
    cen.pose_fit = 0;
    const acc_t fit = accuracy(cam, cfg, 120, 21, 0.4), old = accuracy(cam, cen, 120, 21, 0.4);
    std::printf("# pose fit: p95 robot %.2f mm, heading %.2f deg; centroids: %.2f mm, %.2f deg\n",
                fit.pos, fit.head, old.pos, old.head);
    assert_int_equal(fit.missed, 0);
    assert_int_equal(old.missed, 0);
    assert_true(fit.head < 0.6 && fit.head < 0.5 * old.head);
    assert_true(fit.pos < old.pos);
    track_config_t wrong = cfg;
    wrong.patch_size_m[0] = 0.038;
    wrong.patch_size_m[1] = 0.045;
    const acc_t w = accuracy(cam, wrong, 60, 22, 0.4);
    std::printf("# pose fit, patch sizes wrong in the config: p95 robot %.2f mm, heading %.2f deg\n",
                w.pos, w.head);
    assert_int_equal(w.missed, 0);
    assert_true(w.pos < 1.0 && w.head < 0.8);
    std::string why;
    cfg.pose_fit = 2;
    assert_int_equal(track_config_check(&cfg, &why), TRACK_ERR_FORMAT);
    assert_true(why.find("pose_fit") != std::string::npos);
    char path[] = "/tmp/test_pose_fit_XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(track_config_save(path, &cen, &why), TRACK_OK);
    track_config_t back = track_default_config();
    assert_int_equal(track_config_load(path, &back, &why), TRACK_OK);
    assert_int_equal(back.pose_fit, 0);
    unlink(path);
    camera_destroy(cam);
}

/* The camera's supersampled drawing averages over each pixel: with no noise, blur, lens or
 * shading, the front patch's cover (each pixel's fraction of patch colour between the top's and
 * the patch's) has the centroid of its projected quadrilateral (camera_project of its corners;
 * a pinhole keeps it a quadrilateral) within 0.02 px and its area within 3 % (OpenCV's fill
 * takes in the fine pixels its edges touch: half a fine pixel all round, 1/16 px at 8 times),
 * at any heading; pixels away from the objects are the same as without supersampling. */
/* The default camera without noise, optical blur and shading, drawing k times finer. */
camera_config_t ideal_camera(int supersample)
{
    camera_config_t cc = camera_default_config();
    cc.noise_sigma = cc.blur_sigma_px = cc.light_gradient = cc.vignette = 0;
    cc.supersample = supersample;
    return cc;
}

void test_camera_supersample_averages_pixels(void **)
{
    const camera_config_t cc = ideal_camera(8);
    camera_t *cam = make_camera(cc), *cam1 = make_camera(ideal_camera(1));
    for (double th : {0.0, 0.3, 0.8, 1.4}) {
        camera_scene_t s = track_sim_still_scene();
        s.ball_present = 0;
        s.robot.theta = th;
        const cv::Mat img = render(cam, s, 1), img1 = render(cam1, s, 1);
        /* The front patch's corners, projected. */
        const double ct = std::cos(th), st = std::sin(th), off = cc.patch_offset_m,
                     hl = cc.patch_length_m / 2, hw = cc.patch_width_m / 2;
        const double pl[4][2] = {{off + hl, hw}, {off - hl, hw}, {off - hl, -hw}, {off + hl, -hw}};
        double u[4], v[4], area = 0, gx = 0, gy = 0;
        for (int i = 0; i < 4; i++)
            assert_int_equal(camera_project(cam, s.robot.x + ct * pl[i][0] - st * pl[i][1],
                                            s.robot.y + st * pl[i][0] + ct * pl[i][1],
                                            cc.robot_height_m, &u[i], &v[i]),
                             CAMERA_OK);
        for (int i = 0; i < 4; i++) {
            const int n = (i + 1) % 4;
            const double cr = u[i] * v[n] - u[n] * v[i];
            area += cr / 2;
            gx += (u[i] + u[n]) * cr / 6;
            gy += (v[i] + v[n]) * cr / 6;
        }
        gx /= area;
        gy /= area;
        area = std::fabs(area);
        const double P[3] = {(double)cc.front_bgr[0], (double)cc.front_bgr[1], (double)cc.front_bgr[2]},
                     T[3] = {(double)cc.robot_top_bgr[0], (double)cc.robot_top_bgr[1],
                             (double)cc.robot_top_bgr[2]};
        double pt2 = 0, cover = 0, mx = 0, my = 0;
        for (int ch = 0; ch < 3; ch++)
            pt2 += (P[ch] - T[ch]) * (P[ch] - T[ch]);
        const double cu = (u[0] + u[2]) / 2, cv_ = (v[0] + v[2]) / 2;
        double bu, bv; /* the back patch's centre: count only the pixels nearer the front's */
        assert_int_equal(camera_project(cam, s.robot.x - ct * off, s.robot.y - st * off,
                                        cc.robot_height_m, &bu, &bv),
                         CAMERA_OK);
        /* ... and inside the robot's top (1 px in from its edge, which mixes with the carpet). */
        std::vector<cv::Point2f> top;
        const double h = cc.robot_size_m / 2;
        const double corner[4][2] = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
        for (const auto &c : corner) {
            double tu, tv;
            assert_int_equal(camera_project(cam, s.robot.x + ct * c[0] - st * c[1],
                                            s.robot.y + st * c[0] + ct * c[1], cc.robot_height_m,
                                            &tu, &tv),
                             CAMERA_OK);
            top.emplace_back((float)tu, (float)tv);
        }
        for (int y = (int)cv_ - 14; y <= (int)cv_ + 14; y++)
            for (int x = (int)cu - 14; x <= (int)cu + 14; x++) {
                if (std::hypot(x - cu, y - cv_) >= std::hypot(x - bu, y - bv) ||
                    cv::pointPolygonTest(top, cv::Point2f((float)x, (float)y), true) < 1.0)
                    continue;
                const uint8_t *q = img.ptr<uint8_t>(y) + 3 * x;
                double a = 0;
                for (int ch = 0; ch < 3; ch++)
                    a += (q[ch] - T[ch]) * (P[ch] - T[ch]);
                const double f = std::clamp(a / pt2, 0.0, 1.0);
                cover += f;
                mx += f * x;
                my += f * y;
            }
        mx /= cover;
        my /= cover;
        std::printf("# supersampled patch, heading %.1f rad: cover %.2f px, area %.2f px, centroid "
                    "off by (%.3f, %.3f) px\n", th, cover, area, mx - gx, my - gy);
        assert_true(std::fabs(cover - area) < 0.03 * area);
        assert_true(std::hypot(mx - gx, my - gy) < 0.02);
        /* Far from the robot (the field's opposite corner) nothing changed. */
        assert_true(cv::norm(img(cv::Rect(500, 350, 100, 100)), img1(cv::Rect(500, 350, 100, 100)),
                             cv::NORM_INF) == 0);
    }
    camera_destroy(cam1);
    camera_destroy(cam);
}

/* ---- intrinsics from a chessboard ---- */

void test_chessboard_intrinsics(void **)
{
    /* Frames of a 9 x 6 (inner corners) board of 30 mm squares through a known lens, rendered
     * pixel by pixel: each pixel's undistorted ray meets the board's plane. */
    const cv::Matx33d K(560, 0, 319.5, 0, 560, 239.5, 0, 0, 1);
    const std::vector<double> D{-0.1, 0.01, 0, 0, 0};
    const int W = 640, H = 480;
    std::vector<cv::Point2d> px, und;
    for (int v = 0; v < H; v++)
        for (int u = 0; u < W; u++)
            px.emplace_back(u, v);
    cv::undistortPoints(px, und, K, D);
    const double sq = 0.03;
    std::vector<cv::Mat> frames;
    const double poses[6][6] = {{0.25, 0.1, 0.0, -0.12, -0.08, 0.55}, {-0.3, 0.2, 0.1, -0.15, -0.06, 0.6},
                                {0.1, -0.35, -0.1, -0.1, -0.1, 0.5}, {0.2, 0.3, 0.2, -0.2, -0.05, 0.65},
                                {-0.2, -0.25, 0.0, -0.05, -0.12, 0.55}, {0.0, 0.0, 0.3, -0.13, -0.09, 0.45}};
    for (const auto &ps : poses) {
        cv::Matx33d R;
        cv::Rodrigues(cv::Vec3d(ps[0], ps[1], ps[2]), R);
        const cv::Vec3d t(ps[3], ps[4], ps[5]);
        /* Board plane z = 0 in board coordinates: camera point = R X + t. */
        const cv::Vec3d n = R * cv::Vec3d(0, 0, 1);
        const double dn = n.dot(t);
        cv::Mat img(H, W, CV_8UC3);
        for (int i = 0; i < W * H; i++) {
            const cv::Vec3d ray(und[(size_t)i].x, und[(size_t)i].y, 1.0);
            const double s = dn / n.dot(ray);
            const cv::Vec3d X = R.t() * (s * ray - t);
            /* Squares from -1 to 10 along x and -1 to 7 along y: inner corners 0..8 x 0..5. */
            const int cx = (int)std::floor(X[0] / sq), cy = (int)std::floor(X[1] / sq);
            uint8_t c = 200;
            if (cx >= -1 && cx < 9 && cy >= -1 && cy < 6)
                c = ((cx + cy) & 1) ? 230 : 25;
            img.at<cv::Vec3b>(i / W, i % W) = cv::Vec3b(c, c, c);
        }
        cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
        frames.push_back(img);
    }
    track_camera_t k{};
    double rms = 0;
    int used = 0;
    std::string why;
    assert_track_ok(track_calibrate_intrinsics(frames, 9, 6, sq, &k, &rms, &used, &why), why);
    std::printf("# chessboard: %d of 6 frames, rms %.3f px, f %.1f %.1f, c %.1f %.1f, k1 %.4f k2 "
                "%.4f\n", used, rms, k.fx, k.fy, k.cx, k.cy, k.dist[0], k.dist[1]);
    assert_true(used >= 5);
    assert_true(rms < 0.5); /* the frames are drawn without anti-aliasing */
    assert_true(std::fabs(k.fx - 560) < 5 && std::fabs(k.fy - 560) < 5);
    assert_true(std::fabs(k.cx - 319.5) < 5 && std::fabs(k.cy - 239.5) < 5);
    assert_true(std::fabs(k.dist[0] + 0.1) < 0.03);
    /* A wrong board size finds nothing, and says what to check. */
    assert_int_equal(track_calibrate_intrinsics(frames, 7, 7, sq, &k, &rms, &used, &why),
                     TRACK_ERR_NOTFOUND);
    assert_true(why.find("inner corners") != std::string::npos);
}

}  // namespace

DRL_TEST_MAIN(one_opencv_thread, NULL,
    cmocka_unit_test(test_lens_model_hand_computed),
    cmocka_unit_test(test_lens_model_matches_renderer),
    cmocka_unit_test(test_intrinsics_opencv_yaml),
    cmocka_unit_test(test_intrinsics_ros_camera_info),
    cmocka_unit_test(test_config_with_camera_model_round_trip),
    cmocka_unit_test(test_self_calibration_recovers_lens_and_pose),
    cmocka_unit_test(test_self_calibration_off_centre_principal_point),
    cmocka_unit_test(test_self_calibration_frame_alone_principal_point),
    cmocka_unit_test(test_self_calibration_with_tangential_distortion),
    cmocka_unit_test(test_shadowed_field_and_corner_fallback),
    cmocka_unit_test(test_field_cut_by_the_image_edge),
    cmocka_unit_test(test_goal_end_in_every_goal_style),
    cmocka_unit_test(test_sample_colours_then_track),
    cmocka_unit_test(test_sample_colours_at_given_pixels),
    cmocka_unit_test(test_robot_in_deep_shadow_is_seen),
    cmocka_unit_test(test_sample_colours_refuses_overlap),
    cmocka_unit_test(test_ball_rim_never_joins_a_patch),
    cmocka_unit_test(test_ball_edges_across_a_line),
    cmocka_unit_test(test_ball_half_hidden_by_the_top),
    cmocka_unit_test(test_min_ball_area_follows_the_camera),
    cmocka_unit_test(test_small_field_calibrates_and_says_so),
    cmocka_unit_test(test_morph_px_odd_and_unbiased),
    cmocka_unit_test(test_lab_camera_motion_blur_and_out_of_view),
    cmocka_unit_test(test_robot_half_out_of_view),
    cmocka_unit_test(test_nothing_off_the_field_disturbs),
    cmocka_unit_test(test_pose_fit_beats_centroids),
    cmocka_unit_test(test_camera_supersample_averages_pixels),
    cmocka_unit_test(test_chessboard_intrinsics))
