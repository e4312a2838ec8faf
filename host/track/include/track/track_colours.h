/* drl-track's colour sampling: the HSV windows of the front patch, the back patch and the ball
 * from one calibrated still frame (drl-track --sample-colours).
 *
 * Contract. Inputs: a CV_8UC3 BGR frame of the config's size, a config with its calibration
 * (camera model or corners), optionally the pixels on the three objects. Outputs: cfg's front,
 * back and ball windows (OpenCV's 8-bit HSV) and its patch distance (m), and a one-line summary
 * in *report. Errors: TRACK_ERR_MALFORMED (type or size), TRACK_ERR_ARG (a pixel outside the
 * image), TRACK_ERR_NOTFOUND (no robot, no ball, windows that overlap; *why says which). On an
 * error *cfg is unchanged. */
#ifndef TRACK_TRACK_COLOURS_H
#define TRACK_TRACK_COLOURS_H

#include <string>

#include <opencv2/core.hpp>

#include "track/track_config.h"

/* Colours from one frame: the calibrated still frame with the robot and the ball standing on the
 * field, the robot facing the goal (+x) within 90 degrees. Saturated blobs on the field whose
 * hue is far from the carpet's are candidates; the pair at the patch distance (at the robot's
 * top height, about a patch's size each) is the robot, the patch nearer the goal its front; the
 * ball is the remaining blob of a ball's size. Each HSV window covers its blob's hues (10th..90th
 * percentile of its core, widened by up to 10 units but at most half-way to another window or the carpet) and its saturation and value with room for shadows. Windows
 * whose hues overlap are refused, and the message says which. On success sets cfg's
 * hsv_front, hsv_back, hsv_ball and the measured patch distance. Returns TRACK_OK,
 * TRACK_ERR_MALFORMED or TRACK_ERR_NOTFOUND (reason in *why); *report gets a summary. */
int track_sample_colours(const cv::Mat &bgr, track_config_t *cfg, std::string *report,
                         std::string *why);

/* The same with the user saying where each is: at_px[0..2] are image pixels on the front patch,
 * the back patch and the ball (clicked, or read off the image); each takes the coloured blob
 * under its pixel, or the nearest within 12 px. The robot may face any way. NULL at_px: the
 * automatic search above. Also TRACK_ERR_ARG (a pixel outside the image). */
int track_sample_colours_at(const cv::Mat &bgr, track_config_t *cfg, const double (*at_px)[2],
                            std::string *report, std::string *why);

#endif
