/* Glue between the synthetic camera (sim/camera.h) and the tracker, for tests and benchmarks:
 * a tracker config that is exact for a given synthetic camera. Not used by drl-track itself. */
#ifndef TRACK_TRACK_SIM_H
#define TRACK_TRACK_SIM_H

#include "sim/camera.h"
#include "track/track.h"

/* track_default_config() with the calibration (image size, corners from camera_project, the
 * camera centre) and the object heights and patch distance taken from the camera's scene. */
track_config_t track_config_from_camera(const camera_t *cam);

#endif
