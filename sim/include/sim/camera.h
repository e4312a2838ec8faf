/* Synthetic overhead camera of the ball-pushing field: renders the frames drl-track sees.
 *
 * The scene is the field of sim/field.h (green carpet, white lines centred on the field edges,
 * the goal at x = +FIELD_LENGTH/2), an orange golf ball, and the MiaBot Pro seen from above: a
 * 75 x 75 x 75 mm dark box whose top carries two colour patches, front (magenta) and back (blue),
 * on its centre line, so their centres give the robot's position and heading. Front is magenta
 * rather than yellow because the blurred rim of an orange ball on green carpet has yellow hues.
 *
 * Camera model: a pinhole camera (no lens distortion) at camera_config_t.pos_* looking down,
 * tilted by tilt_deg, image rotated by yaw_deg; then an illumination gradient, a Gaussian blur
 * and Gaussian pixel noise. Frames are BGR, 8 bits per channel (OpenCV's CV_8UC3 layout).
 * Rendering is deterministic: the same config, scene and frame number give the same bytes.
 *
 * The implementation is C++ (OpenCV drawing); this interface is plain C. */
#ifndef SIM_CAMERA_H
#define SIM_CAMERA_H

#include <stddef.h>
#include <stdint.h>

#include "sim/field.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    CAMERA_OK = 0,
    CAMERA_ERR_ARG = -1,    /* a config value or argument is out of its documented range */
    CAMERA_ERR_NOMEM = -2,  /* allocation failed (camera_create only) */
    CAMERA_ERR_BEHIND = -3  /* camera_project: the point is behind the camera */
} camera_status_t;

/* Everything about the camera and the scene's appearance. Get one from camera_default_config()
 * and change fields, so new fields never break callers. Colours are B, G, R. */
typedef struct {
    int width, height;       /* image size, px. Default 640 x 480 */
    double focal_px;         /* focal length in pixels. Default 700 (1.5 m field ~ 525 px at 2 m) */
    double cx_px, cy_px;     /* principal point, px; negative means the image centre. Default -1 */
    double pos_x, pos_y;     /* camera centre above this field point, m. Default (0.02, -0.015) */
    double pos_z;            /* camera centre height above the carpet, m. Default 2.0 */
    double tilt_deg;         /* optical axis tilt from straight down, deg. Default 2.0 */
    double tilt_dir_deg;     /* direction of the tilt on the field (CCW from +x), deg. Default 30 */
    double yaw_deg;          /* rotation of the image about the optical axis, deg. Default 1.0;
                                0 puts field +x to the image right and field +y to image up */

    double noise_sigma;      /* Gaussian pixel noise, grey levels (0 = none). Default 3.0 */
    double blur_sigma_px;    /* Gaussian blur sigma, px (0 = none). Default 0.7 */
    double light_gradient;   /* illumination gain varies linearly by +-light_gradient/2 across
                                the image (0 = flat). Default 0.3 */
    double light_dir_deg;    /* image direction in which the light gets brighter. Default 20 */
    double vignette;         /* gain loss at the image corners, fraction (0 = none). Default 0.1 */
    uint64_t seed;           /* noise seed; each frame also mixes in its frame number. Default 1 */

    double line_width_m;     /* white lines. Default 0.02 */
    double carpet_margin_m;  /* carpet beyond the field edge, m. Default 0.12 */
    double goal_depth_m;     /* goal box behind the goal line. Default 0.06 */
    double ball_radius_m;    /* golf ball: 42.7 mm diameter. Default 0.02135 */
    double robot_size_m;     /* robot footprint side. Default 0.075 */
    double robot_height_m;   /* height of the robot's top above the carpet. Default 0.075 */
    double patch_length_m;   /* each patch's size along the robot's heading. Default 0.028 */
    double patch_width_m;    /* each patch's size across the heading. Default 0.06 */
    double patch_offset_m;   /* patch centres at +-patch_offset_m along the heading from the
                                robot's centre. Default 0.019 */

    uint8_t floor_bgr[3];    /* lab floor outside the carpet */
    uint8_t carpet_bgr[3];
    uint8_t line_bgr[3];
    uint8_t goal_bgr[3];     /* inside of the goal box */
    uint8_t ball_bgr[3];
    uint8_t robot_side_bgr[3];
    uint8_t robot_top_bgr[3];
    uint8_t front_bgr[3];    /* front patch (default magenta) */
    uint8_t back_bgr[3];     /* back patch (default blue) */
} camera_config_t;

/* What is on the field in one frame. */
typedef struct {
    field_pose_t robot;      /* robot's centre on the carpet and heading */
    field_point_t ball;      /* ball's centre, projected onto the carpet */
    int robot_present;       /* 0 leaves the robot out of the picture */
    int ball_present;        /* 0 leaves the ball out */
} camera_scene_t;

typedef struct camera camera_t;

camera_config_t camera_default_config(void);

/* Checks a config: sizes 16..8192 px, focal_px > 0, pos_z above the robot, sigmas and gains
 * non-negative, |tilt_deg| < 60. Returns CAMERA_OK or CAMERA_ERR_ARG. */
int camera_config_check(const camera_config_t *cfg);

/* Creates a camera (allocates its background and work images, ~4 frames). *out is NULL on
 * failure. Returns CAMERA_OK, CAMERA_ERR_ARG (see camera_config_check) or CAMERA_ERR_NOMEM. */
int camera_create(const camera_config_t *cfg, camera_t **out);

/* Frees a camera; NULL is fine. */
void camera_destroy(camera_t *cam);

/* The config the camera was made with. */
const camera_config_t *camera_config(const camera_t *cam);

/* Renders one frame into the caller's buffer: height rows of width * 3 bytes (B, G, R), rows
 * `stride` bytes apart (stride >= width * 3). `frame` selects the noise (mixed with cfg->seed).
 * No allocation. Returns CAMERA_OK or CAMERA_ERR_ARG (NULL buffer, short stride). */
int camera_render(camera_t *cam, const camera_scene_t *scene, uint64_t frame, uint8_t *bgr,
                  size_t stride);

/* The true pixel (u right, v down, pixel centres at integers) of the field point (x, y) at
 * height z above the carpet (m). Returns CAMERA_OK, or CAMERA_ERR_BEHIND (u, v untouched). */
int camera_project(const camera_t *cam, double x, double y, double z, double *u, double *v);

/* The camera centre in the field frame (x, y, z), m. */
void camera_position(const camera_t *cam, double xyz[3]);

#ifdef __cplusplus
}
#endif

#endif
