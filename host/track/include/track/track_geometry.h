/* drl-track's field geometry: pixel <-> field point at a given height, for one config.
 *
 * Contract. Input: a track_config_t that passes track_config_check. Outputs: field points (x, y)
 * in metres in the field frame of sim/field.h, image points (u, v) in full-resolution pixels,
 * scales in pixels per metre. A pixel whose ray does not meet the plane gives non-finite
 * coordinates; a field point behind the camera gives false. No errors otherwise; no allocation
 * after construction. */
#ifndef TRACK_TRACK_GEOMETRY_H
#define TRACK_TRACK_GEOMETRY_H

#include <opencv2/core.hpp>

#include "sim/field.h"
#include "track/track_config.h"

/* Field geometry of a config: pixel <-> field point at a given height. With a camera model the
 * pixel is undistorted (cv::undistortPoints) and its ray meets the plane z = height; without,
 * the carpet homography gives the ray through the camera centre. */
class track_geometry_t {
public:
    explicit track_geometry_t(const track_config_t &cfg);
    /* The field point (x, y) at height z (m) seen at the image point (u, v). */
    field_point_t to_field(double u, double v, double z) const;
    /* The image point of the field point (x, y) at height z; false if behind the camera. */
    bool to_pixel(double x, double y, double z, double *u, double *v) const;
    /* Image pixels per metre at the field point (x, y) at height z, averaged over directions
     * (the square root of the local area scale); 0 if it does not project. */
    double px_per_m(double x, double y, double z) const;
    /* The camera centre in the field frame. */
    cv::Vec3d centre() const { return C_; }

private:
    bool lens_;
    cv::Matx33d K_;
    cv::Matx<double, 1, 5> D_;
    cv::Matx33d R_;    /* field -> camera */
    cv::Vec3d t_;
    cv::Matx33d H_;    /* carpet (x, y, 1) -> pixel (no camera model) */
    cv::Matx33d Hinv_; /* pixel -> carpet */
    cv::Vec3d C_;
};

#endif
