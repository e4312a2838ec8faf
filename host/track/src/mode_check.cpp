/* drl-track --check: a config's field lines, its border samples' residuals, the blobs and the
 * poses drawn on a still image into a PNG, with the residuals in mm (see drl_track.h). */
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/io.h"
#include "drl_track.h"
#include "track/track_calibrate.h"
#include "track/track_tracker.h"

namespace {

/* IMAGE's name with _check.png for its extension (--png's default). */
std::string default_png(const std::string &image)
{
    size_t dot = image.rfind('.');
    return (dot == std::string::npos || dot < image.rfind('/') + 1 ? image
                                                                    : image.substr(0, dot)) +
           "_check.png";
}

/* The check's findings on stdout: the residuals, what was seen, the poses. */
void print_check(const track_calib_report_t &rep, const track_result_t &r,
                 const std::string &png_out)
{
    std::printf("check: %d field points (border and centre line samples) off their lines by "
                "%.2f mm RMS, max %.2f mm; robot %s; ball %s; wrote %s\n",
                rep.samples, rep.rms_mm, rep.max_mm,
                r.robot_seen ? "seen" : "not seen", r.ball_seen ? "seen" : "not seen",
                png_out.c_str());
    if (r.robot_seen)
        std::printf("robot: x %.4f y %.4f theta %.4f (patch areas %.0f, %.0f px, distance "
                    "%.1f mm)\n",
                    r.robot.x, r.robot.y, r.robot.theta, r.front_area_px, r.back_area_px,
                    1000 * r.patch_distance_m);
    if (r.ball_seen)
        std::printf("ball: x %.4f y %.4f (area %.0f px)\n", r.ball.x, r.ball.y, r.ball_area_px);
}

}  // namespace

int mode_check(const track_options_t &o, const track_config_t &cfg, const track_inputs_t &in)
{
    const cv::Mat &still = in.still;
    if (!cfg.has_camera)
        return die(o.check_config + " has no camera model (an older corners-only config): "
                   "calibrate again with --calibrate");
    std::string why;
    std::vector<cv::Point2f> samples;
    std::vector<double> res;
    track_calib_opts_t co = {&cfg.camera, 0, cfg.corners_px, 1, &samples, &res, 0, 0};
    track_calib_report_t rep{};
    track_config_t tmp = cfg;
    int st = track_calibrate_field(still, co, &tmp, &rep, &why);
    if (st != TRACK_OK)
        std::fprintf(stderr, "drl-track: no border samples measured: %s\n", why.c_str());
    track_tracker_t tracker(cfg);
    track_result_t r;
    if (tracker.process(still, &r) != TRACK_OK)
        return die("the image is " + std::to_string(still.cols) + " x " +
                   std::to_string(still.rows) + ", the config wants " +
                   std::to_string(cfg.width) + " x " + std::to_string(cfg.height));
    cv::Mat pic;
    track_draw_check(still, cfg, samples, res, r, &pic);
    const std::string png_out = o.png_out.empty() ? default_png(o.image) : o.png_out;
    std::vector<uint8_t> png;
    if (!cv::imencode(".png", pic, png) || io_write_file(png_out.c_str(), png.data(), png.size()))
        return die("cannot write " + png_out + ": " + std::strerror(errno));
    print_check(rep, r, png_out);
    return st == TRACK_OK ? 0 : 1;
}
