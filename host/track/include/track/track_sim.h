/* Glue between the synthetic camera (sim/camera.h) and the tracker, for the tests and the
 * benchmark (drl-track-bench): the camera's exact model and tracker config, the benchmark's
 * camera presets, the scenes they render and how results are scored against the truth. Not
 * used by drl-track itself. */
#ifndef TRACK_TRACK_SIM_H
#define TRACK_TRACK_SIM_H

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/camera.h"
#include "track/track_config.h"
#include "track/track_tracker.h"

/* track_default_config() with the calibration (image size, the camera's exact model, corners
 * and camera centre derived from it) and the object heights and patch distance taken from the
 * camera's scene. */
track_config_t track_config_from_camera(const camera_t *cam);

/* The camera's exact model in the tracker's terms: intrinsics, distortion and pose. */
track_camera_t track_sim_camera_model(const camera_t *cam);

/* The camera presets of drl-track-bench (and of the tests that use the same cameras):
 *   default  camera_default_config(): pinhole, the project's colours;
 *   wide     a wide-angle lens: k1 = -0.1, k2 = 0.01, f = 560 px, vignetting 0.25;
 *   lab      wide + a soft shadow (45 % at (0.35, 0.45) of the image, radius 90 px, edge
 *            50 px), MJPG quality 75, motion blur over 1/60 s, track_sim_lab_colours;
 *   harsh    lab + k1 = -0.15, k2 = 0.03, 5 degrees of tilt, noise 5, lighting gradient 0.5.
 * Fills *cc and returns true, or false for another name (*cc untouched). */
bool track_sim_preset(const std::string &name, camera_config_t *cc);

/* Yellow front and azure back patches instead of the project's magenta and blue. */
void track_sim_lab_colours(camera_config_t *cc);

/* A random scene: robot and ball present, the robot's centre uniform in |x| <= 0.68 m,
 * |y| <= 0.43 m with any heading, the ball uniform in |x| <= 0.72 m, |y| <= 0.47 m and at least
 * 0.1 m from the robot's centre (drawn again until it is). Velocities zero. */
camera_scene_t track_sim_random_scene(cv::RNG &rng);

/* The still frame a user grabs to calibrate: robot at (-0.25, 0.12) m facing the goal
 * (0.3 rad), the ball apart at (0.3, -0.2) m, nothing moving. */
camera_scene_t track_sim_still_scene();

/* A frame's result against its true scene: robot position (mm), heading (deg, wrapped to
 * 0..180) and ball position (mm). Meaningful only for what the result says was seen. */
typedef struct {
    double robot_mm, heading_deg, ball_mm;
} track_sim_error_t;
track_sim_error_t track_sim_error(const track_result_t &r, const camera_scene_t &truth);

/* The p-quantile (0 < p <= 1) of v: the ceil(p n)-th smallest value; NaN if v is empty. */
double track_sim_quantile(std::vector<double> v, double p);

#endif
