/* Colour windows from one frame with the robot and the ball on the field (see track/track_colours.h). */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "track/track_colours.h"
#include "track/track_geometry.h"

namespace {

struct blob_t {
    double u, v, area;
    int label;
    int hue_med;
};

/* Signed circular hue difference a - b in -90..89. */
int hdiff(int a, int b)
{
    int d = (a - b) % 180;
    if (d < -90)
        d += 180;
    if (d >= 90)
        d -= 180;
    return d;
}

bool hue_overlap(const track_hsv_t &a, const track_hsv_t &b)
{
    auto in = [](const track_hsv_t &r, int h) {
        return r.h_lo <= r.h_hi ? (h >= r.h_lo && h <= r.h_hi) : (h >= r.h_lo || h <= r.h_hi);
    };
    for (int h = 0; h < 180; h++)
        if (in(a, h) && in(b, h))
            return true;
    return false;
}

std::string window_str(const track_hsv_t &h)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%d, %d, %d, %d, %d, %d]", h.h_lo, h.h_hi, h.s_lo, h.s_hi,
                  h.v_lo, h.v_hi);
    return buf;
}

double pct(std::vector<int> v, double p)
{
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, (size_t)(p * (double)(v.size() - 1) + 0.5))];
}

/* What the frame shows: its HSV, the candidate pixels (saturated, on the field, unlike the
 * carpet), their components split by hue (labels, stats and centroids, row 0 the background),
 * the blobs and a summary of them for the messages. */
struct scene_t {
    cv::Mat hsv, cand, labels, stats, cents;
    std::vector<blob_t> blobs;
    int carpet_h = 0;
    std::string summary;
};

/* Core hue range (10th..90th percentile, relative to the blob's median) and the lower S, V
 * percentiles of a blob. */
struct core_t {
    int lo, hi; /* absolute hues, lo..hi going up (mod 180) */
    int s10, v10;
};

int fail_notfound(std::string *why, const std::string &m)
{
    if (why)
        *why = m;
    return TRACK_ERR_NOTFOUND;
}

/* Image pixels per metre along x at the image point (u, v) at height zz; 0 where it does not
 * project. */
double px_per_m_at(const track_geometry_t &geo, double u, double v, double zz)
{
    field_point_t p = geo.to_field(u, v, zz);
    double u0, v0, u1, v1;
    if (!geo.to_pixel(p.x, p.y, zz, &u0, &v0) || !geo.to_pixel(p.x + 0.01, p.y, zz, &u1, &v1))
        return 0.0;
    return std::hypot(u1 - u0, v1 - v0) / 0.01;
}

/* The field in the image: its border traced through the camera model, filled. */
cv::Mat field_mask(const track_geometry_t &geo, cv::Size size)
{
    std::vector<cv::Point> poly;
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < 40; i++) {
            double t = i / 40.0, u, v;
            const double *a = TRACK_CORNERS_M[k], *b = TRACK_CORNERS_M[(k + 1) % 4];
            if (geo.to_pixel(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), 0, &u, &v))
                poly.emplace_back((int)std::lround(u), (int)std::lround(v));
        }
    cv::Mat field = cv::Mat::zeros(size, CV_8U);
    cv::fillPoly(field, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
    return field;
}

/* The carpet's hue, the candidate pixels, and the candidates split into blobs by hue. False
 * when the field shows no coloured carpet. */
bool find_blobs(const cv::Mat &bgr, const cv::Mat &field, scene_t *sc)
{
    cv::Mat &hsv = sc->hsv;
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    /* The carpet's hue: median over the field's saturated pixels. */
    std::vector<int> hues;
    for (int r = 0; r < hsv.rows; r += 2)
        for (int c = 0; c < hsv.cols; c += 2) {
            const cv::Vec3b &p = hsv.at<cv::Vec3b>(r, c);
            if (field.at<uint8_t>(r, c) && p[1] > 50)
                hues.push_back(p[0]);
        }
    if (hues.size() < 100)
        return false;
    const int carpet_h = sc->carpet_h = (int)pct(hues, 0.5);
    cv::Mat &cand = sc->cand;
    cand = cv::Mat::zeros(bgr.size(), CV_8U);
    for (int r = 0; r < hsv.rows; r++)
        for (int c = 0; c < hsv.cols; c++) {
            const cv::Vec3b &p = hsv.at<cv::Vec3b>(r, c);
            if (field.at<uint8_t>(r, c) && p[1] >= 90 && p[2] >= 60 &&
                std::abs(hdiff(p[0], carpet_h)) > 15)
                cand.at<uint8_t>(r, c) = 255;
        }
    /* Touching blobs of different hues (the two patches, 3 px apart and blurred together) are
     * split first: candidate pixels go to the nearest peak of the hue histogram. */
    double hist[180] = {0}, sm[180];
    for (int r = 0; r < hsv.rows; r++)
        for (int c = 0; c < hsv.cols; c++)
            if (cand.at<uint8_t>(r, c))
                hist[hsv.at<cv::Vec3b>(r, c)[0]] += 1;
    for (int h = 0; h < 180; h++) {
        sm[h] = 0;
        for (int d = -3; d <= 3; d++)
            sm[h] += hist[(h + d + 180) % 180];
    }
    std::vector<int> peaks;
    for (int h = 0; h < 180; h++) {
        bool top = sm[h] >= 15;
        for (int d = -6; d <= 6 && top; d++)
            if (d != 0 && (sm[(h + d + 180) % 180] > sm[h] || (sm[(h + d + 180) % 180] == sm[h] && d < 0)))
                top = false;
        if (top)
            peaks.push_back(h);
    }
    cv::Mat &labels = sc->labels, &stats = sc->stats, &cents = sc->cents;
    labels = cv::Mat::zeros(bgr.size(), CV_32S);
    int n = 1;
    std::vector<int> stat_rows;
    cv::Mat all_stats(0, 5, CV_32S);
    for (size_t pk = 0; pk < peaks.size(); pk++) {
        cv::Mat m = cv::Mat::zeros(bgr.size(), CV_8U);
        for (int r = 0; r < hsv.rows; r++)
            for (int c = 0; c < hsv.cols; c++) {
                if (!cand.at<uint8_t>(r, c))
                    continue;
                const int h = hsv.at<cv::Vec3b>(r, c)[0];
                size_t best_p = 0;
                for (size_t q = 1; q < peaks.size(); q++)
                    if (std::abs(hdiff(h, peaks[q])) < std::abs(hdiff(h, peaks[best_p])))
                        best_p = q;
                if (best_p == pk)
                    m.at<uint8_t>(r, c) = 255;
            }
        cv::morphologyEx(m, m, cv::MORPH_OPEN,
                         cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
        cv::Mat lab, st, ce;
        int k = cv::connectedComponentsWithStats(m, lab, st, ce, 8, CV_32S);
        for (int i = 1; i < k; i++) {
            labels.setTo(n, lab == i);
            all_stats.push_back(st.row(i));
            cents.push_back(ce.row(i));
            n++;
        }
    }
    stats = cv::Mat::zeros(1, 5, CV_32S);
    if (!all_stats.empty())
        stats.push_back(all_stats);
    if (!cents.empty()) {
        cv::Mat c0 = cv::Mat::zeros(1, 2, CV_64F);
        c0.push_back(cents);
        cents = c0;
    }
    cand = labels > 0;
    /* A blob of mixed hues (a patch touching the ball's rim) is split by hue first. */
    std::vector<blob_t> &blobs = sc->blobs;
    for (int i = 1; i < n; i++) {
        int a = stats.at<int>(i, cv::CC_STAT_AREA);
        if (a < 15)
            continue;
        blob_t b{cents.at<double>(i, 0), cents.at<double>(i, 1), (double)a, i, 0};
        std::vector<int> h;
        for (int r = stats.at<int>(i, cv::CC_STAT_TOP);
             r < stats.at<int>(i, cv::CC_STAT_TOP) + stats.at<int>(i, cv::CC_STAT_HEIGHT); r++)
            for (int c = stats.at<int>(i, cv::CC_STAT_LEFT);
                 c < stats.at<int>(i, cv::CC_STAT_LEFT) + stats.at<int>(i, cv::CC_STAT_WIDTH); c++)
                if (labels.at<int>(r, c) == i)
                    h.push_back((hsv.at<cv::Vec3b>(r, c)[0] - carpet_h + 270) % 180);
        b.hue_med = ((int)pct(h, 0.5) + carpet_h + 90) % 180;
        blobs.push_back(b);
    }
    char buf[512];
    int len = std::snprintf(buf, sizeof buf, "%zu coloured blob(s) on the field (carpet hue %d)",
                            blobs.size(), carpet_h);
    for (size_t i = 0; i < blobs.size() && i < 6 && len > 0 && len < (int)sizeof buf - 64; i++)
        len += std::snprintf(buf + len, sizeof buf - (size_t)len, "%s(%.0f, %.0f) px %.0f px hue %d",
                             i == 0 ? ": " : ", ", blobs[i].u, blobs[i].v, blobs[i].area,
                             blobs[i].hue_med);
    sc->summary = buf;
    return true;
}

/* The blobs the user's pixels are on (pick: front, back, ball): the blob under the pixel, else
 * the nearest within 12 px (a click a little off a small patch). No search, no assumption
 * about the heading. */
int pick_given(const cv::Mat &bgr, const scene_t &sc, const double (*at_px)[2], int pick[3],
               std::string *why)
{
    const std::vector<blob_t> &blobs = sc.blobs;
    const cv::Mat &labels = sc.labels;
    const std::string &buf = sc.summary;
    auto failmsg = [&](const std::string &m) { return fail_notfound(why, m); };
    const char *what[3] = {"front patch", "back patch", "ball"};
    for (int k = 0; k < 3; k++) {
        const double u = at_px[k][0], v = at_px[k][1];
        if (!std::isfinite(u) || !std::isfinite(v) || u < 0 || v < 0 || u > bgr.cols - 1 ||
            v > bgr.rows - 1) {
            if (why)
                *why = std::string("colour sampling: the ") + what[k] +
                       "'s pixel is outside the image";
            return TRACK_ERR_ARG;
        }
        pick[k] = -1;
        const int lab = labels.at<int>((int)std::lround(v), (int)std::lround(u));
        double near = 12;
        for (size_t i = 0; i < blobs.size(); i++) {
            if (blobs[i].label == lab) {
                pick[k] = (int)i;
                break;
            }
            const double d = std::hypot(blobs[i].u - u, blobs[i].v - v);
            if (d < near) {
                near = d;
                pick[k] = (int)i;
            }
        }
        if (pick[k] < 0) {
            char m[160];
            std::snprintf(m, sizeof m, "colour sampling: no coloured blob at (%.0f, %.0f) px "
                          "for the %s: ", u, v, what[k]);
            return failmsg(std::string(m) + buf);
        }
        for (int j = 0; j < k; j++)
            if (pick[j] == pick[k])
                return failmsg(std::string("colour sampling: the ") + what[j] + " and the " +
                               what[k] + " are the same blob: " + buf);
    }
    return TRACK_OK;
}

/* The robot's patches by search (*bi front, *bj back): the pair of patch-sized blobs at the
 * patch distance with hues apart, the front the one nearer the goal. */
int find_robot(const track_config_t &cfg, const track_geometry_t &geo, const scene_t &sc,
               int *bi, int *bj, std::string *why)
{
    const std::vector<blob_t> &blobs = sc.blobs;
    const std::string &buf = sc.summary;
    const double z = cfg.robot_top_height_m;
    const double patch_m2 = cfg.patch_size_m[0] * cfg.patch_size_m[1];
    double best = 1e9;
    /* Why no pair, when there is none: a pair at the patch distance whose hues are too close,
     * or whose sizes are not a patch's. */
    std::string near_miss;
    for (size_t i = 0; i < blobs.size(); i++)
        for (size_t j = 0; j < blobs.size(); j++) {
            if (i == j)
                continue;
            const blob_t &a = blobs[i], &b = blobs[j];
            field_point_t pa = geo.to_field(a.u, a.v, z), pb = geo.to_field(b.u, b.v, z);
            if (pa.x <= pb.x)
                continue; /* front (a) is the one nearer the goal */
            double d = std::hypot(pa.x - pb.x, pa.y - pb.y);
            double err = std::fabs(d - cfg.patch_distance_m) / cfg.patch_distance_m;
            if (!(err < cfg.patch_distance_tol))
                continue;
            double ka = px_per_m_at(geo, a.u, a.v, z), kb = px_per_m_at(geo, b.u, b.v, z);
            char m[240];
            if (a.area < 0.3 * patch_m2 * ka * ka || a.area > 3 * patch_m2 * ka * ka ||
                b.area < 0.3 * patch_m2 * kb * kb || b.area > 3 * patch_m2 * kb * kb) {
                std::snprintf(m, sizeof m, "; the blobs at (%.0f, %.0f) and (%.0f, %.0f) px are "
                              "%.0f mm apart, but %.0f and %.0f px where a patch is about %.0f px",
                              a.u, a.v, b.u, b.v, 1000 * d, a.area, b.area, patch_m2 * ka * ka);
                near_miss = m;
                continue;
            }
            if (std::abs(hdiff(a.hue_med, b.hue_med)) < 12) {
                std::snprintf(m, sizeof m, "; the blobs at (%.0f, %.0f) and (%.0f, %.0f) px are "
                              "%.0f mm apart, but their hues (%d and %d) are too close to tell "
                              "the patches apart: use patch colours further apart in hue",
                              a.u, a.v, b.u, b.v, 1000 * d, a.hue_med, b.hue_med);
                near_miss = m;
                continue;
            }
            if (err < best) {
                best = err;
                *bi = (int)i;
                *bj = (int)j;
            }
        }
    if (*bi < 0)
        return fail_notfound(why, std::string("colour sampling: no pair of patch-sized blobs about ") +
                       std::to_string((int)std::lround(1000 * cfg.patch_distance_m)) +
                       " mm apart: " + buf + near_miss +
                       ". Put the robot on the field facing the goal, fully in view, in even "
                       "light, and the ball away from it, or say where they are (drl-track "
                       "--colours-at or --click-colours).");
    return TRACK_OK;
}

/* The ball by search (*ball): the blob other than the patches nearest a ball's size there
 * (within a factor of 3). */
int find_ball(const track_config_t &cfg, const track_geometry_t &geo, const scene_t &sc,
              int bi, int bj, int *ball, std::string *why)
{
    const std::vector<blob_t> &blobs = sc.blobs;
    const std::string &buf = sc.summary;
    const double zb = cfg.ball_height_m;
    double ball_best = 1e9;
    for (size_t i = 0; i < blobs.size(); i++) {
        if ((int)i == bi || (int)i == bj)
            continue;
        double k = px_per_m_at(geo, blobs[i].u, blobs[i].v, zb), expect = M_PI * std::pow(zb * k, 2);
        double e = std::fabs(std::log(blobs[i].area / expect));
        if (e < std::log(3.0) && e < ball_best) {
            ball_best = e;
            *ball = (int)i;
        }
    }
    if (*ball < 0)
        return fail_notfound(why, std::string("colour sampling: found the robot but no ball-sized blob: ") +
                       buf + ". Put the ball on the field, in view, away from the robot, or "
                       "say where it is (drl-track --colours-at or --click-colours).");
    return TRACK_OK;
}

/* A blob's core_t, over its core (core: the candidates eroded by two pixels) when that has
 * 10 pixels or more, else over the whole blob. */
core_t core_of(const scene_t &sc, const cv::Mat &core, const blob_t &b)
{
    const cv::Mat &stats = sc.stats, &labels = sc.labels, &hsv = sc.hsv;
    std::vector<int> h, sat, val;
    const int i = b.label;
    int n_core = 0;
    const int r0 = stats.at<int>(i, cv::CC_STAT_TOP), r1 = r0 + stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const int c0 = stats.at<int>(i, cv::CC_STAT_LEFT), c1 = c0 + stats.at<int>(i, cv::CC_STAT_WIDTH);
    for (int r = r0; r < r1; r++)
        for (int c = c0; c < c1; c++)
            n_core += labels.at<int>(r, c) == i && core.at<uint8_t>(r, c);
    const bool use_core = n_core >= 10;
    for (int r = r0; r < r1; r++)
        for (int c = c0; c < c1; c++)
            if (labels.at<int>(r, c) == i && (!use_core || core.at<uint8_t>(r, c))) {
                const cv::Vec3b &p = hsv.at<cv::Vec3b>(r, c);
                h.push_back(hdiff(p[0], b.hue_med));
                sat.push_back(p[1]);
                val.push_back(p[2]);
            }
    core_t k;
    k.lo = ((b.hue_med + (int)pct(h, 0.1)) % 180 + 180) % 180;
    k.hi = ((b.hue_med + (int)pct(h, 0.9)) % 180 + 180) % 180;
    k.s10 = (int)pct(sat, 0.1);
    k.v10 = (int)pct(val, 0.1);
    return k;
}

/* The HSV windows (w: front, back, ball) around the cores (cores[3]: the carpet's). Refuses
 * cores whose hues overlap. */
int windows_of(const core_t cores[4], track_hsv_t w[3], std::string *why)
{
    auto failmsg = [&](const std::string &m) { return fail_notfound(why, m); };
    const char *names[4] = {"front patch", "back patch", "ball", "carpet"};
    auto span = [](const core_t &k) { return ((k.hi - k.lo) % 180 + 180) % 180; };
    /* Forward hue distance from a to b (0..179). */
    auto fwd = [](int a, int b) { return ((b - a) % 180 + 180) % 180; };
    for (int i = 0; i < 3; i++) {
        /* Up to 10 hue units beyond the core on each side, but at most half-way to the nearest
         * other core (or the carpet). Letting neighbours' margins overlap instead (up to the
         * other core) halved the ball's p95 error on the lab camera, where half-way cuts its
         * yellow side short, but merged the ball's rim with a yellow front patch when the robot
         * pushed it (worst ball error 5.7 mm over a pushing video): kept half-way. */
        int m_hi = 10, m_lo = 10;
        for (int j = 0; j < 4; j++) {
            if (j == i)
                continue;
            int d_hi = fwd(cores[i].hi, cores[j].lo), d_lo = fwd(cores[j].hi, cores[i].lo);
            /* Overlapping cores: j starts inside i or i starts inside j. */
            if (fwd(cores[i].lo, cores[j].lo) <= span(cores[i]) ||
                fwd(cores[j].lo, cores[i].lo) <= span(cores[j])) {
                char msg[200];
                std::snprintf(msg, sizeof msg,
                              "colour sampling: the %s and the %s hues overlap (%d..%d and "
                              "%d..%d in OpenCV hue 0..179): the tracker could not tell them "
                              "apart; use colours further apart in hue",
                              names[i], names[j], cores[i].lo, cores[i].hi, cores[j].lo,
                              cores[j].hi);
                return failmsg(msg);
            }
            m_hi = std::min(m_hi, (d_hi - 1) / 2);
            m_lo = std::min(m_lo, (d_lo - 1) / 2);
        }
        w[i].h_lo = (cores[i].lo - std::max(0, m_lo) + 180) % 180;
        w[i].h_hi = (cores[i].hi + std::max(0, m_hi)) % 180;
        /* Saturation and value drop at blurred edges and in shadow: generous lower bounds
         * (40 % of the patch's own darker pixels in the still frame), but not below V 30, where
         * hue is mostly noise. With centroids alone a floor of 60 was better on the lab camera
         * (robot p95 0.8 mm against 1.2 with V >= 46: dark rim pixels biased them); with the
         * pose fit the floor changes nothing there (its windows start at V 60 or more anyway),
         * and on a dim camera with a deep shadow a floor of 60 lost the robot where the light
         * is lowest (the blue patch at V 35-45): test_robot_in_deep_shadow_is_seen. */
        w[i].s_lo = std::max(50, cores[i].s10 / 2);
        w[i].s_hi = 255;
        w[i].v_lo = std::max(30, (int)(0.4 * cores[i].v10));
        w[i].v_hi = 255;
    }
    return TRACK_OK;
}

}  // namespace

int track_sample_colours(const cv::Mat &bgr, track_config_t *cfg, std::string *report,
                         std::string *why)
{
    return track_sample_colours_at(bgr, cfg, nullptr, report, why);
}

int track_sample_colours_at(const cv::Mat &bgr, track_config_t *cfg, const double (*at_px)[2],
                            std::string *report, std::string *why)
{
    if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols != cfg->width || bgr.rows != cfg->height) {
        if (why)
            *why = "colour sampling needs a BGR frame of the calibrated size";
        return TRACK_ERR_MALFORMED;
    }
    track_geometry_t geo(*cfg);
    scene_t sc;
    if (!find_blobs(bgr, field_mask(geo, bgr.size()), &sc))
        return fail_notfound(why, "colour sampling: the field has no coloured carpet to tell objects from");
    const std::vector<blob_t> &blobs = sc.blobs;
    const int carpet_h = sc.carpet_h;
    const std::string &buf = sc.summary;
    const double z = cfg->robot_top_height_m;
    int bi = -1, bj = -1, ball = -1, st;
    if (at_px) {
        int pick[3];
        st = pick_given(bgr, sc, at_px, pick, why);
        bi = pick[0];
        bj = pick[1];
        ball = pick[2];
    } else {
        st = find_robot(*cfg, geo, sc, &bi, &bj, why);
        if (st == TRACK_OK)
            st = find_ball(*cfg, geo, sc, bi, bj, &ball, why);
    }
    if (st != TRACK_OK)
        return st;
    /* Windows from each blob's pixels. */
    /* Each blob's core (eroded by two pixels): its blurred rim, and with 4:2:0 chroma a band
     * two pixels wide, mixes in the carpet's colour (orange on green turns yellow). */
    cv::Mat core;
    cv::erode(sc.cand, core, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    const core_t cores[4] = {core_of(sc, core, blobs[(size_t)bi]),
                             core_of(sc, core, blobs[(size_t)bj]),
                             core_of(sc, core, blobs[(size_t)ball]),
                             core_t{(carpet_h + 172) % 180, (carpet_h + 8) % 180, 0, 0}};
    track_hsv_t w[3];
    if ((st = windows_of(cores, w, why)) != TRACK_OK)
        return st;
    track_hsv_t wf = w[0], wb = w[1], wball = w[2];
    struct named_t {
        const char *name;
        const track_hsv_t *w;
    } all[3] = {{"front patch", &wf}, {"back patch", &wb}, {"ball", &wball}};
    for (int i = 0; i < 3; i++) {
        track_hsv_t carpet{carpet_h, carpet_h, 0, 255, 0, 255};
        if (hue_overlap(*all[i].w, carpet))
            return fail_notfound(why, std::string("colour sampling: the ") + all[i].name +
                           " hue window takes in the carpet's hue");
    }
    field_point_t pa = geo.to_field(blobs[(size_t)bi].u, blobs[(size_t)bi].v, z),
                  pb = geo.to_field(blobs[(size_t)bj].u, blobs[(size_t)bj].v, z);
    const double dist = std::hypot(pa.x - pb.x, pa.y - pb.y);
    cfg->front = wf;
    cfg->back = wb;
    cfg->ball = wball;
    cfg->patch_distance_m = dist;
    if (report) {
        char r[1200];
        std::snprintf(r, sizeof r,
                      "%s; front patch at (%.0f, %.0f) px, %.0f px, hsv_front %s; back patch at "
                      "(%.0f, %.0f) px, %.0f px, hsv_back %s; ball at (%.0f, %.0f) px, %.0f px, "
                      "hsv_ball %s; patch distance %.1f mm",
                      buf.c_str(), blobs[(size_t)bi].u, blobs[(size_t)bi].v, blobs[(size_t)bi].area,
                      window_str(wf).c_str(), blobs[(size_t)bj].u, blobs[(size_t)bj].v,
                      blobs[(size_t)bj].area, window_str(wb).c_str(), blobs[(size_t)ball].u,
                      blobs[(size_t)ball].v, blobs[(size_t)ball].area, window_str(wball).c_str(),
                      1000 * dist);
        *report = r;
    }
    return TRACK_OK;
}
