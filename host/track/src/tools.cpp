/* Calibration helpers around the tracker: intrinsics from chessboard frames and the --check
 * picture (see track/track_calibrate.h). */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "track/track_calibrate.h"
#include "track/track_geometry.h"

int track_calibrate_intrinsics(const std::vector<cv::Mat> &frames, int cols, int rows,
                               double square_m, track_camera_t *cam, double *rms_px, int *used,
                               std::string *why)
{
    if (cols < 3 || rows < 3 || !(square_m > 0) || frames.empty()) {
        if (why)
            *why = "chessboard calibration needs frames and a board of at least 3 x 3 inner corners";
        return TRACK_ERR_ARG;
    }
    const cv::Size pattern(cols, rows), size = frames[0].size();
    std::vector<cv::Point3f> board;
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++)
            board.emplace_back((float)(c * square_m), (float)(r * square_m), 0.f);
    std::vector<std::vector<cv::Point3f>> obj;
    std::vector<std::vector<cv::Point2f>> img;
    cv::Mat grey;
    for (const cv::Mat &f : frames) {
        if (f.size() != size || f.empty())
            continue;
        if (f.channels() == 3)
            cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
        else
            grey = f;
        std::vector<cv::Point2f> corners;
        if (!cv::findChessboardCorners(grey, pattern, corners,
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
            continue;
        cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 40, 0.01));
        obj.push_back(board);
        img.push_back(corners);
    }
    if (used)
        *used = (int)img.size();
    if (img.size() < 3) {
        if (why)
            *why = "the chessboard (" + std::to_string(cols) + " x " + std::to_string(rows) +
                   " inner corners) was found in " + std::to_string(img.size()) + " of " +
                   std::to_string(frames.size()) +
                   " frames; at least 3 are needed (check --chessboard COLSxROWS: inner corners, "
                   "not squares; show the whole board, tilted in different ways)";
        return TRACK_ERR_NOTFOUND;
    }
    cv::Mat K, D;
    std::vector<cv::Mat> rv, tv;
    double rms = cv::calibrateCamera(obj, img, size, K, D, rv, tv, 0);
    cam->fx = K.at<double>(0, 0);
    cam->fy = K.at<double>(1, 1);
    cam->cx = K.at<double>(0, 2);
    cam->cy = K.at<double>(1, 2);
    for (int i = 0; i < 5; i++)
        cam->dist[i] = i < (int)D.total() ? D.at<double>(i) : 0.0;
    if (rms_px)
        *rms_px = rms;
    return TRACK_OK;
}

void track_draw_check(const cv::Mat &bgr, const track_config_t &cfg,
                      const std::vector<cv::Point2f> &samples, const std::vector<double> &res_mm,
                      const track_result_t &r, cv::Mat *out)
{
    bgr.copyTo(*out);
    track_geometry_t g(cfg);
    auto polyline = [&](const std::vector<cv::Point2d> &field, double z, cv::Scalar col) {
        std::vector<cv::Point> px;
        for (const cv::Point2d &p : field) {
            double u, v;
            if (g.to_pixel(p.x, p.y, z, &u, &v))
                px.emplace_back((int)std::lround(u * 16), (int)std::lround(v * 16));
        }
        if (px.size() > 1)
            cv::polylines(*out, px, false, col, 1, cv::LINE_AA, 4);
    };
    const double L = FIELD_LENGTH / 2, W = FIELD_WIDTH / 2;
    const cv::Scalar magenta(255, 0, 255);
    for (int k = 0; k < 4; k++) {
        std::vector<cv::Point2d> line;
        const double *a = TRACK_CORNERS_M[k], *b = TRACK_CORNERS_M[(k + 1) % 4];
        for (int i = 0; i <= 60; i++)
            line.emplace_back(a[0] + (b[0] - a[0]) * i / 60.0, a[1] + (b[1] - a[1]) * i / 60.0);
        polyline(line, 0, magenta);
    }
    std::vector<cv::Point2d> centre, circle;
    for (int i = 0; i <= 40; i++)
        centre.emplace_back(0.0, -W + 2 * W * i / 40.0);
    polyline(centre, 0, magenta);
    for (int i = 0; i <= 72; i++)
        circle.emplace_back(0.15 * std::cos(2 * M_PI * i / 72), 0.15 * std::sin(2 * M_PI * i / 72));
    polyline(circle, 0, magenta);
    (void)L;
    for (size_t i = 0; i < samples.size(); i++) {
        const double e = i < res_mm.size() ? res_mm[i] : 0;
        cv::Scalar col = e < 1 ? cv::Scalar(0, 255, 0) : e < 3 ? cv::Scalar(0, 255, 255)
                                                              : cv::Scalar(0, 0, 255);
        cv::circle(*out, cv::Point((int)std::lround(samples[i].x * 16), (int)std::lround(samples[i].y * 16)),
                   16, col, 1, cv::LINE_AA, 4);
    }
    char buf[160];
    if (r.front_area_px > 0) {
        cv::circle(*out, cv::Point((int)r.front_px[0], (int)r.front_px[1]), 6, cv::Scalar(0, 0, 255), 1);
        cv::circle(*out, cv::Point((int)r.back_px[0], (int)r.back_px[1]), 6, cv::Scalar(255, 0, 0), 1);
    }
    if (r.robot_seen) {
        double u0, v0, u1, v1;
        const double z = cfg.robot_top_height_m;
        if (g.to_pixel(r.robot.x, r.robot.y, z, &u0, &v0) &&
            g.to_pixel(r.robot.x + 0.08 * std::cos(r.robot.theta),
                       r.robot.y + 0.08 * std::sin(r.robot.theta), z, &u1, &v1))
            cv::arrowedLine(*out, cv::Point((int)u0, (int)v0), cv::Point((int)u1, (int)v1),
                            cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
        std::snprintf(buf, sizeof buf, "robot (%.3f, %.3f) m %.1f deg", r.robot.x, r.robot.y,
                      r.robot.theta * 180 / M_PI);
        cv::putText(*out, buf, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
    if (r.ball_seen) {
        cv::circle(*out, cv::Point((int)r.ball_px[0], (int)r.ball_px[1]), 8, cv::Scalar(0, 255, 255), 1);
        std::snprintf(buf, sizeof buf, "ball (%.3f, %.3f) m", r.ball.x, r.ball.y);
        cv::putText(*out, buf, cv::Point(8, 36), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
}
