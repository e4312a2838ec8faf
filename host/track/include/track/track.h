/* drl-track's algorithm: finds the robot (two colour patches on its top) and the ball in an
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
 *      the pixels of its top (config pose_fit; see fit_pose in tracker.cpp): position, heading,
 *      patch sizes and edge blur, the colours solved per step, chroma weighted by a quarter.
 *      The patches' edges fix the heading several times better than their centroids;
 *   7. a ball clear of the robot's top: its centre from a circle through its outline's edges,
 *      each found along a ray from the first centre between the ball's colour and that ray's
 *      own background (config ball_fit; see ball_fit_rays).
 * The tracker allocates its tables at construction; OpenCV may allocate small buffers per frame.
 *
 * C++ (OpenCV); error convention as elsewhere: 0 ok, negative track_status_t. */
#ifndef TRACK_TRACK_H
#define TRACK_TRACK_H

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/field.h"

/* The tracker's own range, -70..-79 (docs/DESIGN.md, "Status codes"). */
typedef enum {
    TRACK_OK = 0,
    TRACK_ERR_ARG = -70,       /* an argument is out of range */
    TRACK_ERR_IO = -71,        /* a file could not be opened, read or written */
    TRACK_ERR_FORMAT = -72,    /* a config file is not valid (missing or bad keys) */
    TRACK_ERR_MALFORMED = -73, /* an image is malformed (size, type, format, undecodable) */
    TRACK_ERR_NOTFOUND = -74   /* calibration could not find the field in the frame */
} track_status_t;

/* A short English name of a status. Never NULL. */
const char *track_status_str(int status);

/* An HSV box in OpenCV's 8-bit HSV: H 0..179 (degrees / 2), S and V 0..255, bounds inclusive.
 * h_lo > h_hi means the hue range wraps through red (e.g. 170..10). */
typedef struct {
    int h_lo, h_hi, s_lo, s_hi, v_lo, v_hi;
} track_hsv_t;

/* Corner order of track_config_t.corners_px: counter-clockwise seen from above, starting at the
 * corner on the right of the own goal line (x, y) = (-L/2, -W/2), then (+L/2, -W/2),
 * (+L/2, +W/2), (-L/2, +W/2), with L = FIELD_LENGTH, W = FIELD_WIDTH. A field corner is the
 * centre of the border line there (lines are centred on the field edges). */
extern const double TRACK_CORNERS_M[4][2];

/* OpenCV's camera model: K = [fx 0 cx; 0 fy cy; 0 0 1], distortion (k1, k2, p1, p2, k3), and
 * the pose: a field point X (m) is at R(rvec) X + tvec in camera coordinates. */
typedef struct {
    double fx, fy, cx, cy;
    double dist[5];
    double rvec[3], tvec[3];
} track_camera_t;

/* The tracker's configuration; a default-constructed one (track_config_t{}) holds the defaults
 * written here, which are those of the simulated camera (sim/camera's camera_default_config). */
typedef struct track_config {
    int width = 640, height = 480; /* expected image size, px; other sizes are malformed */
    int has_camera = 0;           /* 1: `camera` is the model used; corners_px and camera_xyz
                                     are derived from it. 0: the older plane-homography form */
    track_camera_t camera{};
    /* The four field corners in the image, TRACK_CORNERS_M order; the default is the simulated
     * camera's, rounded (config/track-sim.yml is exact). */
    double corners_px[4][2] = {{20.96, 419.23}, {549.14, 424.42}, {553.09, 78.08}, {29.65, 65.02}};
    double camera_xyz[3] = {0.02, -0.015, 2.0}; /* camera centre in the field frame, m (for
                                                   parallax) */
    double robot_top_height_m = 0.075;   /* height of the patches above the carpet */
    double ball_height_m = 0.02135;      /* height of the ball's centre (its radius) */
    double patch_distance_m = 0.038;     /* distance between the patch centres */
    double patch_distance_tol = 0.4;     /* accepted relative deviation of that distance */
    double robot_centre_offset_m = 0.0;  /* robot centre = patch midpoint + this along the
                                            heading */
    double robot_size_m = 0.075;         /* side of the robot's square top, m: where it may hide
                                            the ball (see process) */
    double patch_size_m[2] = {0.028, 0.06}; /* each patch's length (along the heading) and
                                               width, m, for the size check */
    double area_tol[2] = {0.3, 3.0};     /* accepted blob area / expected area: low, high */
    track_hsv_t ball{0, 22, 120, 255, 80, 255};
    track_hsv_t front{138, 172, 100, 255, 80, 255};
    track_hsv_t back{98, 124, 120, 255, 70, 255};
    int min_patch_area_px = 25;          /* smallest accepted patch, full-resolution pixels */
    int min_ball_area_px = 25;           /* smallest accepted ball */
    int max_blob_area_px = 4000;         /* largest accepted blob of any class */
    int morph_px = 3;                    /* opening kernel side, px: 0 or 1 (none) or odd, so the
                                            kernel is centred */
    int coarse_step = 2;                 /* stride of the coarse pass, 1..4 */
    int pose_fit = 1;                    /* 1: refine the robot's pose by fitting the two patch
                                            rectangles to the frame's pixels (see process);
                                            0: the patch centroids alone */
    int ball_fit = 1;                    /* 1: the ball's centre from a circle through its
                                            outline's edges, found along rays with each ray's
                                            own background (see process); 0: the centroid of
                                            its colour likelihood */
} track_config_t;

/* Defaults matching the synthetic camera's colours (sim/camera.h), with the corners and camera
 * centre of camera_default_config() rounded: good enough to start, calibrate for accuracy. */
track_config_t track_default_config();

/* Checks ranges (sizes, heights, HSV bounds, a convex corner quadrilateral). Returns TRACK_OK or
 * TRACK_ERR_FORMAT with a reason in *why (if why is not NULL). */
int track_config_check(const track_config_t *cfg, std::string *why);

/* Reads / writes a config as OpenCV FileStorage YAML (format in config/README.md). Missing keys
 * keep the values already in *cfg, except the calibration, which is required: the image size
 * and either the camera model (camera_matrix, distortion_coefficients, camera_rvec,
 * camera_tvec) or the older field_corners_px and camera_position_m. Load returns TRACK_OK,
 * TRACK_ERR_IO or TRACK_ERR_FORMAT (reason in *why). Save writes `made_by` (if not NULL: the
 * command that made the config) as a comment at the top. */
int track_config_load(const char *path, track_config_t *cfg, std::string *why);
int track_config_save(const char *path, const track_config_t *cfg, std::string *why,
                      const char *made_by = nullptr);

/* Fills corners_px and camera_xyz from cfg->camera (has_camera must be 1). */
void track_config_derive(track_config_t *cfg);

/* Intrinsics of a real camera, from the YAML its calibration tool wrote: OpenCV's FileStorage
 * form (camera_matrix and distortion_coefficients as opencv-matrix, image_width, image_height:
 * what OpenCV's calibration sample and drl-track --calibrate-intrinsics write) or ROS's
 * camera_info form (camera_matrix: {rows, cols, data}, distortion_model: plumb_bob,
 * distortion_coefficients: {rows, cols, data}, as camera_calibration writes). Fills fx, fy, cx,
 * cy and dist of *cam (pose untouched) and the image size. 4, 5, 8 or more coefficients are
 * accepted; the model uses k1, k2, p1, p2, k3 and refuses a file whose further (rational)
 * coefficients are not zero. Returns TRACK_OK, TRACK_ERR_IO or TRACK_ERR_FORMAT. */
int track_intrinsics_load(const char *path, track_camera_t *cam, int *width, int *height,
                          std::string *why);
/* Writes intrinsics in OpenCV's FileStorage form (with the RMS reprojection error, px). */
int track_intrinsics_save(const char *path, const track_camera_t &cam, int width, int height,
                          double rms_px, std::string *why);

/* Field geometry of a config: pixel <-> field point at a given height. With a camera model the
 * pixel is undistorted (cv::undistortPoints) and its ray meets the plane z = height; without,
 * the carpet homography gives the ray through the camera centre. */
class track_geometry_t {
public:
    explicit track_geometry_t(const track_config_t &cfg);
    /* The field point (x, y) at height z (m) seen at the image point (u, v). */
    field_point_t to_field(double u, double v, double z) const;
    /* The image point of the field point (x, y) at height z; false if behind the camera. */
    bool to_pixel(double x, double y, double z, double *u, double *v) const;
    /* Image pixels per metre at the field point (x, y) at height z, averaged over directions
     * (the square root of the local area scale); 0 if it does not project. */
    double px_per_m(double x, double y, double z) const;
    /* The camera centre in the field frame. */
    cv::Vec3d centre() const { return C_; }

private:
    bool lens_;
    cv::Matx33d K_;
    cv::Matx<double, 1, 5> D_;
    cv::Matx33d R_;    /* field -> camera */
    cv::Vec3d t_;
    cv::Matx33d H_;    /* carpet (x, y, 1) -> pixel (no camera model) */
    cv::Matx33d Hinv_; /* pixel -> carpet */
    cv::Vec3d C_;
};

/* What one frame showed. Positions in the field frame (m, rad); pixel values full resolution. */
typedef struct {
    int robot_seen, ball_seen;
    field_pose_t robot;
    field_point_t ball;
    double front_px[2], back_px[2], ball_px[2]; /* blob centroids (u, v) */
    double front_area_px, back_area_px, ball_area_px;
    double patch_distance_m;                    /* measured, 0 when no pair was found */
} track_result_t;

class track_tracker_t {
public:
    /* cfg must pass track_config_check (asserted). */
    explicit track_tracker_t(const track_config_t &cfg);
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
    void coarse(const cv::Mat &bgr);
    void candidates(int cls, std::vector<blob_t> *out, int min_area);
    bool refine(const cv::Mat &bgr, int cls, const blob_t &b, double c[2], double *area);
    double mixing_model(const cv::Mat &bgr, const cv::Rect &box, int best, double P[3],
                        double PG[3]);
    double px_per_m(double u, double v, double z, field_point_t *where = nullptr) const;
    bool ball_fit_unhidden(const track_result_t &r, double c[2], bool *near_top);
    bool ball_fit_rays(const cv::Mat &bgr, double c[2], const std::vector<cv::Point2f> *hide);
    double ball_radius_px(const double c[2]) const; /* expected, at image point c; 0: none */
    bool fit_pose(const cv::Mat &bgr, double mid[2], double *theta);

    track_config_t cfg_;
    track_geometry_t geo_;
    std::vector<uint8_t> lut_; /* (b>>2)<<12 | (g>>2)<<6 | (r>>2) -> class bits */
    std::vector<uint8_t> wlut_[3]; /* same index -> colour likelihood 0..255 per class */
    cv::Mat comp_dil_, mix_kernel_; /* mixing_model: the component grown by 2 px, its kernel */
    std::vector<uint8_t> mix_bg_[3]; /* mixing_model: the background's channels (kept, reused) */
    cv::Mat coarse_[3];        /* coarse masks: ball, front, back */
    cv::Mat reach_;            /* coarse cells that can hold the ball or a patch (see reach) */
    void reach();
    cv::Mat roi_mask_, roi_open_, cc_labels_, cc_stats_, cc_centroids_, kernel_, comp_;
    cv::Rect last_box_; /* refine's window and chosen component, for ball_fit_unhidden */
    int last_label_ = 0;
    /* refine's mixing model per class: the colour G around the patch (the robot's top), the
     * patch's P - G, and |P - G|^2 (0: no model). */
    double mix_top_bgr_[3][3] = {}, mix_patch_minus_top_[3][3] = {}, mix_contrast2_[3] = {};
    struct fit_px_t {
        float x, y;     /* field offset from the start pose's midpoint, m */
        uint8_t bgr[3]; /* its colour */
    };
    struct fit_m_t {
        float M[2], j[2][7]; /* cover of front and back, their slopes in the fit's parameters */
        uint8_t edge;        /* bit 0, 1: a slope in the front's, the back's cover */
    };
    std::vector<fit_px_t> fit_px_; /* fit_pose's pixels (kept, reused) */
    std::vector<fit_m_t> fit_m_;   /* and their covers */
    struct patch_shape_t {  /* fit_pose's patch geometry, kept from frame to frame */
        double half_distance_m, length_m, width_m; /* patch centres' half distance, a patch's size */
        double blur_px;                            /* the edges' blur half-width */
    };
    patch_shape_t fit_shape_ = {0, 0, 0, 0}; /* the last fit's; half_distance_m 0: none yet */
    std::vector<cv::Point2d> outline_, ray_edges_, ray_kept_; /* circle fits' points (reused) */
    double ball_r_ratio_ = 0; /* clear balls' fitted radius / the expected one (their mean) */
    int ball_r_n_ = 0;        /* how many clear balls that mean is over (at most 50) */
    std::vector<cv::Point2f> top_poly_;
    std::vector<std::vector<cv::Point>> contours_;
    std::vector<blob_t> cand_[3];
};

/* Class bits of the colour table. */
enum { TRACK_CLASS_BALL = 0, TRACK_CLASS_FRONT = 1, TRACK_CLASS_BACK = 2 };

/* Calibration from one still frame of the field (robot and ball may stand on it).
 *
 * Finding the border: whiteness = min(B, G, R); its excess over a local median (a top-hat that
 * ignores slow light changes) is thresholded against the local contrast, so a soft shadow or a
 * lighting gradient does not break the lines. The border is four fitted lines, not one closed
 * outline (src/border.h): Hough candidates, the quadrilateral of about the field's 1.5 : 1 whose
 * sides the line pixels cover best, each side refitted by least squares, corners at their
 * intersections; a line broken by a shadow, a hot spot or an object, or a corner a few pixels
 * off the image, still counts (or the user gives the corners). Along each side, scan lines
 * across the border line give line-centre samples (the unbroken run of whiteness around the
 * peak, so a carpet's pile or a net does not pull them); the goal end is the short side with
 * white (the goal box's lines or bars) just outside its middle, or failing that a colour there
 * unlike that beside it. Samples far off their lines after the fit (a pole's shadow across a
 * line) are dropped and the fit made again.
 *
 * The camera: every sample must lie, on the carpet, on its known field line (x = +-L/2 or
 * y = +-W/2), and samples along the centre line on x = 0. With intrinsics given (a chessboard
 * calibration) the samples are undistorted, four fitted lines give the corners, cv::solvePnP the
 * pose, and a least-squares refinement over all samples polishes the pose. Without intrinsics
 * the same least squares also fits the focal length and k1, k2 (and p1, p2 with fit_tangential;
 * principal point at the image centre, square pixels): straight field lines must come out
 * straight and in place, which is a plumb-line calibration with the field as target. The focal length of a camera looking straight
 * down is weakly determined (it trades against the camera's height): a prior on the camera height
 * (camera_height_m, sigma 5 cm if given, else 2.0 m with sigma 0.5 m) keeps it sane. */
typedef struct {
    const track_camera_t *intrinsics; /* NULL: self-calibrate f, k1, k2 (and p1, p2) */
    double camera_height_m;           /* prior on the camera height; <= 0: none given */
    const double (*corners_px)[2];    /* NULL: find the border; else 4 corners, TRACK_CORNERS_M
                                         order, at the centres of the border lines */
    int check_only;                   /* 1: fit nothing; measure the samples' residuals under
                                         `intrinsics` including its pose (for --check) */
    std::vector<cv::Point2f> *samples_out;  /* if not NULL: the line samples found (pixels) */
    std::vector<double> *residuals_out;     /* if not NULL: each sample's residual, mm */
    int fit_tangential;               /* 1: self-calibration also fits p1, p2 (0: they stay 0) */
} track_calib_opts_t;

typedef struct {
    int samples;          /* line-centre samples used */
    double rms_mm, max_mm; /* their distance from their field line on the carpet */
    double corner_rms_px; /* fitted corners vs the model's projection of the field corners */
    double focal_px, k1, k2, p1, p2;
    double tilt_deg;    /* the optical axis's angle from straight down */
    double height_sd_m; /* self-calibration: how closely the frame alone fixes the camera's
                         * height (3 standard deviations: height_sd in calibrate.cpp); else 0 */
    int corner_at_edge;   /* 1: a field corner within 3 px of the image's edge or beyond it
                           * (then the border fitted well, else calibration fails) */
    const char *goal_cue; /* what told the goal's end: the white goal-box lines, the goal's
                           * colour beyond the field, or the order of the given corners */
    double patch_px;      /* the smallest image of a patch on the field (at a corner), px */
} track_calib_report_t;

/* Fills cfg's image size and camera model (has_camera = 1; corners and centre derived); the rest
 * of *cfg is kept. Returns TRACK_OK, TRACK_ERR_MALFORMED, TRACK_ERR_ARG or TRACK_ERR_NOTFOUND
 * (reason and what to try in *why). */
int track_calibrate_field(const cv::Mat &bgr, const track_calib_opts_t &opts, track_config_t *cfg,
                          track_calib_report_t *report, std::string *why);

/* The older entry: track_calibrate_field without intrinsics, with the given height prior. */
int track_calibrate(const cv::Mat &bgr, double camera_height_m, track_config_t *cfg,
                    std::string *why);

/* Colours from one frame: the calibrated still frame with the robot and the ball standing on the
 * field, the robot facing the goal (+x) within 90 degrees. Saturated blobs on the field whose
 * hue is far from the carpet's are candidates; the pair at the patch distance (at the robot's
 * top height, about a patch's size each) is the robot, the patch nearer the goal its front; the
 * ball is the remaining blob of a ball's size. Each HSV window covers its blob's hues (10th..90th
 * percentile of its core, widened by up to 10 units but at most half-way to another window or the carpet) and its saturation and value with room for shadows. Windows
 * whose hues overlap are refused, and the message says which. On success sets cfg's
 * hsv_front, hsv_back, hsv_ball and the measured patch distance. Returns TRACK_OK,
 * TRACK_ERR_MALFORMED or TRACK_ERR_NOTFOUND (reason in *why); *report gets a summary. */
int track_sample_colours(const cv::Mat &bgr, track_config_t *cfg, std::string *report,
                         std::string *why);

/* The same with the user saying where each is: at_px[0..2] are image pixels on the front patch,
 * the back patch and the ball (clicked, or read off the image); each takes the coloured blob
 * under its pixel, or the nearest within 12 px. The robot may face any way. NULL at_px: the
 * automatic search above. Also TRACK_ERR_ARG (a pixel outside the image). */
int track_sample_colours_at(const cv::Mat &bgr, track_config_t *cfg, const double (*at_px)[2],
                            std::string *report, std::string *why);

/* Intrinsics from frames of a printed chessboard of cols x rows inner corners, squares of
 * square_m (cv::findChessboardCorners, cv::cornerSubPix, cv::calibrateCamera). Fills fx, fy,
 * cx, cy, dist of *cam, the RMS reprojection error (px) and how many frames showed the board.
 * Returns TRACK_OK, TRACK_ERR_ARG or TRACK_ERR_NOTFOUND (fewer than 3 frames with the board). */
int track_calibrate_intrinsics(const std::vector<cv::Mat> &frames, int cols, int rows,
                               double square_m, track_camera_t *cam, double *rms_px, int *used,
                               std::string *why);

/* The --check picture: bgr with the field lines reprojected through cfg (magenta), the border
 * samples coloured by their residual (green < 1 mm, yellow < 3 mm, red beyond), the blobs and
 * the poses of r. */
void track_draw_check(const cv::Mat &bgr, const track_config_t &cfg,
                      const std::vector<cv::Point2f> &samples, const std::vector<double> &res_mm,
                      const track_result_t &r, cv::Mat *out);

/* A JPEG frame (an MJPG camera's, a drl.image_t's) decoded by libjpeg into *bgr as CV_8UC3 BGR
 * (accurate DCT, interpolated chroma: the same pixels as cv::imdecode, at about three
 * quarters of its cost). *bgr's buffer is reused when it is its own and of the right size, so a caller
 * decoding frame after frame into one Mat allocates once. Returns TRACK_OK, TRACK_ERR_ARG or
 * TRACK_ERR_MALFORMED (not a JPEG, corrupt, truncated, over 8192 px; reason in *why if not
 * NULL), and then *bgr holds no valid frame. */
int track_jpeg_decode(const void *data, size_t size, cv::Mat *bgr, std::string *why);

/* Camera centre from a carpet homography (field -> pixel) and the camera height: see above.
 * *focal_px gets the focal length that goes with it. Returns TRACK_OK or TRACK_ERR_NOTFOUND. */
int track_camera_from_homography(const cv::Matx33d &H, int width, int height,
                                 double camera_height_m, double xyz[3], double *focal_px);

#endif
