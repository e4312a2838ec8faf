/* drl-track's algorithm on synthetic frames: accuracy over random poses with noise, absent
 * objects, malformed frames, config files and the calibration round trip. */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "track_test.h"

namespace {

struct errors_t {
    std::vector<double> pos_mm, head_deg, ball_mm;
    int robot_missed = 0, ball_missed = 0;
};

errors_t run_accuracy(const camera_config_t &cc, const track_config_t *tc_in, int n, uint64_t seed)
{
    camera_t *cam = make_camera(cc);
    track_config_t tc = tc_in ? *tc_in : track_config_from_camera(cam);
    track_tracker_t tracker(tc);
    cv::RNG rng(seed);
    errors_t e;
    for (int i = 0; i < n; i++) {
        camera_scene_t s = track_sim_random_scene(rng);
        cv::Mat img = render(cam, s, (uint64_t)i);
        track_result_t r;
        assert_int_equal(tracker.process(img, &r), TRACK_OK);
        const track_sim_error_t err = track_sim_error(r, s);
        if (r.robot_seen) {
            e.pos_mm.push_back(err.robot_mm);
            e.head_deg.push_back(err.heading_deg);
        } else {
            e.robot_missed++;
        }
        if (r.ball_seen)
            e.ball_mm.push_back(err.ball_mm);
        else
            e.ball_missed++;
    }
    camera_destroy(cam);
    return e;
}

void check_accuracy(const errors_t &e, const char *what)
{
    assert_int_equal(e.robot_missed, 0);
    assert_int_equal(e.ball_missed, 0);
    double p = pct95(e.pos_mm), h = pct95(e.head_deg), b = pct95(e.ball_mm);
    std::printf("# %s: p95 robot %.2f mm, heading %.2f deg, ball %.2f mm\n", what, p, h, b);
    assert_true(p < 5.0);
    assert_true(h < 3.0);
    assert_true(b < 5.0);
}

/* ---- accuracy ---- */

void test_track_accuracy_default_camera(void **)
{
    camera_config_t cc = camera_default_config();
    check_accuracy(run_accuracy(cc, nullptr, 300, 11), "default camera, exact calibration");
}

void test_track_accuracy_harsh_camera(void **)
{
    /* More noise, blur, light gradient and tilt than the defaults. */
    camera_config_t cc = camera_default_config();
    cc.noise_sigma = 6;
    cc.blur_sigma_px = 1.2;
    cc.light_gradient = 0.5;
    cc.vignette = 0.2;
    cc.tilt_deg = 4;
    cc.seed = 3;
    check_accuracy(run_accuracy(cc, nullptr, 200, 12), "harsh camera, exact calibration");
}

void test_track_parallax_correction_matters(void **)
{
    /* Without the height correction the robot would be off by up to ~3 cm at the field's edge:
     * the test's 5 mm bound is only met because of it. */
    camera_config_t cc = camera_default_config();
    camera_t *cam = make_camera(cc);
    track_config_t tc = track_config_from_camera(cam);
    camera_destroy(cam);
    tc.robot_top_height_m = 0;
    tc.ball_height_m = 0;
    errors_t e = run_accuracy(cc, &tc, 100, 13);
    assert_true(pct95(e.pos_mm) > 10.0);
    assert_true(pct95(e.ball_mm) > 5.0);
}

/* ---- presence ---- */

void test_track_robot_absent(void **)
{
    camera_config_t cc = camera_default_config();
    camera_t *cam = make_camera(cc);
    track_tracker_t tracker(track_config_from_camera(cam));
    cv::RNG rng(5);
    for (int i = 0; i < 20; i++) {
        camera_scene_t s = track_sim_random_scene(rng);
        s.robot_present = 0;
        track_result_t r;
        assert_int_equal(tracker.process(render(cam, s, (uint64_t)i), &r), TRACK_OK);
        assert_false(r.robot_seen);
        assert_true(r.ball_seen);
        s.robot_present = 1;
        s.ball_present = 0;
        assert_int_equal(tracker.process(render(cam, s, (uint64_t)i), &r), TRACK_OK);
        assert_true(r.robot_seen);
        assert_false(r.ball_seen);
    }
    track_result_t r;
    assert_int_equal(tracker.process(render(cam, empty_scene(), 0), &r), TRACK_OK);
    assert_false(r.robot_seen);
    assert_false(r.ball_seen);
    camera_destroy(cam);
}

void test_track_ball_touching_robot(void **)
{
    /* Pushing: the ball right in front of the robot, both still found. */
    camera_config_t cc = camera_default_config();
    camera_t *cam = make_camera(cc);
    track_tracker_t tracker(track_config_from_camera(cam));
    double worst = 0;
    /* Far out, where the camera looks past the robot's top edge onto the ball. */
    for (const ring_scene_t &c : ball_ring(cam, tracker, 0.55, 0.38, 0.002)) {
        assert_true(c.err.robot_mm < 5.0);
        assert_true(c.err.heading_deg < 3.0);
        /* The robot's top hides part of the ball (up to a third of it): still within 5 mm. */
        worst = std::max(worst, c.err.ball_mm);
        assert_true(c.err.ball_mm < 5.0);
    }
    std::printf("# ball touching the robot: worst ball error %.2f mm\n", worst);
    camera_destroy(cam);
}

/* ---- malformed frames ---- */

void test_track_malformed_frame_is_rejected(void **)
{
    track_tracker_t tracker(track_default_config());
    track_result_t r;
    r.robot_seen = 1;
    assert_int_equal(tracker.process(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 128, 0)), &r),
                     TRACK_ERR_MALFORMED);
    assert_false(r.robot_seen);
    assert_int_equal(tracker.process(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), &r),
                     TRACK_ERR_MALFORMED);
    assert_int_equal(tracker.process(cv::Mat(), &r), TRACK_ERR_MALFORMED);
    assert_int_equal(tracker.process(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 128, 0)), &r),
                     TRACK_OK);
    assert_false(r.robot_seen || r.ball_seen);
}

/* ---- config files ---- */

void test_track_config_save_load_round_trip(void **)
{
    track_config_t c = track_default_config();
    c.corners_px[2][0] += 0.123456789;
    c.camera_xyz[1] = -0.0271828;
    c.ball = track_hsv_t{170, 15, 100, 250, 60, 255};
    c.morph_px = 5;
    const std::string p = tmp_path("rt.yml");
    std::string why;
    assert_int_equal(track_config_save(p.c_str(), &c, &why), TRACK_OK);
    track_config_t d = track_default_config();
    assert_int_equal(track_config_load(p.c_str(), &d, &why), TRACK_OK);
    assert_true(std::memcmp(&c.corners_px, &d.corners_px, sizeof c.corners_px) == 0);
    assert_true(std::memcmp(&c.camera_xyz, &d.camera_xyz, sizeof c.camera_xyz) == 0);
    assert_int_equal(d.ball.h_lo, 170);
    assert_int_equal(d.ball.h_hi, 15);
    assert_int_equal(d.morph_px, 5);
    assert_true(d.patch_distance_m == c.patch_distance_m);
    std::remove(p.c_str());
}

int load_text(const char *text, std::string *why)
{
    const std::string p = tmp_path("bad.yml");
    write_file(p, text);
    track_config_t c = track_default_config();
    int st = track_config_load(p.c_str(), &c, why);
    std::remove(p.c_str());
    return st;
}

void test_track_config_bad_files(void **)
{
    std::string why;
    track_config_t c = track_default_config();
    assert_int_equal(track_config_load("/nonexistent/dir/x.yml", &c, &why), TRACK_ERR_IO);
    assert_true(why.find("No such file") != std::string::npos);
    const char *head = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
    const std::string ok = std::string(head) +
                           "field_corners_px: [20, 420, 550, 424, 553, 78, 30, 65]\n"
                           "camera_position_m: [0, 0, 2]\n";
    assert_int_equal(load_text(ok.c_str(), &why), TRACK_OK);
    /* Missing calibration. */
    assert_int_equal(load_text(head, &why), TRACK_ERR_FORMAT);
    assert_true(why.find("field_corners_px") != std::string::npos);
    /* Wrong count, wrong type, out-of-range values, crossed corners, not YAML at all. */
    assert_int_equal(load_text((std::string(head) + "field_corners_px: [1, 2, 3]\n"
                                                    "camera_position_m: [0, 0, 2]\n").c_str(), &why),
                     TRACK_ERR_FORMAT);
    assert_int_equal(load_text((ok + "hsv_ball: [0, 20, 100]\n").c_str(), &why), TRACK_ERR_FORMAT);
    assert_int_equal(load_text((ok + "hsv_ball: [0, 200, 100, 255, 0, 255]\n").c_str(), &why),
                     TRACK_ERR_FORMAT);
    assert_int_equal(load_text((ok + "morph_px: abc\n").c_str(), &why), TRACK_ERR_FORMAT);
    assert_int_equal(load_text((std::string(head) +
                                "field_corners_px: [20, 420, 553, 78, 550, 424, 30, 65]\n"
                                "camera_position_m: [0, 0, 2]\n").c_str(), &why),
                     TRACK_ERR_FORMAT);
    assert_true(why.find("convex") != std::string::npos);
    assert_int_equal(load_text((std::string(head) +
                                "field_corners_px: [20, 420, 550, 424, 553, 78, 30, 65]\n"
                                "camera_position_m: [0, 0, 0.01]\n").c_str(), &why),
                     TRACK_ERR_FORMAT);
    assert_int_equal(load_text("%YAML:1.0\n---\n[ this: is: not\n", &why), TRACK_ERR_FORMAT);
}

void test_track_config_sim_file_fits_camera(void **)
{
    /* config/track-sim.yml is for camera_default_config(): corners within 0.3 px of the true
     * projection, camera within 1 cm. */
    track_config_t c = track_default_config();
    std::string why;
    assert_track_ok(track_config_load(DRL_SOURCE_DIR "/config/track-sim.yml", &c, &why), why);
    camera_config_t cc = camera_default_config();
    camera_t *cam = make_camera(cc);
    track_config_t t = track_config_from_camera(cam);
    for (int i = 0; i < 4; i++)
        assert_true(std::hypot(c.corners_px[i][0] - t.corners_px[i][0],
                               c.corners_px[i][1] - t.corners_px[i][1]) < 0.3);
    for (int k = 0; k < 3; k++)
        assert_true(std::fabs(c.camera_xyz[k] - t.camera_xyz[k]) < 0.01);
    camera_destroy(cam);
}

/* ---- calibration ---- */

void calibrate_and_compare(const camera_config_t &cc, double corner_tol_px, double cam_tol_m)
{
    camera_t *cam = make_camera(cc);
    cv::Mat img = render(cam, empty_scene(), 77);
    track_config_t got = track_default_config();
    std::string why;
    assert_track_ok(track_calibrate(img, cc.pos_z, &got, &why), why);
    /* Through the file and back. */
    const std::string p = tmp_path("cal.yml");
    assert_int_equal(track_config_save(p.c_str(), &got, &why), TRACK_OK);
    track_config_t loaded = track_default_config();
    assert_int_equal(track_config_load(p.c_str(), &loaded, &why), TRACK_OK);
    std::remove(p.c_str());
    track_config_t t = track_config_from_camera(cam);
    double worst = 0;
    for (int i = 0; i < 4; i++)
        worst = std::max(worst, std::hypot(loaded.corners_px[i][0] - t.corners_px[i][0],
                                           loaded.corners_px[i][1] - t.corners_px[i][1]));
    double cam_err = std::hypot(loaded.camera_xyz[0] - t.camera_xyz[0],
                                loaded.camera_xyz[1] - t.camera_xyz[1]);
    std::printf("# calibration: worst corner %.3f px, camera %.4f m off\n", worst, cam_err);
    assert_true(worst < corner_tol_px);
    assert_true(cam_err < cam_tol_m);
    camera_destroy(cam);
    /* Tracking with the calibrated config still meets the accuracy bounds. */
    check_accuracy(run_accuracy(cc, &loaded, 100, 21), "calibrated from a frame");
}

void test_track_calibration_round_trip(void **)
{
    calibrate_and_compare(camera_default_config(), 0.3, 0.02);
}

void test_track_calibration_camera_turned(void **)
{
    /* Goal on the image's left (camera turned half round) and more tilt: corner order must
     * still follow the field, found from the goal box. */
    camera_config_t cc = camera_default_config();
    cc.yaw_deg = 178;
    cc.tilt_deg = 4;
    cc.tilt_dir_deg = 150;
    cc.pos_z = 2.1;
    calibrate_and_compare(cc, 0.3, 0.03);
}

void test_track_calibration_fails_cleanly(void **)
{
    std::string why;
    track_config_t c = track_default_config();
    cv::Mat green(480, 640, CV_8UC3, cv::Scalar(40, 130, 30));
    assert_int_equal(track_calibrate(green, 2.0, &c, &why), TRACK_ERR_NOTFOUND);
    assert_false(why.empty());
    cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(0));
    assert_int_equal(track_calibrate(grey, 2.0, &c, &why), TRACK_ERR_MALFORMED);
}

void test_track_calibration_without_goal_box(void **)
{
    /* The goal box painted over with carpet (a field without one, or it is hidden): the border
     * alone cannot say which end is which, so calibration refuses; given the corners in field
     * order (what --corners and --click pass), it takes their order and fits the true camera. */
    camera_config_t cc = camera_default_config();
    camera_t *cam = make_camera(cc);
    track_config_t t = track_config_from_camera(cam);
    cv::Mat img = render(cam, empty_scene(), 78);
    double gu, gv, gu2, gv2; /* the goal's posts, projected: the box is outside them */
    camera_project(cam, FIELD_LENGTH / 2, -0.25, 0, &gu, &gv);
    camera_project(cam, FIELD_LENGTH / 2 + 0.2, 0.25, 0, &gu2, &gv2);
    int cu = std::min((int)gu2 + 25, img.cols - 2); /* carpet beyond the goal box */
    cv::Vec3b carpet = img.at<cv::Vec3b>(img.rows / 2, cu);
    cv::Rect box(cv::Point((int)std::min(gu, gu2) + 4, (int)std::min(gv, gv2)),
                 cv::Point((int)std::max(gu, gu2), (int)std::max(gv, gv2)));
    box &= cv::Rect(0, 0, img.cols, img.rows);
    img(box).setTo(cv::Scalar(carpet[0], carpet[1], carpet[2]));
    track_config_t got = track_default_config();
    std::string why;
    assert_int_equal(track_calibrate(img, cc.pos_z, &got, &why), TRACK_ERR_NOTFOUND);
    assert_true(why.find("which end") != std::string::npos);
    track_calib_opts_t o{};
    o.camera_height_m = cc.pos_z;
    o.corners_px = t.corners_px;
    assert_track_ok(track_calibrate_field(img, o, &got, nullptr, &why), why);
    double worst = 0;
    for (int i = 0; i < 4; i++)
        worst = std::max(worst, std::hypot(got.corners_px[i][0] - t.corners_px[i][0],
                                           got.corners_px[i][1] - t.corners_px[i][1]));
    std::printf("# without the goal box, from given corners: worst corner %.3f px\n", worst);
    assert_true(worst < 0.5);
    camera_destroy(cam);
}

void test_track_geometry_inverts(void **)
{
    camera_config_t cc = camera_default_config();
    camera_t *cam = make_camera(cc);
    track_geometry_t g(track_config_from_camera(cam));
    /* The plane model is exact (1e-3 px), and to_field inverts to_pixel (1e-9 m). */
    check_model_projects_as_camera(cam, g, 1, 1e-3, 1e-9);
    camera_destroy(cam);
}

}  // namespace

DRL_TEST_MAIN(one_opencv_thread, NULL,
    cmocka_unit_test(test_track_accuracy_default_camera),
    cmocka_unit_test(test_track_accuracy_harsh_camera),
    cmocka_unit_test(test_track_parallax_correction_matters),
    cmocka_unit_test(test_track_robot_absent),
    cmocka_unit_test(test_track_ball_touching_robot),
    cmocka_unit_test(test_track_malformed_frame_is_rejected),
    cmocka_unit_test(test_track_config_save_load_round_trip),
    cmocka_unit_test(test_track_config_bad_files),
    cmocka_unit_test(test_track_config_sim_file_fits_camera),
    cmocka_unit_test(test_track_calibration_round_trip),
    cmocka_unit_test(test_track_calibration_camera_turned),
    cmocka_unit_test(test_track_calibration_fails_cleanly),
    cmocka_unit_test(test_track_calibration_without_goal_box),
    cmocka_unit_test(test_track_geometry_inverts))
