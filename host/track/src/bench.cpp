/* drl-track-bench: speed of the synthetic camera and of the tracker (one thread), and the
 * tracker's accuracy on rendered frames with random poses, for several camera settings and
 * ways of calibrating. Used by tools/bench.d/30-tracker.sh. See --help. */
#include <getopt.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/io.h"
#include "cli/cli.h"
#include "track/track_calibrate.h"
#include "track/track_colours.h"
#include "track/track_jpeg.h"
#include "track/track_tracker.h"
#include "track/track_sim.h"

namespace {

const char *PROG = "drl-track-bench";
const char *USAGE =
    "usage: drl-track-bench [options]\n"
    "Renders N frames of random robot and ball poses with the synthetic camera, times the tracker\n"
    "on one thread (P passes over raw BGR frames, P more with MJPG decoding; mean and fastest\n"
    "pass), and reports its accuracy against the true poses.\n"
    "  --frames N         frames, 1..100000 (default 200)\n"
    "  --passes P         tracking passes over the frames, 1..1000 (default 5)\n"
    "  --seed S           scene and noise seed, 0..2^31 (default 7)\n"
    "  --preset NAME      camera: default (pinhole, project colours), wide (k1 -0.1, k2 0.01,\n"
    "                     f 560 px, more vignetting), lab (wide + soft shadow, MJPG quality 75,\n"
    "                     motion blur 1/60 s, yellow/azure patches, robot out of view in 10% of\n"
    "                     frames), harsh (lab + k1 -0.15, k2 0.03, tilt 5 deg, more noise),\n"
    "                     dim (pinhole; strong light gradient, vignetting, 60% shadow, noise)\n"
    "  --calib MODE       where the config comes from: exact (the camera's true model), self\n"
    "                     (drl-track --calibrate on a still frame, no intrinsics), intrinsics\n"
    "                     (the same with the camera's true intrinsics, as from a chessboard)\n"
    "  --calibrated       the same as --calib self (older name)\n"
    "  --camera-height H  with --calib self: the height a user measured, 0.2..20 m, as\n"
    "                     drl-track --calibrate --camera-height (default: none given)\n"
    "  --pose-fit 0|1     1 (default): the robot's pose from the patch-rectangle fit; 0: from\n"
    "                     the patch centroids alone (config key pose_fit)\n"
    "  --supersample K    the camera draws the robot and the ball K times finer without\n"
    "                     anti-aliasing and averages over each pixel (area-exact edges, another\n"
    "                     renderer than OpenCV's anti-aliased polygons), 1..8 (default 1)\n"
    "  --ball-fit 0|1     1 (default): the ball from its outline's edges along rays; 0: from\n"
    "                     the centroid of its colour likelihood (config key ball_fit)\n"
    "  -h, --help         this text\n"
    "With --calib self or intrinsics, colours are sampled from the still frame too (as\n"
    "drl-track --sample-colours) whenever the preset's colours are not the defaults.\n";

double secs_since(double t0) { return io_now() - t0; }

long integer(const char *opt, const char *s, long lo, long hi)
{
    long v;
    if (cli_long(PROG, opt, s, lo, hi, &v) != 0)
        std::exit(2);
    return v;
}

/* The command line. */
struct bench_options_t {
    int frames = 200, passes = 5;
    long seed = 7;
    std::string preset = "default", calib = "exact";
    double height = 0;
    int pose_fit = 1, ball_fit = 1, supersample = 1;
};

/* The options into *o. Returns -1 to go on, else the exit status. */
int parse_options(int argc, char **argv, bench_options_t *o)
{
    static const struct option opts[] = {
        {"help", no_argument, nullptr, 'h'},
        {"frames", required_argument, nullptr, 'f'},
        {"passes", required_argument, nullptr, 'p'},
        {"seed", required_argument, nullptr, 's'},
        {"preset", required_argument, nullptr, 'P'},
        {"calib", required_argument, nullptr, 'c'},
        {"calibrated", no_argument, nullptr, 'C'},
        {"camera-height", required_argument, nullptr, 'H'},
        {"pose-fit", required_argument, nullptr, 'F'},
        {"ball-fit", required_argument, nullptr, 'B'},
        {"supersample", required_argument, nullptr, 'S'},
        {nullptr, 0, nullptr, 0},
    };
    static const char *const PRESETS[] = {"default", "wide", "lab", "harsh", "dim", nullptr};
    static const char *const CALIBS[] = {"exact", "self", "intrinsics", nullptr};
    int opt;
    while ((opt = cli_getopt(PROG, USAGE, argc, argv, opts, nullptr)) != -1) {
        switch (opt) {
        case 'f': o->frames = (int)integer("--frames", optarg, 1, 100000); break;
        case 'p': o->passes = (int)integer("--passes", optarg, 1, 1000); break;
        case 's': o->seed = integer("--seed", optarg, 0, 2147483647L); break;
        case 'P':
            if (cli_choice(PROG, "--preset", optarg, PRESETS) < 0)
                return 2;
            o->preset = optarg;
            break;
        case 'c':
            if (cli_choice(PROG, "--calib", optarg, CALIBS) < 0)
                return 2;
            o->calib = optarg;
            break;
        case 'C': o->calib = "self"; break;
        case 'F': o->pose_fit = (int)integer("--pose-fit", optarg, 0, 1); break;
        case 'B': o->ball_fit = (int)integer("--ball-fit", optarg, 0, 1); break;
        case 'S': o->supersample = (int)integer("--supersample", optarg, 1, 8); break;
        case 'H':
            if (cli_double(PROG, "--camera-height", optarg, 0.2, 20, &o->height) != 0)
                return 2;
            break;
        }
    }
    if (optind < argc)
        cli_usage_error(PROG, USAGE, "unexpected argument '%s'", argv[optind]);
    if (o->height > 0 && o->calib != "self")
        cli_usage_error(PROG, USAGE, "--camera-height goes with --calib self");
    return -1;
}

/* The config from a still frame, as a user makes it (--calib self or intrinsics): calibrated,
 * and with colours sampled where the preset's are not the defaults. Returns 0, or 1 after
 * saying why. */
int calibrate_from_still(const bench_options_t &o, camera_t *cam, const camera_config_t &cc,
                         track_config_t *tc, std::string *calib_note)
{
    const std::string &preset = o.preset, &calib = o.calib;
    const double height = o.height;
    /* The still frame a user grabs: robot facing the goal, ball beside, nothing moving. */
    cv::Mat still(cc.height, cc.width, CV_8UC3);
    const camera_scene_t st = track_sim_still_scene();
    camera_render(cam, &st, 999999, still.data, still.step);
    track_config_t base = track_default_config();
    /* With --calib intrinsics, only the model's intrinsics are used (not its pose). */
    const track_camera_t in = track_sim_camera_model(cam);
    track_calib_opts_t co = {calib == "intrinsics" ? &in : nullptr, height, nullptr, 0,
                             nullptr, nullptr, 0, 0};
    track_calib_report_t rep;
    std::string why;
    auto t0 = io_now();
    if (track_calibrate_field(still, co, &base, &rep, &why) != TRACK_OK) {
        std::fprintf(stderr, "%s: calibration failed: %s\n", PROG, why.c_str());
        return 1;
    }
    double cal_s = secs_since(t0);
    double C[3];
    camera_position(cam, C);
    *calib_note = (calib != "self" ? "the true intrinsics + pose from a still frame"
                  : height > 0 ? "self-calibration on a still frame, camera height given"
                               : "self-calibration on a still frame");
    std::printf("calibration: %.2f s, %d samples, rms %.3f mm, max %.3f mm; f %.1f px (true "
                "%.1f), k1 %.4f (true %.4f), k2 %.4f (true %.4f); camera (%.4f, %.4f, %.4f) "
                "m, true (%.4f, %.4f, %.4f)\n",
                cal_s, rep.samples, rep.rms_mm, rep.max_mm, rep.focal_px, cc.focal_px, rep.k1,
                cc.k1, rep.k2, cc.k2, base.camera_xyz[0], base.camera_xyz[1],
                base.camera_xyz[2], C[0], C[1], C[2]);
    const bool default_colours = preset == "default" || preset == "wide";
    if (!default_colours) {
        std::string report;
        if (track_sample_colours(still, &base, &report, &why) != TRACK_OK) {
            std::fprintf(stderr, "%s: colour sampling failed: %s\n", PROG, why.c_str());
            return 1;
        }
        std::printf("colours: %s\n", report.c_str());
    }
    *tc = base;
    return 0;
}

/* The frames: random scenes (lab presets: moving, the robot out of view in 10 % of them), and
 * how long rendering them took. */
double render_scenes(const bench_options_t &o, camera_t *cam, const camera_config_t &cc,
                     std::vector<camera_scene_t> *scenes_out, std::vector<cv::Mat> *imgs_out,
                     std::vector<int> *in_view_out)
{
    const int frames = o.frames;
    const long seed = o.seed;
    const bool lab = o.preset == "lab" || o.preset == "harsh";
    const double out_of_view = lab ? 0.1 : 0, speed = lab ? 0.4 : 0;
    std::vector<camera_scene_t> &scenes = *scenes_out;
    std::vector<cv::Mat> &imgs = *imgs_out;
    std::vector<int> &in_view = *in_view_out;
    cv::RNG rng((uint64_t)seed);
    scenes.assign((size_t)frames, camera_scene_t{});
    imgs.assign((size_t)frames, cv::Mat());
    in_view.assign((size_t)frames, 1);
    for (size_t i = 0; i < scenes.size(); i++) {
        camera_scene_t &s = scenes[i];
        s = track_sim_random_scene(rng);
        if (speed > 0) {
            double a = rng.uniform(-M_PI, M_PI), v = rng.uniform(0.0, speed);
            s.robot_vel[0] = v * std::cos(a);
            s.robot_vel[1] = v * std::sin(a);
            s.robot_vel[2] = rng.uniform(-2.0, 2.0);
            s.ball_vel[0] = rng.uniform(-0.5, 0.5);
            s.ball_vel[1] = rng.uniform(-0.5, 0.5);
        }
        if (rng.uniform(0.0, 1.0) < out_of_view) {
            /* Lifted off the field (out of view). */
            s.robot_present = 0;
            in_view[i] = 0;
        }
    }
    for (auto &m : imgs)
        m.create(cc.height, cc.width, CV_8UC3);
    auto t0 = io_now();
    for (int i = 0; i < frames; i++)
        camera_render(cam, &scenes[(size_t)i], (uint64_t)i, imgs[(size_t)i].data,
                      imgs[(size_t)i].step);
    return secs_since(t0);

}

/* Each pass timed on its own: the fastest is the tracker's speed with the least
 * interference from other work on the machine, the mean what a busy machine gives. */
template <class F>
void time_passes(int passes, int frames, F &&one_frame, double *total, double *best)
{
    *total = 0;
    *best = 1e30;
    for (int p = 0; p < passes; p++) {
        const auto start = io_now();
        for (int i = 0; i < frames; i++)
            one_frame((size_t)i);
        const double dt = secs_since(start);
        *total += dt;
        *best = std::min(*best, dt);
    }
}

/* The timings: total over the passes and the fastest pass, s. */
struct timings_t {
    double track_s, track_best, mjpg_s, mjpg_best, dec_s, dec_best, cvdec_s, cvdec_best;
};

/* The tracker on raw frames (results into res), on JPEG frames with decoding, and the decoders
 * alone. */
timings_t time_tracker(const bench_options_t &o, track_tracker_t &tracker,
                       const std::vector<cv::Mat> &imgs, std::vector<track_result_t> *res_out)
{
    const int frames = o.frames, passes = o.passes;
    std::vector<track_result_t> &res = *res_out;
    timings_t t;
    time_passes(passes, frames, [&](size_t i) { tracker.process(imgs[i], &res[i]); }, &t.track_s, &t.track_best);
    /* With MJPG decoding, as from a webcam: frames as JPEG (quality 80), decode + track. */
    std::vector<std::vector<uint8_t>> jpgs((size_t)frames);
    for (int i = 0; i < frames; i++)
        cv::imencode(".jpg", imgs[(size_t)i], jpgs[(size_t)i], {cv::IMWRITE_JPEG_QUALITY, 80});
    cv::Mat dec;
    track_result_t r2;
    time_passes(passes, frames, 
        [&](size_t i) {
            track_jpeg_decode(jpgs[i].data(), jpgs[i].size(), &dec, nullptr); /* one buffer */
            tracker.process(dec, &r2);
        },
        &t.mjpg_s, &t.mjpg_best);
    /* Decoding alone: the tracker's libjpeg path against cv::imdecode (the same pixels). */
    time_passes(passes, frames, [&](size_t i) { track_jpeg_decode(jpgs[i].data(), jpgs[i].size(), &dec, nullptr); },
                &t.dec_s, &t.dec_best);
    time_passes(passes, frames, [&](size_t i) { cv::imdecode(jpgs[i], cv::IMREAD_COLOR, &dec); }, &t.cvdec_s,
                &t.cvdec_best);

    return t;
}

/* The timings and the accuracy against the true scenes, printed. */
void print_results(const bench_options_t &o, const camera_config_t &cc,
                   const std::string &calib_note, double render_s, const timings_t &t,
                   const std::vector<camera_scene_t> &scenes, const std::vector<int> &in_view,
                   const std::vector<track_result_t> &res)
{
    const int frames = o.frames, passes = o.passes;
    const std::string &preset = o.preset;
    std::vector<double> epos, ehead, eball;
    int rseen = 0, bseen = 0, nview = 0, false_seen = 0;
    for (int i = 0; i < frames; i++) {
        const camera_scene_t &s = scenes[(size_t)i];
        const track_result_t &r = res[(size_t)i];
        nview += in_view[(size_t)i];
        if (r.robot_seen && !in_view[(size_t)i])
            false_seen++;
        const track_sim_error_t e = track_sim_error(r, s);
        if (r.robot_seen && in_view[(size_t)i]) {
            rseen++;
            epos.push_back(e.robot_mm);
            ehead.push_back(e.heading_deg);
        }
        if (r.ball_seen) {
            bseen++;
            eball.push_back(e.ball_mm);
        }
    }
    std::printf("camera: preset %s, %d x %d, f %.0f px, k1 %.3f k2 %.3f, noise %.1f, blur %.1f "
                "px, gradient %.2f, shadow %.2f, mjpg %d, exposure %.4f s, tilt %.1f deg; config "
                "from %s\n",
                preset.c_str(), cc.width, cc.height, cc.focal_px, cc.k1, cc.k2, cc.noise_sigma,
                cc.blur_sigma_px, cc.light_gradient, cc.shadow, cc.jpeg_quality, cc.exposure_s,
                cc.tilt_deg, calib_note.c_str());
    std::printf("render_fps: %.1f (one thread, %d frames)\n", frames / render_s, frames);
    std::printf("tracker_fps_per_core: %.1f (one thread, raw BGR, %d frames x %d passes, %.3f "
                "ms/frame; fastest pass %.1f)\n",
                frames * passes / t.track_s, frames, passes, 1000 * t.track_s / (frames * passes),
                frames / t.track_best);
    std::printf("tracker_mjpg_fps_per_core: %.1f (one thread, JPEG decode + track, %d passes, "
                "%.3f ms/frame; fastest pass %.1f)\n",
                frames * passes / t.mjpg_s, passes, 1000 * t.mjpg_s / (frames * passes),
                frames / t.mjpg_best);
    std::printf("jpeg_decode_ms: %.3f (track_jpeg_decode, fastest pass %.3f); cv::imdecode %.3f "
                "(fastest pass %.3f)\n",
                1000 * t.dec_s / (frames * passes), 1000 * t.dec_best / frames,
                1000 * t.cvdec_s / (frames * passes), 1000 * t.cvdec_best / frames);
    auto q = track_sim_quantile;
    std::printf("robot seen %d/%d in view (%.1f%%), %d times when out of view; position error "
                "p50 %.2f p95 %.2f max %.2f mm; heading error p50 %.2f p95 %.2f max %.2f deg\n",
                rseen, nview, 100.0 * rseen / std::max(1, nview), false_seen, q(epos, 0.5),
                q(epos, 0.95), q(epos, 1.0), q(ehead, 0.5), q(ehead, 0.95), q(ehead, 1.0));
    std::printf("ball seen %d/%d, position error p50 %.2f p95 %.2f max %.2f mm\n", bseen, frames,
                q(eball, 0.5), q(eball, 0.95), q(eball, 1.0));
}

}  // namespace

int main(int argc, char **argv)
{
    io_init("drl-track-bench");
    bench_options_t o;
    const int status = parse_options(argc, argv, &o);
    if (status >= 0)
        return status;
    cv::setNumThreads(1);
    camera_config_t cc;
    track_sim_preset(o.preset, &cc);
    cc.supersample = o.supersample;
    cc.seed = (uint64_t)o.seed;
    camera_t *cam;
    if (camera_create(&cc, &cam) != CAMERA_OK) {
        std::fprintf(stderr, "%s: camera settings rejected\n", PROG);
        return 1;
    }
    track_config_t tc = track_config_from_camera(cam);
    std::string calib_note = "the camera's exact model";
    if (o.calib != "exact") {
        if (calibrate_from_still(o, cam, cc, &tc, &calib_note) != 0)
            return 1;
    } else if (o.preset == "lab" || o.preset == "harsh") {
        /* The exact model but the project's colour windows would miss yellow: set them. */
        tc.front = track_hsv_t{18, 38, 100, 255, 60, 255};
        tc.back = track_hsv_t{90, 110, 120, 255, 60, 255};
    }
    std::vector<camera_scene_t> scenes;
    std::vector<cv::Mat> imgs;
    std::vector<int> in_view;
    const double render_s = render_scenes(o, cam, cc, &scenes, &imgs, &in_view);
    tc.pose_fit = o.pose_fit;
    tc.ball_fit = o.ball_fit;
    track_tracker_t tracker(tc);
    std::vector<track_result_t> res((size_t)o.frames);
    const timings_t t = time_tracker(o, tracker, imgs, &res);
    print_results(o, cc, calib_note, render_s, t, scenes, in_view, res);
    camera_destroy(cam);
    return 0;
}
