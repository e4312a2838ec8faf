/* drl-track --calibrate: the camera model (and with --sample-colours the colour windows) from
 * the first frame of the source, written as a config with what the fit says about it (see
 * drl_track.h). */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <lcm/lcm.h>
#include <opencv2/core.hpp>

#include "drl_track.h"
#include "track/track_calibrate.h"
#include "track/track_config.h"
#include "track/track_lcm.h"

namespace {

/* The frame to calibrate on: the still image, the capture's first frame, or the first
 * well-formed drl.image_t on the channel (up to 50 waits of 200 ms). Returns 0, or 1 after
 * saying why. */
int grab_frame(const track_options_t &o, track_inputs_t *in, cv::Mat *frame)
{
    std::string why;
    if (!in->still.empty()) {
        *frame = in->still;
        return 0;
    }
    if (in->cap.isOpened()) {
        if (in->source.next(frame, &why) != 1)
            return die("the source gave no frame to calibrate on" +
                       (why.empty() ? std::string() : ": " + why));
        return 0;
    }
    /* First well-formed drl.image_t on the channel. */
    struct grab_t {
        cv::Mat frame;
        std::string err;
    } g;
    auto h = [](const lcm_recv_buf_t *rb, const char *, void *u) {
        grab_t *gp = static_cast<grab_t *>(u);
        drl_image_t m;
        cv::Mat v;
        if (track_image_view(rb->data, rb->data_size, &m, &gp->err) == TRACK_OK &&
            track_image_from_msg(&m, &v, &gp->err) == TRACK_OK)
            v.copyTo(gp->frame);
    };
    lcm_subscription_t *s = lcm_subscribe(in->lin, o.image_channel.c_str(), h, &g);
    for (int k = 0; k < 50 && g.frame.empty(); k++)
        if (lcm_handle_timeout(in->lin, 200) < 0)
            break;
    lcm_unsubscribe(in->lin, s);
    if (g.frame.empty())
        return die("no well-formed drl.image_t on " + o.image_channel +
                   (g.err.empty() ? "" : " (last: " + g.err + ")"));
    *frame = g.frame;
    return 0;
}

/* How far the robot's marker moves for a camera height off by dh: a near-vertical camera's
 * focal length, k1 and k2 follow the height (f and the height scale together, k1 with its square,
 * k2 with its fourth power), which keeps every carpet point in place and moves a point at height
 * z, at a distance rho from the camera's foot point, by z rho dh / h^2. rho is the field's
 * farthest corner from the foot point. Metres. */
double marker_shift(const track_config_t &cfg, double dh)
{
    const double h = cfg.camera_xyz[2];
    double rho = 0;
    for (int k = 0; k < 4; k++)
        rho = std::max(rho, std::hypot(TRACK_CORNERS_M[k][0] - cfg.camera_xyz[0],
                                       TRACK_CORNERS_M[k][1] - cfg.camera_xyz[1]));
    return cfg.robot_top_height_m * rho * std::fabs(dh) / (h * h);
}

/* Self-calibration: how closely this frame alone fixes the camera's height (the fit's
 * covariance without the height prior, three standard deviations), what that means for the
 * robot's position, and what to do about it. */
void print_height(const track_options_t &o, const track_config_t &cfg,
                  const track_calib_report_t &rep)
{
    const double sd = std::min(rep.height_sd_m, 9.99), hz = cfg.camera_xyz[2];
    const double e_sd = 1000 * marker_shift(cfg, sd), e_tape = 1000 * marker_shift(cfg, 0.05);
    if (sd < 0.25 * hz)
        std::fprintf(stderr,
                     "drl-track: height: %.3f m; this frame alone fixes it to +-%.3f m (tilt "
                     "%.1f deg); a height off by that moves the robot's marker (%.0f mm up) by "
                     "up to %.1f mm at the field's far corner, one off by 5 cm by %.1f mm\n",
                     hz, sd, rep.tilt_deg, 1000 * cfg.robot_top_height_m, e_sd, e_tape);
    else
        std::fprintf(stderr,
                     "drl-track: height: %.3f m; this frame alone does not fix it (+-%.2f m, "
                     "tilt %.1f deg); a height off by 5 cm moves the robot's marker (%.0f mm "
                     "up) by up to %.1f mm at the field's far corner\n",
                     hz, sd, rep.tilt_deg, 1000 * cfg.robot_top_height_m, e_tape);
    if (e_sd <= 0.5)
        std::fprintf(stderr,
                     "drl-track: the camera's tilt fixes its height: no tape measure needed%s\n",
                     o.camera_height > 0 ? " (the --camera-height given changed little)" : "");
    else if (o.camera_height > 0)
        std::fprintf(stderr,
                     "drl-track: the height is held near the --camera-height given (%.3f m, "
                     "+-5 cm): the frame cannot check it, so measure it to a few centimetres\n",
                     o.camera_height);
    else
        std::fprintf(stderr,
                     "drl-track: note: %s, so the height found leans on a default guess of "
                     "2.0 m (+-0.5 m). Measure the height once with a tape (floor to lens) and "
                     "calibrate with --camera-height H: to 5 cm that is %.1f mm at most; or give "
                     "--intrinsics from a chessboard, or tilt the camera by 7 degrees or more\n",
                     sd < 0.25 * hz ? "this frame fixes the camera's height only loosely"
                                    : "this frame cannot fix the camera's height (it looks "
                                      "nearly straight down: height and focal length trade)",
                     e_tape);
}

/* What the calibration found, on stderr, and the warnings it calls for: a corner at the
 * image's edge, a field too small in the image, a poor fit, a height the frame fixes only
 * loosely. */
void print_report(const track_options_t &o, const track_config_t &cfg,
                  const track_calib_report_t &rep)
{
    char tang[64] = "";
    if (o.tangential)
        std::snprintf(tang, sizeof tang, ", p1 %.4f, p2 %.4f", rep.p1, rep.p2);
    std::fprintf(stderr,
                 "drl-track: wrote %s: %d border samples, field points off their lines by "
                 "%.2f mm RMS (max %.2f mm); corners (%.2f, %.2f) (%.2f, %.2f) (%.2f, %.2f) "
                 "(%.2f, %.2f) px; camera at (%.3f, %.3f, %.3f) m; f %.1f px, k1 %.4f, k2 "
                 "%.4f%s, principal point (%.1f, %.1f) px%s; goal end told by %s\n",
                 o.calibrate_out.c_str(), rep.samples, rep.rms_mm, rep.max_mm,
                 cfg.corners_px[0][0], cfg.corners_px[0][1], cfg.corners_px[1][0],
                 cfg.corners_px[1][1], cfg.corners_px[2][0], cfg.corners_px[2][1],
                 cfg.corners_px[3][0], cfg.corners_px[3][1], cfg.camera_xyz[0],
                 cfg.camera_xyz[1], cfg.camera_xyz[2], rep.focal_px, rep.k1, rep.k2,
                 tang, rep.cx, rep.cy,
                 o.intrinsics_path.empty() ? " (self-calibrated)" : " (from --intrinsics)",
                 rep.goal_cue ? rep.goal_cue : "?");
    if (rep.corner_at_edge)
        std::fprintf(stderr,
                     "drl-track: warning: a field corner is at the image's edge (see the "
                     "corners above): the border fitted well, but a camera that shows the "
                     "whole border with some carpet around it is safer\n");
    if (rep.patch_px > 0 && rep.patch_px < 60)
        std::fprintf(stderr,
                     "drl-track: warning: the field is small in this image: a patch of the "
                     "robot is %.0f px at the field's far corners (about 60 or more give "
                     "sub-millimetre poses); a camera nearer the field or a longer lens "
                     "helps\n",
                     rep.patch_px);
    if (rep.rms_mm > 0.5)
        std::fprintf(stderr,
                     "drl-track: warning: the border fits poorly (%.2f mm RMS, max %.2f mm; "
                     "0.1-0.3 mm is usual): look at drl-track --check %s with this frame "
                     "for what lies on the lines (an object, a bent or hidden border)\n",
                     rep.rms_mm, rep.max_mm, o.calibrate_out.c_str());
    if (rep.principal == PRINCIPAL_REJECTED)
        std::fprintf(stderr,
                     "drl-track: warning: fitting the principal point moved the camera height "
                     "by %+.0f %%, so it was held at the image centre: a lens the model does not "
                     "follow, often a lens off-centre or tilted on its sensor; try --tangential\n",
                     100 * rep.principal_height_change);
    if (o.intrinsics_path.empty())
        print_height(o, cfg, rep);
}

}  // namespace

int mode_calibrate(const track_options_t &o, track_config_t *cfg, track_inputs_t *in)
{
    cv::Mat frame;
    if (grab_frame(o, in, &frame) != 0)
        return 1;
    std::string why;
    track_camera_t intr{};
    int iw = 0, ih = 0;
    if (!o.intrinsics_path.empty()) {
        if (track_intrinsics_load(o.intrinsics_path.c_str(), &intr, &iw, &ih, &why) != TRACK_OK)
            return die("bad intrinsics: " + why);
        if (iw != frame.cols || ih != frame.rows)
            return die("the intrinsics are for " + std::to_string(iw) + " x " +
                       std::to_string(ih) + " images, the frame is " +
                       std::to_string(frame.cols) + " x " + std::to_string(frame.rows));
    }
    double corners[4][2];
    std::copy(&o.corners[0][0], &o.corners[0][0] + 8, &corners[0][0]);
    if (o.click && !click_points(frame, CLICK_CORNERS, corners, &why))
        return die(why);
    track_calib_opts_t co = {o.intrinsics_path.empty() ? nullptr : &intr, o.camera_height,
                             (o.have_corners || o.click) ? corners : nullptr, 0, nullptr, nullptr,
                             o.tangential ? 1 : 0, o.centred_principal ? 1 : 0};
    track_calib_report_t rep{};
    int st = track_calibrate_field(frame, co, cfg, &rep, &why);
    if (st != TRACK_OK)
        return die("calibration failed: " + why);
    std::string colours;
    if (o.sample && !sample_colours(o, frame, cfg, &colours, &why))
        return die(why + " (nothing written)");
    st = track_config_save(o.calibrate_out.c_str(), cfg, &why, o.command.c_str());
    if (st != TRACK_OK)
        return die(why);
    print_report(o, *cfg, rep);
    if (o.sample)
        std::fprintf(stderr, "drl-track: colours: %s\n", colours.c_str());
    if (in->lin)
        lcm_destroy(in->lin);
    return 0;
}
