/* drl-track's field geometry: pixel <-> field point at a height, through OpenCV's lens model
 * or the older carpet homography (see track_geometry_t in track/track_geometry.h). */
#include "track/track_geometry.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

track_geometry_t::track_geometry_t(const track_config_t &cfg) : lens_(cfg.has_camera != 0)
{
    if (lens_) {
        const track_camera_t &k = cfg.camera;
        K_ = cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
        for (int i = 0; i < 5; i++)
            D_(0, i) = k.dist[i];
        cv::Rodrigues(cv::Vec3d(k.rvec[0], k.rvec[1], k.rvec[2]), R_);
        t_ = cv::Vec3d(k.tvec[0], k.tvec[1], k.tvec[2]);
        C_ = -(R_.t() * t_);
        return;
    }
    cv::Point2f src[4], dst[4];
    for (int i = 0; i < 4; i++) {
        src[i] = cv::Point2f((float)TRACK_CORNERS_M[i][0], (float)TRACK_CORNERS_M[i][1]);
        dst[i] = cv::Point2f((float)cfg.corners_px[i][0], (float)cfg.corners_px[i][1]);
    }
    H_ = cv::Matx33d(cv::getPerspectiveTransform(src, dst));
    Hinv_ = H_.inv();
    C_ = cv::Vec3d(cfg.camera_xyz[0], cfg.camera_xyz[1], cfg.camera_xyz[2]);
}

field_point_t track_geometry_t::to_field(double u, double v, double z) const
{
    if (lens_) {
        /* Undistort to normalised coordinates, turn the ray into the field frame, and meet the
         * plane at height z. */
        cv::Matx<double, 1, 2> in(u, v), out;
        cv::Mat src(1, 1, CV_64FC2, in.val), dst(1, 1, CV_64FC2, out.val);
        cv::undistortPoints(src, dst, K_, D_, cv::noArray(), cv::noArray(),
                            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20,
                                             1e-12));
        cv::Vec3d d = R_.t() * cv::Vec3d(out.val[0], out.val[1], 1.0);
        if (std::fabs(d[2]) < 1e-12)
            return field_point_t{NAN, NAN};
        double s = (z - C_[2]) / d[2];
        return field_point_t{C_[0] + s * d[0], C_[1] + s * d[1]};
    }
    cv::Vec3d g = Hinv_ * cv::Vec3d(u, v, 1.0);
    double gx = g[0] / g[2], gy = g[1] / g[2];
    /* The ray through the pixel meets the carpet at g; the object at height z is on that ray,
     * (C_z - z) / C_z of the way from the camera centre to g. */
    double k = (C_[2] - z) / C_[2];
    return field_point_t{C_[0] + (gx - C_[0]) * k, C_[1] + (gy - C_[1]) * k};
}

bool track_geometry_t::to_pixel(double x, double y, double z, double *u, double *v) const
{
    if (lens_) {
        cv::Vec3d q = R_ * cv::Vec3d(x, y, z) + t_;
        if (q[2] <= 1e-9)
            return false;
        /* OpenCV's forward model (as cv::projectPoints). */
        const double a = q[0] / q[2], b = q[1] / q[2], r2 = a * a + b * b;
        const double k1 = D_(0, 0), k2 = D_(0, 1), p1 = D_(0, 2), p2 = D_(0, 3), k3 = D_(0, 4);
        const double rad = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
        const double xd = a * rad + 2 * p1 * a * b + p2 * (r2 + 2 * a * a);
        const double yd = b * rad + p1 * (r2 + 2 * b * b) + 2 * p2 * a * b;
        *u = K_(0, 0) * xd + K_(0, 2);
        *v = K_(1, 1) * yd + K_(1, 2);
        return true;
    }
    if (z >= C_[2])
        return false;
    /* Inverse of to_field: the carpet point on the ray from C through (x, y, z). */
    double k = C_[2] / (C_[2] - z);
    cv::Vec3d p = H_ * cv::Vec3d(C_[0] + (x - C_[0]) * k, C_[1] + (y - C_[1]) * k, 1.0);
    if (p[2] <= 0)
        return false;
    *u = p[0] / p[2];
    *v = p[1] / p[2];
    return true;
}

double track_geometry_t::px_per_m(double x, double y, double z) const
{
    double u0, v0, u1, v1, u2, v2;
    const double d = 0.01;
    if (!std::isfinite(x) || !to_pixel(x, y, z, &u0, &v0) || !to_pixel(x + d, y, z, &u1, &v1) ||
        !to_pixel(x, y + d, z, &u2, &v2))
        return 0;
    return std::sqrt(std::fabs((u1 - u0) * (v2 - v0) - (v1 - v0) * (u2 - u0))) / d;
}
