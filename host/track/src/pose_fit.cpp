/* The robot's pose from the two patch rectangles fitted to its top's pixels (see pose_fit.h). */
#include "pose_fit.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "track_lut.h"
#include "track/track_tracker.h"

namespace {

/* The colour metric of the model fits: luminance at full weight, chroma at chroma_w, since a
 * camera's 4:2:0 chroma (MJPG) has a quarter of the samples and coarser quantisation:
 * chroma_w x.y + (1 - chroma_w) (x.l)(y.l), l the unit luminance direction in BGR (BT.601). */
constexpr double CHROMA_W = 0.25;

constexpr double LUMA_NORM = 0.668555158532189; /* |(0.114, 0.587, 0.299)| */
constexpr double LUMA_DIR[3] = {0.114 / LUMA_NORM, 0.587 / LUMA_NORM, 0.299 / LUMA_NORM};

inline double colour_dot(const double x[3], const double y[3])
{
    const double lx = LUMA_DIR[0] * x[0] + LUMA_DIR[1] * x[1] + LUMA_DIR[2] * x[2],
                 ly = LUMA_DIR[0] * y[0] + LUMA_DIR[1] * y[1] + LUMA_DIR[2] * y[2];
    return CHROMA_W * (x[0] * y[0] + x[1] * y[1] + x[2] * y[2]) + (1 - CHROMA_W) * lx * ly;
}

/* The cover of a blurred edge at signed distance dist inside it, blurred over a half-width w:
 * a smoothstep from 0 at -w to 1 at +w; *slope is its derivative in dist. */
inline double edge_cover(double dist, double w, double *slope)
{
    const double t = (dist + w) / (2 * w);
    if (t <= 0 || t >= 1) {
        *slope = 0;
        return t <= 0 ? 0 : 1;
    }
    *slope = 6 * t * (1 - t) / (2 * w);
    return t * t * (3 - 2 * t);
}

/* W x for the metric of colour_dot, so that colour_dot(x, y) = (W x).y. */
inline void colour_metric(const double x[3], double out[3])
{
    const double lx = LUMA_DIR[0] * x[0] + LUMA_DIR[1] * x[1] + LUMA_DIR[2] * x[2];
    for (int ch = 0; ch < 3; ch++)
        out[ch] = CHROMA_W * x[ch] + (1 - CHROMA_W) * lx * LUMA_DIR[ch];
}

typedef track_pose_fit_t F;

void to_array(const track_pose_params_t &p, double a[F::NP])
{
    a[F::P_X] = p.x;
    a[F::P_Y] = p.y;
    a[F::P_THETA] = p.theta;
    a[F::P_HALF_DIST] = p.half_distance_m;
    a[F::P_LENGTH] = p.length_m;
    a[F::P_WIDTH] = p.width_m;
    a[F::P_BLUR] = p.blur_m;
}

track_pose_params_t from_array(const double a[F::NP])
{
    return track_pose_params_t{a[F::P_X],      a[F::P_Y],     a[F::P_THETA], a[F::P_HALF_DIST],
                               a[F::P_LENGTH], a[F::P_WIDTH], a[F::P_BLUR]};
}

/* Prior weight of the colours (in pixels' worth) and Huber's threshold (grey levels, in
 * colour_dot's metric). */
constexpr double PRIOR_PX = 0.5, HUBER_K = 20.0;

}  // namespace

namespace {

/* The camera's local affine map at the field point mid on the plane z; false where it does not
 * project or is degenerate. */
bool local_map(const track_geometry_t &geo, const double mid[2], double z, double *u0,
               double *v0, double J[4], double Ji[4], double *px_per_m)
{
    double ux, vx, uy, vy;
    const double h = 0.01;
    if (!geo.to_pixel(mid[0], mid[1], z, u0, v0) ||
        !geo.to_pixel(mid[0] + h, mid[1], z, &ux, &vx) ||
        !geo.to_pixel(mid[0], mid[1] + h, z, &uy, &vy))
        return false;
    /* pixel offset = J field offset; field offset = Ji pixel offset. */
    J[0] = (ux - *u0) / h;
    J[1] = (uy - *u0) / h;
    J[2] = (vx - *v0) / h;
    J[3] = (vy - *v0) / h;
    const double det = J[0] * J[3] - J[1] * J[2];
    if (!(std::fabs(det) > 1e-6))
        return false;
    Ji[0] = J[3] / det;
    Ji[1] = -J[1] / det;
    Ji[2] = -J[2] / det;
    Ji[3] = J[0] / det;
    *px_per_m = std::sqrt(std::fabs(det));
    return true;
}

}  // namespace

/* The region's pixels, but for the ball's colour (a ball touching the robot): the robot's top
 * (shrunk by 1.5 mm, its edge mixes with the carpet), or where the top is not configured
 * larger, the patches with a margin of 3 mm. False when fewer than 40. */
bool track_pose_fit_t::gather(const cv::Mat &bgr, const track_config_t &cfg,
                              const uint8_t *class_lut, const local_map_t &map, double theta)
{
    const double *J = map.J, *Ji = map.Ji;
    const double u0 = map.u0, v0 = map.v0;
    const double off = cfg.robot_centre_offset_m, L0 = cfg.patch_size_m[0],
                 W0 = cfg.patch_size_m[1], d0 = 0.5 * cfg.patch_distance_m;
    double hs_lo = off - 0.5 * cfg.robot_size_m + 0.0015,
           hs_hi = off + 0.5 * cfg.robot_size_m - 0.0015, ht = 0.5 * cfg.robot_size_m - 0.0015;
    hs_lo = std::min(hs_lo, -d0 - 0.5 * L0 - 0.003);
    hs_hi = std::max(hs_hi, d0 + 0.5 * L0 + 0.003);
    ht = std::max(ht, 0.5 * W0 + 0.003);
    const double c0 = std::cos(theta), s0 = std::sin(theta);
    /* The region's farthest point from the midpoint, in pixels (J's Frobenius norm bounds its
     * gain), gives the window searched. */
    const double reach = std::hypot(std::max(std::fabs(hs_lo), std::fabs(hs_hi)), ht) *
                             std::sqrt(J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3]) + 1;
    const int ua = std::max(0, (int)std::floor(u0 - reach)),
              ub = std::min(bgr.cols - 1, (int)std::ceil(u0 + reach)),
              va = std::max(0, (int)std::floor(v0 - reach)),
              vb = std::min(bgr.rows - 1, (int)std::ceil(v0 + reach));
    px_.clear();
    for (int v = va; v <= vb; v++) {
        const uint8_t *row = bgr.ptr<uint8_t>(v);
        for (int u = ua; u <= ub; u++) {
            const double du = u - u0, dv = v - v0;
            const double fx = Ji[0] * du + Ji[1] * dv, fy = Ji[2] * du + Ji[3] * dv;
            const double s = c0 * fx + s0 * fy, t = -s0 * fx + c0 * fy;
            if (s < hs_lo || s > hs_hi || std::fabs(t) > ht)
                continue;
            const uint8_t *q = row + 3 * u;
            if (class_lut[lut_index(q)] & (1 << TRACK_CLASS_BALL))
                continue;
            px_.push_back(pixel_t{(float)fx, (float)fy, {q[0], q[1], q[2]}});
        }
    }
    if (px_.size() < 40)
        return false;
    cover_.resize(px_.size());
    return true;
}

/* The start: the centroid pose; sizes and blur from the last frame's fit where there is one
 * (they are the robot's and the camera's, not the frame's), else from the config's, with a
 * blur of 1.2 px. */
track_pose_params_t track_pose_fit_t::start(const track_config_t &cfg, const local_map_t &map,
                                            double theta) const
{
    track_pose_params_t p = {0, 0, theta, 0.5 * cfg.patch_distance_m, cfg.patch_size_m[0],
                             cfg.patch_size_m[1], 1.2 / map.px_per_m};
    if (shape_.half_distance_m > 0) {
        p.half_distance_m = shape_.half_distance_m;
        p.length_m = shape_.length_m;
        p.width_m = shape_.width_m;
        p.blur_m = shape_.blur_px / map.px_per_m;
    }
    return p;
}

/* Pixels well inside a patch or well away from both (1.5 px beyond the start's blurred edges)
 * keep their cover through the fit: they count once, as sums per colour, and only the rest,
 * near the edges, per step; those are moved to the front of px_ (nband_ of them). */
void track_pose_fit_t::split_fixed(const track_pose_params_t &p, double px_per_m)
{
    nband_ = 0;
    fixed_ = fixed_sums_t{};
    const double c = std::cos(p.theta), sn = std::sin(p.theta), d = p.half_distance_m,
                 hl = 0.5 * p.length_m, hw = 0.5 * p.width_m, mg = p.blur_m + 1.5 / px_per_m;
    for (size_t k = 0; k < px_.size(); k++) {
        const pixel_t px = px_[k];
        const double s = c * px.x + sn * px.y, t = -sn * px.x + c * px.y;
        const double et = hw - std::fabs(t);
        int cls = 0; /* 0 top, 1 front, 2 back; -1 near an edge */
        for (int side = 0; side < 2 && cls >= 0; side++) {
            const double es = hl - std::fabs(side == 0 ? s - d : s + d);
            if (es > mg && et > mg)
                cls = 1 + side;
            else if (!(es < -mg || et < -mg))
                cls = -1;
        }
        if (cls < 0) {
            std::swap(px_[nband_], px_[k]);
            nband_++;
            continue;
        }
        const double q[3] = {(double)px.bgr[0], (double)px.bgr[1], (double)px.bgr[2]};
        fixed_.n[cls] += 1;
        for (int ch = 0; ch < 3; ch++)
            fixed_.sum[cls][ch] += q[ch];
        fixed_.qq[cls] += colour_dot(q, q);
    }
}

/* The edge pixels' covers and slopes under p into cover_, and the three colours (rows top,
 * front, back) that fit best for them, by linear least squares with the prior's pull. False
 * when the colours' normal equations are singular. */
bool track_pose_fit_t::solve_colours(const track_pose_params_t &p, cv::Matx33d *X)
{
    const double c = std::cos(p.theta), sn = std::sin(p.theta), d = p.half_distance_m,
                 hl = 0.5 * p.length_m, hw = 0.5 * p.width_m, w = p.blur_m;
    cv::Matx33d N = cv::Matx33d::eye() * PRIOR_PX, R;
    for (int r = 0; r < 3; r++) {
        N(r, r) += fixed_.n[r];
        for (int ch = 0; ch < 3; ch++)
            R(r, ch) = PRIOR_PX * prior_[r][ch] + fixed_.sum[r][ch];
    }
    for (size_t k = 0; k < nband_; k++) {
        const pixel_t &px = px_[k];
        cover_t &m = cover_[k];
        const double qx = px.x - p.x, qy = px.y - p.y;
        const double s = c * qx + sn * qy, t = -sn * qx + c * qy;
        uint8_t edge = 0;
        /* A blurred rectangle's cover: the product of its two edge profiles (smoothsteps of
         * the distances inside its end and side edges; exact for a separable blur). */
        const double et = hw - std::fabs(t);
        double dMt, dMs;
        const double Mt = edge_cover(et, w, &dMt);
        for (int side = 0; side < 2; side++) {
            const double sc = side == 0 ? s - d : s + d; /* along the heading from the centre */
            const double es = hl - std::fabs(sc), Ms = edge_cover(es, w, &dMs);
            m.M[side] = (float)(Ms * Mt);
            /* dM / dp through es (the end edges) and et (the side edges). */
            const double gs = dMs * Mt, gt = dMt * Ms;
            const double ss = sc >= 0 ? gs : -gs, st = t >= 0 ? gt : -gt;
            float *j = m.j[side];
            j[P_X] = (float)(ss * c - st * sn);
            j[P_Y] = (float)(ss * sn + st * c);
            j[P_THETA] = (float)(-ss * t + st * s);
            j[P_HALF_DIST] = (float)(side == 0 ? ss : -ss);
            j[P_LENGTH] = (float)(0.5 * gs);
            j[P_WIDTH] = (float)(0.5 * gt);
            j[P_BLUR] = (float)(-(gs * es + gt * et) / w);
            if (gs != 0 || gt != 0)
                edge |= 1 << side;
        }
        m.edge = edge;
        const double a[3] = {1 - m.M[0] - m.M[1], m.M[0], m.M[1]};
        for (int r = 0; r < 3; r++) {
            for (int q = 0; q < 3; q++)
                N(r, q) += a[r] * a[q];
            for (int ch = 0; ch < 3; ch++)
                R(r, ch) += a[r] * px.bgr[ch];
        }
    }
    return cv::solve(N, R, *X, cv::DECOMP_CHOLESKY);
}

void track_pose_fit_t::evaluate(const track_pose_params_t &p, eval_t *e)
{
    *e = eval_t{};
    cv::Matx33d X; /* rows G, Pf, Pb */
    if (!solve_colours(p, &X)) {
        e->cost = HUGE_VAL;
        return;
    }
    double Df[3], Db[3];
    for (int ch = 0; ch < 3; ch++) {
        Df[ch] = X(1, ch) - X(0, ch);
        Db[ch] = X(2, ch) - X(0, ch);
    }
    const double ff = colour_dot(Df, Df), bb = colour_dot(Db, Db), fb = colour_dot(Df, Db);
    double WDf[3], WDb[3];
    colour_metric(Df, WDf);
    colour_metric(Db, WDb);
    double sff[NP][NP] = {}, sbb[NP][NP] = {}, sfb[NP][NP] = {};
    /* The fixed pixels' squared residuals from their sums (no Huber: pure colours). */
    for (int cl = 0; cl < 3; cl++) {
        const double x[3] = {X(cl, 0), X(cl, 1), X(cl, 2)};
        e->cost += fixed_.qq[cl] - 2 * colour_dot(x, fixed_.sum[cl]) +
                   fixed_.n[cl] * colour_dot(x, x);
    }
    for (size_t k = 0; k < nband_; k++) {
        const pixel_t &px = px_[k];
        const cover_t &m = cover_[k];
        double r[3];
        for (int ch = 0; ch < 3; ch++)
            r[ch] = px.bgr[ch] - (X(0, ch) + m.M[0] * Df[ch] + m.M[1] * Db[ch]);
        /* Huber: JPEG ringing and stray pixels weigh linearly, not squared. */
        const double r2 = colour_dot(r, r), ar = std::sqrt(r2),
                     wr = ar <= HUBER_K ? 1 : HUBER_K / ar;
        e->cost += ar <= HUBER_K ? r2 : 2 * HUBER_K * ar - HUBER_K * HUBER_K;
        const float *jf = m.j[0], *jb = m.j[1];
        /* A = ff Sff + fb (Sfb + Sfb^T) + bb Sbb with S.. the wr-weighted sums of the slope
         * products: a pixel on one patch's edge adds to one of them only. */
        for (int side = 0; side < 2; side++) {
            if (!(m.edge & (1 << side)))
                continue;
            const float *j = m.j[side];
            const double *WD = side == 0 ? WDf : WDb;
            double(*S)[NP] = side == 0 ? sff : sbb;
            const double rs = wr * (WD[0] * r[0] + WD[1] * r[1] + WD[2] * r[2]);
            for (int a = 0; a < NP; a++) {
                e->g[a] += j[a] * rs;
                const double ja = wr * j[a];
                for (int b = a; b < NP; b++)
                    S[a][b] += ja * j[b];
            }
        }
        if (m.edge == 3)
            for (int a = 0; a < NP; a++)
                for (int b = 0; b < NP; b++)
                    sfb[a][b] += wr * jf[a] * jb[b];
    }
    for (int a = 0; a < NP; a++)
        for (int b = a; b < NP; b++)
            e->A[a][b] = ff * sff[a][b] + fb * (sfb[a][b] + sfb[b][a]) + bb * sbb[a][b];
}

/* Levenberg-Marquardt from *p. With sizes and blur carried over from the last frame, two steps
 * reach what twelve do on the benchmark's frames; four at most. */
bool track_pose_fit_t::iterate(track_pose_params_t *p, double px_per_m)
{
    bool converged = false;
    eval_t cur, trial_e;
    evaluate(*p, &cur);
    double lambda = 1e-3;
    double prm[NP];
    to_array(*p, prm);
    for (int it = 0; it < 4 && !converged; it++) {
        cv::Matx<double, NP, NP> Ad;
        cv::Vec<double, NP> gv;
        for (int a = 0; a < NP; a++) {
            gv[a] = cur.g[a];
            for (int b = a; b < NP; b++)
                Ad(a, b) = Ad(b, a) = cur.A[a][b];
            Ad(a, a) += lambda * cur.A[a][a] + 1e-12;
        }
        cv::Vec<double, NP> step;
        if (!cv::solve(Ad, gv, step, cv::DECOMP_CHOLESKY)) {
            lambda *= 10;
            continue;
        }
        double trial[NP];
        for (int i = 0; i < NP; i++)
            trial[i] = prm[i] + step[i];
        if (!(trial[P_BLUR] > 0.2 / px_per_m) || !(trial[P_LENGTH] > 0) || !(trial[P_WIDTH] > 0)) {
            lambda *= 10;
            continue;
        }
        evaluate(from_array(trial), &trial_e);
        if (trial_e.cost < cur.cost) {
            std::memcpy(prm, trial, sizeof prm);
            cur = trial_e;
            lambda = std::max(1e-6, lambda / 10);
            /* 0.017 degree, 0.03 mm: far below the noise */
            converged = std::fabs(step[P_THETA]) < 3e-4 && std::hypot(step[P_X], step[P_Y]) < 3e-5;
        } else {
            lambda *= 10;
            converged = lambda > 1e4;
        }
    }
    *p = from_array(prm);
    return converged;
}

bool track_pose_fit_t::fit(const cv::Mat &bgr, const track_config_t &cfg,
                           const track_geometry_t &geo, const uint8_t *class_lut,
                           const double prior_bgr[3][3], double mid[2], double *theta)
{
    local_map_t map;
    if (!local_map(geo, mid, cfg.robot_top_height_m, &map.u0, &map.v0, map.J, map.Ji,
                   &map.px_per_m))
        return false;
    if (!gather(bgr, cfg, class_lut, map, *theta))
        return false;
    track_pose_params_t p = start(cfg, map, *theta);
    std::memcpy(prior_, prior_bgr, sizeof prior_);
    split_fixed(p, map.px_per_m);
    iterate(&p, map.px_per_m);
    /* Ends near the start, with sizes and blur a camera can give. */
    const double L0 = cfg.patch_size_m[0], W0 = cfg.patch_size_m[1],
                 d0 = 0.5 * cfg.patch_distance_m;
    const double moved = std::hypot(p.x, p.y),
                 turned = std::fabs(std::remainder(p.theta - *theta, 2 * M_PI));
    if (!(moved < 0.005 && turned < 0.1 && p.half_distance_m > 0.6 * d0 &&
          p.half_distance_m < 1.4 * d0 && p.length_m > 0.5 * L0 && p.length_m < 1.6 * L0 &&
          p.width_m > 0.5 * W0 && p.width_m < 1.6 * W0 && p.blur_m * map.px_per_m < 6))
        return false;
    mid[0] += p.x;
    mid[1] += p.y;
    *theta = p.theta;
    shape_ = patch_shape_t{p.half_distance_m, p.length_m, p.width_m, p.blur_m * map.px_per_m};
    return true;
}
