/* Exact tracker config for a synthetic camera: see track/track_sim.h. */
#include "track/track_sim.h"

track_config_t track_config_from_camera(const camera_t *cam)
{
    const camera_config_t *cc = camera_config(cam);
    track_config_t c = track_default_config();
    c.width = cc->width;
    c.height = cc->height;
    for (int i = 0; i < 4; i++)
        camera_project(cam, TRACK_CORNERS_M[i][0], TRACK_CORNERS_M[i][1], 0.0, &c.corners_px[i][0],
                       &c.corners_px[i][1]);
    camera_position(cam, c.camera_xyz);
    c.robot_top_height_m = cc->robot_height_m;
    c.ball_height_m = cc->ball_radius_m;
    c.patch_distance_m = 2 * cc->patch_offset_m;
    return c;
}
