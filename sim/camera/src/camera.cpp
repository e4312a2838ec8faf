/* Synthetic overhead camera: see sim/camera.h. C API, OpenCV drawing inside. */
#include "sim/camera.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

constexpr int SHIFT = 4;               /* sub-pixel bits for OpenCV's polygon drawing */
constexpr double ONE = 1 << SHIFT;
constexpr int BALL_LIMB_POINTS = 48;

inline double deg2rad(double d) { return d * M_PI / 180.0; }

}  // namespace

struct camera {
    camera_config_t cfg;
    cv::Matx33d R;   /* world (field) -> camera rotation */
    cv::Vec3d C;     /* camera centre, field frame */
    double cx, cy;       /* principal point of the output image */
    bool lens;           /* any distortion: draw on a pinhole canvas, then resample */
    double pad_x, pad_y; /* canvas origin relative to the image (canvas = image when !lens) */
    cv::Mat map1, map2;  /* output pixel -> canvas pixel (cv::remap, fixed point) */
    cv::Mat background;  /* CV_8UC3 canvas: floor, carpet, lines, goal */
    cv::Mat canvas;      /* CV_8UC3 canvas: background + objects */
    cv::Mat work;        /* CV_8UC3 image: through the lens, then blurred */
    cv::Mat accum;       /* CV_32SC3: motion-blur sum of sub-frames */
    std::vector<uint8_t> jpeg;
    cv::Mat gain;        /* CV_16U: illumination gain per pixel, 8.8 fixed point */
    /* Pixel noise: round(noise_sigma * N(0, 1)) by its quantile table, indexed by 16 random bits
     * (make_noise_table); empty without noise. */
    std::vector<int16_t> noise_table;
    /* Supersampled drawing (cfg.supersample > 1): vertices go to a k-times finer canvas of the
     * window at ss_org; polygons are filled without anti-aliasing there. */
    int ss = 1;
    cv::Point2d ss_org{0, 0};
    int line = cv::LINE_AA;
    cv::Mat ss_big;
};

namespace {

bool project(const camera *cam, const cv::Vec3d &p, cv::Point2d *px)
{
    cv::Vec3d q = cam->R * (p - cam->C);
    if (q[2] <= 1e-6)
        return false;
    px->x = cam->cfg.focal_px * q[0] / q[2] + cam->cx + cam->pad_x;
    px->y = cam->cfg.focal_px * q[1] / q[2] + cam->cy + cam->pad_y;
    return true;
}

/* OpenCV's distortion of normalised image coordinates (x, y). */
void distort(const camera_config_t &c, double x, double y, double *xd, double *yd)
{
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double rad = 1 + c.k1 * r2 + c.k2 * r4 + c.k3 * r6;
    *xd = x * rad + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
    *yd = y * rad + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
}

/* Inverse of distort by fixed-point iteration (fine for the mild lenses accepted). */
void undistort(const camera_config_t &c, double xd, double yd, double *x, double *y)
{
    double u = xd, v = yd;
    for (int i = 0; i < 60; i++) {
        double du, dv;
        distort(c, u, v, &du, &dv);
        u += xd - du;
        v += yd - dv;
    }
    *x = u;
    *y = v;
}

/* Fixed-point vertex for the drawing functions; false if behind the camera. */
bool vertex(const camera *cam, double x, double y, double z, cv::Point *out)
{
    cv::Point2d p;
    if (!project(cam, cv::Vec3d(x, y, z), &p))
        return false;
    if (cam->ss > 1) {
        /* Canvas pixel i covers fine pixels k i .. k i + k - 1: centre i maps to k i + (k - 1) / 2. */
        p.x = (p.x - cam->ss_org.x + 0.5) * cam->ss - 0.5;
        p.y = (p.y - cam->ss_org.y + 0.5) * cam->ss - 0.5;
    }
    /* Far-off points would overflow the fixed-point coordinates; clamp well outside the image. */
    const double lim = 1e5;
    out->x = (int)std::lround(std::clamp(p.x, -lim, lim) * ONE);
    out->y = (int)std::lround(std::clamp(p.y, -lim, lim) * ONE);
    return true;
}

cv::Scalar bgr(const uint8_t c[3]) { return cv::Scalar(c[0], c[1], c[2]); }

/* A convex quadrilateral on the plane z given by its four field corners, filled anti-aliased. */
void fill_quad(camera *cam, cv::Mat &img, const double xy[4][2], double z, const uint8_t col[3])
{
    cv::Point pts[4];
    for (int i = 0; i < 4; i++)
        if (!vertex(cam, xy[i][0], xy[i][1], z, &pts[i]))
            return;
    cv::fillConvexPoly(img, pts, 4, bgr(col), cam->line, SHIFT);
}

/* Axis-aligned rectangle on the carpet, x0 < x1, y0 < y1. */
void fill_rect(camera *cam, cv::Mat &img, double x0, double y0, double x1, double y1,
               const uint8_t col[3])
{
    const double q[4][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    fill_quad(cam, img, q, 0.0, col);
}

/* A disc on the plane z as a polygon (the projection of a circle is an ellipse, convex). */
void fill_disc(camera *cam, cv::Mat &img, double x, double y, double r, const uint8_t col[3],
               double z = 0.0)
{
    enum { N = 96 };
    cv::Point pts[N];
    for (int i = 0; i < N; i++) {
        double a = 2 * M_PI * i / N;
        if (!vertex(cam, x + r * std::cos(a), y + r * std::sin(a), z, &pts[i]))
            return;
    }
    cv::fillConvexPoly(img, pts, N, bgr(col), cam->line, SHIFT);
}

/* The goal of CAMERA_GOAL_BARS: a net floor (a grey mesh over the carpet, 2 mm cords 15 mm
 * apart) behind the goal line, under two posts and a crossbar 8 mm wide, light grey, drawn at
 * the bars' height (4 cm), so they lean away from the camera's foot point like a real goal. */
void draw_goal_bars(camera *cam, cv::Mat &img)
{
    const camera_config_t &c = cam->cfg;
    const double L = FIELD_LENGTH / 2, gw = FIELD_GOAL_HALF_WIDTH, gd = c.goal_depth_m;
    const uint8_t cord[3] = {150, 150, 150}, bar[3] = {200, 200, 200};
    const double cw = 0.001, pitch = 0.015, bw = 0.004, zb = 0.04;
    for (double x = L + pitch; x < L + gd; x += pitch)
        fill_rect(cam, img, x - cw, -gw, x + cw, gw, cord);
    for (double y = -gw; y <= gw + 1e-9; y += pitch)
        fill_rect(cam, img, L, y - cw, L + gd, y + cw, cord);
    const double posts[3][4][2] = {
        {{L, -gw - bw}, {L + gd, -gw - bw}, {L + gd, -gw + bw}, {L, -gw + bw}},
        {{L, gw - bw}, {L + gd, gw - bw}, {L + gd, gw + bw}, {L, gw + bw}},
        {{L + gd - bw, -gw - bw}, {L + gd + bw, -gw - bw}, {L + gd + bw, gw + bw},
         {L + gd - bw, gw + bw}}};
    for (const auto &q : posts)
        fill_quad(cam, img, q, zb, bar);
}

/* Carpet pile: a fixed pattern (its own seed, the same every frame) of blotches 2-6 px across,
 * +-carpet_texture grey levels, on the pixels of the carpet's own colour (not the lines). */
void texture_carpet(camera *cam, cv::Mat &img)
{
    const camera_config_t &c = cam->cfg;
    cv::Mat n(img.rows, img.cols, CV_32F);
    cv::RNG rng(0x5eedca7ull);
    rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(n, n, cv::Size(0, 0), 1.2);
    /* A blur of sigma 1.2 leaves about 1 / (2 sqrt(pi) 1.2) of the unit deviation. */
    n *= c.carpet_texture * 2 * std::sqrt(M_PI) * 1.2;
    for (int v = 0; v < img.rows; v++) {
        cv::Vec3b *row = img.ptr<cv::Vec3b>(v);
        const float *nr = n.ptr<float>(v);
        for (int u = 0; u < img.cols; u++) {
            cv::Vec3b &p = row[u];
            if (p[0] != c.carpet_bgr[0] || p[1] != c.carpet_bgr[1] || p[2] != c.carpet_bgr[2])
                continue;
            for (int k = 0; k < 3; k++)
                p[k] = cv::saturate_cast<uint8_t>(p[k] + nr[u]);
        }
    }
}

void draw_background(camera *cam)
{
    const camera_config_t &c = cam->cfg;
    cv::Mat &img = cam->background;
    img.setTo(bgr(c.floor_bgr));
    const double L = FIELD_LENGTH / 2, W = FIELD_WIDTH / 2, m = c.carpet_margin_m;
    const double lw = c.line_width_m / 2, gw = FIELD_GOAL_HALF_WIDTH, gd = c.goal_depth_m;
    fill_rect(cam, img, -L - m, -W - m, L + std::max(m, gd + 2 * lw), W + m, c.carpet_bgr);
    /* Goal box behind the goal line, then its white side and back lines. */
    if (c.goal_style != CAMERA_GOAL_BARS)
        fill_rect(cam, img, L, -gw, L + gd, gw, c.goal_bgr);
    if (c.goal_style == CAMERA_GOAL_LINED || c.goal_style == CAMERA_GOAL_OPEN) {
        fill_rect(cam, img, L, -gw - lw, L + gd + lw, -gw + lw, c.line_bgr);
        fill_rect(cam, img, L, gw - lw, L + gd + lw, gw + lw, c.line_bgr);
        fill_rect(cam, img, L + gd - lw, -gw - lw, L + gd + lw, gw + lw, c.line_bgr);
    }
    /* Border lines are centred on the field edges (the tracker's calibration relies on it). */
    fill_rect(cam, img, -L - lw, -W - lw, L + lw, -W + lw, c.line_bgr);
    fill_rect(cam, img, -L - lw, W - lw, L + lw, W + lw, c.line_bgr);
    fill_rect(cam, img, -L - lw, -W - lw, -L + lw, W + lw, c.line_bgr);
    if (c.goal_style == CAMERA_GOAL_OPEN) {
        fill_rect(cam, img, L - lw, -W - lw, L + lw, -gw + lw, c.line_bgr);
        fill_rect(cam, img, L - lw, gw - lw, L + lw, W + lw, c.line_bgr);
    } else {
        fill_rect(cam, img, L - lw, -W - lw, L + lw, W + lw, c.line_bgr);
    }
    if (c.centre_marks) {
        fill_rect(cam, img, -lw, -W, lw, W, c.line_bgr);
        fill_disc(cam, img, 0, 0, 0.15 + lw, c.line_bgr);
        fill_disc(cam, img, 0, 0, 0.15 - lw, c.carpet_bgr);
        fill_rect(cam, img, -lw, -0.15, lw, 0.15, c.line_bgr);
    }
    if (c.carpet_texture > 0)
        texture_carpet(cam, img);
    if (c.goal_style == CAMERA_GOAL_BARS)
        draw_goal_bars(cam, img);
}

/* Gain = linear gradient along light_dir times a quadratic vignette, 8.8 fixed point. */
void make_gain(camera *cam)
{
    const camera_config_t &c = cam->cfg;
    const double dx = std::cos(deg2rad(c.light_dir_deg)), dy = -std::sin(deg2rad(c.light_dir_deg));
    const double half_diag = 0.5 * std::hypot((double)c.width, (double)c.height);
    for (int v = 0; v < c.height; v++) {
        uint16_t *row = cam->gain.ptr<uint16_t>(v);
        for (int u = 0; u < c.width; u++) {
            double x = u - (c.width - 1) / 2.0, y = v - (c.height - 1) / 2.0;
            double lin = 1.0 + c.light_gradient * (x * dx + y * dy) / (2 * half_diag);
            double r2 = (x * x + y * y) / (half_diag * half_diag);
            double g = lin * (1.0 - c.vignette * r2);
            if (c.shadow > 0) {
                /* Soft shadow: full strength inside the core, a Gaussian fall-off outside. */
                double d = std::hypot(u - c.shadow_u * c.width, v - c.shadow_v * c.height) -
                           c.shadow_radius_px;
                double s = d <= 0 ? 1.0
                                  : std::exp(-0.5 * d * d /
                                             std::max(1e-6, c.shadow_soft_px * c.shadow_soft_px));
                g *= 1.0 - c.shadow * s;
            }
            if (c.hot_spot > 0) {
                const double hu = u - c.hot_spot_u * c.width, hv = v - c.hot_spot_v * c.height,
                             sg = std::max(1.0, c.hot_spot_radius_px);
                g *= 1.0 + c.hot_spot * std::exp(-0.5 * (hu * hu + hv * hv) / (sg * sg));
            }
            if (c.pole_shadow > 0) {
                /* Distance across the pole's line; a logistic edge of a quarter of its width. */
                const double pa = deg2rad(c.pole_dir_deg);
                const double d = std::fabs(-(u - c.pole_u * c.width) * std::sin(pa) +
                                           (v - c.pole_v * c.height) * std::cos(pa));
                const double hw = 0.5 * c.pole_width_px, soft = std::max(0.25, 0.25 * hw);
                g *= 1.0 - c.pole_shadow / (1.0 + std::exp((d - hw) / soft));
            }
            row[u] = (uint16_t)std::lround(std::clamp(g, 0.0, 255.0) * 256.0);
        }
    }
}

/* Convex hull of n <= 8 points (monotone chain), into hull; returns its size. */
int hull8(cv::Point *p, int n, cv::Point *hull)
{
    std::sort(p, p + n, [](const cv::Point &a, const cv::Point &b) {
        return a.x < b.x || (a.x == b.x && a.y < b.y);
    });
    auto cross = [](const cv::Point &o, const cv::Point &a, const cv::Point &b) {
        return (double)(a.x - o.x) * (b.y - o.y) - (double)(a.y - o.y) * (b.x - o.x);
    };
    int k = 0;
    for (int i = 0; i < n; i++) {
        while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0)
            k--;
        hull[k++] = p[i];
    }
    for (int i = n - 2, t = k + 1; i >= 0; i--) {
        while (k >= t && cross(hull[k - 2], hull[k - 1], p[i]) <= 0)
            k--;
        hull[k++] = p[i];
    }
    return k - 1;
}

void draw_ball(camera *cam, cv::Mat &img, const field_point_t &b)
{
    /* The silhouette of a sphere is its limb circle, the points whose tangent passes through the
     * camera centre: centre S + v r^2/d^2, radius r sqrt(1 - r^2/d^2), in the plane normal to v. */
    const double r = cam->cfg.ball_radius_m;
    const cv::Vec3d S(b.x, b.y, r);
    const cv::Vec3d v = cam->C - S;
    const double d2 = v.dot(v);
    const cv::Vec3d Lc = S + v * (r * r / d2);
    const double rho = r * std::sqrt(1.0 - r * r / d2);
    cv::Vec3d n = v * (1.0 / std::sqrt(d2));
    cv::Vec3d e1 = std::fabs(n[0]) < 0.9 ? n.cross(cv::Vec3d(1, 0, 0)) : n.cross(cv::Vec3d(0, 1, 0));
    e1 *= 1.0 / cv::norm(e1);
    cv::Vec3d e2 = n.cross(e1);
    cv::Point pts[BALL_LIMB_POINTS];
    for (int i = 0; i < BALL_LIMB_POINTS; i++) {
        double a = 2 * M_PI * i / BALL_LIMB_POINTS;
        cv::Vec3d p = Lc + rho * (std::cos(a) * e1 + std::sin(a) * e2);
        if (!vertex(cam, p[0], p[1], p[2], &pts[i]))
            return;
    }
    cv::fillConvexPoly(img, pts, BALL_LIMB_POINTS, bgr(cam->cfg.ball_bgr), cam->line, SHIFT);
}

/* The robot's footprint corners on the field. */
void robot_square(const camera_config_t &c, const field_pose_t &p, double sq[4][2])
{
    const double ct = std::cos(p.theta), st = std::sin(p.theta), h = c.robot_size_m / 2;
    const double local[4][2] = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
    for (int i = 0; i < 4; i++) {
        sq[i][0] = p.x + ct * local[i][0] - st * local[i][1];
        sq[i][1] = p.y + st * local[i][0] + ct * local[i][1];
    }
}

/* The box's visible sides: the hull of its eight corners (the top is painted over it later). */
void draw_robot_sides(camera *cam, cv::Mat &img, const field_pose_t &p)
{
    const camera_config_t &c = cam->cfg;
    double sq[4][2];
    robot_square(c, p, sq);
    cv::Point corners[8], hull[9];
    for (int i = 0; i < 4; i++)
        if (!vertex(cam, sq[i][0], sq[i][1], 0.0, &corners[i]) ||
            !vertex(cam, sq[i][0], sq[i][1], c.robot_height_m, &corners[4 + i]))
            return;
    int nh = hull8(corners, 8, hull);
    cv::fillConvexPoly(img, hull, nh, bgr(c.robot_side_bgr), cam->line, SHIFT);
}

void draw_robot_top(camera *cam, cv::Mat &img, const field_pose_t &p)
{
    const camera_config_t &c = cam->cfg;
    const double ct = std::cos(p.theta), st = std::sin(p.theta), top = c.robot_height_m;
    double sq[4][2];
    robot_square(c, p, sq);
    fill_quad(cam, img, sq, top, c.robot_top_bgr);
    for (int side = 0; side < 2; side++) {
        const double off = side == 0 ? c.patch_offset_m : -c.patch_offset_m;
        const double hl = c.patch_length_m / 2, hw = c.patch_width_m / 2;
        const double pl[4][2] = {{off + hl, hw}, {off - hl, hw}, {off - hl, -hw}, {off + hl, -hw}};
        double q[4][2];
        for (int i = 0; i < 4; i++) {
            q[i][0] = p.x + ct * pl[i][0] - st * pl[i][1];
            q[i][1] = p.y + st * pl[i][0] + ct * pl[i][1];
        }
        if (c.round_patches)
            fill_disc(cam, img, p.x + ct * off, p.y + st * off, hl,
                      side == 0 ? c.front_bgr : c.back_bgr, top);
        else
            fill_quad(cam, img, q, top, side == 0 ? c.front_bgr : c.back_bgr);
    }
}

/* Rotation by angle a about the unit axis k (Rodrigues' formula). */
cv::Matx33d axis_angle(const cv::Vec3d &k, double a)
{
    const cv::Matx33d K(0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0);
    return cv::Matx33d::eye() + std::sin(a) * K + (1 - std::cos(a)) * (K * K);
}

uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/* The table of round(sigma * Z), Z standard normal, at the 65536 probabilities (u + 0.5) / 65536:
 * entry u is the smallest integer k with P(round(sigma Z) <= k) = Phi((k + 0.5) / sigma) above
 * that probability. Indexed by 16 uniform random bits it draws the rounded normal that a pixel
 * gets, to within 2^-16 in probability (the tails beyond about 4.2 sigma are cut), at a table
 * look-up a pixel instead of a normal variate. */
void make_noise_table(double sigma, std::vector<int16_t> &table)
{
    auto below = [sigma](int k) { return 0.5 * std::erfc(-(k + 0.5) / sigma / std::sqrt(2.0)); };
    table.resize(65536);
    int k = (int)std::floor(-6 * sigma) - 1;
    double cdf = below(k);
    for (int u = 0; u < 65536; u++) {
        const double p = (u + 0.5) / 65536;
        while (cdf <= p)
            cdf = below(++k);
        table[u] = (int16_t)k;
    }
}

void set3(uint8_t d[3], uint8_t b, uint8_t g, uint8_t r)
{
    d[0] = b;
    d[1] = g;
    d[2] = r;
}

}  // namespace

extern "C" {

camera_config_t camera_default_config(void)
{
    camera_config_t c;
    std::memset(&c, 0, sizeof c);
    c.width = 640;
    c.height = 480;
    c.focal_px = 700.0;
    c.cx_px = -1;
    c.cy_px = -1;
    c.pos_x = 0.02;
    c.pos_y = -0.015;
    c.pos_z = 2.0;
    c.tilt_deg = 2.0;
    c.tilt_dir_deg = 30.0;
    c.yaw_deg = 1.0;
    c.noise_sigma = 3.0;
    c.blur_sigma_px = 0.7;
    c.light_gradient = 0.3;
    c.light_dir_deg = 20.0;
    c.vignette = 0.1;
    c.seed = 1;
    c.line_width_m = 0.02;
    c.carpet_margin_m = 0.1;
    c.goal_depth_m = 0.06;
    c.ball_radius_m = 0.02135;
    c.robot_size_m = 0.075;
    c.robot_height_m = 0.075;
    c.patch_length_m = 0.028;
    c.patch_width_m = 0.06;
    c.patch_offset_m = 0.019;
    set3(c.floor_bgr, 70, 72, 78);
    set3(c.carpet_bgr, 40, 130, 30);
    set3(c.line_bgr, 235, 235, 235);
    set3(c.goal_bgr, 95, 95, 95);
    set3(c.ball_bgr, 20, 110, 250);
    set3(c.robot_side_bgr, 40, 40, 40);
    set3(c.robot_top_bgr, 25, 25, 25);
    set3(c.front_bgr, 200, 40, 230);
    set3(c.back_bgr, 220, 90, 20);
    c.shadow_u = 0.3;
    c.shadow_v = 0.4;
    c.shadow_radius_px = 80;
    c.shadow_soft_px = 40;
    c.blur_steps = 8;
    c.supersample = 1;
    c.centre_marks = 1;
    c.hot_spot_u = 0.6;
    c.hot_spot_v = 0.35;
    c.hot_spot_radius_px = 60;
    c.pole_u = 0.15;
    c.pole_v = 0.2;
    c.pole_dir_deg = 35;
    c.pole_width_px = 6;
    return c;
}

int camera_config_check(const camera_config_t *c)
{
    if (!c)
        return CAMERA_ERR_ARG;
    if (c->width < 16 || c->width > 8192 || c->height < 16 || c->height > 8192)
        return CAMERA_ERR_ARG;
    if (!(c->focal_px > 0) || !(c->pos_z > c->robot_height_m + 0.05) || !(std::fabs(c->tilt_deg) < 60))
        return CAMERA_ERR_ARG;
    if (!(c->noise_sigma >= 0) || !(c->blur_sigma_px >= 0) || !(c->light_gradient >= 0) ||
        !(c->vignette >= 0 && c->vignette < 1))
        return CAMERA_ERR_ARG;
    if (!(c->ball_radius_m > 0) || !(c->robot_size_m > 0) || !(c->robot_height_m >= 0) ||
        !(c->line_width_m > 0) || !(c->patch_length_m > 0) || !(c->patch_width_m > 0))
        return CAMERA_ERR_ARG;
    if (c->goal_style < CAMERA_GOAL_LINED || c->goal_style > CAMERA_GOAL_BARS)
        return CAMERA_ERR_ARG;
    if ((c->centre_marks != 0 && c->centre_marks != 1) ||
        (c->round_patches != 0 && c->round_patches != 1) ||
        !(c->carpet_texture >= 0 && c->carpet_texture <= 60) ||
        !(c->hot_spot >= 0 && c->hot_spot <= 2) || !std::isfinite(c->hot_spot_u) ||
        !std::isfinite(c->hot_spot_v) || !(c->hot_spot_radius_px > 0) ||
        !(c->pole_shadow >= 0 && c->pole_shadow <= 0.9) || !std::isfinite(c->pole_u) ||
        !std::isfinite(c->pole_v) || !std::isfinite(c->pole_dir_deg) || !(c->pole_width_px > 0))
        return CAMERA_ERR_ARG;
    if (!(std::fabs(c->k1) < 1) || !(std::fabs(c->k2) < 1) || !(std::fabs(c->k3) < 1) ||
        !(std::fabs(c->p1) < 0.1) || !(std::fabs(c->p2) < 0.1))
        return CAMERA_ERR_ARG;
    if (!(c->shadow >= 0 && c->shadow <= 0.9) || !std::isfinite(c->shadow_u) ||
        !std::isfinite(c->shadow_v) || !(c->shadow_radius_px >= 0) || !(c->shadow_soft_px >= 0))
        return CAMERA_ERR_ARG;
    if (!(c->exposure_s >= 0 && c->exposure_s <= 1) || c->blur_steps < 2 || c->blur_steps > 32 ||
        c->jpeg_quality < 0 || c->jpeg_quality > 100 || c->supersample < 1 || c->supersample > 8)
        return CAMERA_ERR_ARG;
    return CAMERA_OK;
}

int camera_create(const camera_config_t *cfg, camera_t **out)
{
    if (!out)
        return CAMERA_ERR_ARG;
    *out = nullptr;
    int st = camera_config_check(cfg);
    if (st != CAMERA_OK)
        return st;
    camera *cam = new (std::nothrow) camera;
    if (!cam)
        return CAMERA_ERR_NOMEM;
    try {
        cam->cfg = *cfg;
        cam->cx = cfg->cx_px < 0 ? (cfg->width - 1) / 2.0 : cfg->cx_px;
        cam->cy = cfg->cy_px < 0 ? (cfg->height - 1) / 2.0 : cfg->cy_px;
        cam->C = cv::Vec3d(cfg->pos_x, cfg->pos_y, cfg->pos_z);
        /* Straight down with yaw 0: image right = field +x, image down = field -y, axis = -z.
         * Yaw turns the image about the axis; the tilt then turns the whole camera about a
         * horizontal axis so the optical axis leans towards tilt_dir on the field. */
        const double yw = deg2rad(cfg->yaw_deg);
        const cv::Vec3d x0(std::cos(yw), std::sin(yw), 0), y0(std::sin(yw), -std::cos(yw), 0),
            z0(0, 0, -1);
        const double td = deg2rad(cfg->tilt_dir_deg), t = deg2rad(cfg->tilt_deg);
        const cv::Matx33d Q = axis_angle(cv::Vec3d(std::sin(td), -std::cos(td), 0), t);
        const cv::Vec3d xc = Q * x0, yc = Q * y0, zc = Q * z0;
        cam->R = cv::Matx33d(xc[0], xc[1], xc[2], yc[0], yc[1], yc[2], zc[0], zc[1], zc[2]);
        cam->lens = cfg->k1 != 0 || cfg->k2 != 0 || cfg->k3 != 0 || cfg->p1 != 0 || cfg->p2 != 0;
        cam->pad_x = cam->pad_y = 0;
        int cw = cfg->width, ch = cfg->height;
        if (cam->lens) {
            /* Where each output pixel looks on a pinhole canvas: undistort its coordinates. */
            const double f = cfg->focal_px;
            cv::Mat mx(cfg->height, cfg->width, CV_32F), my(cfg->height, cfg->width, CV_32F);
            double lo_x = 0, lo_y = 0, hi_x = cfg->width - 1, hi_y = cfg->height - 1;
            for (int v = 0; v < cfg->height; v++)
                for (int u = 0; u < cfg->width; u++) {
                    double x, y;
                    undistort(*cfg, (u - cam->cx) / f, (v - cam->cy) / f, &x, &y);
                    double pu = f * x + cam->cx, pv = f * y + cam->cy;
                    mx.at<float>(v, u) = (float)pu;
                    my.at<float>(v, u) = (float)pv;
                    lo_x = std::min(lo_x, pu);
                    lo_y = std::min(lo_y, pv);
                    hi_x = std::max(hi_x, pu);
                    hi_y = std::max(hi_y, pv);
                }
            if (hi_x - lo_x > 4 * cfg->width || hi_y - lo_y > 4 * cfg->height) {
                delete cam;
                return CAMERA_ERR_ARG; /* the lens folds over: not a usable camera */
            }
            cam->pad_x = std::ceil(-lo_x) + 4;
            cam->pad_y = std::ceil(-lo_y) + 4;
            cw = (int)std::ceil(hi_x + cam->pad_x) + 5;
            ch = (int)std::ceil(hi_y + cam->pad_y) + 5;
            mx += cam->pad_x;
            my += cam->pad_y;
            cv::convertMaps(mx, my, cam->map1, cam->map2, CV_16SC2);
        }
        cam->background.create(ch, cw, CV_8UC3);
        cam->canvas.create(ch, cw, CV_8UC3);
        cam->work.create(cfg->height, cfg->width, CV_8UC3);
        if (cfg->exposure_s > 0)
            cam->accum.create(ch, cw, CV_32SC3);
        cam->gain.create(cfg->height, cfg->width, CV_16U);
        if (cfg->noise_sigma > 0)
            make_noise_table(cfg->noise_sigma, cam->noise_table);
        draw_background(cam);
        make_gain(cam);
    } catch (const std::bad_alloc &) {
        delete cam;
        return CAMERA_ERR_NOMEM;
    } catch (const cv::Exception &) {
        delete cam;
        return CAMERA_ERR_NOMEM;
    }
    *out = cam;
    return CAMERA_OK;
}

void camera_destroy(camera_t *cam) { delete cam; }

const camera_config_t *camera_config(const camera_t *cam) { return &cam->cfg; }

int camera_render(camera_t *cam, const camera_scene_t *scene, uint64_t frame, uint8_t *out,
                  size_t stride)
{
    if (!cam || !scene || !out)
        return CAMERA_ERR_ARG;
    const camera_config_t &c = cam->cfg;
    if (stride < (size_t)c.width * 3)
        return CAMERA_ERR_ARG;
    /* Painter's order: along any ray the higher surface is nearer the camera. The robot's top
     * (75 mm) is above all of the ball (42.7 mm), so it goes last; the ball goes over the
     * robot's visible sides, which face the camera, so a ball there is in front of them. */
    /* One object: directly, or (supersample k > 1) in a k-times finer copy of the window its
     * bounding points span, then averaged back over each pixel. Pixels the object does not
     * touch come back unchanged (k x k equal values average to themselves). */
    auto object = [&](cv::Mat &img, const cv::Vec3d *bound, int nb, auto &&fn) {
        const int k = c.supersample;
        if (k <= 1) {
            fn(img);
            return;
        }
        double lo_x = 1e30, lo_y = 1e30, hi_x = -1e30, hi_y = -1e30;
        for (int i = 0; i < nb; i++) {
            cv::Point2d p;
            if (!project(cam, bound[i], &p))
                return;
            lo_x = std::min(lo_x, p.x);
            lo_y = std::min(lo_y, p.y);
            hi_x = std::max(hi_x, p.x);
            hi_y = std::max(hi_y, p.y);
        }
        const cv::Rect r = cv::Rect((int)std::floor(lo_x) - 2, (int)std::floor(lo_y) - 2,
                                    (int)std::ceil(hi_x - lo_x) + 5,
                                    (int)std::ceil(hi_y - lo_y) + 5) &
                           cv::Rect(0, 0, img.cols, img.rows);
        if (r.width <= 0 || r.height <= 0)
            return;
        cv::Mat roi = img(r);
        cv::resize(roi, cam->ss_big, cv::Size(r.width * k, r.height * k), 0, 0, cv::INTER_NEAREST);
        cam->ss = k;
        cam->ss_org = cv::Point2d(r.x, r.y);
        cam->line = cv::LINE_8;
        fn(cam->ss_big);
        cam->ss = 1;
        cam->line = cv::LINE_AA;
        cv::resize(cam->ss_big, roi, roi.size(), 0, 0, cv::INTER_AREA);
    };
    auto draw = [&](cv::Mat &img, double dt) {
        cam->background.copyTo(img);
        field_pose_t rp = scene->robot;
        rp.x += scene->robot_vel[0] * dt;
        rp.y += scene->robot_vel[1] * dt;
        rp.theta += scene->robot_vel[2] * dt;
        field_point_t bp = scene->ball;
        bp.x += scene->ball_vel[0] * dt;
        bp.y += scene->ball_vel[1] * dt;
        /* Bounding points: an upright box round the object, half-side h, from the carpet to
         * height top (for the robot, 0.75 of its side holds its footprint at any heading). */
        auto box = [](double x, double y, double h, double top, cv::Vec3d corner[8]) {
            for (int i = 0; i < 8; i++)
                corner[i] = cv::Vec3d(x + (i & 1 ? h : -h), y + (i & 2 ? h : -h), i & 4 ? top : 0);
        };
        cv::Vec3d rb[8], bb[8];
        box(rp.x, rp.y, 0.75 * c.robot_size_m, c.robot_height_m, rb);
        box(bp.x, bp.y, c.ball_radius_m, 2 * c.ball_radius_m, bb);
        if (scene->robot_present)
            object(img, rb, 8, [&](cv::Mat &m) { draw_robot_sides(cam, m, rp); });
        if (scene->ball_present)
            object(img, bb, 8, [&](cv::Mat &m) { draw_ball(cam, m, bp); });
        if (scene->robot_present)
            object(img, rb, 8, [&](cv::Mat &m) { draw_robot_top(cam, m, rp); });
    };
    const bool moving = c.exposure_s > 0 &&
                        (scene->robot_vel[0] != 0 || scene->robot_vel[1] != 0 ||
                         scene->robot_vel[2] != 0 || scene->ball_vel[0] != 0 ||
                         scene->ball_vel[1] != 0);
    if (moving) {
        /* Motion blur: the mean of sub-frames spread evenly over the exposure. */
        cam->accum.setTo(cv::Scalar::all(0));
        const int n = c.blur_steps;
        for (int k = 0; k < n; k++) {
            draw(cam->canvas, c.exposure_s * ((k + 0.5) / n - 0.5));
            cv::add(cam->accum, cam->canvas, cam->accum, cv::noArray(), CV_32S);
        }
        cam->accum.convertTo(cam->canvas, CV_8U, 1.0 / n);
    } else {
        draw(cam->canvas, 0.0);
    }
    if (cam->lens)
        cv::remap(cam->canvas, cam->work, cam->map1, cam->map2, cv::INTER_LINEAR,
                  cv::BORDER_REPLICATE);
    else
        cam->canvas.copyTo(cam->work);
    if (c.blur_sigma_px > 0)
        cv::GaussianBlur(cam->work, cam->work, cv::Size(0, 0), c.blur_sigma_px, c.blur_sigma_px,
                         cv::BORDER_REPLICATE);
    /* The noise of (seed, frame): 64-bit words of splitmix64 at consecutive counters, four
     * 16-bit table indices each, in pixel order. */
    const bool noisy = !cam->noise_table.empty();
    const int16_t *nt = noisy ? cam->noise_table.data() : nullptr;
    const uint64_t noise_base = splitmix64(c.seed ^ splitmix64(frame));
    uint64_t word_at = 0, bits = 0;
    int left = 0;
    for (int v = 0; v < c.height; v++) {
        const uint8_t *src = cam->work.ptr<uint8_t>(v);
        const uint16_t *g = cam->gain.ptr<uint16_t>(v);
        uint8_t *dst = out + (size_t)v * stride;
        for (int i = 0; i < c.width * 3; i++) {
            int val = (src[i] * g[i / 3] + 128) >> 8;
            if (noisy) {
                if (left == 0) {
                    bits = splitmix64(noise_base + word_at++);
                    left = 4;
                }
                val += nt[bits & 0xffffu];
                bits >>= 16;
                left--;
            }
            dst[i] = (uint8_t)(val < 0 ? 0 : val > 255 ? 255 : val);
        }
    }
    if (c.jpeg_quality > 0) {
        /* What an MJPG camera sends: libjpeg's default YCbCr with 2x2 (4:2:0) chroma. */
        cv::Mat view(c.height, c.width, CV_8UC3, out, stride);
        cv::imencode(".jpg", view, cam->jpeg, {cv::IMWRITE_JPEG_QUALITY, c.jpeg_quality});
        cv::Mat dec = cv::imdecode(cam->jpeg, cv::IMREAD_COLOR);
        if (dec.size() == view.size())
            dec.copyTo(view);
    }
    return CAMERA_OK;
}

int camera_project(const camera_t *cam, double x, double y, double z, double *u, double *v)
{
    cv::Vec3d q = cam->R * (cv::Vec3d(x, y, z) - cam->C);
    if (q[2] <= 1e-6)
        return CAMERA_ERR_BEHIND;
    double xd, yd;
    distort(cam->cfg, q[0] / q[2], q[1] / q[2], &xd, &yd);
    *u = cam->cfg.focal_px * xd + cam->cx;
    *v = cam->cfg.focal_px * yd + cam->cy;
    return CAMERA_OK;
}

void camera_position(const camera_t *cam, double xyz[3])
{
    xyz[0] = cam->C[0];
    xyz[1] = cam->C[1];
    xyz[2] = cam->C[2];
}

void camera_model(const camera_t *cam, double K[4], double dist[5], double R[9], double t[3])
{
    const camera_config_t &c = cam->cfg;
    K[0] = K[1] = c.focal_px;
    K[2] = cam->cx;
    K[3] = cam->cy;
    dist[0] = c.k1;
    dist[1] = c.k2;
    dist[2] = c.p1;
    dist[3] = c.p2;
    dist[4] = c.k3;
    cv::Vec3d tt = -(cam->R * cam->C);
    for (int i = 0; i < 9; i++)
        R[i] = cam->R.val[i];
    for (int i = 0; i < 3; i++)
        t[i] = tt[i];
}

}  // extern "C"

extern "C" const char *camera_status_str(int status)
{
    switch (status) {
    case CAMERA_OK: return "ok";
    case CAMERA_ERR_ARG: return "a camera setting or argument out of range";
    case CAMERA_ERR_NOMEM: return "out of memory";
    case CAMERA_ERR_BEHIND: return "the point is behind the camera";
    default: return "not a camera status";
    }
}
