/* The synthetic camera seen by the tracker: see track/track_sim.h. */
#include "track/track_sim.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/calib3d.hpp>

track_camera_t track_sim_camera_model(const camera_t *cam)
{
    double K[4], R[9], t[3];
    track_camera_t k;
    std::memset(&k, 0, sizeof k);
    camera_model(cam, K, k.dist, R, t);
    k.fx = K[0];
    k.fy = K[1];
    k.cx = K[2];
    k.cy = K[3];
    cv::Vec3d rv;
    cv::Rodrigues(cv::Matx33d(R), rv);
    for (int i = 0; i < 3; i++) {
        k.rvec[i] = rv[i];
        k.tvec[i] = t[i];
    }
    return k;
}

track_config_t track_config_from_camera(const camera_t *cam)
{
    const camera_config_t *cc = camera_config(cam);
    track_config_t c = track_default_config();
    c.width = cc->width;
    c.height = cc->height;
    for (int i = 0; i < 4; i++)
        camera_project(cam, TRACK_CORNERS_M[i][0], TRACK_CORNERS_M[i][1], 0.0, &c.corners_px[i][0],
                       &c.corners_px[i][1]);
    camera_position(cam, c.camera_xyz);
    /* The camera's exact model (with its lens), so distortion is covered too. */
    c.has_camera = 1;
    c.camera = track_sim_camera_model(cam);
    track_config_derive(&c);
    c.robot_top_height_m = cc->robot_height_m;
    c.ball_height_m = cc->ball_radius_m;
    c.patch_distance_m = 2 * cc->patch_offset_m;
    return c;
}

void track_sim_lab_colours(camera_config_t *cc)
{
    static const uint8_t yellow[3] = {30, 200, 230}, azure[3] = {210, 140, 0};
    std::memcpy(cc->front_bgr, yellow, 3);
    std::memcpy(cc->back_bgr, azure, 3);
}

bool track_sim_preset(const std::string &name, camera_config_t *out)
{
    if (name != "default" && name != "wide" && name != "lab" && name != "harsh" && name != "dim")
        return false;
    camera_config_t cc = camera_default_config();
    if (name == "dim") { /* the default lens; low, uneven light and a deep shadow */
        cc.light_gradient = 0.8;
        cc.vignette = 0.35;
        cc.shadow = 0.6;
        cc.shadow_radius_px = 120;
        cc.noise_sigma = 6;
        cc.jpeg_quality = 80;
    } else if (name != "default") {
        cc.k1 = -0.1;
        cc.k2 = 0.01;
        cc.focal_px = 560;
        cc.vignette = 0.25;
    }
    if (name == "lab" || name == "harsh") {
        cc.shadow = 0.45;
        cc.shadow_u = 0.35;
        cc.shadow_v = 0.45;
        cc.shadow_radius_px = 90;
        cc.shadow_soft_px = 50;
        cc.jpeg_quality = 75;
        cc.exposure_s = 1.0 / 60;
        track_sim_lab_colours(&cc);
    }
    if (name == "harsh") {
        cc.k1 = -0.15;
        cc.k2 = 0.03;
        cc.tilt_deg = 5;
        cc.noise_sigma = 5;
        cc.light_gradient = 0.5;
    }
    *out = cc;
    return true;
}

camera_scene_t track_sim_random_scene(cv::RNG &rng)
{
    camera_scene_t s;
    std::memset(&s, 0, sizeof s);
    s.robot_present = s.ball_present = 1;
    s.robot.x = rng.uniform(-0.68, 0.68);
    s.robot.y = rng.uniform(-0.43, 0.43);
    s.robot.theta = rng.uniform(-M_PI, M_PI);
    do {
        s.ball.x = rng.uniform(-0.72, 0.72);
        s.ball.y = rng.uniform(-0.47, 0.47);
    } while (std::hypot(s.ball.x - s.robot.x, s.ball.y - s.robot.y) < 0.1);
    return s;
}

camera_scene_t track_sim_still_scene()
{
    camera_scene_t s;
    std::memset(&s, 0, sizeof s);
    s.robot_present = s.ball_present = 1;
    s.robot = field_pose_t{-0.25, 0.12, 0.3};
    s.ball = field_point_t{0.3, -0.2};
    return s;
}

track_sim_error_t track_sim_error(const track_result_t &r, const camera_scene_t &s)
{
    return track_sim_error_t{
        1000 * std::hypot(r.robot.x - s.robot.x, r.robot.y - s.robot.y),
        180 / M_PI * std::fabs(std::remainder(r.robot.theta - s.robot.theta, 2 * M_PI)),
        1000 * std::hypot(r.ball.x - s.ball.x, r.ball.y - s.ball.y)};
}

double track_sim_quantile(std::vector<double> v, double p)
{
    if (v.empty())
        return NAN;
    std::sort(v.begin(), v.end());
    size_t i = (size_t)std::ceil(p * (double)v.size()) - 1;
    return v[std::min(i, v.size() - 1)];
}
