/* drl-track's calibration: the camera model and the field's place from one still frame
 * (field calibration, border fitting in src/border.h), intrinsics from chessboard frames, the
 * camera centre from a carpet homography, and the --check picture.
 *
 * Contract. Inputs: CV_8UC3 BGR frames (any size; the config takes the frame's), options in
 * track_calib_opts_t (heights in metres, corners in pixels). Outputs: the config's image size and
 * camera model (pose in metres and radians, the field frame of sim/field.h), a report in
 * track_calib_report_t (residuals in mm, angles in degrees, sizes in pixels). Errors:
 * TRACK_ERR_MALFORMED (not a colour frame), TRACK_ERR_ARG (options out of range),
 * TRACK_ERR_NOTFOUND (no border, no goal end, a poor fit; *why says what was seen and what to
 * try). The config's other fields are kept. */
#ifndef TRACK_TRACK_CALIBRATE_H
#define TRACK_TRACK_CALIBRATE_H

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "track/track_config.h"
#include "track/track_tracker.h"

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
 * square pixels): straight field lines must come out straight and in place, which is a
 * plumb-line calibration with the field as target. The principal point (the centre of the
 * distortion) starts at the image centre and is freed at the end, held near it (sigma 3 % of the
 * width), when the lens bends the border by 3 px or more, the camera is tilted by less than 5
 * degrees and centred_principal is 0; a freed fit
 * that runs far from the height prior is not taken (report.principal says which). The focal
 * length of a camera looking straight down is weakly determined (it trades against the camera's
 * height): a prior on the camera height (camera_height_m, sigma 5 cm if given, else 2.0 m with
 * sigma 0.5 m) keeps it sane. */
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
    int centred_principal;            /* 1: self-calibration holds the principal point at the
                                         image centre (0: fits it, held near the centre) */
} track_calib_opts_t;

/* What self-calibration did with the principal point (track_calib_report_t.principal). */
typedef enum {
    PRINCIPAL_GIVEN = 0,      /* from the intrinsics */
    PRINCIPAL_CENTRED_ASKED,  /* held at the image centre: centred_principal */
    PRINCIPAL_NO_BEND,        /* held there: the lens bends the border too little to show its
                                 centre */
    PRINCIPAL_TILTED,         /* held there: the camera is tilted by 5 degrees or more, and
                                 its perspective fixes the height only with it known */
    PRINCIPAL_FITTED,         /* fitted, held near the centre (3 % of the width, 1 sigma) */
    PRINCIPAL_REJECTED        /* held there: fitting it moved the height by over 6 % */
} track_principal_t;

typedef struct {
    int samples;          /* line-centre samples used */
    double rms_mm, max_mm; /* their distance from their field line on the carpet */
    double corner_rms_px; /* fitted corners vs the model's projection of the field corners */
    double focal_px, k1, k2, p1, p2;
    double cx, cy;        /* the principal point, px */
    int principal;        /* how it was found: track_principal_t */
    double principal_height_change; /* PRINCIPAL_REJECTED: freeing it changed the height by
                                     * this (relative), so it was held at the centre */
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

/* Camera centre from a carpet homography (field -> pixel) and the camera height: see above.
 * *focal_px gets the focal length that goes with it. Returns TRACK_OK or TRACK_ERR_NOTFOUND. */
int track_camera_from_homography(const cv::Matx33d &H, int width, int height,
                                 double camera_height_m, double xyz[3], double *focal_px);

#endif
