/* drl-track's configuration: the status codes every part of the tracker returns, the colour
 * windows, the camera model, the config struct and its strict YAML reader and writer.
 *
 * Contract. Inputs: a YAML file (OpenCV FileStorage; keys in config/README.md) or intrinsics
 * files of OpenCV's or ROS's calibration tools. Outputs: a track_config_t (lengths in metres,
 * image points in pixels, angles in radians, colours in OpenCV's 8-bit HSV). The reader is
 * strict: an unknown key, a value of the wrong type or out of range, or a missing calibration is
 * TRACK_ERR_FORMAT with the key named in *why; an unreadable file is TRACK_ERR_IO.
 * track_config_check is the one range check every other part relies on.
 *
 * C++ (OpenCV); error convention as elsewhere: 0 ok, negative track_status_t. */
#ifndef TRACK_TRACK_CONFIG_H
#define TRACK_TRACK_CONFIG_H

#include <string>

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

#endif
