/* Field calibration from one frame: border lines -> corners -> homography -> camera centre. */
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "track/track.h"

namespace {

bool fail(std::string *why, const char *msg)
{
    if (why)
        *why = msg;
    return false;
}

/* Bilinear sample of a CV_32F image; 0 outside. */
float sample(const cv::Mat &img, double x, double y)
{
    int x0 = (int)std::floor(x), y0 = (int)std::floor(y);
    if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows)
        return 0.f;
    float fx = (float)(x - x0), fy = (float)(y - y0);
    const float *r0 = img.ptr<float>(y0), *r1 = img.ptr<float>(y0 + 1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

/* Line through the centre of a white border line near the side a-b (outer-edge estimates),
 * as (point, unit direction). `inward` points into the field. Samples skip the ends (corners)
 * and the middle (centre line on long sides, goal box on short sides). */
bool fit_side(const cv::Mat &white, cv::Point2d a, cv::Point2d b, cv::Point2d inward,
              double scan_px, cv::Vec4f *line)
{
    std::vector<cv::Point2f> pts;
    const int N = 48;
    for (int i = 0; i <= N; i++) {
        double t = 0.1 + 0.8 * i / N;
        if (t > 0.38 && t < 0.62)
            continue;
        cv::Point2d p = a + t * (b - a);
        double sw = 0, sws = 0;
        for (double s = -0.5 * scan_px; s <= scan_px; s += 0.25) {
            double w = sample(white, p.x + s * inward.x, p.y + s * inward.y);
            sw += w;
            sws += w * s;
        }
        if (sw > 1.0) {
            double s = sws / sw;
            pts.emplace_back((float)(p.x + s * inward.x), (float)(p.y + s * inward.y));
        }
    }
    if (pts.size() < 12)
        return false;
    cv::fitLine(pts, *line, cv::DIST_HUBER, 0, 0.01, 0.01);
    return true;
}

bool intersect(const cv::Vec4f &l1, const cv::Vec4f &l2, cv::Point2d *out)
{
    double d1x = l1[0], d1y = l1[1], d2x = l2[0], d2y = l2[1];
    double den = d1x * d2y - d1y * d2x;
    if (std::fabs(den) < 1e-6)
        return false;
    double px = l2[2] - l1[2], py = l2[3] - l1[3];
    double t = (px * d2y - py * d2x) / den;
    *out = cv::Point2d(l1[2] + t * d1x, l1[3] + t * d1y);
    return true;
}

}  // namespace

int track_camera_from_homography(const cv::Matx33d &H, int width, int height,
                                 double camera_height_m, double xyz[3], double *focal_px)
{
    /* With the principal point at the image centre and square pixels, K^-1 H = lambda [r1 r2 t]
     * for a focal length f; the camera centre is -R^T t. Its height grows with f (the f / height
     * ambiguity of a camera looking down), so f is found by bisection on the given height. */
    const cv::Matx33d T(1, 0, -(width - 1) / 2.0, 0, 1, -(height - 1) / 2.0, 0, 0, 1);
    const cv::Matx33d A = T * H;
    auto centre = [&](double f, cv::Vec3d *C) {
        cv::Matx33d B = cv::Matx33d(1 / f, 0, 0, 0, 1 / f, 0, 0, 0, 1) * A;
        cv::Vec3d b1(B(0, 0), B(1, 0), B(2, 0)), b2(B(0, 1), B(1, 1), B(2, 1)),
            b3(B(0, 2), B(1, 2), B(2, 2));
        double lambda = 0.5 * (cv::norm(b1) + cv::norm(b2));
        if (b3[2] < 0)
            lambda = -lambda;  /* the field is in front of the camera: t_z > 0 */
        cv::Vec3d r1 = b1 / lambda, r2 = b2 / lambda, t = b3 / lambda;
        cv::Matx33d R0(r1[0], r2[0], 0, r1[1], r2[1], 0, r1[2], r2[2], 0);
        cv::Vec3d r3 = r1.cross(r2);
        R0(0, 2) = r3[0];
        R0(1, 2) = r3[1];
        R0(2, 2) = r3[2];
        cv::SVD svd(cv::Mat(R0), cv::SVD::FULL_UV);
        cv::Matx33d R = cv::Matx33d(cv::Mat(svd.u * svd.vt));
        *C = -(R.t() * t);
    };
    double lo = 10, hi = 1e5;
    cv::Vec3d C;
    centre(lo, &C);
    double glo = C[2] - camera_height_m;
    centre(hi, &C);
    double ghi = C[2] - camera_height_m;
    if (!(glo < 0 && ghi > 0))
        return TRACK_ERR_NOTFOUND;
    for (int i = 0; i < 100; i++) {
        double mid = std::sqrt(lo * hi);
        centre(mid, &C);
        if (C[2] < camera_height_m)
            lo = mid;
        else
            hi = mid;
    }
    centre(std::sqrt(lo * hi), &C);
    xyz[0] = C[0];
    xyz[1] = C[1];
    xyz[2] = C[2];
    if (focal_px)
        *focal_px = std::sqrt(lo * hi);
    return TRACK_OK;
}

int track_calibrate(const cv::Mat &bgr, double camera_height_m, track_config_t *cfg,
                    std::string *why)
{
    if (bgr.empty() || bgr.type() != CV_8UC3) {
        fail(why, "calibration needs a colour (BGR) frame");
        return TRACK_ERR_MALFORMED;
    }
    if (!(camera_height_m > 0)) {
        fail(why, "camera height must be > 0");
        return TRACK_ERR_ARG;
    }
    /* Whiteness: min(B, G, R) is high only where all channels are (white lines). Threshold
     * halfway between the typical pixel and the brightest white, so a light gradient is fine. */
    std::vector<cv::Mat> ch;
    cv::split(bgr, ch);
    cv::Mat wmin;
    cv::min(ch[0], ch[1], wmin);
    cv::min(wmin, ch[2], wmin);
    int hist[256] = {0};
    for (int r = 0; r < wmin.rows; r++)
        for (int c = 0; c < wmin.cols; c++)
            hist[wmin.at<uint8_t>(r, c)]++;
    const int total = wmin.rows * wmin.cols;
    auto percentile = [&](double p) {
        int acc = 0;
        for (int i = 0; i < 256; i++) {
            acc += hist[i];
            if (acc >= p * total)
                return i;
        }
        return 255;
    };
    const double thr = 0.5 * (percentile(0.5) + percentile(0.995));
    cv::Mat mask;
    cv::threshold(wmin, mask, thr, 255, cv::THRESH_BINARY);
    cv::Mat white;  /* weight for the line-centre fits: whiteness above the threshold */
    wmin.convertTo(white, CV_32F);
    white -= thr;
    white = cv::max(white, 0.0);

    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    size_t best = 0;
    double best_area = 0;
    for (size_t i = 0; i < contours.size(); i++) {
        double a = cv::contourArea(contours[i]);
        if (a > best_area) {
            best_area = a;
            best = i;
        }
    }
    if (best_area < 0.1 * total) {
        fail(why, "no white field border found (largest white outline covers < 10% of the image)");
        return TRACK_ERR_NOTFOUND;
    }
    /* Outer corners: the outline's extreme points along the image diagonals. */
    const std::vector<cv::Point> &ct = contours[best];
    cv::Point2d ext[4];  /* min(u+v), max(u-v), max(u+v), min(u-v): TL, TR, BR, BL */
    double e[4] = {1e18, -1e18, -1e18, 1e18};
    for (const cv::Point &p : ct) {
        double s = p.x + p.y, d = p.x - p.y;
        if (s < e[0]) { e[0] = s; ext[0] = p; }
        if (d > e[1]) { e[1] = d; ext[1] = p; }
        if (s > e[2]) { e[2] = s; ext[2] = p; }
        if (d < e[3]) { e[3] = d; ext[3] = p; }
    }
    cv::Point2d centre = 0.25 * (ext[0] + ext[1] + ext[2] + ext[3]);
    /* Line width in pixels is unknown; scan up to 1/15 of the shorter side inwards. */
    double side_min = 1e18;
    for (int i = 0; i < 4; i++)
        side_min = std::min(side_min, cv::norm(ext[(i + 1) % 4] - ext[i]));
    const double scan = std::max(6.0, side_min / 15);
    cv::Vec4f lines[4];
    for (int i = 0; i < 4; i++) {
        cv::Point2d a = ext[i], b = ext[(i + 1) % 4], mid = 0.5 * (a + b);
        cv::Point2d d = b - a, n(-d.y, d.x);
        n *= 1.0 / cv::norm(n);
        if (n.dot(centre - mid) < 0)
            n = -n;
        if (!fit_side(white, a, b, n, scan, &lines[i])) {
            fail(why, "a border line is too faint or hidden to fit");
            return TRACK_ERR_NOTFOUND;
        }
    }
    cv::Point2d corner[4];  /* corner[i] joins sides i-1 and i, i.e. at ext[i] */
    for (int i = 0; i < 4; i++)
        if (!intersect(lines[(i + 3) % 4], lines[i], &corner[i])) {
            fail(why, "border lines do not meet");
            return TRACK_ERR_NOTFOUND;
        }
    /* Which end has the goal: the short side with white (the goal box) just outside its middle. */
    double len[4];
    for (int i = 0; i < 4; i++)
        len[i] = cv::norm(corner[(i + 1) % 4] - corner[i]);
    int short0 = (len[0] + len[2] < len[1] + len[3]) ? 0 : 1;  /* sides short0, short0 + 2 */
    double goal_score[2];
    for (int k = 0; k < 2; k++) {
        int s = short0 + 2 * k;
        cv::Point2d a = corner[s], b = corner[(s + 1) % 4], mid = 0.5 * (a + b);
        cv::Point2d d = b - a, n(-d.y, d.x);
        n *= 1.0 / cv::norm(n);
        if (n.dot(centre - mid) > 0)
            n = -n;  /* outwards */
        double acc = 0;
        for (double t = 0.3; t <= 0.7; t += 0.02)
            for (double s2 = 0.25 * scan; s2 <= 0.18 * len[s]; s2 += 0.5) {
                cv::Point2d p = a + t * (b - a) + s2 * n;
                acc += sample(white, p.x, p.y);
            }
        goal_score[k] = acc;
    }
    if (std::max(goal_score[0], goal_score[1]) < 4 * std::min(goal_score[0], goal_score[1]) + 1) {
        fail(why, "cannot tell which end of the field has the goal (no goal box lines found)");
        return TRACK_ERR_NOTFOUND;
    }
    const int goal_side = goal_score[0] > goal_score[1] ? short0 : short0 + 2;
    /* Field corners c0..c3 (TRACK_CORNERS_M) go counter-clockwise seen from above, which in
     * image coordinates (v down) is a negative shoelace area: a view from above is not
     * mirrored. The goal side is c1 -> c2. corner[] is in image order TL, TR, BR, BL (positive
     * area), so field order is index order reversed: c1 = corner[g + 1], c2 = corner[g]. */
    double area2 = 0;
    for (int i = 0; i < 4; i++)
        area2 += corner[i].x * corner[(i + 1) % 4].y - corner[(i + 1) % 4].x * corner[i].y;
    track_config_t c = *cfg;
    c.width = bgr.cols;
    c.height = bgr.rows;
    for (int k = 0; k < 4; k++) {
        int idx = area2 > 0 ? (goal_side + 2 - k + 4) % 4 : (goal_side - 1 + k + 4) % 4;
        c.corners_px[k][0] = corner[idx].x;
        c.corners_px[k][1] = corner[idx].y;
    }
    cv::Point2f src[4], dst[4];
    for (int i = 0; i < 4; i++) {
        src[i] = cv::Point2f((float)TRACK_CORNERS_M[i][0], (float)TRACK_CORNERS_M[i][1]);
        dst[i] = cv::Point2f((float)c.corners_px[i][0], (float)c.corners_px[i][1]);
    }
    cv::Matx33d H(cv::getPerspectiveTransform(src, dst));
    if (track_camera_from_homography(H, c.width, c.height, camera_height_m, c.camera_xyz,
                                     nullptr) != TRACK_OK) {
        fail(why, "cannot place the camera from the corners and the height given");
        return TRACK_ERR_NOTFOUND;
    }
    std::string reason;
    if (track_config_check(&c, &reason) != TRACK_OK) {
        if (why)
            *why = "calibration gave an invalid config: " + reason;
        return TRACK_ERR_NOTFOUND;
    }
    *cfg = c;
    return TRACK_OK;
}
