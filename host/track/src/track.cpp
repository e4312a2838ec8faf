/* drl-track's algorithm: config, field geometry and the per-frame tracker (see track/track.h). */
#include "track/track.h"

#include <sys/stat.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fstream>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

const double TRACK_CORNERS_M[4][2] = {
    {-FIELD_LENGTH / 2, -FIELD_WIDTH / 2},
    {FIELD_LENGTH / 2, -FIELD_WIDTH / 2},
    {FIELD_LENGTH / 2, FIELD_WIDTH / 2},
    {-FIELD_LENGTH / 2, FIELD_WIDTH / 2},
};

const char *track_status_str(int status)
{
    switch (status) {
    case TRACK_OK: return "ok";
    case TRACK_ERR_ARG: return "bad argument";
    case TRACK_ERR_IO: return "I/O error";
    case TRACK_ERR_FORMAT: return "bad config";
    case TRACK_ERR_MALFORMED: return "malformed image";
    case TRACK_ERR_NOTFOUND: return "field not found";
    default: return "unknown status";
    }
}

track_config_t track_default_config()
{
    track_config_t c;
    std::memset(&c, 0, sizeof c);
    c.width = 640;
    c.height = 480;
    /* camera_default_config()'s corners and centre, rounded (config/track-sim.yml is exact). */
    const double corners[4][2] = {{20.96, 419.23}, {549.14, 424.42}, {553.09, 78.08}, {29.65, 65.02}};
    std::memcpy(c.corners_px, corners, sizeof corners);
    c.camera_xyz[0] = 0.02;
    c.camera_xyz[1] = -0.015;
    c.camera_xyz[2] = 2.0;
    c.robot_top_height_m = 0.075;
    c.ball_height_m = 0.02135;
    c.patch_distance_m = 0.038;
    c.patch_distance_tol = 0.4;
    c.robot_centre_offset_m = 0.0;
    c.robot_size_m = 0.075;
    c.patch_size_m[0] = 0.028;
    c.patch_size_m[1] = 0.06;
    c.area_tol[0] = 0.3;
    c.area_tol[1] = 3.0;
    c.ball = track_hsv_t{0, 22, 120, 255, 80, 255};
    c.front = track_hsv_t{138, 172, 100, 255, 80, 255};
    c.back = track_hsv_t{98, 124, 120, 255, 70, 255};
    c.min_patch_area_px = 25;
    c.min_ball_area_px = 25;
    c.max_blob_area_px = 4000;
    c.morph_px = 3;
    c.coarse_step = 2;
    return c;
}

namespace {

bool fail(std::string *why, const std::string &msg)
{
    if (why)
        *why = msg;
    return false;
}

bool hsv_ok(const track_hsv_t &h)
{
    return h.h_lo >= 0 && h.h_lo <= 179 && h.h_hi >= 0 && h.h_hi <= 179 && h.s_lo >= 0 &&
           h.s_lo <= h.s_hi && h.s_hi <= 255 && h.v_lo >= 0 && h.v_lo <= h.v_hi && h.v_hi <= 255;
}

bool hsv_in(const track_hsv_t &r, int h, int s, int v)
{
    bool hue = r.h_lo <= r.h_hi ? (h >= r.h_lo && h <= r.h_hi) : (h >= r.h_lo || h <= r.h_hi);
    return hue && s >= r.s_lo && s <= r.s_hi && v >= r.v_lo && v <= r.v_hi;
}

bool check(const track_config_t &c, std::string *why)
{
    if (c.width < 16 || c.width > 8192 || c.height < 16 || c.height > 8192)
        return fail(why, "image_width/image_height must be 16..8192");
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 2; k++)
            if (!std::isfinite(c.corners_px[i][k]))
                return fail(why, "field_corners_px must be finite");
    /* The corner quadrilateral must be convex and not degenerate: all turns the same way. */
    double sign = 0;
    for (int i = 0; i < 4; i++) {
        const double *a = c.corners_px[i], *b = c.corners_px[(i + 1) % 4],
                     *d = c.corners_px[(i + 2) % 4];
        double cr = (b[0] - a[0]) * (d[1] - b[1]) - (b[1] - a[1]) * (d[0] - b[0]);
        if (std::fabs(cr) < 1.0 || (sign != 0 && (cr > 0) != (sign > 0)))
            return fail(why, "field_corners_px is not a convex quadrilateral (order: see README)");
        sign = cr;
    }
    if (!(c.camera_xyz[2] > c.robot_top_height_m + 0.05) || !std::isfinite(c.camera_xyz[0]) ||
        !std::isfinite(c.camera_xyz[1]))
        return fail(why, "camera_position_m: z must be above the robot's top");
    if (!(c.robot_top_height_m >= 0) || !(c.ball_height_m >= 0))
        return fail(why, "object heights must be >= 0");
    if (!(c.patch_distance_m > 0) || !(c.patch_distance_tol > 0 && c.patch_distance_tol < 1))
        return fail(why, "patch_distance_m > 0 and 0 < patch_distance_tol < 1");
    if (!std::isfinite(c.robot_centre_offset_m))
        return fail(why, "robot_centre_offset_m must be finite");
    if (!(c.robot_size_m >= 0 && c.robot_size_m < 1))
        return fail(why, "robot_size_m must be 0..1");
    if (!(c.patch_size_m[0] > 0 && c.patch_size_m[0] < 1 && c.patch_size_m[1] > 0 &&
          c.patch_size_m[1] < 1))
        return fail(why, "patch_size_m: [length, width], each 0..1 m");
    if (!(c.area_tol[0] >= 0 && c.area_tol[0] < 1 && c.area_tol[1] > 1 && c.area_tol[1] <= 100))
        return fail(why, "area_tol: [low, high] with 0 <= low < 1 < high <= 100");
    if (!hsv_ok(c.ball) || !hsv_ok(c.front) || !hsv_ok(c.back))
        return fail(why, "HSV ranges: H 0..179, S and V 0..255, lo <= hi for S and V");
    if (c.min_patch_area_px < 1 || c.min_ball_area_px < 1 ||
        c.max_blob_area_px < std::max(c.min_patch_area_px, c.min_ball_area_px))
        return fail(why, "areas: 1 <= min areas <= max_blob_area_px");
    if (c.morph_px < 0 || c.morph_px > 15 || (c.morph_px > 1 && c.morph_px % 2 == 0))
        return fail(why, "morph_px must be 0, 1 or odd up to 15 (an even kernel has no centre "
                         "pixel and shifts every centroid)");
    if (c.coarse_step < 1 || c.coarse_step > 4)
        return fail(why, "coarse_step must be 1..4");
    if (c.has_camera) {
        const track_camera_t &k = c.camera;
        if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.cx) || !std::isfinite(k.cy) ||
            k.fx > 1e6 || k.fy > 1e6)
            return fail(why, "camera_matrix: fx, fy must be > 0, cx, cy finite");
        for (int i = 0; i < 5; i++)
            if (!(std::fabs(k.dist[i]) < 100))
                return fail(why, "distortion_coefficients must be finite, |k| < 100");
        for (int i = 0; i < 3; i++)
            if (!std::isfinite(k.rvec[i]) || !std::isfinite(k.tvec[i]))
                return fail(why, "camera_rvec, camera_tvec must be finite");
    }
    return true;
}

}  // namespace

int track_config_check(const track_config_t *cfg, std::string *why)
{
    if (!cfg)
        return TRACK_ERR_ARG;
    return check(*cfg, why) ? TRACK_OK : TRACK_ERR_FORMAT;
}

/* ---- config files ---------------------------------------------------------------------- */

namespace {

bool read_vec(const cv::FileNode &n, size_t count, double *out)
{
    if (!n.isSeq() || n.size() != count)
        return false;
    for (size_t i = 0; i < count; i++) {
        cv::FileNode e = n[(int)i];
        if (!e.isReal() && !e.isInt())
            return false;
        out[i] = (double)e;
    }
    return true;
}

bool read_pair(const cv::FileStorage &fs, const char *key, double out[2], std::string *err)
{
    cv::FileNode n = fs[key];
    if (n.empty())
        return true;
    if (!read_vec(n, 2, out)) {
        *err = std::string(key) + ": want [a, b]";
        return false;
    }
    return true;
}

bool read_hsv(const cv::FileStorage &fs, const char *key, track_hsv_t *h, std::string *err)
{
    cv::FileNode n = fs[key];
    if (n.empty())
        return true;
    double v[6];
    if (!read_vec(n, 6, v)) {
        *err = std::string(key) + ": want [h_lo, h_hi, s_lo, s_hi, v_lo, v_hi]";
        return false;
    }
    *h = track_hsv_t{(int)v[0], (int)v[1], (int)v[2], (int)v[3], (int)v[4], (int)v[5]};
    return true;
}

template <typename T> bool read_num(const cv::FileStorage &fs, const char *key, T *out,
                                    std::string *err)
{
    cv::FileNode n = fs[key];
    if (n.empty())
        return true;
    if (!n.isReal() && !n.isInt()) {
        *err = std::string(key) + ": want a number";
        return false;
    }
    *out = (T)(double)n;
    return true;
}


/* A matrix as OpenCV writes it (opencv-matrix) or as ROS writes it ({rows, cols, data}). */
bool read_matrix(const cv::FileNode &n, std::vector<double> *out, int *rows, int *cols)
{
    out->clear();
    if (n.empty())
        return false;
    if (n.isMap() && !n["data"].empty() && n["dt"].empty()) {
        cv::FileNode d = n["data"];
        if (!d.isSeq())
            return false;
        for (size_t i = 0; i < d.size(); i++) {
            if (!d[(int)i].isReal() && !d[(int)i].isInt())
                return false;
            out->push_back((double)d[(int)i]);
        }
        *rows = n["rows"].empty() ? 1 : (int)n["rows"];
        *cols = n["cols"].empty() ? (int)out->size() : (int)n["cols"];
        return (size_t)(*rows * *cols) == out->size();
    }
    if (n.isSeq()) {
        for (size_t i = 0; i < n.size(); i++) {
            if (!n[(int)i].isReal() && !n[(int)i].isInt())
                return false;
            out->push_back((double)n[(int)i]);
        }
        *rows = 1;
        *cols = (int)out->size();
        return true;
    }
    cv::Mat m;
    n >> m;
    if (m.empty())
        return false;
    m.convertTo(m, CV_64F);
    *rows = m.rows;
    *cols = m.cols;
    for (int r = 0; r < m.rows; r++)
        for (int k = 0; k < m.cols; k++)
            out->push_back(m.at<double>(r, k));
    return true;
}

bool read_camera_model(const cv::FileStorage &fs, track_camera_t *cam, std::string *err)
{
    std::vector<double> K, D;
    int r, c;
    if (!read_matrix(fs["camera_matrix"], &K, &r, &c) || K.size() != 9) {
        *err = "camera_matrix: want a 3 x 3 matrix";
        return false;
    }
    if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1) {
        *err = "camera_matrix: want [fx 0 cx; 0 fy cy; 0 0 1] (no skew)";
        return false;
    }
    std::string model;
    if (!fs["distortion_model"].empty()) {
        fs["distortion_model"] >> model;
        if (model != "plumb_bob" && model != "rational_polynomial") {
            *err = "distortion_model: '" + model + "' is not supported (plumb_bob)";
            return false;
        }
    }
    if (fs["distortion_coefficients"].empty()) {
        D.assign(5, 0.0);
    } else if (!read_matrix(fs["distortion_coefficients"], &D, &r, &c) ||
               (D.size() != 4 && D.size() < 5)) {
        *err = "distortion_coefficients: want 4, 5 or more numbers (k1, k2, p1, p2[, k3 ...])";
        return false;
    }
    for (size_t i = 5; i < D.size(); i++)
        if (D[i] != 0) {
            *err = "distortion_coefficients: only k1, k2, p1, p2, k3 are supported; coefficient " +
                   std::to_string(i + 1) + " is not 0";
            return false;
        }
    cam->fx = K[0];
    cam->cx = K[2];
    cam->fy = K[4];
    cam->cy = K[5];
    for (int i = 0; i < 5; i++)
        cam->dist[i] = i < (int)D.size() ? D[(size_t)i] : 0.0;
    if (!(cam->fx > 0) || !(cam->fy > 0)) {
        *err = "camera_matrix: fx and fy must be > 0";
        return false;
    }
    return true;
}

/* FileStorage refuses YAML without its "%YAML:1.0" line, which ROS files lack: add it. */
bool open_yaml(const char *path, cv::FileStorage *fs, std::string *err)
{
    std::ifstream f(path);
    if (!f) {
        *err = std::string(path) + ": " + std::strerror(errno);
        return false;
    }
    std::stringstream ss;
    ss << f.rdbuf();
    std::string text = ss.str();
    if (text.compare(0, 5, "%YAML") != 0)
        text = "%YAML:1.0\n---\n" + text;
    try {
        fs->open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception &e) {
        *err = std::string(path) + ": not valid YAML: " + e.msg;
        return false;
    }
    if (!fs->isOpened()) {
        *err = std::string(path) + ": not valid YAML";
        return false;
    }
    return true;
}

}  // namespace

int track_config_load(const char *path, track_config_t *cfg, std::string *why)
{
    std::string err;
    struct stat st;
    if (!path || !cfg)
        return TRACK_ERR_ARG;
    if (stat(path, &st) != 0) {
        if (why)
            *why = std::string(path) + ": " + std::strerror(errno);
        return TRACK_ERR_IO;
    }
    track_config_t c = *cfg;
    try {
        cv::FileStorage fs;
        if (!open_yaml(path, &fs, &err)) {
            if (why)
                *why = err;
            return TRACK_ERR_FORMAT;
        }
        double corners[8], cam[3];
        const bool model = !fs["camera_matrix"].empty();
        if (fs["image_width"].empty() || fs["image_height"].empty()) {
            err = "needs image_width and image_height (run drl-track --calibrate)";
        } else if (model) {
            c.width = (int)fs["image_width"];
            c.height = (int)fs["image_height"];
            if (!read_camera_model(fs, &c.camera, &err)) {
                /* err says which key */
            } else if (!read_vec(fs["camera_rvec"], 3, c.camera.rvec) ||
                       !read_vec(fs["camera_tvec"], 3, c.camera.tvec)) {
                err = "a config with camera_matrix needs camera_rvec and camera_tvec [3 numbers "
                      "each] (the camera's pose; run drl-track --calibrate)";
            } else {
                c.has_camera = 1;
                track_config_derive(&c);
            }
        } else if (!read_vec(fs["field_corners_px"], 8, corners) ||
                   !read_vec(fs["camera_position_m"], 3, cam)) {
            err = "needs image_width, image_height and either camera_matrix, "
                  "distortion_coefficients, camera_rvec, camera_tvec or field_corners_px [8 "
                  "numbers] and camera_position_m [x, y, z] (run drl-track --calibrate)";
        } else {
            c.width = (int)fs["image_width"];
            c.height = (int)fs["image_height"];
            c.has_camera = 0;
            for (int i = 0; i < 4; i++) {
                c.corners_px[i][0] = corners[2 * i];
                c.corners_px[i][1] = corners[2 * i + 1];
            }
            std::memcpy(c.camera_xyz, cam, sizeof cam);
        }
        if (err.empty()) {
            bool ok = read_num(fs, "robot_top_height_m", &c.robot_top_height_m, &err) &&
                      read_num(fs, "ball_height_m", &c.ball_height_m, &err) &&
                      read_num(fs, "patch_distance_m", &c.patch_distance_m, &err) &&
                      read_num(fs, "patch_distance_tol", &c.patch_distance_tol, &err) &&
                      read_num(fs, "robot_centre_offset_m", &c.robot_centre_offset_m, &err) &&
                      read_num(fs, "robot_size_m", &c.robot_size_m, &err) &&
                      read_pair(fs, "patch_size_m", c.patch_size_m, &err) &&
                      read_pair(fs, "area_tol", c.area_tol, &err) &&
                      read_hsv(fs, "hsv_ball", &c.ball, &err) &&
                      read_hsv(fs, "hsv_front", &c.front, &err) &&
                      read_hsv(fs, "hsv_back", &c.back, &err) &&
                      read_num(fs, "min_patch_area_px", &c.min_patch_area_px, &err) &&
                      read_num(fs, "min_ball_area_px", &c.min_ball_area_px, &err) &&
                      read_num(fs, "max_blob_area_px", &c.max_blob_area_px, &err) &&
                      read_num(fs, "morph_px", &c.morph_px, &err) &&
                      read_num(fs, "coarse_step", &c.coarse_step, &err);
            if (ok)
                check(c, &err);
        }
    } catch (const cv::Exception &e) {
        err = std::string("not valid YAML: ") + e.msg;
    }
    if (!err.empty()) {
        if (why)
            *why = std::string(path) + ": " + err;
        return TRACK_ERR_FORMAT;
    }
    *cfg = c;
    return TRACK_OK;
}

int track_config_save(const char *path, const track_config_t *cfg, std::string *why)
{
    if (!path || !cfg)
        return TRACK_ERR_ARG;
    try {
        cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
        if (!fs.isOpened()) {
            if (why)
                *why = std::string(path) + ": cannot open for writing";
            return TRACK_ERR_IO;
        }
        auto vec = [&](const char *key, const double *v, int n) {
            fs << key << "[:";
            for (int i = 0; i < n; i++)
                fs << v[i];
            fs << "]";
        };
        auto hsv = [&](const char *key, const track_hsv_t &h) {
            fs << key << "[:" << h.h_lo << h.h_hi << h.s_lo << h.s_hi << h.v_lo << h.v_hi << "]";
        };
        fs.writeComment("drl-track config: calibration and colour thresholds (config/README.md)");
        fs.writeComment("Field frame of sim/field.h; metres. Corners: (-L/2,-W/2) (+L/2,-W/2) "
                        "(+L/2,+W/2) (-L/2,+W/2) as u0 v0 u1 v1 ...");
        fs << "image_width" << cfg->width << "image_height" << cfg->height;
        if (cfg->has_camera) {
            const track_camera_t &k = cfg->camera;
            fs.writeComment("Camera model (OpenCV): intrinsics, distortion k1 k2 p1 p2 k3, and "
                            "pose: a field point X is at R(camera_rvec) X + camera_tvec");
            fs << "camera_matrix" << cv::Mat(cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1));
            fs << "distortion_coefficients" << cv::Mat(1, 5, CV_64F, (void *)k.dist).clone();
            vec("camera_rvec", k.rvec, 3);
            vec("camera_tvec", k.tvec, 3);
            fs.writeComment("Derived from the camera model (for reading; ignored on load):");
        }
        double corners[8];
        for (int i = 0; i < 4; i++) {
            corners[2 * i] = cfg->corners_px[i][0];
            corners[2 * i + 1] = cfg->corners_px[i][1];
        }
        vec("field_corners_px", corners, 8);
        vec("camera_position_m", cfg->camera_xyz, 3);
        fs << "robot_top_height_m" << cfg->robot_top_height_m;
        fs << "ball_height_m" << cfg->ball_height_m;
        fs << "patch_distance_m" << cfg->patch_distance_m;
        fs << "patch_distance_tol" << cfg->patch_distance_tol;
        fs << "robot_centre_offset_m" << cfg->robot_centre_offset_m;
        fs << "robot_size_m" << cfg->robot_size_m;
        vec("patch_size_m", cfg->patch_size_m, 2);
        vec("area_tol", cfg->area_tol, 2);
        fs.writeComment("OpenCV HSV: H 0..179, S, V 0..255; [h_lo, h_hi, s_lo, s_hi, v_lo, v_hi]");
        hsv("hsv_ball", cfg->ball);
        hsv("hsv_front", cfg->front);
        hsv("hsv_back", cfg->back);
        fs << "min_patch_area_px" << cfg->min_patch_area_px;
        fs << "min_ball_area_px" << cfg->min_ball_area_px;
        fs << "max_blob_area_px" << cfg->max_blob_area_px;
        fs << "morph_px" << cfg->morph_px;
        fs << "coarse_step" << cfg->coarse_step;
        fs.release();
    } catch (const cv::Exception &e) {
        if (why)
            *why = std::string(path) + ": " + e.msg;
        return TRACK_ERR_IO;
    }
    return TRACK_OK;
}

/* ---- camera model ---------------------------------------------------------------------- */

void track_config_derive(track_config_t *cfg)
{
    track_geometry_t g(*cfg);
    for (int i = 0; i < 4; i++)
        g.to_pixel(TRACK_CORNERS_M[i][0], TRACK_CORNERS_M[i][1], 0.0, &cfg->corners_px[i][0],
                   &cfg->corners_px[i][1]);
    cv::Vec3d C = g.centre();
    for (int i = 0; i < 3; i++)
        cfg->camera_xyz[i] = C[i];
}

int track_intrinsics_load(const char *path, track_camera_t *cam, int *width, int *height,
                          std::string *why)
{
    std::string err;
    struct stat st;
    if (!path || !cam)
        return TRACK_ERR_ARG;
    if (stat(path, &st) != 0) {
        if (why)
            *why = std::string(path) + ": " + std::strerror(errno);
        return TRACK_ERR_IO;
    }
    try {
        cv::FileStorage fs;
        if (!open_yaml(path, &fs, &err)) {
            if (why)
                *why = err;
            return TRACK_ERR_FORMAT;
        }
        track_camera_t c = *cam;
        if (!read_camera_model(fs, &c, &err)) {
            if (why)
                *why = std::string(path) + ": " + err;
            return TRACK_ERR_FORMAT;
        }
        int w = fs["image_width"].empty() ? 0 : (int)fs["image_width"];
        int h = fs["image_height"].empty() ? 0 : (int)fs["image_height"];
        if (w < 16 || h < 16 || w > 8192 || h > 8192) {
            if (why)
                *why = std::string(path) + ": needs image_width and image_height (16..8192)";
            return TRACK_ERR_FORMAT;
        }
        *cam = c;
        if (width)
            *width = w;
        if (height)
            *height = h;
    } catch (const cv::Exception &e) {
        if (why)
            *why = std::string(path) + ": " + e.msg;
        return TRACK_ERR_FORMAT;
    }
    return TRACK_OK;
}

int track_intrinsics_save(const char *path, const track_camera_t &k, int width, int height,
                          double rms_px, std::string *why)
{
    try {
        cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
        if (!fs.isOpened()) {
            if (why)
                *why = std::string(path) + ": cannot open for writing";
            return TRACK_ERR_IO;
        }
        fs.writeComment("Camera intrinsics (OpenCV calibration form), from drl-track "
                        "--calibrate-intrinsics");
        fs << "image_width" << width << "image_height" << height;
        fs << "camera_matrix" << cv::Mat(cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1));
        fs << "distortion_coefficients" << cv::Mat(1, 5, CV_64F, (void *)k.dist).clone();
        fs << "avg_reprojection_error" << rms_px;
        fs.release();
    } catch (const cv::Exception &e) {
        if (why)
            *why = std::string(path) + ": " + e.msg;
        return TRACK_ERR_IO;
    }
    return TRACK_OK;
}

/* ---- geometry -------------------------------------------------------------------------- */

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

/* ---- tracker --------------------------------------------------------------------------- */

namespace {

constexpr int LUT_BITS = 6;
constexpr int LUT_SHIFT = 8 - LUT_BITS;

inline int lut_index(const uint8_t *p)
{
    return ((p[0] >> LUT_SHIFT) << (2 * LUT_BITS)) | ((p[1] >> LUT_SHIFT) << LUT_BITS) |
           (p[2] >> LUT_SHIFT);
}

/* Colour likelihood in an HSV box: 1 well inside, falling linearly to a small value at the
 * box's edges (within 6 hue units, 30 S or V levels of a bound that is not the scale's end). */
double soft_weight(const track_hsv_t &r, int h, int s, int v)
{
    auto ramp = [](double d, double w) { return std::clamp((d + 1) / w, 0.05, 1.0); };
    double dh;
    if (r.h_lo <= r.h_hi)
        dh = std::min(h - r.h_lo, r.h_hi - h);
    else
        dh = h >= r.h_lo ? std::min(h - r.h_lo, 180 - h + r.h_hi) : std::min(h + 180 - r.h_lo, r.h_hi - h);
    double w = ramp(dh, 6);
    if (r.s_lo > 0)
        w = std::min(w, ramp(s - r.s_lo, 30));
    if (r.s_hi < 255)
        w = std::min(w, ramp(r.s_hi - s, 30));
    if (r.v_lo > 0)
        w = std::min(w, ramp(v - r.v_lo, 30));
    if (r.v_hi < 255)
        w = std::min(w, ramp(r.v_hi - v, 30));
    return w;
}

}  // namespace

track_tracker_t::track_tracker_t(const track_config_t &cfg) : cfg_(cfg), geo_(cfg)
{
    std::string why;
    assert(check(cfg, &why));
    /* The colour table: every 6-bit-per-channel BGR cell, classified at its centre by the
     * same HSV conversion OpenCV uses, so thresholds mean what they mean in cvtColor. */
    const int n = 1 << (3 * LUT_BITS);
    cv::Mat cells(1, n, CV_8UC3), hsv;
    for (int i = 0; i < n; i++) {
        cv::Vec3b &c = cells.at<cv::Vec3b>(0, i);
        const int half = 1 << (LUT_SHIFT - 1);
        c[0] = (uint8_t)(((i >> (2 * LUT_BITS)) << LUT_SHIFT) + half);
        c[1] = (uint8_t)((((i >> LUT_BITS) & ((1 << LUT_BITS) - 1)) << LUT_SHIFT) + half);
        c[2] = (uint8_t)(((i & ((1 << LUT_BITS) - 1)) << LUT_SHIFT) + half);
    }
    cv::cvtColor(cells, hsv, cv::COLOR_BGR2HSV);
    lut_.assign(n, 0);
    const track_hsv_t *ranges[3] = {&cfg_.ball, &cfg_.front, &cfg_.back};
    for (auto &w : wlut_)
        w.assign(n, 0);
    for (int i = 0; i < n; i++) {
        const cv::Vec3b &h = hsv.at<cv::Vec3b>(0, i);
        for (int k = 0; k < 3; k++)
            if (hsv_in(*ranges[k], h[0], h[1], h[2])) {
                lut_[i] |= (uint8_t)(1 << k);
                wlut_[k][i] = (uint8_t)std::lround(255 * soft_weight(*ranges[k], h[0], h[1], h[2]));
            }
    }
    const int s = cfg_.coarse_step;
    for (auto &m : coarse_)
        m.create((cfg_.height + s - 1) / s, (cfg_.width + s - 1) / s, CV_8U);
    if (cfg_.morph_px > 1)
        kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(cfg_.morph_px, cfg_.morph_px));
    for (auto &c : cand_)
        c.reserve(64);
}

void track_tracker_t::coarse(const cv::Mat &bgr)
{
    const int s = cfg_.coarse_step;
    const uint8_t *lut = lut_.data();
    for (int r = 0; r < coarse_[0].rows; r++) {
        const uint8_t *src = bgr.ptr<uint8_t>(r * s);
        uint8_t *m0 = coarse_[0].ptr<uint8_t>(r), *m1 = coarse_[1].ptr<uint8_t>(r),
                *m2 = coarse_[2].ptr<uint8_t>(r);
        for (int c = 0; c < coarse_[0].cols; c++) {
            uint8_t bits = lut[lut_index(src + 3 * c * s)];
            m0[c] = (uint8_t)(-(bits & 1));
            m1[c] = (uint8_t)(-((bits >> 1) & 1));
            m2[c] = (uint8_t)(-((bits >> 2) & 1));
        }
    }
}

void track_tracker_t::candidates(int cls, std::vector<blob_t> *out, int min_area)
{
    const int s = cfg_.coarse_step;
    out->clear();
    cv::findContours(coarse_[cls], contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    for (const auto &ct : contours_) {
        cv::Moments m = cv::moments(ct);
        /* The polygon through boundary pixel centres misses half a pixel all round. */
        double area = (m.m00 + 0.5 * cv::arcLength(ct, true) + 1.0) * s * s;
        if (area < 0.5 * min_area || area > 2.0 * cfg_.max_blob_area_px)
            continue;
        cv::Rect br = cv::boundingRect(ct);
        /* A patch cut by the image's edge is partly out of view: its centroid is biased, and
         * a robot half out of view is not reported. (A ball there still is.) */
        if (cls != TRACK_CLASS_BALL && (br.x == 0 || br.y == 0 || br.x + br.width >= coarse_[cls].cols ||
            br.y + br.height >= coarse_[cls].rows))
            continue;
        blob_t b;
        if (m.m00 > 0) {
            b.u = m.m10 / m.m00 * s;
            b.v = m.m01 / m.m00 * s;
        } else {
            b.u = (br.x + 0.5 * (br.width - 1)) * s;
            b.v = (br.y + 0.5 * (br.height - 1)) * s;
        }
        b.area = area;
        const int pad = s + 2;
        b.box = cv::Rect(br.x * s - pad, br.y * s - pad, br.width * s + 2 * pad,
                         br.height * s + 2 * pad) &
                cv::Rect(0, 0, cfg_.width, cfg_.height);
        out->push_back(b);
    }
    std::sort(out->begin(), out->end(), [](const blob_t &a, const blob_t &b) {
        return a.area > b.area;
    });
    if (out->size() > 6)
        out->resize(6);
}

bool track_tracker_t::refine(const cv::Mat &bgr, int cls, const blob_t &b, double c[2],
                             double *area)
{
    if (b.box.width <= 0 || b.box.height <= 0)
        return false;
    const uint8_t *lut = lut_.data();
    roi_mask_.create(b.box.height, b.box.width, CV_8U);
    for (int r = 0; r < b.box.height; r++) {
        const uint8_t *src = bgr.ptr<uint8_t>(b.box.y + r) + 3 * b.box.x;
        uint8_t *dst = roi_mask_.ptr<uint8_t>(r);
        for (int k = 0; k < b.box.width; k++)
            dst[k] = (uint8_t)(-((lut[lut_index(src + 3 * k)] >> cls) & 1));
    }
    const cv::Mat *mask = &roi_mask_;
    if (cfg_.morph_px > 1) {
        cv::morphologyEx(roi_mask_, roi_open_, cv::MORPH_OPEN, kernel_, cv::Point(-1, -1), 1,
                         cv::BORDER_CONSTANT, cv::Scalar(0));
        mask = &roi_open_;
    }
    int n = cv::connectedComponentsWithStats(*mask, cc_labels_, cc_stats_, cc_centroids_, 8,
                                             CV_32S);
    int best = -1, best_area = 0;
    for (int i = 1; i < n; i++) {
        int a = cc_stats_.at<int>(i, cv::CC_STAT_AREA);
        if (a > best_area) {
            best_area = a;
            best = i;
        }
    }
    if (best < 0)
        return false;
    last_box_ = b.box;
    last_label_ = best;
    /* Soft centroid over the component grown by one pixel: each pixel weighted by its colour
     * likelihood, so partly covered edge pixels count in part. */
    const int x0 = std::max(0, cc_stats_.at<int>(best, cv::CC_STAT_LEFT) - 1),
              y0 = std::max(0, cc_stats_.at<int>(best, cv::CC_STAT_TOP) - 1),
              x1 = std::min(b.box.width - 1, cc_stats_.at<int>(best, cv::CC_STAT_LEFT) +
                                                 cc_stats_.at<int>(best, cv::CC_STAT_WIDTH)),
              y1 = std::min(b.box.height - 1, cc_stats_.at<int>(best, cv::CC_STAT_TOP) +
                                                  cc_stats_.at<int>(best, cv::CC_STAT_HEIGHT));
    const uint8_t *wl = wlut_[cls].data();
    double sw = 0, su = 0, sv = 0;
    for (int r = y0; r <= y1; r++) {
        const int *lab0 = cc_labels_.ptr<int>(r);
        const int *labm = cc_labels_.ptr<int>(std::max(0, r - 1));
        const int *labp = cc_labels_.ptr<int>(std::min(b.box.height - 1, r + 1));
        const uint8_t *src = bgr.ptr<uint8_t>(b.box.y + r) + 3 * b.box.x;
        for (int k = x0; k <= x1; k++) {
            const int km = std::max(0, k - 1), kp = std::min(b.box.width - 1, k + 1);
            if (lab0[k] != best && lab0[km] != best && lab0[kp] != best && labm[k] != best &&
                labp[k] != best)
                continue;
            const double w = wl[lut_index(src + 3 * k)];
            sw += w;
            su += w * k;
            sv += w * r;
        }
    }
    if (sw > 0) {
        c[0] = b.box.x + su / sw;
        c[1] = b.box.y + sv / sw;
    } else {
        c[0] = b.box.x + cc_centroids_.at<double>(best, 0);
        c[1] = b.box.y + cc_centroids_.at<double>(best, 1);
    }
    *area = best_area;
    return true;
}

double track_tracker_t::px_per_m(double u, double v, double z, field_point_t *where) const
{
    field_point_t p = geo_.to_field(u, v, z);
    if (where)
        *where = p;
    double u0, v0, u1, v1, u2, v2;
    const double d = 0.01;
    if (!std::isfinite(p.x) || !geo_.to_pixel(p.x, p.y, z, &u0, &v0) ||
        !geo_.to_pixel(p.x + d, p.y, z, &u1, &v1) || !geo_.to_pixel(p.x, p.y + d, z, &u2, &v2))
        return 0;
    /* sqrt of the local area scale: pixels per metre averaged over directions. */
    return std::sqrt(std::fabs((u1 - u0) * (v2 - v0) - (v1 - v0) * (u2 - u0))) / d;
}

int track_tracker_t::process(const cv::Mat &bgr, track_result_t *out)
{
    std::memset(out, 0, sizeof *out);
    if (bgr.type() != CV_8UC3 || bgr.cols != cfg_.width || bgr.rows != cfg_.height)
        return TRACK_ERR_MALFORMED;
    coarse(bgr);
    candidates(TRACK_CLASS_BALL, &cand_[0], cfg_.min_ball_area_px);
    const double z = cfg_.robot_top_height_m, zb = cfg_.ball_height_m;
    const double lo = cfg_.area_tol[0], hi = cfg_.area_tol[1];

    /* The ball first: the largest orange blob of about a ball's size there. */
    double ball_c[2] = {0, 0}, ball_avoid[3] = {0, 0, 0};
    for (const blob_t &b : cand_[0]) {
        const double k = px_per_m(b.u, b.v, zb);
        /* The ball's radius is its centre's height; with a height of 0 there is no size check. */
        const double expect = M_PI * std::pow(zb * k, 2);
        /* Only an upper bound: a ball by the robot can be partly hidden by its top, one in a
         * dark corner partly below the window's value bound. */
        if (!(k > 0) || (expect > 0 && b.area > hi * expect))
            continue;
        double c[2], a;
        if (refine(bgr, TRACK_CLASS_BALL, b, c, &a) && a >= cfg_.min_ball_area_px &&
            a <= cfg_.max_blob_area_px) {
            out->ball_seen = 1;
            ball_c[0] = c[0];
            ball_c[1] = c[1];
            out->ball_area_px = a;
            /* The disc a patch never takes pixels from: the ball's outline plus its blur. */
            ball_avoid[0] = c[0];
            ball_avoid[1] = c[1];
            ball_avoid[2] = zb * k + 1.5;
            break;
        }
    }

    /* The ball and its blurred rim (orange on green turns yellow) are never part of a patch:
     * clear the ball's disc from the coarse patch masks, so a rim never joins or becomes a
     * patch candidate. (At full resolution the opening cuts thin bridges.) */
    if (out->ball_seen) {
        const double s = cfg_.coarse_step;
        for (int cls = 1; cls <= 2; cls++)
            cv::circle(coarse_[cls], cv::Point((int)std::lround(ball_avoid[0] / s),
                                               (int)std::lround(ball_avoid[1] / s)),
                       (int)std::ceil((ball_avoid[2] - 1.5) / s), cv::Scalar(0), cv::FILLED);
    }
    candidates(TRACK_CLASS_FRONT, &cand_[1], cfg_.min_patch_area_px);
    candidates(TRACK_CLASS_BACK, &cand_[2], cfg_.min_patch_area_px);
    /* Patch candidates of a patch's size; their field points at the robot's top. */
    const double patch_m2 = cfg_.patch_size_m[0] * cfg_.patch_size_m[1];
    field_point_t pf_c[6], pb_c[6];
    bool ok_f[6] = {false}, ok_b[6] = {false};
    for (int cls = 1; cls <= 2; cls++) {
        std::vector<blob_t> &cv_ = cand_[cls];
        for (size_t i = 0; i < cv_.size() && i < 6; i++) {
            const blob_t &b = cv_[i];
            field_point_t fp;
            const double k = px_per_m(b.u, b.v, z, &fp), expect = patch_m2 * k * k;
            bool ok = k > 0 && b.area >= lo * expect && b.area <= hi * expect;
            /* A blob centred on the ball is the ball's rim, never a patch. */
            if (ok && out->ball_seen &&
                std::hypot(b.u - ball_avoid[0], b.v - ball_avoid[1]) < ball_avoid[2])
                ok = false;
            (cls == 1 ? ok_f : ok_b)[i] = ok;
            if (ok)
                (cls == 1 ? pf_c : pb_c)[i] = fp;
        }
    }
    /* The robot: the front/back pair whose distance on the field fits the patch distance,
     * larger pairs first among those that fit. */
    const double D = cfg_.patch_distance_m, tol = cfg_.patch_distance_tol;
    const blob_t *bf = nullptr, *bb = nullptr;
    double best = -1;
    for (size_t i = 0; i < cand_[1].size() && i < 6; i++)
        for (size_t j = 0; j < cand_[2].size() && j < 6; j++) {
            if (!ok_f[i] || !ok_b[j])
                continue;
            double d = std::hypot(pf_c[i].x - pb_c[j].x, pf_c[i].y - pb_c[j].y);
            if (std::fabs(d - D) > tol * D)
                continue;
            double score = cand_[1][i].area + cand_[2][j].area;
            if (score > best) {
                best = score;
                bf = &cand_[1][i];
                bb = &cand_[2][j];
            }
        }
    if (bf) {
        double cf[2], cb[2], af, ab;
        const double kf = px_per_m(bf->u, bf->v, z), kb = px_per_m(bb->u, bb->v, z);
        if (refine(bgr, TRACK_CLASS_FRONT, *bf, cf, &af) &&
            refine(bgr, TRACK_CLASS_BACK, *bb, cb, &ab) && af >= cfg_.min_patch_area_px &&
            ab >= cfg_.min_patch_area_px && af <= cfg_.max_blob_area_px &&
            ab <= cfg_.max_blob_area_px && af >= lo * patch_m2 * kf * kf &&
            ab >= lo * patch_m2 * kb * kb) {
            field_point_t pf = geo_.to_field(cf[0], cf[1], z), pb = geo_.to_field(cb[0], cb[1], z);
            double dx = pf.x - pb.x, dy = pf.y - pb.y, d = std::hypot(dx, dy);
            out->front_px[0] = cf[0];
            out->front_px[1] = cf[1];
            out->back_px[0] = cb[0];
            out->back_px[1] = cb[1];
            out->front_area_px = af;
            out->back_area_px = ab;
            out->patch_distance_m = d;
            if (std::fabs(d - D) <= tol * D) {
                double th = std::atan2(dy, dx);
                out->robot_seen = 1;
                out->robot.theta = th;
                out->robot.x = 0.5 * (pf.x + pb.x) + cfg_.robot_centre_offset_m * std::cos(th);
                out->robot.y = 0.5 * (pf.y + pb.y) + cfg_.robot_centre_offset_m * std::sin(th);
            }
        }
    }
    if (out->ball_seen) {
        /* ball_fit_unhidden needs the ball's component: refine it again if patches came after. */
        double c[2] = {ball_c[0], ball_c[1]};
        if (out->robot_seen) {
            for (const blob_t &b : cand_[0])
                if (b.box.contains(cv::Point((int)ball_c[0], (int)ball_c[1]))) {
                    double a;
                    if (refine(bgr, TRACK_CLASS_BALL, b, c, &a))
                        ball_fit_unhidden(*out, c);
                    break;
                }
        }
        out->ball_px[0] = c[0];
        out->ball_px[1] = c[1];
        out->ball = geo_.to_field(c[0], c[1], zb);
    }
    return TRACK_OK;
}

bool track_tracker_t::ball_fit_unhidden(const track_result_t &r, double c[2])
{
    /* Only a ball within reach of the robot's top in the image can be hidden by it. */
    const double z = cfg_.robot_top_height_m, zb = cfg_.ball_height_m;
    const double half = cfg_.robot_size_m / 2, ct = std::cos(r.robot.theta),
                 st = std::sin(r.robot.theta);
    std::vector<cv::Point2f> &poly = top_poly_;
    poly.resize(4);
    const double local[4][2] = {{half, half}, {-half, half}, {-half, -half}, {half, -half}};
    for (int i = 0; i < 4; i++) {
        double x = r.robot.x + ct * local[i][0] - st * local[i][1];
        double y = r.robot.y + st * local[i][0] + ct * local[i][1], u, v;
        if (!geo_.to_pixel(x, y, z, &u, &v))
            return false;
        poly[(size_t)i] = cv::Point2f((float)u, (float)v);
    }
    /* Expected ball radius in pixels, from the geometry at the ball's place. */
    field_point_t b = geo_.to_field(c[0], c[1], zb);
    double u0, v0, u1, v1;
    if (!geo_.to_pixel(b.x, b.y, zb, &u0, &v0) ||
        !geo_.to_pixel(b.x + cfg_.ball_height_m, b.y, zb, &u1, &v1))
        return false;
    const double r_px = std::hypot(u1 - u0, v1 - v0);
    if (cv::pointPolygonTest(poly, cv::Point2f((float)c[0], (float)c[1]), true) < -(r_px + 4))
        return false;
    comp_ = (cc_labels_ == last_label_);
    cv::findContours(comp_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (contours_.empty())
        return false;
    size_t best = 0;
    for (size_t i = 1; i < contours_.size(); i++)
        if (contours_[i].size() > contours_[best].size())
            best = i;
    /* Outline points more than 2.5 px outside the top's outline are the ball's own edge. */
    outline_.clear();
    size_t hidden = 0;
    for (const cv::Point &p : contours_[best]) {
        cv::Point q = p + last_box_.tl();
        if (cv::pointPolygonTest(poly, cv::Point2f((float)q.x, (float)q.y), true) < -2.5)
            outline_.push_back(q);
        else
            hidden++;
    }
    if (hidden == 0 || outline_.size() < 10)
        return false;
    /* Algebraic circle fit (Kasa): x^2 + y^2 + D x + E y + F = 0 in least squares, about the
     * points' mean for conditioning. */
    double mx = 0, my = 0;
    for (const cv::Point &p : outline_) {
        mx += p.x;
        my += p.y;
    }
    mx /= (double)outline_.size();
    my /= (double)outline_.size();
    cv::Matx33d A = cv::Matx33d::zeros();
    cv::Vec3d rhs(0, 0, 0);
    for (const cv::Point &p : outline_) {
        double x = p.x - mx, y = p.y - my, w = -(x * x + y * y);
        cv::Vec3d row(x, y, 1);
        A += row * row.t();
        rhs += w * row;
    }
    cv::Vec3d sol;
    if (!cv::solve(A, rhs, sol, cv::DECOMP_CHOLESKY))
        return false;
    double cx = -sol[0] / 2, cy = -sol[1] / 2, rr = cx * cx + cy * cy - sol[2];
    if (!(rr > 0))
        return false;
    /* Outline points are boundary pixel centres, about half a pixel inside the edge. */
    double R = std::sqrt(rr) + 0.5;
    if (std::fabs(R - r_px) > 0.35 * r_px)
        return false;
    c[0] = cx + mx;
    c[1] = cy + my;
    return true;
}
