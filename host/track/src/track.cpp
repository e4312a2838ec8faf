/* drl-track's algorithm: config, field geometry and the per-frame tracker (see track/track.h). */
#include "track/track.h"

#include <sys/stat.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>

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
    if (!hsv_ok(c.ball) || !hsv_ok(c.front) || !hsv_ok(c.back))
        return fail(why, "HSV ranges: H 0..179, S and V 0..255, lo <= hi for S and V");
    if (c.min_patch_area_px < 1 || c.min_ball_area_px < 1 ||
        c.max_blob_area_px < std::max(c.min_patch_area_px, c.min_ball_area_px))
        return fail(why, "areas: 1 <= min areas <= max_blob_area_px");
    if (c.morph_px < 0 || c.morph_px > 15 || c.coarse_step < 1 || c.coarse_step > 4)
        return fail(why, "morph_px 0..15, coarse_step 1..4");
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
        cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
        if (!fs.isOpened()) {
            if (why)
                *why = std::string(path) + ": cannot open as YAML";
            return TRACK_ERR_IO;
        }
        double corners[8], cam[3];
        if (fs["image_width"].empty() || fs["image_height"].empty() ||
            !read_vec(fs["field_corners_px"], 8, corners) ||
            !read_vec(fs["camera_position_m"], 3, cam)) {
            err = "needs image_width, image_height, field_corners_px [8 numbers] and "
                  "camera_position_m [x, y, z] (run drl-track --calibrate)";
        } else {
            c.width = (int)fs["image_width"];
            c.height = (int)fs["image_height"];
            for (int i = 0; i < 4; i++) {
                c.corners_px[i][0] = corners[2 * i];
                c.corners_px[i][1] = corners[2 * i + 1];
            }
            std::memcpy(c.camera_xyz, cam, sizeof cam);
            bool ok = read_num(fs, "robot_top_height_m", &c.robot_top_height_m, &err) &&
                      read_num(fs, "ball_height_m", &c.ball_height_m, &err) &&
                      read_num(fs, "patch_distance_m", &c.patch_distance_m, &err) &&
                      read_num(fs, "patch_distance_tol", &c.patch_distance_tol, &err) &&
                      read_num(fs, "robot_centre_offset_m", &c.robot_centre_offset_m, &err) &&
                      read_num(fs, "robot_size_m", &c.robot_size_m, &err) &&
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

/* ---- geometry -------------------------------------------------------------------------- */

track_geometry_t::track_geometry_t(const track_config_t &cfg)
{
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
    cv::Vec3d g = Hinv_ * cv::Vec3d(u, v, 1.0);
    double gx = g[0] / g[2], gy = g[1] / g[2];
    /* The ray through the pixel meets the carpet at g; the object at height z is on that ray,
     * (C_z - z) / C_z of the way from the camera centre to g. */
    double k = (C_[2] - z) / C_[2];
    return field_point_t{C_[0] + (gx - C_[0]) * k, C_[1] + (gy - C_[1]) * k};
}

bool track_geometry_t::to_pixel(double x, double y, double z, double *u, double *v) const
{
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
    for (int i = 0; i < n; i++) {
        const cv::Vec3b &h = hsv.at<cv::Vec3b>(0, i);
        for (int k = 0; k < 3; k++)
            if (hsv_in(*ranges[k], h[0], h[1], h[2]))
                lut_[i] |= (uint8_t)(1 << k);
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
    c[0] = b.box.x + cc_centroids_.at<double>(best, 0);
    c[1] = b.box.y + cc_centroids_.at<double>(best, 1);
    *area = best_area;
    return true;
}

int track_tracker_t::process(const cv::Mat &bgr, track_result_t *out)
{
    std::memset(out, 0, sizeof *out);
    if (bgr.type() != CV_8UC3 || bgr.cols != cfg_.width || bgr.rows != cfg_.height)
        return TRACK_ERR_MALFORMED;
    coarse(bgr);
    candidates(TRACK_CLASS_BALL, &cand_[0], cfg_.min_ball_area_px);
    candidates(TRACK_CLASS_FRONT, &cand_[1], cfg_.min_patch_area_px);
    candidates(TRACK_CLASS_BACK, &cand_[2], cfg_.min_patch_area_px);

    /* The robot: the front/back pair whose distance on the field fits the patch distance best,
     * larger pairs first among those that fit. */
    const double D = cfg_.patch_distance_m, tol = cfg_.patch_distance_tol, z = cfg_.robot_top_height_m;
    const blob_t *bf = nullptr, *bb = nullptr;
    double best = -1;
    for (const blob_t &f : cand_[1])
        for (const blob_t &k : cand_[2]) {
            field_point_t pf = geo_.to_field(f.u, f.v, z), pb = geo_.to_field(k.u, k.v, z);
            double d = std::hypot(pf.x - pb.x, pf.y - pb.y);
            if (std::fabs(d - D) > tol * D)
                continue;
            double score = f.area + k.area;
            if (score > best) {
                best = score;
                bf = &f;
                bb = &k;
            }
        }
    if (bf) {
        double cf[2], cb[2], af, ab;
        if (refine(bgr, TRACK_CLASS_FRONT, *bf, cf, &af) &&
            refine(bgr, TRACK_CLASS_BACK, *bb, cb, &ab) && af >= cfg_.min_patch_area_px &&
            ab >= cfg_.min_patch_area_px && af <= cfg_.max_blob_area_px &&
            ab <= cfg_.max_blob_area_px) {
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
    for (const blob_t &b : cand_[0]) {
        double c[2], a;
        if (refine(bgr, TRACK_CLASS_BALL, b, c, &a) && a >= cfg_.min_ball_area_px &&
            a <= cfg_.max_blob_area_px) {
            out->ball_seen = 1;
            if (out->robot_seen)
                ball_fit_unhidden(*out, c);
            out->ball_px[0] = c[0];
            out->ball_px[1] = c[1];
            out->ball_area_px = a;
            out->ball = geo_.to_field(c[0], c[1], cfg_.ball_height_m);
            break;
        }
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
