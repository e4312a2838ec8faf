/* Synthetic overhead camera of the ball-pushing field: renders the frames drl-track sees.
 *
 * The scene is the field of sim/field.h (green carpet, white lines centred on the field edges,
 * the goal at x = +FIELD_LENGTH/2), an orange golf ball, and the MiaBot Pro seen from above: a
 * 75 x 75 x 75 mm dark box whose top carries two colour patches, front (magenta) and back (blue),
 * on its centre line, so their centres give the robot's position and heading. Front is magenta
 * rather than yellow because the blurred rim of an orange ball on green carpet has yellow hues.
 *
 * Camera model: OpenCV's pinhole camera with radial and tangential lens distortion (k1, k2, p1,
 * p2, k3; all 0 by default) at camera_config_t.pos_* looking down, tilted by tilt_deg, image
 * rotated by yaw_deg. What a real camera adds, each an option and off or mild by default: motion
 * blur (objects averaged over the exposure, from the scene's velocities), a Gaussian optical
 * blur, vignetting and a linear lighting gradient, a soft shadow (a darker disc with a smooth
 * edge), Gaussian pixel noise, and JPEG compression with 4:2:0 chroma as an MJPG camera sends.
 * With distortion, the scene is drawn by a pinhole camera onto a larger canvas and resampled
 * through the lens model (bilinear). Frames are BGR, 8 bits per channel (CV_8UC3 layout).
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

/* The camera's own range, -60..-69 (docs/DESIGN.md, "Status codes"). */
typedef enum {
    CAMERA_OK = 0,
    CAMERA_ERR_ARG = -60,    /* a config value or argument is out of its documented range */
    CAMERA_ERR_NOMEM = -61,  /* allocation failed (camera_create only) */
    CAMERA_ERR_BEHIND = -62  /* camera_project: the point is behind the camera */
} camera_status_t;

/* A short English name of a status, for error messages. Never NULL. */
const char *camera_status_str(int status);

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
    int goal_style;          /* how the goal looks: CAMERA_GOAL_LINED (default), _PLAIN, _OPEN */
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

    /* Added for a camera as labs have one; all off by default. */
    double k1, k2, p1, p2, k3; /* OpenCV distortion coefficients (plumb bob). |k| < 1, |p| < 0.1 */
    double shadow;           /* shadow: gain loss at its core, 0..0.9 (0 = none) */
    double shadow_u, shadow_v; /* shadow centre, as fractions of the image width / height */
    double shadow_radius_px; /* radius of the shadow's core, px */
    double shadow_soft_px;   /* width of its soft edge (Gaussian sigma), px */
    double exposure_s;       /* motion blur: exposure time, s (0 = none) */
    int blur_steps;          /* sub-frames averaged over the exposure, 2..32. Default 8 */
    int jpeg_quality;        /* 0 = none, else 1..100: JPEG-compress and decode each frame */
    int supersample;         /* 1: objects drawn with OpenCV's anti-aliased polygons; 2..8:
                                drawn that many times finer without anti-aliasing and averaged
                                over each pixel (area-exact edges, as a sensor integrates).
                                Default 1 */

    /* Field styles: how labs' fields differ from the default drawing. */
    int centre_marks;        /* 1 (default): centre line and circle drawn; 0: neither */
    double carpet_texture;   /* carpet pile: a fixed pattern of +-this many grey levels (blotches
                                2-6 px across) over carpet and margin (0 = flat). Default 0 */
    double hot_spot;         /* a lamp's reflection: gain added at its centre, 0..2 (0 = none) */
    double hot_spot_u, hot_spot_v; /* its centre, fractions of the image width / height */
    double hot_spot_radius_px; /* its Gaussian sigma, px. Default 60 */
    double pole_shadow;      /* a thin occluder's shadow (a pole or a cable), gain loss 0..0.9 */
    double pole_u, pole_v;   /* a point on it, fractions of the image width / height */
    double pole_dir_deg;     /* its direction in the image, deg (0 = image right) */
    double pole_width_px;    /* its width, px (soft edges of a quarter of it). Default 6 */
    int round_patches;       /* 1: the patches are discs of diameter patch_length_m instead of
                                rectangles; 0 (default): rectangles */
} camera_config_t;

/* Goal styles: fields differ in how their goal is marked. */
enum {
    CAMERA_GOAL_LINED = 0, /* a goal box (goal_bgr) edged by white lines behind the goal line */
    CAMERA_GOAL_PLAIN = 1, /* the goal box's colour only, no white lines around it */
    CAMERA_GOAL_OPEN = 2,  /* lined box, and the border line left out between the posts */
    CAMERA_GOAL_BARS = 3   /* no box and no box lines: thin light-grey bars (two posts and the
                              crossbar, seen from above as a U) over a net floor (a grey mesh) */
};

/* What is on the field in one frame. */
typedef struct {
    field_pose_t robot;      /* robot's centre on the carpet and heading */
    field_point_t ball;      /* ball's centre, projected onto the carpet */
    int robot_present;       /* 0 leaves the robot out of the picture */
    int ball_present;        /* 0 leaves the ball out */
    /* Velocities for motion blur (camera_config_t.exposure_s); zero-initialise if unused. The
     * frame shows the objects averaged over the exposure centred on the poses above. */
    double robot_vel[3];     /* vx, vy (m/s), omega (rad/s) */
    double ball_vel[2];      /* vx, vy (m/s) */
} camera_scene_t;

typedef struct camera camera_t;

camera_config_t camera_default_config(void);

/* Checks a config: sizes 16..8192 px, focal_px > 0, pos_z above the robot, sigmas and gains
 * non-negative, |tilt_deg| < 60, the distortion, shadow, exposure and JPEG ranges above.
 * Returns CAMERA_OK or CAMERA_ERR_ARG. */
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

/* The camera's exact model in OpenCV's terms: K = [fx 0 cx; 0 fy cy; 0 0 1] as fx, fy, cx, cy;
 * dist = k1, k2, p1, p2, k3; R (row-major) and t map a field point X to camera coordinates
 * R X + t. */
void camera_model(const camera_t *cam, double K[4], double dist[5], double R[9], double t[3]);

#ifdef __cplusplus
}
#endif

#endif
