/* drl-track's config: defaults, range checks, the config file (OpenCV FileStorage YAML) and
 * the camera intrinsics files of OpenCV and ROS (see track/track_config.h, config/README.md). */
#include "track/track_config.h"

#include <opencv2/core.hpp>

#include "sim/field.h"
#include "track/track_geometry.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>
#include <utility>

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

track_config_t track_default_config() { return track_config_t{}; }

namespace {

bool fail(std::string *why, const std::string &msg)
{
    if (why)
        *why = msg;
    return false;
}

int status(std::string *why, int st, const std::string &msg)
{
    if (why)
        *why = msg;
    return st;
}

bool hsv_ok(const track_hsv_t &h)
{
    return h.h_lo >= 0 && h.h_lo <= 179 && h.h_hi >= 0 && h.h_hi <= 179 && h.s_lo >= 0 &&
           h.s_lo <= h.s_hi && h.s_hi <= 255 && h.v_lo >= 0 && h.v_lo <= h.v_hi && h.v_hi <= 255;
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
    if (c.pose_fit != 0 && c.pose_fit != 1)
        return fail(why, "pose_fit must be 0 or 1");
    if (c.ball_fit != 0 && c.ball_fit != 1)
        return fail(why, "ball_fit must be 0 or 1");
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
    const bool integer = std::is_integral<T>::value;
    if (integer ? !n.isInt() : (!n.isReal() && !n.isInt())) {
        *err = std::string(key) + (integer ? ": want a whole number" : ": want a number");
        return false;
    }
    const double v = (double)n;
    if (!std::isfinite(v)) {
        *err = std::string(key) + ": want a finite number, not " + std::to_string(v);
        return false;
    }
    *out = (T)v;
    return true;
}

/* The keys a config may hold: what track_config_save writes, and the ROS camera file's own
 * (a camera_info YAML pasted in). */
const char *const CONFIG_KEYS[] = {
    "image_width", "image_height", "camera_matrix", "distortion_coefficients",
    "distortion_model", "camera_rvec", "camera_tvec", "field_corners_px", "camera_position_m",
    "robot_top_height_m", "ball_height_m", "patch_distance_m", "patch_distance_tol",
    "robot_centre_offset_m", "robot_size_m", "patch_size_m", "area_tol", "hsv_ball",
    "hsv_front", "hsv_back", "min_patch_area_px", "min_ball_area_px", "max_blob_area_px",
    "morph_px", "coarse_step", "pose_fit", "ball_fit", "camera_name", "rectification_matrix",
    "projection_matrix", "avg_reprojection_error", "calibration_time"};

/* The camera model's keys besides camera_matrix: one of them without it is a model half given. */
const char *const MODEL_KEYS[] = {"distortion_coefficients", "distortion_model", "camera_rvec",
                                  "camera_tvec"};

size_t edit_distance(const std::string &a, const std::string &b)
{
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); j++)
        row[j] = j;
    for (size_t i = 1; i <= a.size(); i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); j++) {
            const size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
            diag = up;
        }
    }
    return row[b.size()];
}

/* Unknown and repeated top-level keys, a camera model half given: the first found in *err. */
bool check_keys(const cv::FileStorage &fs, std::string *err)
{
    std::vector<std::string> seen;
    const cv::FileNode root = fs.root();
    for (cv::FileNodeIterator it = root.begin(); it != root.end(); ++it) {
        const std::string k = (*it).name();
        if (std::find(seen.begin(), seen.end(), k) != seen.end()) {
            *err = k + ": given twice (one value per key)";
            return false;
        }
        seen.push_back(k);
        bool known = false;
        const char *near = CONFIG_KEYS[0];
        for (const char *c : CONFIG_KEYS) {
            known = known || k == c;
            if (edit_distance(k, c) < edit_distance(k, near))
                near = c;
        }
        if (!known) {
            *err = k + ": unknown key (did you mean " + near + "?)";
            return false;
        }
    }
    if (fs["camera_matrix"].empty())
        for (const char *m : MODEL_KEYS)
            if (!fs[m].empty()) {
                *err = std::string("has ") + m + " but no camera_matrix: a camera model half "
                       "given (give the whole model, or only field_corners_px and "
                       "camera_position_m)";
                return false;
            }
    for (const char *k : {"image_width", "image_height"})
        if (!fs[k].empty() && !fs[k].isInt()) {
            *err = std::string(k) + ": want a whole number of pixels";
            return false;
        }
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

/* Opens a YAML file for reading. FileStorage refuses YAML without its "%YAML:1.0" line, which
 * ROS files lack: it is added. Returns TRACK_OK, TRACK_ERR_IO (no such file) or TRACK_ERR_FORMAT
 * (unreadable, not YAML), with the reason in *why (if not NULL). */
int open_yaml(const char *path, cv::FileStorage *fs, std::string *why)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return status(why, TRACK_ERR_IO, std::string(path) + ": " + std::strerror(errno));
    std::ifstream f(path);
    if (!f)
        return status(why, TRACK_ERR_FORMAT, std::string(path) + ": " + std::strerror(errno));
    std::stringstream ss;
    ss << f.rdbuf();
    std::string text = ss.str();
    if (text.compare(0, 5, "%YAML") != 0)
        text = "%YAML:1.0\n---\n" + text;
    try {
        fs->open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception &e) {
        return status(why, TRACK_ERR_FORMAT, std::string(path) + ": not valid YAML: " + e.msg);
    }
    if (!fs->isOpened())
        return status(why, TRACK_ERR_FORMAT, std::string(path) + ": not valid YAML");
    return TRACK_OK;
}

/* Writes a YAML file: write(fs) fills it. Returns TRACK_OK or TRACK_ERR_IO (reason in *why). */
template <typename F> int save_yaml(const char *path, std::string *why, F write)
{
    try {
        cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
        if (!fs.isOpened())
            return status(why, TRACK_ERR_IO, std::string(path) + ": cannot open for writing");
        write(fs);
        fs.release();
    } catch (const cv::Exception &e) {
        return status(why, TRACK_ERR_IO, std::string(path) + ": " + e.msg);
    }
    return TRACK_OK;
}

/* camera_matrix and distortion_coefficients, as OpenCV's calibration writes them. */
void write_intrinsics(cv::FileStorage &fs, const track_camera_t &k)
{
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat(1, 5, CV_64F, (void *)k.dist).clone();
}

}  // namespace

int track_config_load(const char *path, track_config_t *cfg, std::string *why)
{
    if (!path || !cfg)
        return TRACK_ERR_ARG;
    std::string err;
    track_config_t c = *cfg;
    try {
        cv::FileStorage fs;
        const int st = open_yaml(path, &fs, why);
        if (st != TRACK_OK)
            return st;
        double corners[8], cam[3];
        const bool model = !fs["camera_matrix"].empty();
        if (!check_keys(fs, &err)) {
            /* err names the key */
        } else if (fs["image_width"].empty() || fs["image_height"].empty()) {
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
                      read_num(fs, "coarse_step", &c.coarse_step, &err) &&
                      read_num(fs, "pose_fit", &c.pose_fit, &err) &&
                      read_num(fs, "ball_fit", &c.ball_fit, &err);
            if (ok)
                check(c, &err);
        }
    } catch (const cv::Exception &e) {
        err = std::string("not valid YAML: ") + e.msg;
    }
    if (!err.empty())
        return status(why, TRACK_ERR_FORMAT, std::string(path) + ": " + err);
    *cfg = c;
    return TRACK_OK;
}

int track_config_save(const char *path, const track_config_t *cfg, std::string *why,
                      const char *made_by)
{
    if (!path || !cfg)
        return TRACK_ERR_ARG;
    return save_yaml(path, why, [cfg, made_by](cv::FileStorage &fs) {
        auto vec = [&](const char *key, const double *v, int n) {
            fs << key << "[:";
            for (int i = 0; i < n; i++)
                fs << v[i];
            fs << "]";
        };
        auto hsv = [&](const char *key, const track_hsv_t &h) {
            fs << key << "[:" << h.h_lo << h.h_hi << h.s_lo << h.s_hi << h.v_lo << h.v_hi << "]";
        };
        if (made_by)
            fs.writeComment(std::string("Made by: ") + made_by);
        fs.writeComment("drl-track config: calibration and colour thresholds (config/README.md)");
        fs.writeComment("Field frame of sim/field.h; metres. Corners: (-L/2,-W/2) (+L/2,-W/2) "
                        "(+L/2,+W/2) (-L/2,+W/2) as u0 v0 u1 v1 ...");
        fs << "image_width" << cfg->width << "image_height" << cfg->height;
        if (cfg->has_camera) {
            const track_camera_t &k = cfg->camera;
            fs.writeComment("Camera model (OpenCV): intrinsics, distortion k1 k2 p1 p2 k3, and "
                            "pose: a field point X is at R(camera_rvec) X + camera_tvec");
            write_intrinsics(fs, k);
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
        const std::pair<const char *, double> nums[] = {
            {"robot_top_height_m", cfg->robot_top_height_m},
            {"ball_height_m", cfg->ball_height_m},
            {"patch_distance_m", cfg->patch_distance_m},
            {"patch_distance_tol", cfg->patch_distance_tol},
            {"robot_centre_offset_m", cfg->robot_centre_offset_m},
            {"robot_size_m", cfg->robot_size_m}};
        for (const auto &kv : nums)
            fs << kv.first << kv.second;
        vec("patch_size_m", cfg->patch_size_m, 2);
        vec("area_tol", cfg->area_tol, 2);
        fs.writeComment("OpenCV HSV: H 0..179, S, V 0..255; [h_lo, h_hi, s_lo, s_hi, v_lo, v_hi]");
        hsv("hsv_ball", cfg->ball);
        hsv("hsv_front", cfg->front);
        hsv("hsv_back", cfg->back);
        const std::pair<const char *, int> ints[] = {
            {"min_patch_area_px", cfg->min_patch_area_px}, {"min_ball_area_px", cfg->min_ball_area_px},
            {"max_blob_area_px", cfg->max_blob_area_px},   {"morph_px", cfg->morph_px},
            {"coarse_step", cfg->coarse_step},             {"pose_fit", cfg->pose_fit},
            {"ball_fit", cfg->ball_fit}};
        for (const auto &kv : ints)
            fs << kv.first << kv.second;
    });
}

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
    if (!path || !cam)
        return TRACK_ERR_ARG;
    std::string err;
    try {
        cv::FileStorage fs;
        const int st = open_yaml(path, &fs, why);
        if (st != TRACK_OK)
            return st;
        track_camera_t c = *cam;
        if (!read_camera_model(fs, &c, &err))
            return status(why, TRACK_ERR_FORMAT, std::string(path) + ": " + err);
        int w = fs["image_width"].empty() ? 0 : (int)fs["image_width"];
        int h = fs["image_height"].empty() ? 0 : (int)fs["image_height"];
        if (w < 16 || h < 16 || w > 8192 || h > 8192)
            return status(why, TRACK_ERR_FORMAT,
                          std::string(path) + ": needs image_width and image_height (16..8192)");
        *cam = c;
        if (width)
            *width = w;
        if (height)
            *height = h;
    } catch (const cv::Exception &e) {
        return status(why, TRACK_ERR_FORMAT, std::string(path) + ": " + e.msg);
    }
    return TRACK_OK;
}

int track_intrinsics_save(const char *path, const track_camera_t &k, int width, int height,
                          double rms_px, std::string *why)
{
    return save_yaml(path, why, [&](cv::FileStorage &fs) {
        fs.writeComment("Camera intrinsics (OpenCV calibration form), from drl-track "
                        "--calibrate-intrinsics");
        fs << "image_width" << width << "image_height" << height;
        write_intrinsics(fs, k);
        fs << "avg_reprojection_error" << rms_px;
    });
}

