/* drl-track's tracker: finds the robot (two colour patches on its top) and the ball in an
 * overhead BGR frame and gives their positions in the field frame of sim/field.h.
 *
 * Pipeline per frame (track_tracker_t::process):
 *   1. a colour table (64^3 BGR cells -> class bits, built once from the HSV ranges) labels every
 *      coarse_step-th pixel: a cheap, coarse mask per class;
 *   2. contours of the coarse masks give candidate blobs; the ball is the largest orange one,
 *      the robot the front/back pair whose distance on the field is closest to the patch distance;
 *   3. each chosen blob is re-segmented at full resolution in a small window, opened
 *      (morphology), and its largest connected component is kept; the centroid is weighted by
 *      each pixel's colour likelihood (a soft mask: full weight well inside the HSV window,
 *      falling to 0 at its edges), which is steadier than a binary mask's on small patches.
 *      Patches must have the size the geometry expects there, may not touch the image's edge
 *      (partly out of view), and the ball's disc is cleared from the patch masks first (its
 *      blurred rim can take a yellow patch's hue);
 *   4. centroids are undistorted (cv::undistortPoints with the lens model) and their rays are
 *      intersected with the plane of the object's height: the robot's top patches (75 mm up)
 *      and the ball's centre (21.35 mm up) land where they are on the carpet. A config without
 *      a lens model (the older form: four corners and the camera centre) uses the carpet
 *      homography and the same parallax correction from the camera centre;
 *   5. a ball next to the robot can be partly hidden by the robot's top (it is higher, and
 *      off-centre the camera sees past its edge): then the ball's centre comes from a circle
 *      fitted to the part of its outline that does not touch the robot's top in the image,
 *      then refined by the edges along the rays clear of the top (see ball_fit_rays);
 *   6. the robot's pose from the centroids is the start of a fit of the two patch rectangles to
 *      the pixels of its top (config pose_fit; see src/pose_fit.h): position, heading,
 *      patch sizes and edge blur, the colours solved per step, chroma weighted by a quarter.
 *      The patches' edges fix the heading several times better than their centroids;
 *   7. a ball clear of the robot's top: its centre from a circle through its outline's edges,
 *      each found along a ray from the first centre between the ball's colour and that ray's
 *      own background (config ball_fit; see ball_fit_rays).
 *
 * Contract. Input: a track_config_t that passes track_config_check (asserted at construction)
 * and CV_8UC3 BGR frames of its size. Output per frame: a track_result_t, positions in metres and
 * radians in the field frame of sim/field.h, pixel values at full resolution. Errors: a frame of
 * another type or size is TRACK_ERR_MALFORMED (and nothing seen); nothing found is not an error
 * (the seen flags say so). The tracker allocates its tables at construction; OpenCV may allocate
 * small buffers per frame. It keeps state from frame to frame (the pose fit's patch sizes and
 * blur, the ball's radius ratio): one tracker per camera.
 *
 * C++ (OpenCV); error convention as elsewhere: 0 ok, negative track_status_t. */
#ifndef TRACK_TRACK_TRACKER_H
#define TRACK_TRACK_TRACKER_H

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/field.h"
#include "track/track_config.h"
#include "track/track_geometry.h"

/* What one frame showed. Positions in the field frame (m, rad); pixel values full resolution. */
typedef struct {
    int robot_seen, ball_seen;
    field_pose_t robot;
    field_point_t ball;
    double front_px[2], back_px[2], ball_px[2]; /* blob centroids (u, v) */
    double front_area_px, back_area_px, ball_area_px;
    double patch_distance_m;                    /* measured, 0 when no pair was found */
} track_result_t;

class track_pose_fit_t; /* the rectangle fit of step 6 (src/pose_fit.h) */

class track_tracker_t {
public:
    /* cfg must pass track_config_check (asserted). */
    explicit track_tracker_t(const track_config_t &cfg);
    ~track_tracker_t();
    track_tracker_t(const track_tracker_t &) = delete;
    track_tracker_t &operator=(const track_tracker_t &) = delete;
    /* Finds robot and ball in a CV_8UC3 BGR frame of the configured size. Returns TRACK_OK
     * (also when nothing is seen: see the flags) or TRACK_ERR_MALFORMED (type or size wrong;
     * *out then says nothing seen). */
    int process(const cv::Mat &bgr, track_result_t *out);
    const track_config_t &config() const { return cfg_; }
    const track_geometry_t &geometry() const { return geo_; }

private:
    struct blob_t {
        double u, v, area; /* coarse centroid, area (full-resolution pixels) */
        cv::Rect box;      /* full-resolution bounding box */
    };
    /* refine's mixing model of one class: the colour G around the patch (the robot's top), the
     * patch's P - G, and |P - G|^2 (0: no model). */
    struct mix_model_t {
        double top_bgr[3], patch_minus_top[3], contrast2;
    };
    /* The ball fits' scratch (reused from frame to frame) and what they learn over frames. */
    struct ball_fit_state_t {
        std::vector<cv::Point2d> outline, ray_edges, ray_kept; /* circle fits' points */
        std::vector<cv::Point2f> top_poly; /* the robot's top in the image */
        double radius_ratio = 0; /* clear balls' fitted radius / the expected one (their mean) */
        int radius_n = 0;        /* how many clear balls that mean is over (at most 50) */
    };
    void build_reach();
    void coarse(const cv::Mat &bgr);
    void candidates(int cls, std::vector<blob_t> *out, int min_area);
    bool refine(const cv::Mat &bgr, int cls, const blob_t &b, double c[2], double *area);
    double mixing_model(const cv::Mat &bgr, const cv::Rect &box, int best, double P[3],
                        double PG[3]);
    double px_per_m(double u, double v, double z, field_point_t *where = nullptr) const;
    void find_ball(const cv::Mat &bgr, track_result_t *out, double ball_c[2], double ball_avoid[3]);
    void find_robot(const cv::Mat &bgr, track_result_t *out, const double ball_avoid[3]);
    void place_ball(const cv::Mat &bgr, track_result_t *out, const double ball_c[2]);
    bool ball_fit_unhidden(const track_result_t &r, double c[2], bool *near_top);
    bool ball_fit_rays(const cv::Mat &bgr, double c[2], const std::vector<cv::Point2f> *hide);
    double ball_radius_px(const double c[2]) const; /* expected, at image point c; 0: none */
    bool fit_pose(const cv::Mat &bgr, double mid[2], double *theta);

    track_config_t cfg_;
    track_geometry_t geo_;
    std::vector<uint8_t> class_lut_; /* (b>>2)<<12 | (g>>2)<<6 | (r>>2) -> class bits */
    std::vector<uint8_t> likelihood_lut_[3]; /* same index -> colour likelihood 0..255 per class */
    cv::Mat coarse_[3];   /* coarse masks: ball, front, back */
    cv::Mat reach_mask_;  /* coarse cells that can hold the ball or a patch (see build_reach) */
    std::vector<std::vector<cv::Point>> contours_;
    std::vector<blob_t> blobs_[3]; /* candidates per class, largest first */
    /* refine: the window's mask, opened by open_kernel_, its components; the chosen one */
    cv::Mat window_mask_, window_opened_, open_kernel_, labels_, label_stats_, label_centroids_;
    cv::Mat component_;
    cv::Rect last_window_; /* refine's last window and component, for ball_fit_unhidden */
    int last_label_ = 0;
    /* mixing_model: the component grown by 2 px, its kernel, the channels of the pixels around */
    cv::Mat component_grown_, grow_kernel_;
    std::vector<uint8_t> around_[3];
    mix_model_t mix_[3] = {};
    std::unique_ptr<track_pose_fit_t> pose_fit_;
    ball_fit_state_t ball_;
};

/* Class bits of the colour table. */
enum { TRACK_CLASS_BALL = 0, TRACK_CLASS_FRONT = 1, TRACK_CLASS_BACK = 2 };

#endif
