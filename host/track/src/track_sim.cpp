/* Exact tracker config for a synthetic camera: see track/track_sim.h. */
#include "track/track_sim.h"

#include <opencv2/calib3d.hpp>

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
    /* The camera's exact model (with its lens), so distortion is covered too. */
    double K[4], R[9], t[3];
    camera_model(cam, K, c.camera.dist, R, t);
    c.has_camera = 1;
    c.camera.fx = K[0];
    c.camera.fy = K[1];
    c.camera.cx = K[2];
    c.camera.cy = K[3];
    cv::Matx33d Rm(R);
    cv::Vec3d rv;
    cv::Rodrigues(Rm, rv);
    for (int i = 0; i < 3; i++) {
        c.camera.rvec[i] = rv[i];
        c.camera.tvec[i] = t[i];
    }
    track_config_derive(&c);
    c.robot_top_height_m = cc->robot_height_m;
    c.ball_height_m = cc->ball_radius_m;
    c.patch_distance_m = 2 * cc->patch_offset_m;
    return c;
}
