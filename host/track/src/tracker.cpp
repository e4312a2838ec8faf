/* drl-track's per-frame tracker: colour table, coarse masks, blobs, refined soft centroids,
 * the robot's patch pair and the ball (see track/track_tracker.h). */
#include "track/track_tracker.h"

#include "pose_fit.h"
#include "track_lut.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace {

bool hsv_in(const track_hsv_t &r, int h, int s, int v)
{
    bool hue = r.h_lo <= r.h_hi ? (h >= r.h_lo && h <= r.h_hi) : (h >= r.h_lo || h <= r.h_hi);
    return hue && s >= r.s_lo && s <= r.s_hi && v >= r.v_lo && v <= r.v_hi;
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

/* Geometric circle fit: least squares of the points' distances from the circle, by
 * Gauss-Newton from centre (*cx, *cy) and radius r0. Unlike the algebraic fit below, its radius
 * is not biased short on a short arc. r_weight > 0 adds r_weight (r - r0) as a residual, holding
 * the radius near r0 (10: practically at it). False when it does not converge to a circle. */
bool circle_fit_geometric(const std::vector<cv::Point2d> &pts, double r0, double *cx,
                          double *cy, double *r, double r_weight = 0)
{
    if (pts.size() < 3 || !(r0 > 0))
        return false;
    double x = *cx, y = *cy, rr = r0;
    for (int it = 0; it < 20; it++) {
        cv::Matx33d A = cv::Matx33d::zeros();
        cv::Vec3d g(0, 0, 0);
        for (const cv::Point2d &p : pts) {
            const double dx = p.x - x, dy = p.y - y, d = std::hypot(dx, dy);
            if (!(d > 1e-9))
                continue;
            const cv::Vec3d J(-dx / d, -dy / d, -1.0);
            A += J * J.t();
            g += (d - rr) * J;
        }
        A(2, 2) += r_weight * r_weight;
        g[2] += r_weight * r_weight * (rr - r0);
        cv::Vec3d step;
        if (!cv::solve(A, -g, step, cv::DECOMP_CHOLESKY))
            return false;
        x += step[0];
        y += step[1];
        rr += step[2];
        if (std::fabs(step[0]) + std::fabs(step[1]) + std::fabs(step[2]) < 1e-6)
            break;
    }
    if (!(rr > 0) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(rr))
        return false;
    *cx = x;
    *cy = y;
    *r = rr;
    return true;
}

/* Algebraic circle fit (Kasa): x^2 + y^2 + D x + E y + F = 0 in least squares, about the points'
 * mean for conditioning. False when the points give no circle. */
bool circle_fit(const std::vector<cv::Point2d> &pts, double *cx, double *cy, double *r)
{
    if (pts.size() < 3)
        return false;
    double mx = 0, my = 0;
    for (const cv::Point2d &p : pts) {
        mx += p.x;
        my += p.y;
    }
    mx /= (double)pts.size();
    my /= (double)pts.size();
    cv::Matx33d A = cv::Matx33d::zeros();
    cv::Vec3d rhs(0, 0, 0);
    for (const cv::Point2d &p : pts) {
        const double x = p.x - mx, y = p.y - my;
        const cv::Vec3d row(x, y, 1);
        A += row * row.t();
        rhs += -(x * x + y * y) * row;
    }
    cv::Vec3d sol;
    if (!cv::solve(A, rhs, sol, cv::DECOMP_CHOLESKY))
        return false;
    const double ox = -sol[0] / 2, oy = -sol[1] / 2, rr = ox * ox + oy * oy - sol[2];
    if (!(rr > 0))
        return false;
    *cx = mx + ox;
    *cy = my + oy;
    *r = std::sqrt(rr);
    return true;
}

}  // namespace

track_tracker_t::track_tracker_t(const track_config_t &cfg)
    : cfg_(cfg), geo_(cfg), pose_fit_(new track_pose_fit_t)
{
    std::string why;
    assert(track_config_check(&cfg, &why) == TRACK_OK);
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
    class_lut_.assign(n, 0);
    const track_hsv_t *ranges[3] = {&cfg_.ball, &cfg_.front, &cfg_.back};
    for (auto &w : likelihood_lut_)
        w.assign(n, 0);
    for (int i = 0; i < n; i++) {
        const cv::Vec3b &h = hsv.at<cv::Vec3b>(0, i);
        for (int k = 0; k < 3; k++)
            if (hsv_in(*ranges[k], h[0], h[1], h[2])) {
                class_lut_[i] |= (uint8_t)(1 << k);
                likelihood_lut_[k][i] = (uint8_t)std::lround(255 * soft_weight(*ranges[k], h[0], h[1], h[2]));
            }
    }
    const int s = cfg_.coarse_step;
    for (auto &m : coarse_)
        m.create((cfg_.height + s - 1) / s, (cfg_.width + s - 1) / s, CV_8U);
    build_reach();
    if (cfg_.morph_px > 1)
        open_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(cfg_.morph_px, cfg_.morph_px));
    grow_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5));
    for (auto &c : blobs_)
        c.reserve(64);
}

track_tracker_t::~track_tracker_t() = default;

/* Where the ball and the patches can be: the coarse cells whose ray meets the field, grown by
 * 0.1 m all round, at the ball's centre height or at the robot's top. What lies
 * beyond (the floor past the carpet, furniture, a person's clothing, a cable), whatever its
 * colour and size, is never a candidate and never crowds one out. The distance outside the
 * field is computed on a grid of 8 px and interpolated (to_field undistorts one point at a
 * time; a grid keeps a tracker's construction to milliseconds). */
void track_tracker_t::build_reach()
{
    const double margin = 0.1, L = 0.5 * FIELD_LENGTH, W = 0.5 * FIELD_WIDTH;
    const int g = 8, gc = (cfg_.width + g - 1) / g + 1, gr = (cfg_.height + g - 1) / g + 1;
    cv::Mat out(gr, gc, CV_32F);
    for (int r = 0; r < gr; r++)
        for (int c = 0; c < gc; c++) {
            double d = 1e3;
            for (double z : {cfg_.ball_height_m, cfg_.robot_top_height_m}) {
                const field_point_t p = geo_.to_field(c * g, r * g, z);
                if (std::isfinite(p.x) && std::isfinite(p.y))
                    d = std::min(d, std::max(std::fabs(p.x) - L, std::fabs(p.y) - W));
            }
            out.at<float>(r, c) = (float)std::min(d, 1e3);
        }
    const int s = cfg_.coarse_step;
    reach_mask_.create(coarse_[0].size(), CV_8U);
    for (int r = 0; r < reach_mask_.rows; r++)
        for (int c = 0; c < reach_mask_.cols; c++) {
            const double x = (double)c * s / g, y = (double)r * s / g;
            const int x0 = std::min((int)x, gc - 2), y0 = std::min((int)y, gr - 2);
            const double fx = x - x0, fy = y - y0;
            const double d = (1 - fy) * ((1 - fx) * out.at<float>(y0, x0) + fx * out.at<float>(y0, x0 + 1)) +
                             fy * ((1 - fx) * out.at<float>(y0 + 1, x0) + fx * out.at<float>(y0 + 1, x0 + 1));
            reach_mask_.at<uint8_t>(r, c) = d <= margin ? 0xff : 0;
        }
}

void track_tracker_t::coarse(const cv::Mat &bgr)
{
    const int s = cfg_.coarse_step;
    const uint8_t *lut = class_lut_.data();
    for (int r = 0; r < coarse_[0].rows; r++) {
        const uint8_t *src = bgr.ptr<uint8_t>(r * s);
        uint8_t *m0 = coarse_[0].ptr<uint8_t>(r), *m1 = coarse_[1].ptr<uint8_t>(r),
                *m2 = coarse_[2].ptr<uint8_t>(r);
        const uint8_t *in = reach_mask_.ptr<uint8_t>(r);
        for (int c = 0; c < coarse_[0].cols; c++) {
            uint8_t bits = lut[lut_index(src + 3 * c * s)] & in[c];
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

/* The colour-mixing model of a patch's edge pixels: P, the mean colour of the component's
 * pixels, and G, the per-channel median of the pixels around it that are of no tracked colour
 * (the robot's top). An edge pixel p holds the fraction a = (p - G).(P - G) / |P - G|^2 of
 * patch. All three channels count, so the full-resolution luminance carries the edge where a
 * camera's 4:2:0 chroma (half resolution) blurs the hue. Fills P and PG = P - G; returns
 * |P - G|^2, or 0 when there is too little around the patch to tell. */
double track_tracker_t::mixing_model(const cv::Mat &bgr, const cv::Rect &box, int best, double P[3],
                                     double PG[3])
{
    /* The component grown by 2 px: its blurred edge, never background. */
    component_ = (labels_ == best);
    cv::dilate(component_, component_grown_, grow_kernel_);
    const uint8_t *lut = class_lut_.data();
    int np = 0;
    for (auto &v : around_)
        v.clear();
    P[0] = P[1] = P[2] = 0;
    for (int r = 0; r < box.height; r++) {
        const int *lab = labels_.ptr<int>(r);
        const uint8_t *near = component_grown_.ptr<uint8_t>(r);
        const uint8_t *src = bgr.ptr<uint8_t>(box.y + r) + 3 * box.x;
        for (int k = 0; k < box.width; k++) {
            const uint8_t *q = src + 3 * k;
            if (lab[k] == best) {
                for (int ch = 0; ch < 3; ch++)
                    P[ch] += q[ch];
                np++;
            } else if (!near[k] && !lut[lut_index(q)]) { /* no tracked colour, not the edge */
                for (int ch = 0; ch < 3; ch++)
                    around_[ch].push_back(q[ch]);
            }
        }
    }
    if (np == 0 || around_[0].size() < 8)
        return 0;
    double pg2 = 0;
    for (int ch = 0; ch < 3; ch++) {
        P[ch] /= np;
        auto mid = around_[ch].begin() + (long)around_[ch].size() / 2;
        std::nth_element(around_[ch].begin(), mid, around_[ch].end());
        PG[ch] = P[ch] - *mid;
        pg2 += PG[ch] * PG[ch];
    }
    return pg2 > 400 ? pg2 : 0; /* colours 20 levels apart at least */
}

bool track_tracker_t::refine(const cv::Mat &bgr, int cls, const blob_t &b, double c[2],
                             double *area)
{
    if (b.box.width <= 0 || b.box.height <= 0)
        return false;
    const uint8_t *lut = class_lut_.data();
    window_mask_.create(b.box.height, b.box.width, CV_8U);
    for (int r = 0; r < b.box.height; r++) {
        const uint8_t *src = bgr.ptr<uint8_t>(b.box.y + r) + 3 * b.box.x;
        uint8_t *dst = window_mask_.ptr<uint8_t>(r);
        for (int k = 0; k < b.box.width; k++)
            dst[k] = (uint8_t)(-((lut[lut_index(src + 3 * k)] >> cls) & 1));
    }
    const cv::Mat *mask = &window_mask_;
    if (cfg_.morph_px > 1) {
        cv::morphologyEx(window_mask_, window_opened_, cv::MORPH_OPEN, open_kernel_, cv::Point(-1, -1), 1,
                         cv::BORDER_CONSTANT, cv::Scalar(0));
        mask = &window_opened_;
    }
    int n = cv::connectedComponentsWithStats(*mask, labels_, label_stats_, label_centroids_, 8,
                                             CV_32S);
    int best = -1, best_area = 0;
    for (int i = 1; i < n; i++) {
        int a = label_stats_.at<int>(i, cv::CC_STAT_AREA);
        if (a > best_area) {
            best_area = a;
            best = i;
        }
    }
    if (best < 0)
        return false;
    /* A patch cut by the image's edge is partly out of view: its centroid is biased, so a robot
     * with a patch on the image's outermost pixels is not reported. This is judged here at full
     * resolution, not on the coarse masks (whose last column or row is a pixel or two inside):
     * a robot half out of view, its top cut by the edge but both patches whole, still is. (A
     * ball there still is too.) */
    if (cls != TRACK_CLASS_BALL) {
        const int x0 = b.box.x + label_stats_.at<int>(best, cv::CC_STAT_LEFT),
                  y0 = b.box.y + label_stats_.at<int>(best, cv::CC_STAT_TOP),
                  x1 = x0 + label_stats_.at<int>(best, cv::CC_STAT_WIDTH),
                  y1 = y0 + label_stats_.at<int>(best, cv::CC_STAT_HEIGHT);
        if (x0 == 0 || y0 == 0 || x1 >= cfg_.width || y1 >= cfg_.height)
            return false;
    }
    last_window_ = b.box;
    last_label_ = best;
    /* Soft centroid over the component grown by one pixel: each pixel weighted by its colour
     * likelihood, so partly covered edge pixels count in part. */
    const int x0 = std::max(0, label_stats_.at<int>(best, cv::CC_STAT_LEFT) - 1),
              y0 = std::max(0, label_stats_.at<int>(best, cv::CC_STAT_TOP) - 1),
              x1 = std::min(b.box.width - 1, label_stats_.at<int>(best, cv::CC_STAT_LEFT) +
                                                 label_stats_.at<int>(best, cv::CC_STAT_WIDTH)),
              y1 = std::min(b.box.height - 1, label_stats_.at<int>(best, cv::CC_STAT_TOP) +
                                                  label_stats_.at<int>(best, cv::CC_STAT_HEIGHT));
    const uint8_t *wl = likelihood_lut_[cls].data();
    double sw = 0, su = 0, sv = 0;
    /* Patches: each pixel weighted by its fraction of patch colour (the mixing model); the
     * ball keeps the colour likelihood (around it the background is carpet, lines and the
     * robot, too mixed for one background colour: the model made its p95 worse). */
    double P[3] = {0, 0, 0}, PG[3] = {0, 0, 0};
    const double pg2 =
        cls == TRACK_CLASS_BALL ? 0 : mixing_model(bgr, b.box, best, P, PG);
    const double G[3] = {P[0] - PG[0], P[1] - PG[1], P[2] - PG[2]};
    for (int ch = 0; ch < 3; ch++) {
        mix_[cls].top_bgr[ch] = G[ch];
        mix_[cls].patch_minus_top[ch] = PG[ch];
    }
    mix_[cls].contrast2 = pg2;
    for (int r = y0; r <= y1; r++) {
        const int *lab0 = labels_.ptr<int>(r);
        const int *labm = labels_.ptr<int>(std::max(0, r - 1));
        const int *labp = labels_.ptr<int>(std::min(b.box.height - 1, r + 1));
        const uint8_t *src = bgr.ptr<uint8_t>(b.box.y + r) + 3 * b.box.x;
        for (int k = x0; k <= x1; k++) {
            const int km = std::max(0, k - 1), kp = std::min(b.box.width - 1, k + 1);
            if (lab0[k] != best && lab0[km] != best && lab0[kp] != best && labm[k] != best &&
                labp[k] != best)
                continue;
            const uint8_t *q = src + 3 * k;
            double w = wl[lut_index(q)];
            if (pg2 > 0) {
                const double a =
                    ((q[0] - G[0]) * PG[0] + (q[1] - G[1]) * PG[1] + (q[2] - G[2]) * PG[2]) / pg2;
                w = 255 * std::clamp(a, 0.0, 1.0);
            }
            sw += w;
            su += w * k;
            sv += w * r;
        }
    }
    if (sw > 0) {
        c[0] = b.box.x + su / sw;
        c[1] = b.box.y + sv / sw;
    } else {
        c[0] = b.box.x + label_centroids_.at<double>(best, 0);
        c[1] = b.box.y + label_centroids_.at<double>(best, 1);
    }
    *area = best_area;
    return true;
}

double track_tracker_t::px_per_m(double u, double v, double z, field_point_t *where) const
{
    field_point_t p = geo_.to_field(u, v, z);
    if (where)
        *where = p;
    return geo_.px_per_m(p.x, p.y, z);
}

/* Step 2 for the ball: the largest orange blob of about a ball's size there: its centroid in
 * ball_c, and the disc no patch takes pixels from in ball_avoid (u, v, radius px). */
void track_tracker_t::find_ball(const cv::Mat &bgr, track_result_t *out, double ball_c[2],
                                double ball_avoid[3])
{
    const double zb = cfg_.ball_height_m, hi = cfg_.area_tol[1];
    for (const blob_t &b : blobs_[0]) {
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
}

/* Steps 2 to 4 and 6 for the robot: the front/back pair of patch-sized blobs whose distance on the field fits
 * the patch distance (none near the ball's disc ball_avoid); its pose from their centroids,
 * then the pose fit. */
void track_tracker_t::find_robot(const cv::Mat &bgr, track_result_t *out,
                                 const double ball_avoid[3])
{
    const double z = cfg_.robot_top_height_m;
    const double lo = cfg_.area_tol[0], hi = cfg_.area_tol[1];
    candidates(TRACK_CLASS_FRONT, &blobs_[1], cfg_.min_patch_area_px);
    candidates(TRACK_CLASS_BACK, &blobs_[2], cfg_.min_patch_area_px);
    /* Patch candidates of a patch's size; their field points at the robot's top. */
    const double patch_m2 = cfg_.patch_size_m[0] * cfg_.patch_size_m[1];
    field_point_t pf_c[6], pb_c[6];
    bool ok_f[6] = {false}, ok_b[6] = {false};
    for (int cls = 1; cls <= 2; cls++) {
        std::vector<blob_t> &cv_ = blobs_[cls];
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
    for (size_t i = 0; i < blobs_[1].size() && i < 6; i++)
        for (size_t j = 0; j < blobs_[2].size() && j < 6; j++) {
            if (!ok_f[i] || !ok_b[j])
                continue;
            double d = std::hypot(pf_c[i].x - pb_c[j].x, pf_c[i].y - pb_c[j].y);
            if (std::fabs(d - D) > tol * D)
                continue;
            double score = blobs_[1][i].area + blobs_[2][j].area;
            if (score > best) {
                best = score;
                bf = &blobs_[1][i];
                bb = &blobs_[2][j];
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
                double th = std::atan2(dy, dx), mid[2] = {0.5 * (pf.x + pb.x), 0.5 * (pf.y + pb.y)};
                if (cfg_.pose_fit)
                    fit_pose(bgr, mid, &th); /* keeps mid and th when it cannot do better */
                out->robot_seen = 1;
                out->robot.theta = th;
                out->robot.x = mid[0] + cfg_.robot_centre_offset_m * std::cos(th);
                out->robot.y = mid[1] + cfg_.robot_centre_offset_m * std::sin(th);
            }
        }
    }
}

/* Steps 5 and 7 for the ball: its centre from its outline, the part clear of the robot's top when it
 * is next to it, then by the edges along rays; into the result in pixels and on the field. */
void track_tracker_t::place_ball(const cv::Mat &bgr, track_result_t *out, const double ball_c[2])
{
    const double zb = cfg_.ball_height_m;
    /* ball_fit_unhidden needs the ball's component: refine it again if patches came after. */
    double c[2] = {ball_c[0], ball_c[1]};
    bool near_top = false;
    if (out->robot_seen) {
        for (const blob_t &b : blobs_[0])
            if (b.box.contains(cv::Point((int)ball_c[0], (int)ball_c[1]))) {
                double a;
                if (refine(bgr, TRACK_CLASS_BALL, b, c, &a))
                    ball_fit_unhidden(*out, c, &near_top);
                break;
            }
    }
    /* Its outline's edges along rays from the centre; next to the robot's top only the rays
     * clear of the top, twice (the first centre of a half-hidden ball is off towards its
     * visible side). */
    if (cfg_.ball_fit) {
        if (!near_top)
            ball_fit_rays(bgr, c, nullptr);
        else if (ball_fit_rays(bgr, c, &ball_.top_poly))
            ball_fit_rays(bgr, c, &ball_.top_poly);
    }
    out->ball_px[0] = c[0];
    out->ball_px[1] = c[1];
    out->ball = geo_.to_field(c[0], c[1], zb);
}

int track_tracker_t::process(const cv::Mat &bgr, track_result_t *out)
{
    std::memset(out, 0, sizeof *out);
    if (bgr.type() != CV_8UC3 || bgr.cols != cfg_.width || bgr.rows != cfg_.height)
        return TRACK_ERR_MALFORMED;
    coarse(bgr);
    candidates(TRACK_CLASS_BALL, &blobs_[0], cfg_.min_ball_area_px);
    double ball_c[2] = {0, 0}, ball_avoid[3] = {0, 0, 0};
    find_ball(bgr, out, ball_c, ball_avoid);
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
    find_robot(bgr, out, ball_avoid);
    if (out->ball_seen)
        place_ball(bgr, out, ball_c);
    return TRACK_OK;
}

double track_tracker_t::ball_radius_px(const double c[2]) const
{
    const double zb = cfg_.ball_height_m;
    const field_point_t b = geo_.to_field(c[0], c[1], zb);
    double u0, v0, u1, v1;
    if (!std::isfinite(b.x) || !geo_.to_pixel(b.x, b.y, zb, &u0, &v0) ||
        !geo_.to_pixel(b.x + cfg_.ball_height_m, b.y, zb, &u1, &v1))
        return 0;
    return std::hypot(u1 - u0, v1 - v0);
}

bool track_tracker_t::ball_fit_unhidden(const track_result_t &r, double c[2], bool *near_top)
{
    *near_top = false;
    /* Only a ball within reach of the robot's top in the image can be hidden by it. */
    const double z = cfg_.robot_top_height_m;
    const double half = cfg_.robot_size_m / 2, ct = std::cos(r.robot.theta),
                 st = std::sin(r.robot.theta);
    std::vector<cv::Point2f> &poly = ball_.top_poly;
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
    const double r_px = ball_radius_px(c);
    if (!(r_px > 0))
        return false;
    if (cv::pointPolygonTest(poly, cv::Point2f((float)c[0], (float)c[1]), true) < -(r_px + 4))
        return false;
    *near_top = true;
    component_ = (labels_ == last_label_);
    cv::findContours(component_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (contours_.empty())
        return false;
    size_t best = 0;
    for (size_t i = 1; i < contours_.size(); i++)
        if (contours_[i].size() > contours_[best].size())
            best = i;
    /* Outline points more than 2.5 px outside the top's outline are the ball's own edge. */
    ball_.outline.clear();
    size_t hidden = 0;
    for (const cv::Point &p : contours_[best]) {
        cv::Point q = p + last_window_.tl();
        if (cv::pointPolygonTest(poly, cv::Point2f((float)q.x, (float)q.y), true) < -2.5)
            ball_.outline.emplace_back(q.x, q.y);
        else
            hidden++;
    }
    if (hidden == 0 || ball_.outline.size() < 10)
        return false;
    double cx, cy, rad;
    if (!circle_fit(ball_.outline, &cx, &cy, &rad))
        return false;
    /* Outline points are boundary pixel centres, about half a pixel inside the edge. */
    double R = rad + 0.5;
    if (std::fabs(R - r_px) > 0.35 * r_px)
        return false;
    c[0] = cx;
    c[1] = cy;
    return true;
}

/* Step 6 (src/pose_fit.h): the start pose refined by the rectangle fit, with the colours of
 * refine's mixing models as its prior. Keeps *mid and *theta (false) when the patches had no
 * model or the fit cannot do better. */
bool track_tracker_t::fit_pose(const cv::Mat &bgr, double mid[2], double *theta)
{
    const mix_model_t &f = mix_[TRACK_CLASS_FRONT], &b = mix_[TRACK_CLASS_BACK];
    if (!(f.contrast2 > 0 && b.contrast2 > 0))
        return false;
    /* Prior colours (rows G, Pf, Pb): a weak pull towards them keeps defined a colour the
     * frame hardly shows (a top almost covered by its patches). */
    double prior[3][3];
    for (int ch = 0; ch < 3; ch++) {
        prior[0][ch] = 0.5 * (f.top_bgr[ch] + b.top_bgr[ch]);
        prior[1][ch] = f.top_bgr[ch] + f.patch_minus_top[ch];
        prior[2][ch] = b.top_bgr[ch] + b.patch_minus_top[ch];
    }
    return pose_fit_->fit(bgr, cfg_, geo_, class_lut_.data(), prior, mid, theta);
}

/* The centre of a ball clear of the robot: on each of RAYS rays from the first centre, the
 * ball's edge is where the colour passes from the ball's (just inside the rim, on that ray) to
 * the background's (just outside, on that ray): the integral of the fraction of ball colour
 * along the ray, exact for any symmetric blur of the edge. A circle fitted to those edge points
 * (rays whose two colours are too alike dropped, then those far from the first fit) gives the
 * centre. Each ray has its own background, so carpet, a white line or the shadow's edge on one
 * side does not pull the centre as it pulls a centroid of thresholded pixels, nor does a colour
 * window that cuts the blurred rim. With `hide` (the robot's top in the image, for a ball next
 * to it), rays that come within 2.5 px of it are dropped and the circle is fitted geometrically
 * to the rest (at least 5). Keeps c (returning false) when too few rays are left or the circle
 * found is not the ball's size. */
bool track_tracker_t::ball_fit_rays(const cv::Mat &bgr, double c[2],
                                    const std::vector<cv::Point2f> *hide)
{
    const double R = ball_radius_px(c); /* expected radius, px */
    if (!(R > 2.5))
        return false;
    enum { RAYS = 32 };
    const double off_max = 35.0; /* grey levels off the background-ball line: a third colour */
    const double step = 0.5, in_lo = 0.35 * R, in_hi = std::max(0.35 * R + 1, R - 1.75),
                 out_lo = R + 1.75, out_hi = R + 3.5;
    auto sample = [&](double x, double y, double q[3]) {
        const int x0 = (int)std::floor(x), y0 = (int)std::floor(y);
        if (x0 < 0 || y0 < 0 || x0 + 1 >= bgr.cols || y0 + 1 >= bgr.rows)
            return false;
        const double fx = x - x0, fy = y - y0;
        const uint8_t *p0 = bgr.ptr<uint8_t>(y0) + 3 * x0, *p1 = bgr.ptr<uint8_t>(y0 + 1) + 3 * x0;
        for (int ch = 0; ch < 3; ch++)
            q[ch] = (1 - fy) * ((1 - fx) * p0[ch] + fx * p0[3 + ch]) +
                    fy * ((1 - fx) * p1[ch] + fx * p1[3 + ch]);
        return true;
    };
    std::vector<cv::Point2d> &edges = ball_.ray_edges;
    edges.clear();
    /* Whether the ray's sample at rho comes within 2.5 px of the robot's top (it would see the
     * top, not the ball's edge). */
    auto by_top = [&](double rho, double dx, double dy) {
        return hide && cv::pointPolygonTest(*hide, cv::Point2f((float)(c[0] + rho * dx),
                                                               (float)(c[1] + rho * dy)), true) > -2.5;
    };
    for (int k = 0; k < RAYS; k++) {
        const double a = 2 * M_PI * k / RAYS, dx = std::cos(a), dy = std::sin(a);
        if (by_top(out_hi, dx, dy) || by_top(in_hi, dx, dy))
            continue;
        double pin[3] = {0, 0, 0}, pout[3] = {0, 0, 0}, q[3] = {0, 0, 0};
        int nin = 0, nout = 0;
        bool ok = true;
        for (double rho = in_lo; rho <= in_hi + 1e-9 && ok; rho += step, nin++) {
            ok = sample(c[0] + rho * dx, c[1] + rho * dy, q);
            for (int ch = 0; ch < 3; ch++)
                pin[ch] += q[ch];
        }
        for (double rho = out_lo; rho <= out_hi + 1e-9 && ok; rho += step, nout++) {
            ok = sample(c[0] + rho * dx, c[1] + rho * dy, q);
            for (int ch = 0; ch < 3; ch++)
                pout[ch] += q[ch];
        }
        if (!ok || nin == 0 || nout == 0)
            continue;
        double D[3];
        for (int ch = 0; ch < 3; ch++) {
            pin[ch] /= nin;
            pout[ch] /= nout;
            D[ch] = pin[ch] - pout[ch];
        }
        const double d2 = D[0] * D[0] + D[1] * D[1] + D[2] * D[2];
        if (d2 < 40.0 * 40.0)
            continue; /* ball and background too alike on this ray */
        /* Edge radius = in_hi + integral over (in_hi, out_lo) of the ball fraction. */
        double edge = in_hi;
        for (double rho = in_hi + 0.5 * step; rho < out_lo; rho += step) {
            if (!sample(c[0] + rho * dx, c[1] + rho * dy, q)) {
                ok = false;
                break;
            }
            const double dq[3] = {q[0] - pout[0], q[1] - pout[1], q[2] - pout[2]};
            const double f = (dq[0] * D[0] + dq[1] * D[1] + dq[2] * D[2]) / d2;
            /* A colour off the line from background to ball is a third thing at the edge (a
             * white line's border just outside it): this ray cannot tell where the ball ends. */
            double off2 = 0;
            for (int ch = 0; ch < 3; ch++)
                off2 += (dq[ch] - f * D[ch]) * (dq[ch] - f * D[ch]);
            if (off2 > off_max * off_max) {
                ok = false;
                break;
            }
            edge += step * std::clamp(f, 0.0, 1.0);
        }
        if (!ok)
            continue;
        edges.emplace_back(c[0] + edge * dx, c[1] + edge * dy);
    }
    /* A circle through the edge points, twice: then without those more than 1 px off the first
     * circle. A clear ball: the algebraic fit, at least half the rays. Part of the outline
     * hidden: a geometric fit (an algebraic one's radius comes out short on a short arc, which
     * puts the centre too far out), at least 5 rays. (Holding the radius at the expected one
     * from the camera model was worse: the edges lie 5-13 % outside it, so the centre moved
     * away from the visible arc; pushing frames of ten cameras: p95 4.6 -> 7.2 mm.) */
    const size_t min_rays = hide ? 5 : RAYS / 2;
    double cx = c[0], cy = c[1], rad = 0;
    /* Part hidden, once 5 clear balls have been fitted: when the free fit's radius is more
     * than 5 % of the expected one off the clear balls' (their fitted radius over the expected
     * one is 1.05-1.13 on the cameras of drl-track-cameras: blur and the edge's colour mix
     * widen it), the arc was too short to fix both, and the fit is redone with the radius held
     * at theirs, so the arc fixes the centre alone. Pushing frames of 12 drive videos of six
     * cameras not tuned on: mean 1.60 -> 1.37 mm, p95 4.68 -> 3.97 (holding it always: 1.43,
     * 3.79, but a worse median and, moving balls being wider than still ones, a worse mean in
     * test_ball_half_hidden_by_the_top). */
    const bool radius_known = hide && ball_.radius_n >= 5;
    const double r_start = radius_known ? R * ball_.radius_ratio : R;
    auto fit = [&](const std::vector<cv::Point2d> &pts) {
        if (pts.size() < min_rays)
            return false;
        if (!hide)
            return circle_fit(pts, &cx, &cy, &rad);
        const double sx = cx, sy = cy;
        if (!circle_fit_geometric(pts, r_start, &cx, &cy, &rad))
            return false;
        if (!radius_known || std::fabs(rad - r_start) <= 0.05 * R)
            return true;
        cx = sx;
        cy = sy;
        return circle_fit_geometric(pts, r_start, &cx, &cy, &rad, 10.0);
    };
    if (!fit(edges))
        return false;
    const double cx0 = cx, cy0 = cy, rad0 = rad;
    ball_.ray_kept.clear();
    for (const cv::Point2d &p : edges)
        if (std::fabs(std::hypot(p.x - cx0, p.y - cy0) - rad0) < 1.0)
            ball_.ray_kept.push_back(p);
    if (!fit(ball_.ray_kept))
        return false;
    if (!(std::fabs(rad - R) < 0.35 * R) || std::hypot(cx - c[0], cy - c[1]) > 0.5 * R)
        return false;
    if (!hide) { /* the clear balls' radius ratio: the mean of the first 50, then a moving one */
        ball_.radius_n = std::min(ball_.radius_n + 1, 50);
        ball_.radius_ratio += (rad / R - ball_.radius_ratio) / ball_.radius_n;
    }
    c[0] = cx;
    c[1] = cy;
    return true;
}
