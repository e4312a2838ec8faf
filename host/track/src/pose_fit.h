/* The robot's pose from the two patch rectangles (the tracker's step 6, config pose_fit; internal
 * to drl_track): rectangles of length L along the heading and width W, centres d either side
 * of the midpoint, fitted to the pixels of the robot's top, where a pixel's colour
 * is the top's G, the front's Pf and the back's Pb mixed by the rectangles' cover of it:
 * q = G + Mf (Pf - G) + Mb (Pb - G), their edges blurred over a half-width w. Levenberg-Marquardt
 * over (x, y, theta, d, L, W, w); at every step the three colours are solved by linear least
 * squares for the geometry, so shading, the shadow and the camera's colour response need no
 * model, and the sizes and the blur are fitted so that a config's nominal sizes, the optics and
 * motion blur do not bias the pose. Residuals are measured with luminance at full weight and
 * chroma at a quarter (a camera's 4:2:0 chroma, as in MJPG, has a quarter of the samples), under
 * Huber's loss. Centroids use a patch's area; the fit uses its edges, above all the long ones,
 * which fix the heading several times better on a patch a dozen pixels across. Around the pose
 * the image is mapped to the plane of the top by the camera's local affine map (lens and
 * perspective vary little over the top). Keeps *mid and *theta, returning false, when too few
 * pixels are there or the fit ends far from the start or with sizes no camera gives.
 *
 * Contract. Inputs: the BGR frame; the tracker's config, geometry and colour table; the start
 * pose (the patches' midpoint on the plane of the robot's top, field frame, m; the heading,
 * rad); prior colours of the top, the front and the back patch (BGR, from the tracker's mixing
 * models). Output: the fitted pose in place, or false with it untouched. The patch sizes and
 * blur of a successful fit are kept for the next frame; the pixel buffers are reused, so a fit
 * allocates only while they grow. */
#ifndef TRACK_POSE_FIT_H
#define TRACK_POSE_FIT_H

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "track/track_config.h"
#include "track/track_geometry.h"

/* The fitted parameters: the midpoint's offset from the start (m, field frame), the heading
 * (rad), the patch centres' half distance, a patch's length and width (m), the edges' blur
 * half-width (m on the top's plane). */
struct track_pose_params_t {
    double x, y, theta, half_distance_m, length_m, width_m, blur_m;
};

class track_pose_fit_t {
public:
    /* prior_bgr rows: the top's colour, the front patch's, the back patch's. */
    bool fit(const cv::Mat &bgr, const track_config_t &cfg, const track_geometry_t &geo,
             const uint8_t *class_lut, const double prior_bgr[3][3], double mid[2],
             double *theta);

    /* The index of each parameter in a slope or normal-equation row. */
    enum { P_X, P_Y, P_THETA, P_HALF_DIST, P_LENGTH, P_WIDTH, P_BLUR, NP };

private:
    /* The camera's local affine map at the start pose: pixel offset = J field offset. */
    struct local_map_t {
        double u0, v0;  /* the start midpoint's pixel */
        double J[4], Ji[4];
        double px_per_m; /* sqrt |det J| */
    };
    struct pixel_t {
        float x, y;     /* field offset from the start pose's midpoint, m */
        uint8_t bgr[3]; /* its colour */
    };
    struct cover_t {
        float M[2], j[2][NP]; /* cover of front and back, their slopes in the parameters */
        uint8_t edge;         /* bit 0, 1: a slope in the front's, the back's cover */
    };
    /* Pixels whose cover the fit leaves alone, as sums per class (top, front, back). */
    struct fixed_sums_t {
        double n[3], sum[3][3], qq[3]; /* count, sum of colours, sum of q^T W q */
    };
    /* One evaluation: the cost and the normal equations' A (upper triangle; J^T W J) and g
     * (J^T W r), the colours held at their least-squares values for this geometry. */
    struct eval_t {
        double cost = 0, A[NP][NP] = {}, g[NP] = {};
    };
    struct patch_shape_t { /* the last fit's patch geometry, kept from frame to frame */
        double half_distance_m, length_m, width_m; /* patch centres' half distance, a patch's size */
        double blur_px;                            /* the edges' blur half-width */
    };

    bool gather(const cv::Mat &bgr, const track_config_t &cfg, const uint8_t *class_lut,
                const local_map_t &map, double theta);
    track_pose_params_t start(const track_config_t &cfg, const local_map_t &map,
                              double theta) const;
    void split_fixed(const track_pose_params_t &p, double px_per_m);
    bool solve_colours(const track_pose_params_t &p, cv::Matx33d *X);
    void evaluate(const track_pose_params_t &p, eval_t *e);
    bool iterate(track_pose_params_t *p, double px_per_m);

    std::vector<pixel_t> px_;  /* the region's pixels: those near an edge first (nband_) */
    std::vector<cover_t> cover_; /* and the covers of the first nband_ */
    size_t nband_ = 0;
    fixed_sums_t fixed_{};
    double prior_[3][3] = {};  /* prior colours, rows top, front, back */
    patch_shape_t shape_ = {0, 0, 0, 0}; /* half_distance_m 0: none yet */
};

#endif
