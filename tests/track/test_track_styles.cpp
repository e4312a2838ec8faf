/* drl-track over fields drawn in other styles than the project's: the border found by line
 * fitting (drl-track --calibrate with no --corners), colours sampled, then tracking, over a
 * matrix of field styles x lenses x light. Each style's still frame is calibrated with a tape
 * height 3 cm off, as a user measures it, and tracked on random poses against the renderer's
 * truth; the field points against the renderer's own projection. */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "track_test.h"

namespace {

/* A field style: what differs from lab to lab in how the field looks. */
struct style_t {
    const char *name;
    double line_width_m, margin_m;
    int centre_marks, goal_style, round_patches;
    double texture;
    uint8_t floor[3];
};

const style_t STYLES[] = {
    /* the project's own drawing */
    {"project", 0.02, 0.1, 1, CAMERA_GOAL_LINED, 0, 0, {70, 72, 78}},
    /* narrow lines, no centre marks, a wide carpet margin on a floor lighter than the carpet,
     * a goal of bars over a net, carpet pile, round patches */
    {"bars", 0.012, 0.3, 0, CAMERA_GOAL_BARS, 1, 10, {130, 130, 135}},
    /* broad lines, a goal box without lines, the floor close to the border */
    {"broad", 0.03, 0.05, 1, CAMERA_GOAL_PLAIN, 0, 6, {40, 45, 50}},
    /* an open goal, no centre marks, a beige floor, heavy pile, round patches */
    {"open", 0.015, 0.2, 0, CAMERA_GOAL_OPEN, 1, 15, {150, 170, 185}},
};

enum { LENS_PINHOLE, LENS_WIDE, LENS_BARREL, NLENS };
enum { LIGHT_EVEN, LIGHT_LAMP, LIGHT_SHADOWS, NLIGHT };
const char *const LENS_NAMES[] = {"pinhole", "wide", "barrel+tilt"};
const char *const LIGHT_NAMES[] = {"even", "lamp", "shadows"};

camera_config_t styled_camera(const style_t &st, int lens, int light, int mjpg)
{
    camera_config_t cc = camera_default_config();
    cc.line_width_m = st.line_width_m;
    cc.carpet_margin_m = st.margin_m;
    cc.centre_marks = st.centre_marks;
    cc.goal_style = st.goal_style;
    cc.carpet_texture = st.texture;
    std::memcpy(cc.floor_bgr, st.floor, 3);
    if (st.round_patches) {
        cc.round_patches = 1;
        cc.patch_length_m = 0.03;
    }
    if (lens == LENS_WIDE) {
        cc.focal_px = 560;
        cc.k1 = -0.1;
        cc.k2 = 0.01;
    } else if (lens == LENS_BARREL) {
        cc.focal_px = 520;
        cc.pos_z = 1.8;
        cc.k1 = -0.15;
        cc.k2 = 0.03;
        cc.tilt_deg = 5;
    }
    if (light == LIGHT_EVEN) {
        cc.light_gradient = 0.1;
        cc.vignette = 0.05;
    } else if (light == LIGHT_LAMP) {
        cc.hot_spot = 0.7;
        cc.hot_spot_u = 0.62;
        cc.hot_spot_v = 0.3; /* over the top border line */
        cc.vignette = 0.3;
    } else {
        cc.shadow = 0.45;
        cc.shadow_u = 0.2;
        cc.shadow_v = 0.25; /* across a corner */
        cc.pole_shadow = 0.5;
        cc.pole_u = 0.2;
        cc.pole_v = 0.8; /* across the bottom-left corner and a long side */
        cc.pole_dir_deg = -40;
    }
    cc.jpeg_quality = mjpg ? 80 : 0;
    return cc;
}


void test_style_matrix_calibrates_and_tracks(void **)
{
    /* Every style with each light, the lens turning with it, so each style meets every light
     * and each lens every light: 4 x 3 = 12 cameras, every second one through MJPG. */
    int combo = 0, failed = 0;
    for (const style_t &st : STYLES)
        for (int light = 0; light < NLIGHT; light++, combo++) {
            const int lens = (light + combo / NLIGHT) % NLENS;
            const camera_config_t cc = styled_camera(st, lens, light, combo % 2);
            camera_t *cam = make_camera(cc);
            const cv::Mat still = render(cam, track_sim_still_scene(), 3);
            track_config_t cfg = track_default_config();
            if (st.round_patches) /* the user's robot: discs 30 mm across */
                cfg.patch_size_m[0] = cfg.patch_size_m[1] = cc.patch_length_m;
            track_calib_opts_t o = {nullptr, cc.pos_z + 0.03, nullptr, 0, nullptr, nullptr, 0, 0};
            track_calib_report_t rep{};
            std::string why, colours;
            const int st_cal = track_calibrate_field(still, o, &cfg, &rep, &why);
            if (st_cal != TRACK_OK)
                std::printf("# %s, %s lens, %s light: %s\n", st.name, LENS_NAMES[lens],
                            LIGHT_NAMES[light], why.c_str());
            assert_track_ok(st_cal, why);
            assert_track_ok(track_sample_colours(still, &cfg, &colours, &why), why);
            const double e75 = model_error_mm(cam, cfg, 0.075);
            /* Random poses, the robot and the ball anywhere on the field. */
            track_tracker_t tr(cfg);
            cv::RNG rng((uint64_t)(100 + combo));
            std::vector<double> p, h, b;
            int missed = 0;
            const int n = 30;
            for (int i = 0; i < n; i++) {
                const camera_scene_t s = track_sim_random_scene(rng);
                track_result_t r;
                assert_int_equal(tr.process(render(cam, s, (uint64_t)(10 + i)), &r), TRACK_OK);
                if (!r.robot_seen || !r.ball_seen) {
                    missed++;
                    continue;
                }
                const track_sim_error_t e = track_sim_error(r, s);
                p.push_back(e.robot_mm);
                h.push_back(e.heading_deg);
                b.push_back(e.ball_mm);
            }
            std::printf("# %-7s %-11s %-7s %s: border %.2f mm RMS, %s; field at 75 mm %.2f mm; "
                        "p95 robot %.2f mm, heading %.2f deg, ball %.2f mm, %d of %d missed\n",
                        st.name, LENS_NAMES[lens], LIGHT_NAMES[light], cc.jpeg_quality ? "MJPG" : "raw",
                        rep.rms_mm, rep.goal_cue, e75, pct95(p), pct95(h), pct95(b), missed, n);
            /* Every camera is reported before any bound is asserted. The heading's bound is
             * wider under the pole's shadow: where it crosses the robot's top, half a patch is
             * darker than the other half, which the pose fit's one top colour does not model
             * (measured 1.14-1.15 deg p95 there, 0.15-0.57 deg elsewhere). */
            const double head_max = light == LIGHT_SHADOWS ? 1.5 : 1.0;
            if (!(rep.rms_mm < 0.5 && e75 < 2.0 && missed == 0 && pct95(p) < 1.5 &&
                  pct95(h) < head_max && pct95(b) < 2.0)) {
                std::printf("#   ^ out of bounds\n");
                failed++;
            }
            camera_destroy(cam);
        }
    assert_int_equal(failed, 0);
}

}  // namespace

DRL_TEST_MAIN(one_opencv_thread, NULL,
    cmocka_unit_test(test_style_matrix_calibrates_and_tracks))
