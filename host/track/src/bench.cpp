/* drl-track-bench: speed of the synthetic camera and of the tracker (one thread), and the
 * tracker's accuracy on rendered frames with random poses. Used by tools/bench.d/30-tracker.sh. */
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "track/track.h"
#include "track/track_sim.h"

namespace {

double pct(std::vector<double> v, double p)
{
    if (v.empty())
        return NAN;
    std::sort(v.begin(), v.end());
    size_t i = (size_t)std::ceil(p * (double)v.size()) - 1;
    return v[std::min(i, v.size() - 1)];
}

double secs_since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char **argv)
{
    int frames = 200, passes = 5;
    unsigned long long seed = 7;
    bool calibrated = false;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc)
            frames = std::atoi(argv[++i]);
        else if (a == "--passes" && i + 1 < argc)
            passes = std::atoi(argv[++i]);
        else if (a == "--seed" && i + 1 < argc)
            seed = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--calibrated")
            calibrated = true;
        else {
            std::fprintf(stderr,
                         "usage: drl-track-bench [--frames N] [--passes P] [--seed S] "
                         "[--calibrated]\n  renders N random frames (default camera), times "
                         "rendering and P tracking passes on one thread,\n  reports accuracy; "
                         "--calibrated calibrates from an empty frame instead of using the\n"
                         "  camera's exact projection\n");
            return 2;
        }
    }
    if (frames < 1 || passes < 1)
        return 2;
    cv::setNumThreads(1);
    camera_config_t cc = camera_default_config();
    cc.seed = seed;
    camera_t *cam;
    if (camera_create(&cc, &cam) != CAMERA_OK)
        return 1;
    track_config_t tc = track_config_from_camera(cam);
    if (calibrated) {
        cv::Mat empty(cc.height, cc.width, CV_8UC3);
        camera_scene_t none;
        std::memset(&none, 0, sizeof none);
        camera_render(cam, &none, 999999, empty.data, empty.step);
        std::string why;
        if (track_calibrate(empty, cc.pos_z, &tc, &why) != TRACK_OK) {
            std::fprintf(stderr, "calibration failed: %s\n", why.c_str());
            return 1;
        }
    }
    cv::RNG rng(seed);
    std::vector<camera_scene_t> scenes((size_t)frames);
    std::vector<cv::Mat> imgs((size_t)frames);
    for (auto &s : scenes) {
        s.robot_present = s.ball_present = 1;
        s.robot.x = rng.uniform(-0.68, 0.68);
        s.robot.y = rng.uniform(-0.43, 0.43);
        s.robot.theta = rng.uniform(-M_PI, M_PI);
        do {
            s.ball.x = rng.uniform(-0.72, 0.72);
            s.ball.y = rng.uniform(-0.47, 0.47);
        } while (std::hypot(s.ball.x - s.robot.x, s.ball.y - s.robot.y) < 0.1);
    }
    for (auto &m : imgs)
        m.create(cc.height, cc.width, CV_8UC3);
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; i++)
        camera_render(cam, &scenes[(size_t)i], (uint64_t)i, imgs[(size_t)i].data,
                      imgs[(size_t)i].step);
    const double render_s = secs_since(t0);

    track_tracker_t tracker(tc);
    std::vector<track_result_t> res((size_t)frames);
    t0 = std::chrono::steady_clock::now();
    for (int p = 0; p < passes; p++)
        for (int i = 0; i < frames; i++)
            tracker.process(imgs[(size_t)i], &res[(size_t)i]);
    const double track_s = secs_since(t0);

    std::vector<double> epos, ehead, eball;
    int rseen = 0, bseen = 0;
    for (int i = 0; i < frames; i++) {
        const camera_scene_t &s = scenes[(size_t)i];
        const track_result_t &r = res[(size_t)i];
        if (r.robot_seen) {
            rseen++;
            epos.push_back(1000 * std::hypot(r.robot.x - s.robot.x, r.robot.y - s.robot.y));
            ehead.push_back(180 / M_PI *
                            std::fabs(std::remainder(r.robot.theta - s.robot.theta, 2 * M_PI)));
        }
        if (r.ball_seen) {
            bseen++;
            eball.push_back(1000 * std::hypot(r.ball.x - s.ball.x, r.ball.y - s.ball.y));
        }
    }
    std::printf("camera: %d x %d, noise %.1f, blur %.1f px, gradient %.2f, tilt %.1f deg; "
                "config from %s\n",
                cc.width, cc.height, cc.noise_sigma, cc.blur_sigma_px, cc.light_gradient,
                cc.tilt_deg, calibrated ? "--calibrate on an empty frame" : "the exact projection");
    std::printf("render_fps: %.1f (one thread, %d frames)\n", frames / render_s, frames);
    std::printf("tracker_fps_per_core: %.1f (one thread, %d frames x %d passes, %.3f ms/frame)\n",
                frames * passes / track_s, frames, passes, 1000 * track_s / (frames * passes));
    std::printf("robot seen %d/%d, position error p50 %.2f p95 %.2f max %.2f mm; heading error "
                "p50 %.2f p95 %.2f max %.2f deg\n",
                rseen, frames, pct(epos, 0.5), pct(epos, 0.95), pct(epos, 1.0), pct(ehead, 0.5),
                pct(ehead, 0.95), pct(ehead, 1.0));
    std::printf("ball seen %d/%d, position error p50 %.2f p95 %.2f max %.2f mm\n", bseen, frames,
                pct(eball, 0.5), pct(eball, 0.95), pct(eball, 1.0));
    camera_destroy(cam);
    return 0;
}
