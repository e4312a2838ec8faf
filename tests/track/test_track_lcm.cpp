/* drl-track's message side over memq:// LCM: good frames give drl.track_t, malformed image
 * messages are dropped and counted (never a crash), sequence gaps count as dropped. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmath>
#include <cstring>
#include <vector>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "track/track_jpeg.h"
#include "track/track_lcm.h"
#include "track/track_sim.h"

/* Last: cmocka.h defines a fail() macro that breaks the C++ standard headers; and it has no
 * extern "C" of its own. */
extern "C" {
#include <cmocka.h>
#include "../test_main.h"
}

namespace {

struct fixture_t {
    lcm_t *lcm;
    camera_t *cam;
    track_tracker_t *tracker;
    track_runner_t *runner;
    std::vector<drl_track_t> got;
    drl_track_t_subscription_t *sub;
    cv::Mat frame;
    camera_scene_t scene;
};

void on_track(const lcm_recv_buf_t *, const char *, const drl_track_t *msg, void *user)
{
    static_cast<fixture_t *>(user)->got.push_back(*msg);
}

int setup(void **state)
{
    fixture_t *f = new fixture_t;
    f->lcm = lcm_create("memq://");
    assert_non_null(f->lcm);
    camera_config_t cc = camera_default_config();
    assert_int_equal(camera_create(&cc, &f->cam), CAMERA_OK);
    f->tracker = new track_tracker_t(track_config_from_camera(f->cam));
    f->runner = new track_runner_t(f->tracker, f->lcm, "DRL_TRACK");
    assert_int_equal(f->runner->subscribe(f->lcm, "DRL_IMAGE"), TRACK_OK);
    f->sub = drl_track_t_subscribe(f->lcm, "DRL_TRACK", on_track, f);
    std::memset(&f->scene, 0, sizeof f->scene);
    f->scene.robot_present = f->scene.ball_present = 1;
    f->scene.robot = field_pose_t{-0.2, 0.15, 2.0};
    f->scene.ball = field_point_t{0.35, -0.1};
    f->frame.create(cc.height, cc.width, CV_8UC3);
    camera_render(f->cam, &f->scene, 0, f->frame.data, f->frame.step);
    *state = f;
    return 0;
}

int teardown(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    drl_track_t_unsubscribe(f->lcm, f->sub);
    delete f->runner;
    delete f->tracker;
    camera_destroy(f->cam);
    lcm_destroy(f->lcm);
    delete f;
    return 0;
}

drl_image_t image_msg(const cv::Mat &img, int32_t seq)
{
    drl_image_t m;
    std::memset(&m, 0, sizeof m);
    m.utime = 1000 + seq;
    m.seq = seq;
    m.width = (int16_t)img.cols;
    m.height = (int16_t)img.rows;
    m.row_stride = (int32_t)img.step;
    m.pixelformat = DRL_IMAGE_T_FORMAT_BGR8;
    m.size = (int32_t)(img.step * img.rows);
    m.data = img.data;
    return m;
}

/* Delivers everything queued in memq. */
void pump(lcm_t *lcm)
{
    while (lcm_handle_timeout(lcm, 0) > 0) {
    }
}

void test_track_lcm_good_frame_is_tracked(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    drl_image_t m = image_msg(f->frame, 0);
    assert_int_equal(drl_image_t_publish(f->lcm, "DRL_IMAGE", &m), 0);
    pump(f->lcm);
    assert_int_equal(f->runner->counts().processed, 1);
    assert_int_equal(f->runner->counts().malformed, 0);
    assert_int_equal((int)f->got.size(), 1);
    const drl_track_t &t = f->got[0];
    assert_int_equal(t.frame_seq, 0);
    assert_int_equal(t.frame_utime, 1000);
    assert_true(t.robot_seen && t.ball_seen);
    assert_true(std::hypot(t.robot_x - -0.2, t.robot_y - 0.15) < 0.005);
    assert_true(std::fabs(std::remainder(t.robot_theta - 2.0, 2 * M_PI)) < 0.05);
    assert_true(std::hypot(t.ball_x - 0.35, t.ball_y - -0.1) < 0.005);
    assert_true(t.front_area_px > 50 && t.back_area_px > 50 && t.ball_area_px > 50);
    assert_true(std::fabs(t.patch_distance_m - 0.038) < 0.005);
    assert_int_equal(t.frames_processed, 1);
}

void test_track_lcm_malformed_images_are_counted(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    int expected = 0;
    /* Claims 640 x 480 but carries half the bytes. */
    cv::Mat half = f->frame.rowRange(0, 240).clone();
    drl_image_t m = image_msg(half, 1);
    m.height = 480;
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    expected++;
    /* A well-formed message of the wrong size for the config. */
    cv::Mat small(240, 320, CV_8UC3, cv::Scalar(40, 130, 30));
    m = image_msg(small, 2);
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    expected++;
    /* Short row stride, greyscale, unknown format, JPEG that is not one. */
    m = image_msg(f->frame, 3);
    m.row_stride = 100;
    m.size = 100 * 480;
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    expected++;
    cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(0));
    m = image_msg(grey, 4);
    m.pixelformat = DRL_IMAGE_T_FORMAT_GRAY8;
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    expected++;
    m = image_msg(f->frame, 5);
    m.pixelformat = 42;
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    expected++;
    uint8_t junk[64];
    std::memset(junk, 0x5A, sizeof junk);
    m = image_msg(f->frame, 6);
    m.pixelformat = DRL_IMAGE_T_FORMAT_JPEG;
    m.row_stride = 0;
    m.size = (int32_t)sizeof junk;
    m.data = junk;
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    expected++;
    /* A JPEG cut off halfway: the decoder would fill the rest with grey. */
    std::vector<uint8_t> cut;
    cv::imencode(".jpg", f->frame, cut, {cv::IMWRITE_JPEG_QUALITY, 80});
    cut.resize(cut.size() / 2);
    m = image_msg(f->frame, 6);
    m.pixelformat = DRL_IMAGE_T_FORMAT_JPEG;
    m.row_stride = 0;
    m.size = (int32_t)cut.size();
    m.data = cut.data();
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    expected++;
    /* Raw bytes: garbage, truncated message, a size field that is negative. */
    lcm_publish(f->lcm, "DRL_IMAGE", junk, sizeof junk);
    expected++;
    m = image_msg(f->frame, 7);
    std::vector<uint8_t> enc((size_t)drl_image_t_encoded_size(&m));
    assert_true(drl_image_t_encode(enc.data(), 0, (int)enc.size(), &m) > 0);
    lcm_publish(f->lcm, "DRL_IMAGE", enc.data(), 1000);
    expected++;
    std::vector<uint8_t> neg(enc.begin(), enc.begin() + 40);
    neg[29] = 0xFF;  /* size field: big-endian at offset 29 */
    neg[30] = 0xFF;
    neg[31] = 0xFF;
    neg[32] = 0xF0;
    lcm_publish(f->lcm, "DRL_IMAGE", neg.data(), neg.size());
    expected++;
    lcm_publish(f->lcm, "DRL_IMAGE", junk, 0);
    expected++;
    pump(f->lcm);
    assert_int_equal(f->runner->counts().malformed, expected);
    assert_int_equal(f->runner->counts().processed, 0);
    assert_true(f->got.empty());
    assert_false(f->runner->last_error().empty());
    /* And a good one afterwards still works; its count says what came before. */
    m = image_msg(f->frame, 8);
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    pump(f->lcm);
    assert_int_equal(f->runner->counts().processed, 1);
    assert_int_equal((int)f->got.size(), 1);
    assert_int_equal(f->got[0].frames_malformed, expected);
    assert_true(f->got[0].robot_seen);
}

void test_track_lcm_jpeg_frame(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    std::vector<uint8_t> jpg;
    cv::imencode(".jpg", f->frame, jpg, {cv::IMWRITE_JPEG_QUALITY, 95});
    drl_image_t m = image_msg(f->frame, 0);
    m.pixelformat = DRL_IMAGE_T_FORMAT_JPEG;
    m.row_stride = 0;
    m.size = (int32_t)jpg.size();
    m.data = jpg.data();
    drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    pump(f->lcm);
    assert_int_equal(f->runner->counts().processed, 1);
    assert_int_equal((int)f->got.size(), 1);
    assert_true(f->got[0].robot_seen && f->got[0].ball_seen);
    assert_true(std::hypot(f->got[0].robot_x - -0.2, f->got[0].robot_y - 0.15) < 0.005);
}

/* track_jpeg_decode against OpenCV's own decoder (the independent reference: the same library
 * behind a different path), in colour (4:2:0) and greyscale. */
void test_jpeg_decode_gives_opencvs_pixels(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    cv::Mat grey;
    cv::cvtColor(f->frame, grey, cv::COLOR_BGR2GRAY);
    for (const cv::Mat *src : {&f->frame, &grey}) {
        std::vector<uint8_t> jpg;
        assert_true(cv::imencode(".jpg", *src, jpg, {cv::IMWRITE_JPEG_QUALITY, 80}));
        cv::Mat ours, ref = cv::imdecode(jpg, cv::IMREAD_COLOR);
        std::string why;
        assert_int_equal(track_jpeg_decode(jpg.data(), jpg.size(), &ours, &why), TRACK_OK);
        assert_int_equal(ours.type(), CV_8UC3);
        assert_int_equal(ours.cols, 640);
        assert_int_equal(ours.rows, 480);
        assert_true(cv::norm(ours, ref, cv::NORM_INF) == 0);
    }
}

/* The frames of a UVC camera's MJPG carry no Huffman tables (DHT): the decoder must use the
 * standard ones, which OpenCV's encoder writes, so the stripped JPEG gives the same pixels. */
void test_jpeg_decode_without_huffman_tables(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    std::vector<uint8_t> jpg, bare = {0xFF, 0xD8};
    cv::imencode(".jpg", f->frame, jpg, {cv::IMWRITE_JPEG_QUALITY, 80});
    int stripped = 0;
    for (size_t i = 2; i + 4 <= jpg.size();) {
        assert_int_equal(jpg[i], 0xFF);
        const int marker = jpg[i + 1];
        const size_t len = 2 + ((size_t)jpg[i + 2] << 8 | jpg[i + 3]);
        if (marker == 0xDA) { /* start of scan: the rest is image data */
            bare.insert(bare.end(), jpg.begin() + (long)i, jpg.end());
            break;
        }
        if (marker == 0xC4)
            stripped++;
        else
            bare.insert(bare.end(), jpg.begin() + (long)i, jpg.begin() + (long)(i + len));
        i += len;
    }
    assert_true(stripped > 0);
    cv::Mat ours, ref = cv::imdecode(jpg, cv::IMREAD_COLOR);
    assert_int_equal(track_jpeg_decode(bare.data(), bare.size(), &ours, nullptr), TRACK_OK);
    assert_true(cv::norm(ours, ref, cv::NORM_INF) == 0);
}

/* One buffer for frame after frame; a Mat over someone else's memory is never written into. */
void test_jpeg_decode_buffers(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    std::vector<uint8_t> jpg;
    cv::imencode(".jpg", f->frame, jpg, {cv::IMWRITE_JPEG_QUALITY, 80});
    cv::Mat m;
    assert_int_equal(track_jpeg_decode(jpg.data(), jpg.size(), &m, nullptr), TRACK_OK);
    const uint8_t *first = m.data;
    assert_int_equal(track_jpeg_decode(jpg.data(), jpg.size(), &m, nullptr), TRACK_OK);
    assert_ptr_equal(m.data, first);
    std::vector<uint8_t> theirs((size_t)640 * 480 * 3, 7);
    cv::Mat view(480, 640, CV_8UC3, theirs.data());
    assert_int_equal(track_jpeg_decode(jpg.data(), jpg.size(), &view, nullptr), TRACK_OK);
    assert_true(view.data != theirs.data());
    for (uint8_t b : theirs)
        assert_int_equal(b, 7);
}

/* Refused, with the reason: not a JPEG, cut off, cut before its image data, damaged image data,
 * no data at all. */
void test_jpeg_decode_refuses_bad_data(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    std::vector<uint8_t> jpg;
    cv::imencode(".jpg", f->frame, jpg, {cv::IMWRITE_JPEG_QUALITY, 80});
    cv::Mat m;
    std::string why;
    const uint8_t png_magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    assert_int_equal(track_jpeg_decode(png_magic, sizeof png_magic, &m, &why), TRACK_ERR_MALFORMED);
    assert_non_null(std::strstr(why.c_str(), "not a JPEG"));
    assert_int_equal(track_jpeg_decode(jpg.data(), jpg.size() * 3 / 4, &m, &why),
                     TRACK_ERR_MALFORMED);
    assert_non_null(std::strstr(why.c_str(), "truncated"));
    assert_int_equal(track_jpeg_decode(jpg.data(), 300, &m, &why), TRACK_ERR_MALFORMED);
    assert_false(why.empty());
    /* A restart-free scan with a marker in the middle of its data (0xFF 0xD0..0xD7 there means
     * damaged bytes): libjpeg warns that the data segment ended early. */
    std::vector<uint8_t> bad = jpg;
    const size_t mid = bad.size() / 2;
    bad[mid] = 0xFF;
    bad[mid + 1] = 0xD3;
    assert_int_equal(track_jpeg_decode(bad.data(), bad.size(), &m, &why), TRACK_ERR_MALFORMED);
    assert_non_null(std::strstr(why.c_str(), "corrupt"));
    assert_int_equal(track_jpeg_decode(nullptr, 0, &m, &why), TRACK_ERR_MALFORMED);
    assert_int_equal(track_jpeg_decode(jpg.data(), jpg.size(), nullptr, &why), TRACK_ERR_ARG);
}

void test_track_lcm_sequence_gaps_count_as_dropped(void **state)
{
    fixture_t *f = static_cast<fixture_t *>(*state);
    const int32_t seqs[] = {0, 1, 2, 5, 6, 10};
    for (int32_t s : seqs) {
        drl_image_t m = image_msg(f->frame, s);
        drl_image_t_publish(f->lcm, "DRL_IMAGE", &m);
    }
    pump(f->lcm);
    assert_int_equal(f->runner->counts().processed, 6);
    assert_int_equal(f->runner->counts().dropped, 2 + 3);
    assert_int_equal(f->got.back().frames_dropped, 5);
}

/* The group setup: OpenCV on one thread. */
int one_opencv_thread(void **)
{
    cv::setNumThreads(1);
    return 0;
}

}  // namespace

/* Every test runs on a fresh fixture. */
#define FIXTURE_TEST(name) cmocka_unit_test_setup_teardown(name, setup, teardown)

DRL_TEST_MAIN(one_opencv_thread, NULL, FIXTURE_TEST(test_track_lcm_good_frame_is_tracked),
              FIXTURE_TEST(test_track_lcm_malformed_images_are_counted),
              FIXTURE_TEST(test_track_lcm_jpeg_frame),
              FIXTURE_TEST(test_jpeg_decode_gives_opencvs_pixels),
              FIXTURE_TEST(test_jpeg_decode_without_huffman_tables),
              FIXTURE_TEST(test_jpeg_decode_buffers), FIXTURE_TEST(test_jpeg_decode_refuses_bad_data),
              FIXTURE_TEST(test_track_lcm_sequence_gaps_count_as_dropped))
