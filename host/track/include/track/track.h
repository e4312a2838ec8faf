/* drl-track's library in one include: the config (track_config.h), the geometry
 * (track_geometry.h), the per-frame tracker (track_tracker.h), the calibration
 * (track_calibrate.h), the colour sampling (track_colours.h) and the JPEG decoder
 * (track_jpeg.h); LCM is track_lcm.h, the synthetic camera's glue track_sim.h. Each header
 * states its part's contract; include the parts you use. */
#ifndef TRACK_TRACK_H
#define TRACK_TRACK_H

#include "track/track_calibrate.h"
#include "track/track_colours.h"
#include "track/track_config.h"
#include "track/track_geometry.h"
#include "track/track_jpeg.h"
#include "track/track_tracker.h"

#endif
