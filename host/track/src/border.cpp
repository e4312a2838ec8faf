/* The border as four fitted lines: see border.h. */
#include "border.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace {

/* A line n . p = c with unit normal n. */
struct line_t {
    cv::Point2d n;
    double c;
    double votes;
};

bool meet(const line_t &a, const line_t &b, cv::Point2d *p)
{
    const double den = a.n.x * b.n.y - a.n.y * b.n.x;
    if (std::fabs(den) < 1e-6)
        return false;
    *p = cv::Point2d((a.c * b.n.y - b.c * a.n.y) / den, (a.n.x * b.c - b.n.x * a.c) / den);
    return true;
}

/* Angle between two lines' directions, 0..pi/2. */
double angle_between(const line_t &a, const line_t &b)
{
    return std::acos(std::min(1.0, std::fabs(a.n.dot(b.n))));
}

/* The fraction of the segment p..q (inside the image) the mask covers; *inside its length in
 * the image. Points off the image are not counted either way: a side cut by the image's edge
 * for a few pixels is judged by what is in view. */
double cover(const cv::Mat &near, cv::Point2d p, cv::Point2d q, double *inside)
{
    const double L = cv::norm(q - p);
    const int n = std::max(8, (int)(L / 2));
    int in = 0, on = 0;
    for (int i = 0; i <= n; i++) {
        /* The ends (a tenth each) hold the corners, where the other side's line lies. */
        const double t = 0.1 + 0.8 * i / n;
        const cv::Point2d s = p + t * (q - p);
        const int x = (int)std::lround(s.x), y = (int)std::lround(s.y);
        if (x < 0 || y < 0 || x >= near.cols || y >= near.rows)
            continue;
        in++;
        on += near.at<uint8_t>(y, x) != 0;
    }
    *inside = L * 0.8 * in / (n + 1);
    return in > 0 ? (double)on / in : 0.0;
}

/* Least squares refit of a line on the mask pixels within tol of it and between its ends
 * (the corners p, q), Huber-like: twice, the second time within tol / 2 of the first fit. */
void refit(const cv::Mat &mask, line_t *l, cv::Point2d p, cv::Point2d q, double tol)
{
    const cv::Point2d d = (q - p) * (1.0 / std::max(1e-9, cv::norm(q - p)));
    const double L = cv::norm(q - p);
    for (int pass = 0; pass < 2; pass++) {
        std::vector<cv::Point2f> pts;
        for (double t = 0.08 * L; t <= 0.92 * L; t += 1.0)
            for (double s = -tol; s <= tol; s += 1.0) {
                const cv::Point2d c = p + t * d;
                const cv::Point2d on = c - (l->n.dot(c) - l->c) * l->n + s * l->n;
                const int x = (int)std::lround(on.x), y = (int)std::lround(on.y);
                if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uint8_t>(y, x))
                    pts.emplace_back((float)x, (float)y);
            }
        if (pts.size() < 20)
            return;
        cv::Vec4f f;
        cv::fitLine(pts, f, cv::DIST_HUBER, 0, 0.01, 0.01);
        cv::Point2d n(-f[1], f[0]);
        if (n.dot(l->n) < 0)
            n = -n;
        l->n = n;
        l->c = n.dot(cv::Point2d(f[2], f[3]));
        tol *= 0.5;
    }
}

/* Strongest Hough lines, one per peak (others within a few pixels and degrees dropped). */
std::vector<line_t> candidates(const cv::Mat &mask, int min_votes)
{
    std::vector<cv::Vec3f> raw;
    cv::HoughLines(mask, raw, 1, CV_PI / 360, min_votes, 0, 0, 0, CV_PI);
    std::sort(raw.begin(), raw.end(), [](const cv::Vec3f &a, const cv::Vec3f &b) {
        return a[2] > b[2];
    });
    std::vector<line_t> out;
    for (const cv::Vec3f &h : raw) {
        line_t l{cv::Point2d(std::cos(h[1]), std::sin(h[1])), h[0], h[2]};
        bool dup = false;
        for (const line_t &o : out) {
            /* Same line if nearly parallel and close where it crosses the image. */
            if (angle_between(l, o) > 3 * CV_PI / 180)
                continue;
            const double sgn = l.n.dot(o.n) > 0 ? 1 : -1;
            if (std::fabs(l.c - sgn * o.c) < 6) {
                dup = true;
                break;
            }
        }
        if (!dup)
            out.push_back(l);
        if (out.size() >= 40)
            break;
    }
    return out;
}

}  // namespace

bool track_border_find(const cv::Mat &mask, cv::Point2d corners[4], std::string *found)
{
    const int W = mask.cols, H = mask.rows;
    const int min_votes = std::max(20, std::min(W, H) / 10);
    std::vector<line_t> ls = candidates(mask, min_votes);
    cv::Mat near;
    cv::dilate(mask, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
    /* Pairs of roughly parallel lines (perspective and a barrel lens turn opposite sides by
     * up to about 30 degrees against each other) well apart. */
    struct pair_t { int a, b; };
    std::vector<pair_t> pairs;
    for (int i = 0; i < (int)ls.size(); i++)
        for (int j = i + 1; j < (int)ls.size(); j++)
            if (angle_between(ls[i], ls[j]) < 30 * CV_PI / 180) {
                cv::Point2d m(W / 2.0, H / 2.0);
                const double di = ls[i].n.dot(m) - ls[i].c, dj = ls[j].n.dot(m) - ls[j].c;
                const double sgn = ls[i].n.dot(ls[j].n) > 0 ? 1 : -1;
                if (std::fabs(di - sgn * dj) > 20)
                    pairs.push_back({i, j});
            }
    double best = 0, best_any = 0, best_any_ratio = 0, best_any_min = 0;
    cv::Point2d best_q[4];
    const double slack = 0.08 * std::max(W, H);
    for (size_t pi = 0; pi < pairs.size(); pi++)
        for (size_t pj = pi + 1; pj < pairs.size(); pj++) {
            const line_t *A[2] = {&ls[pairs[pi].a], &ls[pairs[pi].b]};
            const line_t *B[2] = {&ls[pairs[pj].a], &ls[pairs[pj].b]};
            if (angle_between(*A[0], *B[0]) < 50 * CV_PI / 180)
                continue;
            /* Corners in order round the quadrilateral: A0B0, B0A1, A1B1, B1A0. */
            cv::Point2d q[4];
            if (!meet(*A[0], *B[0], &q[0]) || !meet(*A[1], *B[0], &q[1]) ||
                !meet(*A[1], *B[1], &q[2]) || !meet(*A[0], *B[1], &q[3]))
                continue;
            bool ok = true;
            for (int k = 0; k < 4 && ok; k++)
                ok = q[k].x > -slack && q[k].y > -slack && q[k].x < W - 1 + slack &&
                     q[k].y < H - 1 + slack;
            if (!ok)
                continue;
            double len[4], cov[4], in_len[4], total = 0, cmin = 1;
            for (int k = 0; k < 4; k++) {
                len[k] = cv::norm(q[(k + 1) % 4] - q[k]);
                cov[k] = cover(near, q[k], q[(k + 1) % 4], &in_len[k]);
                total += cov[k] * in_len[k];
                cmin = std::min(cmin, cov[k]);
            }
            /* Sides 0 and 2 lie on the B lines, 1 and 3 on the A lines. */
            const double sa = 0.5 * (len[0] + len[2]), sb = 0.5 * (len[1] + len[3]);
            const double ratio = std::max(sa, sb) / std::max(1e-9, std::min(sa, sb));
            if (total > best_any) {
                best_any = total;
                best_any_ratio = ratio;
                best_any_min = cmin;
            }
            if (cmin < 0.4 || ratio < 1.15 || ratio > 2.4 || std::min(sa, sb) < 20)
                continue;
            if (total > best) {
                best = total;
                std::copy(q, q + 4, best_q);
            }
        }
    if (best <= 0) {
        if (found) {
            char buf[300];
            if (best_any > 0)
                std::snprintf(buf, sizeof buf,
                              "%zu line candidate(s); the best four enclose a quadrilateral "
                              "whose least covered side is %.0f%% line (>= 40%% needed) and whose "
                              "sides are %.2f : 1 (a field is about 1.5 : 1)",
                              ls.size(), 100 * best_any_min, best_any_ratio);
            else
                std::snprintf(buf, sizeof buf, "%zu line candidate(s), no four of them forming a "
                                               "quadrilateral in the image", ls.size());
            *found = buf;
        }
        return false;
    }
    /* Least squares on each side's own pixels, then the corners again. */
    line_t side[4];
    for (int k = 0; k < 4; k++) {
        const cv::Point2d p = best_q[k], r = best_q[(k + 1) % 4], d = r - p;
        cv::Point2d n(-d.y, d.x);
        n *= 1.0 / cv::norm(n);
        side[k] = line_t{n, n.dot(p), 0};
        refit(mask, &side[k], p, r, 4.0);
    }
    cv::Point2d q[4];
    for (int k = 0; k < 4; k++)
        if (!meet(side[(k + 3) % 4], side[k], &q[k]))
            q[k] = best_q[k];
    /* Image order: the corner of least u + v first, then clockwise as seen on the screen (v
     * down), which is TL, TR, BR, BL for any field turned less than 45 degrees. */
    double area2 = 0;
    int first = 0;
    for (int k = 0; k < 4; k++) {
        area2 += q[k].x * q[(k + 1) % 4].y - q[(k + 1) % 4].x * q[k].y;
        if (q[k].x + q[k].y < q[first].x + q[first].y)
            first = k;
    }
    for (int k = 0; k < 4; k++)
        corners[k] = q[(first + (area2 > 0 ? k : 4 - k)) % 4];
    if (found) {
        char buf[120];
        std::snprintf(buf, sizeof buf, "%zu line candidate(s)", ls.size());
        *found = buf;
    }
    return true;
}
