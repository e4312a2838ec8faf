/* Field calibration from one frame: border samples -> corners -> camera model (see track/track_calibrate.h). */
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "track/track_calibrate.h"
#include "track/track_geometry.h"

#include "border.h"

namespace {

bool fail(std::string *why, const std::string &msg)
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

/* Where along c + s dir, s in s0..s1, the centre of a white line lies: the weighted centroid of
 * the whiteness over the unbroken run of it around its strongest point, so other bright specks
 * in the scan (carpet pile, a net's cords, noise) do not pull it. (A run cut at a fraction of
 * the peak instead truncates the line's blurred flanks unevenly and moved a near-vertical
 * camera's self-calibrated height by 0.13 m.) False when there is too little whiteness. */
bool line_centre(const cv::Mat &white, cv::Point2d c, cv::Point2d dir, double s0, double s1,
                 double *s_out)
{
    const double step = 0.25;
    const int n = (int)std::floor((s1 - s0) / step) + 1;
    if (n < 3)
        return false;
    float prof[2048];
    const int m = std::min(n, 2048);
    int peak = 0;
    for (int i = 0; i < m; i++) {
        const double s = s0 + i * step;
        prof[i] = sample(white, c.x + s * dir.x, c.y + s * dir.y);
        if (prof[i] > prof[peak])
            peak = i;
    }
    int lo = peak, hi = peak;
    while (lo > 0 && prof[lo - 1] > 0.f)
        lo--;
    while (hi + 1 < m && prof[hi + 1] > 0.f)
        hi++;
    double sw = 0, sws = 0;
    for (int i = lo; i <= hi; i++) {
        sw += prof[i];
        sws += prof[i] * (s0 + i * step);
    }
    if (sw <= 1.0)
        return false;
    *s_out = sws / sw;
    return true;
}

/* Line through the centre of a white border line near the side a-b (corner estimates),
 * as (point, unit direction). `inward` points into the field. Samples skip the ends (corners)
 * and the middle (centre line on long sides, goal box on short sides). */
bool fit_side(const cv::Mat &white, cv::Point2d a, cv::Point2d b, cv::Point2d inward,
              double scan_px, double scan_out, cv::Vec4f *line, std::vector<cv::Point2f> *samples)
{
    std::vector<cv::Point2f> &pts = *samples;
    pts.clear();
    const int N = 96;
    for (int i = 0; i <= N; i++) {
        double t = 0.1 + 0.8 * i / N;
        if (t > 0.38 && t < 0.62)
            continue;
        cv::Point2d p = a + t * (b - a);
        double s;
        if (line_centre(white, p, inward, -scan_out, scan_px, &s))
            pts.emplace_back((float)(p.x + s * inward.x), (float)(p.y + s * inward.y));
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
    /* The height rises with f up to a peak and falls beyond it once the camera is tilted (a
     * few degrees are enough by f = 1e5 px), so the bracket is the first step of a log scan
     * that crosses the height, on the rising branch, not the ends of the range. */
    double lo = 10, hi = 0;
    cv::Vec3d C;
    for (int i = 1; i <= 80 && hi == 0; i++) {
        const double f = 10 * std::pow(1e4, i / 80.0);
        centre(f, &C);
        if (C[2] >= camera_height_m)
            hi = f;
        else
            lo = f;
    }
    if (hi == 0)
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


namespace {

struct sample_t {
    cv::Point2f px;  /* image point (distorted) on a line's centre */
    int axis;        /* 0: the line is x = value; 1: y = value */
    double value;
};

/* The model being fitted: K (fx = fy = f unless intrinsics are given), distortion, pose. */
struct model_t {
    double fx, fy, cx, cy;
    double dist[5];
    cv::Vec3d rvec, tvec;
};

cv::Matx33d kmat(const model_t &m) { return cv::Matx33d(m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1); }

/* The camera centre of a model's pose (field frame): -R^T t. */
cv::Vec3d camera_centre(const model_t &m)
{
    cv::Matx33d R;
    cv::Rodrigues(m.rvec, R);
    return -(R.t() * m.tvec);
}

/* Carpet points (z = 0) of image points under a model. */
void to_carpet(const model_t &m, const std::vector<cv::Point2f> &px, std::vector<cv::Point2d> *out)
{
    std::vector<cv::Point2d> in(px.begin(), px.end()), und;
    cv::undistortPoints(in, und, kmat(m), cv::Mat(1, 5, CV_64F, (void *)m.dist), cv::noArray(),
                        cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-12));
    cv::Matx33d R;
    cv::Rodrigues(m.rvec, R);
    const cv::Vec3d C = -(R.t() * m.tvec);
    out->resize(px.size());
    for (size_t i = 0; i < px.size(); i++) {
        cv::Vec3d d = R.t() * cv::Vec3d(und[i].x, und[i].y, 1.0);
        double s = d[2] != 0 ? -C[2] / d[2] : 0;
        (*out)[i] = cv::Point2d(C[0] + s * d[0], C[1] + s * d[1]);
    }
}

/* The fitted parameters as a vector (for the generic least squares below): the pose's rvec at
 * P_RVEC.., tvec at P_TVEC..; self-calibrating, also the focal length, k1, k2, then the principal
 * point (cx, cy) unless it is held at the image centre, then with the tangential terms p1, p2. */
enum { P_RVEC = 0, P_TVEC = 3, P_FOCAL = 6, P_K1 = 7, P_K2 = 8 };

/* Which parameters a vector holds. */
struct layout_t {
    bool self_cal = false, principal = false, tangential = false;
    int cx() const { return P_K2 + 1; }                 /* cx, cy when principal */
    int p1() const { return cx() + (principal ? 2 : 0); } /* p1, p2 when tangential */
    size_t size() const
    {
        return self_cal ? (size_t)(p1() + (tangential ? 2 : 0)) : (size_t)(P_TVEC + 3);
    }
};

/* The parameters into *m. */
void unpack(const std::vector<double> &p, const layout_t &lay, model_t *m)
{
    m->rvec = cv::Vec3d(p[P_RVEC], p[P_RVEC + 1], p[P_RVEC + 2]);
    m->tvec = cv::Vec3d(p[P_TVEC], p[P_TVEC + 1], p[P_TVEC + 2]);
    if (lay.self_cal) {
        m->fx = m->fy = p[P_FOCAL];
        m->dist[0] = p[P_K1];
        m->dist[1] = p[P_K2];
        if (lay.principal) {
            m->cx = p[(size_t)lay.cx()];
            m->cy = p[(size_t)lay.cx() + 1];
        }
        if (lay.tangential) {
            m->dist[2] = p[(size_t)lay.p1()];
            m->dist[3] = p[(size_t)lay.p1() + 1];
        }
    }
}

/* The parameters of model m under a layout (self-calibration starts from k1 = k2 = 0, and
 * p1 = p2 = 0 when they are fitted too: initial_model's). */
std::vector<double> pack(const model_t &m, const layout_t &lay)
{
    std::vector<double> p(lay.size(), 0.0);
    for (int i = 0; i < 3; i++) {
        p[P_RVEC + i] = m.rvec[i];
        p[P_TVEC + i] = m.tvec[i];
    }
    if (!lay.self_cal)
        return p;
    p[P_FOCAL] = m.fx;
    p[P_K1] = m.dist[0];
    p[P_K2] = m.dist[1];
    if (lay.principal) {
        p[(size_t)lay.cx()] = m.cx;
        p[(size_t)lay.cx() + 1] = m.cy;
    }
    if (lay.tangential) {
        p[(size_t)lay.p1()] = m.dist[2];
        p[(size_t)lay.p1() + 1] = m.dist[3];
    }
    return p;
}

struct problem_t {
    const std::vector<sample_t> *samples;
    std::vector<cv::Point2f> px;
    layout_t lay;
    double height_prior, height_sigma; /* sigma <= 0: no prior */
    double centre_u, centre_v, principal_sigma; /* the principal point's prior (lay.principal) */
    model_t base;

    /* Residuals in metres: carpet distance of each sample from its line; then the priors, in
     * units of a 0.5 mm sample residual per sigma. */
    void residuals(const std::vector<double> &p, std::vector<double> *r) const
    {
        model_t m = base;
        unpack(p, lay, &m);
        std::vector<cv::Point2d> g;
        to_carpet(m, px, &g);
        const bool pp = lay.self_cal && lay.principal;
        r->resize(px.size() + (height_sigma > 0 ? 1 : 0) + (pp ? 2 : 0));
        size_t k = px.size();
        for (size_t i = 0; i < px.size(); i++) {
            const sample_t &s = (*samples)[i];
            (*r)[i] = (s.axis == 0 ? g[i].x : g[i].y) - s.value;
        }
        if (pp) {
            (*r)[k++] = 0.0005 * (m.cx - centre_u) / principal_sigma;
            (*r)[k++] = 0.0005 * (m.cy - centre_v) / principal_sigma;
        }
        if (height_sigma > 0)
            (*r)[k++] = 0.0005 * (camera_centre(m)[2] - height_prior) / height_sigma;
    }
};

/* The samples' pixels into pb (after the samples changed). */
void refresh_px(problem_t *pb, const std::vector<sample_t> &samples)
{
    pb->px.clear();
    for (const sample_t &s : samples)
        pb->px.push_back(s.px);
}

/* The principal point's prior sigma, a fraction of the image width (see first_fit). */
const double PRINCIPAL_SIGMA = 0.03;

/* The principal point is fitted only when the lens moves the samples by this much (px) at
 * most: a lens with little distortion shows no centre of distortion, and the principal point
 * then trades against the tilt and the focal length. Under a nearly distortion-free lens
 * (k1 -0.01: 0.7 px) with a field corner cut by the image's edge, fitting it anyway put the
 * field 10 mm off (test_field_cut_by_the_image_edge); the `lab` lens (k1 -0.1, f 560) moves
 * its border samples by about 5 px, and with its principal point 12 px off-centre fitting it
 * took the robot from 1.76 to 0.66 mm p95 with the height given. */
const double PRINCIPAL_MIN_BEND_PX = 3;

/* The tilt from which the principal point stays at the image centre (free_principal): at 5
 * degrees the frame fixes the height to about +-0.03 m (README). */
const double PRINCIPAL_MAX_TILT_DEG = 5;

/* The largest radial displacement (px) model m's distortion gives any of the pixels px. */
double distortion_px(const model_t &m, const std::vector<cv::Point2f> &px)
{
    double worst = 0;
    for (const cv::Point2f &q : px) {
        const double x = (q.x - m.cx) / m.fx, y = (q.y - m.cy) / m.fy, r2 = x * x + y * y;
        worst = std::max(worst, m.fx * std::sqrt(r2) * std::fabs(m.dist[0] * r2 +
                                                                 m.dist[1] * r2 * r2));
    }
    return worst;
}

/* The camera height the self-calibration is held near: the one given, else 2.0 m. */
double camera_height_prior(const track_calib_opts_t &opts)
{
    return opts.camera_height_m > 0 ? opts.camera_height_m : 2.0;
}

/* Camera centre of a parameter vector. */
cv::Vec3d centre_of(const problem_t &pb, const std::vector<double> &p)
{
    model_t m = pb.base;
    unpack(p, pb.lay, &m);
    return camera_centre(m);
}

/* Forward-difference Jacobian of pb's residuals r at p into *J (rows: residuals); with g, also
 * the gradient of the camera's height over the same steps. */
void jacobian(const problem_t &pb, const std::vector<double> &p, const std::vector<double> &r,
              cv::Mat *J, cv::Mat *g)
{
    const size_t n = p.size(), m = r.size();
    std::vector<double> rp;
    J->create((int)m, (int)n, CV_64F);
    if (g)
        g->create((int)n, 1, CV_64F);
    const double cz = g ? centre_of(pb, p)[2] : 0;
    for (size_t j = 0; j < n; j++) {
        std::vector<double> q = p;
        const double h = std::max(1e-7, 1e-6 * std::fabs(q[j]));
        q[j] += h;
        pb.residuals(q, &rp);
        for (size_t i = 0; i < m; i++)
            J->at<double>((int)i, (int)j) = (rp[i] - r[i]) / h;
        if (g)
            g->at<double>((int)j) = (centre_of(pb, q)[2] - cz) / h;
    }
}

/* How well the line samples alone (no height prior) fix the camera's height at p: three times
 * the standard deviation of the height from the Gauss-Newton covariance s^2 (J^T J)^-1, s^2 the
 * residuals' variance. That covariance treats the residuals as independent, which neighbouring
 * samples along a JPEG-compressed line are not: on rendered stills (1.6 m, tilts 2 to 10 deg,
 * MJPG quality 80) the height found was off by up to 3 of its standard deviations, hence the
 * factor. A near-vertical camera gets decimetres (height and focal length trade), one tilted
 * by 7 degrees or more about 1 %. Infinity when J^T J is singular. */
double height_sd(const problem_t &pb_in, const std::vector<double> &p)
{
    problem_t pb = pb_in;
    pb.height_sigma = 0;
    std::vector<double> r;
    pb.residuals(p, &r);
    const size_t n = p.size(), m = r.size();
    if (m <= n)
        return INFINITY;
    cv::Mat J, g;
    jacobian(pb, p, r, &J, &g);
    double ss = 0;
    for (double e : r)
        ss += e * e;
    cv::Mat A = J.t() * J, Ai;
    if (cv::invert(A, Ai, cv::DECOMP_CHOLESKY) == 0)
        return INFINITY;
    const double var = ss / (double)(m - n) * cv::Mat(g.t() * Ai * g).at<double>(0);
    return var > 0 ? 3 * std::sqrt(var) : INFINITY;
}

/* Levenberg-Marquardt with a numeric Jacobian and Huber weights (1.5 mm). */
void solve(const problem_t &pb, std::vector<double> *p)
{
    const size_t n = p->size();
    std::vector<double> r, r2;
    double lambda = 1e-3;
    const double huber = 0.0015;
    auto cost = [&](const std::vector<double> &res) {
        double c = 0;
        for (double e : res) {
            double a = std::fabs(e);
            c += a <= huber ? 0.5 * e * e : huber * (a - 0.5 * huber);
        }
        return c;
    };
    pb.residuals(*p, &r);
    double c0 = cost(r);
    for (int it = 0; it < 60; it++) {
        const size_t m = r.size();
        cv::Mat J;
        jacobian(pb, *p, r, &J, nullptr);
        cv::Mat W((int)m, 1, CV_64F), rr((int)m, 1, CV_64F);
        for (size_t i = 0; i < m; i++) {
            double a = std::fabs(r[i]);
            W.at<double>((int)i) = a <= huber ? 1.0 : huber / a;
            rr.at<double>((int)i) = r[i];
        }
        cv::Mat JW = J.clone();
        for (int i = 0; i < (int)m; i++)
            JW.row(i) *= W.at<double>(i);
        cv::Mat A = J.t() * JW, g = JW.t() * rr;
        bool improved = false;
        for (int tries = 0; tries < 10; tries++) {
            cv::Mat Al = A.clone();
            for (int j = 0; j < (int)n; j++)
                Al.at<double>(j, j) *= 1 + lambda;
            cv::Mat d;
            if (!cv::solve(Al, -g, d, cv::DECOMP_CHOLESKY))
                cv::solve(Al, -g, d, cv::DECOMP_SVD);
            std::vector<double> q = *p;
            for (size_t j = 0; j < n; j++)
                q[j] += d.at<double>((int)j);
            pb.residuals(q, &r2);
            double c1 = cost(r2);
            if (c1 < c0) {
                double rel = (c0 - c1) / std::max(c0, 1e-30);
                *p = q;
                r = r2;
                c0 = c1;
                lambda = std::max(1e-9, lambda * 0.3);
                improved = true;
                if (rel < 1e-10)
                    return;
                break;
            }
            lambda *= 10;
        }
        if (!improved)
            return;
    }
}

const char *CORNERS_HINT =
    " Try: even light on the field (no direct sun, no lamp reflections on the lines), the whole "
    "border inside the image, or give the corners with --corners u0,v0,u1,v1,u2,v2,u3,v3 (the "
    "centres of the border lines at field corners (-L/2,-W/2), (+L/2,-W/2), (+L/2,+W/2), "
    "(-L/2,+W/2): own goal line's right end first, counter-clockwise seen from above), or "
    "--click to click them.";

/* How unlike its surroundings the goal's place beyond a short side a-b looks (n: outwards,
 * s0..s1 the distances from the side to look at): the chromaticity (B, G, R over their sum,
 * times 255) across distance from the side, in the middle of the side (inside the goal's
 * posts: the goal is 0.15 m of the 1 m side) against each of its two flanks. Chromaticity
 * does not change under a shadow, a lighting gradient or vignetting (gains on all three
 * channels). What lies beyond the side (carpet, then floor) may sit a few pixels further out
 * in the middle than at a flank (a barrel lens bows the side outwards, perspective narrows the
 * carpet's margin towards one end): each distance is compared with a flank's nearest match
 * within `slack` pixels, and the middle must differ from both flanks. A goal is also narrow:
 * just outside its posts (the shoulders, 0.12-0.2 m from the side's middle) it must look like
 * the flanks again, which a person, a bag or a board lying beyond the whole end does not.
 * Returns the largest difference of the middle less twice the shoulders': a goal box of a
 * colour unlike what lies beside it gives a large value, carpet or floor all along about 0. */
double goal_colour_score(const cv::Mat &bgr, cv::Point2d a, cv::Point2d b, cv::Point2d n,
                         double s0, double s1, double slack)
{
    /* Distances s0 - slack .. s1 + slack in steps of a pixel; the middle is scored on s0..s1. */
    const int sl = (int)std::ceil(slack), core = (int)std::floor(s1 - s0) + 1, ns = core + 2 * sl;
    if (core < 3)
        return 0;
    enum { MID, FLANK_L, FLANK_R, SHOULDER_L, SHOULDER_R, NBANDS };
    auto band_of = [](double t) {
        return (t >= 0.44 && t <= 0.56) ? MID : t <= 0.24 ? FLANK_L : t >= 0.76 ? FLANK_R
               : (t >= 0.30 && t <= 0.38) ? SHOULDER_L : (t >= 0.62 && t <= 0.70) ? SHOULDER_R
               : -1;
    };
    std::vector<cv::Vec3d> acc[NBANDS];
    std::vector<int> cnt[NBANDS];
    for (int k = 0; k < NBANDS; k++) {
        acc[k].assign((size_t)ns, cv::Vec3d());
        cnt[k].assign((size_t)ns, 0);
    }
    for (int i = 0; i < ns; i++)
        for (double t = 0.1; t <= 0.9 + 1e-9; t += 0.005) {
            const int band = band_of(t);
            if (band < 0)
                continue;
            cv::Point2d p = a + t * (b - a) + (s0 - sl + i) * n;
            int x = (int)std::lround(p.x), y = (int)std::lround(p.y);
            if (x < 0 || y < 0 || x >= bgr.cols || y >= bgr.rows)
                continue;
            const cv::Vec3b &v = bgr.at<cv::Vec3b>(y, x);
            acc[band][(size_t)i] += cv::Vec3d(v[0], v[1], v[2]);
            cnt[band][(size_t)i]++;
        }
    /* Profiles over 3 pixels of distance each, to average the noise down. */
    std::vector<cv::Vec3d> prof[NBANDS];
    std::vector<bool> ok[NBANDS];
    for (int k = 0; k < NBANDS; k++)
        for (int i = 0; i < ns; i++) {
            cv::Vec3d m{};
            int c = 0;
            for (int j = std::max(0, i - 1); j <= std::min(ns - 1, i + 1); j++) {
                m += acc[k][(size_t)j];
                c += cnt[k][(size_t)j];
            }
            ok[k].push_back(c >= 8);
            prof[k].push_back(c > 0 ? 255.0 * m / (m[0] + m[1] + m[2] + 1.0) : m);
        }
    /* How unlike both flanks band k looks at distance i (-1: not measured). */
    auto unlike = [&](int k, int i) {
        if (!ok[k][(size_t)i])
            return -1.0;
        double d[2] = {1e18, 1e18};
        for (int f = 0; f < 2; f++)
            for (int j = i - sl; j <= i + sl; j++)
                if (ok[FLANK_L + f][(size_t)j])
                    d[f] = std::min(d[f], cv::norm(prof[k][(size_t)i] - prof[FLANK_L + f][(size_t)j]));
        return std::max(d[0], d[1]) < 1e17 ? std::min(d[0], d[1]) : -1.0;
    };
    double best = 0;
    for (int i = sl; i < sl + core; i++) {
        const double m = unlike(MID, i);
        if (m < 0)
            continue;
        const double sh = std::max({0.0, unlike(SHOULDER_L, i), unlike(SHOULDER_R, i)});
        best = std::max(best, m - 2 * sh);
    }
    return best;
}

/* Samples far off their lines after the fit: a line crossed by a thin shadow (a pole, a
 * cable) or a hot spot has half its width darkened or washed out there, and the centre
 * found moves to the other half; an object lying on the line does the same. Those beyond
 * four robust deviations (and 0.5 mm) are dropped and the fit made again, twice at most,
 * a fifth of the samples at most in a round. */
void drop_far_samples(std::vector<sample_t> *samples, problem_t *pb, std::vector<double> *p,
                      model_t *m)
{
    for (int round = 0; round < 2; round++) {
        std::vector<cv::Point2d> gp;
        to_carpet(*m, pb->px, &gp);
        std::vector<double> e(gp.size());
        for (size_t i = 0; i < gp.size(); i++) {
            const sample_t &sm = (*samples)[i];
            e[i] = std::fabs((sm.axis == 0 ? gp[i].x : gp[i].y) - sm.value);
        }
        std::vector<double> sorted = e;
        std::nth_element(sorted.begin(), sorted.begin() + (long)sorted.size() / 2, sorted.end());
        const double lim = std::max(0.0005, 4 * 1.4826 * sorted[sorted.size() / 2]);
        std::vector<sample_t> kept;
        for (size_t i = 0; i < e.size(); i++)
            if (e[i] <= lim)
                kept.push_back((*samples)[i]);
        if (kept.size() == samples->size() || kept.size() < 0.8 * samples->size())
            break;
        samples->swap(kept);
        refresh_px(pb, *samples);
        solve(*pb, p);
        unpack(*p, pb->lay, m);
    }
}

/* Which end has the goal, from the border's corners (image order) and the field's centre: the
 * short side with white (the goal box's lines, or a goal's bars) just outside its middle and
 * not beside it; failing that, a colour there unlike that beside it. */
struct goal_end_t {
    int short0;      /* the short sides are short0 and short0 + 2 */
    bool seen;       /* false: neither cue told the ends apart */
    int kk;          /* the goal is beyond side short0 + 2 kk */
    const char *cue; /* which cue told */
};
goal_end_t find_goal_end(const cv::Mat &bgr, const cv::Mat &white, const cv::Point2d corner[4],
                         cv::Point2d centre, double scan)
{
    double len[4];
    for (int i = 0; i < 4; i++)
        len[i] = cv::norm(corner[(i + 1) % 4] - corner[i]);
    goal_end_t g;
    g.short0 = (len[0] + len[2] < len[1] + len[3]) ? 0 : 1;  /* sides short0, short0 + 2 */
    const int short0 = g.short0;
    double goal_score[2], cs[2];
    for (int kk = 0; kk < 2; kk++) {
        int sd = short0 + 2 * kk;
        cv::Point2d a = corner[sd], b = corner[(sd + 1) % 4], mid = 0.5 * (a + b);
        cv::Point2d d = b - a, n(-d.y, d.x);
        n *= 1.0 / cv::norm(n);
        if (n.dot(centre - mid) > 0)
            n = -n;  /* outwards */
        /* The mean whiteness beyond the side's middle over that beyond the whiter of its two
         * flanks: what lies beyond the whole side (a lab floor lighter than the carpet, a
         * wall) cancels; only the goal's lines, in the middle, count. */
        double acc[3] = {0, 0, 0};
        int cnt[3] = {0, 0, 0};
        for (double t = 0.06; t <= 0.94 + 1e-9; t += 0.02) {
            /* middle 0.3..0.7, flanks up to 0.24 and from 0.76 */
            const int band = (t >= 0.3 - 1e-9 && t <= 0.7 + 1e-9) ? 0
                             : t <= 0.24 ? 1 : t >= 0.76 ? 2 : -1;
            if (band < 0)
                continue;
            for (double s2 = 0.25 * scan; s2 <= 0.18 * len[sd]; s2 += 0.5) {
                cv::Point2d p = a + t * (b - a) + s2 * n;
                acc[band] += sample(white, p.x, p.y);
                cnt[band]++;
            }
        }
        goal_score[kk] = std::max(0.0, acc[0] / std::max(1, cnt[0]) -
                                           std::max(acc[1] / std::max(1, cnt[1]),
                                                    acc[2] / std::max(1, cnt[2])));
        /* For a goal box without white lines (a plain grey or coloured goal). */
        cs[kk] = goal_colour_score(bgr, a, b, n, 0.3 * scan, 0.12 * len[sd], 0.3 * scan);
    }
    g.seen =
        std::max(goal_score[0], goal_score[1]) >= 4 * std::min(goal_score[0], goal_score[1]) + 0.5;
    g.kk = goal_score[0] > goal_score[1] ? 0 : 1;
    g.cue = "the white goal-box lines";
    if (!g.seen) {
        /* No white lines around the goal: a goal box whose colour differs from what lies beside
         * it beyond the same side, on one short side only. */
        const double hi = std::max(cs[0], cs[1]), lo = std::min(cs[0], cs[1]);
        if (hi >= 25 && hi >= 3 * lo) {
            g.seen = true;
            g.kk = cs[0] > cs[1] ? 0 : 1;
            g.cue = "the goal's colour beyond the field";
        }
    }
    return g;
}

/* The calibration's state from step to step (track_calibrate_field). */
struct field_calib_t {
    field_calib_t(const cv::Mat &frame, const track_calib_opts_t &o, std::string *w)
        : bgr(frame), opts(o), why(w), W(frame.cols), H(frame.rows)
    {
    }
    const cv::Mat &bgr;
    const track_calib_opts_t &opts;
    std::string *why;
    int W, H;
    cv::Mat mask, white;            /* line pixels; their weights for the line-centre fits */
    cv::Point2d ext[4];             /* TL, TR, BR, BL in the image */
    int user_of_ext[4] = {-1, -1, -1, -1}; /* with given corners: which one each ext[] is */
    cv::Point2d centre;             /* the field's centre in the image */
    double scan = 0;                /* half-length of the scans across a line, px */
    cv::Vec4f lines[4];             /* the sides, image order */
    std::vector<cv::Point2f> side_px[4]; /* their line-centre samples */
    cv::Point2d corner[4];          /* corner[i] joins sides i-1 and i, i.e. at ext[i] */
    int idx[4];                     /* field corner k is image corner idx[k] */
    std::vector<sample_t> samples;  /* with their field lines */
    bool self_cal = false;
    int principal = PRINCIPAL_CENTRED_ASKED; /* what became of the principal point (report) */
    double principal_height_change = 0;      /* freeing it changed the height by this, relative */
    model_t m{};
    problem_t pb;
    std::vector<double> p;          /* pb's parameters (pack) */
};

/* Whiteness over a local median: the lines' excess, whatever the light level there. */
void line_evidence(const cv::Mat &bgr, cv::Mat *mask_out, cv::Mat *white_out)
{
    const int W = bgr.cols, H = bgr.rows;
    std::vector<cv::Mat> ch;
    cv::split(bgr, ch);
    cv::Mat wmin;
    cv::min(ch[0], ch[1], wmin);
    cv::min(wmin, ch[2], wmin);
    int k = std::max(21, (std::min(W, H) / 20) | 1);
    cv::Mat med, top, scale;
    cv::medianBlur(wmin, med, std::min(k, 255) | 1);
    cv::subtract(wmin, med, top);
    const int kd = std::max(31, (std::min(W, H) / 12) | 1);
    cv::dilate(top, scale, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(kd, kd)));
    cv::Mat topf, scalef, thr;
    top.convertTo(topf, CV_32F);
    scale.convertTo(scalef, CV_32F);
    thr = cv::max(scalef * 0.4, 12.0);
    *mask_out = topf > thr;
    cv::Mat white = cv::max(topf - thr * 0.75, 0.0);  /* weights for the line-centre fits */
    white.setTo(0, topf < 8);
    *white_out = white;
}

/* The border's corners in image order (st->ext): the user's, or four fitted lines'. */
int border_corners(field_calib_t *st)
{
    const track_calib_opts_t &opts = st->opts;
    std::string *why = st->why;
    cv::Point2d *ext = st->ext;
    int *user_of_ext = st->user_of_ext;
    const cv::Mat &mask = st->mask;
    const double total = (double)st->W * st->H;
    if (opts.corners_px) {
        /* User corners, field order: put them in image order TL, TR, BR, BL by angle. */
        std::vector<cv::Point2d> c(4);
        for (int i = 0; i < 4; i++) {
            c[(size_t)i] = cv::Point2d(opts.corners_px[i][0], opts.corners_px[i][1]);
            if (!std::isfinite(c[(size_t)i].x) || !std::isfinite(c[(size_t)i].y)) {
                fail(why, "--corners: not finite");
                return TRACK_ERR_ARG;
            }
        }
        double e[4] = {1e18, -1e18, -1e18, 1e18};
        for (const cv::Point2d &p : c) {
            double s = p.x + p.y, d = p.x - p.y;
            if (s < e[0]) { e[0] = s; ext[0] = p; }
            if (d > e[1]) { e[1] = d; ext[1] = p; }
            if (s > e[2]) { e[2] = s; ext[2] = p; }
            if (d < e[3]) { e[3] = d; ext[3] = p; }
        }
        for (int q = 0; q < 4; q++)
            for (int i = 0; i < 4; i++)
                if (c[(size_t)i] == ext[q])
                    user_of_ext[q] = i;
    } else {
        /* Four lines, not one closed outline: a real border is broken by shadows, a hot spot,
         * the robot, or the image's edge (border.h). */
        std::string found;
        if (!track_border_find(mask, ext, &found)) {
            fail(why, "no white field border found: " + found + "." + CORNERS_HINT);
            return TRACK_ERR_NOTFOUND;
        }
        double area2 = 0;
        for (int i = 0; i < 4; i++)
            area2 += ext[i].x * ext[(i + 1) % 4].y - ext[(i + 1) % 4].x * ext[i].y;
        /* 3 %: a field 150 px across in a 640 x 480 frame, where a patch is about 10 px (the
         * calibration then says the image is too coarse). */
        if (0.5 * std::fabs(area2) < 0.03 * total) {
            char buf[256];
            std::snprintf(buf, sizeof buf,
                          "no white field border found: the best four lines (%s) enclose "
                          "%.1f%% of the image (a border should enclose >= 3%%).",
                          found.c_str(), 50.0 * std::fabs(area2) / total);
            fail(why, std::string(buf) + CORNERS_HINT);
            return TRACK_ERR_NOTFOUND;
        }
    }
    return TRACK_OK;
}

/* Each side refitted on the line centres scanned across it (st->lines, st->side_px), and the
 * corners where the lines meet (st->corner). */
int fit_border_sides(field_calib_t *st)
{
    std::string *why = st->why;
    const cv::Point2d *ext = st->ext;
    cv::Vec4f *lines = st->lines;
    std::vector<cv::Point2f> *side_px = st->side_px;
    cv::Point2d *corner = st->corner;
    const cv::Mat &white = st->white;
    const cv::Point2d centre = st->centre = 0.25 * (ext[0] + ext[1] + ext[2] + ext[3]);
    double side_min = 1e18;
    for (int i = 0; i < 4; i++)
        side_min = std::min(side_min, cv::norm(ext[(i + 1) % 4] - ext[i]));
    if (side_min < 20) {
        fail(why, "the field's corners are too close together (a side < 20 px)");
        return TRACK_ERR_NOTFOUND;
    }
    const double scan = st->scan = std::max(6.0, side_min / 15);
    for (int i = 0; i < 4; i++) {
        cv::Point2d a = ext[i], b = ext[(i + 1) % 4], mid = 0.5 * (a + b);
        cv::Point2d d = b - a, n(-d.y, d.x);
        n *= 1.0 / cv::norm(n);
        if (n.dot(centre - mid) < 0)
            n = -n;
        /* Given and found corners are on the line centres. A barrel lens bows a side outwards
         * between its corners: scan outwards too. */
        if (!fit_side(white, a, b, n, scan, scan, &lines[i],
                      &side_px[i])) {
            fail(why, std::string("border side ") + std::to_string(i + 1) +
                          " of 4 (image order: top, right, bottom, left) is too faint or hidden "
                          "to fit (" + std::to_string(side_px[i].size()) + " of 12 samples needed)." +
                          CORNERS_HINT);
            return TRACK_ERR_NOTFOUND;
        }
    }
    for (int i = 0; i < 4; i++)
        if (!intersect(lines[(i + 3) % 4], lines[i], &corner[i])) {
            fail(why, std::string("border lines do not meet.") + CORNERS_HINT);
            return TRACK_ERR_NOTFOUND;
        }
    return TRACK_OK;
}

/* Which image corner is which field corner (st->idx): the goal's end decides, or else the
 * order of the given corners. */
int order_field_corners(field_calib_t *st, track_calib_report_t *report)
{
    const track_calib_opts_t &opts = st->opts;
    std::string *why = st->why;
    const cv::Point2d *corner = st->corner;
    const int *user_of_ext = st->user_of_ext;
    int *idx = st->idx;
    const goal_end_t ge = find_goal_end(st->bgr, st->white, corner, st->centre, st->scan);
    const int short0 = ge.short0, goal_kk = ge.kk;
    const bool goal_seen = ge.seen;
    const char *goal_cue = ge.cue;
    if (report)
        report->goal_cue = goal_seen ? goal_cue : "the order of the given corners";
    if (goal_seen) {
        /* The goal decides, whatever order given corners came in. */
        const int goal_side = short0 + 2 * goal_kk;
        double area2 = 0;
        for (int i = 0; i < 4; i++)
            area2 += corner[i].x * corner[(i + 1) % 4].y - corner[(i + 1) % 4].x * corner[i].y;
        for (int kk = 0; kk < 4; kk++)
            idx[kk] = area2 > 0 ? (goal_side + 2 - kk + 4) % 4 : (goal_side - 1 + kk + 4) % 4;
    } else {
        /* No goal box to be seen (hidden, or a field without one): only the user's order of
         * the corners can say which end is which. */
        bool ordered = opts.corners_px != nullptr;
        for (int q = 0; ordered && q < 4; q++) {
            ordered = user_of_ext[q] >= 0;
            for (int j = 0; ordered && j < q; j++)
                ordered = user_of_ext[j] != user_of_ext[q];
        }
        if (!ordered) {
            fail(why, opts.corners_px
                          ? "the given corners are not four distinct corners of the field"
                          : "cannot tell which end of the field has the goal (neither white goal "
                            "box lines nor a goal box coloured unlike its surroundings found "
                            "outside one short side); give the corners in field order with "
                            "--corners or --click");
            return TRACK_ERR_NOTFOUND;
        }
        for (int q = 0; q < 4; q++)
            idx[user_of_ext[q]] = q;
    }
    return TRACK_OK;
}

/* The sides' samples with their field lines (st->samples): field side kk runs from corner kk
 * to corner kk + 1. */
int collect_samples(field_calib_t *st)
{
    std::string *why = st->why;
    const int *idx = st->idx;
    std::vector<sample_t> &samples = st->samples;
    for (int kk = 0; kk < 4; kk++) {
        int a = idx[kk], b = idx[(kk + 1) % 4], img_side = -1;
        for (int i = 0; i < 4; i++)
            if ((i == a && (i + 1) % 4 == b) || (i == b && (i + 1) % 4 == a))
                img_side = i;
        if (img_side < 0) {
            fail(why, "internal: corner order");
            return TRACK_ERR_NOTFOUND;
        }
        const int axis = (kk % 2 == 0) ? 1 : 0;
        const double value = kk == 0 ? -FIELD_WIDTH / 2 : kk == 1 ? FIELD_LENGTH / 2
                             : kk == 2 ? FIELD_WIDTH / 2 : -FIELD_LENGTH / 2;
        for (const cv::Point2f &p : st->side_px[img_side])
            samples.push_back(sample_t{p, axis, value});
    }
    return TRACK_OK;
}

/* The starting model (st->m): with intrinsics, the pose of the undistorted sides' corners;
 * without, the focal length from the corners' homography and the height prior, then the pose. */
int initial_model(field_calib_t *st)
{
    const track_calib_opts_t &opts = st->opts;
    std::string *why = st->why;
    const cv::Point2d *corner = st->corner;
    const int *idx = st->idx;
    const int W = st->W, H = st->H;
    model_t &m = st->m;
    const bool self_cal = st->self_cal = opts.intrinsics == nullptr;
    const double h_prior = camera_height_prior(opts);
    std::vector<cv::Point2d> corners_img(4);
    std::vector<cv::Point3d> obj(4);
    for (int kk = 0; kk < 4; kk++) {
        corners_img[(size_t)kk] = corner[idx[kk]];
        obj[(size_t)kk] = cv::Point3d(TRACK_CORNERS_M[kk][0], TRACK_CORNERS_M[kk][1], 0);
    }
    if (!self_cal) {
        const track_camera_t &in = *opts.intrinsics;
        m.fx = in.fx;
        m.fy = in.fy;
        m.cx = in.cx;
        m.cy = in.cy;
        std::memcpy(m.dist, in.dist, sizeof m.dist);
        /* Undistort the samples, fit straight lines there, and take the corners from them. */
        cv::Vec4f ul[4];
        for (int i = 0; i < 4; i++) {
            std::vector<cv::Point2f> und;
            cv::undistortPoints(st->side_px[i], und, kmat(m), cv::Mat(1, 5, CV_64F, m.dist),
                                cv::noArray(), kmat(m));
            cv::fitLine(und, ul[i], cv::DIST_HUBER, 0, 0.01, 0.01);
        }
        for (int kk = 0; kk < 4; kk++) {
            int i = idx[kk];
            cv::Point2d q;
            if (!intersect(ul[(i + 3) % 4], ul[i], &q)) {
                fail(why, "border lines do not meet");
                return TRACK_ERR_NOTFOUND;
            }
            corners_img[(size_t)kk] = q;
        }
        cv::solvePnP(obj, corners_img, kmat(m), cv::noArray(), m.rvec, m.tvec, false,
                     cv::SOLVEPNP_IPPE);
    } else {
        m.cx = (W - 1) / 2.0;
        m.cy = (H - 1) / 2.0;
        cv::Point2f src[4], dst[4];
        for (int kk = 0; kk < 4; kk++) {
            src[kk] = cv::Point2f((float)obj[(size_t)kk].x, (float)obj[(size_t)kk].y);
            dst[kk] = cv::Point2f((float)corners_img[(size_t)kk].x, (float)corners_img[(size_t)kk].y);
        }
        cv::Matx33d Hm(cv::getPerspectiveTransform(src, dst));
        double xyz[3], f = 0;
        if (track_camera_from_homography(Hm, W, H, h_prior, xyz, &f) != TRACK_OK) {
            fail(why, "cannot place the camera from the corners and the height given");
            return TRACK_ERR_NOTFOUND;
        }
        m.fx = m.fy = f;
        cv::solvePnP(obj, corners_img, kmat(m), cv::noArray(), m.rvec, m.tvec, false,
                     cv::SOLVEPNP_IPPE);
    }
    if (opts.check_only) {
        m.rvec = cv::Vec3d(opts.intrinsics->rvec[0], opts.intrinsics->rvec[1], opts.intrinsics->rvec[2]);
        m.tvec = cv::Vec3d(opts.intrinsics->tvec[0], opts.intrinsics->tvec[1], opts.intrinsics->tvec[2]);
    }
    return TRACK_OK;
}

/* The least-squares problem over the samples (st->pb, st->p) and its first solution. */
void first_fit(field_calib_t *st)
{
    const track_calib_opts_t &opts = st->opts;
    const bool self_cal = st->self_cal;
    problem_t &pb = st->pb;
    pb.samples = &st->samples;
    pb.lay.self_cal = self_cal;
    pb.lay.principal = false; /* free_principal frees it at the end */
    pb.lay.tangential = self_cal && opts.fit_tangential != 0;
    pb.height_prior = camera_height_prior(opts);
    pb.height_sigma = self_cal ? (opts.camera_height_m > 0 ? 0.05 : 0.5) : 0;
    pb.centre_u = (st->W - 1) / 2.0;
    pb.centre_v = (st->H - 1) / 2.0;
    pb.principal_sigma = PRINCIPAL_SIGMA * st->W;
    pb.base = st->m;
    refresh_px(&pb, st->samples);
    st->p = pack(st->m, pb.lay);
    if (!opts.check_only) {
        solve(pb, &st->p);
        unpack(st->p, pb.lay, &st->m);
    }
    pb.base = st->m;
}

/* The centre line (x = 0) as more samples inside the field: scan across it where the model
 * puts it, away from the centre circle and the border. Many fields have none: then the
 * scan finds carpet pile or noise anywhere across it. A sample counts only within 4 mm of
 * where the border's model puts the line (it is good to about a millimetre there), and the
 * line only when at least half of the scans find it. */
void add_centre_line(field_calib_t *st, const track_config_t &cfg)
{
    const track_calib_opts_t &opts = st->opts;
    const cv::Mat &white = st->white;
    const double scan = st->scan;
    std::vector<sample_t> &samples = st->samples;
    model_t &m = st->m;
    problem_t &pb = st->pb;
    std::vector<double> &p = st->p;
    {
        track_config_t tmp = cfg;
        tmp.has_camera = 1;
        tmp.camera = track_camera_t{m.fx, m.fy, m.cx, m.cy, {m.dist[0], m.dist[1], m.dist[2],
                                    m.dist[3], m.dist[4]}, {m.rvec[0], m.rvec[1], m.rvec[2]},
                                    {m.tvec[0], m.tvec[1], m.tvec[2]}};
        track_geometry_t g(tmp);
        size_t added = 0, tried = 0;
        for (double y = -0.44; y <= 0.44; y += 0.01) {
            if (std::fabs(y) < 0.2)
                continue;
            double u0, v0, u1, v1;
            if (!g.to_pixel(-0.01, y, 0, &u0, &v0) || !g.to_pixel(0.01, y, 0, &u1, &v1))
                continue;
            cv::Point2d a(u0, v0), b(u1, v1), dir = b - a;
            double L = cv::norm(dir);
            if (L < 1e-6)
                continue;
            dir *= 1.0 / L;
            cv::Point2d c0 = 0.5 * (a + b);
            double s;
            tried++;
            if (line_centre(white, c0, dir, -0.5 * scan, 0.5 * scan, &s) &&
                std::fabs(g.to_field(c0.x + s * dir.x, c0.y + s * dir.y, 0).x) < 0.004) {
                samples.push_back(sample_t{cv::Point2f((float)(c0.x + s * dir.x),
                                                       (float)(c0.y + s * dir.y)), 0, 0.0});
                added++;
            }
        }
        if (added >= 10 && 2 * added >= tried) {
            refresh_px(&pb, samples);
            if (!opts.check_only) {
                solve(pb, &p);
                unpack(p, pb.lay, &m);
            }
        } else {
            samples.resize(samples.size() - added);
            refresh_px(&pb, samples);
        }
    }
}

/* The principal point freed once the fit with it at the image centre is done (centre line
 * added, far samples dropped), and only when that fit's lens bends the border enough to show
 * where its centre is. (Freed in the first fit, from a start that had not yet found the
 * height, a field corner cut by the image's edge went to a minimum 10 mm off.) */
void free_principal(field_calib_t *st)
{
    problem_t &pb = st->pb;
    if (!st->self_cal || st->opts.centred_principal || st->opts.check_only)
        return;
    if (distortion_px(st->m, pb.px) < PRINCIPAL_MIN_BEND_PX) {
        st->principal = PRINCIPAL_NO_BEND;
        return;
    }
    /* A tilted camera's perspective fixes its height (and so the focal length) only with the
     * principal point known: freed, it trades against the tilt. drl-track-cameras' `tilted`
     * (8 degrees, principal point at the centre) went from 2.201 to 2.281 m (true 2.2) and the
     * robot from 0.22 to 1.10 mm p95. From PRINCIPAL_MAX_TILT_DEG on it stays at the centre. */
    cv::Matx33d R;
    cv::Rodrigues(st->m.rvec, R);
    if (std::acos(std::min(1.0, std::fabs(R(2, 2)))) * 180 / M_PI >= PRINCIPAL_MAX_TILT_DEG) {
        st->principal = PRINCIPAL_TILTED;
        return;
    }
    st->principal = PRINCIPAL_FITTED;
    const model_t centred = st->m;
    const std::vector<double> p_centred = st->p;
    const std::vector<sample_t> samples_centred = st->samples;
    pb.lay.principal = true;
    pb.base = st->m;
    st->p = pack(st->m, pb.lay);
    solve(pb, &st->p);
    unpack(st->p, pb.lay, &st->m);
    drop_far_samples(&st->samples, &pb, &st->p, &st->m);
    /* A lens the model cannot follow (tangential distortion without --tangential) can pull
     * the principal point and take the height and focal length far away with it
     * (drl-track-cameras' `tangential`: 1.63 -> 0.76 m, f 424 -> 197 px, against a prior of
     * 2.0 +- 0.5 m). A fit that ends more than two of the prior's sigmas from it, and farther
     * than the centred fit, is not taken. (The height's change alone does not tell: an
     * off-centre principal point held at the centre reads as a tilt, and that tilt's
     * perspective puts the height wrong: `lab-offset`, 1.42 m, true 2.0; freed, 1.89 m.) */
    const double h_c = camera_centre(centred)[2], h_p = camera_centre(st->m)[2];
    st->principal_height_change = h_p / h_c - 1;
    const double off_c = std::fabs(h_c - pb.height_prior), off_p = std::fabs(h_p - pb.height_prior);
    if (off_p > 2 * pb.height_sigma && off_p > off_c) {
        st->principal = PRINCIPAL_REJECTED;
        pb.lay.principal = false;
        st->m = centred;
        st->p = p_centred;
        st->samples = samples_centred;
        refresh_px(&pb, st->samples);
    }
    pb.base = st->m;
}

/* The config of the fitted model (*out: cfg's with the image size and the camera model,
 * corners and centre derived); TRACK_ERR_NOTFOUND when it fails the config's checks. */
int model_config(const field_calib_t &st, const track_config_t &cfg, track_config_t *out)
{
    const model_t &m = st.m;
    std::string *why = st.why;
    const int W = st.W, H = st.H;
    track_config_t &c = *out;
    c = cfg;
    c.width = W;
    c.height = H;
    c.has_camera = 1;
    c.camera.fx = m.fx;
    c.camera.fy = m.fy;
    c.camera.cx = m.cx;
    c.camera.cy = m.cy;
    std::memcpy(c.camera.dist, m.dist, sizeof m.dist);
    for (int i = 0; i < 3; i++) {
        c.camera.rvec[i] = m.rvec[i];
        c.camera.tvec[i] = m.tvec[i];
    }
    track_config_derive(&c);
    std::string reason;
    if (track_config_check(&c, &reason) != TRACK_OK) {
        if (why)
            *why = "calibration gave an invalid camera: " + reason + "." + CORNERS_HINT;
        return TRACK_ERR_NOTFOUND;
    }
    return TRACK_OK;
}

/* The samples' residuals on the carpet under the fitted model (c its config), into the
 * options' outputs and *report, their RMS in *rms_m. TRACK_ERR_NOTFOUND for a field corner at
 * the image's edge when the border fits poorly. */
int measure_fit(field_calib_t *st, const track_config_t &c, track_calib_report_t *report,
                double *rms_m)
{
    const track_calib_opts_t &opts = st->opts;
    std::string *why = st->why;
    const int W = st->W, H = st->H;
    const model_t &m = st->m;
    const problem_t &pb = st->pb;
    const std::vector<sample_t> &samples = st->samples;
    const cv::Point2d *corner = st->corner;
    const int *idx = st->idx;
    /* A border cut by the image's edge gives lines fitted to part of a side, or to the edge.
     * Where the fitted model puts the field's corners says so (the straight lines' own
     * intersections lie outside the corners under a barrel lens, and may leave the image while
     * the border does not). A corner just outside can still fit well (the rest of its sides
     * holds the model); with a poor fit (below) it is refused. */
    int edge_corner = -1;
    for (int kk = 0; kk < 4 && !opts.check_only && edge_corner < 0; kk++) {
        const double edge = 3, u = c.corners_px[kk][0], v = c.corners_px[kk][1];
        if (u < edge || v < edge || u > W - 1 - edge || v > H - 1 - edge)
            edge_corner = kk;
    }
    /* Report: carpet residuals of the samples, and corners. */
    std::vector<cv::Point2d> gpts;
    to_carpet(m, pb.px, &gpts);
    double ss = 0, mx = 0;
    std::vector<double> res;
    for (size_t i = 0; i < gpts.size(); i++) {
        double e = std::fabs((samples[i].axis == 0 ? gpts[i].x : gpts[i].y) - samples[i].value);
        ss += e * e;
        mx = std::max(mx, e);
        res.push_back(e);
    }
    const double rms = std::sqrt(ss / std::max<size_t>(1, gpts.size()));
    if (edge_corner >= 0 && rms > 0.0005) {
        char buf[500];
        const int kk = edge_corner;
        std::snprintf(buf, sizeof buf,
                      "the field's corner (%+.2f, %+.2f) m is at or beyond the image's edge, at "
                      "(%.1f, %.1f) px in a %d x %d image, and the border fits poorly (%.2f mm "
                      "RMS, max %.2f mm): the whole border, with a few pixels of carpet around "
                      "it, must be in view (move, turn or raise the camera, or use a wider lens)",
                      TRACK_CORNERS_M[kk][0], TRACK_CORNERS_M[kk][1], c.corners_px[kk][0],
                      c.corners_px[kk][1], W, H, 1000 * rms, 1000 * mx);
        fail(why, buf);
        return TRACK_ERR_NOTFOUND;
    }
    if (opts.samples_out)
        *opts.samples_out = pb.px;
    if (opts.residuals_out) {
        opts.residuals_out->clear();
        for (double e : res)
            opts.residuals_out->push_back(1000 * e);
    }
    double crms = 0;
    {
        for (int kk = 0; kk < 4; kk++) {
            double dx = c.corners_px[kk][0] - corner[idx[kk]].x,
                   dy = c.corners_px[kk][1] - corner[idx[kk]].y;
            crms += dx * dx + dy * dy;
        }
        crms = std::sqrt(crms / 4);
    }
    if (report) {
        report->samples = (int)gpts.size();
        report->rms_mm = 1000 * rms;
        report->max_mm = 1000 * mx;
        report->corner_rms_px = crms;
        report->corner_at_edge = edge_corner >= 0;
        report->focal_px = m.fx;
        report->k1 = m.dist[0];
        report->k2 = m.dist[1];
        report->p1 = m.dist[2];
        report->p2 = m.dist[3];
        report->cx = m.cx;
        report->cy = m.cy;
        report->principal = st->self_cal ? st->principal : PRINCIPAL_GIVEN;
        report->principal_height_change = st->principal_height_change;
        report->height_sd_m = st->self_cal ? height_sd(pb, st->p) : 0;
        cv::Matx33d R;
        cv::Rodrigues(m.rvec, R);
        report->tilt_deg = std::acos(std::min(1.0, std::fabs(R(2, 2)))) * 180 / M_PI;
    }
    *rms_m = rms;
    return TRACK_OK;
}

/* A ball pushed by the robot is up to half hidden by its top: with a camera far up or a
 * wide lens the rest can fall under a fixed minimum area (the default 25 px lost the ball in
 * most pushing frames of a camera 2.4 m up with f 486 px, where a free ball is 35-38 px).
 * The minimum is lowered to 30 % of the smallest ball image on the field (at a corner), never
 * raised above what the config had, and not below 6 px. (The patches' minimum is left as
 * it is: on a camera 3 m up with f 420 px, where a patch is 33 px at the far corners, 25
 * and 10 px saw the robot in the same frames, drl-track-cameras' `far`.) Also the smallest
 * patch image on the field into *report. */
void lower_min_ball_area(track_config_t *cfg, track_calib_report_t *report)
{
    track_config_t &c = *cfg;
    {
        /* The ball's radius in the image is its centre's height at the tracker's scale there. */
        track_geometry_t g(c);
        double r_min = 1e9, patch_min = 1e9;
        for (int kk = 0; kk < 4; kk++) {
            const double x = TRACK_CORNERS_M[kk][0], y = TRACK_CORNERS_M[kk][1];
            const double ppm = g.px_per_m(x, y, c.ball_height_m),
                         ppm_top = g.px_per_m(x, y, c.robot_top_height_m);
            if (ppm > 0)
                r_min = std::min(r_min, c.ball_height_m * ppm);
            if (ppm_top > 0)
                patch_min = std::min(patch_min, c.patch_size_m[0] * c.patch_size_m[1] *
                                                    ppm_top * ppm_top);
        }
        if (r_min < 1e9)
            c.min_ball_area_px = std::min(c.min_ball_area_px,
                                          std::max(6, (int)std::lround(0.3 * M_PI * r_min * r_min)));
        if (report && patch_min < 1e9)
            report->patch_px = patch_min;
    }
}

}  // namespace

int track_calibrate_field(const cv::Mat &bgr, const track_calib_opts_t &opts, track_config_t *cfg,
                          track_calib_report_t *report, std::string *why)
{
    if (bgr.empty() || bgr.type() != CV_8UC3) {
        fail(why, "calibration needs a colour (BGR) frame");
        return TRACK_ERR_MALFORMED;
    }
    if (opts.intrinsics && (!(opts.intrinsics->fx > 0) || !(opts.intrinsics->fy > 0))) {
        fail(why, "intrinsics: fx and fy must be > 0");
        return TRACK_ERR_ARG;
    }
    field_calib_t st(bgr, opts, why);
    line_evidence(bgr, &st.mask, &st.white);
    int status = border_corners(&st);
    if (status == TRACK_OK)
        status = fit_border_sides(&st);
    if (status == TRACK_OK)
        status = order_field_corners(&st, report);
    if (status == TRACK_OK)
        status = collect_samples(&st);
    if (status == TRACK_OK)
        status = initial_model(&st);
    if (status != TRACK_OK)
        return status;
    first_fit(&st);
    add_centre_line(&st, *cfg);
    if (!opts.check_only)
        drop_far_samples(&st.samples, &st.pb, &st.p, &st.m);
    free_principal(&st);

    track_config_t c;
    double rms = 0;
    status = model_config(st, *cfg, &c);
    if (status == TRACK_OK)
        status = measure_fit(&st, c, report, &rms);
    if (status != TRACK_OK)
        return status;
    if (opts.check_only) {
        *cfg = c;
        return TRACK_OK;
    }
    if (rms > 0.01) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "the border does not fit the field's shape: the line samples are %.1f mm "
                      "(RMS) off their lines after the fit.", 1000 * rms);
        if (why)
            *why = std::string(buf) + CORNERS_HINT;
        return TRACK_ERR_NOTFOUND;
    }
    lower_min_ball_area(&c, report);
    *cfg = c;
    return TRACK_OK;
}

int track_calibrate(const cv::Mat &bgr, double camera_height_m, track_config_t *cfg,
                    std::string *why)
{
    if (!(camera_height_m > 0)) {
        if (why)
            *why = "camera height must be > 0";
        return TRACK_ERR_ARG;
    }
    track_calib_opts_t o = {nullptr, camera_height_m, nullptr, 0, nullptr, nullptr, 0, 0};
    return track_calibrate_field(bgr, o, cfg, nullptr, why);
}
