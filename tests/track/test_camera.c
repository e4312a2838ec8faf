/* Synthetic camera (sim/camera.h): config checks, determinism, projection, what gets drawn. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include "../test_main.h"

#include "sim/camera.h"

enum { W = 640, H = 480, PAD = 64 };

/* Two frame buffers for every test, each large enough for a frame with rows PAD bytes apart
 * more than needed. */
static uint8_t frame_a[(W * 3 + PAD) * H], frame_b[(W * 3 + PAD) * H];

static camera_t *make(const camera_config_t *cfg)
{
    camera_t *cam = NULL;
    assert_int_equal(camera_create(cfg, &cam), CAMERA_OK);
    assert_non_null(cam);
    return cam;
}

static camera_scene_t scene(double rx, double ry, double rth, double bx, double by)
{
    camera_scene_t s;
    memset(&s, 0, sizeof s);
    s.robot_present = 1;
    s.ball_present = 1;
    s.robot.x = rx;
    s.robot.y = ry;
    s.robot.theta = rth;
    s.ball.x = bx;
    s.ball.y = by;
    return s;
}

static void test_camera_default_config_is_valid(void **state)
{
    (void)state;
    camera_config_t c = camera_default_config();
    assert_int_equal(c.width, W);
    assert_int_equal(c.height, H);
    assert_int_equal(camera_config_check(&c), CAMERA_OK);
    assert_true(fabs(c.ball_radius_m - 0.02135) < 1e-9);
    assert_true(fabs(c.robot_size_m - 0.075) < 1e-9);
}

static void test_camera_bad_config_is_rejected(void **state)
{
    (void)state;
    camera_t *cam = (camera_t *)0x1;
    camera_config_t c = camera_default_config();
    c.width = 0;
    assert_int_equal(camera_create(&c, &cam), CAMERA_ERR_ARG);
    assert_null(cam);
    c = camera_default_config();
    c.pos_z = 0.05; /* below the robot's top */
    assert_int_equal(camera_config_check(&c), CAMERA_ERR_ARG);
    c = camera_default_config();
    c.noise_sigma = -1;
    assert_int_equal(camera_config_check(&c), CAMERA_ERR_ARG);
    c = camera_default_config();
    c.focal_px = NAN;
    assert_int_equal(camera_config_check(&c), CAMERA_ERR_ARG);
    assert_int_equal(camera_config_check(NULL), CAMERA_ERR_ARG);
    assert_int_equal(camera_create(&c, NULL), CAMERA_ERR_ARG);
}

static void test_camera_render_is_deterministic(void **state)
{
    (void)state;
    camera_config_t c = camera_default_config();
    camera_t *a = make(&c), *b = make(&c);
    uint8_t *fa = frame_a, *fb = frame_b;
    camera_scene_t s = scene(0.1, -0.2, 0.7, 0.4, 0.1);
    assert_int_equal(camera_render(a, &s, 5, fa, W * 3), CAMERA_OK);
    assert_int_equal(camera_render(b, &s, 5, fb, W * 3), CAMERA_OK);
    assert_memory_equal(fa, fb, W * H * 3);
    /* Another frame number gives other noise, same scene. */
    assert_int_equal(camera_render(b, &s, 6, fb, W * 3), CAMERA_OK);
    assert_memory_not_equal(fa, fb, W * H * 3);
    /* Without noise the frame number does not matter. */
    c.noise_sigma = 0;
    camera_t *q = make(&c);
    camera_render(q, &s, 5, fa, W * 3);
    camera_render(q, &s, 6, fb, W * 3);
    assert_memory_equal(fa, fb, W * H * 3);
    camera_destroy(a);
    camera_destroy(b);
    camera_destroy(q);
}

/* The pixel noise is round(sigma * Z) with Z standard normal, independent between samples: the
 * difference of a noisy frame and the same frame without noise (pixels away from 0 and 255, where
 * clipping would bias it), against the normal's own probabilities of each integer. */
static void test_camera_noise_is_rounded_gaussian(void **state)
{
    (void)state;
    const double sigma = 3.0;
    camera_config_t c = camera_default_config();
    c.noise_sigma = sigma;
    camera_t *noisy = make(&c);
    c.noise_sigma = 0;
    camera_t *clean = make(&c);
    camera_scene_t s = scene(0.1, -0.2, 0.7, 0.4, 0.1);
    enum { K = 8 };
    long count[2 * K + 1] = {0}, n = 0, outside = 0;
    double sum = 0, sum2 = 0, lag = 0;
    int prev = 0;
    for (unsigned frame = 1; frame <= 2; frame++) {
        assert_int_equal(camera_render(noisy, &s, frame, frame_a, W * 3), CAMERA_OK);
        assert_int_equal(camera_render(clean, &s, frame, frame_b, W * 3), CAMERA_OK);
        for (int i = 0; i < W * H * 3; i++) {
            if (frame_b[i] < 40 || frame_b[i] > 215)
                continue;
            const int d = frame_a[i] - frame_b[i];
            if (d < -K || d > K) {
                outside++;
            } else {
                count[d + K]++;
            }
            sum += d;
            sum2 += (double)d * d;
            lag += (double)d * prev;
            prev = d;
            n++;
        }
    }
    assert_true(n > 500000);
    /* Each integer's share within 4.5 binomial standard deviations of its probability
     * Phi((k + 0.5) / sigma) - Phi((k - 0.5) / sigma). */
    for (int k = -K; k <= K; k++) {
        const double p = 0.5 * (erfc(-(k + 0.5) / sigma / sqrt(2.0)) -
                                erfc(-(k - 0.5) / sigma / sqrt(2.0)));
        const double sd = sqrt(n * p * (1 - p));
        if (fabs(count[k + K] - n * p) > 4.5 * sd + 1)
            fail_msg("noise %+d: %ld samples, expected %.0f +- %.0f", k, count[k + K], n * p, sd);
    }
    /* Beyond 8 grey levels (|3 Z| >= 8.5): 0.46 % of a normal; mean 0, variance sigma^2 + 1/12
     * (the rounding), neighbours uncorrelated. */
    assert_true(fabs((double)outside / n - 0.0046) < 0.0008);
    assert_true(fabs(sum / n) < 0.02);
    assert_true(fabs(sum2 / n - (sigma * sigma + 1.0 / 12)) < 0.1);
    assert_true(fabs(lag / sum2) < 0.01);
    camera_destroy(noisy);
    camera_destroy(clean);
}

static void test_camera_render_honours_stride(void **state)
{
    (void)state;
    camera_config_t c = camera_default_config();
    camera_t *cam = make(&c);
    const size_t stride = W * 3 + PAD;
    uint8_t *wide = frame_a, *tight = frame_b;
    memset(wide, 0xAB, stride * H);
    camera_scene_t s = scene(-0.3, 0.2, -2.0, 0.5, -0.3);
    assert_int_equal(camera_render(cam, &s, 1, wide, stride), CAMERA_OK);
    assert_int_equal(camera_render(cam, &s, 1, tight, W * 3), CAMERA_OK);
    for (int v = 0; v < H; v++) {
        assert_memory_equal(wide + v * stride, tight + v * W * 3, W * 3);
        assert_int_equal(wide[v * stride + W * 3], 0xAB); /* padding untouched */
    }
    assert_int_equal(camera_render(cam, &s, 1, tight, W * 3 - 1), CAMERA_ERR_ARG);
    assert_int_equal(camera_render(cam, &s, 1, NULL, W * 3), CAMERA_ERR_ARG);
    camera_destroy(cam);
}

static void test_camera_project_straight_down(void **state)
{
    (void)state;
    camera_config_t c = camera_default_config();
    c.tilt_deg = 0;
    c.yaw_deg = 0;
    c.pos_x = c.pos_y = 0;
    camera_t *cam = make(&c);
    double u, v;
    /* The point under the camera is at the principal point, at any height. */
    assert_int_equal(camera_project(cam, 0, 0, 0, &u, &v), CAMERA_OK);
    assert_true(fabs(u - (W - 1) / 2.0) < 1e-9 && fabs(v - (H - 1) / 2.0) < 1e-9);
    /* +x is image right, +y image up, scale f / distance. */
    assert_int_equal(camera_project(cam, 0.5, 0.25, 0, &u, &v), CAMERA_OK);
    assert_true(fabs(u - ((W - 1) / 2.0 + 700 * 0.5 / 2.0)) < 1e-9);
    assert_true(fabs(v - ((H - 1) / 2.0 - 700 * 0.25 / 2.0)) < 1e-9);
    /* Higher points are further out (parallax). */
    double uh, vh;
    camera_project(cam, 0.5, 0.25, 0.075, &uh, &vh);
    assert_true(fabs(uh - ((W - 1) / 2.0 + 700 * 0.5 / (2.0 - 0.075))) < 1e-9);
    assert_int_equal(camera_project(cam, 0, 0, 3.0, &u, &v), CAMERA_ERR_BEHIND);
    double xyz[3];
    camera_position(cam, xyz);
    assert_true(xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 2.0);
    camera_destroy(cam);
}

/* Pixel of a rendered frame at the projection of a field point. */
static const uint8_t *at(const uint8_t *f, const camera_t *cam, double x, double y, double z)
{
    double u, v;
    assert_int_equal(camera_project(cam, x, y, z, &u, &v), CAMERA_OK);
    int iu = (int)lround(u), iv = (int)lround(v);
    assert_true(iu >= 0 && iu < W && iv >= 0 && iv < H);
    return f + (size_t)iv * W * 3 + (size_t)iu * 3;
}

static void test_camera_draws_the_scene(void **state)
{
    (void)state;
    camera_config_t c = camera_default_config();
    c.noise_sigma = 0;
    c.light_gradient = 0;
    c.vignette = 0;
    camera_t *cam = make(&c);
    uint8_t *f = frame_a;
    camera_scene_t s = scene(-0.3, 0.1, 1.5707963267948966 /* pi/2 */, 0.4, -0.2);
    camera_render(cam, &s, 0, f, W * 3);
    /* Ball centre is orange; the robot's front patch (heading +y) is magenta, back blue. */
    const uint8_t *p = at(f, cam, 0.4, -0.2, c.ball_radius_m);
    assert_true(p[2] > 200 && p[1] > 80 && p[1] < 140 && p[0] < 60);
    p = at(f, cam, -0.3, 0.1 + c.patch_offset_m, c.robot_height_m);
    assert_true(p[2] > 180 && p[0] > 150 && p[1] < 80);
    p = at(f, cam, -0.3, 0.1 - c.patch_offset_m, c.robot_height_m);
    assert_true(p[0] > 180 && p[2] < 60);
    /* Carpet is green, a border line white, the goal box grey. */
    p = at(f, cam, 0.2, 0.3, 0);
    assert_true(p[1] > 100 && p[0] < 60 && p[2] < 60);
    p = at(f, cam, 0.0, -FIELD_WIDTH / 2, 0);
    assert_true(p[0] > 200 && p[1] > 200 && p[2] > 200);
    p = at(f, cam, FIELD_LENGTH / 2 + 0.03, 0, 0);
    assert_true(abs(p[0] - 95) < 10 && abs(p[1] - 95) < 10);
    /* Leaving both out gives the plain carpet there. */
    s.robot_present = s.ball_present = 0;
    camera_render(cam, &s, 0, f, W * 3);
    p = at(f, cam, 0.4, -0.2, 0);
    assert_true(p[1] > 100 && p[2] < 60);
    camera_destroy(cam);
}

DRL_TEST_MAIN(NULL, NULL,
    cmocka_unit_test(test_camera_default_config_is_valid),
    cmocka_unit_test(test_camera_bad_config_is_rejected),
    cmocka_unit_test(test_camera_render_is_deterministic),
    cmocka_unit_test(test_camera_noise_is_rounded_gaussian),
    cmocka_unit_test(test_camera_render_honours_stride),
    cmocka_unit_test(test_camera_project_straight_down),
    cmocka_unit_test(test_camera_draws_the_scene))
